//! Run-time dispatch on the number of links: the one list of the sizes the bindings compile.
//! Each Python class holds its core value behind an object-safe trait implemented generically
//! over the size (`RobotModel`, `ControllerModel`, `EnvironmentModel`, `Members`); its
//! constructor calls `dispatch_sized!` once to pick the size, and every method after that is
//! one call through the trait.

/// The numbers of links the bindings compile a fixed-size core for; a longer robot computes in
/// the run-time-sized core (`snakepf::DynSnake`, `DynController`, `DynScenario`,
/// `DynEnvironment`). Every one of these sizes pays for its build time: at 20 links the
/// run-time core costs 2.8× the fixed one's instructions for forward dynamics, 3.8× for the
/// control step and 3.4× for a closed-loop RK4 step (`benches/callgrind.sh`, the `_dyn_n20`
/// and fixed `_n20` rows), a factor a `simulate` call would pay whole. The ratio falls with
/// the length (forward dynamics 1.9× at 50 links, 1.7× at 100), and beyond 20 a size of its
/// own would add to the bindings' build for fewer users.
pub(crate) const LINKS: core::ops::RangeInclusive<usize> = 2..=20;

/// `dispatch_sized!(n, f(args…))` calls `f::<Const<N>, Const<N − 1>, Const<N + 2>>(args…)`
/// for `n = N` in [`LINKS`] (the fixed-size core) and `f::<Dyn, Dyn, Dyn>(args…)` for any
/// other `n` from 2 to `RobotParams::MAX_LINKS` (the run-time-sized core); a `ConfigError`
/// naming `robot.n_links` otherwise, before anything is allocated.
macro_rules! dispatch_sized {
    ($n:expr, $func:ident($($arg:expr),* $(,)?)) => {
        match $n {
            2 => $func::<nalgebra::Const<2>, nalgebra::Const<1>, nalgebra::Const<4>>($($arg),*),
            3 => $func::<nalgebra::Const<3>, nalgebra::Const<2>, nalgebra::Const<5>>($($arg),*),
            4 => $func::<nalgebra::Const<4>, nalgebra::Const<3>, nalgebra::Const<6>>($($arg),*),
            5 => $func::<nalgebra::Const<5>, nalgebra::Const<4>, nalgebra::Const<7>>($($arg),*),
            6 => $func::<nalgebra::Const<6>, nalgebra::Const<5>, nalgebra::Const<8>>($($arg),*),
            7 => $func::<nalgebra::Const<7>, nalgebra::Const<6>, nalgebra::Const<9>>($($arg),*),
            8 => $func::<nalgebra::Const<8>, nalgebra::Const<7>, nalgebra::Const<10>>($($arg),*),
            9 => $func::<nalgebra::Const<9>, nalgebra::Const<8>, nalgebra::Const<11>>($($arg),*),
            10 => $func::<nalgebra::Const<10>, nalgebra::Const<9>, nalgebra::Const<12>>($($arg),*),
            11 => $func::<nalgebra::Const<11>, nalgebra::Const<10>, nalgebra::Const<13>>($($arg),*),
            12 => $func::<nalgebra::Const<12>, nalgebra::Const<11>, nalgebra::Const<14>>($($arg),*),
            13 => $func::<nalgebra::Const<13>, nalgebra::Const<12>, nalgebra::Const<15>>($($arg),*),
            14 => $func::<nalgebra::Const<14>, nalgebra::Const<13>, nalgebra::Const<16>>($($arg),*),
            15 => $func::<nalgebra::Const<15>, nalgebra::Const<14>, nalgebra::Const<17>>($($arg),*),
            16 => $func::<nalgebra::Const<16>, nalgebra::Const<15>, nalgebra::Const<18>>($($arg),*),
            17 => $func::<nalgebra::Const<17>, nalgebra::Const<16>, nalgebra::Const<19>>($($arg),*),
            18 => $func::<nalgebra::Const<18>, nalgebra::Const<17>, nalgebra::Const<20>>($($arg),*),
            19 => $func::<nalgebra::Const<19>, nalgebra::Const<18>, nalgebra::Const<21>>($($arg),*),
            20 => $func::<nalgebra::Const<20>, nalgebra::Const<19>, nalgebra::Const<22>>($($arg),*),
            n if (2..=snakepf::RobotParams::MAX_LINKS).contains(&n) => {
                $func::<nalgebra::Dyn, nalgebra::Dyn, nalgebra::Dyn>($($arg),*)
            }
            n => Err($crate::dispatch::link_range_error(n)),
        }
    };
}
pub(crate) use dispatch_sized;

/// The error for an `n_links` outside 2 to `RobotParams::MAX_LINKS`.
pub(crate) fn link_range_error(n: usize) -> pyo3::PyErr {
    crate::errors::config_err(
        "robot.n_links",
        format!(
            "`robot.n_links` = {n}: a robot has 2 to {} links",
            snakepf::RobotParams::MAX_LINKS,
        ),
    )
}
