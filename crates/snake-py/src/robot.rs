//! `snakepf_rs.Robot`: the model's terms at a state, as NumPy arrays.
//!
//! The robot is held as [`AnySnake`], one variant per size; every method is written once,
//! generic in the size's constants `N`, `J`, `D` (see `dispatch::with_sized`).

use crate::convert::{LinkCount, finite, finite_result, rows, to_array1, to_array2, vector};
use crate::dispatch::{build_sized, sized_enum, with_sized};
use crate::errors::{config_err, scenario_err, to_py_err, type_err};
use crate::interrupt::Watch;
use core::ops::ControlFlow;
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::io::ScenarioError;
use snakepf::{AddedInertia, GivenLoads, Ground, LinkWrenches, PlantState, RobotParams, Snake};

type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// `Robot(...)`'s arguments: `(n_links, link_mass, half_length, link_inertia, ct, cn, ground)`.
type RobotArguments<'py> = (
    usize,
    f64,
    f64,
    f64,
    Option<f64>,
    Option<f64>,
    Option<Bound<'py, PyAny>>,
);

/// `(q, q̇)` as two `(N+2,)` arrays.
type StatePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `(q, q̇)` trajectories, each `(steps + 1, N+2)`.
type Trajectory<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

type Vector<'py> = PyResult<Bound<'py, PyArray1<f64>>>;
type Matrix<'py> = PyResult<Bound<'py, PyArray2<f64>>>;
type Tensor<'py> = PyResult<Bound<'py, PyArray3<f64>>>;

/// `(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂ψ)`: `(N+2, N+2)`, `(N+2, N+2)`, `(N+2, N-1)`.
type DynamicsJacobians<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

sized_enum! {
    /// The model of a robot of any supported size.
    #[derive(Clone, Copy)]
    pub(crate) enum AnySnake of Snake
}

fn build<const N: usize, const J: usize, const D: usize>(
    params: RobotParams,
) -> PyResult<Snake<N, J, D>> {
    Snake::new(params).map_err(to_py_err)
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

/// The optional loads of `forward_dynamics` and its Jacobians: link forces `(N, 2)` (global
/// frame, N, at the centres of mass), link torques `(N,)` (N m), added mass `(2, 2)` for every
/// link or `(N, 2, 2)` per link (kg, link frame), rotational added inertia a number or `(N,)`
/// (kg m²). `None` when none is given (the robot on its ground alone).
fn given_loads<const N: usize>(
    link_forces: Option<Arg<'_, '_>>,
    link_torques: Option<Arg<'_, '_>>,
    added_mass: Option<Arg<'_, '_>>,
    added_rotational_inertia: Option<Arg<'_, '_>>,
) -> PyResult<Option<GivenLoads<N>>> {
    if link_forces.is_none()
        && link_torques.is_none()
        && added_mass.is_none()
        && added_rotational_inertia.is_none()
    {
        return Ok(None);
    }
    let mut wrenches = LinkWrenches::<N>::zeros();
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
        wrenches.torque += vector::<N>("link_torques", torques)?;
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

/// `τ = G q̈ + c + F_diss` from Python arguments.
fn inverse_dynamics<const N: usize, const J: usize, const D: usize>(
    model: &Snake<N, J, D>,
    q: Arg<'_, '_>,
    qd: Arg<'_, '_>,
    qdd: Arg<'_, '_>,
) -> PyResult<SVector<f64, D>> {
    let (q, qd, qdd) = (
        vector::<D>("q", q)?,
        vector::<D>("qd", qd)?,
        vector::<D>("qdd", qdd)?,
    );
    Ok(model.inverse_dynamics(&q, &qd, &qdd))
}

/// A planar snake robot of `n_links` identical links (docs/model.md §1). Coordinates
/// `q = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`, SI units.
///
/// The ground is viscous with `ct`, `cn` (N s/m; 2 and 20 when neither they nor `ground` are
/// given), or `ground`, a dict like a scenario's `robot.ground` (docs/model.md §7):
/// `{"coulomb": {"mu_t": 0.02, "mu_n": 0.2, "smoothing": 0.01}, "gravity": 9.81}`, or
/// `"directional"` with `mu_forward`, `mu_backward`, `mu_normal`; `ct` and `cn` are then left
/// out (and read `None`).
#[pyclass(module = "snakepf_rs", frozen)]
pub(crate) struct Robot {
    model: AnySnake,
}

impl Robot {
    fn params_of(&self) -> RobotParams {
        with_sized!(&self.model, AnySnake, model => *model.params())
    }

    /// The viscous coefficients, if the ground is viscous.
    fn viscous(&self) -> Option<snakepf::Friction> {
        match self.params_of().initial_ground().law {
            snakepf::GroundLaw::Viscous(friction) => Some(friction),
            _ => None,
        }
    }
}

/// A `ground=` argument (a dict like a scenario's `robot.ground`) as a [`Ground`]; errors
/// name the failing entry (`ground.coulomb.mu`).
fn ground_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Ground> {
    let value = crate::scenario::to_json(obj, "ground")?;
    snakepf::io::from_json_value(value).map_err(|error| match error {
        ScenarioError::Parse { path, message } => {
            let field = if path == "." {
                "ground".to_owned()
            } else {
                format!("ground.{path}")
            };
            config_err(&field, format!("invalid `{field}`: {message}"))
        }
        other => scenario_err(other),
    })
}

/// A ground as the dict a scenario writes.
fn ground_to_py<'py>(py: Python<'py>, ground: &Ground) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(ground).map_err(|e| config_err("ground", e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Robot {
    #[new]
    #[pyo3(signature = (n_links = LinkCount(4), link_mass = 0.5, half_length = 0.1, link_inertia = 0.0016, ct = None, cn = None, ground = None))]
    #[pyo3(
        text_signature = "(n_links=4, link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=None, cn=None, ground=None)"
    )]
    fn new(
        n_links: LinkCount,
        link_mass: f64,
        half_length: f64,
        link_inertia: f64,
        ct: Option<f64>,
        cn: Option<f64>,
        ground: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let viscous = RobotParams {
            n_links: n_links.0,
            link_mass,
            half_length,
            link_inertia,
            ct: ct.unwrap_or(2.0),
            cn: cn.unwrap_or(20.0),
            ..RobotParams::paper()
        };
        let params = match ground {
            None => viscous,
            Some(_) if ct.is_some() || cn.is_some() => {
                return Err(config_err(
                    "ground",
                    "give the ground either as `ground` or as `ct` and `cn`, not both".to_owned(),
                ));
            }
            Some(ground) => viscous.with_ground(ground_from_py(ground)?),
        };
        Ok(Self {
            model: build_sized!(params.n_links, AnySnake, build(params), |wrap, snake| wrap(
                snake
            ))?,
        })
    }

    /// Number of links `N`.
    #[getter]
    fn n_links(&self) -> usize {
        self.params_of().n_links
    }
    /// Number of generalised coordinates `N + 2`.
    #[getter]
    fn n_dof(&self) -> usize {
        self.params_of().n_links + 2
    }
    /// Link mass `m`, kg.
    #[getter]
    fn link_mass(&self) -> f64 {
        self.params_of().link_mass
    }
    /// Link half-length `l`, m.
    #[getter]
    fn half_length(&self) -> f64 {
        self.params_of().half_length
    }
    /// Link moment of inertia `J`, kg m².
    #[getter]
    fn link_inertia(&self) -> f64 {
        self.params_of().link_inertia
    }
    /// Tangential viscous friction coefficient `c_t`, N s/m (`None` on a `ground` of another
    /// law).
    #[getter]
    fn ct(&self) -> Option<f64> {
        self.viscous().map(|f| f.ct)
    }
    /// Normal viscous friction coefficient `c_n`, N s/m (`None` on a `ground` of another law).
    #[getter]
    fn cn(&self) -> Option<f64> {
        self.viscous().map(|f| f.cn)
    }
    /// The ground as a scenario's `robot.ground` dict: one law (`viscous`, `coulomb`,
    /// `directional`) and `gravity`.
    #[getter]
    fn ground<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ground_to_py(py, &self.params_of().initial_ground())
    }
    /// The parameters as a dict (the `robot` table of a scenario): `ct` and `cn`, or `ground`.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.params_of();
        let out = PyDict::new(py);
        out.set_item("n_links", p.n_links)?;
        out.set_item("link_mass", p.link_mass)?;
        out.set_item("half_length", p.half_length)?;
        out.set_item("link_inertia", p.link_inertia)?;
        match &p.ground {
            None => {
                out.set_item("ct", p.ct)?;
                out.set_item("cn", p.cn)?;
            }
            Some(ground) => out.set_item("ground", ground_to_py(py, ground)?)?,
        }
        Ok(out)
    }
    /// Pickling and `copy.deepcopy`: the constructor's arguments.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, RobotArguments<'py>)> {
        let robot = slf.get();
        let p = robot.params_of();
        let ground = p.ground.map(|g| ground_to_py(slf.py(), &g)).transpose()?;
        let friction = robot.viscous().filter(|_| ground.is_none());
        let arguments = (
            p.n_links,
            p.link_mass,
            p.half_length,
            p.link_inertia,
            friction.map(|f| f.ct),
            friction.map(|f| f.cn),
            ground,
        );
        Ok((slf.get_type().into_any(), arguments))
    }
    fn __repr__(&self) -> String {
        let p = self.params_of();
        let ground = match &p.ground {
            None => format!("ct={}, cn={}", p.ct, p.cn),
            Some(ground) => format!(
                "ground={}",
                serde_json::to_string(ground).unwrap_or_else(|e| e.to_string())
            ),
        };
        format!(
            "Robot(n_links={}, link_mass={}, half_length={}, link_inertia={}, {ground})",
            p.n_links, p.link_mass, p.half_length, p.link_inertia
        )
    }

    /// The mass matrix `G(q)` (the paper's metric, eq. (6)), shape `(N+2, N+2)`.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let g = model.mass_matrix(&vector::<D>("q", q)?);
            Ok(to_array2("mass_matrix", &g)?.into_pyarray(py))
        })
    }
    /// Christoffel symbols, shape `(N+2, N+2, N+2)`: `out[k, i, j] = Γ_{ij,k}` for `kind=1`
    /// (eq. (17)), `Γ^k_{ij}` for `kind=2` (eq. (7)).
    #[pyo3(signature = (q, kind = 1))]
    fn christoffel<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, kind: u8) -> Tensor<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let q = vector::<D>("q", q)?;
            let gamma = match kind {
                1 => model.christoffel_first_kind(&q),
                2 => model.christoffel_second_kind(&q).map_err(to_py_err)?,
                _ => {
                    return Err(config_err(
                        "kind",
                        format!("`kind` must be 1 or 2, got {kind}"),
                    ));
                }
            };
            tensor(py, "christoffel", &gamma)
        })
    }
    /// `out[k] = ∂G/∂q^k`, shape `(N+2, N+2, N+2)`.
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let dg = model.mass_matrix_derivatives(&vector::<D>("q", q)?);
            tensor(py, "mass_matrix_derivatives", &dg)
        })
    }
    /// The former name of `mass_matrix_derivatives` (kept for compatibility).
    fn metric_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        self.mass_matrix_derivatives(py, q)
    }
    /// Coriolis/centrifugal force `c_k = Σ Γ_{ij,k} q̇^i q̇^j`, shape `(N+2,)`.
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let c = model.coriolis(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(to_array1(py, "coriolis", &c)?)
        })
    }
    /// Generalised dissipative force `F_diss` (eq. (15)), `F_diss·q̇ >= 0`, shape `(N+2,)`.
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let f = model.dissipative_force(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(to_array1(py, "dissipative_force", &f)?)
        })
    }
    /// The former name of `dissipative_force` (kept for compatibility).
    fn friction<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        self.dissipative_force(py, q, qd)
    }
    /// Ground friction force on each link CM, global frame, N, shape `(N, 2)`.
    fn link_friction_forces<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let f = model.link_friction_forces(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(to_array2("link_friction_forces", &f)?.into_pyarray(py))
        })
    }
    /// Damping matrix `D(q)` with `F_diss = D q̇`, shape `(N+2, N+2)`.
    fn damping_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let d = model.damping_matrix(&vector::<D>("q", q)?);
            Ok(to_array2("damping_matrix", &d)?.into_pyarray(py))
        })
    }
    /// Accelerations `q̈` for joint torques `ψ` (shape `(N-1,)`), shape `(N+2,)`. Raises
    /// `NumericalError` when finite but extreme input overflows.
    ///
    /// Optional loads besides the ground (the model hooks, docs/model.md §10): `link_forces`
    /// `(N, 2)`, N, global frame, at each link's centre of mass; `link_torques` `(N,)`, N m;
    /// `added_mass`, kg, in each link's frame (first axis along the link), `(2, 2)` for every
    /// link or `(N, 2, 2)`, symmetric positive semi-definite; `added_rotational_inertia`, kg m²,
    /// a number or `(N,)`, `>= 0`. An invalid added inertia raises `ConfigError` naming
    /// `added_inertia`.
    #[pyo3(signature = (q, qd, torques, *, link_forces=None, link_torques=None, added_mass=None, added_rotational_inertia=None))]
    #[allow(clippy::too_many_arguments)]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        link_forces: Option<Arg<'_, 'py>>,
        link_torques: Option<Arg<'_, 'py>>,
        added_mass: Option<Arg<'_, 'py>>,
        added_rotational_inertia: Option<Arg<'_, 'py>>,
    ) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
            let loads = given_loads::<N>(link_forces, link_torques, added_mass, added_rotational_inertia)?;
            let qdd = match loads {
                None => model.forward_dynamics(&q, &qd, &torques),
                Some(loads) => model.forward_dynamics_in(&loads, &q, &qd, &torques),
            }
            .map_err(to_py_err)?;
            Ok(to_array1(py, "forward_dynamics", &qdd)?)
        })
    }
    /// Exact Jacobians of `forward_dynamics` at `(q, q̇, ψ)`, by forward-mode automatic
    /// differentiation (dual numbers; no step size): a tuple `(d_q, d_qd, d_torques)` of
    /// `∂q̈/∂q` `(N+2, N+2)`, `∂q̈/∂q̇` `(N+2, N+2)` and `∂q̈/∂ψ` `(N+2, N-1)`, entry `[i, k]`
    /// the derivative of `q̈[i]` by the `k`-th argument entry. Linearises the plant:
    /// `δq̈ = d_q δq + d_qd δq̇ + d_torques δψ`. Raises as `forward_dynamics` does, and takes
    /// its optional loads (held constant).
    #[pyo3(signature = (q, qd, torques, *, link_forces=None, link_torques=None, added_mass=None, added_rotational_inertia=None))]
    #[allow(clippy::too_many_arguments)]
    fn forward_dynamics_jacobians<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
        link_forces: Option<Arg<'_, 'py>>,
        link_torques: Option<Arg<'_, 'py>>,
        added_mass: Option<Arg<'_, 'py>>,
        added_rotational_inertia: Option<Arg<'_, 'py>>,
    ) -> PyResult<DynamicsJacobians<'py>> {
        with_sized!(&self.model, AnySnake, model => {
            let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
            let loads = given_loads::<N>(link_forces, link_torques, added_mass, added_rotational_inertia)?;
            let jac = match loads {
                None => model.forward_dynamics_jacobians(&q, &qd, &torques),
                Some(loads) => model.forward_dynamics_jacobians_in(&loads, &q, &qd, &torques),
            }
            .map_err(to_py_err)?;
            Ok((
                to_array2("forward_dynamics_jacobians", &jac.wrt_q)?.into_pyarray(py),
                to_array2("forward_dynamics_jacobians", &jac.wrt_qd)?.into_pyarray(py),
                to_array2("forward_dynamics_jacobians", &jac.wrt_torques)?.into_pyarray(py),
            ))
        })
    }
    /// Exact derivatives of `forward_dynamics` at `(q, q̇, ψ)` with respect to the robot's
    /// parameters, shape `(N+2, 4)`: column `k` is `∂q̈/∂p_k` for
    /// `p = (link_mass, link_inertia, ct, cn)` (kg, kg m², N s/m, N s/m), in that order. The
    /// friction columns are the viscous ground's: a robot on another ground raises
    /// `ConfigError` naming `robot.ground`.
    fn forward_dynamics_parameter_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
        torques: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let (q, qd, torques) = state_and_torques::<D, J>(q, qd, torques)?;
            let jac = model
                .forward_dynamics_parameter_jacobian(&q, &qd, &torques)
                .map_err(to_py_err)?;
            Ok(to_array2("forward_dynamics_parameter_jacobian", &jac)?.into_pyarray(py))
        })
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
    ) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let tau = inverse_dynamics(model, q, qd, qdd)?;
            Ok(to_array1(py, "inverse_dynamics", &tau)?)
        })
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
    ) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let tau = inverse_dynamics(model, q, qd, qdd)?;
            Ok(to_array1(py, "joint_torques", &tau.fixed_rows::<J>(0).into_owned())?)
        })
    }
    /// Absolute link angles `θ`, tail first, shape `(N,)`.
    fn link_angles<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let theta = model.link_angles(&vector::<D>("q", q)?);
            Ok(to_array1(py, "link_angles", &theta)?)
        })
    }
    /// Link centres of mass, tail first, m, shape `(N, 2)`.
    fn link_positions<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let positions = model.link_positions(&vector::<D>("q", q)?);
            Ok(to_array2("link_positions", &positions)?.into_pyarray(py))
        })
    }
    /// Link CM velocities, m/s, shape `(N, 2)`.
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let v = model.link_velocities(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(to_array2("link_velocities", &v)?.into_pyarray(py))
        })
    }
    /// The front tip of the head link, m, shape `(2,)`.
    fn head_position<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let head = model.head_position(&vector::<D>("q", q)?);
            Ok(to_array1(py, "head_position", &head)?)
        })
    }
    /// Kinetic energy, J.
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        with_sized!(&self.model, AnySnake, model => {
            let energy = model.kinetic_energy(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(finite_result("kinetic_energy", &[energy])?[0])
        })
    }
    /// Linear momentum `N m ṗ`, kg m/s, shape `(2,)`.
    fn linear_momentum<'py>(&self, py: Python<'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let momentum = model.linear_momentum(&vector::<D>("qd", qd)?);
            Ok(to_array1(py, "linear_momentum", &momentum)?)
        })
    }
    /// Angular momentum about the CM, kg m²/s.
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        with_sized!(&self.model, AnySnake, model => {
            let momentum = model.angular_momentum(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            Ok(finite_result("angular_momentum", &[momentum])?[0])
        })
    }
    /// `β` (eq. (27)), the head's response to each joint acceleration, shape `(N-1,)`.
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        with_sized!(&self.model, AnySnake, model => {
            let beta = model.beta(&vector::<D>("q", q)?);
            Ok(to_array1(py, "beta", &beta)?)
        })
    }
    /// Partial feedback linearisation (eq. (26)–(31)) with this robot's friction:
    /// `{"m_bar": (N-1, N-1), "f": (3,), "beta": (N-1,), "torque_offset": (N-1,)}`.
    fn partial_linearization<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        with_sized!(&self.model, AnySnake, model => {
            let pfl = model.partial_linearization(&vector::<D>("q", q)?, &vector::<D>("qd", qd)?);
            let out = PyDict::new(py);
            out.set_item("m_bar", to_array2("m_bar", &pfl.m_bar())?.into_pyarray(py))?;
            out.set_item("f", to_array1(py, "f", &pfl.f)?)?;
            out.set_item("beta", to_array1(py, "beta", &pfl.beta)?)?;
            let offset = to_array1(py, "torque_offset", &pfl.torque_offset())?;
            out.set_item("torque_offset", offset)?;
            Ok(out)
        })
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
    with_sized!(&robot.model, AnySnake, model => {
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
            snakepf::rollout(model, &x, &inputs, dt, |k, state| {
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
    })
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
    with_sized!(&robot.model, AnySnake, model => {
        let x = PlantState {
            q: vector::<D>("q", q)?,
            qd: vector::<D>("qd", qd)?,
        };
        let torques = vector::<J>("torques", torques)?;
        if finite("dt", dt)? <= 0.0 {
            return Err(config_err("dt", format!("`dt` must be > 0, got {dt}")));
        }
        let mut next = x;
        snakepf::rollout(model, &x, &[torques], dt, |_, state| {
            next = *state;
            ControlFlow::Continue(())
        })
        .map_err(to_py_err)?;
        Ok((
            to_array1(py, "q", &next.q)?,
            to_array1(py, "qd", &next.qd)?,
        ))
    })
}
