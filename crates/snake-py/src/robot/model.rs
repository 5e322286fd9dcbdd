//! [`RobotModel`]: what `snakepf_rs.Robot` asks of its model, one object-safe trait implemented
//! once for [`Snake`] of every size; the Python class holds a `Box<dyn RobotModel>` and each of
//! its methods is one call through it.

use crate::convert::{finite, finite_result, rows, to_array1, to_array2, vector};
use crate::errors::{config_err, is_interrupt, to_py_err, type_err};
use crate::interrupt::Watch;
use core::ops::ControlFlow;
use nalgebra::{Const, Matrix2, SMatrix, SVector, Vector2};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::{AddedInertia, GivenLoads, LinkWrenches, PlantState, RobotParams, Snake};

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
    ($loads:expr, $n:ident, |$world:ident| $body:expr) => {{
        let world = $loads.world;
        match (given_loads::<$n>($loads)?, world) {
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

/// The model of a robot of `params.n_links` links (a `ConfigError` naming `robot.n_links` for a
/// size the bindings do not compile).
pub(crate) fn robot_model(params: RobotParams) -> PyResult<Box<dyn RobotModel>> {
    crate::dispatch::dispatch!(params.n_links, boxed(params))
}

fn boxed<const N: usize, const J: usize, const D: usize>(
    params: RobotParams,
) -> PyResult<Box<dyn RobotModel>> {
    Ok(Box::new(Snake::<N, J, D>::new(params).map_err(to_py_err)?))
}

/// A `(D, D, D)` array from `D` matrices, checked finite: `out[k, i, j] = m[k][(i, j)]`.
fn tensor<'py, const D: usize>(
    py: Python<'py>,
    quantity: &str,
    m: &[SMatrix<f64, D, D>; D],
) -> Tensor<'py> {
    for slice in m {
        finite_result(quantity, slice.as_slice())?;
    }
    Ok(Array3::from_shape_fn((D, D, D), |(k, i, j)| m[k][(i, j)]).into_pyarray(py))
}

/// `(q, q̇, ψ)` from Python arguments, checked (shapes `(N+2,)`, `(N+2,)`, `(N-1,)`, finite).
fn state_and_torques<const D: usize, const J: usize>(
    q: Arg<'_, '_>,
    qd: Arg<'_, '_>,
    torques: Arg<'_, '_>,
) -> PyResult<(SVector<f64, D>, SVector<f64, D>, SVector<f64, J>)> {
    Ok((
        vector::<D>("q", q)?,
        vector::<D>("qd", qd)?,
        vector::<J>("torques", torques)?,
    ))
}

/// `(q, q̇)` from Python arguments, checked.
fn state<const D: usize>(q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<PlantState<D>> {
    Ok(PlantState {
        q: vector::<D>("q", q)?,
        qd: vector::<D>("qd", qd)?,
    })
}

/// A step length argument, `> 0` and finite.
fn step_length(dt: f64) -> PyResult<f64> {
    if finite("dt", dt)? <= 0.0 {
        return Err(config_err("dt", format!("`dt` must be > 0, got {dt}")));
    }
    Ok(dt)
}

/// The loads read and checked for `N` links; `None` when none is given (the robot on its
/// ground alone).
fn given_loads<const N: usize>(
    loads: LoadArguments<'_, '_>,
) -> PyResult<Option<GivenLoads<Const<N>>>> {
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
    let mut wrenches = LinkWrenches::<Const<N>>::zeros();
    if let Some(forces) = link_forces {
        let rows = rows::<2>("link_forces", forces)?;
        if rows.len() != N {
            return Err(config_err(
                "link_forces",
                format!(
                    "`link_forces` must have shape ({N}, 2), one row per link, got {} rows",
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
        let given = vector::<N>("link_torques", torques)?;
        for (torque, added) in wrenches.torque.iter_mut().zip(given.iter()) {
            *torque += *added;
        }
    }
    let added_inertia = if added_mass.is_some() || added_rotational_inertia.is_some() {
        let blocks = match added_mass {
            None => [Matrix2::zeros(); N],
            Some(mass) => per_link_blocks::<N>(mass)?,
        };
        let rotational = match added_rotational_inertia {
            None => SVector::<f64, N>::zeros(),
            Some(value) => match value.extract::<f64>() {
                Ok(x) => SVector::<f64, N>::repeat(finite("added_rotational_inertia", x)?),
                Err(_) => vector::<N>("added_rotational_inertia", value)?,
            },
        };
        Some(core::array::from_fn(|i| AddedInertia {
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

/// `added_mass` as one 2 × 2 block per link: a `(2, 2)` array for every link, or `(N, 2, 2)`.
fn per_link_blocks<const N: usize>(mass: Arg<'_, '_>) -> PyResult<[Matrix2<f64>; N]> {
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
        [2, 2] => Ok([block(0); N]),
        [n, 2, 2] if *n == N => Ok(core::array::from_fn(block)),
        _ => Err(config_err(
            "added_mass",
            format!("`added_mass` must have shape (2, 2) or ({N}, 2, 2), got {shape:?}"),
        )),
    }
}

impl<const N: usize, const J: usize, const D: usize> RobotModel for Snake<N, J, D> {
    fn params(&self) -> &RobotParams {
        Snake::params(self)
    }
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let g = Snake::mass_matrix(self, &vector::<D>("q", q)?);
        Ok(to_array2("mass_matrix", &g)?.into_pyarray(py))
    }
    fn christoffel<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, kind: u8) -> Tensor<'py> {
        let q = vector::<D>("q", q)?;
        let gamma = match kind {
            1 => self.christoffel_first_kind(&q),
            2 => self.christoffel_second_kind(&q).map_err(to_py_err)?,
            _ => {
                return Err(config_err(
                    "kind",
                    format!("`kind` must be 1 or 2, got {kind}"),
                ));
            }
        };
        tensor(py, "christoffel", &gamma)
    }
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        let dg = Snake::mass_matrix_derivatives(self, &vector::<D>("q", q)?);
        tensor(py, "mass_matrix_derivatives", &dg)
    }
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        let x = state::<D>(q, qd)?;
        to_array1(py, "coriolis", &Snake::coriolis(self, &x.q, &x.qd))
    }
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Vector<'py> {
        let x = state::<D>(q, qd)?;
        let f = Snake::dissipative_force(self, &x.q, &x.qd);
        to_array1(py, "dissipative_force", &f)
    }
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        let x = state::<D>(q, qd)?;
        let f = Snake::link_friction_forces(self, &x.q, &x.qd);
        Ok(to_array2("link_friction_forces", &f)?.into_pyarray(py))
    }
    fn damping_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let d = Snake::damping_matrix(self, &vector::<D>("q", q)?);
        Ok(to_array2("damping_matrix", &d)?.into_pyarray(py))
    }
    fn contact_wrenches<'py>(
        &self,
        py: Python<'py>,
        world: &snakepf::World,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Wrenches<'py>> {
        let x = state::<D>(q, qd)?;
        let contacts = world.contacts().map_err(to_py_err)?;
        let wrenches = self.link_wrenches(&contacts, &x.q, &x.qd);
        let forces = SMatrix::<f64, N, 2>::from_fn(|i, k| wrenches.force[i][k]);
        Ok((
            to_array2("link_wrenches", &forces)?.into_pyarray(py),
            to_array1(py, "link_wrenches", &SVector::from(wrenches.torque))?,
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
        let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
        let qdd = in_loads!(loads, N, |world| self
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
        let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
        let jac = in_loads!(loads, N, |world| self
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
        let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
        let jac = Snake::forward_dynamics_parameter_jacobian(self, &q, &qd, &torques)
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
        let x = state::<D>(q, qd)?;
        let qdd = vector::<D>("qdd", qdd)?;
        let tau = Snake::inverse_dynamics(self, &x.q, &x.qd, &qdd);
        if joints_only {
            to_array1(py, "joint_torques", &tau.fixed_rows::<J>(0).into_owned())
        } else {
            to_array1(py, "inverse_dynamics", &tau)
        }
    }
    fn link_angles<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let theta = Snake::link_angles(self, &vector::<D>("q", q)?);
        to_array1(py, "link_angles", &theta)
    }
    fn link_positions<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        let positions = Snake::link_positions(self, &vector::<D>("q", q)?);
        Ok(to_array2("link_positions", &positions)?.into_pyarray(py))
    }
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        let x = state::<D>(q, qd)?;
        let v = Snake::link_velocities(self, &x.q, &x.qd);
        Ok(to_array2("link_velocities", &v)?.into_pyarray(py))
    }
    fn head_position<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let head = Snake::head_position(self, &vector::<D>("q", q)?);
        to_array1(py, "head_position", &head)
    }
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let x = state::<D>(q, qd)?;
        let energy = Snake::kinetic_energy(self, &x.q, &x.qd);
        Ok(finite_result("kinetic_energy", &[energy])?[0])
    }
    fn linear_momentum<'py>(&self, py: Python<'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        let momentum = Snake::linear_momentum(self, &vector::<D>("qd", qd)?);
        to_array1(py, "linear_momentum", &momentum)
    }
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let x = state::<D>(q, qd)?;
        let momentum = Snake::angular_momentum(self, &x.q, &x.qd);
        Ok(finite_result("angular_momentum", &[momentum])?[0])
    }
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        let beta = Snake::beta(self, &vector::<D>("q", q)?);
        to_array1(py, "beta", &beta)
    }
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = state::<D>(q, qd)?;
        let pfl = Snake::partial_linearization(self, &x.q, &x.qd);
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
        let x = state::<D>(q, qd)?;
        let dt = step_length(dt)?;
        let inputs = rows::<J>("torques", torques)?;
        let mut qs = Array2::<f64>::zeros((inputs.len() + 1, D));
        let mut qds = Array2::<f64>::zeros((inputs.len() + 1, D));
        let mut recorded = 0;
        let mut watch = Watch::new();
        let outcome = py.detach(|| {
            snakepf::rollout(self, &x, &inputs, dt, |k, state| {
                for i in 0..D {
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
                    Array2::from_shape_fn((recorded, D), |(k, i)| a[(k, i)]).into_pyarray(py)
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
        let x = state::<D>(q, qd)?;
        let torques = vector::<J>("torques", torques)?;
        let dt = step_length(dt)?;
        let mut next = x;
        snakepf::rollout(self, &x, &[torques], dt, |_, state| {
            next = *state;
            ControlFlow::Continue(())
        })
        .map_err(to_py_err)?;
        Ok((to_array1(py, "q", &next.q)?, to_array1(py, "qd", &next.qd)?))
    }
}
