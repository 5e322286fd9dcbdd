//! `snakepf_rs._snakepf_rs.Environment`: the learning environment of the core stepped from
//! NumPy arrays (`snakepf_rs.gym.PathFollowingEnv` wraps it), and what it shares with the
//! vector of them (`vector_environment`): the configuration, the action's layout, the
//! description of both classes.

use crate::controller::{PickledFriction, Reduced, pickled_friction, unpickled_friction};
use crate::convert::{finite, vector_of};
use crate::dispatch::dispatch_sized;
use crate::errors::{config_err, scenario_err, to_py_err, type_err};
use crate::scenario::{
    in_world_json, json_text, links_of, parse_in_world, scenario_value, to_json,
};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt, PyString, PyTuple};
use serde_json::Value;
use snakepf::{
    ActionMode, Compensator, Contacts, EnvironmentConfig, EnvironmentOf as CoreEnvironment,
    EnvironmentState, Gait, Links, LoopState, MechanicalState, ModelStorage, Observation, Obstacle,
    PathProgress, Transition, World,
};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// The environment configuration from a Python dict or JSON text (`None`: every default).
pub(crate) fn config_of(config: Option<Arg<'_, '_>>) -> PyResult<EnvironmentConfig> {
    let value = match config {
        Some(obj) if obj.is_instance_of::<PyString>() => {
            json_text(obj, "environment", "configuration")?
        }
        Some(obj) if !obj.is_none() => to_json(obj, "environment")?,
        _ => Value::Object(serde_json::Map::new()),
    };
    snakepf::io::environment_from_json_value(value).map_err(scenario_err)
}

/// The core environment among a scenario's obstacles (none: the empty plane, whose contacts
/// never act).
pub(crate) type WorldEnvironment<N, J, D> = CoreEnvironment<N, J, D, Contacts<Vec<Obstacle>>>;

pub(crate) fn build<N: Links, J: Links, D: Dim>(
    value: Value,
    config: EnvironmentConfig,
) -> PyResult<WorldEnvironment<N, J, D>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let (scenario, world) = parse_in_world::<N, J, D>(value)?;
    let contacts = world.contacts().map_err(to_py_err)?;
    CoreEnvironment::new_in(scenario, config, contacts).map_err(to_py_err)
}

fn boxed<N: Links, J: Links, D: Dim>(
    value: Value,
    config: EnvironmentConfig,
) -> PyResult<Box<dyn EnvironmentModel>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    WorldEnvironment<N, J, D>: Send + Sync,
{
    Ok(Box::new(build::<N, J, D>(value, config)?))
}

/// The number of joints `N − 1` of an environment.
pub(crate) fn joints_of<N: Links, J: Links, D: Dim>(
    environment: &WorldEnvironment<N, J, D>,
) -> usize
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    environment.scenario().robot.n_links - 1
}

/// The length `N + 2` of an environment's coordinates, as its `D`.
fn coordinates_of<N: Links, J: Links, D: Dim>(environment: &WorldEnvironment<N, J, D>) -> D
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    D::from_usize(environment.scenario().robot.n_links + 2)
}

/// `(observation, info)` of a reset.
type ResetPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>);

/// What `Environment` asks of the core's environment, for any number of links: one
/// object-safe trait implemented once for [`CoreEnvironment`] of every size. Each method is
/// the Python method of the same name.
trait EnvironmentModel: Send + Sync {
    fn describe(&self) -> PyResult<Description>;
    fn pickled(&self) -> PickledEpisode;
    fn unpickle(&mut self, state: PickledEpisode) -> PyResult<()>;
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn along_track(&self) -> f64;
    fn time(&self) -> f64;
    fn state<'py>(&self, py: Python<'py>)
    -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offset: f64,
        heading: f64,
    ) -> PyResult<ResetPair<'py>>;
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<ResetPair<'py>>;
    fn step<'py>(&mut self, py: Python<'py>, action: Arg<'_, 'py>) -> PyResult<StepTuple<'py>>;
}

impl<N: Links, J: Links, D: Dim> EnvironmentModel for WorldEnvironment<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    Self: Send + Sync,
{
    fn describe(&self) -> PyResult<Description> {
        describe(self)
    }
    fn pickled(&self) -> PickledEpisode {
        pickled(CoreEnvironment::state(self))
    }
    fn unpickle(&mut self, state: PickledEpisode) -> PyResult<()> {
        let gait = self.scenario().controller.gait;
        let coordinates = coordinates_of(self);
        self.set_state(unpickled(state, gait, coordinates)?)
            .map_err(to_py_err)
    }
    fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (0..self.config().action.dimension(joints_of(self)))
            .filter_map(|i| self.action_bound(i))
            .unzip()
    }
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (low, high) = CoreEnvironment::observation_bounds(self);
        (flat(&low), flat(&high))
    }
    fn along_track(&self) -> f64 {
        self.frame().along_track
    }
    fn time(&self) -> f64 {
        CoreEnvironment::time(self)
    }
    fn state<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let x = &CoreEnvironment::state(self).state.plant;
        (
            x.q.as_slice().to_vec().into_pyarray(py),
            x.qd.as_slice().to_vec().into_pyarray(py),
        )
    }
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offset: f64,
        heading: f64,
    ) -> PyResult<ResetPair<'py>> {
        let observation = CoreEnvironment::reset(self, offset, heading).map_err(to_py_err)?;
        Ok((flat(&observation).into_pyarray(py), info_dict(py, self)?))
    }
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<ResetPair<'py>> {
        let coordinates = coordinates_of(self);
        let initial = MechanicalState {
            q: vector_of("q", q, coordinates)?,
            qd: vector_of("qd", qd, coordinates)?,
        };
        let observation = CoreEnvironment::reset_to(self, &initial).map_err(to_py_err)?;
        Ok((flat(&observation).into_pyarray(py), info_dict(py, self)?))
    }
    fn step<'py>(&mut self, py: Python<'py>, action: Arg<'_, 'py>) -> PyResult<StepTuple<'py>> {
        let mode = self.config().action;
        let values = action_values("action", action, mode, mode.dimension(joints_of(self)))?;
        let step = CoreEnvironment::step(self, &values).map_err(to_py_err)?;
        transition_tuple(py, self, &step)
    }
}

/// What the environments of both classes share: their size and documents.
pub(crate) struct Description {
    pub(crate) n_links: usize,
    pub(crate) action: ActionMode,
    /// The number of components of an action.
    pub(crate) action_dimension: usize,
    pub(crate) scenario_json: String,
    pub(crate) config_json: String,
}

pub(crate) fn describe<N: Links, J: Links, D: Dim>(
    environment: &WorldEnvironment<N, J, D>,
) -> PyResult<Description>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let contacts = environment.world();
    let world = World {
        obstacles: contacts.obstacles().to_vec(),
        contact: *contacts.params(),
    };
    Ok(Description {
        n_links: environment.scenario().robot.n_links,
        action: environment.config().action,
        action_dimension: environment
            .config()
            .action
            .dimension(joints_of(environment)),
        scenario_json: in_world_json(environment.scenario(), &world)?,
        config_json: snakepf::io::environment_to_json(environment.config())
            .map_err(scenario_err)?,
    })
}

pub(crate) fn flat<J: Dim>(observation: &Observation<J>) -> Vec<f64>
where
    DefaultAllocator: Allocator<J>,
{
    let mut out = vec![0.0; Observation::<J>::flat_len(observation.joint_angles.len())];
    observation.write_to(&mut out);
    out
}

/// What an action argument names in messages, per mode.
pub(crate) fn action_layout(mode: ActionMode) -> &'static str {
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

/// The pickled episode: `(steps, q, qd, φ_o, φ̇_o, e_int, progress, offset, amplitude,
/// frequency, phase, friction)`, `friction` the estimator's 15 numbers or `None` (pickles of
/// earlier versions have no `friction`).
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
    Option<PickledFriction>,
);

/// The length of an episode pickled before the friction estimate existed (no last entry).
const EARLIER_EPISODE_LEN: usize = 11;

fn pickled<D: Dim>(e: &EnvironmentState<D>) -> PickledEpisode
where
    DefaultAllocator: Allocator<D>,
{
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
        x.friction.as_ref().map(pickled_friction),
    )
}

/// The episode of a pickled state, in an environment whose scenario's gait is `gait` (the
/// phase shift and envelope, which a policy does not change) and whose `q` has `coordinates`
/// entries.
fn unpickled<D: Dim>(
    state: PickledEpisode,
    gait: Gait,
    coordinates: D,
) -> PyResult<EnvironmentState<D>>
where
    DefaultAllocator: Allocator<D>,
{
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
        friction,
    ) = state;
    let length = |name: &str, v: &[f64]| {
        let d = coordinates.value();
        if v.len() == d {
            Ok(OVector::<f64, D>::from_column_slice_generic(
                coordinates,
                nalgebra::U1,
                v,
            ))
        } else {
            Err(config_err(name, format!("`{name}` must have length {d}")))
        }
    };
    let (piece, piece_start, piece_course, along_track) = progress;
    Ok(EnvironmentState {
        steps,
        state: LoopState {
            plant: MechanicalState {
                q: length("state.q", &q)?,
                qd: length("state.qd", &qd)?,
            },
            compensator: Compensator { phi_o, phi_o_dot },
            los_integral,
            friction: friction.map(unpickled_friction).transpose()?,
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
            ..gait
        },
        phase,
    })
}

/// One environment's step as Python values: `(observation, reward, terminated, truncated,
/// info)`.
fn transition_tuple<'py, N: Links, J: Links, D: Dim>(
    py: Python<'py>,
    environment: &WorldEnvironment<N, J, D>,
    step: &Transition<J>,
) -> PyResult<StepTuple<'py>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let info = info_dict(py, environment)?;
    info.set_item("progress", step.terms.progress)?;
    info.set_item("squared_cross_track", step.terms.cross_track)?;
    info.set_item("work", step.terms.energy)?;
    if let Some(termination) = &step.termination {
        info.set_item("termination", termination.to_string())?;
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
fn info_dict<'py, N: Links, J: Links, D: Dim>(
    py: Python<'py>,
    environment: &WorldEnvironment<N, J, D>,
) -> PyResult<Bound<'py, PyDict>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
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
    inner: Box<dyn EnvironmentModel>,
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
        let inner = dispatch_sized!(n_links, boxed(value, config))?;
        let description = inner.describe()?;
        Ok(Self { inner, description })
    }

    /// Pickling: the scenario and configuration, then the episode's state.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<Reduced<'py, (String, String), PickledEpisode>> {
        let this = slf.borrow();
        let state = this.inner.pickled();
        Ok((
            slf.get_type().into_any(),
            (
                this.description.scenario_json.clone(),
                this.description.config_json.clone(),
            ),
            state,
        ))
    }

    fn __setstate__(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let tuple = state.cast::<PyTuple>()?;
        let state = if tuple.len() == EARLIER_EPISODE_LEN {
            // Pickled before the friction estimate existed: the same tuple without it.
            let py = state.py();
            let mut items: Vec<_> = tuple.iter().collect();
            items.push(py.None().into_bound(py));
            PyTuple::new(py, items)?.extract::<PickledEpisode>()?
        } else {
            tuple.extract::<PickledEpisode>()?
        };
        self.inner.unpickle(state)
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
        self.inner.action_bounds()
    }
    /// `(low, high)` of the observation, each `(2N + 2,)`.
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.observation_bounds()
    }
    /// The centre of mass's along-track position on the path, m.
    #[getter]
    fn along_track(&self) -> f64 {
        self.inner.along_track()
    }
    /// Time since the reset, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    /// The robot's `(q, qd)`, each `(N + 2,)`.
    #[getter]
    fn state<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        self.inner.state(py)
    }

    /// Starts an episode `offset` m to the left of the path's start, `heading` rad from its
    /// course; returns `(observation, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offset: f64,
        heading: f64,
    ) -> PyResult<ResetPair<'py>> {
        finite("offset", offset)?;
        finite("heading", heading)?;
        self.inner.reset(py, offset, heading)
    }

    /// Starts an episode from the robot state `(q, qd)` (each `(N + 2,)`).
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<ResetPair<'py>> {
        self.inner.reset_to(py, q, qd)
    }

    /// One control period under `action`: `(observation, reward, terminated, truncated,
    /// info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: Arg<'_, 'py>) -> PyResult<StepTuple<'py>> {
        self.inner.step(py, action)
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

/// A float vector argument of length `len`, every value finite; a wrong length is a
/// `ConfigError` whose message says what the entries are (`layout`), if given.
pub(crate) fn floats(
    name: &str,
    obj: Arg<'_, '_>,
    len: usize,
    layout: Option<&str>,
) -> PyResult<Vec<f64>> {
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
