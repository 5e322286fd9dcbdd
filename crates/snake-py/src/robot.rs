//! `snakepf_rs.Robot`: the model's terms at a state, as NumPy arrays.

use crate::convert::{LinkCount, finite, finite_result, rows, to_array1, to_array2, vector};
use crate::dispatch::dispatch;
use crate::errors::{config_err, to_py_err};
use crate::interrupt::Watch;
use core::ops::ControlFlow;
use nalgebra::SVector;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::{PlantState, RobotParams, Snake};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// `Robot(...)`'s arguments: `(n_links, link_mass, half_length, link_inertia, ct, cn)`.
type RobotArguments = (usize, f64, f64, f64, f64, f64);

/// `(q, q̇)` as two `(N+2,)` arrays.
type StatePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `(q, q̇)` trajectories, each `(steps + 1, N+2)`.
type Trajectory<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// The model for one `N`, behind a vtable: every method reads and writes NumPy arrays.
pub(crate) trait DynRobot: Send + Sync {
    fn params(&self) -> RobotParams;
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn christoffel<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        kind: u8,
    ) -> PyResult<Bound<'py, PyArray3<f64>>>;
    fn mass_matrix_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>>;
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn damping_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn joint_torques<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn link_angles<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn link_positions<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>>;
    fn head_position<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64>;
    fn linear_momentum<'py>(
        &self,
        py: Python<'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64>;
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> PyResult<Bound<'py, PyArray1<f64>>>;
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>>;
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<StatePair<'py>>;
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Trajectory<'py>>;
}

impl<const N: usize, const J: usize, const D: usize> DynRobot for Snake<N, J, D> {
    fn params(&self) -> RobotParams {
        *Snake::params(self)
    }
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(to_array2("mass_matrix", &self.mass_matrix(&vector::<D>("q", q)?))?.into_pyarray(py))
    }
    fn christoffel<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        kind: u8,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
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
        for g in &gamma {
            finite_result("christoffel", g.as_slice())?;
        }
        Ok(Array3::from_shape_fn((D, D, D), |(k, i, j)| gamma[k][(i, j)]).into_pyarray(py))
    }
    fn mass_matrix_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dg = Snake::mass_matrix_derivatives(self, &vector::<D>("q", q)?);
        for g in &dg {
            finite_result("mass_matrix_derivatives", g.as_slice())?;
        }
        Ok(Array3::from_shape_fn((D, D, D), |(k, i, j)| dg[k][(i, j)]).into_pyarray(py))
    }
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = Snake::coriolis(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(to_array1("coriolis", &c)?.into_pyarray(py))
    }
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let f = self.dissipative_force(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(to_array1("dissipative_force", &f)?.into_pyarray(py))
    }
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = Snake::link_friction_forces(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(to_array2("link_friction_forces", &f)?.into_pyarray(py))
    }
    fn damping_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(to_array2(
            "damping_matrix",
            &Snake::damping_matrix(self, &vector::<D>("q", q)?),
        )?
        .into_pyarray(py))
    }
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, torques) = (
            vector::<D>("q", q)?,
            vector::<D>("qd", qd)?,
            vector::<J>("torques", torques)?,
        );
        let qdd = Snake::forward_dynamics(self, &q, &qd, &torques).map_err(to_py_err)?;
        Ok(to_array1("forward_dynamics", &qdd)?.into_pyarray(py))
    }
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (
            vector::<D>("q", q)?,
            vector::<D>("qd", qd)?,
            vector::<D>("qdd", qdd)?,
        );
        Ok(to_array1(
            "inverse_dynamics",
            &Snake::inverse_dynamics(self, &q, &qd, &qdd),
        )?
        .into_pyarray(py))
    }
    fn joint_torques<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (
            vector::<D>("q", q)?,
            vector::<D>("qd", qd)?,
            vector::<D>("qdd", qdd)?,
        );
        let tau = Snake::inverse_dynamics(self, &q, &qd, &qdd);
        Ok(to_array1("joint_torques", &tau.fixed_rows::<J>(0).into_owned())?.into_pyarray(py))
    }
    fn link_angles<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_array1(
            "link_angles",
            &Snake::link_angles(self, &vector::<D>("q", q)?),
        )?
        .into_pyarray(py))
    }
    fn link_positions<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(to_array2(
            "link_positions",
            &Snake::link_positions(self, &vector::<D>("q", q)?),
        )?
        .into_pyarray(py))
    }
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v = Snake::link_velocities(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(to_array2("link_velocities", &v)?.into_pyarray(py))
    }
    fn head_position<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_array1(
            "head_position",
            &Snake::head_position(self, &vector::<D>("q", q)?),
        )?
        .into_pyarray(py))
    }
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let energy = Snake::kinetic_energy(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(finite_result("kinetic_energy", &[energy])?[0])
    }
    fn linear_momentum<'py>(
        &self,
        py: Python<'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_array1(
            "linear_momentum",
            &Snake::linear_momentum(self, &vector::<D>("qd", qd)?),
        )?
        .into_pyarray(py))
    }
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        let momentum =
            Snake::angular_momentum(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        Ok(finite_result("angular_momentum", &[momentum])?[0])
    }
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(to_array1("beta", &Snake::beta(self, &vector::<D>("q", q)?))?.into_pyarray(py))
    }
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let pfl =
            Snake::partial_linearization(self, &vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
        let out = PyDict::new(py);
        out.set_item("m_bar", to_array2("m_bar", &pfl.m_bar())?.into_pyarray(py))?;
        out.set_item("f", to_array1("f", &pfl.f)?.into_pyarray(py))?;
        out.set_item("beta", to_array1("beta", &pfl.beta)?.into_pyarray(py))?;
        out.set_item(
            "torque_offset",
            to_array1("torque_offset", &pfl.torque_offset())?.into_pyarray(py),
        )?;
        Ok(out)
    }
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<StatePair<'py>> {
        let x = PlantState {
            q: vector::<D>("q", q)?,
            qd: vector::<D>("qd", qd)?,
        };
        let torques: SVector<f64, J> = vector::<J>("torques", torques)?;
        if finite("dt", dt)? <= 0.0 {
            return Err(config_err("dt", format!("`dt` must be > 0, got {dt}")));
        }
        let mut next = x;
        snakepf::rollout(self, &x, &[torques], dt, |_, state| {
            next = *state;
            ControlFlow::Continue(())
        })
        .map_err(to_py_err)?;
        Ok((
            to_array1("q", &next.q)?.into_pyarray(py),
            to_array1("qd", &next.qd)?.into_pyarray(py),
        ))
    }
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        dt: f64,
    ) -> PyResult<Trajectory<'py>> {
        let x = PlantState {
            q: vector::<D>("q", q)?,
            qd: vector::<D>("qd", qd)?,
        };
        if finite("dt", dt)? <= 0.0 {
            return Err(config_err("dt", format!("`dt` must be > 0, got {dt}")));
        }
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
                let error = watch.take_interrupt().unwrap_or_else(|| to_py_err(error));
                let kept = |a: Array2<f64>| {
                    Array2::from_shape_fn((recorded, D), |(k, i)| a[(k, i)]).into_pyarray(py)
                };
                error.value(py).setattr("result", (kept(qs), kept(qds)))?;
                Err(error)
            }
        }
    }
}

fn build<const N: usize, const J: usize, const D: usize>(
    params: RobotParams,
) -> PyResult<Box<dyn DynRobot>> {
    Ok(Box::new(Snake::<N, J, D>::new(params).map_err(to_py_err)?))
}

/// Builds the model for `params.n_links` after validating `params`.
pub(crate) fn make_robot(params: RobotParams) -> PyResult<Box<dyn DynRobot>> {
    dispatch!(params.n_links, build(params))
}

/// A planar snake robot of `n_links` identical links (docs/model.md §1). Coordinates
/// `q = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`, SI units.
#[pyclass(module = "snakepf_rs", frozen)]
pub(crate) struct Robot {
    model: Box<dyn DynRobot>,
}

#[pymethods]
impl Robot {
    #[new]
    #[pyo3(signature = (n_links = LinkCount(4), link_mass = 0.5, half_length = 0.1, link_inertia = 0.0016, ct = 2.0, cn = 20.0))]
    #[pyo3(
        text_signature = "(n_links=4, link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=2.0, cn=20.0)"
    )]
    fn new(
        n_links: LinkCount,
        link_mass: f64,
        half_length: f64,
        link_inertia: f64,
        ct: f64,
        cn: f64,
    ) -> PyResult<Self> {
        let params = RobotParams {
            n_links: n_links.0,
            link_mass,
            half_length,
            link_inertia,
            ct,
            cn,
        };
        Ok(Self {
            model: make_robot(params)?,
        })
    }

    /// Number of links `N`.
    #[getter]
    fn n_links(&self) -> usize {
        self.model.params().n_links
    }
    /// Number of generalised coordinates `N + 2`.
    #[getter]
    fn n_dof(&self) -> usize {
        self.model.params().n_links + 2
    }
    /// Link mass `m`, kg.
    #[getter]
    fn link_mass(&self) -> f64 {
        self.model.params().link_mass
    }
    /// Link half-length `l`, m.
    #[getter]
    fn half_length(&self) -> f64 {
        self.model.params().half_length
    }
    /// Link moment of inertia `J`, kg m².
    #[getter]
    fn link_inertia(&self) -> f64 {
        self.model.params().link_inertia
    }
    /// Tangential friction coefficient `c_t`, N s/m.
    #[getter]
    fn ct(&self) -> f64 {
        self.model.params().ct
    }
    /// Normal friction coefficient `c_n`, N s/m.
    #[getter]
    fn cn(&self) -> f64 {
        self.model.params().cn
    }
    /// The parameters as a dict (the `robot` table of a scenario).
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.model.params();
        let out = PyDict::new(py);
        out.set_item("n_links", p.n_links)?;
        out.set_item("link_mass", p.link_mass)?;
        out.set_item("half_length", p.half_length)?;
        out.set_item("link_inertia", p.link_inertia)?;
        out.set_item("ct", p.ct)?;
        out.set_item("cn", p.cn)?;
        Ok(out)
    }
    /// Pickling and `copy.deepcopy`: the constructor's arguments.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, RobotArguments)> {
        let p = slf.get().model.params();
        let arguments = (
            p.n_links,
            p.link_mass,
            p.half_length,
            p.link_inertia,
            p.ct,
            p.cn,
        );
        Ok((slf.get_type().into_any(), arguments))
    }
    fn __repr__(&self) -> String {
        let p = self.model.params();
        format!(
            "Robot(n_links={}, link_mass={}, half_length={}, link_inertia={}, ct={}, cn={})",
            p.n_links, p.link_mass, p.half_length, p.link_inertia, p.ct, p.cn
        )
    }

    /// The mass matrix `G(q)` (the paper's metric, eq. (6)), shape `(N+2, N+2)`.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.mass_matrix(py, q)
    }
    /// Christoffel symbols, shape `(N+2, N+2, N+2)`: `out[k, i, j] = Γ_{ij,k}` for `kind=1`
    /// (eq. (17)), `Γ^k_{ij}` for `kind=2` (eq. (7)).
    #[pyo3(signature = (q, kind = 1))]
    fn christoffel<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        kind: u8,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.model.christoffel(py, q, kind)
    }
    /// `out[k] = ∂G/∂q^k`, shape `(N+2, N+2, N+2)`.
    fn mass_matrix_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.model.mass_matrix_derivatives(py, q)
    }
    /// The former name of `mass_matrix_derivatives` (kept for compatibility).
    fn metric_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.model.mass_matrix_derivatives(py, q)
    }
    /// Coriolis/centrifugal force `c_k = Σ Γ_{ij,k} q̇^i q̇^j`, shape `(N+2,)`.
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.coriolis(py, q, qd)
    }
    /// Generalised dissipative force `F_diss` (eq. (15)), `F_diss·q̇ >= 0`, shape `(N+2,)`.
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.dissipative_force(py, q, qd)
    }
    /// The former name of `dissipative_force` (kept for compatibility).
    fn friction<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.dissipative_force(py, q, qd)
    }
    /// Ground friction force on each link CM, global frame, N, shape `(N, 2)`.
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.link_friction_forces(py, q, qd)
    }
    /// Damping matrix `D(q)` with `F_diss = D q̇`, shape `(N+2, N+2)`.
    fn damping_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.damping_matrix(py, q)
    }
    /// Accelerations `q̈` for joint torques `ψ` (shape `(N-1,)`), shape `(N+2,)`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.forward_dynamics(py, q, qd, torques)
    }
    /// Inverse dynamics: the generalised forces `τ = G q̈ + c + F_diss`, shape `(N+2,)`, laid
    /// out like `q`. With joint torques `ψ` alone `τ = [ψ; 0, 0, 0]`: the first `N-1` entries are
    /// the joint torques (`joint_torques`), and the last three (head angle, position) are zero
    /// exactly when `q̈` is reachable by joint torques; otherwise they are the force the
    /// unactuated coordinates would need.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.inverse_dynamics(py, q, qd, qdd)
    }
    /// The joint torques `ψ` of `inverse_dynamics`, shape `(N-1,)`: the first `N-1` entries of
    /// `τ = G q̈ + c + F_diss`. They produce `q̈` when `q̈` is reachable (the last three entries
    /// of `inverse_dynamics` are zero); see `inverse_dynamics`.
    fn joint_torques<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        qdd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.joint_torques(py, q, qd, qdd)
    }
    /// Absolute link angles `θ`, tail first, shape `(N,)`.
    fn link_angles<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.link_angles(py, q)
    }
    /// Link centres of mass, tail first, m, shape `(N, 2)`.
    fn link_positions<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.link_positions(py, q)
    }
    /// Link CM velocities, m/s, shape `(N, 2)`.
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.model.link_velocities(py, q, qd)
    }
    /// The front tip of the head link, m, shape `(2,)`.
    fn head_position<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.head_position(py, q)
    }
    /// Kinetic energy, J.
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        self.model.kinetic_energy(q, qd)
    }
    /// Linear momentum `N m ṗ`, kg m/s, shape `(2,)`.
    fn linear_momentum<'py>(
        &self,
        py: Python<'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.linear_momentum(py, qd)
    }
    /// Angular momentum about the CM, kg m²/s.
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        self.model.angular_momentum(q, qd)
    }
    /// `β` (eq. (27)), the head's response to each joint acceleration, shape `(N-1,)`.
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.model.beta(py, q)
    }
    /// Partial feedback linearisation (eq. (26)–(31)) with this robot's friction:
    /// `{"m_bar": (N-1, N-1), "f": (3,), "beta": (N-1,), "torque_offset": (N-1,)}`.
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.model.partial_linearization(py, q, qd)
    }
}

/// An open-loop trajectory: RK4 steps of `dt` seconds from `(q, q̇)`, the joint torques of row
/// `k` of `torques` (any array-like of shape `(steps, N-1)`) held during step `k`; the GIL is
/// released and Ctrl-C stops it. Returns `(q, q̇)`, each of shape `(steps + 1, N+2)` (the
/// initial state first). A state that blows up raises `SimulationError` with the time of the
/// step; its `.result` is the `(q, q̇)` computed until then.
#[pyfunction]
pub(crate) fn rollout<'py>(
    py: Python<'py>,
    robot: &Robot,
    q: Arg<'_, 'py>,
    qd: Arg<'_, 'py>,
    torques: Arg<'_, 'py>,
    dt: f64,
) -> PyResult<Trajectory<'py>> {
    robot.model.rollout(py, q, qd, torques, dt)
}

/// One RK4 step of the robot (no controller) under joint torques held for `dt` seconds:
/// returns `(q, q̇)` at `t + dt`. A state that blows up raises `SimulationError`.
#[pyfunction]
pub(crate) fn step<'py>(
    py: Python<'py>,
    robot: &Robot,
    q: Arg<'_, 'py>,
    qd: Arg<'_, 'py>,
    torques: Arg<'_, 'py>,
    dt: f64,
) -> PyResult<StatePair<'py>> {
    robot.model.step(py, q, qd, torques, dt)
}
