//! The closed loop (paper §VI): the true plant, the controller on the nominal model, an
//! integrator, and samples delivered to an observer, with no allocation.

use crate::control::{Compensator, ControlOutput, Controller, ControllerConfig};
use crate::error::SnakeError;
use crate::integrate::{OdeState, PlantState, Tolerances, dormand_prince_step, rk4_step};
use crate::model::Snake;
use crate::params::{RobotParams, check_positive};
use core::marker::PhantomData;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// How the closed loop is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta with a fixed step. The right choice for the `sign`
    /// switching function, whose discontinuity defeats error control.
    Rk4 {
        /// Step, s, `> 0`; the output interval (and the control period) must be multiples of it.
        step: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with error control, for the continuous switching functions.
    DormandPrince {
        /// Relative tolerance, `> 0`.
        rtol: f64,
        /// Absolute tolerance, `> 0`.
        atol: f64,
        /// Largest step, s, `> 0`.
        max_step: f64,
        /// Smallest step, s, `> 0`: a step-size collapse below it stops the run with an error
        /// instead of crawling forever.
        min_step: f64,
    },
}

/// When the controller runs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum ControlMode {
    /// The paper's continuous-time controller: the law is evaluated at every integrator stage
    /// and the compensator `(φ_o, φ̇_o)` is integrated with the plant.
    Continuous,
    /// A digital controller: the law runs every `period` seconds and its torques and `φ̈_o` are
    /// held in between (zero-order hold).
    Sampled {
        /// Control period, s, `> 0`; a multiple of the RK4 step, and the output interval a
        /// multiple of it.
        period: f64,
    },
}

/// Bounds that declare a run diverged. Every run is also bounded in work: `max_steps`
/// integrator steps at most, whatever the clock says.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Limits {
    /// Largest distance of the robot's CM from the origin, m.
    pub max_distance: f64,
    /// Largest `|q̇_i|`, rad/s or m/s.
    pub max_rate: f64,
    /// Largest `|φ_o|`, rad.
    pub max_offset: f64,
    /// Largest number of integrator steps (accepted or rejected).
    pub max_steps: u64,
}

impl Limits {
    /// Generous defaults: 10 km, 1000 rad/s, 100 rad, 10⁹ steps.
    pub const fn generous() -> Self {
        Self {
            max_distance: 1e4,
            max_rate: 1e3,
            max_offset: 100.0,
            max_steps: 1_000_000_000,
        }
    }
}

/// Duration, sampling and integration of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct SimulationConfig {
    /// Robot time to simulate, s, `> 0`.
    pub duration: f64,
    /// Interval between output samples, s, `> 0` (the first sample is at `t = 0`, the last at
    /// `duration`).
    pub output_interval: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// Continuous or sampled control.
    pub control: ControlMode,
    /// Divergence bounds.
    pub limits: Limits,
}

/// The initial closed-loop state `x(0) = [q, q̇, φ_o, φ̇_o]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct InitialState<const D: usize> {
    /// `q(0)`, length `N + 2`.
    pub q: SVector<f64, D>,
    /// `q̇(0)`, length `N + 2`.
    pub qd: SVector<f64, D>,
    /// The compensator's `(φ_o, φ̇_o)` at `t = 0`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub compensator: Compensator,
}

/// Everything a closed-loop run needs. Write the type as `Scenario<N, N − 1, N + 2>`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Scenario<const N: usize, const J: usize, const D: usize> {
    /// The true robot (the plant's friction is `robot.ct`, `robot.cn`).
    pub robot: RobotParams,
    /// The controller (with its nominal friction).
    pub controller: ControllerConfig<J>,
    /// The initial state.
    pub initial: InitialState<D>,
    /// Duration, output and integration.
    pub simulation: SimulationConfig,
    #[cfg_attr(feature = "serde", serde(skip))]
    links: PhantomData<[(); N]>,
}

impl<const N: usize, const J: usize, const D: usize> Scenario<N, J, D> {
    /// A scenario from its parts.
    pub const fn new(
        robot: RobotParams,
        controller: ControllerConfig<J>,
        initial: InitialState<D>,
        simulation: SimulationConfig,
    ) -> Self {
        Self {
            robot,
            controller,
            initial,
            simulation,
            links: PhantomData,
        }
    }

    /// The paper's scenario (SPEC §5) for `N` links (the paper has `N = 4`): true friction
    /// `c_t = 2, c_n = 20`, nominal `1, 10`; at rest, straight, 5 m off the x-axis
    /// (`p_y = −5`). The gait moves the robot at about 2 cm/s, so closing the 5 m error takes
    /// several hundred seconds (within 5 cm after about 675 s): the run lasts 1000 s, with RK4
    /// at 1 ms and output every 50 ms.
    pub fn paper() -> Self {
        let mut q = SVector::<f64, D>::zeros();
        q[D - 1] = -5.0;
        Self::new(
            RobotParams {
                n_links: N,
                ..RobotParams::paper()
            },
            ControllerConfig::paper(),
            InitialState {
                q,
                qd: SVector::zeros(),
                compensator: Compensator::default(),
            },
            SimulationConfig {
                duration: 1000.0,
                output_interval: 0.05,
                integrator: Integrator::Rk4 { step: 1e-3 },
                control: ControlMode::Continuous,
                limits: Limits::generous(),
            },
        )
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), SnakeError> {
        self.robot.validate()?;
        if self.robot.n_links != N {
            return Err(SnakeError::LinkCountMismatch {
                found: self.robot.n_links,
                expected: N,
            });
        }
        self.controller.validate()?;
        for (field, values) in [
            ("initial.q", self.initial.q.as_slice()),
            ("initial.qd", self.initial.qd.as_slice()),
            (
                "initial.compensator",
                &[
                    self.initial.compensator.phi_o,
                    self.initial.compensator.phi_o_dot,
                ][..],
            ),
        ] {
            if let Some(&value) = values.iter().find(|x| !x.is_finite()) {
                return Err(SnakeError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite",
                });
            }
        }
        self.simulation.validate()
    }
}

impl SimulationConfig {
    /// Checks durations, steps, tolerances and limits (errors name `simulation.<field>`).
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("simulation.duration", self.duration)?;
        check_positive("simulation.output_interval", self.output_interval)?;
        let limits = &self.limits;
        check_positive("simulation.limits.max_distance", limits.max_distance)?;
        check_positive("simulation.limits.max_rate", limits.max_rate)?;
        check_positive("simulation.limits.max_offset", limits.max_offset)?;
        if limits.max_steps == 0 {
            return Err(invalid("simulation.limits.max_steps", 0.0, "must be >= 1"));
        }
        let period = match self.control {
            ControlMode::Continuous => None,
            ControlMode::Sampled { period } => {
                check_positive("simulation.control.period", period)?;
                check_multiple("simulation.output_interval", self.output_interval, period)?;
                Some(period)
            }
        };
        match self.integrator {
            Integrator::Rk4 { step } => {
                check_positive("simulation.integrator.step", step)?;
                check_multiple("simulation.output_interval", self.output_interval, step)?;
                if let Some(period) = period {
                    check_multiple("simulation.control.period", period, step)?;
                }
                let steps = self.duration / step;
                if steps > limits.max_steps as f64 {
                    return Err(invalid(
                        "simulation.duration",
                        self.duration,
                        "needs more RK4 steps than simulation.limits.max_steps",
                    ));
                }
            }
            Integrator::DormandPrince {
                rtol,
                atol,
                max_step,
                min_step,
            } => {
                check_positive("simulation.integrator.rtol", rtol)?;
                check_positive("simulation.integrator.atol", atol)?;
                check_positive("simulation.integrator.max_step", max_step)?;
                check_positive("simulation.integrator.min_step", min_step)?;
                if min_step > max_step {
                    return Err(invalid(
                        "simulation.integrator.min_step",
                        min_step,
                        "must be <= max_step",
                    ));
                }
            }
        }
        Ok(())
    }
}

fn invalid(field: &'static str, value: f64, reason: &'static str) -> SnakeError {
    SnakeError::InvalidParameter {
        field,
        value,
        reason,
    }
}

/// `Ok` if `value` is (to 1e-9 relative) an integer multiple `>= 1` of `unit`.
fn check_multiple(field: &'static str, value: f64, unit: f64) -> Result<(), SnakeError> {
    let ratio = value / unit;
    let rounded = libm::round(ratio);
    if rounded >= 1.0 && libm::fabs(ratio - rounded) <= 1e-9 * rounded {
        Ok(())
    } else {
        Err(invalid(
            field,
            value,
            "must be a whole multiple of the integrator step / control period",
        ))
    }
}

/// The closed-loop state `x = [q, q̇, φ_o, φ̇_o]` (`2N + 6` numbers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopState<const D: usize> {
    /// The robot's `(q, q̇)`.
    pub plant: PlantState<D>,
    /// The compensator's `(φ_o, φ̇_o)`.
    pub compensator: Compensator,
}

impl<const D: usize> OdeState for LoopState<D> {
    fn zip_map(&self, other: &Self, mut f: impl FnMut(f64, f64) -> f64) -> Self {
        Self {
            plant: self.plant.zip_map(&other.plant, &mut f),
            compensator: Compensator {
                phi_o: f(self.compensator.phi_o, other.compensator.phi_o),
                phi_o_dot: f(self.compensator.phi_o_dot, other.compensator.phi_o_dot),
            },
        }
    }
    fn fold(&self, init: f64, mut f: impl FnMut(f64, f64) -> f64) -> f64 {
        let acc = self.plant.fold(init, &mut f);
        let acc = f(acc, self.compensator.phi_o);
        f(acc, self.compensator.phi_o_dot)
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
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct RunStats {
    /// Integrator steps taken (including rejected adaptive steps).
    pub steps: u64,
    /// Rejected adaptive steps.
    pub rejected_steps: u64,
    /// Output samples delivered.
    pub samples: u64,
}

/// Runs `scenario` and hands every output sample to `observer`, in time order.
///
/// On divergence (a non-finite state, a bound of [`Limits`] crossed, a singular compensator,
/// an adaptive step-size collapse or the step budget exhausted) the run stops with the error,
/// which carries the time and the quantity; the samples delivered before it stand.
pub fn simulate<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
    mut observer: impl FnMut(&Sample<J, D>),
) -> Result<RunStats, SnakeError> {
    scenario.validate()?;
    let plant = Snake::<N, J, D>::new(scenario.robot)?;
    let controller = Controller::<N, J, D>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator,
    )?;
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

    let mut x = LoopState {
        plant: PlantState {
            q: scenario.initial.q,
            qd: scenario.initial.qd,
        },
        compensator: scenario.initial.compensator,
    };
    let mut t = 0.0;
    let mut stats = RunStats::default();
    let (mut outputs_done, mut controls_done) = (0u64, 0u64);
    let mut held: Option<ControlOutput<J>> = None;
    let mut adaptive_step = match sim.integrator {
        Integrator::Rk4 { step } => step,
        Integrator::DormandPrince { max_step, .. } => max_step.min(sim.output_interval),
    };
    let evaluate = |t: f64, x: &LoopState<D>| {
        controller
            .evaluate(t, &x.plant.q, &x.plant.qd, &x.compensator)
            .map_err(|e| in_time(e, t))
    };

    loop {
        let next_output = (outputs_done as f64 * sim.output_interval).min(sim.duration);
        if let Some(period) = period
            && controls_done as f64 * period <= t + tolerance
        {
            held = Some(evaluate(t, &x)?);
            controls_done += 1;
        }
        if next_output <= t + tolerance || sim.duration <= t + tolerance {
            let output = match held {
                Some(output) => output,
                None => evaluate(t, &x)?,
            };
            observer(&Sample {
                t,
                state: x,
                output,
            });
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

        // The closed-loop right-hand side: held or live control.
        let rhs = |ts: f64, s: &LoopState<D>| -> Result<LoopState<D>, SnakeError> {
            let output = match held {
                Some(output) => output,
                None => evaluate(ts, s)?,
            };
            loop_rate(&plant, s, &output).map_err(|e| in_time(e, ts))
        };

        match sim.integrator {
            Integrator::Rk4 { step } => {
                let span = next_event - t;
                let substeps = libm::round(span / step).max(1.0) as u64;
                let h = span / substeps as f64;
                for i in 0..substeps {
                    let ts = t + i as f64 * h;
                    x = rk4_step(ts, &x, h, rhs)?;
                    stats.steps += 1;
                    check_state(&x, ts + h, &sim.limits, stats.steps)?;
                }
            }
            Integrator::DormandPrince {
                rtol,
                atol,
                max_step,
                min_step,
            } => {
                let tol = Tolerances { rtol, atol };
                let mut ts = t;
                while next_event - ts > tolerance {
                    let remaining = next_event - ts;
                    let h = adaptive_step.min(remaining);
                    let (candidate, error) = dormand_prince_step(ts, &x, h, tol, rhs)?;
                    stats.steps += 1;
                    let accepted = error <= 1.0 && candidate.is_finite();
                    if accepted {
                        x = candidate;
                        ts = if h >= remaining { next_event } else { ts + h };
                        check_state(&x, ts, &sim.limits, stats.steps)?;
                    } else {
                        stats.rejected_steps += 1;
                        check_budget(ts, &sim.limits, stats.steps)?;
                    }
                    // Standard controller: safety 0.9, growth in [0.2, 5].
                    let factor = if error.is_finite() && error > 0.0 {
                        (0.9 * libm::pow(error, -0.2)).clamp(0.2, 5.0)
                    } else if error == 0.0 {
                        5.0
                    } else {
                        0.2
                    };
                    // Do not let an event clipping shrink the step for what follows.
                    let base = if accepted && h >= remaining {
                        adaptive_step.max(h)
                    } else {
                        h
                    };
                    adaptive_step = (base * factor).min(max_step);
                    if adaptive_step < min_step {
                        return Err(SnakeError::Diverged {
                            time: ts,
                            quantity: "adaptive step size (below simulation.integrator.min_step)",
                            value: adaptive_step,
                        });
                    }
                }
            }
        }
        t = next_event;
    }
}

/// The closed loop's right-hand side `ẋ` at `(t, x)` with the controller evaluated there: the
/// plant under the controller's torques, and the compensator driven by its `φ̈_o`
/// (continuous-time control, as in the paper).
pub fn closed_loop_rate<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    controller: &Controller<N, J, D>,
    t: f64,
    x: &LoopState<D>,
) -> Result<LoopState<D>, SnakeError> {
    let output = controller.evaluate(t, &x.plant.q, &x.plant.qd, &x.compensator)?;
    loop_rate(plant, x, &output)
}

/// `ẋ` for a given control output (held or live).
fn loop_rate<const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D>,
    x: &LoopState<D>,
    output: &ControlOutput<J>,
) -> Result<LoopState<D>, SnakeError> {
    Ok(LoopState {
        plant: plant.plant_rate(&x.plant, &output.torques)?,
        compensator: Compensator {
            phi_o: x.compensator.phi_o_dot,
            phi_o_dot: output.phi_o_ddot,
        },
    })
}

/// Attaches the simulation time to an error raised by a model or controller evaluation.
fn in_time(error: SnakeError, time: f64) -> SnakeError {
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
fn check_state<const D: usize>(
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
    if let Some(&value) = x.plant.q.iter().find(|v| !v.is_finite()) {
        return diverged("q", value);
    }
    if let Some(&value) = x.plant.qd.iter().find(|v| !v.is_finite()) {
        return diverged("qd", value);
    }
    let phi_o = x.compensator.phi_o;
    if !phi_o.is_finite() || !x.compensator.phi_o_dot.is_finite() {
        return diverged("compensator (phi_o, phi_o_dot)", phi_o);
    }
    let distance = libm::hypot(x.plant.q[D - 2], x.plant.q[D - 1]);
    if distance > limits.max_distance {
        return diverged("distance of the CM from the origin |p|", distance);
    }
    let rate = x.plant.qd.amax();
    if rate > limits.max_rate {
        return diverged("largest velocity |qd_i|", rate);
    }
    if libm::fabs(phi_o) > limits.max_offset {
        return diverged("compensator offset |phi_o|", phi_o);
    }
    check_budget(time, limits, steps)
}
