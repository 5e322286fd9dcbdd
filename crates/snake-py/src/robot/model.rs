//! [`RobotModel`]: what `snakepf_rs.Robot` asks of its model, one object-safe trait implemented
//! once for the core's [`Model`] of every length (fixed at compile time for the sizes the
//! bindings compile, [`DynSnake`] beyond them); the Python class holds a `Box<dyn RobotModel>`
//! and each of its methods is one call through it.

use crate::convert::{finite, finite_result, rows, to_array1, to_array2, vector_of};
use crate::errors::{config_err, is_interrupt, to_py_err, type_err};
use crate::interrupt::Watch;
use core::ops::ControlFlow;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix2, OMatrix, OVector, U1, U2, U4, Vector2};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::{
    AddedInertia, DynSnake, GivenLoads, LinkWrenches, Links, MechanicalState, Model, ModelStorage,
    RobotParams, Snake,
};

pub(crate) type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// `(q, q̇)` as two `(N+2,)` arrays.
pub(crate) type StatePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `(q, q̇)` trajectories, each `(steps + 1, N+2)`.
pub(crate) type Trajectory<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

pub(crate) type Vector<'py> = PyResult<Bound<'py, PyArray1<f64>>>;
pub(crate) type Matrix<'py> = PyResult<Bound<'py, PyArray2<f64>>>;
/// Forces `(N, 2)` and torques `(N,)` on the links.
pub(crate) type Wrenches<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);
pub(crate) type Tensor<'py> = PyResult<Bound<'py, PyArray3<f64>>>;

/// `(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂ψ)`: `(N+2, N+2)`, `(N+2, N+2)`, `(N+2, N-1)`.
pub(crate) type DynamicsJacobians<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// The optional loads of `forward_dynamics` and its Jacobians, as Python gave them (checked
/// when read, against the robot's size): link forces `(N, 2)` (global frame, N, at the centres
/// of mass), link torques `(N,)` (N m), added mass `(2, 2)` for every link or `(N, 2, 2)` per
/// link (kg, link frame), rotational added inertia a number or `(N,)` (kg m²).
#[derive(Clone, Copy)]
pub(crate) struct LoadArguments<'a, 'py> {
    pub(crate) link_forces: Option<Arg<'a, 'py>>,
    pub(crate) link_torques: Option<Arg<'a, 'py>>,
    pub(crate) added_mass: Option<Arg<'a, 'py>>,
    pub(crate) added_rotational_inertia: Option<Arg<'a, 'py>>,
    /// The obstacles whose contact forces act too (`world=`).
    pub(crate) world: Option<&'a snakepf::World>,
}

/// `in_loads!(loads, N, |world| expression)` evaluates `expression` with `world` bound to the
/// loads of `loads` (given forces and added inertia, a world's contacts, both as a pair, or
/// `NoLoads`), each its own type: one expression serves them all.
macro_rules! in_loads {
    ($loads:expr, $links:expr, |$world:ident| $body:expr) => {{
        let world = $loads.world;
        match (given_loads($loads, $links)?, world) {
            (None, None) => {
                let $world = &snakepf::NoLoads;
                $body
            }
            (Some(given), None) => {
                let $world = &given;
                $body
            }
            (None, Some(obstacles)) => {
                let contacts = obstacles.contacts().map_err(to_py_err)?;
                let $world = &contacts;
                $body
            }
            (Some(given), Some(obstacles)) => {
                let contacts = obstacles.contacts().map_err(to_py_err)?;
                let $world = &(&contacts, &given);
                $body
            }
        }
    }};
}

/// The robot's model behind `snakepf_rs.Robot`, for any number of links: array arguments are
/// read and checked against the size (errors name the argument), results come back as NumPy
/// arrays checked finite (a `NumericalError` naming the quantity otherwise). Each method is the
/// Python method of the same name (its docs are there).
pub(crate) trait RobotModel: Send + Sync {
    fn params(&self) -> &RobotParams;
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py>;
    /// `kind` 1 or 2; anything else is a `ConfigError` naming `kind`.
    fn christoffel<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, kind: u8) -> Tensor<'py>;
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py>;
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py>;
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Vector<'py>;
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py>;
    fn damping_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py>;
    /// `world`'s contact wrenches on the links: forces `(N, 2)` and torques `(N,)`.
    fn contact_wrenches<'py>(
        &self,
        py: Python<'py>,
        world: &snakepf::World,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Wrenches<'py>>;
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        loads: LoadArguments<'_, 'py>,
    ) -> Vector<'py>;
    fn forward_dynamics_jacobians<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        loads: LoadArguments<'_, 'py>,
    ) -> PyResult<DynamicsJacobians<'py>>;
    fn forward_dynamics_parameter_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> Matrix<'py>;
    /// `τ = G q̈ + c + F_diss`, `(N+2,)`; with `joints_only` its first `N-1` entries.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
        joints_only: bool,
    ) -> Vector<'py>;
    fn link_angles<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py>;
    fn link_positions<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py>;
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py>;
    fn head_position<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py>;
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64>;
    fn linear_momentum<'py>(&self, py: Python<'py>, qd: Arg<'_, 'py>) -> Vector<'py>;
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64>;
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py>;
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>>;
    /// RK4 steps of `dt` from `(q, q̇)`, row `k` of `torques` held during step `k`, the GIL
    /// released and Ctrl-C watched; on an error its `.result` is the trajectory until then.
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Trajectory<'py>>;
    /// One RK4 step of `dt` under `torques`.
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<StatePair<'py>>;
}

/// The model of a robot of `params.n_links` links: one of the fixed sizes the bindings compile
/// (`dispatch::LINKS`), or sized at run time beyond them (`RobotParams::MAX_LINKS` at most; a
/// `ConfigError` naming `robot.n_links` otherwise).
pub(crate) fn robot_model(params: RobotParams) -> PyResult<Box<dyn RobotModel>> {
    crate::dispatch::dispatch_sized!(params.n_links, boxed(params))
}

fn boxed<N: Links, J: Links, D: Dim>(params: RobotParams) -> PyResult<Box<dyn RobotModel>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
    Model<N, J, D>: RobotModel + 'static,
{
    Ok(Box::new(Model::<N, J, D>::new(params).map_err(to_py_err)?))
}

/// The analysis tensors, whose core methods return a stack array for a fixed size and a
/// `Vec` for a run-time one: `N + 2` matrices of `(N + 2) × (N + 2)` either way.
pub(crate) trait Tensors<D: Dim>
where
    DefaultAllocator: Allocator<D, D>,
{
    /// `∂G/∂q^k` for every `k`.
    fn mass_matrix_derivatives_of(&self, q: &OVector<f64, D>) -> Vec<OMatrix<f64, D, D>>
    where
        DefaultAllocator: Allocator<D>;
    /// The Christoffel symbols of the first (`kind` 1) or second (`kind` 2) kind.
    fn christoffel_of(&self, q: &OVector<f64, D>, kind: u8) -> PyResult<Vec<OMatrix<f64, D, D>>>
    where
        DefaultAllocator: Allocator<D>;
}

/// `kind` must be 1 or 2.
fn christoffel_kind(kind: u8) -> PyResult<u8> {
    if kind == 1 || kind == 2 {
        Ok(kind)
    } else {
        Err(config_err(
            "kind",
            format!("`kind` must be 1 or 2, got {kind}"),
        ))
    }
}

impl<const N: usize, const J: usize, const D: usize> Tensors<nalgebra::Const<D>>
    for Snake<N, J, D>
{
    fn mass_matrix_derivatives_of(
        &self,
        q: &OVector<f64, nalgebra::Const<D>>,
    ) -> Vec<OMatrix<f64, nalgebra::Const<D>, nalgebra::Const<D>>> {
        self.mass_matrix_derivatives(q).to_vec()
    }
    fn christoffel_of(
        &self,
        q: &OVector<f64, nalgebra::Const<D>>,
        kind: u8,
    ) -> PyResult<Vec<OMatrix<f64, nalgebra::Const<D>, nalgebra::Const<D>>>> {
        Ok(match christoffel_kind(kind)? {
            1 => self.christoffel_first_kind(q).to_vec(),
            _ => self.christoffel_second_kind(q).map_err(to_py_err)?.to_vec(),
        })
    }
}

impl Tensors<nalgebra::Dyn> for DynSnake {
    fn mass_matrix_derivatives_of(
        &self,
        q: &nalgebra::DVector<f64>,
    ) -> Vec<nalgebra::DMatrix<f64>> {
        self.mass_matrix_derivatives(q)
    }
    fn christoffel_of(
        &self,
        q: &nalgebra::DVector<f64>,
        kind: u8,
    ) -> PyResult<Vec<nalgebra::DMatrix<f64>>> {
        Ok(match christoffel_kind(kind)? {
            1 => self.christoffel_first_kind(q),
            _ => self.christoffel_second_kind(q).map_err(to_py_err)?,
        })
    }
}

/// A `(D, D, D)` array from `D` matrices, checked finite: `out[k, i, j] = m[k][(i, j)]`.
fn tensor<'py, D: Dim>(py: Python<'py>, quantity: &str, m: &[OMatrix<f64, D, D>]) -> Tensor<'py>
where
    DefaultAllocator: Allocator<D, D>,
{
    for slice in m {
        finite_result(quantity, slice.as_slice())?;
    }
    let d = m.len();
    Ok(Array3::from_shape_fn((d, d, d), |(k, i, j)| m[k][(i, j)]).into_pyarray(py))
}

/// `(q, q̇, ψ)`.
type StateAndTorques<J, D> = (OVector<f64, D>, OVector<f64, D>, OVector<f64, J>);

/// The argument vectors of one model, read and checked against its lengths.
trait Arguments<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// `(q, q̇, ψ)` (shapes `(N+2,)`, `(N+2,)`, `(N-1,)`, finite).
    fn state_and_torques(
        &self,
        q: Arg<'_, '_>,
        qd: Arg<'_, '_>,
        torques: Arg<'_, '_>,
    ) -> PyResult<StateAndTorques<J, D>>;
    /// `(q, q̇)`.
    fn state(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<MechanicalState<D>>;
    /// A vector of `N + 2` named `name`.
    fn coordinates_arg(&self, name: &str, value: Arg<'_, '_>) -> PyResult<OVector<f64, D>>;
}

impl<N: Links, J: Links, D: Dim> Arguments<J, D> for Model<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    fn state_and_torques(
        &self,
        q: Arg<'_, '_>,
        qd: Arg<'_, '_>,
        torques: Arg<'_, '_>,
    ) -> PyResult<StateAndTorques<J, D>> {
        Ok((
            self.coordinates_arg("q", q)?,
            self.coordinates_arg("qd", qd)?,
            vector_of("torques", torques, self.joints())?,
        ))
    }
    fn state(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<MechanicalState<D>> {
        Ok(MechanicalState {
            q: self.coordinates_arg("q", q)?,
            qd: self.coordinates_arg("qd", qd)?,
        })
    }
    fn coordinates_arg(&self, name: &str, value: Arg<'_, '_>) -> PyResult<OVector<f64, D>> {
        vector_of(name, value, self.coordinates())
    }
}

/// A step length argument, `> 0` and finite.
fn step_length(dt: f64) -> PyResult<f64> {
    if finite("dt", dt)? <= 0.0 {
        return Err(config_err("dt", format!("`dt` must be > 0, got {dt}")));
    }
    Ok(dt)
}

/// The loads read and checked for `links` links; `None` when none is given (the robot on its
/// ground alone).
fn given_loads<N: Links>(loads: LoadArguments<'_, '_>, links: N) -> PyResult<Option<GivenLoads<N>>>
where
    DefaultAllocator: Allocator<N> + Allocator<U2> + Allocator<U2, U2>,
{
    let LoadArguments {
        link_forces,
        link_torques,
        added_mass,
        added_rotational_inertia,
        world: _,
    } = loads;
    if link_forces.is_none()
        && link_torques.is_none()
        && added_mass.is_none()
        && added_rotational_inertia.is_none()
    {
        return Ok(None);
    }
    let n = links.value();
    let mut wrenches = LinkWrenches::<N>::zeros_of(links);
    if let Some(forces) = link_forces {
        let rows = rows("link_forces", forces, U2)?;
        if rows.len() != n {
            return Err(config_err(
                "link_forces",
                format!(
                    "`link_forces` must have shape ({n}, 2), one row per link, got {} rows",
                    rows.len()
                ),
            ));
        }
        for (i, f) in rows.iter().enumerate() {
            let force = Vector2::new(finite("link_forces", f[0])?, finite("link_forces", f[1])?);
            wrenches.add_at_centre(i, force);
        }
    }
    if let Some(torques) = link_torques {
        let given = vector_of("link_torques", torques, links)?;
        for i in 0..n {
            wrenches.torque[i] += given[i];
        }
    }
    let added_inertia = if added_mass.is_some() || added_rotational_inertia.is_some() {
        let blocks = match added_mass {
            None => vec![Matrix2::zeros(); n],
            Some(mass) => per_link_blocks(mass, n)?,
        };
        let rotational = match added_rotational_inertia {
            None => OVector::<f64, N>::zeros_generic(links, U1),
            Some(value) => match value.extract::<f64>() {
                Ok(x) => {
                    let x = finite("added_rotational_inertia", x)?;
                    OVector::<f64, N>::from_element_generic(links, U1, x)
                }
                Err(_) => vector_of("added_rotational_inertia", value, links)?,
            },
        };
        Some(links.array(|i| AddedInertia {
            translational: blocks[i],
            rotational: rotational[i],
        }))
    } else {
        None
    };
    Ok(Some(GivenLoads {
        wrenches,
        added_inertia,
    }))
}

/// `added_mass` as one 2 × 2 block per link of `n`: a `(2, 2)` array for every link, or
/// `(n, 2, 2)`.
fn per_link_blocks(mass: Arg<'_, '_>, n: usize) -> PyResult<Vec<Matrix2<f64>>> {
    let array = mass
        .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
        .map_err(|_| type_err("added_mass", "an array of floats", mass))?;
    let view = array.as_array();
    let shape = view.shape().to_vec();
    let values: Vec<f64> = view.iter().copied().collect();
    if let Some(bad) = values.iter().find(|x| !x.is_finite()) {
        return Err(config_err(
            "added_mass",
            format!("`added_mass` contains a non-finite value ({bad})"),
        ));
    }
    // Row-major (2, 2) blocks: [[a_tt, a_tn], [a_nt, a_nn]].
    let block = |k: usize| {
        Matrix2::new(
            values[4 * k],
            values[4 * k + 1],
            values[4 * k + 2],
            values[4 * k + 3],
        )
    };
    match shape.as_slice() {
        [2, 2] => Ok(vec![block(0); n]),
        [rows, 2, 2] if *rows == n => Ok((0..n).map(block).collect()),
        _ => Err(config_err(
            "added_mass",
            format!("`added_mass` must have shape (2, 2) or ({n}, 2, 2), got {shape:?}"),
        )),
    }
}

impl<N: Links, J: Links, D: Dim> RobotModel for Model<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D> + Allocator<D, J> + Allocator<D, U4>,
    Self: Tensors<D> + Send + Sync,
    // What the rollout hands to the thread that runs without the GIL.
    OVector<f64, D>: Send + Sync,
    OVector<f64, J>: Send + Sync,
{
    fn params(&self) -> &RobotParams {
        Model::params(self)
    }
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let g = Model::mass_matrix(self, &self.coordinates_arg("q", q)?);
        Ok(to_array2("mass_matrix", &g)?.into_pyarray(py))
    }
    fn christoffel<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, kind: u8) -> Tensor<'py> {
        let gamma = self.christoffel_of(&self.coordinates_arg("q", q)?, kind)?;
        tensor(py, "christoffel", &gamma)
    }
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        let dg = self.mass_matrix_derivatives_of(&self.coordinates_arg("q", q)?);
        tensor(py, "mass_matrix_derivatives", &dg)
    }
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        let x = self.state(q, qd)?;
        to_array1(py, "coriolis", &Model::coriolis(self, &x.q, &x.qd))
    }
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Vector<'py> {
        let x = self.state(q, qd)?;
        let f = Model::dissipative_force(self, &x.q, &x.qd);
        to_array1(py, "dissipative_force", &f)
    }
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        let x = self.state(q, qd)?;
        let f = Model::link_friction_forces(self, &x.q, &x.qd);
        Ok(to_array2("link_friction_forces", &f)?.into_pyarray(py))
    }
    fn damping_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let d = Model::damping_matrix(self, &self.coordinates_arg("q", q)?);
        Ok(to_array2("damping_matrix", &d)?.into_pyarray(py))
    }
    fn contact_wrenches<'py>(
        &self,
        py: Python<'py>,
        world: &snakepf::World,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Wrenches<'py>> {
        let x = self.state(q, qd)?;
        let contacts = world.contacts().map_err(to_py_err)?;
        let wrenches = self.link_wrenches(&contacts, &x.q, &x.qd);
        let links = self.links();
        let forces = links.pair(|i, k| wrenches.force[i][k]);
        Ok((
            to_array2("link_wrenches", &forces)?.into_pyarray(py),
            to_array1(py, "link_wrenches", &links.vector(|i| wrenches.torque[i]))?,
        ))
    }
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        loads: LoadArguments<'_, 'py>,
    ) -> Vector<'py> {
        let (q, qd, torques) = self.state_and_torques(q, qd, torques)?;
        let qdd = in_loads!(loads, self.links(), |world| self
            .forward_dynamics_in(world, &q, &qd, &torques))
        .map_err(to_py_err)?;
        to_array1(py, "forward_dynamics", &qdd)
    }
    fn forward_dynamics_jacobians<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        loads: LoadArguments<'_, 'py>,
    ) -> PyResult<DynamicsJacobians<'py>> {
        let (q, qd, torques) = self.state_and_torques(q, qd, torques)?;
        let jac = in_loads!(loads, self.links(), |world| self
            .forward_dynamics_jacobians_in(world, &q, &qd, &torques))
        .map_err(to_py_err)?;
        Ok((
            to_array2("forward_dynamics_jacobians", &jac.wrt_q)?.into_pyarray(py),
            to_array2("forward_dynamics_jacobians", &jac.wrt_qd)?.into_pyarray(py),
            to_array2("forward_dynamics_jacobians", &jac.wrt_torques)?.into_pyarray(py),
        ))
    }
    fn forward_dynamics_parameter_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        let (q, qd, torques) = self.state_and_torques(q, qd, torques)?;
        let jac = Model::forward_dynamics_parameter_jacobian(self, &q, &qd, &torques)
            .map_err(to_py_err)?;
        Ok(to_array2("forward_dynamics_parameter_jacobian", &jac)?.into_pyarray(py))
    }
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
        joints_only: bool,
    ) -> Vector<'py> {
        let x = self.state(q, qd)?;
        let qdd = self.coordinates_arg("qdd", qdd)?;
        let tau = Model::inverse_dynamics(self, &x.q, &x.qd, &qdd);
        if joints_only {
            let joints = tau.generic_view((0, 0), (self.joints(), U1)).into_owned();
            to_array1(py, "joint_torques", &joints)
        } else {
            to_array1(py, "inverse_dynamics", &tau)
        }
    }
    fn link_angles<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let theta = Model::link_angles(self, &self.coordinates_arg("q", q)?);
        to_array1(py, "link_angles", &theta)
    }
    fn link_positions<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let positions = Model::link_positions(self, &self.coordinates_arg("q", q)?);
        Ok(to_array2("link_positions", &positions)?.into_pyarray(py))
    }
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        let x = self.state(q, qd)?;
        let v = Model::link_velocities(self, &x.q, &x.qd);
        Ok(to_array2("link_velocities", &v)?.into_pyarray(py))
    }
    fn head_position<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let head = Model::head_position(self, &self.coordinates_arg("q", q)?);
        to_array1(py, "head_position", &head)
    }
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let x = self.state(q, qd)?;
        let energy = Model::kinetic_energy(self, &x.q, &x.qd);
        Ok(finite_result("kinetic_energy", &[energy])?[0])
    }
    fn linear_momentum<'py>(&self, py: Python<'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        let momentum = Model::linear_momentum(self, &self.coordinates_arg("qd", qd)?);
        to_array1(py, "linear_momentum", &momentum)
    }
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let x = self.state(q, qd)?;
        let momentum = Model::angular_momentum(self, &x.q, &x.qd);
        Ok(finite_result("angular_momentum", &[momentum])?[0])
    }
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let beta = Model::beta(self, &self.coordinates_arg("q", q)?);
        to_array1(py, "beta", &beta)
    }
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = self.state(q, qd)?;
        let pfl = Model::partial_linearization(self, &x.q, &x.qd);
        let out = PyDict::new(py);
        out.set_item("m_bar", to_array2("m_bar", &pfl.m_bar())?.into_pyarray(py))?;
        out.set_item("f", to_array1(py, "f", &pfl.f)?)?;
        out.set_item("beta", to_array1(py, "beta", &pfl.beta)?)?;
        let offset = to_array1(py, "torque_offset", &pfl.torque_offset())?;
        out.set_item("torque_offset", offset)?;
        Ok(out)
    }
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Trajectory<'py>> {
        let x = self.state(q, qd)?;
        let dt = step_length(dt)?;
        let inputs = rows("torques", torques, self.joints())?;
        let d = self.coordinates().value();
        let mut qs = Array2::<f64>::zeros((inputs.len() + 1, d));
        let mut qds = Array2::<f64>::zeros((inputs.len() + 1, d));
        let mut recorded = 0;
        let mut watch = Watch::new();
        let outcome = py.detach(|| {
            snakepf::rollout(self, &x, &inputs, dt, |k, state| {
                for i in 0..d {
                    qs[(k, i)] = state.q[i];
                    qds[(k, i)] = state.qd[i];
                }
                recorded = k + 1;
                watch.poll()
            })
        });
        match outcome {
            Ok(()) => Ok((qs.into_pyarray(py), qds.into_pyarray(py))),
            Err(error) => {
                // Ctrl-C: the core stopped with `Interrupted { time }`, a `SimulationInterrupted`
                // with the states so far; another exception of the watch propagates as it is.
                let error = match watch.take_interrupt() {
                    Some(raised) if !is_interrupt(py, &raised) => raised,
                    _ => to_py_err(error),
                };
                let kept = |a: Array2<f64>| {
                    Array2::from_shape_fn((recorded, d), |(k, i)| a[(k, i)]).into_pyarray(py)
                };
                error.value(py).setattr("result", (kept(qs), kept(qds)))?;
                Err(error)
            }
        }
    }
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<StatePair<'py>> {
        let (q, qd, torques) = self.state_and_torques(q, qd, torques)?;
        let x = MechanicalState { q, qd };
        let dt = step_length(dt)?;
        let mut next = x.clone();
        snakepf::rollout(self, &x, &[torques], dt, |_, state| {
            next = state.clone();
            ControlFlow::Continue(())
        })
        .map_err(to_py_err)?;
        Ok((to_array1(py, "q", &next.q)?, to_array1(py, "qd", &next.qd)?))
    }
}
