//! Whole closed-loop runs: the GIL is released while Rust integrates; the samples come back as
//! NumPy arrays with time along axis 0.

use crate::errors::{ConfigError, config_err, to_py_err};
use crate::interrupt::{POLL_INTERVAL, Watch};
use crate::scenario::{parse, with_scenario};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, Array2, Array3, ArrayD};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::ThreadPoolBuilder;
use rayon::prelude::*;
use serde_json::Value;
use snakepf::{Run, Sample, Scenario, Snake, SnakeError, run_observed};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// `(arrays, summary_json, summary_text, scenario_json, error)`: the scenario complete with
/// every default; `error` is `None` or the exception the Python layer raises with the partial
/// result attached.
type RunOutput<'py> = (Bound<'py, PyDict>, String, String, String, Option<PyErr>);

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

/// Every per-sample series of a run, built without the GIL (on the worker thread): only the
/// hand-over to NumPy, which moves the buffers, happens with it.
struct Series {
    arrays: Vec<(&'static str, ArrayD<f64>)>,
    summary_json: String,
    summary_text: String,
    scenario_json: String,
    error: Option<SnakeError>,
}

fn series<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
    plant: &Snake<N, J, D>,
    result: &Run<J, D>,
) -> Series {
    let s = &result.samples;
    let vec_d = |v: &nalgebra::SVector<f64, D>| -> [f64; D] { core::array::from_fn(|i| v[i]) };
    let vec_j = |v: &nalgebra::SVector<f64, J>| -> [f64; J] { core::array::from_fn(|i| v[i]) };
    let mut links = Array3::zeros((s.len(), N, 2));
    for (i, x) in s.iter().enumerate() {
        let positions = plant.link_positions(&x.state.plant.q);
        for k in 0..N {
            links[(i, k, 0)] = positions[(k, 0)];
            links[(i, k, 1)] = positions[(k, 1)];
        }
    }
    let arrays = vec![
        ("t", column(s, |x| x.t).into_dyn()),
        ("q", rows(s, |x| vec_d(&x.state.plant.q)).into_dyn()),
        ("qd", rows(s, |x| vec_d(&x.state.plant.qd)).into_dyn()),
        (
            "phi_o",
            column(s, |x| x.output.compensator.phi_o).into_dyn(),
        ),
        (
            "phi_o_dot",
            column(s, |x| x.output.compensator.phi_o_dot).into_dyn(),
        ),
        ("phi_o_ddot", column(s, |x| x.output.phi_o_ddot).into_dyn()),
        ("torques", rows(s, |x| vec_j(&x.output.torques)).into_dyn()),
        (
            "joint_references",
            rows(s, |x| vec_j(&x.output.joint_reference)).into_dyn(),
        ),
        (
            "joint_errors",
            rows(s, |x| vec_j(&x.output.joint_error)).into_dyn(),
        ),
        (
            "joint_surfaces",
            rows(s, |x| vec_j(&x.output.joint_surface)).into_dyn(),
        ),
        ("head_error", column(s, |x| x.output.head_error).into_dyn()),
        (
            "head_surface",
            column(s, |x| x.output.head_surface).into_dyn(),
        ),
        (
            "theta_ref",
            column(s, |x| x.output.heading.theta).into_dyn(),
        ),
        (
            "cross_track",
            column(s, |x| x.output.heading.frame.cross_track).into_dyn(),
        ),
        (
            "along_track",
            column(s, |x| x.output.heading.frame.along_track).into_dyn(),
        ),
        (
            "leg",
            column(s, |x| x.output.heading.frame.progress.leg() as f64).into_dyn(),
        ),
        (
            "los_integral",
            column(s, |x| x.state.los_integral.unwrap_or(0.0)).into_dyn(),
        ),
        ("beta_sum", column(s, |x| x.output.beta_sum).into_dyn()),
        (
            "torque_limited",
            column(s, |x| f64::from(u8::from(x.evaluations.clipped > 0))).into_dyn(),
        ),
        ("link_positions", links.into_dyn()),
    ];
    let summary = result.summary();
    Series {
        arrays,
        // A summary of finite floats and options always serialises.
        summary_json: serde_json::to_string(&summary).unwrap_or_default(),
        summary_text: summary.to_string(),
        // A validated scenario of finite floats always serialises.
        scenario_json: snakepf::io::scenario_to_json(scenario).unwrap_or_default(),
        error: result.outcome.err(),
    }
}

/// A parsed scenario waiting to run, and then its result: type-erased over `N` so that a batch
/// may mix robot sizes.
trait Job: Send + Sync {
    /// Runs the scenario and collects its series (pure Rust: called with the GIL released,
    /// possibly on a rayon thread); `watch` may stop it (Ctrl-C).
    fn run(&self, watch: Watch<'_>) -> (Series, Option<PyErr>);
    /// `simulation.duration`, s.
    fn duration(&self) -> f64;
}

struct TypedJob<const N: usize, const J: usize, const D: usize> {
    scenario: Scenario<N, J, D>,
    plant: Snake<N, J, D>,
}

impl<const N: usize, const J: usize, const D: usize> Job for TypedJob<N, J, D> {
    fn run(&self, mut watch: Watch<'_>) -> (Series, Option<PyErr>) {
        let run = run_observed(&self.scenario, |time| watch.poll_at(time));
        (
            series(&self.scenario, &self.plant, &run),
            watch.take_interrupt(),
        )
    }
    fn duration(&self) -> f64 {
        self.scenario.simulation.duration
    }
}

/// The hand-over to Python: `(arrays, summary_json, summary_text, scenario_json, error)`.
fn output(py: Python<'_>, series: Series) -> PyResult<RunOutput<'_>> {
    let arrays = PyDict::new(py);
    for (name, array) in series.arrays {
        arrays.set_item(name, array.into_pyarray(py))?;
    }
    Ok((
        arrays,
        series.summary_json,
        series.summary_text,
        series.scenario_json,
        series.error.map(to_py_err),
    ))
}

fn job<const N: usize, const J: usize, const D: usize>(value: Value) -> PyResult<Box<dyn Job>> {
    let scenario = parse::<N, J, D>(value)?;
    let plant = Snake::<N, J, D>::new(scenario.robot).map_err(to_py_err)?;
    Ok(Box::new(TypedJob { scenario, plant }))
}

/// Parses and validates a scenario (dict or JSON text) into a job.
fn make_job(scenario: &Bound<'_, PyAny>) -> PyResult<Box<dyn Job>> {
    with_scenario!(scenario, job())
}

/// Runs a scenario (dict or JSON text) to its end or to its failure, with the GIL released;
/// `progress(t, duration)` is called about every 100 ms of wall time, and Ctrl-C stops the run
/// (`KeyboardInterrupt`). Returns `(arrays, summary_json, summary_text, scenario_json, error)`;
/// `snakepf_rs.simulate` wraps it.
#[pyfunction]
#[pyo3(signature = (scenario, progress = None))]
pub(crate) fn simulate_raw<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    progress: Option<Py<PyAny>>,
) -> PyResult<RunOutput<'py>> {
    let job = make_job(scenario)?;
    let (series, interrupt) =
        py.detach(|| job.run(Watch::with_progress(progress.as_ref(), job.duration())));
    if let Some(error) = interrupt {
        return Err(error);
    }
    output(py, series)
}

/// Runs many scenarios in parallel on `threads` rayon threads (default: one per core), with
/// the GIL released; returns their outputs in order. Every scenario is validated before any
/// runs: a bad one raises `ConfigError` naming its index. `progress(done, total)` is called as
/// each scenario finishes; Ctrl-C stops every run (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (scenarios, threads = None, progress = None))]
pub(crate) fn simulate_batch_raw<'py>(
    py: Python<'py>,
    scenarios: Vec<Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Vec<RunOutput<'py>>> {
    let threads = match threads {
        Some(t) if !t.is_none() => match crate::convert::count("threads", t)? {
            0 => return Err(config_err("threads", "`threads` must be >= 1".to_owned())),
            n => n,
        },
        _ => 0,
    };
    let jobs = scenarios
        .iter()
        .enumerate()
        .map(|(i, scenario)| make_job(scenario).map_err(|e| with_index(py, e, i)))
        .collect::<PyResult<Vec<_>>>()?;
    let pool = ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("could not start the thread pool: {e}")))?;
    let stop = AtomicBool::new(false);
    let (finished, done) = mpsc::channel::<()>();
    let (all, stopped_by) = py.detach(move || {
        let stop = &stop;
        std::thread::scope(|scope| {
            let workers = scope.spawn(|| {
                pool.install(|| {
                    jobs.par_iter()
                        .map(|job| {
                            let (series, _) = job.run(Watch::on_worker(stop));
                            // The waiting thread may have returned on an error of its own.
                            let _ = finished.send(());
                            series
                        })
                        .collect::<Vec<Series>>()
                })
            });
            let stopped_by = watch_batch(&done, jobs.len(), progress.as_ref(), stop);
            (workers.join(), stopped_by)
        })
    });
    if let Some(error) = stopped_by {
        return Err(error);
    }
    let all = all.map_err(|_| PyRuntimeError::new_err("a simulation thread panicked"))?;
    all.into_iter().map(|series| output(py, series)).collect()
}

/// On the calling (main) thread while the workers run: reports each finished scenario and
/// watches for Ctrl-C; an exception from either sets `stop` and is returned.
fn watch_batch(
    done: &mpsc::Receiver<()>,
    total: usize,
    progress: Option<&Py<PyAny>>,
    stop: &AtomicBool,
) -> Option<PyErr> {
    let mut finished = 0;
    let mut error = None;
    while finished < total {
        let event = done.recv_timeout(POLL_INTERVAL);
        if matches!(event, Err(mpsc::RecvTimeoutError::Disconnected)) {
            break;
        }
        finished += usize::from(event.is_ok());
        if error.is_some() {
            continue;
        }
        let checked = Python::attach(|py| {
            py.check_signals()?;
            match progress {
                Some(callback) if event.is_ok() => callback.call1(py, (finished, total)).map(drop),
                _ => Ok(()),
            }
        });
        if let Err(e) = checked {
            stop.store(true, Ordering::Relaxed);
            error = Some(e);
        }
    }
    error
}
/// The same error, its message prefixed with the index of the scenario it came from.
fn with_index(py: Python<'_>, error: PyErr, index: usize) -> PyErr {
    if !error.is_instance_of::<ConfigError>(py) {
        return error;
    }
    let value = error.value(py);
    let field = value
        .getattr("field")
        .ok()
        .and_then(|f| f.extract::<String>().ok());
    ConfigError::new_err((format!("scenarios[{index}]: {value}"), field))
}
