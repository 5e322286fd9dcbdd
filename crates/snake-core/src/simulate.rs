//! The closed loop (paper §VI): the true plant, the controller on the nominal model, an
//! integrator, and samples delivered to an observer, with no allocation; and the open-loop
//! rollout of the plant alone.

pub use crate::closed_loop::{
    Evaluations, LoopState, closed_loop_rate, closed_loop_rk4_step, closed_loop_rk4_step_in,
};
use crate::closed_loop::{
    GaitMemo, GroundSchedule, check_budget, check_state, fitted_steps, in_time, live_rate,
    loop_rate,
};
use crate::control::ControlOutput;
use crate::error::SnakeError;
use crate::integrate::{AdaptiveStepper, MechanicalState, Tolerances, rk4_step};
use crate::links::Links;
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::{Model, ModelStorage};
use crate::scenario::{ControlMode, Integrator, ScenarioOf, ValidScenarioOf};
use core::cell::Cell;
use core::ops::ControlFlow;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Integrator steps between two calls of [`Observer::progress`] (about a millisecond of wall
/// time for a 4-link robot).
pub const PROGRESS_STEPS: u64 = 1024;

/// One output sample: the time, the closed-loop state and the controller's output at it.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleOf<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// Time, s.
    pub t: f64,
    /// The closed-loop state.
    pub state: LoopState<D>,
    /// The control output in force at `t` (its `compensator` is the state's, or, in sampled
    /// mode, the one at the last control instant, which coincides with `t`).
    pub output: ControlOutput<J>,
    /// The control evaluations since the previous sample, this sample's own included.
    pub evaluations: Evaluations,
}

/// A sample of a robot whose lengths are fixed at compile time (`J = N − 1`, `D = N + 2`).
pub type Sample<const J: usize, const D: usize> = SampleOf<Const<J>, Const<D>>;

/// A sample of a robot whose number of links is chosen at run time.
#[cfg(feature = "alloc")]
pub type DynSample = SampleOf<nalgebra::Dyn, nalgebra::Dyn>;

impl<const J: usize, const D: usize> Copy for Sample<J, D> {}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct RunStats {
    /// Integrator steps taken (including rejected adaptive steps).
    pub steps: u64,
    /// Rejected adaptive steps.
    pub rejected_steps: u64,
    /// Output samples delivered.
    pub samples: u64,
    /// Every control evaluation of the run (not only those at the output samples).
    pub evaluations: Evaluations,
}

/// Where a run delivers its samples, and how it can be stopped.
///
/// Any `FnMut(&SampleOf<J, D>)` closure is an observer that never stops the run.
/// See [`simulate_observed`].
pub trait Observer<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// One output sample; samples arrive in time order.
    fn sample(&mut self, sample: &SampleOf<J, D>);

    /// Called every [`PROGRESS_STEPS`] integrator steps with the simulation time, s:
    /// `ControlFlow::Break(())` stops the run with [`SnakeError::Interrupted`] (a binding
    /// checks for Ctrl-C here, a GUI reports progress).
    fn progress(&mut self, time: f64) -> ControlFlow<()> {
        let _ = time;
        ControlFlow::Continue(())
    }
}

impl<J: Dim, D: Dim, F: FnMut(&SampleOf<J, D>)> Observer<J, D> for F
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    fn sample(&mut self, sample: &SampleOf<J, D>) {
        self(sample);
    }
}

/// Runs `scenario` and hands every output sample to `observer`, in time order.
///
/// On divergence (a non-finite state, a bound of [`Limits`](crate::scenario::Limits) crossed, a singular compensator,
/// an adaptive step-size collapse or the step budget exhausted) the run stops with the error,
/// which carries the time and the quantity; the samples delivered before it stand. To report
/// progress or stop a run early, use [`simulate_observed`].
///
/// # Example
/// ```
/// use snake_core::{Scenario, simulate};
///
/// let mut scenario = Scenario::<4, 3, 6>::paper();
/// scenario.simulation.duration = 10.0;
/// let mut p_y = Vec::new(); // the paper's path is the x-axis; the robot starts 5 m below it
/// let stats = simulate(&scenario, |s| p_y.push(s.state.plant.q[5])).unwrap();
/// assert_eq!(stats.samples, 201); // every 0.05 s, both ends included
/// // The guidance turns the robot towards its path.
/// assert!(p_y[200] > p_y[0]);
/// ```
pub fn simulate<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    mut observer: impl FnMut(&SampleOf<J, D>),
) -> Result<RunStats, SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    simulate_observed(scenario, &mut observer)
}

/// [`simulate`] with an [`Observer`], which is also asked every [`PROGRESS_STEPS`] integrator
/// steps whether to go on ([`Observer::progress`]; stopping returns
/// [`SnakeError::Interrupted`]).
pub fn simulate_observed<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    observer: &mut impl Observer<J, D>,
) -> Result<RunStats, SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    simulate_in(&scenario.clone().validated()?, &NoLoads, observer)
}

/// [`simulate_observed`] with the wrenches and added inertia of `world` acting on the plant
/// besides its ground (a fluid, contacts, a disturbance: any [`LinkForceModel`], asked at
/// every evaluation of the plant's dynamics). The controller does not know of them: they are
/// model error to it, as the ground's is. With [`NoLoads`] this is [`simulate_observed`], to
/// the bit. It takes the scenario checked once ([`ScenarioOf::validated`]), so a study that runs
/// one scenario in many worlds checks it once.
///
/// # Example
/// The paper's scenario with a steady push on the head (the same door serves a fluid or
/// contacts):
/// ```
/// use nalgebra::Vector2;
/// use snake_core::{GivenLoads, LinkWrenches, Sample, Scenario, simulate_in};
///
/// let mut scenario = Scenario::<4, 3, 6>::paper();
/// scenario.simulation.duration = 2.0;
/// let mut wrenches = LinkWrenches::zeros();
/// wrenches.add_at_centre(3, Vector2::new(0.0, 0.05));
/// let push = GivenLoads { wrenches, added_inertia: None };
/// let mut last = None;
/// let scenario = scenario.validated().unwrap();
/// simulate_in(&scenario, &push, &mut |s: &Sample<3, 6>| last = Some(s.state.plant.q)).unwrap();
/// assert!(last.unwrap().iter().all(|x| x.is_finite()));
/// ```
pub fn simulate_in<N: Links, J: Links, D: Dim>(
    valid: &ValidScenarioOf<N, J, D>,
    world: &impl LinkForceModel<N>,
    observer: &mut impl Observer<J, D>,
) -> Result<RunStats, SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let scenario = valid.scenario();
    let controller = valid.controller();
    let sim = &scenario.simulation;
    let period = match sim.control {
        ControlMode::Continuous => None,
        ControlMode::Sampled { period } => Some(period),
    };
    // Events closer than this are one event (rounding in k·interval).
    let tolerance = 1e-9
        * period
            .unwrap_or(sim.output_interval)
            .min(sim.output_interval);
    // The plant on the ground in force; `robot.ground_changes` replace it at their times.
    let grounds = GroundSchedule::new(&scenario.robot.ground_changes, tolerance);
    let mut plant = valid.plant();
    let mut changes_done = 0;

    let guidance = &scenario.controller.guidance;
    let mut x = LoopState {
        plant: MechanicalState {
            q: scenario.initial.q.clone(),
            qd: scenario.initial.qd.clone(),
        },
        compensator: scenario.initial.compensator,
        los_integral: guidance.has_integral().then_some(0.0),
        friction: controller.fresh_friction_estimate(&scenario.initial.q, &scenario.initial.qd),
    };
    // The tracked projection on the path, moved on after every step.
    let n = plant.n_links();
    let position = |x: &LoopState<D>| nalgebra::Vector2::new(x.plant.q[n], x.plant.q[n + 1]);
    let progress = Cell::new(guidance.path.locate(&position(&x)));
    let mut t = 0.0;
    let mut stats = RunStats::default();
    let (mut outputs_done, mut controls_done) = (0u64, 0u64);
    let mut held: Option<ControlOutput<J>> = None;
    // In sampled control, the friction estimator's rates at the last control instant.
    let mut held_friction = None;
    let mut stepping = match sim.integrator {
        Integrator::Rk4 { step } => Stepping::Fixed { step },
        Integrator::DormandPrince {
            rtol,
            atol,
            max_step,
            min_step,
        } => Stepping::Adaptive(AdaptiveStepper::new(
            Tolerances { rtol, atol },
            min_step,
            max_step,
            max_step.min(sim.output_interval),
        )),
    };
    // The evaluations since the last output sample.
    let mut interval = Evaluations::default();
    let gait = GaitMemo::new();
    let evaluate = |t: f64, x: &LoopState<D>, interval: &mut Evaluations| {
        let output = controller
            .evaluate(
                t,
                &x.plant.q,
                &x.plant.qd,
                &x.controller_state(progress.get()),
            )
            .map_err(|e| in_time(e, t))?;
        interval.record(&output.torques, output.torque_limited);
        Ok::<_, SnakeError>(output)
    };

    loop {
        let done = grounds.done_by(t);
        if done != changes_done {
            plant = grounds.plant_at(valid, t);
            changes_done = done;
        }
        let next_output = (outputs_done as f64 * sim.output_interval).min(sim.duration);
        if let Some(period) = period
            && controls_done as f64 * period <= t + tolerance
        {
            held = Some(evaluate(t, &x, &mut interval)?);
            held_friction = x.friction.and_then(|_| {
                let motion = controller
                    .nominal_model()
                    .link_motion(&x.plant.q, &x.plant.qd);
                controller.friction_rate_with(&motion, &x.controller_state(progress.get()))
            });
            controls_done += 1;
        }
        if next_output <= t + tolerance || sim.duration <= t + tolerance {
            let output = match &held {
                Some(output) => output.clone(),
                None => evaluate(t, &x, &mut interval)?,
            };
            observer.sample(&SampleOf {
                t,
                state: x.clone(),
                output,
                evaluations: interval,
            });
            stats.evaluations = stats.evaluations.merged(&interval);
            interval = Evaluations::default();
            stats.samples += 1;
            outputs_done += 1;
        }
        if sim.duration <= t + tolerance {
            return Ok(stats);
        }
        let mut next_event = ((outputs_done as f64) * sim.output_interval).min(sim.duration);
        if let Some(period) = period {
            next_event = next_event.min(controls_done as f64 * period);
        }
        if let Some(change) = grounds.next_after(t) {
            next_event = next_event.min(change);
        }

        // The closed-loop right-hand side: held or live control.
        let mut rhs = |ts: f64, s: &LoopState<D>| -> Result<LoopState<D>, SnakeError> {
            match &held {
                Some(output) => {
                    loop_rate(&plant, world, s, output, held_friction).map_err(|e| in_time(e, ts))
                }
                None => {
                    let (rate, action) =
                        live_rate(&plant, world, &controller, ts, s, progress.get(), &gait)
                            .map_err(|e| in_time(e, ts))?;
                    interval.record(&action.torques, action.torque_limited);
                    Ok(rate)
                }
            }
        };

        match &mut stepping {
            Stepping::Fixed { step } => {
                let (substeps, h) = fitted_steps(t, next_event, *step);
                for i in 0..substeps {
                    let ts = t + i as f64 * h;
                    x = rk4_step(ts, &x, h, &mut rhs)?;
                    stats.steps += 1;
                    check_state(&x, ts + h, &sim.limits, stats.steps)?;
                    progress.set(controller.track(&progress.get(), &position(&x)));
                    if stats.steps.is_multiple_of(PROGRESS_STEPS) {
                        interrupt_check(observer, ts + h)?;
                    }
                }
            }
            Stepping::Adaptive(stepper) => {
                let mut ts = t;
                while next_event - ts > tolerance {
                    let accepted = stepper.step(ts, &x, next_event, &mut rhs)?;
                    stats.steps += 1;
                    if let Some((next, time)) = accepted {
                        (x, ts) = (next, time);
                        check_state(&x, ts, &sim.limits, stats.steps)?;
                        progress.set(controller.track(&progress.get(), &position(&x)));
                    } else {
                        stats.rejected_steps += 1;
                        check_budget(ts, &sim.limits, stats.steps)?;
                    }
                    if stats.steps.is_multiple_of(PROGRESS_STEPS) {
                        interrupt_check(observer, ts)?;
                    }
                }
            }
        }
        t = next_event;
    }
}

/// How the run advances between events.
enum Stepping {
    /// RK4 with (about) this step, s, fitted to divide each span between events.
    Fixed { step: f64 },
    /// Dormand–Prince 5(4) with step-size control.
    Adaptive(AdaptiveStepper),
}

/// Asks the observer whether to go on.
fn interrupt_check<J: Dim, D: Dim>(
    observer: &mut impl Observer<J, D>,
    time: f64,
) -> Result<(), SnakeError>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    match observer.progress(time) {
        ControlFlow::Continue(()) => Ok(()),
        ControlFlow::Break(()) => Err(SnakeError::Interrupted { time }),
    }
}

/// Integrates the plant alone (no controller) with RK4 steps of `dt` seconds from `initial`,
/// holding the joint torques `torques[k]` during step `k`. `record(k, x)` receives the state
/// after `k` steps, from `k = 0` (the initial state) to `torques.len()`, and may stop the
/// rollout (`ControlFlow::Break`, which returns [`SnakeError::Interrupted`]). Non-finite
/// inputs are rejected before the first step ([`SnakeError::NonFiniteInput`]). A state that
/// turns non-finite stops it with [`SnakeError::Diverged`] at the time of the step; the states
/// recorded before it stand.
pub fn rollout<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    initial: &MechanicalState<D>,
    torques: &[OVector<f64, J>],
    dt: f64,
    record: impl FnMut(usize, &MechanicalState<D>) -> ControlFlow<()>,
) -> Result<(), SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    rollout_in(plant, &NoLoads, initial, torques, dt, record)
}

/// [`rollout`] with the wrenches and added inertia of `world` acting on the plant besides its
/// ground, asked at every stage of every step (with [`NoLoads`], [`rollout`] to the bit).
pub fn rollout_in<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    world: &impl LinkForceModel<N>,
    initial: &MechanicalState<D>,
    torques: &[OVector<f64, J>],
    dt: f64,
    mut record: impl FnMut(usize, &MechanicalState<D>) -> ControlFlow<()>,
) -> Result<(), SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    crate::validate::check_positive("dt", dt)?;
    crate::validate::ensure_finite("q", initial.q.as_slice())?;
    crate::validate::ensure_finite("qd", initial.qd.as_slice())?;
    for input in torques {
        crate::validate::ensure_finite("torques", input.as_slice())?;
    }
    let mut x = initial.clone();
    for k in 0..=torques.len() {
        let time = k as f64 * dt;
        if record(k, &x).is_break() {
            return Err(SnakeError::Interrupted { time });
        }
        if let Some(input) = torques.get(k) {
            x = rk4_step(time, &x, dt, |ts, s| {
                let qdd = plant
                    .forward_dynamics_in(world, &s.q, &s.qd, input)
                    .map_err(|e| in_time(e, ts))?;
                Ok(MechanicalState {
                    q: s.qd.clone(),
                    qd: qdd,
                })
            })?;
            if let Some(&value) = x.q.iter().chain(x.qd.iter()).find(|v| !v.is_finite()) {
                return Err(SnakeError::Diverged {
                    time: time + dt,
                    quantity: "state (q, qd)",
                    value,
                });
            }
        }
    }
    Ok(())
}
