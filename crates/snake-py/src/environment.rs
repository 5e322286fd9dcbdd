//! `snakepf_rs._snakepf_rs.Environment` and `VectorEnvironment`: the learning environment of
//! the core, one or many, stepped from NumPy arrays (the Gymnasium classes of
//! `snakepf_rs.gym` wrap them). The vector environment steps every member in one call, with
//! the GIL released, on a team of threads that spin between calls (`team`); members that ended
//! an episode in the previous call are reset instead of stepped (Gymnasium's next-step
//! autoreset), from initial conditions the Python side drew beforehand.

use crate::controller::Reduced;
use crate::convert::{count, finite, vector};
use crate::dispatch::{build_sized, sized_enum, with_sized};
use crate::errors::{config_err, scenario_err, to_py_err, type_err};
use crate::scenario::{json_text, links_of, parse, scenario_value, to_json};
use crate::team::Team;
use nalgebra::SVector;
use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt, PyString};
use serde_json::Value;
use snakepf::{
    ActionMode, Compensator, Environment as CoreEnvironment, EnvironmentConfig, EnvironmentState,
    Gait, LoopState, Observation, PathProgress, PlantState, Termination, Transition,
};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

sized_enum! {
    /// One environment of any supported size.
    pub(crate) enum AnyEnvironment of CoreEnvironment
}

/// One environment of a vector, with its autoreset bookkeeping and its part of a step: the
/// action it takes, the observation and the outcome it leaves.
pub(crate) struct Slot<const N: usize, const J: usize, const D: usize> {
    environment: CoreEnvironment<N, J, D>,
    /// `true` when its episode ended in the last step: the next step resets it.
    ended: bool,
    /// The `(offset, heading)` its next reset starts from.
    next_start: (f64, f64),
    /// Gymnasium's same-step autoreset: an ending episode resets in the step that ends it
    /// (instead of the next step).
    same_step: bool,
    action: Vec<f64>,
    observation: Observation<J>,
    /// The observation that ended an episode reset in the same step.
    final_observation: Option<Observation<J>>,
    outcome: Option<Result<Outcome, snakepf::SnakeError>>,
}

/// The environments of a vector, all of one size, and the threads that step them.
pub(crate) type Slots<const N: usize, const J: usize, const D: usize> = Team<Slot<N, J, D>>;

sized_enum! {
    /// The environments of a vector environment of any supported size.
    pub(crate) enum AnySlots of Slots
}

/// The environment configuration from a Python dict or JSON text (`None`: every default).
fn config_of(config: Option<Arg<'_, '_>>) -> PyResult<EnvironmentConfig> {
    let value = match config {
        Some(obj) if obj.is_instance_of::<PyString>() => {
            json_text(obj, "environment", "configuration")?
        }
        Some(obj) if !obj.is_none() => to_json(obj, "environment")?,
        _ => Value::Object(serde_json::Map::new()),
    };
    snakepf::io::environment_from_json_value(value).map_err(scenario_err)
}

fn build<const N: usize, const J: usize, const D: usize>(
    value: Value,
    config: EnvironmentConfig,
) -> PyResult<CoreEnvironment<N, J, D>> {
    CoreEnvironment::new(parse::<N, J, D>(value)?, config).map_err(to_py_err)
}

/// What the environments of both classes share: their size and documents.
struct Description {
    n_links: usize,
    action: ActionMode,
    scenario_json: String,
    config_json: String,
}

fn describe<const N: usize, const J: usize, const D: usize>(
    environment: &CoreEnvironment<N, J, D>,
) -> PyResult<Description> {
    Ok(Description {
        n_links: N,
        action: environment.config().action,
        scenario_json: snakepf::io::scenario_to_json(environment.scenario())
            .map_err(scenario_err)?,
        config_json: snakepf::io::environment_to_json(environment.config())
            .map_err(scenario_err)?,
    })
}

/// `(low, high)` of the action space, each `(dimension,)`.
fn action_bounds<const N: usize, const J: usize, const D: usize>(
    environment: &CoreEnvironment<N, J, D>,
) -> (Vec<f64>, Vec<f64>) {
    (0..environment.config().action.dimension(J))
        .filter_map(|i| environment.action_bound(i))
        .unzip()
}

/// `(low, high)` of the observation space, each `(2N + 2,)`.
fn observation_bounds<const N: usize, const J: usize, const D: usize>(
    environment: &CoreEnvironment<N, J, D>,
) -> (Vec<f64>, Vec<f64>) {
    let (low, high) = environment.observation_bounds();
    (flat(&low), flat(&high))
}

fn flat<const J: usize>(observation: &Observation<J>) -> Vec<f64> {
    let mut out = vec![0.0; Observation::<J>::LEN];
    observation.write_to(&mut out);
    out
}

/// What an action argument names in messages, per mode.
fn action_layout(mode: ActionMode) -> &'static str {
    match mode {
        ActionMode::Offset => "[offset]",
        ActionMode::Gait => "[offset, amplitude, frequency]",
        ActionMode::Torque => "the N - 1 joint torques",
        ActionMode::None => "empty: the scenario's controller steers",
    }
}

/// An action of `dimension` components from an array-like (a float for a one-component action),
/// every value finite; errors name `name`.
fn action_values(
    name: &str,
    obj: Arg<'_, '_>,
    mode: ActionMode,
    dimension: usize,
) -> PyResult<Vec<f64>> {
    let layout = Some(action_layout(mode));
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        let value = pyo3::types::PyList::new(obj.py(), [obj])?;
        return floats(name, value.as_any(), dimension, layout);
    }
    floats(name, obj, dimension, layout)
}

/// Why an episode ended, as the message a user reads.
fn termination_message(termination: &Termination) -> String {
    match termination {
        Termination::Failed(error) => error.to_string(),
        Termination::LeftCorridor { cross_track } => format!(
            "left the corridor: cross-track error {cross_track} m is beyond environment.corridor"
        ),
    }
}

/// The pickled episode: `(steps, q, qd, φ_o, φ̇_o, e_int, progress, offset, amplitude,
/// frequency, phase)`.
type PickledEpisode = (
    u64,
    Vec<f64>,
    Vec<f64>,
    f64,
    f64,
    Option<f64>,
    (usize, f64, f64, f64),
    f64,
    f64,
    f64,
    f64,
);

fn pickled<const D: usize>(e: &EnvironmentState<D>) -> PickledEpisode {
    let x = &e.state;
    let p = &e.progress;
    (
        e.steps,
        x.plant.q.as_slice().to_vec(),
        x.plant.qd.as_slice().to_vec(),
        x.compensator.phi_o,
        x.compensator.phi_o_dot,
        x.los_integral,
        (p.piece, p.piece_start, p.piece_course, p.along_track),
        e.offset,
        e.gait.amplitude,
        e.gait.frequency,
        e.phase,
    )
}

fn unpickled<const D: usize>(
    state: PickledEpisode,
    phase_shift: f64,
) -> PyResult<EnvironmentState<D>> {
    let (
        steps,
        q,
        qd,
        phi_o,
        phi_o_dot,
        los_integral,
        progress,
        offset,
        amplitude,
        frequency,
        phase,
    ) = state;
    let length = |name: &str, v: &[f64]| {
        if v.len() == D {
            Ok(SVector::<f64, D>::from_column_slice(v))
        } else {
            Err(config_err(name, format!("`{name}` must have length {D}")))
        }
    };
    let (piece, piece_start, piece_course, along_track) = progress;
    Ok(EnvironmentState {
        steps,
        state: LoopState {
            plant: PlantState {
                q: length("state.q", &q)?,
                qd: length("state.qd", &qd)?,
            },
            compensator: Compensator { phi_o, phi_o_dot },
            los_integral,
        },
        progress: PathProgress {
            piece,
            piece_start,
            piece_course,
            along_track,
        },
        offset,
        gait: Gait {
            amplitude,
            frequency,
            phase_shift,
        },
        phase,
    })
}

/// One environment's step as Python values: `(observation, reward, terminated, truncated,
/// info)`.
fn transition_tuple<'py, const N: usize, const J: usize, const D: usize>(
    py: Python<'py>,
    environment: &CoreEnvironment<N, J, D>,
    step: &Transition<J>,
) -> PyResult<StepTuple<'py>> {
    let info = info_dict(py, environment)?;
    info.set_item("progress", step.terms.progress)?;
    info.set_item("squared_cross_track", step.terms.cross_track)?;
    info.set_item("work", step.terms.energy)?;
    if let Some(termination) = &step.termination {
        info.set_item("termination", termination_message(termination))?;
    }
    Ok((
        flat(&step.observation).into_pyarray(py),
        step.reward,
        step.termination.is_some(),
        step.truncated,
        info,
    ))
}

type StepTuple<'py> = (
    Bound<'py, PyArray1<f64>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// The info of the current state: `time`, `along_track`, `cross_track`.
fn info_dict<'py, const N: usize, const J: usize, const D: usize>(
    py: Python<'py>,
    environment: &CoreEnvironment<N, J, D>,
) -> PyResult<Bound<'py, PyDict>> {
    let info = PyDict::new(py);
    info.set_item("time", environment.time())?;
    info.set_item("along_track", environment.frame().along_track)?;
    info.set_item("cross_track", environment.frame().cross_track)?;
    Ok(info)
}

/// The path-following learning environment of a scenario (see `snakepf_rs.gym` for the
/// Gymnasium class and the documentation of the configuration).
#[pyclass(module = "snakepf_rs._snakepf_rs")]
pub(crate) struct Environment {
    inner: AnyEnvironment,
    description: Description,
}

#[pymethods]
impl Environment {
    #[new]
    #[pyo3(signature = (scenario, config = None))]
    fn new(scenario: Arg<'_, '_>, config: Option<Arg<'_, '_>>) -> PyResult<Self> {
        let value = scenario_value(scenario)?;
        let n_links = links_of(&value)?;
        let config = config_of(config)?;
        let inner = build_sized!(
            n_links,
            AnyEnvironment,
            build(value, config),
            |wrap, env| wrap(env)
        )?;
        let description = with_sized!(&inner, AnyEnvironment, env => describe(env))?;
        Ok(Self { inner, description })
    }

    /// Pickling: the scenario and configuration, then the episode's state.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<Reduced<'py, (String, String), PickledEpisode>> {
        let this = slf.borrow();
        let state = with_sized!(&this.inner, AnyEnvironment, env => pickled(env.state()));
        Ok((
            slf.get_type().into_any(),
            (
                this.description.scenario_json.clone(),
                this.description.config_json.clone(),
            ),
            state,
        ))
    }

    fn __setstate__(&mut self, state: PickledEpisode) -> PyResult<()> {
        with_sized!(&mut self.inner, AnyEnvironment, env => {
            let phase_shift = env.scenario().controller.gait.phase_shift;
            env.set_state(unpickled::<D>(state, phase_shift)?).map_err(to_py_err)
        })
    }

    /// Number of links `N`.
    #[getter]
    fn n_links(&self) -> usize {
        self.description.n_links
    }
    /// The complete scenario, as JSON text.
    #[getter]
    fn scenario_json(&self) -> &str {
        &self.description.scenario_json
    }
    /// The complete configuration (every default filled in), as JSON text.
    #[getter]
    fn config_json(&self) -> &str {
        &self.description.config_json
    }
    /// `(low, high)` of the action, each `(dimension,)`.
    #[getter]
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        with_sized!(&self.inner, AnyEnvironment, env => action_bounds(env))
    }
    /// `(low, high)` of the observation, each `(2N + 2,)`.
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        with_sized!(&self.inner, AnyEnvironment, env => observation_bounds(env))
    }
    /// The centre of mass's along-track position on the path, m.
    #[getter]
    fn along_track(&self) -> f64 {
        with_sized!(&self.inner, AnyEnvironment, env => env.frame().along_track)
    }
    /// Time since the reset, s.
    #[getter]
    fn time(&self) -> f64 {
        with_sized!(&self.inner, AnyEnvironment, env => env.time())
    }
    /// The robot's `(q, qd)`, each `(N + 2,)`.
    #[getter]
    fn state<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        with_sized!(&self.inner, AnyEnvironment, env => {
            let x = &env.state().state.plant;
            (
                x.q.as_slice().to_vec().into_pyarray(py),
                x.qd.as_slice().to_vec().into_pyarray(py),
            )
        })
    }

    /// Starts an episode `offset` m to the left of the path's start, `heading` rad from its
    /// course; returns `(observation, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offset: f64,
        heading: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        finite("offset", offset)?;
        finite("heading", heading)?;
        with_sized!(&mut self.inner, AnyEnvironment, env => {
            let observation = env.reset(offset, heading).map_err(to_py_err)?;
            Ok((flat(&observation).into_pyarray(py), info_dict(py, env)?))
        })
    }

    /// Starts an episode from the robot state `(q, qd)` (each `(N + 2,)`).
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        with_sized!(&mut self.inner, AnyEnvironment, env => {
            let initial = PlantState { q: vector::<D>("q", q)?, qd: vector::<D>("qd", qd)? };
            let observation = env.reset_to(&initial).map_err(to_py_err)?;
            Ok((flat(&observation).into_pyarray(py), info_dict(py, env)?))
        })
    }

    /// One control period under `action`: `(observation, reward, terminated, truncated,
    /// info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: Arg<'_, 'py>) -> PyResult<StepTuple<'py>> {
        let mode = self.description.action;
        with_sized!(&mut self.inner, AnyEnvironment, env => {
            let values = action_values("action", action, mode, mode.dimension(J))?;
            let step = env.step(&values).map_err(to_py_err)?;
            transition_tuple(py, env, &step)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Environment(n_links={}, action={:?}, time={})",
            self.description.n_links,
            self.description.action,
            self.time()
        )
    }
}

/// What one vector step returns: observations `(n, 2N + 2)`, rewards, terminated and truncated
/// flags, the members reset in this step (whose next start the caller must draw), the messages
/// of the members that terminated, and (same-step autoreset) the final observations of the
/// episodes that ended.
type VectorStep<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Vec<(usize, String)>,
    Vec<(usize, Bound<'py, PyArray1<f64>>)>,
);

/// One member's outcome in a vector step.
struct Outcome {
    reward: f64,
    terminated: bool,
    truncated: bool,
    reset: bool,
    message: Option<String>,
}

/// A slot's part of a vector step: its environment steps under its action, or resets to its
/// next start if its episode ended in the previous step; with same-step autoreset, an episode
/// that ends resets at once, its last observation kept aside.
fn slot_step<const N: usize, const J: usize, const D: usize>(slot: &mut Slot<N, J, D>) {
    let env = &mut slot.environment;
    slot.final_observation = None;
    let outcome = if slot.ended {
        slot.ended = false;
        let (offset, heading) = slot.next_start;
        env.reset(offset, heading).map(|observation| {
            slot.observation = observation;
            Outcome {
                reward: 0.0,
                terminated: false,
                truncated: false,
                reset: true,
                message: None,
            }
        })
    } else {
        env.step(&slot.action).map(|step| {
            slot.observation = step.observation;
            slot.ended = step.termination.is_some() || step.truncated;
            Outcome {
                reward: step.reward,
                terminated: step.termination.is_some(),
                truncated: step.truncated,
                reset: false,
                message: step.termination.as_ref().map(termination_message),
            }
        })
    };
    let outcome = match outcome {
        Ok(mut outcome) if slot.same_step && slot.ended => {
            slot.ended = false;
            slot.final_observation = Some(slot.observation);
            let (offset, heading) = slot.next_start;
            env.reset(offset, heading).map(|observation| {
                slot.observation = observation;
                outcome.reset = true;
                outcome
            })
        }
        other => other,
    };
    slot.outcome = Some(outcome);
}

/// Many environments of one scenario and configuration, stepped together (see the module
/// documentation); `snakepf_rs.gym.PathFollowingVectorEnv` wraps it.
#[pyclass(module = "snakepf_rs._snakepf_rs")]
pub(crate) struct VectorEnvironment {
    slots: AnySlots,
    description: Description,
    num_envs: usize,
}

fn slots<const N: usize, const J: usize, const D: usize>(
    value: Value,
    config: EnvironmentConfig,
    num_envs: usize,
    threads: usize,
    same_step: bool,
) -> PyResult<Slots<N, J, D>> {
    let environment = build::<N, J, D>(value, config)?;
    let dimension = config.action.dimension(J);
    let observation = environment.observation();
    let slots = (0..num_envs)
        .map(|_| Slot {
            environment,
            ended: false,
            next_start: (0.0, 0.0),
            same_step,
            action: vec![0.0; dimension],
            observation,
            final_observation: None,
            outcome: None,
        })
        .collect();
    Team::new(slots, threads - 1, slot_step::<N, J, D>)
        .map_err(|e| PyRuntimeError::new_err(format!("could not start the worker threads: {e}")))
}

/// A float vector argument of length `len`, every value finite; a wrong length is a
/// `ConfigError` whose message says what the entries are (`layout`), if given.
fn floats(name: &str, obj: Arg<'_, '_>, len: usize, layout: Option<&str>) -> PyResult<Vec<f64>> {
    let array = obj
        .extract::<PyArrayLike1<'_, f64, AllowTypeChange>>()
        .map_err(|_| type_err(name, "a 1-D array of floats", obj))?;
    if array.len() != len {
        return Err(config_err(
            name,
            format!(
                "`{name}` must have length {len}{}, got {}",
                layout.map_or(String::new(), |l| format!(" ({l})")),
                array.len()
            ),
        ));
    }
    let values: Vec<f64> = array.as_array().iter().copied().collect();
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(config_err(
            name,
            format!("`{name}` contains a non-finite value ({bad})"),
        ));
    }
    Ok(values)
}

/// A `(rows, row)` NumPy array from its rows laid end to end.
fn observation_array(
    py: Python<'_>,
    values: Vec<f64>,
    rows: usize,
    row: usize,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, row), values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

#[pymethods]
impl VectorEnvironment {
    #[new]
    #[pyo3(signature = (scenario, config, num_envs, threads = None, same_step = false))]
    fn new(
        scenario: Arg<'_, '_>,
        config: Option<Arg<'_, '_>>,
        num_envs: Arg<'_, '_>,
        threads: Option<Arg<'_, '_>>,
        same_step: bool,
    ) -> PyResult<Self> {
        let num_envs = match count("num_envs", num_envs)? {
            0 => return Err(config_err("num_envs", "`num_envs` must be >= 1".to_owned())),
            n => n,
        };
        let threads = match threads {
            Some(t) if !t.is_none() => match count("threads", t)? {
                0 => return Err(config_err("threads", "`threads` must be >= 1".to_owned())),
                n => n,
            },
            _ => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let value = scenario_value(scenario)?;
        let n_links = links_of(&value)?;
        let config = config_of(config)?;
        let slots = build_sized!(
            n_links,
            AnySlots,
            slots(value, config, num_envs, threads, same_step),
            |wrap, t| wrap(t)
        )?;
        let description = with_sized!(&slots, AnySlots, team => {
            let first = team.slots().next().map(|slot| describe(&slot.environment));
            first.unwrap_or_else(|| Err(PyRuntimeError::new_err("a vector of no environments")))
        })?;
        Ok(Self {
            slots,
            description,
            num_envs,
        })
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    /// The number of threads that step them (the calling thread included).
    #[getter]
    fn threads(&self) -> usize {
        with_sized!(&self.slots, AnySlots, team => team.threads())
    }
    /// The complete configuration, as JSON text.
    #[getter]
    fn config_json(&self) -> &str {
        &self.description.config_json
    }

    /// Resets every member: member `i` starts `offsets[i]` m off the path's start,
    /// `headings[i]` rad from its course. Returns the observations `(n, 2N + 2)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offsets: Arg<'_, 'py>,
        headings: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.num_envs;
        let (offsets, headings) = (
            floats("offsets", offsets, n, None)?,
            floats("headings", headings, n, None)?,
        );
        with_sized!(&mut self.slots, AnySlots, team => {
            let row = Observation::<J>::LEN;
            let mut out = vec![0.0; n * row];
            for ((i, mut slot), target) in team.slots().enumerate().zip(out.chunks_mut(row)) {
                let observation = slot.environment.reset(offsets[i], headings[i]).map_err(to_py_err)?;
                observation.write_to(target);
                slot.ended = false;
            }
            observation_array(py, out, n, row)
        })
    }

    /// Sets where the next autoreset of each listed member starts: `(offset, heading)` per
    /// index.
    fn set_next_start(
        &mut self,
        indices: Vec<usize>,
        offsets: Arg<'_, '_>,
        headings: Arg<'_, '_>,
    ) -> PyResult<()> {
        let n = indices.len();
        let (offsets, headings) = (
            floats("offsets", offsets, n, None)?,
            floats("headings", headings, n, None)?,
        );
        with_sized!(&mut self.slots, AnySlots, team => {
            for (k, &i) in indices.iter().enumerate() {
                let mut slot = team.slot(i).ok_or_else(|| {
                    config_err("indices", format!("index {i} is not below num_envs = {}", self.num_envs))
                })?;
                slot.next_start = (offsets[k], headings[k]);
            }
            Ok(())
        })
    }

    /// One step of every member (`actions`: `(n, dimension)`); members whose episode ended in
    /// the previous step are reset instead (their action ignored, reward 0). Returns
    /// `(observations, rewards, terminated, truncated, reset, terminations)`.
    fn step<'py>(&mut self, py: Python<'py>, actions: Arg<'_, 'py>) -> PyResult<VectorStep<'py>> {
        let n = self.num_envs;
        let mode = self.description.action;
        let array = actions
            .extract::<PyArrayLike2<'_, f64, AllowTypeChange>>()
            .map_err(|_| type_err("actions", "a 2-D array of floats", actions))?;
        let dimension = with_sized!(&self.slots, AnySlots, _team => mode.dimension(J));
        if array.shape() != [n, dimension] {
            return Err(config_err(
                "actions",
                format!(
                    "`actions` must have shape ({n}, {dimension}) (one row per environment: {}), got {:?}",
                    action_layout(mode),
                    array.shape()
                ),
            ));
        }
        let flat_actions: Vec<f64> = array.as_array().iter().copied().collect();
        if let Some(bad) = flat_actions.iter().find(|v| !v.is_finite()) {
            return Err(config_err(
                "actions",
                format!("`actions` contains a non-finite value ({bad})"),
            ));
        }
        let (observations, outcomes, finals) = with_sized!(&mut self.slots, AnySlots, team => {
            for (mut slot, action) in team.slots().zip(flat_actions.chunks(dimension.max(1))) {
                slot.action.copy_from_slice(&action[..dimension]);
            }
            py.detach(|| team.run()).map_err(PyRuntimeError::new_err)?;
            let row = Observation::<J>::LEN;
            let mut observations = vec![0.0; n * row];
            let mut outcomes = Vec::with_capacity(n);
            let mut finals = Vec::new();
            for (i, (mut slot, target)) in team.slots().zip(observations.chunks_mut(row)).enumerate() {
                slot.observation.write_to(target);
                if let Some(last) = slot.final_observation.take() {
                    finals.push((i, flat(&last).into_pyarray(py)));
                }
                let outcome = slot.outcome.take().unwrap_or(Err(snakepf::SnakeError::Interrupted { time: 0.0 }));
                outcomes.push(outcome.map_err(to_py_err)?);
            }
            (observation_array(py, observations, n, row)?, outcomes, finals)
        });
        let rewards: Array1<f64> = outcomes.iter().map(|o| o.reward).collect();
        let terminated: Array1<bool> = outcomes.iter().map(|o| o.terminated).collect();
        let truncated: Array1<bool> = outcomes.iter().map(|o| o.truncated).collect();
        let reset: Array1<bool> = outcomes.iter().map(|o| o.reset).collect();
        let messages = outcomes
            .into_iter()
            .enumerate()
            .filter_map(|(i, o)| o.message.map(|m| (i, m)))
            .collect();
        Ok((
            observations,
            rewards.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            reset.into_pyarray(py),
            messages,
            finals,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "VectorEnvironment(n_links={}, num_envs={}, threads={}, action={:?})",
            self.description.n_links,
            self.num_envs,
            self.threads(),
            self.description.action
        )
    }
}
