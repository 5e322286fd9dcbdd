//! What the controller carries and what it gives: the compensator and the controller's state
//! between evaluations, one evaluation's output (the torques and every diagnostic) and the part
//! of it a closed loop integrates.

use super::adaptation::FrictionEstimate;
use super::gait::GaitReference;
use super::guidance::HeadingReference;
use super::path::PathProgress;
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::ensure_finite;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, Scalar, Vector2};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The state of the dynamic compensator: the joint offset `φ_o` (rad) and its rate `φ̇_o` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(
        rename = "Compensator",
        bound = "T: schemars::JsonSchema + Default + serde::Serialize"
    )
)]
pub struct Compensator<T = f64> {
    /// `φ_o`, rad, finite. Default 0.
    pub phi_o: T,
    /// `φ̇_o`, rad/s, finite. Default 0.
    pub phi_o_dot: T,
}

impl<T: Real> Compensator<T> {
    /// The same compensator state in the scalar `U` (through `f64`).
    pub fn cast<U: Real>(&self) -> Compensator<U> {
        Compensator {
            phi_o: U::of(self.phi_o.to_f64()),
            phi_o_dot: U::of(self.phi_o_dot.to_f64()),
        }
    }

    /// The compensator after `dt` seconds of constant `φ̈_o` (exact zero-order-hold integration).
    pub fn advanced(&self, phi_o_ddot: T, dt: T) -> Self {
        Self {
            phi_o: self.phi_o + dt * self.phi_o_dot + T::of(0.5) * dt * dt * phi_o_ddot,
            phi_o_dot: self.phi_o_dot + dt * phi_o_ddot,
        }
    }
}

/// Everything the controller remembers between evaluations: the compensator, the integral LOS
/// state, the tracked projection on the path and the friction estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerState<T = f64> {
    /// The compensator `(φ_o, φ̇_o)`.
    pub compensator: Compensator<T>,
    /// The integral LOS state `e_int`, s (stays 0 without `controller.guidance.integral_gain`).
    pub los_integral: T,
    /// Where the projection on the path was; `None` (a new or reset controller): the next
    /// evaluation searches the whole path for the nearest point, and tracks from there on.
    pub progress: Option<PathProgress<T>>,
    /// The friction estimator's state, with `controller.adaptation = "friction"` (`None`
    /// without: the law uses `nominal_friction`). A new or reset controller (no `progress`)
    /// restarts its filter at the measured momentum.
    pub friction: Option<FrictionEstimate<T>>,
}

impl<T: Real> From<Compensator<T>> for ControllerState<T> {
    /// A new controller's state with this compensator: no integral, no projection yet, no
    /// friction estimate.
    fn from(compensator: Compensator<T>) -> Self {
        Self {
            compensator,
            los_integral: T::zero(),
            progress: None,
            friction: None,
        }
    }
}

impl<T: Real> ControllerState<T> {
    /// The same state in the scalar `U` (through `f64`).
    pub fn cast<U: Real>(&self) -> ControllerState<U> {
        ControllerState {
            compensator: self.compensator.cast(),
            los_integral: U::of(self.los_integral.to_f64()),
            progress: self.progress.map(|p| p.cast()),
            friction: self.friction.map(|f| f.cast()),
        }
    }

    /// `Ok` if every number is finite; the error names the part (`compensator`,
    /// `los_integral`, `friction_estimate`, `progress`).
    pub fn check_finite(&self) -> Result<(), SnakeError> {
        let c = &self.compensator;
        ensure_finite("compensator", &[c.phi_o, c.phi_o_dot])?;
        ensure_finite("los_integral", &[self.los_integral])?;
        if let Some(friction) = &self.friction {
            friction.check_finite()?;
        }
        match &self.progress {
            Some(p) => ensure_finite("progress", &[p.piece_start, p.piece_course, p.along_track]),
            None => Ok(()),
        }
    }
}

/// One evaluation of the control law: the torques and everything a user plots.
/// Vectors have length `N − 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlOutput<J: Dim, T: Scalar = f64>
where
    DefaultAllocator: Allocator<J>,
{
    /// Joint torques `ψ` (eq. (26)), after the optional limit, N m.
    pub torques: OVector<T, J>,
    /// `true` when `torque_limit` clipped at least one of the torques.
    pub torque_limited: bool,
    /// The commanded joint accelerations `ϑ` (eq. (44)), rad/s² (zero for the PD law, which
    /// commands torques directly).
    pub joint_acceleration_command: OVector<T, J>,
    /// The gait at this time.
    pub gait: GaitReference<J, T>,
    /// Joint references `φ_ref = S + φ_o` (eq. (50)), rad.
    pub joint_reference: OVector<T, J>,
    /// Joint errors `Φ = φ_ref − φ` (eq. (39)), rad.
    pub joint_error: OVector<T, J>,
    /// `Φ̇`, rad/s.
    pub joint_error_rate: OVector<T, J>,
    /// Joint sliding variables `s = Φ̇ + KΦ` (eq. (40)), rad/s.
    pub joint_surface: OVector<T, J>,
    /// The LOS heading reference `θ_ref` with derivatives and the path frame.
    pub heading: HeadingReference<T>,
    /// Head-angle error `θ̃ = θ_ref − θ_N`, wrapped to `[−π, π)`, rad.
    pub head_error: T,
    /// `θ̃̇`, rad/s.
    pub head_error_rate: T,
    /// Head sliding variable `s_θ = θ̃̇ + Λθ̃` (eq. (52)), rad/s.
    pub head_surface: T,
    /// The joint offset `(φ_o, φ̇_o)` this output was computed with: the compensator's state,
    /// or the PD law's heading offset.
    pub compensator: Compensator<T>,
    /// The integral LOS state `e_int` this output was computed with, s.
    pub los_integral: T,
    /// The compensator input `φ̈_o` (eq. (57)), rad/s² (0 for the PD law, which has none).
    pub phi_o_ddot: T,
    /// `Σβ_i` of the nominal model, the divisor of eq. (57).
    pub beta_sum: T,
    /// The viscous friction `(ĉ_t, ĉ_n)` the law used, N s/m: the estimate with
    /// `controller.adaptation = "friction"`, else `nominal_friction` (zero for a controller
    /// whose model swims).
    pub friction_estimate: Vector2<T>,
}

impl<T: Scalar + Copy, const J: usize> Copy for ControlOutput<Const<J>, T> {}

impl<T: Real, J: Dim> ControlOutput<J, T>
where
    DefaultAllocator: Allocator<J>,
{
    /// What the closed loop integrates of this output.
    pub(crate) fn into_action(self) -> ControlAction<J, T> {
        ControlAction {
            torques: self.torques,
            torque_limited: self.torque_limited,
            phi_o_ddot: self.phi_o_ddot,
            integral_rate: self.heading.integral_rate,
        }
    }
}

/// The part of a [`ControlOutput`] a closed loop integrates: the torques on the plant and the
/// rates of the controller's states.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ControlAction<J: Dim, T: Scalar = f64>
where
    DefaultAllocator: Allocator<J>,
{
    /// Joint torques `ψ`, N m.
    pub(crate) torques: OVector<T, J>,
    /// `true` when `torque_limit` clipped at least one of the torques.
    pub(crate) torque_limited: bool,
    /// The compensator input `φ̈_o`, rad/s².
    pub(crate) phi_o_ddot: T,
    /// `ė_int`, the integral LOS state's rate.
    pub(crate) integral_rate: T,
}
