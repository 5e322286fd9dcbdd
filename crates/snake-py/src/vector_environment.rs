//! `snakepf_rs._snakepf_rs.VectorEnvironment`: many learning environments of one scenario
//! stepped in one call, with the GIL released, on a team of threads that spin between calls
//! (`team`); `snakepf_rs.gym.PathFollowingVectorEnv` wraps it. Gymnasium's autoreset is the
//! core's (`snakepf::AutoResetting`), from starts the Python side drew beforehand.

use crate::convert::count;
use crate::dispatch::dispatch_sized;
use crate::environment::{
    Description, action_layout, build, config_of, describe, flat, floats, joints_of,
};
use crate::errors::{config_err, to_py_err, type_err};
use crate::scenario::{links_of, scenario_value};
use crate::team::Team;
use nalgebra::{DefaultAllocator, Dim};
use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use serde_json::Value;
use snakepf::{
    AutoReset, AutoResettingOf, AutoStep, EnvironmentConfig, Links, ModelStorage, Observation,
    SnakeError,
};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// One environment of a vector and its part of a step: the action it takes and what the step
/// gave.
struct Slot<N: Links, J: Links, D: Dim>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    episodes: AutoResettingOf<N, J, D, snakepf::Contacts<Vec<snakepf::Obstacle>>>,
    action: Vec<f64>,
    outcome: Option<Result<AutoStep<J>, SnakeError>>,
}

/// A slot's part of a vector step (on a worker thread).
fn slot_step<N: Links, J: Links, D: Dim>(slot: &mut Slot<N, J, D>)
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    slot.outcome = Some(slot.episodes.step(&slot.action));
}

/// The observations `(n, 2N + 2)`, and each member's outcome with its final observation
/// (same-step autoreset) as an array.
type Gathered<'py> = (
    Bound<'py, PyArray2<f64>>,
    Vec<Outcome>,
    Vec<(usize, Bound<'py, PyArray1<f64>>)>,
);

/// What `VectorEnvironment` asks of its members, for any number of links: one object-safe
/// trait implemented once for the team of every size.
trait Members: Send + Sync {
    fn describe(&self) -> PyResult<Description>;
    fn threads(&self) -> usize;
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offsets: &[f64],
        headings: &[f64],
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    /// `ConfigError` naming `indices` for an index not below the number of members.
    fn set_next_start(
        &mut self,
        indices: &[usize],
        offsets: &[f64],
        headings: &[f64],
    ) -> PyResult<()>;
    /// One step of every member, actions laid end to end (`dimension` each).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[f64],
        dimension: usize,
    ) -> PyResult<Gathered<'py>>;
}

impl<N: Links, J: Links, D: Dim> Members for Team<Slot<N, J, D>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    Slot<N, J, D>: Send + Sync + 'static,
{
    fn describe(&self) -> PyResult<Description> {
        let first = self
            .slots()
            .next()
            .map(|slot| describe(slot.episodes.environment()));
        first.unwrap_or_else(|| Err(PyRuntimeError::new_err("a vector of no environments")))
    }
    fn threads(&self) -> usize {
        Team::threads(self)
    }
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        offsets: &[f64],
        headings: &[f64],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = offsets.len();
        let row = self.observation_len();
        let mut out = vec![0.0; n * row];
        for ((i, mut slot), target) in self.slots().enumerate().zip(out.chunks_mut(row)) {
            let observation = slot
                .episodes
                .reset(offsets[i], headings[i])
                .map_err(to_py_err)?;
            observation.write_to(target);
        }
        observation_array(py, out, n, row)
    }
    fn set_next_start(
        &mut self,
        indices: &[usize],
        offsets: &[f64],
        headings: &[f64],
    ) -> PyResult<()> {
        let members = self.len();
        for (k, &i) in indices.iter().enumerate() {
            let mut slot = self.slot(i).ok_or_else(|| {
                config_err(
                    "indices",
                    format!("index {i} is not below num_envs = {members}"),
                )
            })?;
            slot.episodes.set_next_start(offsets[k], headings[k]);
        }
        Ok(())
    }
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[f64],
        dimension: usize,
    ) -> PyResult<Gathered<'py>> {
        for (mut slot, action) in self.slots().zip(actions.chunks(dimension.max(1))) {
            slot.action.copy_from_slice(&action[..dimension]);
        }
        py.detach(|| self.run()).map_err(PyRuntimeError::new_err)?;
        let row = self.observation_len();
        let n = self.len();
        let mut observations = vec![0.0; n * row];
        let mut outcomes = Vec::with_capacity(n);
        let mut finals = Vec::new();
        for (i, (mut slot, target)) in self.slots().zip(observations.chunks_mut(row)).enumerate() {
            let step = slot
                .outcome
                .take()
                .unwrap_or(Err(SnakeError::Interrupted { time: 0.0 }))
                .map_err(to_py_err)?;
            step.observation.write_to(target);
            if let Some(last) = &step.final_observation {
                finals.push((i, flat(last).into_pyarray(py)));
            }
            outcomes.push(Outcome {
                reward: step.reward,
                terminated: step.termination.is_some(),
                truncated: step.truncated,
                reset: step.reset,
                message: step.termination.as_ref().map(ToString::to_string),
            });
        }
        Ok((
            observation_array(py, observations, n, row)?,
            outcomes,
            finals,
        ))
    }
}

impl<N: Links, J: Links, D: Dim> Team<Slot<N, J, D>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    Slot<N, J, D>: Send + 'static,
{
    /// The flattened length of a member's observation, `2N + 2`.
    fn observation_len(&mut self) -> usize {
        self.slots().next().map_or(0, |slot| {
            Observation::<J>::flat_len(joints_of(slot.episodes.environment()))
        })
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

/// Many environments of one scenario and configuration, stepped together (see the module
/// documentation); `snakepf_rs.gym.PathFollowingVectorEnv` wraps it.
#[pyclass(module = "snakepf_rs._snakepf_rs")]
pub(crate) struct VectorEnvironment {
    members: Box<dyn Members>,
    description: Description,
    num_envs: usize,
}

fn members<N: Links, J: Links, D: Dim>(
    value: Value,
    config: EnvironmentConfig,
    num_envs: usize,
    threads: usize,
    mode: AutoReset,
) -> PyResult<Box<dyn Members>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    Slot<N, J, D>: Send + Sync + 'static,
{
    let episodes = AutoResettingOf::new(build::<N, J, D>(value, config)?, mode);
    let dimension = config.action.dimension(joints_of(episodes.environment()));
    let slots = (0..num_envs)
        .map(|_| Slot {
            episodes: episodes.clone(),
            action: vec![0.0; dimension],
            outcome: None,
        })
        .collect();
    let team = Team::new(slots, threads - 1, slot_step::<N, J, D>)
        .map_err(|e| PyRuntimeError::new_err(format!("could not start the worker threads: {e}")))?;
    Ok(Box::new(team))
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
        let mode = if same_step {
            AutoReset::SameStep
        } else {
            AutoReset::NextStep
        };
        let members = dispatch_sized!(n_links, members(value, config, num_envs, threads, mode))?;
        let description = members.describe()?;
        Ok(Self {
            members,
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
        self.members.threads()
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
        self.members.reset(py, &offsets, &headings)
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
        self.members.set_next_start(&indices, &offsets, &headings)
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
        let dimension = self.description.action_dimension;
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
        let (observations, outcomes, finals) = self.members.step(py, &flat_actions, dimension)?;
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
