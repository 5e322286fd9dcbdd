//! `snakepf_rs.Controller`: the digital path-following controller, one step per call.

use crate::convert::{finite, to_array1, vector};
use crate::dispatch::{build_sized, sized_enum, with_sized};
use crate::errors::{config_err, to_py_err};
use crate::scenario::{links_of, parse, scenario_value};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use snakepf::{Compensator, ControlMode, ControlOutput, Controller as CoreController, Integrator};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

sized_enum! {
    /// The controller of a robot of any supported size.
    pub(crate) enum AnyController of CoreController
}

/// One sampled step of `controller` from Python arguments, validated.
fn measured_step<const N: usize, const J: usize, const D: usize>(
    controller: &mut CoreController<N, J, D>,
    t: f64,
    q: Arg<'_, '_>,
    qd: Arg<'_, '_>,
    dt: f64,
) -> PyResult<ControlOutput<J>> {
    let (q, qd) = (vector::<D>("q", q)?, vector::<D>("qd", qd)?);
    finite("t", t)?;
    if finite("dt", dt)? < 0.0 {
        return Err(config_err("dt", format!("`dt` must be >= 0, got {dt}")));
    }
    controller.step(t, &q, &qd, dt).map_err(to_py_err)
}

/// Everything a control step computed, as a dict of floats and `(N-1,)` arrays.
pub(crate) fn output_dict<'py, const J: usize>(
    py: Python<'py>,
    out: &ControlOutput<J>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "torques",
        to_array1("torques", &out.torques)?.into_pyarray(py),
    )?;
    let command = to_array1(
        "joint_acceleration_command",
        &out.joint_acceleration_command,
    )?;
    // `vartheta` is the former name (the paper's ϑ), kept for compatibility.
    d.set_item("vartheta", command.clone().into_pyarray(py))?;
    d.set_item("joint_acceleration_command", command.into_pyarray(py))?;
    d.set_item("torque_limited", out.torque_limited)?;
    d.set_item(
        "joint_reference",
        to_array1("joint_reference", &out.joint_reference)?.into_pyarray(py),
    )?;
    d.set_item(
        "joint_error",
        to_array1("joint_error", &out.joint_error)?.into_pyarray(py),
    )?;
    d.set_item(
        "joint_error_rate",
        to_array1("joint_error_rate", &out.joint_error_rate)?.into_pyarray(py),
    )?;
    d.set_item(
        "joint_surface",
        to_array1("joint_surface", &out.joint_surface)?.into_pyarray(py),
    )?;
    d.set_item("theta_ref", out.heading.theta)?;
    d.set_item("theta_ref_dot", out.heading.theta_dot)?;
    d.set_item("theta_ref_ddot", out.heading.theta_ddot)?;
    d.set_item("cross_track", out.heading.frame.cross_track)?;
    d.set_item("along_track", out.heading.frame.along_track)?;
    d.set_item("head_error", out.head_error)?;
    d.set_item("head_error_rate", out.head_error_rate)?;
    d.set_item("head_surface", out.head_surface)?;
    d.set_item("phi_o", out.compensator.phi_o)?;
    d.set_item("phi_o_dot", out.compensator.phi_o_dot)?;
    d.set_item("phi_o_ddot", out.phi_o_ddot)?;
    d.set_item("beta_sum", out.beta_sum)?;
    Ok(d)
}

/// What `__reduce__` returns: the class, its constructor's arguments, and the state.
pub(crate) type Reduced<'py, A, S> = (Bound<'py, PyAny>, A, S);

/// The controller, its default period, and the complete scenario (JSON text, for pickling).
type Built<C> = (C, f64, String);

fn build<const N: usize, const J: usize, const D: usize>(
    value: Value,
) -> PyResult<Built<CoreController<N, J, D>>> {
    let scenario = parse::<N, J, D>(value)?;
    let controller = CoreController::<N, J, D>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator,
    )
    .map_err(to_py_err)?;
    let period = match (scenario.simulation.control, scenario.simulation.integrator) {
        (ControlMode::Sampled { period }, _) => period,
        (ControlMode::Continuous, Integrator::Rk4 { step }) => step,
        (ControlMode::Continuous, Integrator::DormandPrince { max_step, .. }) => max_step,
    };
    let text = snakepf::io::scenario_to_json(&scenario).map_err(crate::errors::scenario_err)?;
    Ok((controller, period, text))
}

/// The path-following controller of a scenario (its `robot` geometry, `controller` gains and
/// nominal friction, `initial.compensator`), as it would run on the robot: each `step` computes
/// the joint torques from the measured state and advances the compensator `(φ_o, φ̇_o)` over
/// `dt` with zero-order hold. `dt` defaults to the scenario's control period (sampled mode) or
/// integrator step.
#[pyclass(module = "snakepf_rs")]
pub(crate) struct Controller {
    inner: AnyController,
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
        let (inner, period, scenario) =
            build_sized!(n_links, AnyController, build(value), |wrap,
                                                                (
                controller,
                period,
                text,
            )| (
                wrap(controller),
                period,
                text
            ))?;
        Ok(Self {
            inner,
            period,
            n_links,
            scenario,
        })
    }

    /// Pickling and `copy.deepcopy`: the scenario, then the compensator state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (String,), (f64, f64)>> {
        let this = slf.borrow();
        Ok((
            slf.get_type().into_any(),
            (this.scenario.clone(),),
            this.compensator(),
        ))
    }

    /// Restores the compensator state `(φ_o, φ̇_o)` (pickling).
    fn __setstate__(&mut self, state: (f64, f64)) -> PyResult<()> {
        self.reset(state.0, state.1)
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
        let c = with_sized!(&self.inner, AnyController, controller => controller.compensator());
        (c.phi_o, c.phi_o_dot)
    }

    /// Sets the compensator state `(φ_o, φ̇_o)` (default zero).
    #[pyo3(signature = (phi_o = 0.0, phi_o_dot = 0.0))]
    fn reset(&mut self, phi_o: f64, phi_o_dot: f64) -> PyResult<()> {
        let compensator = Compensator { phi_o, phi_o_dot };
        with_sized!(&mut self.inner, AnyController, controller => {
            *controller = CoreController::new(
                *controller.nominal_model().params(),
                *controller.config(),
                compensator,
            )
            .map_err(to_py_err)?;
            Ok(())
        })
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
        with_sized!(&mut self.inner, AnyController, controller => {
            let torques = measured_step(controller, t, q, qd, dt)?.torques;
            Ok(to_array1("torques", &torques)?.into_pyarray(py))
        })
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
        with_sized!(&mut self.inner, AnyController, controller => {
            output_dict(py, &measured_step(controller, t, q, qd, dt)?)
        })
    }

    fn __repr__(&self) -> String {
        let (phi_o, phi_o_dot) = self.compensator();
        format!(
            "Controller(n_links={}, period={}, phi_o={phi_o}, phi_o_dot={phi_o_dot})",
            self.n_links, self.period
        )
    }
}
