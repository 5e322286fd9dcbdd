//! Lateral undulation (paper eq. (37), (50)), and the eel-like gait of the swimming papers.

use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_finite, check_positive};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, Scalar, U1};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The serpenoid gait `S_i(t) = α g_i sin(ωt + (i − 1)δ)`, with the envelope `g_i` (1 for
/// lateral undulation); the joint references are `φ_ref,i = S_i + φ_o` with the compensator's
/// offset `φ_o`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Gait {
    /// Amplitude `α` of the joint motion, rad, `> 0`. Default π/6.
    pub amplitude: f64,
    /// Angular frequency `ω`, rad/s, `> 0`. Default 80π/180 = 4π/9 ≈ 1.396 rad/s (80°/s).
    pub frequency: f64,
    /// Phase shift `δ` between consecutive joints, rad, finite. Default 2π/3.
    pub phase_shift: f64,
    /// How the amplitude varies along the body: `lateral` (default, the same `α` at every
    /// joint, the paper's gait) or `eel` (growing towards the tail).
    pub envelope: Envelope,
}

/// The amplitude envelope `g_i` of a gait along the body, joint `i = 1 … N − 1` counted from
/// the tail (`controller.gait.envelope`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Envelope {
    /// `g_i = 1`: lateral undulation, every joint swings by `α` (the paper's gait, eq. (37)).
    #[default]
    Lateral,
    /// `g_i = (N − i)/(N + 1)`: eel-like motion, the swing growing linearly from the head
    /// towards the tail (Kelasidi et al., IEEE Robotics & Automation Magazine 23(1), 2016,
    /// eq. (13)); the swimming papers' gait.
    Eel,
}

impl Envelope {
    /// `g_i` of joint `joint` (0-based from the tail, `i = joint + 1`) of `joints = N − 1`.
    pub fn factor(self, joint: usize, joints: usize) -> f64 {
        match self {
            Self::Lateral => 1.0,
            Self::Eel => (joints - joint) as f64 / (joints + 2) as f64,
        }
    }
}

impl Default for Gait {
    /// The paper's gait, [`Gait::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// The sinusoidal part of the joint references and its first two time derivatives, each of
/// length `N − 1`: `S` (rad), `Ṡ` (rad/s), `S̈` (rad/s²) (`α` stands for `α g_i` with an
/// envelope).
#[derive(Debug, Clone, PartialEq)]
pub struct GaitReference<J: Dim, T: Scalar = f64>
where
    DefaultAllocator: Allocator<J>,
{
    /// `S_i = α sin(ωt + (i − 1)δ)`.
    pub s: OVector<T, J>,
    /// `Ṡ_i = αω cos(ωt + (i − 1)δ)`.
    pub s_dot: OVector<T, J>,
    /// `S̈_i = −αω² sin(ωt + (i − 1)δ)`.
    pub s_ddot: OVector<T, J>,
}

impl<T: Scalar + Copy, const J: usize> Copy for GaitReference<Const<J>, T> {}

impl Gait {
    /// The paper's gait (§VI): `α = π/6`, `ω = 80π/180 = 4π/9 rad/s`, `δ = 2π/3`, lateral
    /// undulation.
    pub const fn paper() -> Self {
        Self {
            amplitude: core::f64::consts::FRAC_PI_6,
            frequency: 80.0 * core::f64::consts::PI / 180.0,
            phase_shift: 2.0 * core::f64::consts::FRAC_PI_3,
            envelope: Envelope::Lateral,
        }
    }

    /// Checks the fields; errors name `controller.gait.<field>`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("controller.gait.amplitude", self.amplitude)?;
        check_positive("controller.gait.frequency", self.frequency)?;
        check_finite("controller.gait.phase_shift", self.phase_shift)
    }

    /// `S`, `Ṡ`, `S̈` at time `t` (s) for `joints` joints (`Const::<3>` for a fixed `N = 4`,
    /// `Dyn(n)` for any). Two `sincos` whatever the length: joint `i + 1`'s phase is joint
    /// `i`'s turned by `δ` (angle addition), which drifts by a few ulps per joint.
    pub fn reference<J: Dim>(&self, joints: J, t: f64) -> GaitReference<J>
    where
        DefaultAllocator: Allocator<J>,
    {
        self.reference_at_phase(joints, self.frequency * t)
    }

    /// `S`, `Ṡ`, `S̈` when the first joint's phase is `phase` (rad; `ωt` for [`Gait::reference`]):
    /// for a gait whose frequency changes in time, where the phase is `∫ω dt`.
    pub fn reference_at_phase<J: Dim>(&self, joints: J, phase: f64) -> GaitReference<J>
    where
        DefaultAllocator: Allocator<J>,
    {
        self.reference_turning(joints, phase, &self.phase_step())
    }

    /// The turn by the phase shift `δ` between consecutive joints: constant for a gait, so a
    /// controller computes it once rather than at every evaluation (in `f64`, then rounded to
    /// the scalar).
    pub(crate) fn phase_step<T: Real>(&self) -> PhaseStep<T> {
        let (sin, cos) = libm::sincos(self.phase_shift);
        PhaseStep {
            sin: T::of(sin),
            cos: T::of(cos),
        }
    }

    /// [`Gait::reference_at_phase`] in any scalar, with the turn by `δ` given
    /// (`self.phase_step()`): one `sincos` whatever `J`.
    #[inline(always)]
    pub(crate) fn reference_turning<T: Real, J: Dim>(
        &self,
        joints: J,
        phase: T,
        step: &PhaseStep<T>,
    ) -> GaitReference<J, T>
    where
        DefaultAllocator: Allocator<J>,
    {
        match self.envelope {
            // The paper's gait keeps its arithmetic (no factor of one per joint) and its code.
            Envelope::Lateral => {
                let alpha = T::of(self.amplitude);
                self.swing(joints, phase, step, |_| alpha)
            }
            Envelope::Eel => self.eel_reference(joints, phase, step),
        }
    }

    /// [`Gait::reference_turning`] of the eel-like envelope; out of line.
    #[inline(never)]
    fn eel_reference<T: Real, J: Dim>(
        &self,
        joints: J,
        phase: T,
        step: &PhaseStep<T>,
    ) -> GaitReference<J, T>
    where
        DefaultAllocator: Allocator<J>,
    {
        let alpha = T::of(self.amplitude);
        let count = joints.value();
        self.swing(joints, phase, step, |joint| {
            alpha * T::of(Envelope::Eel.factor(joint, count))
        })
    }

    /// `S`, `Ṡ`, `S̈` with the amplitude `amplitude(joint)` of each joint (0-based).
    #[inline(always)]
    fn swing<T: Real, J: Dim>(
        &self,
        joints: J,
        phase: T,
        step: &PhaseStep<T>,
        amplitude: impl Fn(usize) -> T,
    ) -> GaitReference<J, T>
    where
        DefaultAllocator: Allocator<J>,
    {
        let omega = T::of(self.frequency);
        let (mut sin, mut cos) = Real::sincos(phase);
        let mut out = GaitReference {
            s: OVector::zeros_generic(joints, U1),
            s_dot: OVector::zeros_generic(joints, U1),
            s_ddot: OVector::zeros_generic(joints, U1),
        };
        for i in 0..joints.value() {
            let alpha = amplitude(i);
            out.s[i] = alpha * sin;
            out.s_dot[i] = alpha * omega * cos;
            out.s_ddot[i] = -alpha * omega * omega * sin;
            (sin, cos) = (
                sin * step.cos + cos * step.sin,
                cos * step.cos - sin * step.sin,
            );
        }
        out
    }
}

/// `(sin δ, cos δ)` of a gait's phase shift `δ` (see [`Gait::phase_step`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PhaseStep<T = f64> {
    sin: T,
    cos: T,
}
