//! The scalar the model and the controllers compute in: `f64` (the default everywhere, and the
//! reference), `f32` (single-precision FPUs, Cortex-M4F class) and, with the `autodiff` feature,
//! the dual number `num_dual::Dual64`, whose derivative part makes every function of the crate
//! give its exact directional derivative (the `derivatives` module).
//!
//! Configuration stays in `f64` (documents are decimal text, validated once, at the boundary):
//! a model or a controller converts its parameters and vectors to its scalar when it is built
//! ([`Real::of`]; a few scalar gains where they are used, which costs nothing in `f64`), and
//! computes in that scalar from there on.
//!
//! The transcendental functions go through [`Real`]'s own methods, called as `Real::sincos(x)`:
//! for `f64` and `f32` they are the `libm` crate's, in `std` and `no_std` builds alike, so a
//! run gives the same bits on a workstation and on a microcontroller (nalgebra's `RealField`
//! methods would call the platform's libm under `std`).

use nalgebra::RealField;

/// A real scalar the crate computes in: nalgebra's [`RealField`], `Copy`, with the conversions
/// from and to `f64` and the transcendental functions the model and the controllers use, and
/// the thresholds that depend on the precision.
pub trait Real: RealField + Copy + core::iter::Sum {
    /// The thin-link refinement of the mass-matrix solve (docs/model.md §2, §9): below
    /// `link_inertia / (m l²) <` this ratio the block solve of `M_θ θ̈ = r` loses digits to
    /// cancellation (its pivots approach singular 2 × 2 outer products), and one step of
    /// iterative refinement restores them. `0.1` in `f64`; `0.2` in `f32`, where the same loss
    /// costs a larger share of the 24-bit mantissa (`examples/scalar_accuracy.rs` tabulates the
    /// `f32` error by ratio: 3e-5 at 0.2 unrefined, 8e-6 at 0.1 refined, N = 20).
    const REFINE_BELOW: f64;
    /// The smallest `|Σβ_i|` the head-angle compensator divides by (eq. (57)), whatever
    /// `controller.head_control.min_beta_sum` says: `0` in `f64` (the configured bound
    /// alone), `1e-4` in `f32`, whose rounding error (`ε = 1.2e-7` on each of `N − 1` terms of
    /// order one) would otherwise be a sizeable share of the divisor: a margin of three orders
    /// of magnitude.
    const MIN_BETA_SUM: f64;

    /// `x` rounded to this scalar (exact for `f64`; a constant with no derivative for a dual).
    fn of(x: f64) -> Self;
    /// The value as `f64` (the real part of a dual number), for error messages and reports.
    fn to_f64(self) -> f64;
    /// `(sin x, cos x)`.
    fn sincos(self) -> (Self, Self);
    /// `sin x`.
    fn sin(self) -> Self;
    /// `cos x`.
    fn cos(self) -> Self;
    /// `tanh x`.
    fn tanh(self) -> Self;
    /// `atan x`.
    fn atan(self) -> Self;
    /// `atan2(self, x)`: the angle of the point `(x, self)`.
    fn atan2(self, x: Self) -> Self;
    /// `√(self² + y²)` without undue overflow.
    fn hypot(self, y: Self) -> Self;
    /// `self^e`.
    fn pow(self, e: Self) -> Self;
    /// The largest integer `<= self` (for a dual number: a constant, derivative zero, as for
    /// any locally constant function).
    fn floor(self) -> Self;
}

/// `Real` for a primitive float: its `libm` functions (`sincos` or `sincosf`, …), the
/// conversions as casts, and its two thresholds.
macro_rules! libm_real {
    ($float:ty, refine_below: $refine:expr, min_beta_sum: $beta:expr,
     of: |$x:ident| $of:expr, to_f64: |$y:ident| $to:expr,
     $sincos:ident, $sin:ident, $cos:ident, $tanh:ident, $atan:ident, $atan2:ident,
     $hypot:ident, $pow:ident, $floor:ident) => {
        impl Real for $float {
            const REFINE_BELOW: f64 = $refine;
            const MIN_BETA_SUM: f64 = $beta;

            #[inline(always)]
            fn of($x: f64) -> Self {
                $of
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                let $y = self;
                $to
            }
            #[inline(always)]
            fn sincos(self) -> (Self, Self) {
                libm::$sincos(self)
            }
            #[inline(always)]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                libm::$tanh(self)
            }
            #[inline(always)]
            fn atan(self) -> Self {
                libm::$atan(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline(always)]
            fn hypot(self, y: Self) -> Self {
                libm::$hypot(self, y)
            }
            #[inline(always)]
            fn pow(self, e: Self) -> Self {
                libm::$pow(self, e)
            }
            #[inline(always)]
            fn floor(self) -> Self {
                libm::$floor(self)
            }
        }
    };
}

libm_real!(f64, refine_below: 0.1, min_beta_sum: 0.0, of: |x| x, to_f64: |y| y,
    sincos, sin, cos, tanh, atan, atan2, hypot, pow, floor);
libm_real!(f32, refine_below: 0.2, min_beta_sum: 1e-4, of: |x| x as f32, to_f64: |y| f64::from(y),
    sincosf, sinf, cosf, tanhf, atanf, atan2f, hypotf, powf, floorf);

/// The dual number `a + b ε` (`ε² = 0`): computing `f(x + ε)` gives `f(x) + f'(x) ε`. The
/// transcendental functions take their real part from `libm`, as `f64` does (num-dual's
/// division multiplies by a reciprocal, so a dual evaluation's real part agrees with the `f64`
/// one to rounding, not to the bit); the derivative part is exact to rounding.
#[cfg(feature = "autodiff")]
impl Real for num_dual::Dual64 {
    const REFINE_BELOW: f64 = f64::REFINE_BELOW;
    const MIN_BETA_SUM: f64 = f64::MIN_BETA_SUM;

    #[inline]
    fn of(x: f64) -> Self {
        Self::from_re(x)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self.re
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (Self::new(s, c * self.eps), Self::new(c, -s * self.eps))
    }
    #[inline]
    fn sin(self) -> Self {
        self.sincos().0
    }
    #[inline]
    fn cos(self) -> Self {
        self.sincos().1
    }
    #[inline]
    fn tanh(self) -> Self {
        let t = libm::tanh(self.re);
        Self::new(t, (1.0 - t * t) * self.eps)
    }
    #[inline]
    fn atan(self) -> Self {
        Self::new(libm::atan(self.re), self.eps / (1.0 + self.re * self.re))
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let r2 = x.re * x.re + self.re * self.re;
        Self::new(
            libm::atan2(self.re, x.re),
            (x.re * self.eps - self.re * x.eps) / r2,
        )
    }
    #[inline]
    fn hypot(self, y: Self) -> Self {
        let h = libm::hypot(self.re, y.re);
        Self::new(h, (self.re * self.eps + y.re * y.eps) / h)
    }
    #[inline]
    fn pow(self, e: Self) -> Self {
        let value = libm::pow(self.re, e.re);
        let d_base = if self.eps == 0.0 {
            0.0
        } else {
            e.re * libm::pow(self.re, e.re - 1.0) * self.eps
        };
        let d_exponent = if e.eps == 0.0 {
            0.0
        } else {
            value * libm::log(self.re) * e.eps
        };
        Self::new(value, d_base + d_exponent)
    }
    #[inline]
    fn floor(self) -> Self {
        Self::from_re(libm::floor(self.re))
    }
}
