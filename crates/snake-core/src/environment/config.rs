//! The learning environment's configuration document (`environment` in Python, the keyword
//! arguments of the Gymnasium classes): the action, the control period, the episode's limits,
//! the initial-condition ranges, the action bounds and the reward's weights; validated here.

use crate::error::SnakeError;
use crate::validate::{check_finite, check_non_negative, check_positive};
use core::f64::consts::PI;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// What the policy's action sets, once per control period (`environment.action`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum ActionMode {
    /// `[φ_o]`, rad (the default): the joint offset that steers the robot; the scenario's joint
    /// law (the paper's sliding mode by default) tracks the gait `S + φ_o`. The offset moves
    /// linearly from the previous step's value to the new one over the period (`φ̇_o` the
    /// slope, `φ̈_o = 0`), so the joint references stay continuous. Bounds
    /// `±environment.offset_bound` (default `2α`, twice the scenario's gait amplitude). The
    /// policy learns the head-angle loop only (but an offset that swings with the gait changes
    /// the gait: bound it tighter for a steering-only task).
    #[default]
    Offset,
    /// `[φ_o, α, ω]` (rad, rad, rad/s): the offset as in `offset`, and the gait's amplitude
    /// and frequency, held over the period; the gait's phase `∫ω dt` is continuous. Bounds
    /// `±environment.offset_bound`, `[0, 2α]`, `[0, 2ω]` of the scenario's gait.
    Gait,
    /// The `N − 1` joint torques `ψ`, N m, held over the period. Bounds
    /// `±environment.torque_bound`.
    Torque,
    /// No action (an empty vector): the scenario's own controller steers (the paper's
    /// compensator and line-of-sight guidance), exactly as `simulate` runs it: the baseline a
    /// learned policy is compared with on the same reward.
    None,
}

impl ActionMode {
    /// The number of action components for a robot with `joints` joints.
    pub const fn dimension(&self, joints: usize) -> usize {
        match self {
            Self::Offset => 1,
            Self::Gait => 3,
            Self::Torque => joints,
            Self::None => 0,
        }
    }
}

/// The weights of the reward (`environment.reward`), each finite and `>= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct RewardWeights {
    /// `w_p`, per metre of progress `Δs` along the path. Default 10.
    pub progress: f64,
    /// `w_e`, per m² s of squared cross-track error `∫e² dt`. Default 1.
    pub cross_track: f64,
    /// `w_E`, per joule of joint work `∫Σ|ψ_i φ̇_i| dt`. Default 0.1.
    pub energy: f64,
    /// `w_T`, subtracted once on the step that terminates the episode (divergence, or the
    /// robot leaving the corridor), so that ending an episode early never pays. Default 10.
    pub termination: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self {
            progress: 10.0,
            cross_track: 1.0,
            energy: 0.1,
            termination: 10.0,
        }
    }
}

/// How an [`Environment`](super::Environment) runs (`environment.*`); every field has a default.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct EnvironmentConfig {
    /// What the action sets: `offset` (default), `gait`, `torque` or `none`.
    pub action: ActionMode,
    /// Time one step advances, s, `> 0`; integrated in RK4 steps of about the scenario's
    /// `simulation.integrator.rk4.step` (the period divided into a whole number of them).
    /// Default 0.05.
    pub control_period: f64,
    /// Robot time after which an episode is truncated, s, `> 0`. Default 60.
    pub time_limit: f64,
    /// The episode terminates when the centre of mass is farther than this from the path
    /// (`|e|`, m, `> 0`). Default 2.
    pub corridor: f64,
    /// The range `[low, high]` (m) a reset draws the initial cross-track offset from (the
    /// centre of mass this far to the left of the path's start, looking along the path).
    /// Default `[−0.5, 0.5]`.
    pub initial_offset: [f64; 2],
    /// The range `[low, high]` (rad) a reset draws the initial heading from, relative to the
    /// path's course at its start (the robot straight, every link at that angle). Default
    /// `[−π/6, π/6]`.
    pub initial_heading: [f64; 2],
    /// The bound of the offset in the `offset` and `gait` actions, rad, `> 0`. Default: twice
    /// the scenario's gait amplitude `2α`.
    pub offset_bound: Option<f64>,
    /// The bound of the `torque` action, N m, `> 0`. Default: the scenario's
    /// `controller.joint_control.torque_limit`, or 1 without one.
    pub torque_bound: Option<f64>,
    /// The reward's weights.
    pub reward: RewardWeights,
}

impl Default for EnvironmentConfig {
    fn default() -> Self {
        Self {
            action: ActionMode::default(),
            control_period: 0.05,
            time_limit: 60.0,
            corridor: 2.0,
            initial_offset: [-0.5, 0.5],
            // π/6 as `PI / 6.0`, one ulp below `FRAC_PI_6`: the range the Gymnasium classes
            // have always drawn headings from (`np.pi / 6`), so their episodes keep their bits.
            initial_heading: [-PI / 6.0, PI / 6.0],
            offset_bound: None,
            torque_bound: None,
            reward: RewardWeights::default(),
        }
    }
}

impl EnvironmentConfig {
    /// Checks every field; errors name `environment.<field>`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("environment.control_period", self.control_period)?;
        check_positive("environment.time_limit", self.time_limit)?;
        check_positive("environment.corridor", self.corridor)?;
        check_range("environment.initial_offset", self.initial_offset)?;
        check_range("environment.initial_heading", self.initial_heading)?;
        if let Some(bound) = self.offset_bound {
            check_positive("environment.offset_bound", bound)?;
        }
        if let Some(bound) = self.torque_bound {
            check_positive("environment.torque_bound", bound)?;
        }
        let w = &self.reward;
        check_non_negative("environment.reward.progress", w.progress)?;
        check_non_negative("environment.reward.cross_track", w.cross_track)?;
        check_non_negative("environment.reward.energy", w.energy)?;
        check_non_negative("environment.reward.termination", w.termination)
    }
}

/// `Ok` if `[low, high]` is finite with `low <= high`.
fn check_range(field: &'static str, [low, high]: [f64; 2]) -> Result<(), SnakeError> {
    check_finite(field, low)?;
    check_finite(field, high)?;
    if low > high {
        return Err(SnakeError::invalid(
            field,
            low,
            "is [low, high]: low must not exceed high",
        ));
    }
    Ok(())
}
