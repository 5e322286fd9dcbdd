//! The Coulomb grounds, smoothed: `f = −m g (μ_t tanh(v_t/ε), μ_n tanh(v_n/ε))` in the link
//! frame, with the same or different tangential coefficients forwards and backwards.

#[cfg(feature = "serde")]
use super::DEFAULT_SMOOTHING;
use crate::real::Real;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Coulomb friction `f = −m g (μ_t tanh(v_t/ε), μ_n tanh(v_n/ε))`, smoothed over speeds below
/// about `ε`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Coulomb {
    /// Tangential friction coefficient `μ_t` (along the link), dimensionless, `>= 0`. Required.
    pub mu_t: f64,
    /// Normal friction coefficient `μ_n` (across the link), dimensionless, `>= 0`. Required.
    pub mu_n: f64,
    /// Smoothing speed `ε`, m/s, `> 0`: the force reaches 76 % of `μ m g` at `|v| = ε`. Smaller
    /// is closer to dry friction and stiffer to integrate (the law's slope at rest is
    /// `μ m g/ε`). Default 0.01.
    #[cfg_attr(feature = "serde", serde(default = "default_smoothing"))]
    pub smoothing: f64,
}

/// Coulomb friction that differs forwards and backwards along the link (scales, or a directional
/// skin): `μ_t = μ_f` when `v_t >= 0`, `μ_b` when `v_t < 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Directional {
    /// Tangential coefficient `μ_f` while the link slides forwards (towards the head), `>= 0`.
    /// Required.
    pub mu_forward: f64,
    /// Tangential coefficient `μ_b` while the link slides backwards, `>= 0`. Required.
    pub mu_backward: f64,
    /// Normal coefficient `μ_n`, `>= 0`. Required.
    pub mu_normal: f64,
    /// Smoothing speed `ε`, m/s, `> 0`. Default 0.01.
    #[cfg_attr(feature = "serde", serde(default = "default_smoothing"))]
    pub smoothing: f64,
}

#[cfg(feature = "serde")]
const fn default_smoothing() -> f64 {
    DEFAULT_SMOOTHING
}

/// `f = −(F_t tanh(v_t/ε), F_n tanh(v_n/ε))` with `F_t = forward` (N) for `v_t >= 0` and
/// `backward` otherwise, `F_n = normal`; `inverse_smoothing = 1/ε`, s/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CoulombLaw<T> {
    pub(crate) forward: T,
    pub(crate) backward: T,
    pub(crate) normal: T,
    pub(crate) inverse_smoothing: T,
}

impl<T: Real> CoulombLaw<T> {
    /// The friction force `(f_t, f_n)` (N, link frame) on a link whose centre of mass moves at
    /// `(v_t, v_n)` (m/s, link frame).
    #[inline]
    pub(crate) fn force(&self, v_t: T, v_n: T) -> (T, T) {
        let tangential = if v_t >= T::zero() {
            self.forward
        } else {
            self.backward
        };
        (
            -tangential * Real::tanh(v_t * self.inverse_smoothing),
            -self.normal * Real::tanh(v_n * self.inverse_smoothing),
        )
    }
}
