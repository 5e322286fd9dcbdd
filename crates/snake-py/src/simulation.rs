//! Whole closed-loop runs: the GIL is released while Rust integrates; the samples come back as
//! NumPy arrays with time along axis 0.

use crate::errors::{ConfigError, config_err, is_interrupt, to_py_err};
use crate::interrupt::{POLL_INTERVAL, Watch};
use crate::scenario::{in_world_json, parse_in_world, with_scenario};
use nalgebra::{DefaultAllocator, Dim};
use numpy::IntoPyArray;
use numpy::ndarray::ArrayD;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::ThreadPoolBuilder;
use rayon::prelude::*;
use serde_json::Value;
use snakepf::{
    Links, Model, ModelStorage, Run, SampleOf, ScenarioOf, SeriesShape, SnakeError, World,
    run_in_world,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// `(arrays, summary_json, summary_text, scenario_json, error, wall_time)`: the scenario
/// complete with every default; `error` is `None` or the exception the Python layer raises with
/// the partial result attached; `wall_time` the seconds the run took on its thread.
type RunOutput<'py> = (
    Bound<'py, PyDict>,
    String,
    String,
    String,
    Option<PyErr>,
    f64,
);

/// The `(T, …)` array of `series` over `samples`: `(T,)` for a scalar, `(T, C)` for a vector,
/// `(T, N, 2)` for link points.
fn series_array<N: Links, J: Links, D: Dim>(
    series: snakepf::Series,
    plant: &Model<N, J, D>,
    samples: &[SampleOf<J, D>],
) -> ArrayD<f64>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let n = plant.n_links();
    let width = series.shape().len(n);
    let shape = match series.shape() {
        SeriesShape::Scalar => vec![samples.len()],
        SeriesShape::Coordinates | SeriesShape::Joints | SeriesShape::Friction => {
            vec![samples.len(), width]
        }
        SeriesShape::LinkPoints => vec![samples.len(), n, 2],
    };
    let mut array = ArrayD::zeros(shape);
    // Row-major: each sample's `width` numbers in turn.
    let mut cells = array.iter_mut();
    let mut row = vec![0.0; width];
    for sample in samples {
        series.write(plant, sample, &mut row);
        // `row` first: `zip` stops on its end without taking a cell.
        for (value, cell) in row.iter().zip(cells.by_ref()) {
            *cell = *value;
        }
    }
    array
}

/// Every per-sample series of a run, built without the GIL (on the worker thread): only the
/// hand-over to NumPy, which moves the buffers, happens with it.
struct Series {
    arrays: Vec<(&'static str, ArrayD<f64>)>,
    summary_json: String,
    summary_text: String,
    scenario_json: String,
    error: Option<SnakeError>,
    /// The run's wall time on its thread, s (collecting the series excluded).
    wall_time: f64,
}

/// The `(T, N)` normal contact force on each link (zeros without obstacles).
fn contact_force_array<J: Dim, D: Dim>(result: &Run<J, D>, n_links: usize) -> ArrayD<f64>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J> + nalgebra::allocator::Allocator<D>,
{
    let shape = vec![result.samples.len(), n_links];
    match &result.contact {
        // The record holds N forces a sample, so the shape always fits.
        Some(record) => ArrayD::from_shape_vec(shape.clone(), record.normal_force.clone())
            .unwrap_or_else(|_| ArrayD::zeros(shape)),
        None => ArrayD::zeros(shape),
    }
}

fn series<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
    plant: &Model<N, J, D>,
    result: &Run<J, D>,
    wall_time: f64,
) -> Series
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let mut arrays: Vec<_> = snakepf::Series::ALL
        .iter()
        .map(|&series| (series.name(), series_array(series, plant, &result.samples)))
        .collect();
    arrays.push((
        "contact_force",
        contact_force_array(result, plant.n_links()),
    ));
    let summary = result.summary();
    Series {
        arrays,
        summary_json: summary_json(&summary, &result.outcome),
        summary_text: summary.to_string(),
        // A validated scenario of finite floats always serialises.
        scenario_json: in_world_json(scenario, world).unwrap_or_default(),
        error: result.outcome.err(),
        wall_time,
    }
}

/// The summary as JSON, with how the run ended: `status` (`"completed"`, `"diverged"`,
/// `"interrupted"` or `"failed"`), `stopped_at` (the time it stopped, s, or null), `error`
/// (the message, or null) and `diverged_quantity` (what diverged, or null).
fn summary_json(
    summary: &snakepf::Summary,
    outcome: &Result<snakepf::RunStats, snakepf::SnakeError>,
) -> String {
    use snakepf::SnakeError;
    let (status, stopped_at, quantity) = match outcome {
        Ok(_) => ("completed", None, None),
        Err(SnakeError::Diverged { time, quantity, .. }) => {
            ("diverged", Some(*time), Some(*quantity))
        }
        Err(SnakeError::Interrupted { time }) => ("interrupted", Some(*time), None),
        Err(_) => ("failed", Some(summary.final_time), None),
    };
    // A summary of finite floats and options always serialises to an object.
    let mut value = serde_json::to_value(summary).unwrap_or_default();
    if let Some(fields) = value.as_object_mut() {
        fields.insert("status".into(), status.into());
        fields.insert("stopped_at".into(), stopped_at.into());
        let error = outcome.as_ref().err().map(ToString::to_string);
        fields.insert("error".into(), error.into());
        fields.insert("diverged_quantity".into(), quantity.into());
    }
    value.to_string()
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

struct TypedJob<N: Links, J: Links, D: Dim>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    scenario: ScenarioOf<N, J, D>,
    world: World,
    plant: Model<N, J, D>,
}

impl<N: Links, J: Links, D: Dim> Job for TypedJob<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    ScenarioOf<N, J, D>: Send + Sync,
{
    fn run(&self, mut watch: Watch<'_>) -> (Series, Option<PyErr>) {
        let started = std::time::Instant::now();
        let run = run_in_world(&self.scenario, &self.world, |time| watch.poll_at(time));
        let wall_time = started.elapsed().as_secs_f64();
        (
            series(&self.scenario, &self.world, &self.plant, &run, wall_time),
            watch.take_interrupt(),
        )
    }
    fn duration(&self) -> f64 {
        self.scenario.simulation.duration
    }
}

/// The hand-over to Python: `(arrays, summary_json, summary_text, scenario_json, error,
/// wall_time)`.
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
        series.wall_time,
    ))
}

fn job<N: Links, J: Links, D: Dim>(value: Value) -> PyResult<Box<dyn Job>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    ScenarioOf<N, J, D>: Send + Sync,
{
    let (scenario, world) = parse_in_world::<N, J, D>(value)?;
    let plant = Model::<N, J, D>::new(scenario.robot).map_err(to_py_err)?;
    Ok(Box::new(TypedJob {
        scenario,
        world,
        plant,
    }))
}

/// Parses and validates a scenario (dict or JSON text) into a job.
fn make_job(scenario: &Bound<'_, PyAny>) -> PyResult<Box<dyn Job>> {
    with_scenario!(scenario, job())
}

/// Runs a scenario (dict or JSON text) to its end or to its failure, with the GIL released;
/// `progress(t, duration)` is called about every 100 ms of wall time, and Ctrl-C stops the run:
/// its samples until then come back with a `SimulationInterrupted` as the error. Returns
/// `(arrays, summary_json, summary_text, scenario_json, error, wall_time)`;
/// `snakepf_rs.simulate` wraps it.
/// An exception the progress callback raises (other than `KeyboardInterrupt`) propagates.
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
    match interrupt {
        // The run's outcome is `Interrupted { time }`: the partial result goes to Python.
        Some(error) if !is_interrupt(py, &error) => Err(error),
        _ => output(py, series),
    }
}

/// Runs many scenarios in parallel on `threads` rayon threads (default: one per core), with
/// the GIL released; returns their outputs in order, and the `KeyboardInterrupt` that stopped
/// them (Ctrl-C, or raised by `progress`), if one did: every run then stops where it is, and the
/// outputs hold the finished runs and the partial ones (`SimulationInterrupted` as their error).
/// Every scenario is validated before any runs: a bad one raises `ConfigError` naming its index.
/// `progress(done, total)` is called as each scenario finishes; another exception it raises
/// propagates.
#[pyfunction]
#[pyo3(signature = (scenarios, threads = None, progress = None))]
pub(crate) fn simulate_batch_raw<'py>(
    py: Python<'py>,
    scenarios: Vec<Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Vec<RunOutput<'py>>, Option<PyErr>)> {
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
    let interrupt = match stopped_by {
        Some(error) if !is_interrupt(py, &error) => return Err(error),
        other => other,
    };
    let all = all.map_err(|_| PyRuntimeError::new_err("a simulation thread panicked"))?;
    let outputs = all
        .into_iter()
        .map(|series| output(py, series))
        .collect::<PyResult<_>>()?;
    Ok((outputs, interrupt))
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
