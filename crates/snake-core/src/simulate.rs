//! The closed loop (paper §VI): the true plant, the controller on the nominal model, an
//! integrator, and samples delivered to an observer, with no allocation; and the open-loop
//! rollout of the plant alone.

use crate::control::{
    Compensator, ControlAction, ControlOutput, Controller, ControllerState, GaitReference,
    PathProgress,
};
use crate::error::SnakeError;
use crate::integrate::{AdaptiveStepper, OdeState, PlantState, Tolerances, rk4_step};
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::Snake;
use crate::scenario::{ControlMode, Integrator, Limits, Scenario, ValidScenario};
use core::cell::Cell;
use core::ops::ControlFlow;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Integrator steps between two calls of [`Observer::progress`] (about a millisecond of wall
/// time for a 4-link robot).
pub const PROGRESS_STEPS: u64 = 1024;

/// The integrated closed-loop state `x = [q, q̇, φ_o, φ̇_o]` (`2N + 6` numbers), and `e_int`
/// when the guidance has integral action (`2N + 7`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopState<const D: usize> {
    /// The robot's `(q, q̇)`.
    pub plant: PlantState<D>,
    /// The compensator's `(φ_o, φ̇_o)`.
    pub compensator: Compensator,
    /// The integral LOS state `e_int`, s; `None` without `controller.guidance.integral_gain`
    /// (the paper's loop has no such state).
    pub los_integral: Option<f64>,
}

impl<const D: usize> OdeState for LoopState<D> {
    fn zip_map(&self, other: &Self, mut f: impl FnMut(f64, f64) -> f64) -> Self {
        Self {
            plant: self.plant.zip_map(&other.plant, &mut f),
            compensator: Compensator {
                phi_o: f(self.compensator.phi_o, other.compensator.phi_o),
                phi_o_dot: f(self.compensator.phi_o_dot, other.compensator.phi_o_dot),
            },
            los_integral: self
                .los_integral
                .zip(other.los_integral)
                .map(|(a, b)| f(a, b)),
        }
    }
    fn fold(&self, init: f64, mut f: impl FnMut(f64, f64) -> f64) -> f64 {
        let acc = self.plant.fold(init, &mut f);
        let acc = f(acc, self.compensator.phi_o);
        let acc = f(acc, self.compensator.phi_o_dot);
        self.los_integral.into_iter().fold(acc, f)
    }
}

impl<const D: usize> LoopState<D> {
    /// The controller state at `x` with the projection `progress`.
    pub fn controller_state(&self, progress: PathProgress) -> ControllerState {
        ControllerState {
            compensator: self.compensator,
            los_integral: self.los_integral.unwrap_or(0.0),
            progress: Some(progress),
        }
    }
}

/// One output sample: the time, the closed-loop state and the controller's output at it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const J: usize, const D: usize> {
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

/// Counts of control-law evaluations, and the largest torque among them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Evaluations {
    /// Evaluations of the control law (every integrator stage in continuous mode, every
    /// control instant in sampled mode, and the output samples).
    pub count: u64,
    /// Evaluations whose torques `controller.joint_control.torque_limit` clipped.
    pub clipped: u64,
    /// Largest `|ψ_i|` over the evaluations, N m.
    pub peak_torque: f64,
}

impl Evaluations {
    /// Counts one evaluation that gave `torques` (clipped when `torque_limited`).
    fn record<const J: usize>(&mut self, torques: &SVector<f64, J>, torque_limited: bool) {
        self.count += 1;
        self.clipped += u64::from(torque_limited);
        self.peak_torque = self.peak_torque.max(torques.amax());
    }

    /// Both counts added, the larger peak.
    pub fn merged(&self, other: &Self) -> Self {
        Self {
            count: self.count + other.count,
            clipped: self.clipped + other.clipped,
            peak_torque: self.peak_torque.max(other.peak_torque),
        }
    }
}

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
/// Any `FnMut(&Sample<J, D>)` closure is an observer that never stops the run.
/// See [`simulate_observed`].
pub trait Observer<const J: usize, const D: usize> {
    /// One output sample; samples arrive in time order.
    fn sample(&mut self, sample: &Sample<J, D>);

    /// Called every [`PROGRESS_STEPS`] integrator steps with the simulation time, s:
    /// `ControlFlow::Break(())` stops the run with [`SnakeError::Interrupted`] (a binding
    /// checks for Ctrl-C here, a GUI reports progress).
    fn progress(&mut self, time: f64) -> ControlFlow<()> {
        let _ = time;
        ControlFlow::Continue(())
    }
}

impl<const J: usize, const D: usize, F: FnMut(&Sample<J, D>)> Observer<J, D> for F {
    fn sample(&mut self, sample: &Sample<J, D>) {
        self(sample);
    }
}

/// Runs `scenario` and hands every output sample to `observer`, in time order.
///
/// On divergence (a non-finite state, a bound of [`Limits`] crossed, a singular compensator,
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
pub fn simulate<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
    mut observer: impl FnMut(&Sample<J, D>),
) -> Result<RunStats, SnakeError> {
    simulate_observed(scenario, &mut observer)
}

/// [`simulate`] with an [`Observer`], which is also asked every [`PROGRESS_STEPS`] integrator
/// steps whether to go on ([`Observer::progress`]; stopping returns
/// [`SnakeError::Interrupted`]).
pub fn simulate_observed<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
    observer: &mut impl Observer<J, D>,
) -> Result<RunStats, SnakeError> {
    simulate_in(&scenario.validated()?, &NoLoads, observer)
}

/// [`simulate_observed`] with the wrenches and added inertia of `world` acting on the plant
/// besides its ground (a fluid, contacts, a disturbance: any [`LinkForceModel`], asked at
/// every evaluation of the plant's dynamics). The controller does not know of them: they are
/// model error to it, as the ground's is. With [`NoLoads`] this is [`simulate_observed`], to
/// the bit. It takes the scenario checked once ([`Scenario::validated`]), so a study that runs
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
pub fn simulate_in<const N: usize, const J: usize, const D: usize>(
    valid: &ValidScenario<N, J, D>,
    world: &impl LinkForceModel<N>,
    observer: &mut impl Observer<J, D>,
) -> Result<RunStats, SnakeError> {
    let scenario = valid.scenario();
    // The plant on the ground in force; `robot.ground_changes` replace it at their times.
    let mut plant = valid.plant();
    let ground_changes = &scenario.robot.ground_changes;
    let mut changes_done = 0;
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

    let guidance = &scenario.controller.guidance;
    let mut x = LoopState {
        plant: PlantState {
            q: scenario.initial.q,
            qd: scenario.initial.qd,
        },
        compensator: scenario.initial.compensator,
        los_integral: guidance.has_integral().then_some(0.0),
    };
    // The tracked projection on the path, moved on after every step.
    let position = |x: &LoopState<D>| nalgebra::Vector2::new(x.plant.q[N], x.plant.q[N + 1]);
    let progress = Cell::new(guidance.path.locate(&position(&x)));
    let mut t = 0.0;
    let mut stats = RunStats::default();
    let (mut outputs_done, mut controls_done) = (0u64, 0u64);
    let mut held: Option<ControlOutput<J>> = None;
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
    let gait = GaitMemo::default();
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
        while let Some(change) = ground_changes.get(changes_done)
            && change.at <= t + tolerance
        {
            plant = valid.plant_on(change.ground);
            changes_done += 1;
        }
        let next_output = (outputs_done as f64 * sim.output_interval).min(sim.duration);
        if let Some(period) = period
            && controls_done as f64 * period <= t + tolerance
        {
            held = Some(evaluate(t, &x, &mut interval)?);
            controls_done += 1;
        }
        if next_output <= t + tolerance || sim.duration <= t + tolerance {
            let output = match held {
                Some(output) => output,
                None => evaluate(t, &x, &mut interval)?,
            };
            observer.sample(&Sample {
                t,
                state: x,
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
        if let Some(change) = ground_changes.get(changes_done) {
            next_event = next_event.min(change.at);
        }

        // The closed-loop right-hand side: held or live control.
        let mut rhs = |ts: f64, s: &LoopState<D>| -> Result<LoopState<D>, SnakeError> {
            match held {
                Some(output) => loop_rate(&plant, world, s, &output).map_err(|e| in_time(e, ts)),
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
                let span = next_event - t;
                let substeps = libm::round(span / *step).max(1.0) as u64;
                let h = span / substeps as f64;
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
fn interrupt_check<const J: usize, const D: usize>(
    observer: &mut impl Observer<J, D>,
    time: f64,
) -> Result<(), SnakeError> {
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
pub fn rollout<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    initial: &PlantState<D>,
    torques: &[SVector<f64, J>],
    dt: f64,
    record: impl FnMut(usize, &PlantState<D>) -> ControlFlow<()>,
) -> Result<(), SnakeError> {
    rollout_in(plant, &NoLoads, initial, torques, dt, record)
}

/// [`rollout`] with the wrenches and added inertia of `world` acting on the plant besides its
/// ground, asked at every stage of every step (with [`NoLoads`], [`rollout`] to the bit).
pub fn rollout_in<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    world: &impl LinkForceModel<N>,
    initial: &PlantState<D>,
    torques: &[SVector<f64, J>],
    dt: f64,
    mut record: impl FnMut(usize, &PlantState<D>) -> ControlFlow<()>,
) -> Result<(), SnakeError> {
    crate::validate::check_positive("dt", dt)?;
    crate::validate::ensure_finite("q", initial.q.as_slice())?;
    crate::validate::ensure_finite("qd", initial.qd.as_slice())?;
    for input in torques {
        crate::validate::ensure_finite("torques", input.as_slice())?;
    }
    let mut x = *initial;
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
                Ok(PlantState { q: s.qd, qd: qdd })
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

/// The closed loop's right-hand side `ẋ` at `(t, x)` with the controller evaluated there (its
/// projection on the path tracked from `progress`): the plant under the controller's torques,
/// the compensator driven by its `φ̈_o` and the integral LOS state by its `ė_int`
/// (continuous-time control, as in the paper).
pub fn closed_loop_rate<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    controller: &Controller<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    progress: PathProgress,
) -> Result<LoopState<D>, SnakeError> {
    live_rate(
        plant,
        &NoLoads,
        controller,
        t,
        x,
        progress,
        &GaitMemo::default(),
    )
    .map(|(rate, _)| rate)
}

/// One RK4 step of `h` seconds of the closed loop from `(t, x)` (continuous-time control, the
/// projection on the path tracked from `progress` at every stage), and the control
/// evaluations of its four stages: `rk4_step` of [`closed_loop_rate`], to the bit, with each
/// gait reference computed once (the two middle stages share their time).
pub fn closed_loop_rk4_step<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    controller: &Controller<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    h: f64,
    progress: PathProgress,
) -> Result<(LoopState<D>, Evaluations), SnakeError> {
    let gait = GaitMemo::default();
    let mut evaluations = Evaluations::default();
    let next = rk4_step(t, x, h, |ts, s| {
        let (rate, action) = live_rate(plant, &NoLoads, controller, ts, s, progress, &gait)?;
        evaluations.record(&action.torques, action.torque_limited);
        Ok(rate)
    })?;
    Ok((next, evaluations))
}

/// The gait reference at the last time a closed loop asked for: integrator stages at the
/// same time (RK4's two middle ones, a step's last and the next step's first) share it.
#[derive(Default)]
pub(crate) struct GaitMemo<const J: usize>(Cell<Option<(f64, GaitReference<J>)>>);

impl<const J: usize> GaitMemo<J> {
    /// The controller's gait reference at `t`, s: the remembered one if `t` is its time
    /// exactly.
    fn at<const N: usize, const D: usize>(
        &self,
        controller: &Controller<N, J, D>,
        t: f64,
    ) -> GaitReference<J> {
        match self.0.get() {
            Some((time, reference)) if time == t => reference,
            _ => {
                let reference = controller.gait_reference(t);
                self.0.set(Some((t, reference)));
                reference
            }
        }
    }
}

/// `ẋ` with the control law evaluated at `(t, x)`, and what the evaluation applied. When the
/// plant and the controller's nominal model are the same body (only the ground differs, as in
/// every scenario), the ground-independent link terms (trigonometry, Coriolis force, link
/// velocities) are computed once for both.
pub(crate) fn live_rate<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    world: &impl LinkForceModel<N>,
    controller: &Controller<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    progress: PathProgress,
    gait: &GaitMemo<J>,
) -> Result<(LoopState<D>, ControlAction<J>), SnakeError> {
    let (q, qd) = (&x.plant.q, &x.plant.qd);
    let state = x.controller_state(progress);
    let motion = controller.nominal_model().link_motion(q, qd);
    let action = controller.act_with(t, &gait.at(controller, t), q, qd, &state, &motion)?;
    let qdd = plant.forward_dynamics_given(
        world,
        controller.nominal_model(),
        &motion,
        q,
        qd,
        &action.torques,
    )?;
    Ok((rate_of(x, qdd, &action), action))
}

/// `ẋ` for a held control output.
fn loop_rate<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    world: &impl LinkForceModel<N>,
    x: &LoopState<D>,
    output: &ControlOutput<J>,
) -> Result<LoopState<D>, SnakeError> {
    let qdd = plant.forward_dynamics_in(world, &x.plant.q, &x.plant.qd, &output.torques)?;
    Ok(rate_of(x, qdd, &output.action()))
}

/// `ẋ` from the plant's accelerations `q̈` and the control action.
fn rate_of<const J: usize, const D: usize>(
    x: &LoopState<D>,
    qdd: SVector<f64, D>,
    output: &ControlAction<J>,
) -> LoopState<D> {
    LoopState {
        plant: PlantState {
            q: x.plant.qd,
            qd: qdd,
        },
        compensator: Compensator {
            phi_o: x.compensator.phi_o_dot,
            phi_o_dot: output.phi_o_ddot,
        },
        los_integral: x.los_integral.map(|_| output.integral_rate),
    }
}

/// Attaches the simulation time to an error raised by a model or controller evaluation.
pub(crate) fn in_time(error: SnakeError, time: f64) -> SnakeError {
    match error {
        SnakeError::NonFiniteInput { argument } => SnakeError::Diverged {
            time,
            quantity: argument,
            value: f64::NAN,
        },
        SnakeError::NotPositiveDefinite => SnakeError::Diverged {
            time,
            quantity: "inertia matrix (not positive definite)",
            value: f64::NAN,
        },
        SnakeError::Overflow { quantity } => SnakeError::Diverged {
            time,
            quantity,
            value: f64::INFINITY,
        },
        other => other,
    }
}

fn check_budget(time: f64, limits: &Limits, steps: u64) -> Result<(), SnakeError> {
    if steps >= limits.max_steps {
        Err(SnakeError::Diverged {
            time,
            quantity: "integrator steps (simulation.limits.max_steps)",
            value: steps as f64,
        })
    } else {
        Ok(())
    }
}

/// Fails with the first quantity that is non-finite or out of its bound.
pub(crate) fn check_state<const D: usize>(
    x: &LoopState<D>,
    time: f64,
    limits: &Limits,
    steps: u64,
) -> Result<(), SnakeError> {
    let diverged = |quantity, value| {
        Err(SnakeError::Diverged {
            time,
            quantity,
            value,
        })
    };
    let phi_o = x.compensator.phi_o;
    // One sum is finite when every term is (a sum of finite terms may also overflow: then the
    // terms are looked at one by one and found finite), so a healthy step pays one pass.
    let sum = x.plant.q.sum() + x.plant.qd.sum() + phi_o + x.compensator.phi_o_dot;
    if !sum.is_finite() {
        if let Some(&value) = x.plant.q.iter().find(|v| !v.is_finite()) {
            return diverged("q", value);
        }
        if let Some(&value) = x.plant.qd.iter().find(|v| !v.is_finite()) {
            return diverged("qd", value);
        }
        if !phi_o.is_finite() || !x.compensator.phi_o_dot.is_finite() {
            return diverged("compensator (phi_o, phi_o_dot)", phi_o);
        }
    }
    // |p| <= |p_x| + |p_y|: the distance is computed when that bound is not far inside the limit.
    let (p_x, p_y) = (x.plant.q[D - 2], x.plant.q[D - 1]);
    if libm::fabs(p_x) + libm::fabs(p_y) > 0.5 * limits.max_distance {
        let distance = libm::hypot(p_x, p_y);
        if distance > limits.max_distance {
            return diverged("distance of the CM from the origin |p|", distance);
        }
    }
    let rate = x.plant.qd.amax();
    if rate > limits.max_rate {
        return diverged("largest velocity |qd_i|", rate);
    }
    if let Some(value) = x.los_integral.filter(|v| !v.is_finite()) {
        return diverged("integral LOS state e_int", value);
    }
    if libm::fabs(phi_o) > limits.max_offset {
        return diverged("compensator offset |phi_o|", phi_o);
    }
    check_budget(time, limits, steps)
}
