//! The viscous ground (the paper's law, eq. (13)): `f = −(c_t v_t, c_n v_n)` in the link frame.

use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::check_non_negative;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Anisotropic viscous ground friction coefficients (paper eq. (13)), N s/m.
///
/// The friction force on link `i` in its own frame is `(-ct v_t, -cn v_n)`; lateral undulation
/// propels the robot only when `cn > ct`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Friction {
    /// Tangential coefficient `c_t` (along the link), N s/m, `>= 0`. Default 1.
    pub ct: f64,
    /// Normal coefficient `c_n` (across the link), N s/m, `>= 0`. Default 10.
    pub cn: f64,
}

impl Default for Friction {
    /// The paper controller's nominal friction, [`Friction::paper_nominal`].
    fn default() -> Self {
        Self::paper_nominal()
    }
}

impl Friction {
    /// The friction the paper's controller assumes (§VI): `ĉ_t = 1`, `ĉ_n = 10` N s/m.
    pub const fn paper_nominal() -> Self {
        Self { ct: 1.0, cn: 10.0 }
    }

    /// Checks that both coefficients are finite and non-negative; `ct_field` and `cn_field` are
    /// the names the error gives them (e.g. `"nominal_friction.ct"`).
    pub fn validate(
        &self,
        ct_field: &'static str,
        cn_field: &'static str,
    ) -> Result<(), SnakeError> {
        check_non_negative(ct_field, self.ct)?;
        check_non_negative(cn_field, self.cn)
    }
}

/// The viscous law with its coefficients in the model's scalar, N s/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ViscousLaw<T> {
    pub(crate) ct: T,
    pub(crate) cn: T,
}

impl<T: Real> ViscousLaw<T> {
    /// The law of the coefficients `friction`.
    pub(crate) fn of(friction: Friction) -> Self {
        Self {
            ct: T::of(friction.ct),
            cn: T::of(friction.cn),
        }
    }

    /// The friction force `(f_t, f_n)` (N, link frame) on a link whose centre of mass moves at
    /// `(v_t, v_n)` (m/s, link frame).
    #[inline(always)]
    pub(crate) fn force(&self, v_t: T, v_n: T) -> (T, T) {
        (-self.ct * v_t, -self.cn * v_n)
    }
}
