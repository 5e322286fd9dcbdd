//! Which control law turns the gait and the heading reference into joint torques: the paper's
//! sliding-mode controller, or one of two baselines that isolate what it adds (docs/model.md §8).
//!
//! Each law's terms are in its file (`sliding_mode`, `linear`, `pd`); this module holds the
//! document ([`ControlLaw`]) and how the controller composes a law (`Composition`): a
//! model-based law (the partial feedback linearisation of a commanded joint acceleration and
//! the head-angle compensator, with the law's joint and head feedback terms) or a model-free
//! one. Every `match` on a law is exhaustive: a new law is a compile error at each place that
//! must decide what it does.

pub(crate) mod linear;
pub(crate) mod pd;
pub(crate) mod sliding_mode;

use crate::control::switching::Switching;
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_non_negative, check_positive};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The control law (`controller.law`). Every law follows the same gait and the same guidance
/// (`controller.gait`, `controller.guidance`) and respects `joint_control.torque_limit`.
///
/// The baselines' default gains were tuned on the controller's own (nominal) ground with the
/// paper's scenario otherwise, by `examples/tune_baselines.py`: no larger peak torque than the
/// sliding mode's there, and among those gains the ones that reach the path first (then the
/// smallest steady joint error, then the larger gains).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum ControlLaw {
    /// The paper's controller (the default): partial feedback linearisation on the nominal
    /// model, sliding-mode joint tracking `ϑ = q̈_ref + KΦ̇ + γσ(s)` (eq. (44)) and the
    /// sliding-mode head-angle compensator (eq. (57)).
    #[default]
    SlidingMode,
    /// The paper's structure with linear feedback in place of both sliding-mode terms:
    /// `γσ(s)` becomes `k_s s` and `γ_θσ(s_θ)` becomes `k_θ s_θ`, so that on the nominal model
    /// the surfaces decay like `e^{−k t}` instead of reaching zero in finite time. What the
    /// sliding mode adds is the difference between this law and `sliding_mode`. `"linear"`
    /// alone means the default gains.
    Linear {
        /// `k_s`, 1/s, `> 0`: the joint surfaces' decay rate. Default 50.
        #[cfg_attr(feature = "serde", serde(default = "ControlLaw::default_joint_gain"))]
        joint_gain: f64,
        /// `k_θ`, 1/s, `> 0`: the head surface's decay rate. Default 10.
        #[cfg_attr(feature = "serde", serde(default = "ControlLaw::default_head_gain"))]
        head_gain: f64,
    },
    /// The model-free baseline of Liljebäck et al. (*Snake Robots*, 2013, path following): PD joint
    /// control `ψ = k_p (φ_ref − φ) + k_d (φ̇_ref − φ̇)` of `φ_ref = S + φ_o`, with the heading
    /// steered by a proportional offset `φ_o = −k_φ (θ_ref − θ̄)` on the *mean link angle*
    /// `θ̄ = Σθ_i/N` (the robot's average heading, which does not swing with the gait as the
    /// head does), `φ̇_o = −k_φ (θ̇_ref − mean θ̇)`; the minus sign because a positive offset
    /// (`φ_i = θ_i − θ_{i+1} > 0`) turns the robot clockwise. No model, no compensator state:
    /// `controller.nominal_friction`, `joint_control.k`/`gamma` and `head_control` are unused.
    /// `"pd"` alone means the default gains.
    Pd {
        /// `k_p`, N m/rad, `> 0`. Default 0.5.
        #[cfg_attr(feature = "serde", serde(default = "ControlLaw::default_kp"))]
        kp: f64,
        /// `k_d`, N m s/rad, `>= 0`. Default 0.01.
        #[cfg_attr(feature = "serde", serde(default = "ControlLaw::default_kd"))]
        kd: f64,
        /// `k_φ`, rad/rad, `>= 0`: joint offset per radian of heading error. Default 0.1.
        #[cfg_attr(feature = "serde", serde(default = "ControlLaw::default_heading_gain"))]
        heading_gain: f64,
    },
}

impl ControlLaw {
    /// The default `k_s` of the linear law, 1/s.
    pub const fn default_joint_gain() -> f64 {
        50.0
    }
    /// The default `k_θ` of the linear law, 1/s.
    pub const fn default_head_gain() -> f64 {
        10.0
    }
    /// The default `k_p` of the PD law, N m/rad.
    pub const fn default_kp() -> f64 {
        0.5
    }
    /// The default `k_d` of the PD law, N m s/rad.
    pub const fn default_kd() -> f64 {
        0.01
    }
    /// The default `k_φ` of the PD law, rad/rad.
    pub const fn default_heading_gain() -> f64 {
        0.1
    }

    /// The linear law with its default gains.
    pub const fn linear() -> Self {
        Self::Linear {
            joint_gain: Self::default_joint_gain(),
            head_gain: Self::default_head_gain(),
        }
    }

    /// The PD law with its default gains.
    pub const fn pd() -> Self {
        Self::Pd {
            kp: Self::default_kp(),
            kd: Self::default_kd(),
            heading_gain: Self::default_heading_gain(),
        }
    }

    /// `true` for the laws that use `controller.switching` (only the sliding mode does).
    pub const fn uses_switching(&self) -> bool {
        matches!(self, Self::SlidingMode)
    }

    /// Checks the gains; errors name `controller.law.<law>.<gain>`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        match *self {
            Self::SlidingMode => Ok(()),
            Self::Linear {
                joint_gain,
                head_gain,
            } => {
                check_positive("controller.law.linear.joint_gain", joint_gain)?;
                check_positive("controller.law.linear.head_gain", head_gain)
            }
            Self::Pd {
                kp,
                kd,
                heading_gain,
            } => {
                check_positive("controller.law.pd.kp", kp)?;
                check_non_negative("controller.law.pd.kd", kd)?;
                check_non_negative("controller.law.pd.heading_gain", heading_gain)
            }
        }
    }
}

/// How the controller composes a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Composition {
    /// The paper's structure: the PFL of `ϑ = S̈ + KΦ̇ + (joint feedback) + φ̈_o` on the
    /// nominal model, `φ̈_o` from the head-angle compensator (eq. (57)) with the head feedback.
    ModelBased(Feedback),
    /// PD joint control with the offset steered by the mean link angle ([`pd`]).
    ModelFree {
        /// `k_p`, N m/rad.
        kp: f64,
        /// `k_d`, N m s/rad.
        kd: f64,
        /// `k_φ`, rad/rad.
        heading_gain: f64,
    },
}

/// The feedback terms of a model-based law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Feedback {
    /// [`sliding_mode`]: `γσ(s)` and `γ_θσ(s_θ)`.
    SlidingMode,
    /// [`linear`]: `k_s s` and `k_θ s_θ`.
    Linear {
        /// `k_s`, 1/s.
        joint_gain: f64,
        /// `k_θ`, 1/s.
        head_gain: f64,
    },
}

impl ControlLaw {
    /// `true` for the laws that linearise a model of the robot (`sliding_mode`, `linear`).
    pub const fn is_model_based(&self) -> bool {
        matches!(self.composition(), Composition::ModelBased(_))
    }

    /// How the controller composes this law.
    #[inline(always)]
    pub(crate) const fn composition(&self) -> Composition {
        match *self {
            Self::SlidingMode => Composition::ModelBased(Feedback::SlidingMode),
            Self::Linear {
                joint_gain,
                head_gain,
            } => Composition::ModelBased(Feedback::Linear {
                joint_gain,
                head_gain,
            }),
            Self::Pd {
                kp,
                kd,
                heading_gain,
            } => Composition::ModelFree {
                kp,
                kd,
                heading_gain,
            },
        }
    }
}

impl Feedback {
    /// The joint feedback term of `ϑ`: `gamma` the switching gains `γ_i`, `surface` the joint
    /// sliding variables.
    #[inline(always)]
    pub(crate) fn joint<T: Real, J: Dim>(
        &self,
        gamma: &OVector<T, J>,
        switching: &Switching,
        surface: &OVector<T, J>,
    ) -> OVector<T, J>
    where
        DefaultAllocator: Allocator<J>,
    {
        match *self {
            Self::SlidingMode => sliding_mode::joint_feedback(gamma, switching, surface),
            Self::Linear { joint_gain, .. } => linear::joint_feedback(joint_gain, surface),
        }
    }

    /// The head feedback term of the compensator: `gamma_theta` the switching gain `γ_θ`,
    /// `surface` the head surface `s_θ`.
    #[inline(always)]
    pub(crate) fn head<T: Real>(&self, gamma_theta: f64, switching: &Switching, surface: T) -> T {
        match *self {
            Self::SlidingMode => sliding_mode::head_feedback(gamma_theta, switching, surface),
            Self::Linear { head_gain, .. } => linear::head_feedback(head_gain, surface),
        }
    }
}
