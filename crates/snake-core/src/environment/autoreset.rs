//! Gymnasium's autoreset, for environments stepped together as a vector: an episode that ends
//! starts again from a start the caller chose beforehand ([`AutoResetting::set_next_start`]),
//! either in the next step, whose action is then ignored ([`AutoReset::NextStep`], Gymnasium's
//! default), or in the step that ends it, its last observation kept aside
//! ([`AutoReset::SameStep`]).

use super::{EnvironmentOf, Observation, Termination};
use crate::error::SnakeError;
use crate::links::Links;
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::ModelStorage;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim};

/// When an ended episode starts again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AutoReset {
    /// In the step after the one that ended it (its action ignored, reward 0).
    #[default]
    NextStep,
    /// In the step that ends it: the step returns the new episode's first observation and the
    /// ended one's last as [`AutoStep::final_observation`].
    SameStep,
}

/// What one step of an [`AutoResetting`] environment returns.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoStep<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The observation after the step (the new episode's first when it reset).
    pub observation: Observation<J>,
    /// The step's reward (0 for a next-step reset).
    pub reward: f64,
    /// `Some` when the episode terminated in this step, with the reason.
    pub termination: Option<Termination>,
    /// `true` when the episode reached `environment.time_limit` in this step.
    pub truncated: bool,
    /// `true` when the environment reset in this step.
    pub reset: bool,
    /// With [`AutoReset::SameStep`], the last observation of the episode that ended.
    pub final_observation: Option<Observation<J>>,
}

impl<const J: usize> Copy for AutoStep<Const<J>> {}

/// An [`EnvironmentOf`] that starts a new episode when one ends (see the module
/// documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct AutoResettingOf<N: Links, J: Links, D: Dim, W = NoLoads>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    environment: EnvironmentOf<N, J, D, W>,
    mode: AutoReset,
    /// `true` when the episode ended in the last step and has not started again.
    ended: bool,
    /// The `(offset, heading)` the next automatic reset starts from (m, rad).
    next_start: (f64, f64),
}

/// [`AutoResettingOf`] of a robot of `N` links fixed at compile time: a plain value.
pub type AutoResetting<const N: usize, const J: usize, const D: usize, W = NoLoads> =
    AutoResettingOf<Const<N>, Const<J>, Const<D>, W>;

impl<const N: usize, const J: usize, const D: usize, W: Copy> Copy for AutoResetting<N, J, D, W> {}

impl<N: Links, J: Links, D: Dim, W: LinkForceModel<N>> AutoResettingOf<N, J, D, W>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// `environment`, resetting as `mode` says; the first automatic reset starts on the path's
    /// start, on its course, unless [`Self::set_next_start`] says otherwise.
    pub const fn new(environment: EnvironmentOf<N, J, D, W>, mode: AutoReset) -> Self {
        Self {
            environment,
            mode,
            ended: false,
            next_start: (0.0, 0.0),
        }
    }

    /// The environment.
    pub const fn environment(&self) -> &EnvironmentOf<N, J, D, W> {
        &self.environment
    }

    /// Starts an episode now ([`EnvironmentOf::reset`]), whatever the last step did.
    pub fn reset(&mut self, offset: f64, heading: f64) -> Result<Observation<J>, SnakeError> {
        self.ended = false;
        self.environment.reset(offset, heading)
    }

    /// Where the next automatic reset starts: `offset` m to the left of the path's start,
    /// `heading` rad from its course.
    pub const fn set_next_start(&mut self, offset: f64, heading: f64) {
        self.next_start = (offset, heading);
    }

    /// One step under `action` ([`EnvironmentOf::step`]), or the reset of an episode that ended
    /// in the previous step ([`AutoReset::NextStep`]); with [`AutoReset::SameStep`] an episode
    /// that ends in this step resets at once.
    pub fn step(&mut self, action: &[f64]) -> Result<AutoStep<J>, SnakeError> {
        let (offset, heading) = self.next_start;
        if self.ended {
            self.ended = false;
            return Ok(AutoStep {
                observation: self.environment.reset(offset, heading)?,
                reward: 0.0,
                termination: None,
                truncated: false,
                reset: true,
                final_observation: None,
            });
        }
        let step = self.environment.step(action)?;
        let ended = step.termination.is_some() || step.truncated;
        let mut out = AutoStep {
            observation: step.observation,
            reward: step.reward,
            termination: step.termination,
            truncated: step.truncated,
            reset: false,
            final_observation: None,
        };
        if ended {
            match self.mode {
                AutoReset::NextStep => self.ended = true,
                AutoReset::SameStep => {
                    out.final_observation = Some(out.observation.clone());
                    out.observation = self.environment.reset(offset, heading)?;
                    out.reset = true;
                }
            }
        }
        Ok(out)
    }
}
