//! `snakepf_rs.Controller`: the digital path-following controller, one step per call.

use crate::convert::{finite, to_array1, to_array2, vector_of};
use crate::errors::{config_err, to_py_err};
use crate::scenario::{links_of, parse, scenario_value};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix2, Matrix3x2, Vector2, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use snakepf::{
    Compensator, ControlOutput, ControllerOf, ControllerState, FrictionEstimate, Links,
    ModelStorage, PathProgress,
};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// `(ψ, ∂ψ/∂q, ∂ψ/∂q̇)`: `(N-1,)`, `(N-1, N+2)`, `(N-1, N+2)`.
type TorqueJacobians<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// One sampled step of `controller` from Python arguments, validated.
fn measured_step<N: Links, J: Links, D: Dim>(
    controller: &mut ControllerOf<N, J, D>,
    t: f64,
    q: Arg<'_, '_>,
    qd: Arg<'_, '_>,
    dt: f64,
) -> PyResult<ControlOutput<J>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let coordinates = controller.nominal_model().coordinates();
    let (q, qd) = (
        vector_of("q", q, coordinates)?,
        vector_of("qd", qd, coordinates)?,
    );
    finite("t", t)?;
    if finite("dt", dt)? < 0.0 {
        return Err(config_err("dt", format!("`dt` must be >= 0, got {dt}")));
    }
    controller.step(t, &q, &qd, dt).map_err(to_py_err)
}

/// Everything a control step computed, as a dict of floats and `(N-1,)` arrays.
pub(crate) fn output_dict<'py, J: Dim>(
    py: Python<'py>,
    out: &ControlOutput<J>,
) -> PyResult<Bound<'py, PyDict>>
where
    DefaultAllocator: Allocator<J>,
{
    let d = PyDict::new(py);
    d.set_item("torques", to_array1(py, "torques", &out.torques)?)?;
    let command = &out.joint_acceleration_command;
    // `vartheta` is the former name (the paper's ϑ), kept for compatibility (its own array).
    d.set_item("vartheta", to_array1(py, "vartheta", command)?)?;
    d.set_item(
        "joint_acceleration_command",
        to_array1(py, "joint_acceleration_command", command)?,
    )?;
    d.set_item("torque_limited", out.torque_limited)?;
    d.set_item(
        "joint_reference",
        to_array1(py, "joint_reference", &out.joint_reference)?,
    )?;
    d.set_item(
        "joint_error",
        to_array1(py, "joint_error", &out.joint_error)?,
    )?;
    d.set_item(
        "joint_error_rate",
        to_array1(py, "joint_error_rate", &out.joint_error_rate)?,
    )?;
    d.set_item(
        "joint_surface",
        to_array1(py, "joint_surface", &out.joint_surface)?,
    )?;
    d.set_item("theta_ref", out.heading.theta)?;
    d.set_item("theta_ref_dot", out.heading.theta_dot)?;
    d.set_item("theta_ref_ddot", out.heading.theta_ddot)?;
    d.set_item("cross_track", out.heading.frame.cross_track)?;
    let frame = &out.heading.frame;
    d.set_item("along_track", frame.along_track)?;
    d.set_item("along_track_rate", frame.along_track_rate)?;
    d.set_item("course", frame.course)?;
    d.set_item("curvature", frame.curvature)?;
    d.set_item("leg", frame.progress.leg())?;
    d.set_item("los_integral", out.los_integral)?;
    d.set_item("los_integral_rate", out.heading.integral_rate)?;
    d.set_item("head_error", out.head_error)?;
    d.set_item("head_error_rate", out.head_error_rate)?;
    d.set_item("head_surface", out.head_surface)?;
    d.set_item("phi_o", out.compensator.phi_o)?;
    d.set_item("phi_o_dot", out.compensator.phi_o_dot)?;
    d.set_item("phi_o_ddot", out.phi_o_ddot)?;
    d.set_item("beta_sum", out.beta_sum)?;
    d.set_item(
        "friction_estimate",
        to_array1::<nalgebra::U2>(py, "friction_estimate", &out.friction_estimate)?,
    )?;
    Ok(d)
}

/// What `__reduce__` returns: the class, its constructor's arguments, and the state.
pub(crate) type Reduced<'py, A, S> = (Bound<'py, PyAny>, A, S);

/// The tracked projection as plain numbers: `(piece, piece_start, piece_course, along_track)`.
type Progress = (usize, f64, f64, f64);

/// The friction estimator's state as plain numbers, in the order of
/// [`FrictionEstimate::values`]: `ĉ` (2), the filtered momentum (3), the filtered regressor
/// (6, column-major), the covariance (4, column-major).
pub(crate) type PickledFriction = Vec<f64>;

/// The pickled state: `(φ_o, φ̇_o, e_int, progress or None, friction or None)`.
type PickledState = (f64, f64, f64, Option<Progress>, Option<PickledFriction>);

/// The friction estimate as plain numbers.
pub(crate) fn pickled_friction(f: &FrictionEstimate) -> PickledFriction {
    f.values().copied().collect()
}

/// The friction estimate of plain numbers (15 of them).
pub(crate) fn unpickled_friction(v: PickledFriction) -> PyResult<FrictionEstimate> {
    if v.len() != 15 {
        return Err(config_err(
            "state.friction_estimate",
            format!(
                "`state.friction_estimate` must have 15 numbers, got {}",
                v.len()
            ),
        ));
    }
    Ok(FrictionEstimate {
        coefficients: Vector2::from_column_slice(&v[0..2]),
        momentum: Vector3::from_column_slice(&v[2..5]),
        regressor: Matrix3x2::from_column_slice(&v[5..11]),
        covariance: Matrix2::from_column_slice(&v[11..15]),
    })
}

fn progress_tuple(p: &PathProgress) -> Progress {
    (p.piece, p.piece_start, p.piece_course, p.along_track)
}

/// What `snakepf_rs.Controller` asks of the core's controller, for any number of links: one
/// object-safe trait implemented once for [`ControllerOf`] of every size, held by the Python
/// class as a `Box<dyn ControllerModel>`. Each method is the Python method of the same name.
trait ControllerModel: Send + Sync {
    fn state(&self) -> ControllerState;
    fn set_state(&mut self, state: ControllerState) -> PyResult<()>;
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn step_diagnostics<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>>;
    fn torque_jacobians<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<TorqueJacobians<'py>>;
}

impl<N: Links, J: Links, D: Dim> ControllerModel for ControllerOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D> + Allocator<J, D>,
    Self: Send + Sync,
{
    fn state(&self) -> ControllerState {
        *ControllerOf::state(self)
    }
    fn set_state(&mut self, state: ControllerState) -> PyResult<()> {
        ControllerOf::set_state(self, state).map_err(to_py_err)
    }
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let torques = measured_step(self, t, q, qd, dt)?.torques;
        to_array1(py, "torques", &torques)
    }
    fn step_diagnostics<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        output_dict(py, &measured_step(self, t, q, qd, dt)?)
    }
    fn torque_jacobians<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<TorqueJacobians<'py>> {
        finite("t", t)?;
        let coordinates = self.nominal_model().coordinates();
        let (q, qd) = (
            vector_of("q", q, coordinates)?,
            vector_of("qd", qd, coordinates)?,
        );
        let jac = self
            .control_jacobians(t, &q, &qd, ControllerOf::state(self))
            .map_err(to_py_err)?;
        Ok((
            to_array1(py, "torques", &jac.torques)?,
            to_array2("torque_jacobians", &jac.wrt_q)?.into_pyarray(py),
            to_array2("torque_jacobians", &jac.wrt_qd)?.into_pyarray(py),
        ))
    }
}

/// The controller, its default period, and the complete scenario (JSON text, for pickling).
type Built = (Box<dyn ControllerModel>, f64, String);

fn build<N: Links, J: Links, D: Dim>(value: Value) -> PyResult<Built>
where
    DefaultAllocator: ModelStorage<N, J, D> + Allocator<J, D>,
    ControllerOf<N, J, D>: Send + Sync,
{
    let scenario = parse::<N, J, D>(value)?;
    let controller = ControllerOf::<N, J, D>::new(
        scenario.robot,
        scenario.controller.clone(),
        scenario.initial.compensator,
    )
    .map_err(to_py_err)?;
    let period = scenario.simulation.control_period();
    let text = snakepf::io::scenario_to_json(&scenario).map_err(crate::errors::scenario_err)?;
    Ok((Box::new(controller), period, text))
}

/// The path-following controller of a scenario (its `robot` geometry, `controller` gains and
/// nominal friction, `initial.compensator`), as it would run on the robot: each `step` computes
/// the joint torques from the measured state and advances the compensator `(φ_o, φ̇_o)` over
/// `dt` with zero-order hold. `dt` defaults to the scenario's control period (sampled mode) or
/// integrator step.
#[pyclass(module = "snakepf_rs")]
pub(crate) struct Controller {
    inner: Box<dyn ControllerModel>,
    period: f64,
    n_links: usize,
    scenario: String,
}

#[pymethods]
impl Controller {
    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = scenario_value(scenario)?;
        let n_links = links_of(&value)?;
        let (inner, period, scenario) = crate::dispatch::dispatch_sized!(n_links, build(value))?;
        Ok(Self {
            inner,
            period,
            n_links,
            scenario,
        })
    }

    /// Pickling and `copy.deepcopy`: the scenario, then the state (compensator, integral LOS
    /// state, tracked projection on the path).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (String,), PickledState>> {
        let this = slf.borrow();
        let state = this.inner.state();
        let c = state.compensator;
        Ok((
            slf.get_type().into_any(),
            (this.scenario.clone(),),
            (
                c.phi_o,
                c.phi_o_dot,
                state.los_integral,
                state.progress.as_ref().map(progress_tuple),
                state.friction.as_ref().map(pickled_friction),
            ),
        ))
    }

    /// Restores the state (pickling): `(φ_o, φ̇_o, e_int, progress, friction)`, or
    /// `(φ_o, φ̇_o, e_int, progress)` or `(φ_o, φ̇_o)` from a pickle of an earlier version.
    fn __setstate__(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let (phi_o, phi_o_dot, los_integral, progress, friction) =
            if let Ok((phi_o, phi_o_dot)) = state.extract::<(f64, f64)>() {
                (phi_o, phi_o_dot, 0.0, None, None)
            } else if let Ok((a, b, c, d)) = state.extract::<(f64, f64, f64, Option<Progress>)>() {
                (a, b, c, d, None)
            } else {
                state.extract::<PickledState>()?
            };
        let state = ControllerState {
            compensator: Compensator { phi_o, phi_o_dot },
            los_integral,
            progress: progress.map(|(piece, piece_start, piece_course, along_track)| {
                PathProgress {
                    piece,
                    piece_start,
                    piece_course,
                    along_track,
                }
            }),
            friction: friction.map(unpickled_friction).transpose()?,
        };
        self.inner.set_state(state)
    }

    /// Number of links `N`.
    #[getter]
    fn n_links(&self) -> usize {
        self.n_links
    }
    /// The default `dt` of `step`, s.
    #[getter]
    fn period(&self) -> f64 {
        self.period
    }
    /// The compensator state `(φ_o, φ̇_o)`.
    #[getter]
    fn compensator(&self) -> (f64, f64) {
        let c = self.inner.state().compensator;
        (c.phi_o, c.phi_o_dot)
    }

    /// The integral LOS state `e_int`, s (0 without `controller.guidance.integral_gain`).
    #[getter]
    fn los_integral(&self) -> f64 {
        self.inner.state().los_integral
    }

    /// The tracked projection on the path, as a dict (`piece`, `leg`, `along_track`,
    /// `piece_start`, `piece_course`), or `None` before the first step after a reset (the next
    /// step searches the whole path for the nearest point).
    #[getter]
    fn progress<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.inner
            .state()
            .progress
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("piece", p.piece)?;
                d.set_item("leg", p.leg())?;
                d.set_item("along_track", p.along_track)?;
                d.set_item("piece_start", p.piece_start)?;
                d.set_item("piece_course", p.piece_course)?;
                Ok(d)
            })
            .transpose()
    }

    /// The friction estimate `(ĉ_t, ĉ_n)`, N s/m, of a controller with
    /// `controller.adaptation = "friction"`; `None` for one that does not adapt.
    #[getter]
    fn friction_estimate(&self) -> Option<(f64, f64)> {
        self.inner
            .state()
            .friction
            .map(|f| (f.coefficients[0], f.coefficients[1]))
    }

    /// Starts the controller afresh: the compensator state `(φ_o, φ̇_o)` (default zero), the
    /// integral LOS state `e_int` (default zero), no projection on the path yet, and (with
    /// adaptation) the friction estimate back at `nominal_friction`.
    #[pyo3(signature = (phi_o = 0.0, phi_o_dot = 0.0, los_integral = 0.0))]
    fn reset(&mut self, phi_o: f64, phi_o_dot: f64, los_integral: f64) -> PyResult<()> {
        let state = ControllerState {
            compensator: Compensator { phi_o, phi_o_dot },
            los_integral,
            progress: None,
            friction: None,
        };
        self.inner.set_state(state)
    }

    /// One control step at time `t` from the measured `q`, `qd` (each `(N+2,)`): the joint
    /// torques `ψ`, shape `(N-1,)`, to hold for the next `dt` seconds.
    #[pyo3(signature = (t, q, qd, dt = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dt = dt.unwrap_or(self.period);
        self.inner.step(py, t, q, qd, dt)
    }

    /// The torques `step` would return at `(t, q, qd)` and their exact Jacobians, by
    /// forward-mode automatic differentiation, with the controller's state held (nothing is
    /// advanced): a tuple `(torques, d_q, d_qd)` of shapes `(N-1,)`, `(N-1, N+2)`,
    /// `(N-1, N+2)`, entry `[i, k]` the derivative of `torques[i]` by `q[k]` (`qd[k]`). The
    /// `sign` switching function contributes no slope (it is constant away from zero).
    fn torque_jacobians<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<TorqueJacobians<'py>> {
        self.inner.torque_jacobians(py, t, q, qd)
    }

    /// A step that does nothing: the same arguments as `step`, unread, and a new zero
    /// `(N-1,)` array. The floor of a call through the binding, for
    /// `benches/binding_overhead.py`, which times `step` against it in the same run.
    #[pyo3(signature = (t, q, qd, dt = None))]
    fn _noop_step<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: Option<f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let _ = (t, q, qd, dt);
        PyArray1::zeros(py, self.n_links - 1, false)
    }

    /// Like `step`, but returns everything the step computed as a dict (torques, references,
    /// errors, sliding variables, `theta_ref`, the compensator state …).
    #[pyo3(signature = (t, q, qd, dt = None))]
    fn step_diagnostics<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dt = dt.unwrap_or(self.period);
        self.inner.step_diagnostics(py, t, q, qd, dt)
    }

    fn __repr__(&self) -> String {
        let (phi_o, phi_o_dot) = self.compensator();
        format!(
            "Controller(n_links={}, period={}, phi_o={phi_o}, phi_o_dot={phi_o_dot})",
            self.n_links, self.period
        )
    }
}
