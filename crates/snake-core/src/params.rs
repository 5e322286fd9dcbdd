//! Physical parameters of the robot (docs/model.md §1, paper §II.A and §II.C).

use crate::error::SnakeError;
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

/// The robot: `n_links` identical rigid links (docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct RobotParams {
    /// Number of links `N >= 2` (link 1 is the tail, link `N` the head; the Python bindings
    /// support 2 to 20). Required, like every field of `robot`.
    pub n_links: usize,
    /// Mass `m` of each link, kg, `> 0`. Required.
    pub link_mass: f64,
    /// Half-length `l` of each link, m, `> 0` (a link is `2l` long). Required.
    pub half_length: f64,
    /// Moment of inertia `J` of each link about its centre of mass, kg m², `> 0`. Required.
    pub link_inertia: f64,
    /// Tangential ground friction coefficient `c_t` of the true ground, N s/m, `>= 0`. Required.
    pub ct: f64,
    /// Normal ground friction coefficient `c_n` of the true ground, N s/m, `>= 0`. Required.
    pub cn: f64,
}

impl RobotParams {
    /// The robot of the paper's simulation (§VI) with its *true* friction: `N = 4`, `m = 0.5 kg`,
    /// `l = 0.1 m`, `J = 0.0016 kg m²`, `c_t = 2`, `c_n = 20`.
    pub const fn paper() -> Self {
        Self {
            n_links: 4,
            link_mass: 0.5,
            half_length: 0.1,
            link_inertia: 0.0016,
            ct: 2.0,
            cn: 20.0,
        }
    }

    /// The friction coefficients as one value.
    pub const fn friction(&self) -> Friction {
        Friction {
            ct: self.ct,
            cn: self.cn,
        }
    }

    /// The same robot on another ground (e.g. the controller's nominal model).
    pub const fn with_friction(self, friction: Friction) -> Self {
        Self {
            ct: friction.ct,
            cn: friction.cn,
            ..self
        }
    }

    /// Checks every field; the error names the first invalid one (`robot.<field>`).
    pub fn validate(&self) -> Result<(), SnakeError> {
        if self.n_links < 2 {
            return Err(SnakeError::invalid(
                "robot.n_links",
                self.n_links as f64,
                "a snake robot needs at least 2 links",
            ));
        }
        check_positive("robot.link_mass", self.link_mass)?;
        check_positive("robot.half_length", self.half_length)?;
        check_positive("robot.link_inertia", self.link_inertia)?;
        self.friction().validate("robot.ct", "robot.cn")
    }
}

/// `Ok` if `value` is finite and `> 0`.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite and > 0"))
    }
}

/// `Ok` if `value` is finite and `>= 0`.
pub(crate) fn check_non_negative(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite and >= 0"))
    }
}

/// `Ok` if `value` is finite.
pub(crate) fn check_finite(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite"))
    }
}

/// Applies `check` to every entry of the list `field`; the error names the entry's index.
pub(crate) fn check_each(
    field: &'static str,
    values: &[f64],
    check: fn(&'static str, f64) -> Result<(), SnakeError>,
) -> Result<(), SnakeError> {
    for (i, &value) in values.iter().enumerate() {
        if let Err(SnakeError::InvalidParameter { reason, .. }) = check(field, value) {
            return Err(SnakeError::invalid_entry(field, i, value, reason));
        }
    }
    Ok(())
}
