//! The closed-loop control law: partial feedback linearisation on the nominal model (eq. (26)),
//! sliding-mode joint tracking (eq. (40)–(46)) and the sliding-mode head-angle compensator
//! (eq. (52)–(57)) steered by line-of-sight guidance (eq. (59)).

use super::adaptation::{FrictionObserver, momentum_and_regressor};
pub use super::config::{ControllerConfig, HeadControl, JointControl};
use super::gait::{GaitReference, PhaseStep};
use super::law::{Composition, Feedback, pd};
use super::path::{PathFrame, PathProgress, PreparedPath, wrap_angle};
pub(crate) use super::state::ControlAction;
pub use super::state::{Compensator, ControlOutput, ControllerState};
use crate::error::SnakeError;
use crate::fluid::Fluid;
use crate::links::{Links, sum};
use crate::model::{LinkMotion, Model, ModelStorage};
use crate::params::RobotParams;
use crate::pfl::Linearized;
use crate::real::Real;
use crate::validate::check_non_negative;
use crate::validate::ensure_finite;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, SMatrix, Vector2, Vector3};

mod adaptive;

/// The path-following controller: the control law plus, for sampled use, the compensator state.
///
/// [`Controller::evaluate`] is the pure law (continuous-time use: the compensator and the
/// integral LOS state are part of the integrated state). [`Controller::step`] is the digital
/// controller: it evaluates the law with its own [`ControllerState`], and advances that state
/// over the sampling interval with the output held (zero-order hold), as firmware would.
///
/// # Example
/// The paper's controller run as firmware would, every 10 ms, on the robot it controls (RK4
/// steps of 1 ms with the torques held between control instants):
/// ```
/// use snake_core::{Compensator, Controller, ControllerConfig, PlantState, RobotParams, Snake};
/// use core::ops::ControlFlow;
///
/// let robot = RobotParams::paper();
/// let plant = Snake::<4, 3, 6>::new(robot)?;
/// let mut controller =
///     Controller::<4, 3, 6>::new(robot, ControllerConfig::default(), Compensator::default())?;
/// // At rest, straight, 5 m to the right of the path (the x-axis).
/// let mut x = PlantState { q: [0.0, 0.0, 0.0, 0.0, 0.0, -5.0].into(), qd: Default::default() };
/// for k in 0..100 {
///     let output = controller.step(k as f64 * 0.01, &x.q, &x.qd, 0.01)?;
///     let held = [output.torques; 10];
///     snake_core::rollout(&plant, &x.clone(), &held, 1e-3, |_, state| {
///         x = *state;
///         ControlFlow::Continue(())
///     })?;
/// }
/// // After a second the joints follow the gait and the head turns towards the path.
/// assert!(x.q[3] > 0.0);
/// # Ok::<(), snake_core::SnakeError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerOf<N: Links, J: Links, D: Dim, T: Real = f64>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    nominal: Model<N, J, D, T>,
    config: ControllerConfig<J>,
    /// The gait's turn by its phase shift, computed once.
    phase_step: PhaseStep<T>,
    /// The path's constant geometry, computed once.
    path: PreparedPath<T>,
    /// `K` and `γ` of the joint-tracking law in the scalar (`joint_control.k`, `.gamma`).
    joint_k: OVector<T, J>,
    joint_gamma: OVector<T, J>,
    /// The smallest `|Σβ|` the compensator divides by: the configured
    /// `head_control.min_beta_sum`, or the scalar's floor [`Real::MIN_BETA_SUM`] if larger.
    min_beta_sum: T,
    /// The friction estimator, with `controller.adaptation = "friction"`.
    observer: Option<FrictionObserver<T>>,
    state: ControllerState<T>,
}

/// The controller of a robot whose lengths are fixed at compile time: `N` links, `J = N − 1`,
/// `D = N + 2` (the `no_std`, allocation-free controller; `Copy`).
pub type Controller<const N: usize, const J: usize, const D: usize, T = f64> =
    ControllerOf<Const<N>, Const<J>, Const<D>, T>;

/// The controller of a robot whose number of links is chosen at run time (`robot.n_links`,
/// any `N ≥ 2`): the same law as [`Controller`], computed in heap vectors. Needs `alloc`.
#[cfg(feature = "alloc")]
pub type DynController<T = f64> = ControllerOf<nalgebra::Dyn, nalgebra::Dyn, nalgebra::Dyn, T>;

impl<T: Real, const N: usize, const J: usize, const D: usize> Copy for Controller<N, J, D, T> {}

impl<T: Real, N: Links, J: Links, D: Dim> ControllerOf<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// A controller for the robot `robot` (its geometry and inertia; its ground or fluid is
    /// replaced by `config.nominal_fluid` if given, else by the viscous ground
    /// `config.nominal_friction`), starting with the compensator state `compensator`.
    pub fn new(
        robot: RobotParams,
        config: ControllerConfig<J>,
        compensator: Compensator<T>,
    ) -> Result<Self, SnakeError> {
        let joints = robot.n_links.saturating_sub(1);
        let config = config.for_joints(joints);
        config.validate()?;
        ensure_finite("compensator", &[compensator.phi_o, compensator.phi_o_dot])?;
        let nominal = Model::new(config.nominal_robot(robot))?;
        config.check_lengths(joints)?;
        Ok(Self::from_parts(nominal, config, compensator.into()))
    }

    /// [`Controller::new`] of arguments already checked (a [`ValidScenario`]'s).
    ///
    /// [`ValidScenario`]: crate::scenario::ValidScenario
    pub(crate) fn from_valid(
        robot: RobotParams,
        config: ControllerConfig<J>,
        compensator: Compensator<T>,
    ) -> Self {
        let nominal = Model::from_valid(config.nominal_robot(robot));
        Self::from_parts(nominal, config, compensator.into())
    }

    /// The controller of a (validated) nominal model and configuration, with the derived
    /// constants worked out in the scalar.
    fn from_parts(
        nominal: Model<N, J, D, T>,
        config: ControllerConfig<J>,
        mut state: ControllerState<T>,
    ) -> Self {
        let observer = config
            .adaptation
            .friction()
            .map(|settings| FrictionObserver::new(settings, config.nominal_friction));
        if let Some(observer) = &observer
            && state.friction.is_none()
        {
            // A new controller: its filter starts at its first step.
            state.friction = Some(observer.fresh(Vector3::zeros()));
        }
        Self {
            observer,
            nominal,
            phase_step: config.gait.phase_step(),
            path: config.guidance.path.prepared(),
            joint_k: config.joint_control.k.map(T::of),
            joint_gamma: config.joint_control.gamma.map(T::of),
            min_beta_sum: T::of(config.head_control.min_beta_sum.max(T::MIN_BETA_SUM)),
            config,
            state,
        }
    }

    /// The same controller computing in `U` (an `f32` copy of a validated `f64` controller,
    /// or a dual-number one for derivatives): the model and the state converted through their
    /// `f64` values, the derived constants worked out again in `U`.
    pub fn cast<U: Real>(&self) -> ControllerOf<N, J, D, U> {
        ControllerOf::from_parts(self.nominal.cast(), self.config.clone(), self.state.cast())
    }

    /// Replaces the controller's state (restoring a saved controller, or a reset). An adaptive
    /// controller given no friction estimate starts again from `nominal_friction` (its filter
    /// restarted at its next step if `progress` is `None`); a friction estimate for a
    /// controller that does not adapt is an error.
    pub fn set_state(&mut self, mut state: ControllerState<T>) -> Result<(), SnakeError> {
        state.check_finite()?;
        if let Some(progress) = &state.progress {
            self.config.guidance.path.check_progress(progress)?;
        }
        match (&self.observer, &state.friction) {
            (None, Some(_)) => {
                return Err(SnakeError::invalid_choice(
                    "friction_estimate",
                    "this controller does not adapt (controller.adaptation is none)",
                ));
            }
            (Some(observer), None) => {
                state.friction = Some(observer.fresh(Vector3::zeros()));
            }
            _ => {}
        }
        self.state = state;
        Ok(())
    }

    /// The whole state [`Controller::step`] carries.
    pub const fn state(&self) -> &ControllerState<T> {
        &self.state
    }

    /// The configuration.
    pub const fn config(&self) -> &ControllerConfig<J> {
        &self.config
    }

    /// The nominal model the controller linearises.
    pub const fn nominal_model(&self) -> &Model<N, J, D, T> {
        &self.nominal
    }

    /// The current compensator state (used by [`Controller::step`]).
    pub const fn compensator(&self) -> Compensator<T> {
        self.state.compensator
    }

    /// One sampled control step at time `t` (s) from the measured state `(q, q̇)`: evaluates the
    /// law with the controller's state, then advances that state over the coming `dt` seconds
    /// with `φ̈_o` and `ė_int` held, and keeps the projection on the path for the next step.
    /// Returns the torques to hold for `dt` and the diagnostics.
    pub fn step(
        &mut self,
        t: T,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        dt: T,
    ) -> Result<ControlOutput<J, T>, SnakeError> {
        check_non_negative("dt", dt.to_f64())?;
        let motion = self.nominal.link_motion(q, qd);
        if self.state.progress.is_none()
            && let Some(kept) = &mut self.state.friction
        {
            // A new or reset controller starts its filter here, keeping its estimate.
            kept.momentum = momentum_and_regressor(&self.nominal, &motion).0;
            kept.regressor = SMatrix::zeros();
        }
        let output = self.evaluate_with(t, q, qd, &self.state, &motion)?;
        let friction = match (&self.observer, &self.state.friction) {
            (Some(observer), Some(estimate)) => Some(observer.advanced(
                estimate,
                &observer.rate(&self.nominal, &motion, estimate),
                dt,
            )),
            _ => self.state.friction,
        };
        self.state = ControllerState {
            compensator: self.state.compensator.advanced(output.phi_o_ddot, dt),
            los_integral: self.state.los_integral + dt * output.heading.integral_rate,
            progress: Some(output.heading.frame.progress),
            friction,
        };
        Ok(output)
    }

    /// The control law at time `t` (s), robot state `(q, q̇)` (length `N + 2`) and controller
    /// state (the projection on the path is tracked from `state.progress`; the output's
    /// `heading.frame.progress` is the new one).
    pub fn evaluate(
        &self,
        t: T,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
    ) -> Result<ControlOutput<J, T>, SnakeError> {
        self.evaluate_with(t, q, qd, state, &self.nominal.link_motion(q, qd))
    }

    /// [`Controller::evaluate`] from the state's [`LinkMotion`] (computed by the nominal model
    /// or by a plant that shares it).
    pub(crate) fn evaluate_with(
        &self,
        t: T,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
        motion: &LinkMotion<N, T>,
    ) -> Result<ControlOutput<J, T>, SnakeError> {
        let gait = self.gait_reference(t);
        let friction = self.friction_used(state);
        match &self.nominal.params().fluid {
            None => self.with_estimate(state, |model| {
                let pfl = model.linearization_on_ground(motion);
                self.law_linearized(t, &gait, q, qd, state, &pfl, friction)
            }),
            Some(fluid) => self.law_in_fluid(fluid, t, &gait, q, qd, state, motion),
        }
    }

    /// What a closed loop integrates of [`Controller::evaluate_with`], given the gait reference
    /// at `t` (`self.gait_reference(t)`, which a loop may remember across its stages at the
    /// same time): the same numbers, without assembling the diagnostics.
    pub(crate) fn act_with(
        &self,
        t: T,
        gait: &GaitReference<J, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
        motion: &LinkMotion<N, T>,
    ) -> Result<ControlAction<J, T>, SnakeError> {
        match &self.nominal.params().fluid {
            None => {
                let friction = self.friction_used(state);
                self.with_estimate(state, |model| {
                    let pfl = model.linearization_on_ground(motion);
                    self.law_linearized(t, gait, q, qd, state, &pfl, friction)
                        .map(ControlOutput::into_action)
                })
            }
            Some(fluid) => self
                .law_in_fluid(fluid, t, gait, q, qd, state, motion)
                .map(ControlOutput::into_action),
        }
    }

    /// The turn by the configured gait's phase shift, for a gait of the same phase shift (its
    /// amplitude and frequency may differ): [`Gait::reference_turning`].
    pub(crate) const fn phase_step(&self) -> &PhaseStep<T> {
        &self.phase_step
    }

    /// [`Path::track`](super::Path::track) on the controller's path: the projection of `p` (m)
    /// tracked from `progress`.
    pub(crate) fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        self.config
            .guidance
            .path
            .track_prepared(&self.path, progress, p)
    }

    /// [`Path::frame`](super::Path::frame) on the controller's path: the frame of a point `p`
    /// (m) moving at `p_dot` (m/s) with acceleration `p_ddot` (m/s²), tracked from `progress`.
    pub(crate) fn path_frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        self.config
            .guidance
            .path
            .frame_prepared(&self.path, progress, p, p_dot, p_ddot)
    }

    /// The gait's `S`, `Ṡ`, `S̈` at time `t`, s (eq. (37)).
    pub(crate) fn gait_reference(&self, t: T) -> GaitReference<J, T> {
        let gait = &self.config.gait;
        gait.reference_turning(
            self.nominal.joints(),
            T::of(gait.frequency) * t,
            &self.phase_step,
        )
    }

    /// The control law of a controller whose nominal model swims. Out of line: the crawling
    /// robot's control law keeps its code.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)] // the law's arguments and the fluid it dispatched on
    fn law_in_fluid(
        &self,
        fluid: &Fluid,
        t: T,
        gait_ref: &GaitReference<J, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
        motion: &LinkMotion<N, T>,
    ) -> Result<ControlOutput<J, T>, SnakeError> {
        let pfl = self.nominal.linearization_in_fluid(fluid, motion);
        self.law_linearized(t, gait_ref, q, qd, state, &pfl, Vector2::zeros())
    }

    /// The control law with the gait reference at `t` given, on the nominal model's
    /// linearisation `pfl` at the state; inlined into both callers, so that
    /// [`Controller::act_with`] computes only what its action needs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the law's arguments and the friction it used
    fn law_linearized(
        &self,
        t: T,
        gait_ref: &GaitReference<J, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
        pfl: &impl Linearized<J, T>,
        friction_estimate: Vector2<T>,
    ) -> Result<ControlOutput<J, T>, SnakeError> {
        let compensator = &state.compensator;
        let ControllerConfig {
            head_control,
            switching,
            guidance,
            ..
        } = &self.config;
        let (drift, beta) = (pfl.drift(), pfl.head_response());
        // The indices of θ_N and p in q: N − 1 and N, N + 1.
        let (j, n) = (self.nominal.joints().value(), self.nominal.n_links());

        // Guidance (eq. (59)); on a ground p̈ = (f_x, f_y) does not depend on the input (eq.
        // (30)–(31)). In a fluid it does (added mass): the drift is p̈ at ϑ = 0, and the part
        // the joints add is left to the robust gain (docs/model.md §11).
        let p = Vector2::new(q[n], q[n + 1]);
        let progress = state.progress.unwrap_or_else(|| guidance.path.locate(&p));
        let frame = self.path_frame(
            &progress,
            &p,
            &Vector2::new(qd[n], qd[n + 1]),
            &Vector2::new(drift[1], drift[2]),
        );
        let heading = guidance.heading(frame, state.los_integral);
        let head_error = wrap_angle(heading.theta - q[j]);
        let head_error_rate = heading.theta_dot - qd[j];
        let lambda = T::of(head_control.lambda);
        let head_surface = head_error_rate + lambda * head_error;

        // The joint offset: the compensator's state, or the PD law's proportional heading law
        // on the mean link angle.
        let composition = self.config.law.composition();
        let offset = match composition {
            Composition::ModelFree { heading_gain, .. } => {
                let links = T::of(n as f64);
                let mean_angle = sum(&self.nominal.link_angles(q)) / links;
                let mean_rate = sum(&self.nominal.link_angles(qd)) / links;
                pd::offset(heading_gain, &heading, mean_angle, mean_rate)
            }
            Composition::ModelBased(_) => *compensator,
        };

        let JointTracking {
            reference: joint_reference,
            error: joint_error,
            error_rate: joint_error_rate,
            surface: joint_surface,
        } = self.joint_tracking(gait_ref, &offset, q, qd);
        let beta_sum = sum(beta);

        let (mut torques, joint_acceleration_command, phi_o_ddot) = match composition {
            Composition::ModelFree { kp, kd, .. } => (
                pd::torques(kp, kd, &joint_error, &joint_error_rate),
                self.nominal.joint_zeros(),
                T::zero(),
            ),
            Composition::ModelBased(feedback) => {
                // The feedback term γ_θσ(s_θ), or its linear replacement.
                let head_feedback =
                    feedback.head(head_control.gamma_theta, switching, head_surface);
                let acceleration_without_offset = self.acceleration_without_offset(
                    feedback,
                    gait_ref,
                    &joint_error_rate,
                    &joint_surface,
                );

                // The dynamic compensator (eq. (57)). Below the bound, or NaN (incomparable).
                if matches!(
                    beta_sum.abs().partial_cmp(&self.min_beta_sum),
                    None | Some(core::cmp::Ordering::Less)
                ) {
                    check_inputs(t, q, qd, state)?;
                    return Err(SnakeError::SingularCompensator {
                        time: t.to_f64(),
                        sum: beta_sum.to_f64(),
                        threshold: self.min_beta_sum.to_f64(),
                    });
                }
                let phi_o_ddot =
                    (heading.theta_ddot - drift[0] - beta.dot(&acceleration_without_offset)
                        + lambda * head_error_rate
                        + head_feedback)
                        / beta_sum;
                let command = with_offset_acceleration(acceleration_without_offset, phi_o_ddot);
                (pfl.joint_torques(&command), command, phi_o_ddot)
            }
        };
        // One check of the result catches a non-finite input: every input reaches the torques
        // or φ̈_o, except through `sign`'s σ(NaN) = 0, the rotation and translation
        // invariance of the model (φ_o, θ_N, p) and an unused integral state, which are added
        // in as `0 · x` (NaN for a non-finite x). Finite inputs so extreme that the law
        // overflowed (ω = 1e308) must not come out as NaN torques either.
        let invariant =
            T::zero() * (compensator.phi_o + q[j] + q[n] + q[n + 1] + state.los_integral);
        if !(sum(&torques) + phi_o_ddot + offset.phi_o + invariant).is_finite() {
            check_inputs(t, q, qd, state)?;
            return Err(SnakeError::Overflow {
                quantity: if phi_o_ddot.is_finite() {
                    "joint torques"
                } else {
                    "compensator input phi_o_ddot"
                },
            });
        }
        let torque_limited = self.limit_torques(&mut torques);
        Ok(ControlOutput {
            torques,
            torque_limited,
            joint_acceleration_command,
            gait: gait_ref.clone(),
            joint_reference,
            joint_error,
            joint_error_rate,
            joint_surface,
            heading,
            head_error,
            head_error_rate,
            head_surface,
            compensator: offset,
            los_integral: state.los_integral,
            phi_o_ddot,
            beta_sum,
            friction_estimate,
        })
    }

    /// The joint torques that make the joints track `gait + offset` by the configured law
    /// alone, with the joint offset given instead of steered by the head-angle compensator:
    /// for a caller that steers the robot itself (a learned policy, a planner). With the
    /// `sliding_mode` and `linear` laws this is the PFL (eq. (26)) of the commanded joint
    /// acceleration `ϑ = S̈ + KΦ̇ + γσ(s) + φ̈_o` (eq. (44)) on the nominal model, `φ̈_o` =
    /// `offset_acceleration` (rad/s²); with `pd`, `k_p Φ + k_d Φ̇`. The joint errors are those
    /// of `φ_ref = S + φ_o` (eq. (39)–(40), (50)). `torque_limit` applies. An adaptive
    /// controller linearises on its current friction estimate.
    pub fn track_joints(
        &self,
        gait: &GaitReference<J, T>,
        offset: &Compensator<T>,
        offset_acceleration: T,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
    ) -> Result<OVector<T, J>, SnakeError> {
        self.track_joints_with(
            gait,
            offset,
            offset_acceleration,
            q,
            qd,
            &self.nominal.link_motion(q, qd),
            &self.state,
        )
    }

    /// [`Controller::track_joints`] from the state's [`LinkMotion`], linearised on the
    /// friction estimate of `state` (if the controller adapts).
    #[allow(clippy::too_many_arguments)] // track_joints' arguments and the state's estimate
    pub(crate) fn track_joints_with(
        &self,
        gait: &GaitReference<J, T>,
        offset: &Compensator<T>,
        offset_acceleration: T,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        motion: &LinkMotion<N, T>,
        state: &ControllerState<T>,
    ) -> Result<OVector<T, J>, SnakeError> {
        let tracking = self.joint_tracking(gait, offset, q, qd);
        let mut torques = match self.config.law.composition() {
            Composition::ModelFree { kp, kd, .. } => {
                pd::torques(kp, kd, &tracking.error, &tracking.error_rate)
            }
            Composition::ModelBased(feedback) => {
                let command = with_offset_acceleration(
                    self.acceleration_without_offset(
                        feedback,
                        gait,
                        &tracking.error_rate,
                        &tracking.surface,
                    ),
                    offset_acceleration,
                );
                match &self.nominal.params().fluid {
                    None => self.with_estimate(state, |model| {
                        model
                            .linearization_on_ground(motion)
                            .joint_torques(&command)
                    }),
                    Some(fluid) => self
                        .nominal
                        .linearization_in_fluid(fluid, motion)
                        .joint_torques(&command),
                }
            }
        };
        let (j, n) = (self.nominal.joints().value(), self.nominal.n_links());
        if !(sum(&torques) + T::zero() * (q[j] + q[n] + q[n + 1])).is_finite() {
            ensure_finite("q", q.as_slice())?;
            ensure_finite("qd", qd.as_slice())?;
            ensure_finite(
                "offset",
                &[offset.phi_o, offset.phi_o_dot, offset_acceleration],
            )?;
            return Err(SnakeError::Overflow {
                quantity: "joint torques",
            });
        }
        self.limit_torques(&mut torques);
        Ok(torques)
    }

    /// The joint references `φ_ref = S + φ_o` (eq. (50)), errors `Φ = φ_ref − φ` (eq. (39)),
    /// their rates and the sliding variables `s = Φ̇ + KΦ` (eq. (40)).
    #[inline(always)]
    fn joint_tracking(
        &self,
        gait: &GaitReference<J, T>,
        offset: &Compensator<T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
    ) -> JointTracking<J, T> {
        // Entry by entry, over the joints (`q`'s first `N − 1` entries are `φ`): nalgebra's
        // whole-vector operations iterate slowly at a long length (`Links::vector`).
        let joints = self.nominal.joints();
        let reference = joints.vector(|k| gait.s[k] + offset.phi_o);
        let error = joints.vector(|k| reference[k] - q[k]);
        let error_rate = joints.vector(|k| (gait.s_dot[k] + offset.phi_o_dot) - qd[k]);
        let surface = joints.vector(|k| error_rate[k] + self.joint_k[k] * error[k]);
        JointTracking {
            reference,
            error,
            error_rate,
            surface,
        }
    }

    /// The commanded joint acceleration without `φ̈_o`: `S̈ + KΦ̇ + γσ(s)` (eq. (44)), or
    /// `S̈ + KΦ̇ + k_s s` for the linear law: the model-based law's joint feedback.
    #[inline(always)]
    fn acceleration_without_offset(
        &self,
        feedback: Feedback,
        gait: &GaitReference<J, T>,
        error_rate: &OVector<T, J>,
        surface: &OVector<T, J>,
    ) -> OVector<T, J> {
        let feedback = feedback.joint(&self.joint_gamma, &self.config.switching, surface);
        &gait.s_ddot + self.joint_k.component_mul(error_rate) + feedback
    }

    /// Clamps the torques to `±torque_limit` (if any); `true` when one was clipped.
    #[inline(always)]
    fn limit_torques(&self, torques: &mut OVector<T, J>) -> bool {
        match self.config.joint_control.torque_limit {
            Some(limit) => {
                let limit = T::of(limit);
                let limited = torques.amax() > limit;
                torques.apply(|tau| *tau = tau.clamp(-limit, limit));
                limited
            }
            None => false,
        }
    }
}

/// The joint-tracking terms of [`Controller::joint_tracking`], each of length `N − 1`.
struct JointTracking<J: Dim, T: Real>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    /// `φ_ref = S + φ_o`, rad.
    reference: OVector<T, J>,
    /// `Φ = φ_ref − φ`, rad.
    error: OVector<T, J>,
    /// `Φ̇`, rad/s.
    error_rate: OVector<T, J>,
    /// `s = Φ̇ + KΦ`, rad/s.
    surface: OVector<T, J>,
}

/// The commanded joint accelerations `ϑ = (S̈ + KΦ̇ + γσ(s)) + φ̈_o` (eq. (44)): the offset's
/// acceleration added to every joint's, in place.
#[inline(always)]
fn with_offset_acceleration<T: Real, J: Dim>(
    mut acceleration: OVector<T, J>,
    offset_acceleration: T,
) -> OVector<T, J>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    for joint in acceleration.as_mut_slice() {
        *joint += offset_acceleration;
    }
    acceleration
}

/// [`SnakeError::NonFiniteInput`] naming the first non-finite argument of the control law
/// (on error paths only).
#[cold]
#[inline(never)]
fn check_inputs<T: Real, D: Dim>(
    t: T,
    q: &OVector<T, D>,
    qd: &OVector<T, D>,
    state: &ControllerState<T>,
) -> Result<(), SnakeError>
where
    DefaultAllocator: nalgebra::allocator::Allocator<D>,
{
    ensure_finite("t", &[t])?;
    ensure_finite("q", q.as_slice())?;
    ensure_finite("qd", qd.as_slice())?;
    state.check_finite()
}
