//! A path-following task for learning controllers (the core of the Python package's Gymnasium
//! environment, `snakepf_rs.gym`): a scenario's robot, ground and path, advanced one control
//! period per action, with an observation, a reward and the end of an episode. The fixed-size
//! environment allocates nothing (a vector of environments is a plain array of them); the
//! run-time-sized one holds its vectors on the heap.
//!
//! One [`Environment::step`] integrates the closed loop over `environment.control_period` with
//! the scenario's RK4 step (continuous control, as `simulate`), the action held over the period
//! as [`ActionMode`] says. The reward of a step is
//! `w_p Δs − w_e ∫e² dt − w_E ∫Σ|ψ_i φ̇_i| dt` ([`RewardWeights`]), minus `w_T` on the step that
//! terminates the episode.

mod autoreset;
mod config;
mod observation;

pub use autoreset::{AutoReset, AutoResetting, AutoResettingOf, AutoStep};
pub use config::{ActionMode, EnvironmentConfig, RewardWeights};
pub use observation::Observation;

use crate::closed_loop::{
    GaitMemo, GroundSchedule, LoopState, check_state, fitted_steps, in_time, live_rate,
};
use crate::control::ControllerOf;
use crate::control::{Compensator, Gait, GaitReference, PathFrame, PathProgress};
use crate::error::SnakeError;
use crate::integrate::{MechanicalState, rk4_step};
use crate::links::Links;
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::{Model, ModelStorage};
use crate::scenario::{ControlMode, Integrator, ScenarioOf, ValidScenarioOf};
use crate::validate::ensure_finite;
use crate::validate::{check_finite, check_non_negative};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, U1, Vector2};

/// The unweighted terms of one step's reward.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms {
    /// Progress along the path `Δs`, m.
    pub progress: f64,
    /// `∫e² dt` over the step, m² s (rectangle rule on the RK4 steps).
    pub cross_track: f64,
    /// Joint work `∫Σ|ψ_i φ̇_i| dt` over the step, J (rectangle rule on the RK4 steps).
    pub energy: f64,
}

/// Why an episode terminated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Termination {
    /// The simulation failed (diverged, or the law's compensator became singular); the state
    /// is the last one before the failure.
    Failed(SnakeError),
    /// The centre of mass left the corridor around the path: `|e| > environment.corridor`.
    LeftCorridor {
        /// The cross-track error, m.
        cross_track: f64,
    },
}

impl core::fmt::Display for Termination {
    /// Why the episode ended, as a user reads it.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Failed(error) => write!(f, "{error}"),
            Self::LeftCorridor { cross_track } => write!(
                f,
                "left the corridor: cross-track error {cross_track} m is beyond environment.corridor"
            ),
        }
    }
}

/// What one step returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The observation after the step.
    pub observation: Observation<J>,
    /// The weighted reward.
    pub reward: f64,
    /// Its terms.
    pub terms: RewardTerms,
    /// `Some` when the episode terminated in this step, with the reason.
    pub termination: Option<Termination>,
    /// `true` when the episode reached `environment.time_limit` in this step.
    pub truncated: bool,
}

impl<const J: usize> Copy for Transition<Const<J>> {}

/// Everything that changes during an episode: with the scenario and the configuration, it
/// determines the environment (for saving and restoring one). `D = N + 2`, `Const<D>` or `Dyn`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentState<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Steps taken since the reset; the time is `steps · control_period`.
    pub steps: u64,
    /// The closed-loop state (the compensator and `e_int` evolve in the `none` mode only).
    pub state: LoopState<D>,
    /// The tracked projection on the path.
    pub progress: PathProgress,
    /// The joint offset commanded by the last action (`offset`, `gait`), rad.
    pub offset: f64,
    /// The gait in force (`gait` mode: the last action's amplitude and frequency).
    pub gait: Gait,
    /// The first joint's gait phase at the current time (`gait` mode), rad.
    pub phase: f64,
}

impl<const D: usize> Copy for EnvironmentState<Const<D>> {}

/// A scenario's robot on its ground, following its path, one control period per
/// [`EnvironmentOf::step`] (see the module documentation); `W` is the world's loads on the links
/// beyond the ground ([`LinkForceModel`]: a fluid, contacts), none by default. The lengths
/// `N`, `J = N − 1`, `D = N + 2` are `Const` (the fixed-size [`Environment`], a plain value)
/// or `Dyn` ([`DynEnvironment`], any number of links, with `alloc`).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentOf<N: Links, J: Links, D: Dim, W = NoLoads>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    scenario: ValidScenarioOf<N, J, D>,
    world: W,
    config: EnvironmentConfig,
    controller: ControllerOf<N, J, D>,
    /// The plant on the ground in force at the current time.
    plant: Model<N, J, D>,
    episode: EnvironmentState<D>,
    /// The path frame of the current state (zero path acceleration).
    frame: PathFrame,
    /// The nominal RK4 step, s.
    step: f64,
}

/// The environment of a robot of `N` links fixed at compile time (`J = N − 1`, `D = N + 2`):
/// no allocation, so a vector of environments is a plain array of these.
pub type Environment<const N: usize, const J: usize, const D: usize, W = NoLoads> =
    EnvironmentOf<Const<N>, Const<J>, Const<D>, W>;

/// The environment of a robot whose number of links is chosen at run time (`robot.n_links`).
#[cfg(feature = "alloc")]
pub type DynEnvironment<W = NoLoads> =
    EnvironmentOf<nalgebra::Dyn, nalgebra::Dyn, nalgebra::Dyn, W>;

impl<const N: usize, const J: usize, const D: usize, W: Copy> Copy for Environment<N, J, D, W> {}

/// What holds over one control period.
enum Hold<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The scenario's controller.
    Controller,
    /// The joint law tracks `gait` (the scenario's phase shift; at phase `phase + ω(t − start)`,
    /// or `ωt` when `phase` is `None`) with the offset moving linearly from `from` to `to`.
    Joints {
        from: f64,
        to: f64,
        gait: Gait,
        phase: Option<f64>,
    },
    /// Joint torques.
    Torques(OVector<f64, J>),
}

impl<N: Links, J: Links, D: Dim> EnvironmentOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The environment of `scenario` (its robot, ground and ground changes, controller, path,
    /// limits and RK4 step; its `simulation.duration` and `output_interval` are unused), at the
    /// scenario's initial state. The scenario must use continuous control and RK4.
    pub fn new(
        scenario: ScenarioOf<N, J, D>,
        config: EnvironmentConfig,
    ) -> Result<Self, SnakeError> {
        Self::new_in(scenario, config, NoLoads)
    }
}

impl<N: Links, J: Links, D: Dim, W: LinkForceModel<N>> EnvironmentOf<N, J, D, W>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// [`EnvironmentOf::new`] in a world: `world`'s wrenches and added inertia act on the links
    /// besides the ground, in every mode (as in [`simulate_in`](crate::simulate_in)).
    pub fn new_in(
        scenario: ScenarioOf<N, J, D>,
        config: EnvironmentConfig,
        world: W,
    ) -> Result<Self, SnakeError> {
        let valid = scenario.validated()?;
        config.validate()?;
        let scenario = valid.scenario();
        let step = match scenario.simulation.integrator {
            Integrator::Rk4 { step } => step,
            Integrator::DormandPrince { .. } => {
                return Err(SnakeError::invalid_choice(
                    "simulation.integrator",
                    "an environment integrates with rk4 (its control period in fixed steps)",
                ));
            }
        };
        if scenario.simulation.control != ControlMode::Continuous {
            return Err(SnakeError::invalid_choice(
                "simulation.control",
                "an environment runs the joint law in continuous control (the policy is the \
                 sampled part, at environment.control_period)",
            ));
        }
        let controller = valid.controller();
        let plant = valid.plant();
        let initial = MechanicalState {
            q: scenario.initial.q.clone(),
            qd: scenario.initial.qd.clone(),
        };
        let gait = scenario.controller.gait;
        let friction = controller.fresh_friction_estimate(&initial.q, &initial.qd);
        let mut environment = Self {
            scenario: valid,
            world,
            config,
            controller,
            plant,
            episode: EnvironmentState {
                steps: 0,
                state: LoopState {
                    plant: initial.clone(),
                    compensator: Compensator::default(),
                    los_integral: None,
                    friction,
                },
                progress: PathProgress::default(),
                offset: 0.0,
                gait,
                phase: 0.0,
            },
            frame: PathFrame::default(),
            step,
        };
        environment.reset_to(&initial)?;
        Ok(environment)
    }

    /// The scenario.
    pub const fn scenario(&self) -> &ScenarioOf<N, J, D> {
        self.scenario.scenario()
    }

    /// The configuration.
    pub const fn config(&self) -> &EnvironmentConfig {
        &self.config
    }

    /// The world's loads on the links (obstacles, a disturbance; [`NoLoads`] for none).
    pub const fn world(&self) -> &W {
        &self.world
    }

    /// The episode's state.
    pub const fn state(&self) -> &EnvironmentState<D> {
        &self.episode
    }

    /// The time since the reset, s.
    pub fn time(&self) -> f64 {
        self.episode.steps as f64 * self.config.control_period
    }

    /// The path frame of the current state (its `along_track`, `cross_track` …).
    pub const fn frame(&self) -> &PathFrame {
        &self.frame
    }

    /// The bounds `(low, high)` of action component `index` (see [`ActionMode`]), `None`
    /// beyond the action's dimension.
    pub fn action_bound(&self, index: usize) -> Option<(f64, f64)> {
        let gait = &self.scenario().controller.gait;
        let offset = self.config.offset_bound.unwrap_or(2.0 * gait.amplitude);
        match (self.config.action, index) {
            (ActionMode::Offset | ActionMode::Gait, 0) => Some((-offset, offset)),
            (ActionMode::Gait, 1) => Some((0.0, 2.0 * gait.amplitude)),
            (ActionMode::Gait, 2) => Some((0.0, 2.0 * gait.frequency)),
            (ActionMode::Torque, i) if i < self.plant.joints().value() => {
                let bound = self.torque_bound();
                Some((-bound, bound))
            }
            _ => None,
        }
    }

    /// The torque action's bound, N m: `environment.torque_bound`, else the scenario's torque
    /// limit, else 1.
    pub fn torque_bound(&self) -> f64 {
        self.config
            .torque_bound
            .or(self.scenario().controller.joint_control.torque_limit)
            .unwrap_or(1.0)
    }

    /// Starts an episode with the robot at rest and straight, its centre of mass `offset` m to
    /// the left of the path's start (looking along the path), every link at `heading` rad from
    /// the path's course there.
    pub fn reset(&mut self, offset: f64, heading: f64) -> Result<Observation<J>, SnakeError> {
        ensure_finite("offset", &[offset])?;
        ensure_finite("heading", &[heading])?;
        let path = &self.scenario().controller.guidance.path;
        let start = path.point_at(0.0);
        let (course, _) = path.course_ahead(&path.locate(&start), 0.0);
        let left = Vector2::new(-libm::sin(course), libm::cos(course));
        let p = start + left * offset;
        let mut q = self.plant.coordinate_zeros();
        let n = self.plant.n_links();
        q[n - 1] = course + heading;
        q[n] = p.x;
        q[n + 1] = p.y;
        self.reset_to(&MechanicalState {
            q,
            qd: self.plant.coordinate_zeros(),
        })
    }

    /// Starts an episode from the robot state `initial`, with the scenario's initial
    /// compensator, no integral LOS state and the gait of the scenario.
    pub fn reset_to(&mut self, initial: &MechanicalState<D>) -> Result<Observation<J>, SnakeError> {
        let compensator = self.scenario().initial.compensator;
        let guidance = &self.scenario().controller.guidance;
        self.set_state(EnvironmentState {
            steps: 0,
            state: LoopState {
                plant: initial.clone(),
                compensator,
                los_integral: guidance.has_integral().then_some(0.0),
                friction: self
                    .controller
                    .fresh_friction_estimate(&initial.q, &initial.qd),
            },
            progress: guidance.path.locate(&position(initial)),
            offset: compensator.phi_o,
            gait: self.scenario().controller.gait,
            phase: 0.0,
        })?;
        Ok(self.observation())
    }

    /// Restores a saved [`EnvironmentState`] (checked: finite, a piece of the path, a valid
    /// gait).
    pub fn set_state(&mut self, episode: EnvironmentState<D>) -> Result<(), SnakeError> {
        let x = &episode.state;
        ensure_finite("q", x.plant.q.as_slice())?;
        ensure_finite("qd", x.plant.qd.as_slice())?;
        let c = x.compensator;
        ensure_finite(
            "compensator",
            &[c.phi_o, c.phi_o_dot, x.los_integral.unwrap_or(0.0)],
        )?;
        ensure_finite("offset", &[episode.offset, episode.phase])?;
        self.scenario()
            .controller
            .guidance
            .path
            .check_progress(&episode.progress)?;
        let gait = episode.gait;
        check_non_negative("gait.amplitude", gait.amplitude)?;
        check_non_negative("gait.frequency", gait.frequency)?;
        check_finite("gait.phase_shift", gait.phase_shift)?;
        self.episode = episode;
        self.plant = self.plant_at(self.time());
        self.frame = self.frame_of(&self.episode.state.plant, &self.episode.progress);
        Ok(())
    }

    /// One control period under `action` (see [`ActionMode`]; components outside their bounds
    /// are clipped to them). A wrong number of components or a non-finite one is an error and
    /// the environment is unchanged; a simulation that fails ends the episode
    /// ([`Termination::Failed`]) with the state before the failure.
    pub fn step(&mut self, action: &[f64]) -> Result<Transition<J>, SnakeError> {
        let mode = self.config.action;
        let joints = self.plant.joints();
        if action.len() != mode.dimension(joints.value()) {
            return Err(SnakeError::invalid(
                "action",
                action.len() as f64,
                "must have environment.action's number of components (1 for offset, 3 for \
                 gait, N - 1 for torque, 0 for none)",
            ));
        }
        ensure_finite("action", action)?;
        let clipped = |i: usize| {
            let (low, high) = self.action_bound(i).unwrap_or((f64::MIN, f64::MAX));
            action[i].clamp(low, high)
        };
        let episode = &self.episode;
        let hold = match mode {
            ActionMode::None => Hold::Controller,
            ActionMode::Offset => Hold::Joints {
                from: episode.offset,
                to: clipped(0),
                gait: self.scenario().controller.gait,
                phase: None,
            },
            ActionMode::Gait => Hold::Joints {
                from: episode.offset,
                to: clipped(0),
                gait: Gait {
                    amplitude: clipped(1),
                    frequency: clipped(2),
                    ..self.scenario().controller.gait
                },
                phase: Some(episode.phase),
            },
            ActionMode::Torque => {
                Hold::Torques(OVector::from_fn_generic(joints, U1, |i, _| clipped(i)))
            }
        };

        let period = self.config.control_period;
        let start = self.episode.steps as f64 * period;
        let end = (self.episode.steps + 1) as f64 * period;
        let tolerance = 1e-9 * period.min(self.step);
        let start_along = self.frame.along_track;
        let mut terms = RewardTerms::default();
        let mut failure = None;
        let mut t = start;
        let gait = GaitMemo::new();
        'period: while end - t > tolerance {
            // Ground changes split the period; the plant changes at their times only.
            let grounds = schedule(&self.scenario, tolerance);
            if grounds.changes_at(t) {
                self.plant = grounds.plant_at(&self.scenario, t);
            }
            let next = grounds.next_after(t).map_or(end, |at| at.min(end));
            let (substeps, h) = fitted_steps(t, next, self.step);
            for i in 0..substeps {
                if let Err(error) =
                    self.substep(t + i as f64 * h, h, start, &hold, &gait, &mut terms)
                {
                    failure = Some(error);
                    break 'period;
                }
            }
            t = next;
        }

        self.episode.steps += 1;
        if let Hold::Joints {
            to, gait, phase, ..
        } = hold
        {
            self.episode.offset = to;
            self.episode.gait = gait;
            if let Some(phase) = phase {
                self.episode.phase = phase + gait.frequency * (end - start);
            }
        }
        terms.progress = self.frame.along_track - start_along;
        let termination = match failure {
            Some(error) => Some(Termination::Failed(error)),
            None if libm::fabs(self.frame.cross_track) > self.config.corridor => {
                Some(Termination::LeftCorridor {
                    cross_track: self.frame.cross_track,
                })
            }
            None => None,
        };
        let w = &self.config.reward;
        let penalty = if termination.is_some() {
            w.termination
        } else {
            0.0
        };
        Ok(Transition {
            observation: self.observation(),
            reward: w.progress * terms.progress
                - w.cross_track * terms.cross_track
                - w.energy * terms.energy
                - penalty,
            terms,
            termination,
            truncated: self.time() >= self.config.time_limit - tolerance,
        })
    }

    /// One RK4 step of `h` from `t` (s), the period having started at `start`; adds the step's
    /// reward integrands (at its start) to `terms`.
    fn substep(
        &mut self,
        t: f64,
        h: f64,
        start: f64,
        hold: &Hold<J>,
        gait: &GaitMemo<J>,
        terms: &mut RewardTerms,
    ) -> Result<(), SnakeError> {
        let x = &self.episode.state;
        let mut torques = None;
        let next = rk4_step(t, x, h, |ts, s| {
            let (rate, applied) = self
                .rate(ts, s, start, hold, gait)
                .map_err(|e| in_time(e, ts))?;
            torques.get_or_insert(applied);
            Ok(rate)
        })?;
        check_state(&next, t + h, &self.scenario().simulation.limits, 0)?;
        // `Σ |τ_k φ̇_k|` over the joints (`q̇`'s first entries), in index order from zero.
        let power = torques.map_or(0.0, |tau: OVector<f64, J>| {
            let rates = &x.plant.qd.as_slice()[..tau.len()];
            tau.as_slice()
                .iter()
                .zip(rates)
                .fold(0.0, |total, (a, b)| total + libm::fabs(a * b))
        });
        terms.energy += h * power;
        terms.cross_track += h * self.frame.cross_track * self.frame.cross_track;
        // The frame's projection, tracked from the previous one, is `Path::track`'s.
        self.frame = self.frame_of(&next.plant, &self.episode.progress);
        self.episode.state = next;
        self.episode.progress = self.frame.progress;
        Ok(())
    }

    /// The closed loop's `ẋ` at `(t, s)` under `hold`, and the joint torques applied (the
    /// scenario's gait reference remembered in `gait`).
    fn rate(
        &self,
        t: f64,
        s: &LoopState<D>,
        start: f64,
        hold: &Hold<J>,
        gait: &GaitMemo<J>,
    ) -> Result<(LoopState<D>, OVector<f64, J>), SnakeError> {
        let (q, qd) = (&s.plant.q, &s.plant.qd);
        let (torques, qdd) = match hold {
            Hold::Controller => {
                let (rate, action) = live_rate(
                    &self.plant,
                    &self.world,
                    &self.controller,
                    t,
                    s,
                    self.episode.progress,
                    gait,
                )?;
                return Ok((rate, action.torques));
            }
            Hold::Torques(torques) => (
                torques.clone(),
                self.plant
                    .forward_dynamics_in(&self.world, q, qd, torques)?,
            ),
            Hold::Joints {
                from,
                to,
                gait,
                phase,
            } => {
                let (from, to, gait, phase) = (*from, *to, *gait, *phase);
                let slope = (to - from) / self.config.control_period;
                let offset = Compensator {
                    phi_o: from + (t - start) * slope,
                    phi_o_dot: slope,
                };
                let phase = match phase {
                    Some(phase) => phase + gait.frequency * (t - start),
                    None => gait.frequency * t,
                };
                let reference: GaitReference<J> = gait.reference_turning(
                    self.plant.joints(),
                    phase,
                    self.controller.phase_step(),
                );
                let model = self.controller.nominal_model();
                let motion = model.link_motion(q, qd);
                let torques = self.controller.track_joints_with(
                    &reference,
                    &offset,
                    0.0,
                    q,
                    qd,
                    &motion,
                    &s.controller_state(self.episode.progress),
                )?;
                let qdd = self.plant.forward_dynamics_given(
                    &self.world,
                    model,
                    &motion,
                    q,
                    qd,
                    &torques,
                )?;
                (torques, qdd)
            }
        };
        // The friction estimator runs whatever drives the joints: it needs only the motion.
        let friction = s.friction.and_then(|_| {
            let motion = self.controller.nominal_model().link_motion(q, qd);
            self.controller
                .friction_rate_with(&motion, &s.controller_state(self.episode.progress))
        });
        let rate = LoopState {
            plant: MechanicalState {
                q: qd.clone(),
                qd: qdd,
            },
            compensator: Compensator::default(),
            los_integral: s.los_integral.map(|_| 0.0),
            friction,
        };
        Ok((rate, torques))
    }

    /// The plant on the ground in force at time `t` (s): the robot's ground, replaced by every
    /// `robot.ground_changes` entry at or before `t`.
    fn plant_at(&self, t: f64) -> Model<N, J, D> {
        let tolerance = 1e-9 * self.config.control_period.min(self.step);
        self.grounds(tolerance).plant_at(&self.scenario, t)
    }

    /// The scenario's ground changes as events, times closer than `tolerance` (s) one.
    fn grounds(&self, tolerance: f64) -> GroundSchedule<'_> {
        GroundSchedule::new(&self.scenario().robot.ground_changes, tolerance)
    }

    fn frame_of(&self, x: &MechanicalState<D>, progress: &PathProgress) -> PathFrame {
        let n = self.plant.n_links();
        self.controller.path_frame(
            progress,
            &position(x),
            &Vector2::new(x.qd[n], x.qd[n + 1]),
            &Vector2::zeros(),
        )
    }
}

/// The ground changes of `scenario` as events, times closer than `tolerance` (s) one.
fn schedule<N: Links, J: Links, D: Dim>(
    scenario: &ValidScenarioOf<N, J, D>,
    tolerance: f64,
) -> GroundSchedule<'_>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    GroundSchedule::new(&scenario.scenario().robot.ground_changes, tolerance)
}

/// The centre of mass `p` of a state.
fn position<D: Dim>(x: &MechanicalState<D>) -> Vector2<f64>
where
    DefaultAllocator: Allocator<D>,
{
    let d = x.q.len();
    Vector2::new(x.q[d - 2], x.q[d - 1])
}
