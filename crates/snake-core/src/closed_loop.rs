//! The closed-loop engine that `simulate`, the open-loop rollout and the learning environment
//! share: the loop state and its rates (the plant under the controller's torques, the
//! compensator and the integral guidance), the gait reference remembered across integrator
//! stages, the counts of control evaluations, the divergence checks, and the schedule of the
//! ground changes. Each driver ([`crate::simulate`], [`crate::environment`]) owns only its own
//! clock of events (output samples and control instants; control periods) and what it hands
//! out.

use crate::control::{
    Compensator, ControlAction, ControlOutput, ControllerOf, ControllerState, FrictionEstimate,
    GaitReference, PathProgress,
};
use crate::error::SnakeError;
use crate::ground::{Ground, GroundChanges};
use crate::integrate::{MechanicalState, OdeState, rk4_step};
use crate::links::Links;
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::{Model, ModelStorage};
use crate::scenario::{Limits, ValidScenarioOf};
use core::cell::RefCell;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The integrated closed-loop state `x = [q, q̇, φ_o, φ̇_o]` (`2N + 6` numbers), `e_int` when
/// the guidance has integral action (one more) and the friction estimator's state (estimate,
/// filtered momentum and regressor, covariance) when the controller adapts (15 more).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopState<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// The robot's `(q, q̇)`.
    pub plant: MechanicalState<D>,
    /// The compensator's `(φ_o, φ̇_o)`.
    pub compensator: Compensator,
    /// The integral LOS state `e_int`, s; `None` without `controller.guidance.integral_gain`
    /// (the paper's loop has no such state).
    pub los_integral: Option<f64>,
    /// The friction estimator's state; `None` unless `controller.adaptation = "friction"`.
    pub friction: Option<FrictionEstimate>,
}

impl<const D: usize> Copy for LoopState<Const<D>> {}

impl<D: Dim> OdeState for LoopState<D>
where
    DefaultAllocator: Allocator<D>,
{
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
            friction: self
                .friction
                .zip(other.friction)
                .map(|(a, b)| a.zip_map(&b, &mut f)),
        }
    }
    fn fold(&self, init: f64, mut f: impl FnMut(f64, f64) -> f64) -> f64 {
        let acc = self.plant.fold(init, &mut f);
        let acc = f(acc, self.compensator.phi_o);
        let acc = f(acc, self.compensator.phi_o_dot);
        let acc = self.los_integral.into_iter().fold(acc, &mut f);
        match &self.friction {
            Some(e) => e.values().fold(acc, |acc, &v| f(acc, v)),
            None => acc,
        }
    }
}

impl<D: Dim> LoopState<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The controller state at `x` with the projection `progress`.
    pub fn controller_state(&self, progress: PathProgress) -> ControllerState {
        ControllerState {
            compensator: self.compensator,
            los_integral: self.los_integral.unwrap_or(0.0),
            progress: Some(progress),
            friction: self.friction,
        }
    }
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
    pub(crate) fn record<J: Dim>(&mut self, torques: &OVector<f64, J>, torque_limited: bool)
    where
        DefaultAllocator: Allocator<J>,
    {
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

/// The closed loop's right-hand side `ẋ` at `(t, x)` with the controller evaluated there (its
/// projection on the path tracked from `progress`): the plant under the controller's torques,
/// the compensator driven by its `φ̈_o` and the integral LOS state by its `ė_int`
/// (continuous-time control, as in the paper).
pub fn closed_loop_rate<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    controller: &ControllerOf<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    progress: PathProgress,
) -> Result<LoopState<D>, SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    live_rate(
        plant,
        &NoLoads,
        controller,
        t,
        x,
        progress,
        &GaitMemo::new(),
    )
    .map(|(rate, _)| rate)
}

/// One RK4 step of `h` seconds of the closed loop from `(t, x)` (continuous-time control, the
/// projection on the path tracked from `progress` at every stage), and the control
/// evaluations of its four stages: `rk4_step` of [`closed_loop_rate`], to the bit, with each
/// gait reference computed once (the two middle stages share their time).
pub fn closed_loop_rk4_step<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    controller: &ControllerOf<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    h: f64,
    progress: PathProgress,
) -> Result<(LoopState<D>, Evaluations), SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    closed_loop_rk4_step_in(plant, &NoLoads, controller, t, x, h, progress)
}

/// [`closed_loop_rk4_step`] with the wrenches and added inertia of `world` (obstacles, a
/// fluid, a disturbance) acting on the plant besides its ground.
pub fn closed_loop_rk4_step_in<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    world: &impl LinkForceModel<N>,
    controller: &ControllerOf<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    h: f64,
    progress: PathProgress,
) -> Result<(LoopState<D>, Evaluations), SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let gait = GaitMemo::new();
    let mut evaluations = Evaluations::default();
    let next = rk4_step(t, x, h, |ts, s| {
        let (rate, action) = live_rate(plant, world, controller, ts, s, progress, &gait)?;
        evaluations.record(&action.torques, action.torque_limited);
        Ok(rate)
    })?;
    Ok((next, evaluations))
}

/// The gait reference at the last time a closed loop asked for: integrator stages at the
/// same time (RK4's two middle ones, a step's last and the next step's first) share it.
pub(crate) struct GaitMemo<J: Dim>(RefCell<Option<(f64, GaitReference<J>)>>)
where
    DefaultAllocator: Allocator<J>;

impl<J: Dim> GaitMemo<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// Nothing remembered yet.
    pub(crate) const fn new() -> Self {
        Self(RefCell::new(None))
    }

    /// `f` of the controller's gait reference at `t`, s: the remembered one if `t` is its
    /// time exactly (lent, not copied), else the one computed now, remembered.
    fn with<N: Links, D: Dim, R>(
        &self,
        controller: &ControllerOf<N, J, D>,
        t: f64,
        f: impl FnOnce(&GaitReference<J>) -> R,
    ) -> R
    where
        J: Links,
        DefaultAllocator: ModelStorage<N, J, D>,
    {
        let mut memo = self.0.borrow_mut();
        let reference = match &mut *memo {
            Some((time, reference)) if *time == t => reference,
            slot => &slot.insert((t, controller.gait_reference(t))).1,
        };
        f(reference)
    }
}

/// `ẋ` with the control law evaluated at `(t, x)`, and what the evaluation applied. When the
/// plant and the controller's nominal model are the same body (only the ground differs, as in
/// every scenario), the ground-independent link terms (trigonometry, Coriolis force, link
/// velocities) are computed once for both.
#[inline(always)]
pub(crate) fn live_rate<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    world: &impl LinkForceModel<N>,
    controller: &ControllerOf<N, J, D>,
    t: f64,
    x: &LoopState<D>,
    progress: PathProgress,
    gait: &GaitMemo<J>,
) -> Result<(LoopState<D>, ControlAction<J>), SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let (q, qd) = (&x.plant.q, &x.plant.qd);
    let state = x.controller_state(progress);
    let motion = controller.nominal_model().link_motion(q, qd);
    let action = gait.with(controller, t, |gait| {
        controller.act_with(t, gait, q, qd, &state, &motion)
    })?;
    let qdd = plant.forward_dynamics_given(
        world,
        controller.nominal_model(),
        &motion,
        q,
        qd,
        &action.torques,
    )?;
    let friction = match x.friction {
        Some(_) => controller.friction_rate_with(&motion, &state),
        None => None,
    };
    Ok((
        rate_of(x, qdd, action.phi_o_ddot, action.integral_rate, friction),
        action,
    ))
}

/// `ẋ` for a held control output and the friction estimator's rates held with it (a digital
/// controller's estimator, updated at its control instants).
pub(crate) fn loop_rate<N: Links, J: Links, D: Dim>(
    plant: &Model<N, J, D>,
    world: &impl LinkForceModel<N>,
    x: &LoopState<D>,
    output: &ControlOutput<J>,
    friction: Option<FrictionEstimate>,
) -> Result<LoopState<D>, SnakeError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let qdd = plant.forward_dynamics_in(world, &x.plant.q, &x.plant.qd, &output.torques)?;
    Ok(rate_of(
        x,
        qdd,
        output.phi_o_ddot,
        output.heading.integral_rate,
        friction,
    ))
}

/// `ẋ` from the plant's accelerations `q̈`, the controller's rates (the compensator input `φ̈_o`,
/// rad/s², and the integral LOS state's `ė_int`) and the friction estimator's rates.
fn rate_of<D: Dim>(
    x: &LoopState<D>,
    qdd: OVector<f64, D>,
    phi_o_ddot: f64,
    integral_rate: f64,
    friction: Option<FrictionEstimate>,
) -> LoopState<D>
where
    DefaultAllocator: Allocator<D>,
{
    LoopState {
        plant: MechanicalState {
            q: x.plant.qd.clone(),
            qd: qdd,
        },
        compensator: Compensator {
            phi_o: x.compensator.phi_o_dot,
            phi_o_dot: phi_o_ddot,
        },
        los_integral: x.los_integral.map(|_| integral_rate),
        friction,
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

/// Fails when the run has spent `simulation.limits.max_steps` integrator steps.
pub(crate) fn check_budget(time: f64, limits: &Limits, steps: u64) -> Result<(), SnakeError> {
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
pub(crate) fn check_state<D: Dim>(
    x: &LoopState<D>,
    time: f64,
    limits: &Limits,
    steps: u64,
) -> Result<(), SnakeError>
where
    DefaultAllocator: Allocator<D>,
{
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
    let sum = crate::links::sum(&x.plant.q)
        + crate::links::sum(&x.plant.qd)
        + phi_o
        + x.compensator.phi_o_dot;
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
    let d = x.plant.q.nrows();
    let (p_x, p_y) = (x.plant.q[d - 2], x.plant.q[d - 1]);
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
    if let Some(estimate) = &x.friction
        && let Some(&value) = estimate.values().find(|v| !v.is_finite())
    {
        return diverged("friction estimator (estimate, filter, covariance)", value);
    }
    if libm::fabs(phi_o) > limits.max_offset {
        return diverged("compensator offset |phi_o|", phi_o);
    }
    check_budget(time, limits, steps)
}

/// The fixed steps that span `[t, next]` (s): about `step` long, a whole number of them (at least
/// one), so that RK4 lands on every event (output, control instant, period end, ground change)
/// exactly. Returns the count and the fitted step.
pub(crate) fn fitted_steps(t: f64, next: f64, step: f64) -> (u64, f64) {
    let span = next - t;
    let substeps = libm::round(span / step).max(1.0) as u64;
    (substeps, span / substeps as f64)
}

/// The ground changes of a run as events (`robot.ground_changes`): which ground is in force at
/// a time, and when the next change comes. Two times closer than `tolerance` (s) are one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GroundSchedule<'a> {
    changes: &'a GroundChanges,
    tolerance: f64,
}

impl<'a> GroundSchedule<'a> {
    pub(crate) const fn new(changes: &'a GroundChanges, tolerance: f64) -> Self {
        Self { changes, tolerance }
    }

    /// How many changes have happened by `t`, s.
    pub(crate) fn done_by(&self, t: f64) -> usize {
        self.changes
            .iter()
            .take_while(|c| c.at <= t + self.tolerance)
            .count()
    }

    /// `true` when a change falls at `t` (within the tolerance).
    pub(crate) fn changes_at(&self, t: f64) -> bool {
        self.changes
            .iter()
            .any(|c| libm::fabs(c.at - t) <= self.tolerance)
    }

    /// The ground of the last change by `t`; `None` before the first (the robot's own).
    pub(crate) fn in_force(&self, t: f64) -> Option<Ground> {
        self.changes
            .get(self.done_by(t).checked_sub(1)?)
            .map(|c| c.ground)
    }

    /// The time of the first change after `t`, s.
    pub(crate) fn next_after(&self, t: f64) -> Option<f64> {
        self.changes.get(self.done_by(t)).map(|c| c.at)
    }

    /// The plant of `valid` on the ground in force at `t`.
    pub(crate) fn plant_at<N: Links, J: Links, D: Dim>(
        &self,
        valid: &ValidScenarioOf<N, J, D>,
        t: f64,
    ) -> Model<N, J, D>
    where
        DefaultAllocator: ModelStorage<N, J, D>,
    {
        match self.in_force(t) {
            Some(ground) => valid.plant_on(ground),
            None => valid.plant(),
        }
    }
}
