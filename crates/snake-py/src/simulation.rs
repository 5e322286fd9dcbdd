//! Whole closed-loop runs: the GIL is released while Rust integrates; the samples come back as
//! NumPy arrays with time along axis 0.

use crate::dispatch::dispatch;
use crate::errors::to_py_err;
use crate::scenario::{links_of_json, parse, scenario_text};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2, Array3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::{Run, Sample, Snake, run};

/// `(arrays, summary_json, summary_text, error)`: `error` is `None` or the exception the
/// Python layer raises with the partial result attached.
type RunOutput<'py> = (Bound<'py, PyDict>, String, String, Option<PyErr>);

/// Builds a `(T, C)` array from one row per sample.
fn rows<const J: usize, const D: usize, const C: usize>(
    samples: &[Sample<J, D>],
    row: impl Fn(&Sample<J, D>) -> [f64; C],
) -> Array2<f64> {
    let mut out = Array2::zeros((samples.len(), C));
    for (i, s) in samples.iter().enumerate() {
        for (j, v) in row(s).into_iter().enumerate() {
            out[(i, j)] = v;
        }
    }
    out
}

fn column<const J: usize, const D: usize>(
    samples: &[Sample<J, D>],
    f: impl Fn(&Sample<J, D>) -> f64,
) -> Array1<f64> {
    samples.iter().map(f).collect()
}

fn arrays<'py, const N: usize, const J: usize, const D: usize>(
    py: Python<'py>,
    plant: &Snake<N, J, D>,
    result: &Run<J, D>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &result.samples;
    let d = PyDict::new(py);
    let vec_d = |v: &nalgebra::SVector<f64, D>| -> [f64; D] { core::array::from_fn(|i| v[i]) };
    let vec_j = |v: &nalgebra::SVector<f64, J>| -> [f64; J] { core::array::from_fn(|i| v[i]) };
    d.set_item("t", column(s, |x| x.t).into_pyarray(py))?;
    d.set_item("q", rows(s, |x| vec_d(&x.state.plant.q)).into_pyarray(py))?;
    d.set_item("qd", rows(s, |x| vec_d(&x.state.plant.qd)).into_pyarray(py))?;
    d.set_item(
        "phi_o",
        column(s, |x| x.state.compensator.phi_o).into_pyarray(py),
    )?;
    d.set_item(
        "phi_o_dot",
        column(s, |x| x.state.compensator.phi_o_dot).into_pyarray(py),
    )?;
    d.set_item(
        "phi_o_ddot",
        column(s, |x| x.output.phi_o_ddot).into_pyarray(py),
    )?;
    d.set_item(
        "torques",
        rows(s, |x| vec_j(&x.output.torques)).into_pyarray(py),
    )?;
    d.set_item(
        "joint_references",
        rows(s, |x| vec_j(&x.output.joint_reference)).into_pyarray(py),
    )?;
    d.set_item(
        "joint_errors",
        rows(s, |x| vec_j(&x.output.joint_error)).into_pyarray(py),
    )?;
    d.set_item(
        "joint_surfaces",
        rows(s, |x| vec_j(&x.output.joint_surface)).into_pyarray(py),
    )?;
    d.set_item(
        "head_error",
        column(s, |x| x.output.head_error).into_pyarray(py),
    )?;
    d.set_item(
        "head_surface",
        column(s, |x| x.output.head_surface).into_pyarray(py),
    )?;
    d.set_item(
        "theta_ref",
        column(s, |x| x.output.heading.theta).into_pyarray(py),
    )?;
    d.set_item(
        "cross_track",
        column(s, |x| x.output.heading.frame.cross_track).into_pyarray(py),
    )?;
    d.set_item(
        "along_track",
        column(s, |x| x.output.heading.frame.along_track).into_pyarray(py),
    )?;
    d.set_item(
        "beta_sum",
        column(s, |x| x.output.beta_sum).into_pyarray(py),
    )?;
    let mut links = Array3::zeros((s.len(), N, 2));
    for (i, x) in s.iter().enumerate() {
        let positions = plant.link_positions(&x.state.plant.q);
        for k in 0..N {
            links[(i, k, 0)] = positions[(k, 0)];
            links[(i, k, 1)] = positions[(k, 1)];
        }
    }
    d.set_item("link_positions", links.into_pyarray(py))?;
    Ok(d)
}

fn simulate_n<'py, const N: usize, const J: usize, const D: usize>(
    py: Python<'py>,
    text: &str,
) -> PyResult<RunOutput<'py>> {
    let scenario = parse::<N, J, D>(text)?;
    let plant = Snake::<N, J, D>::new(scenario.robot).map_err(to_py_err)?;
    let result = py.detach(|| run(&scenario));
    let summary = result.summary();
    let summary_json = serde_json::to_string(&summary)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok((
        arrays(py, &plant, &result)?,
        summary_json,
        summary.to_string(),
        result.outcome.err().map(to_py_err),
    ))
}

/// Runs a scenario (dict or JSON text) to its end or to its failure, with the GIL released.
/// Returns `(arrays, summary_json, summary_text, error)`; `snakepf_rs.simulate` wraps it.
#[pyfunction]
pub(crate) fn simulate_raw<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
) -> PyResult<RunOutput<'py>> {
    let text = scenario_text(scenario)?;
    dispatch!(links_of_json(&text)?, simulate_n(py, &text))
}
