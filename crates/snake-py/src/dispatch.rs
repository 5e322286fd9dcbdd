//! Run-time dispatch on the number of links: one `match` onto the monomorphised core, and the
//! type-erased values the bindings hold (one variant per size).

/// The numbers of links the bindings support.
pub(crate) const LINKS: core::ops::RangeInclusive<usize> = 2..=20;

/// `dispatch!(n, f(args…))` calls `f::<N, N − 1, N + 2>(args…)` for `n = N` in [`LINKS`], and
/// returns a `ConfigError` naming `robot.n_links` otherwise.
macro_rules! dispatch {
    ($n:expr, $func:ident($($arg:expr),* $(,)?)) => {
        match $n {
            2 => $func::<2, 1, 4>($($arg),*),
            3 => $func::<3, 2, 5>($($arg),*),
            4 => $func::<4, 3, 6>($($arg),*),
            5 => $func::<5, 4, 7>($($arg),*),
            6 => $func::<6, 5, 8>($($arg),*),
            7 => $func::<7, 6, 9>($($arg),*),
            8 => $func::<8, 7, 10>($($arg),*),
            9 => $func::<9, 8, 11>($($arg),*),
            10 => $func::<10, 9, 12>($($arg),*),
            11 => $func::<11, 10, 13>($($arg),*),
            12 => $func::<12, 11, 14>($($arg),*),
            13 => $func::<13, 12, 15>($($arg),*),
            14 => $func::<14, 13, 16>($($arg),*),
            15 => $func::<15, 14, 17>($($arg),*),
            16 => $func::<16, 15, 18>($($arg),*),
            17 => $func::<17, 16, 19>($($arg),*),
            18 => $func::<18, 17, 20>($($arg),*),
            19 => $func::<19, 18, 21>($($arg),*),
            20 => $func::<20, 19, 22>($($arg),*),
            n => Err($crate::dispatch::link_count_error(n)),
        }
    };
}
pub(crate) use dispatch;

/// The error for an unsupported `n_links`.
pub(crate) fn link_count_error(n: usize) -> pyo3::PyErr {
    crate::errors::config_err(
        "robot.n_links",
        format!(
            "`robot.n_links` = {n}: the Python bindings support {} to {} links",
            LINKS.start(),
            LINKS.end()
        ),
    )
}

/// `sized_enum!(pub(crate) enum AnySnake of Snake)` defines an enum with one variant per
/// supported size, `N{n}(Snake<n, n − 1, n + 2>)`: the type-erased value a binding holds.
macro_rules! sized_enum {
    ($(#[$meta:meta])* $vis:vis enum $name:ident of $inner:ident) => {
        $(#[$meta])*
        $vis enum $name {
            N2($inner<2, 1, 4>),
            N3($inner<3, 2, 5>),
            N4($inner<4, 3, 6>),
            N5($inner<5, 4, 7>),
            N6($inner<6, 5, 8>),
            N7($inner<7, 6, 9>),
            N8($inner<8, 7, 10>),
            N9($inner<9, 8, 11>),
            N10($inner<10, 9, 12>),
            N11($inner<11, 10, 13>),
            N12($inner<12, 11, 14>),
            N13($inner<13, 12, 15>),
            N14($inner<14, 13, 16>),
            N15($inner<15, 14, 17>),
            N16($inner<16, 15, 18>),
            N17($inner<17, 16, 19>),
            N18($inner<18, 17, 20>),
            N19($inner<19, 18, 21>),
            N20($inner<20, 19, 22>),
        }
    };
}
pub(crate) use sized_enum;

/// `with_sized!(value, AnySnake, model => body)` evaluates `body` with `model` bound to the
/// variant's value and the constants `N`, `J = N − 1`, `D = N + 2` of its size in scope: each
/// method of a binding is written once, generic in the constants, and instantiated per size.
macro_rules! with_sized {
    ($value:expr, $name:ident, $bind:ident => $body:expr) => {
        match $value {
            $name::N2($bind) => {
                #[allow(dead_code)]
                const N: usize = 2;
                #[allow(dead_code)]
                const J: usize = 1;
                #[allow(dead_code)]
                const D: usize = 4;
                $body
            }
            $name::N3($bind) => {
                #[allow(dead_code)]
                const N: usize = 3;
                #[allow(dead_code)]
                const J: usize = 2;
                #[allow(dead_code)]
                const D: usize = 5;
                $body
            }
            $name::N4($bind) => {
                #[allow(dead_code)]
                const N: usize = 4;
                #[allow(dead_code)]
                const J: usize = 3;
                #[allow(dead_code)]
                const D: usize = 6;
                $body
            }
            $name::N5($bind) => {
                #[allow(dead_code)]
                const N: usize = 5;
                #[allow(dead_code)]
                const J: usize = 4;
                #[allow(dead_code)]
                const D: usize = 7;
                $body
            }
            $name::N6($bind) => {
                #[allow(dead_code)]
                const N: usize = 6;
                #[allow(dead_code)]
                const J: usize = 5;
                #[allow(dead_code)]
                const D: usize = 8;
                $body
            }
            $name::N7($bind) => {
                #[allow(dead_code)]
                const N: usize = 7;
                #[allow(dead_code)]
                const J: usize = 6;
                #[allow(dead_code)]
                const D: usize = 9;
                $body
            }
            $name::N8($bind) => {
                #[allow(dead_code)]
                const N: usize = 8;
                #[allow(dead_code)]
                const J: usize = 7;
                #[allow(dead_code)]
                const D: usize = 10;
                $body
            }
            $name::N9($bind) => {
                #[allow(dead_code)]
                const N: usize = 9;
                #[allow(dead_code)]
                const J: usize = 8;
                #[allow(dead_code)]
                const D: usize = 11;
                $body
            }
            $name::N10($bind) => {
                #[allow(dead_code)]
                const N: usize = 10;
                #[allow(dead_code)]
                const J: usize = 9;
                #[allow(dead_code)]
                const D: usize = 12;
                $body
            }
            $name::N11($bind) => {
                #[allow(dead_code)]
                const N: usize = 11;
                #[allow(dead_code)]
                const J: usize = 10;
                #[allow(dead_code)]
                const D: usize = 13;
                $body
            }
            $name::N12($bind) => {
                #[allow(dead_code)]
                const N: usize = 12;
                #[allow(dead_code)]
                const J: usize = 11;
                #[allow(dead_code)]
                const D: usize = 14;
                $body
            }
            $name::N13($bind) => {
                #[allow(dead_code)]
                const N: usize = 13;
                #[allow(dead_code)]
                const J: usize = 12;
                #[allow(dead_code)]
                const D: usize = 15;
                $body
            }
            $name::N14($bind) => {
                #[allow(dead_code)]
                const N: usize = 14;
                #[allow(dead_code)]
                const J: usize = 13;
                #[allow(dead_code)]
                const D: usize = 16;
                $body
            }
            $name::N15($bind) => {
                #[allow(dead_code)]
                const N: usize = 15;
                #[allow(dead_code)]
                const J: usize = 14;
                #[allow(dead_code)]
                const D: usize = 17;
                $body
            }
            $name::N16($bind) => {
                #[allow(dead_code)]
                const N: usize = 16;
                #[allow(dead_code)]
                const J: usize = 15;
                #[allow(dead_code)]
                const D: usize = 18;
                $body
            }
            $name::N17($bind) => {
                #[allow(dead_code)]
                const N: usize = 17;
                #[allow(dead_code)]
                const J: usize = 16;
                #[allow(dead_code)]
                const D: usize = 19;
                $body
            }
            $name::N18($bind) => {
                #[allow(dead_code)]
                const N: usize = 18;
                #[allow(dead_code)]
                const J: usize = 17;
                #[allow(dead_code)]
                const D: usize = 20;
                $body
            }
            $name::N19($bind) => {
                #[allow(dead_code)]
                const N: usize = 19;
                #[allow(dead_code)]
                const J: usize = 18;
                #[allow(dead_code)]
                const D: usize = 21;
                $body
            }
            $name::N20($bind) => {
                #[allow(dead_code)]
                const N: usize = 20;
                #[allow(dead_code)]
                const J: usize = 19;
                #[allow(dead_code)]
                const D: usize = 22;
                $body
            }
        }
    };
}
pub(crate) use with_sized;

/// `build_sized!(n, AnySnake, f(args…), |wrap, out| body)` calls `f::<N, N − 1, N + 2>(args…)`
/// (a `PyResult`) for `n = N` and maps its value `out` through `body`, in which `wrap` is the
/// size's variant constructor (`AnySnake::N4`); a `ConfigError` naming `robot.n_links` for an
/// unsupported `n`.
macro_rules! build_sized {
    ($n:expr, $name:ident, $build:ident($($arg:expr),* $(,)?), |$wrap:ident, $out:pat_param| $body:expr) => {
        match $n {
            2 => $build::<2, 1, 4>($($arg),*).map(|$out| {
                let $wrap = $name::N2;
                $body
            }),
            3 => $build::<3, 2, 5>($($arg),*).map(|$out| {
                let $wrap = $name::N3;
                $body
            }),
            4 => $build::<4, 3, 6>($($arg),*).map(|$out| {
                let $wrap = $name::N4;
                $body
            }),
            5 => $build::<5, 4, 7>($($arg),*).map(|$out| {
                let $wrap = $name::N5;
                $body
            }),
            6 => $build::<6, 5, 8>($($arg),*).map(|$out| {
                let $wrap = $name::N6;
                $body
            }),
            7 => $build::<7, 6, 9>($($arg),*).map(|$out| {
                let $wrap = $name::N7;
                $body
            }),
            8 => $build::<8, 7, 10>($($arg),*).map(|$out| {
                let $wrap = $name::N8;
                $body
            }),
            9 => $build::<9, 8, 11>($($arg),*).map(|$out| {
                let $wrap = $name::N9;
                $body
            }),
            10 => $build::<10, 9, 12>($($arg),*).map(|$out| {
                let $wrap = $name::N10;
                $body
            }),
            11 => $build::<11, 10, 13>($($arg),*).map(|$out| {
                let $wrap = $name::N11;
                $body
            }),
            12 => $build::<12, 11, 14>($($arg),*).map(|$out| {
                let $wrap = $name::N12;
                $body
            }),
            13 => $build::<13, 12, 15>($($arg),*).map(|$out| {
                let $wrap = $name::N13;
                $body
            }),
            14 => $build::<14, 13, 16>($($arg),*).map(|$out| {
                let $wrap = $name::N14;
                $body
            }),
            15 => $build::<15, 14, 17>($($arg),*).map(|$out| {
                let $wrap = $name::N15;
                $body
            }),
            16 => $build::<16, 15, 18>($($arg),*).map(|$out| {
                let $wrap = $name::N16;
                $body
            }),
            17 => $build::<17, 16, 19>($($arg),*).map(|$out| {
                let $wrap = $name::N17;
                $body
            }),
            18 => $build::<18, 17, 20>($($arg),*).map(|$out| {
                let $wrap = $name::N18;
                $body
            }),
            19 => $build::<19, 18, 21>($($arg),*).map(|$out| {
                let $wrap = $name::N19;
                $body
            }),
            20 => $build::<20, 19, 22>($($arg),*).map(|$out| {
                let $wrap = $name::N20;
                $body
            }),
            n => Err($crate::dispatch::link_count_error(n)),
        }
    };
}
pub(crate) use build_sized;
