//! `snakepf_rs.Robot`: the model's terms at a state, as NumPy arrays.
//!
//! The robot is held as a `Box<dyn RobotModel>` (`robot/model.rs`), one implementation generic
//! over the size; each method here is one call through it.

mod model;

use crate::convert::LinkCount;
use crate::errors::{config_err, scenario_err};
use crate::world::World;
pub(crate) use model::Wrenches;
use model::{
    Arg, DynamicsJacobians, LoadArguments, Matrix, RobotModel, StatePair, Tensor, Trajectory,
    Vector, robot_model,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakepf::RobotParams;
use snakepf::io::ScenarioError;

/// The paper's robot: the defaults of `Robot(...)`.
const PAPER: RobotParams = RobotParams::paper();

/// `Robot(...)`'s arguments: `(n_links, link_mass, half_length, link_inertia, ct, cn, ground,
/// fluid)`.
type RobotArguments<'py> = (
    usize,
    f64,
    f64,
    f64,
    Option<f64>,
    Option<f64>,
    Option<Bound<'py, PyAny>>,
    Option<Bound<'py, PyAny>>,
);

/// A planar snake robot of `n_links` identical links (docs/model.md §1). Coordinates
/// `q = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`, SI units.
///
/// Any `n_links` from 2 to 10,000: up to `MAX_LINKS` (20) the model is compiled for its size;
/// a longer robot computes the same terms in vectors sized at run time (every method, the same
/// numbers; forward dynamics stays `O(N)`). Controllers, simulations and environments take the
/// same range.
///
/// The ground is viscous with `ct`, `cn` (N s/m; 2 and 20 when neither they nor `ground` are
/// given), or `ground`, a dict like a scenario's `robot.ground` (docs/model.md §7):
/// `{"coulomb": {"mu_t": 0.02, "mu_n": 0.2, "smoothing": 0.01}, "gravity": 9.81}`, or
/// `"directional"` with `mu_forward`, `mu_backward`, `mu_normal`; `ct` and `cn` are then left
/// out (and read `None`). A robot that swims has `fluid` instead, a dict like a scenario's
/// `robot.fluid` (docs/model.md §11; `fluid_coefficients` computes one for elliptic links):
/// `forward_dynamics`, its Jacobians, `step` and `rollout` then include the water's drag, added
/// mass and torque; the rigid chain's terms (`mass_matrix`, `coriolis`, `dissipative_force`,
/// `inverse_dynamics`, the energy) stay the chain's own, without the water.
#[pyclass(module = "snakepf_rs", frozen)]
pub(crate) struct Robot {
    model: Box<dyn RobotModel>,
}

impl Robot {
    /// The model behind the class.
    pub(crate) fn model(&self) -> &dyn RobotModel {
        self.model.as_ref()
    }
}

impl Robot {
    fn params_of(&self) -> RobotParams {
        *self.model.params()
    }

    /// The viscous coefficients, if the robot is on a viscous ground.
    fn viscous(&self) -> Option<snakepf::Friction> {
        match self.params_of().initial_ground().law {
            _ if self.params_of().fluid.is_some() => None,
            snakepf::GroundLaw::Viscous(friction) => Some(friction),
            _ => None,
        }
    }
}

/// A `ground=` or `fluid=` argument (a dict like a scenario's `robot.ground`, `robot.fluid`)
/// as its document type; errors name the failing entry (`ground.coulomb.mu`).
fn document_from_py<T: serde::de::DeserializeOwned>(
    obj: &Bound<'_, PyAny>,
    argument: &str,
) -> PyResult<T> {
    let value = crate::scenario::to_json(obj, argument)?;
    snakepf::io::from_json_value(value).map_err(|error| match error {
        ScenarioError::Parse { path, message } => {
            let field = if path == "." {
                argument.to_owned()
            } else {
                format!("{argument}.{path}")
            };
            config_err(&field, format!("invalid `{field}`: {message}"))
        }
        other => scenario_err(other),
    })
}

/// A document (ground, fluid) as JSON text, for a repr.
fn json_text(document: &impl serde::Serialize) -> String {
    serde_json::to_string(document).unwrap_or_else(|e| e.to_string())
}

/// A document (ground, fluid) as the dict a scenario writes.
fn document_to_py<'py>(
    py: Python<'py>,
    document: &impl serde::Serialize,
    argument: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(document).map_err(|e| config_err(argument, e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Robot {
    #[new]
    // The defaults are the core's (`RobotParams::paper()`); the text signature shows them.
    #[pyo3(signature = (n_links = LinkCount(PAPER.n_links), link_mass = PAPER.link_mass, half_length = PAPER.half_length, link_inertia = PAPER.link_inertia, ct = None, cn = None, ground = None, fluid = None))]
    #[pyo3(
        text_signature = "(n_links=4, link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=None, cn=None, ground=None, fluid=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n_links: LinkCount,
        link_mass: f64,
        half_length: f64,
        link_inertia: f64,
        ct: Option<f64>,
        cn: Option<f64>,
        ground: Option<&Bound<'_, PyAny>>,
        fluid: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let viscous = RobotParams {
            n_links: n_links.0,
            link_mass,
            half_length,
            link_inertia,
            ct: ct.unwrap_or(PAPER.ct),
            cn: cn.unwrap_or(PAPER.cn),
            ..PAPER
        };
        let params = match ground {
            None => viscous,
            Some(_) if ct.is_some() || cn.is_some() => {
                return Err(config_err(
                    "ground",
                    "give the ground either as `ground` or as `ct` and `cn`, not both".to_owned(),
                ));
            }
            Some(ground) => viscous.with_ground(document_from_py(ground, "ground")?),
        };
        let params = match fluid {
            None => params,
            Some(_) if ct.is_some() || cn.is_some() || ground.is_some() => {
                return Err(config_err(
                    "fluid",
                    "a robot swims in `fluid` or moves on a ground (`ct` and `cn`, or `ground`), \
                     not both"
                        .to_owned(),
                ));
            }
            Some(fluid) => params.in_fluid(document_from_py(fluid, "fluid")?),
        };
        Ok(Self {
            model: robot_model(params)?,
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
    /// `directional`) and `gravity`; `None` for a robot that swims.
    #[getter]
    fn ground<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.params_of().fluid {
            Some(_) => Ok(py.None().into_bound(py)),
            None => document_to_py(py, &self.params_of().initial_ground(), "ground"),
        }
    }
    /// The water as a scenario's `robot.fluid` dict, or `None` for a robot on a ground.
    #[getter]
    fn fluid<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.params_of()
            .fluid
            .map(|f| document_to_py(py, &f, "fluid"))
            .transpose()
    }
    /// The parameters as a dict (the `robot` table of a scenario): `ct` and `cn`, `ground`, or
    /// `fluid`.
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
            Some(ground) => out.set_item("ground", document_to_py(py, ground, "ground")?)?,
        }
        if let Some(fluid) = &p.fluid {
            out.del_item("ct")?;
            out.del_item("cn")?;
            out.set_item("fluid", document_to_py(py, fluid, "fluid")?)?;
        }
        Ok(out)
    }
    /// Pickling and `copy.deepcopy`: the constructor's arguments.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, RobotArguments<'py>)> {
        let robot = slf.get();
        let p = robot.params_of();
        let ground = p
            .ground
            .map(|g| document_to_py(slf.py(), &g, "ground"))
            .transpose()?;
        let fluid = p
            .fluid
            .map(|f| document_to_py(slf.py(), &f, "fluid"))
            .transpose()?;
        let friction = robot.viscous().filter(|_| ground.is_none());
        let arguments = (
            p.n_links,
            p.link_mass,
            p.half_length,
            p.link_inertia,
            friction.map(|f| f.ct),
            friction.map(|f| f.cn),
            ground,
            fluid,
        );
        Ok((slf.get_type().into_any(), arguments))
    }
    fn __repr__(&self) -> String {
        let p = self.params_of();
        let ground = match (&p.ground, &p.fluid) {
            (_, Some(fluid)) => format!("fluid={}", json_text(fluid)),
            (Some(ground), None) => format!("ground={}", json_text(ground)),
            (None, None) => format!("ct={}, cn={}", p.ct, p.cn),
        };
        format!(
            "Robot(n_links={}, link_mass={}, half_length={}, link_inertia={}, {ground})",
            p.n_links, p.link_mass, p.half_length, p.link_inertia
        )
    }

    /// The mass matrix `G(q)` (the paper's metric, eq. (6)), shape `(N+2, N+2)`.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        self.model.mass_matrix(py, q)
    }
    /// Christoffel symbols, shape `(N+2, N+2, N+2)`: `out[k, i, j] = Γ_{ij,k}` for `kind=1`
    /// (eq. (17)), `Γ^k_{ij}` for `kind=2` (eq. (7)).
    #[pyo3(signature = (q, kind = 1))]
    fn christoffel<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, kind: u8) -> Tensor<'py> {
        self.model.christoffel(py, q, kind)
    }
    /// `out[k] = ∂G/∂q^k`, shape `(N+2, N+2, N+2)`.
    fn mass_matrix_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        self.model.mass_matrix_derivatives(py, q)
    }
    /// The former name of `mass_matrix_derivatives` (kept for compatibility).
    fn metric_derivatives<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Tensor<'py> {
        self.mass_matrix_derivatives(py, q)
    }
    /// Coriolis/centrifugal force `c_k = Σ Γ_{ij,k} q̇^i q̇^j`, shape `(N+2,)`.
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        self.model.coriolis(py, q, qd)
    }
    /// Generalised dissipative force `F_diss` (eq. (15)), `F_diss·q̇ >= 0`, shape `(N+2,)`.
    fn dissipative_force<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Vector<'py> {
        self.model.dissipative_force(py, q, qd)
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
        self.model.link_friction_forces(py, q, qd)
    }
    /// Damping matrix `D(q)` with `F_diss = D q̇`, shape `(N+2, N+2)`.
    fn damping_matrix<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        self.model.damping_matrix(py, q)
    }
    /// Accelerations `q̈` for joint torques `ψ` (shape `(N-1,)`), shape `(N+2,)`. Raises
    /// `NumericalError` when finite but extreme input overflows.
    ///
    /// Optional loads besides the ground (the model hooks, docs/model.md §10): `link_forces`
    /// `(N, 2)`, N, global frame, at each link's centre of mass; `link_torques` `(N,)`, N m;
    /// `added_mass`, kg, in each link's frame (first axis along the link), `(2, 2)` for every
    /// link or `(N, 2, 2)`, symmetric positive semi-definite; `added_rotational_inertia`, kg m²,
    /// a number or `(N,)`, `>= 0`. An invalid added inertia raises `ConfigError` naming
    /// `added_inertia`. `world`: a `World` whose obstacles' contact forces act too
    /// (docs/model.md §12; `world.link_wrenches(robot, q, qd)` gives them).
    #[pyo3(signature = (q, qd, torques, *, link_forces=None, link_torques=None, added_mass=None, added_rotational_inertia=None, world=None))]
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
        world: Option<PyRef<'_, World>>,
    ) -> Vector<'py> {
        let loads = LoadArguments {
            link_forces,
            link_torques,
            added_mass,
            added_rotational_inertia,
            world: world.as_ref().map(|w| &w.world),
        };
        self.model.forward_dynamics(py, q, qd, torques, loads)
    }
    /// Exact Jacobians of `forward_dynamics` at `(q, q̇, ψ)`, by forward-mode automatic
    /// differentiation (dual numbers; no step size): a tuple `(d_q, d_qd, d_torques)` of
    /// `∂q̈/∂q` `(N+2, N+2)`, `∂q̈/∂q̇` `(N+2, N+2)` and `∂q̈/∂ψ` `(N+2, N-1)`, entry `[i, k]`
    /// the derivative of `q̈[i]` by the `k`-th argument entry. Linearises the plant:
    /// `δq̈ = d_q δq + d_qd δq̇ + d_torques δψ`. Raises as `forward_dynamics` does, and takes
    /// its optional loads (held constant).
    #[pyo3(signature = (q, qd, torques, *, link_forces=None, link_torques=None, added_mass=None, added_rotational_inertia=None, world=None))]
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
        world: Option<PyRef<'_, World>>,
    ) -> PyResult<DynamicsJacobians<'py>> {
        let loads = LoadArguments {
            link_forces,
            link_torques,
            added_mass,
            added_rotational_inertia,
            world: world.as_ref().map(|w| &w.world),
        };
        self.model
            .forward_dynamics_jacobians(py, q, qd, torques, loads)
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
        self.model
            .forward_dynamics_parameter_jacobian(py, q, qd, torques)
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
        self.model.inverse_dynamics(py, q, qd, qdd, false)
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
        self.model.inverse_dynamics(py, q, qd, qdd, true)
    }
    /// Absolute link angles `θ`, tail first, shape `(N,)`.
    fn link_angles<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        self.model.link_angles(py, q)
    }
    /// Link centres of mass, tail first, m, shape `(N, 2)`.
    fn link_positions<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Matrix<'py> {
        self.model.link_positions(py, q)
    }
    /// Link CM velocities, m/s, shape `(N, 2)`.
    fn link_velocities<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Arg<'_, 'py>,
    ) -> Matrix<'py> {
        self.model.link_velocities(py, q, qd)
    }
    /// The front tip of the head link, m, shape `(2,)`.
    fn head_position<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
        self.model.head_position(py, q)
    }
    /// Kinetic energy, J.
    fn kinetic_energy(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        self.model.kinetic_energy(q, qd)
    }
    /// Linear momentum `N m ṗ`, kg m/s, shape `(2,)`.
    fn linear_momentum<'py>(&self, py: Python<'py>, qd: Arg<'_, 'py>) -> Vector<'py> {
        self.model.linear_momentum(py, qd)
    }
    /// Angular momentum about the CM, kg m²/s.
    fn angular_momentum(&self, q: Arg<'_, '_>, qd: Arg<'_, '_>) -> PyResult<f64> {
        self.model.angular_momentum(q, qd)
    }
    /// `β` (eq. (27)), the head's response to each joint acceleration, shape `(N-1,)`.
    fn beta<'py>(&self, py: Python<'py>, q: Arg<'_, 'py>) -> Vector<'py> {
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

/// The coefficients of water on links of elliptic cross-section, as a `robot.fluid` dict (for
/// `Robot(fluid=...)` or a scenario): the formulas of Kelasidi et al. (2016), docs/model.md §11,
/// with `half_length` `l` (m), `semi_axes` `(a, b)` (m: `a` in the plane of motion), the water's
/// `density` (kg/m³) and the skin-friction, drag, added-mass and rotational added-mass
/// coefficients; the same `c_t`, `c_n` for the linear and the quadratic drag; still water.
#[pyfunction]
#[pyo3(signature = (half_length, semi_axes, density = 1000.0, C_f = 0.03, C_D = 2.0, C_A = 1.0, C_M = 1.0))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub(crate) fn fluid_coefficients<'py>(
    py: Python<'py>,
    half_length: f64,
    semi_axes: (f64, f64),
    density: f64,
    C_f: f64,
    C_D: f64,
    C_A: f64,
    C_M: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let links = snakepf::EllipticLinks {
        half_length,
        semi_axes,
        density,
        skin_friction: C_f,
        drag: C_D,
        added_mass: C_A,
        rotational_added_mass: C_M,
    };
    let fluid = snakepf::Fluid::of_elliptic_links(&links).map_err(crate::errors::to_py_err)?;
    document_to_py(py, &fluid, "fluid")
}
