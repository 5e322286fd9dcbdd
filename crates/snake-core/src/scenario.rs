//! The scenario: everything a closed-loop run needs (robot, controller, initial state,
//! simulation settings), its defaults (the paper's §VI values) and its validation.
//!
//! Every section and field except `robot` may be left out of a document and takes the paper's
//! value; a variant whose parameters all have defaults may be written as its bare name
//! (`switching = "saturation"`). Validation runs here, once, and names every field by its
//! dotted path from the document's root.

use crate::control::{Compensator, ControllerConfig, ControllerOf, Switching};
use crate::error::SnakeError;
use crate::ground::Ground;
use crate::links::Links;
use crate::model::{Model, ModelStorage};
use crate::params::RobotParams;
use crate::validate::{check_each, check_finite, check_positive};
use core::marker::PhantomData;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, U1};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

mod presets;

pub use presets::{PRESETS, preset_link_count};

/// How the closed loop is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta with a fixed step (the default, with `step = 0.001`).
    /// The right choice for the `sign` switching function, whose discontinuity defeats error
    /// control. `"rk4"` alone means the default step.
    Rk4 {
        /// Step, s, `> 0`; the output interval (and the control period) must be whole
        /// multiples of it. Default 0.001.
        #[cfg_attr(feature = "serde", serde(default = "Integrator::default_rk4_step"))]
        step: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with error control, for the continuous switching
    /// functions (`saturation`, `tanh`) or sampled control. `"dormand_prince"` alone means the
    /// default tolerances.
    DormandPrince {
        /// Relative tolerance, `> 0`. Default 1e-8.
        #[cfg_attr(feature = "serde", serde(default = "Integrator::default_rtol"))]
        rtol: f64,
        /// Absolute tolerance, `> 0`. Default 1e-10.
        #[cfg_attr(feature = "serde", serde(default = "Integrator::default_atol"))]
        atol: f64,
        /// Largest step, s, `> 0`. Default 0.05.
        #[cfg_attr(feature = "serde", serde(default = "Integrator::default_max_step"))]
        max_step: f64,
        /// Smallest step, s, `> 0` and `<= max_step`: a step-size collapse below it stops the
        /// run with an error instead of crawling forever. Default 1e-10.
        #[cfg_attr(feature = "serde", serde(default = "Integrator::default_min_step"))]
        min_step: f64,
    },
}

impl Integrator {
    /// The default RK4 step, s.
    pub const fn default_rk4_step() -> f64 {
        1e-3
    }
    /// The default relative tolerance of Dormand–Prince.
    pub const fn default_rtol() -> f64 {
        1e-8
    }
    /// The default absolute tolerance of Dormand–Prince.
    pub const fn default_atol() -> f64 {
        1e-10
    }
    /// The default largest Dormand–Prince step, s.
    pub const fn default_max_step() -> f64 {
        0.05
    }
    /// The default smallest Dormand–Prince step, s.
    pub const fn default_min_step() -> f64 {
        1e-10
    }

    /// Dormand–Prince 5(4) with the default tolerances.
    pub const fn dormand_prince() -> Self {
        Self::DormandPrince {
            rtol: Self::default_rtol(),
            atol: Self::default_atol(),
            max_step: Self::default_max_step(),
            min_step: Self::default_min_step(),
        }
    }
}

impl Default for Integrator {
    /// RK4 at 1 ms, the paper scenario's integrator.
    fn default() -> Self {
        Self::Rk4 {
            step: Self::default_rk4_step(),
        }
    }
}

/// When the controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum ControlMode {
    /// The paper's continuous-time controller (the default): the law is evaluated at every
    /// integrator stage and the compensator `(φ_o, φ̇_o)` is integrated with the plant.
    #[default]
    Continuous,
    /// A digital controller: the law runs every `period` seconds and its torques and `φ̈_o` are
    /// held in between (zero-order hold). `"sampled"` alone means a 1 ms period.
    Sampled {
        /// Control period, s, `> 0`; a whole multiple of the RK4 step, and the output interval
        /// a whole multiple of it. Default 0.001.
        #[cfg_attr(feature = "serde", serde(default = "ControlMode::default_period"))]
        period: f64,
    },
}

impl ControlMode {
    /// The default control period of sampled control, s.
    pub const fn default_period() -> f64 {
        1e-3
    }
}

/// Bounds that declare a run diverged. Every run is also bounded in work: `max_steps`
/// integrator steps at most, whatever the clock says.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Limits {
    /// Largest distance of the robot's CM from the origin, m, `> 0`. Default 10000.
    pub max_distance: f64,
    /// Largest `|q̇_i|`, rad/s or m/s, `> 0`. Default 1000.
    pub max_rate: f64,
    /// Largest `|φ_o|`, rad, `> 0`. Default 100.
    pub max_offset: f64,
    /// Largest number of integrator steps (accepted or rejected), `>= 1`. Default 10⁹.
    pub max_steps: u64,
}

impl Default for Limits {
    /// Generous bounds: 10 km, 1000 rad/s, 100 rad, 10⁹ steps.
    fn default() -> Self {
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
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct SimulationConfig {
    /// Robot time to simulate, s, `> 0`. Default 1000.
    pub duration: f64,
    /// Interval between output samples, s, `> 0` (the first sample is at `t = 0`, the last at
    /// `duration`). Default 0.05.
    pub output_interval: f64,
    /// The integrator: `rk4` (default, 1 ms step) or `dormand_prince`.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(schema_with = "crate::schema::bare_or_tagged::<Integrator>")
    )]
    pub integrator: Integrator,
    /// Continuous (default) or sampled control.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(schema_with = "crate::schema::bare_or_tagged::<ControlMode>")
    )]
    pub control: ControlMode,
    /// Divergence bounds. Default: generous (10 km, 1000 rad/s, 100 rad, 10⁹ steps).
    pub limits: Limits,
}

impl Default for SimulationConfig {
    /// The paper scenario's run: 1000 s, output every 50 ms, RK4 at 1 ms, continuous control.
    fn default() -> Self {
        Self {
            duration: 1000.0,
            output_interval: 0.05,
            integrator: Integrator::default(),
            control: ControlMode::default(),
            limits: Limits::default(),
        }
    }
}

/// The initial closed-loop state `x(0) = [q, q̇, φ_o, φ̇_o]`, for `D = N + 2` coordinates.
///
/// A document writes `q` and `qd` as plain lists whatever the storage.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize),
    serde(
        default = "InitialState::<D>::default",
        deny_unknown_fields,
        bound = ""
    )
)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(rename = "InitialState", bound = "OVector<f64, D>: serde::Serialize")
)]
pub struct InitialState<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// `q(0) = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`, rad and m, `N + 2` finite values. Default: straight,
    /// heading along +x, 5 m to the right of the x-axis (`p_y = −5`), the paper's start.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::coordinate_values")
    )]
    #[cfg_attr(feature = "schemars", schemars(with = "crate::schema::Values"))]
    pub q: OVector<f64, D>,
    /// `q̇(0)`, rad/s and m/s, `N + 2` finite values. Default: at rest.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::coordinate_values")
    )]
    #[cfg_attr(feature = "schemars", schemars(with = "crate::schema::Values"))]
    pub qd: OVector<f64, D>,
    /// The compensator's `(φ_o, φ̇_o)` at `t = 0`, finite. Default zero.
    pub compensator: Compensator,
}

impl<const D: usize> Copy for InitialState<Const<D>> {}

#[cfg(feature = "serde")]
impl<D: Dim> Serialize for InitialState<D>
where
    DefaultAllocator: Allocator<D>,
{
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use crate::spelling::PlainList;
        use serde::ser::SerializeStruct;
        let mut table = serializer.serialize_struct("InitialState", 3)?;
        table.serialize_field("q", &PlainList(&self.q))?;
        table.serialize_field("qd", &PlainList(&self.qd))?;
        table.serialize_field("compensator", &self.compensator)?;
        table.end()
    }
}

impl<D: Dim> Default for InitialState<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The paper's start: at rest, straight, 5 m off the x-axis (`p_y = −5`). A run-time
    /// length starts with empty lists, which [`InitialState::for_coordinates`] fills once the
    /// robot is known.
    fn default() -> Self {
        Self::for_length(D::try_to_usize().unwrap_or(0))
    }
}

impl<D: Dim> InitialState<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The paper's start for `coordinates = N + 2` coordinates (none: empty lists).
    fn for_length(coordinates: usize) -> Self {
        let mut q = OVector::zeros_generic(D::from_usize(coordinates), U1);
        if let Some(p_y) = coordinates.checked_sub(1) {
            q[p_y] = -5.0;
        }
        Self {
            q,
            qd: OVector::zeros_generic(D::from_usize(coordinates), U1),
            compensator: Compensator::default(),
        }
    }

    /// The state for a robot of `coordinates = N + 2` coordinates: a list left empty (not
    /// given in a run-time-sized document) takes the paper's start (`q`) or rest (`q̇`). A
    /// compile-time length is never empty, so its state comes back as it is.
    pub fn for_coordinates(self, coordinates: usize) -> Self {
        if !self.q.is_empty() && !self.qd.is_empty() {
            return self;
        }
        let start = Self::for_length(coordinates);
        let given = |values: OVector<f64, D>, default| {
            if values.is_empty() { default } else { values }
        };
        Self {
            q: given(self.q, start.q),
            qd: given(self.qd, start.qd),
            compensator: self.compensator,
        }
    }

    /// The same state in vectors sized at run time.
    #[cfg(feature = "alloc")]
    pub fn to_run_time(&self) -> InitialState<nalgebra::Dyn> {
        InitialState::<nalgebra::Dyn> {
            q: nalgebra::DVector::from_column_slice(self.q.as_slice()),
            qd: nalgebra::DVector::from_column_slice(self.qd.as_slice()),
            compensator: self.compensator,
        }
    }
}

/// Everything a closed-loop run needs, for a robot of `N` links, `J = N − 1` joints and
/// `D = N + 2` coordinates, fixed at compile time ([`Scenario`]) or chosen at run time
/// ([`DynScenario`], where `robot.n_links` sets them).
///
/// Only `robot` is required in a document; every other section takes the paper's values (the
/// controller of §VI, the robot at rest 5 m off the x-axis, a 1000 s run). In a run-time-sized
/// document the per-joint and per-coordinate lists may be left out like any field: they take
/// the paper's values for `robot.n_links` when the scenario is validated
/// ([`ScenarioOf::validated`]).
///
/// # Example
/// A scenario built in code, checked once, then run:
/// ```
/// use snake_core::{Friction, Ground, Scenario};
///
/// let mut scenario = Scenario::<4, 3, 6>::paper();
/// scenario.robot = scenario.robot.with_ground(Ground::viscous(Friction { ct: 3.0, cn: 30.0 }));
/// scenario.simulation.duration = 2.0;
/// let valid = scenario.validated()?;
/// let mut samples = 0;
/// snake_core::simulate(valid.scenario(), |_| samples += 1)?;
/// assert_eq!(samples, 41); // every 50 ms, both ends included
/// # Ok::<(), snake_core::SnakeError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields, bound = "")
)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(
        rename = "Scenario",
        bound = "OVector<f64, J>: serde::Serialize, OVector<f64, D>: serde::Serialize"
    )
)]
pub struct ScenarioOf<N: Links, J: Links, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// The true robot (the plant) and its medium: a ground (viscous `ct`, `cn`, or `ground`), or
    /// a `fluid` to swim in. Required.
    pub robot: RobotParams,
    /// The controller, with the friction it believes in. Default: the paper's.
    #[cfg_attr(feature = "serde", serde(default))]
    pub controller: ControllerConfig<J>,
    /// The initial state. Default: at rest, straight, 5 m off the x-axis.
    #[cfg_attr(feature = "serde", serde(default))]
    pub initial: InitialState<D>,
    /// Duration, output and integration. Default: 1000 s, RK4 at 1 ms, output every 50 ms.
    #[cfg_attr(feature = "serde", serde(default))]
    pub simulation: SimulationConfig,
    #[cfg_attr(feature = "serde", serde(skip))]
    #[cfg_attr(feature = "schemars", schemars(skip))]
    links: PhantomData<N>,
}

/// The scenario of a robot whose lengths are fixed at compile time: write the type as
/// `Scenario<N, N − 1, N + 2>`.
pub type Scenario<const N: usize, const J: usize, const D: usize> =
    ScenarioOf<Const<N>, Const<J>, Const<D>>;

/// The scenario of a robot whose number of links is chosen at run time (`robot.n_links`).
/// Needs `alloc`.
#[cfg(feature = "alloc")]
pub type DynScenario = ScenarioOf<nalgebra::Dyn, nalgebra::Dyn, nalgebra::Dyn>;

impl<const N: usize, const J: usize, const D: usize> Copy for Scenario<N, J, D> {}

impl<N: Links, J: Links, D: Dim> ScenarioOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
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

    /// The same scenario with its lists in vectors sized at run time: a fixed-size scenario's
    /// [`DynScenario`], which runs to the same bits.
    #[cfg(feature = "alloc")]
    pub fn to_run_time(&self) -> DynScenario {
        DynScenario::new(
            self.robot,
            self.controller.to_run_time(),
            self.initial.to_run_time(),
            self.simulation,
        )
    }

    /// The paper's scenario on another robot: every section but `robot` at its default (for
    /// `robot.n_links` links).
    pub fn on_robot(robot: RobotParams) -> Self {
        Self::new(
            robot,
            ControllerConfig::default(),
            InitialState::default(),
            SimulationConfig::default(),
        )
        .with_lists_filled()
    }

    /// The scenario with the per-joint and per-coordinate lists a run-time-sized document
    /// left empty filled with the paper's values for `robot.n_links`
    /// ([`ControllerConfig::for_joints`], [`InitialState::for_coordinates`]); lists of a
    /// compile-time length are never empty and stay as they are.
    fn with_lists_filled(self) -> Self {
        let n = self.robot.n_links;
        Self {
            controller: self.controller.for_joints(n.saturating_sub(1)),
            initial: self.initial.for_coordinates(n + 2),
            ..self
        }
    }

    /// Checks every field; the error names the first invalid one by its dotted path.
    pub fn validate(&self) -> Result<(), SnakeError> {
        self.robot.validate()?;
        if let Some(expected) = N::try_to_usize()
            && self.robot.n_links != expected
        {
            return Err(SnakeError::LinkCountMismatch {
                found: self.robot.n_links,
                expected,
            });
        }
        let n = self.robot.n_links;
        self.controller.validate()?;
        self.controller.check_lengths(n - 1)?;
        for (field, values) in [
            ("initial.q", &self.initial.q),
            ("initial.qd", &self.initial.qd),
        ] {
            if !values.is_empty() && values.len() != n + 2 {
                return Err(SnakeError::ListLength {
                    field,
                    found: values.len(),
                    expected: n + 2,
                    entries: "[phi_1 .. phi_{N-1}, theta_N, p_x, p_y], robot.n_links + 2",
                });
            }
        }
        check_each("initial.q", self.initial.q.as_slice(), check_finite)?;
        check_each("initial.qd", self.initial.qd.as_slice(), check_finite)?;
        check_finite("initial.compensator.phi_o", self.initial.compensator.phi_o)?;
        check_finite(
            "initial.compensator.phi_o_dot",
            self.initial.compensator.phi_o_dot,
        )?;
        self.simulation.validate()?;
        let adaptive = matches!(self.simulation.integrator, Integrator::DormandPrince { .. });
        let continuous = self.simulation.control == ControlMode::Continuous;
        if adaptive
            && continuous
            && self.controller.law.uses_switching()
            && self.controller.switching == Switching::Sign
        {
            return Err(SnakeError::invalid_choice(
                "simulation.integrator",
                "dormand_prince cannot integrate the discontinuous `sign` switching of \
                 continuous control (its step collapses at every crossing of s = 0): use rk4, \
                 sampled control, or `saturation`/`tanh` switching",
            ));
        }
        Ok(())
    }

    /// The scenario, checked: every field valid ([`ScenarioOf::validate`]'s errors), with the
    /// lists a run-time-sized document left out filled for `robot.n_links`.
    pub fn validated(self) -> Result<ValidScenarioOf<N, J, D>, SnakeError> {
        self.validate()?;
        Ok(ValidScenarioOf(self.with_lists_filled()))
    }
}

impl SimulationConfig {
    /// The interval, s, at which a controller stepped on its own (`snakepf_rs.Controller.step`
    /// without `dt`) advances: the sampled period, or with continuous control the integrator's
    /// step (RK4's `step`, Dormand–Prince's `max_step`).
    ///
    /// # Example
    /// ```
    /// use snake_core::{ControlMode, SimulationConfig};
    /// let continuous = SimulationConfig::default();
    /// assert_eq!(continuous.control_period(), 1e-3);
    /// let sampled = SimulationConfig { control: ControlMode::Sampled { period: 0.01 }, ..continuous };
    /// assert_eq!(sampled.control_period(), 0.01);
    /// ```
    pub const fn control_period(&self) -> f64 {
        match (self.control, self.integrator) {
            (ControlMode::Sampled { period }, _) => period,
            (ControlMode::Continuous, Integrator::Rk4 { step }) => step,
            (ControlMode::Continuous, Integrator::DormandPrince { max_step, .. }) => max_step,
        }
    }

    /// Checks durations, steps, tolerances and limits (errors name `simulation.<field>`).
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("simulation.duration", self.duration)?;
        check_positive("simulation.output_interval", self.output_interval)?;
        let limits = &self.limits;
        check_positive("simulation.limits.max_distance", limits.max_distance)?;
        check_positive("simulation.limits.max_rate", limits.max_rate)?;
        check_positive("simulation.limits.max_offset", limits.max_offset)?;
        if limits.max_steps == 0 {
            return Err(SnakeError::invalid(
                "simulation.limits.max_steps",
                0.0,
                "must be >= 1",
            ));
        }
        let period = match self.control {
            ControlMode::Continuous => None,
            ControlMode::Sampled { period } => {
                check_positive("simulation.control.sampled.period", period)?;
                check_multiple(
                    "simulation.output_interval",
                    self.output_interval,
                    period,
                    "must be a whole multiple of simulation.control.sampled.period",
                )?;
                Some(period)
            }
        };
        match self.integrator {
            Integrator::Rk4 { step } => {
                check_positive("simulation.integrator.rk4.step", step)?;
                check_multiple(
                    "simulation.output_interval",
                    self.output_interval,
                    step,
                    "must be a whole multiple of simulation.integrator.rk4.step",
                )?;
                if let Some(period) = period {
                    check_multiple(
                        "simulation.control.sampled.period",
                        period,
                        step,
                        "must be a whole multiple of simulation.integrator.rk4.step",
                    )?;
                }
                if self.duration / step > limits.max_steps as f64 {
                    return Err(SnakeError::invalid(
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
                check_positive("simulation.integrator.dormand_prince.rtol", rtol)?;
                check_positive("simulation.integrator.dormand_prince.atol", atol)?;
                check_positive("simulation.integrator.dormand_prince.max_step", max_step)?;
                check_positive("simulation.integrator.dormand_prince.min_step", min_step)?;
                if min_step > max_step {
                    return Err(SnakeError::invalid(
                        "simulation.integrator.dormand_prince.min_step",
                        min_step,
                        "must be <= max_step",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// `Ok` if `value` is (to 1e-9 relative) an integer multiple `>= 1` of `unit`.
fn check_multiple(
    field: &'static str,
    value: f64,
    unit: f64,
    reason: &'static str,
) -> Result<(), SnakeError> {
    let ratio = value / unit;
    let rounded = libm::round(ratio);
    if rounded >= 1.0 && libm::fabs(ratio - rounded) <= 1e-9 * rounded {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, reason))
    }
}

/// A scenario whose every field has been checked, once ([`ScenarioOf::validated`]): the
/// closed loop and the learning environment take it and build their models from it without
/// checking again (parse, don't validate). It cannot be made otherwise, nor changed.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScenarioOf<N: Links, J: Links, D: Dim>(ScenarioOf<N, J, D>)
where
    DefaultAllocator: Allocator<J> + Allocator<D>;

/// A checked [`Scenario`] (lengths fixed at compile time).
pub type ValidScenario<const N: usize, const J: usize, const D: usize> =
    ValidScenarioOf<Const<N>, Const<J>, Const<D>>;

impl<const N: usize, const J: usize, const D: usize> Copy for ValidScenario<N, J, D> {}

impl<N: Links, J: Links, D: Dim> ValidScenarioOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The scenario.
    pub const fn scenario(&self) -> &ScenarioOf<N, J, D> {
        &self.0
    }

    /// The scenario, given back.
    pub fn into_scenario(self) -> ScenarioOf<N, J, D> {
        self.0
    }

    /// The plant on the robot's initial ground (no check: the robot is valid).
    pub fn plant(&self) -> Model<N, J, D> {
        Model::from_valid(self.0.robot)
    }

    /// The plant on `ground`, one of the scenario's (validated with it).
    pub(crate) fn plant_on(&self, ground: Ground) -> Model<N, J, D> {
        Model::from_valid(self.0.robot.with_ground(ground))
    }

    /// The scenario's controller at its initial compensator state.
    pub(crate) fn controller(&self) -> ControllerOf<N, J, D> {
        ControllerOf::from_valid(
            self.0.robot,
            self.0.controller.clone(),
            self.0.initial.compensator,
        )
    }
}
