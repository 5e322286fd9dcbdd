//! The switching function `σ` of the sliding-mode laws (eq. (46), Remark II).

use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::check_positive;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How a sliding variable `s` is turned into the robust correction `γ σ(s)`.
///
/// `Sign` is the paper's discontinuous law: finite-time reaching and exact sliding, but
/// chattering, and solutions only in Filippov's sense. Integrate it with fixed steps (RK4):
/// an adaptive solver would shrink its step at every crossing of `s = 0`. The boundary-layer
/// laws are continuous: the errors stay in an `O(ε)` band instead of reaching zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Switching {
    /// `sgn(s)` (with `sgn(0) = 0`), the paper's law (the default).
    #[default]
    Sign,
    /// `sat(s/ε)`: linear inside the boundary layer `|s| < ε`, `±1` outside (Remark II).
    /// `"saturation"` alone means `ε = 0.05`.
    Saturation {
        /// Boundary-layer width `ε`, in the units of `s` (rad/s), `> 0`. Default 0.05.
        #[cfg_attr(
            feature = "serde",
            serde(default = "Switching::default_boundary_layer")
        )]
        boundary_layer: f64,
    },
    /// `tanh(s/ε)`: smooth everywhere. `"tanh"` alone means `ε = 0.05`.
    Tanh {
        /// Boundary-layer width `ε`, in the units of `s` (rad/s), `> 0`. Default 0.05.
        #[cfg_attr(
            feature = "serde",
            serde(default = "Switching::default_boundary_layer")
        )]
        boundary_layer: f64,
    },
}

impl Switching {
    /// `σ(s)`, in `[−1, 1]`.
    #[inline]
    pub fn apply<T: Real>(&self, s: T) -> T {
        match *self {
            Self::Sign if s > T::zero() => T::one(),
            Self::Sign if s < T::zero() => -T::one(),
            Self::Sign => T::zero(),
            Self::Saturation { boundary_layer } => {
                (s / T::of(boundary_layer)).clamp(-T::one(), T::one())
            }
            Self::Tanh { boundary_layer } => Real::tanh(s / T::of(boundary_layer)),
        }
    }

    /// The boundary layer a bare `"saturation"` or `"tanh"` gets, rad/s.
    pub const fn default_boundary_layer() -> f64 {
        0.05
    }

    /// Checks the boundary layer; the error names it by its path in the scenario
    /// (`controller.switching.saturation.boundary_layer`).
    pub fn validate(&self) -> Result<(), SnakeError> {
        match *self {
            Self::Sign => Ok(()),
            Self::Saturation { boundary_layer } => check_positive(
                "controller.switching.saturation.boundary_layer",
                boundary_layer,
            ),
            Self::Tanh { boundary_layer } => {
                check_positive("controller.switching.tanh.boundary_layer", boundary_layer)
            }
        }
    }

    /// `true` for the continuous laws, which an adaptive integrator can handle.
    pub const fn is_continuous(&self) -> bool {
        !matches!(self, Self::Sign)
    }
}
