"""Type stubs of the compiled module (kept by hand; checked with ``mypy.stubtest``)."""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "ENVIRONMENT_DEFAULTS",
    "MAX_LINKS",
    "MIN_LINKS",
    "PRESETS",
    "SERIES",
    "Controller",
    "Environment",
    "Robot",
    "VectorEnvironment",
    "World",
    "__version__",
    "fluid_coefficients",
    "paper_scenario_json",
    "path_points",
    "preset_scenario_json",
    "scenario_schema_json",
    "rollout",
    "scenario_to_toml_text",
    "scenario_toml_to_json",
    "simulate_batch_raw",
    "simulate_raw",
    "step",
    "validate_scenario_json",
]

__version__: str
#: The fewest links of any robot (2).
MIN_LINKS: int
#: The largest size compiled in (20): a `Robot`, `Controller`, simulation or learning environment
#: takes up to 10,000 links, beyond 20 in the run-time-sized core (the same numbers, to the bit).
MAX_LINKS: int
#: The names of the preset scenarios.
PRESETS: List[str]
#: The learning environment's configuration defaults, as JSON text.
ENVIRONMENT_DEFAULTS: str
#: The per-sample series of a run, in order: ``(name, shape, column_stem, step_key)``, shape one
#: of ``"scalar"``, ``"coordinates"``, ``"joints"``, ``"link_points"``.
SERIES: List[Tuple[str, str, Optional[str], Optional[str]]]

_FloatArray = npt.NDArray[np.float64]
_ArrayLike = Union[npt.ArrayLike, Sequence[float]]
_ScenarioLike = Union[Dict[str, Any], str]

@final
class Robot:
    def __new__(
        cls,
        n_links: int = 4,
        link_mass: float = 0.5,
        half_length: float = 0.1,
        link_inertia: float = 0.0016,
        ct: Optional[float] = None,
        cn: Optional[float] = None,
        ground: Optional[Dict[str, Any]] = None,
        fluid: Optional[Dict[str, Any]] = None,
    ) -> Robot: ...
    @property
    def n_links(self) -> int: ...
    @property
    def n_dof(self) -> int: ...
    @property
    def link_mass(self) -> float: ...
    @property
    def half_length(self) -> float: ...
    @property
    def link_inertia(self) -> float: ...
    @property
    def ct(self) -> Optional[float]: ...
    @property
    def cn(self) -> Optional[float]: ...
    @property
    def ground(self) -> Optional[Dict[str, Any]]: ...
    @property
    def fluid(self) -> Optional[Dict[str, Any]]: ...
    def params(self) -> Dict[str, Any]: ...
    def mass_matrix(self, q: _ArrayLike) -> _FloatArray: ...
    def christoffel(self, q: _ArrayLike, kind: int = 1) -> _FloatArray: ...
    def mass_matrix_derivatives(self, q: _ArrayLike) -> _FloatArray: ...
    def metric_derivatives(self, q: _ArrayLike) -> _FloatArray: ...
    def coriolis(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray: ...
    def dissipative_force(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray: ...
    def friction(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray: ...
    def link_friction_forces(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray: ...
    def damping_matrix(self, q: _ArrayLike) -> _FloatArray: ...
    def forward_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        torques: _ArrayLike,
        *,
        link_forces: Optional[_ArrayLike] = None,
        link_torques: Optional[_ArrayLike] = None,
        added_mass: Optional[_ArrayLike] = None,
        added_rotational_inertia: Optional[Union[float, _ArrayLike]] = None,
        world: Optional["World"] = None,
    ) -> _FloatArray:
        """``qdd`` for joint torques ``(N-1,)``, shape ``(N+2,)``. Optional loads besides the
        ground: ``link_forces`` ``(N, 2)`` (N, global frame, at each link's centre of mass),
        ``link_torques`` ``(N,)`` (N m), ``added_mass`` ``(2, 2)`` or ``(N, 2, 2)`` (kg, link
        frame, symmetric positive semi-definite), ``added_rotational_inertia`` a float or
        ``(N,)`` (kg m², ``>= 0``); ``world``: a :class:`World` whose obstacles' contact forces
        act too."""
    def forward_dynamics_jacobians(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        torques: _ArrayLike,
        *,
        link_forces: Optional[_ArrayLike] = None,
        link_torques: Optional[_ArrayLike] = None,
        added_mass: Optional[_ArrayLike] = None,
        added_rotational_inertia: Optional[Union[float, _ArrayLike]] = None,
        world: Optional["World"] = None,
    ) -> Tuple[_FloatArray, _FloatArray, _FloatArray]:
        """Exact ``(dqdd/dq, dqdd/dqd, dqdd/dtorques)``, shapes ``(N+2, N+2)``,
        ``(N+2, N+2)``, ``(N+2, N-1)``; entry ``[i, k]`` is the derivative of ``qdd[i]``.
        Takes ``forward_dynamics``' optional loads, held constant."""
    def forward_dynamics_parameter_jacobian(
        self, q: _ArrayLike, qd: _ArrayLike, torques: _ArrayLike
    ) -> _FloatArray:
        """Exact ``dqdd/d(link_mass, link_inertia, ct, cn)``, shape ``(N+2, 4)``, columns in
        that order (viscous ground only; another ground raises ``ConfigError``)."""
    def inverse_dynamics(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _FloatArray: ...
    def joint_torques(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _FloatArray: ...
    def link_angles(self, q: _ArrayLike) -> _FloatArray: ...
    def link_positions(self, q: _ArrayLike) -> _FloatArray: ...
    def link_velocities(self, q: _ArrayLike, qd: _ArrayLike) -> _FloatArray: ...
    def head_position(self, q: _ArrayLike) -> _FloatArray: ...
    def kinetic_energy(self, q: _ArrayLike, qd: _ArrayLike) -> float: ...
    def linear_momentum(self, qd: _ArrayLike) -> _FloatArray: ...
    def angular_momentum(self, q: _ArrayLike, qd: _ArrayLike) -> float: ...
    def beta(self, q: _ArrayLike) -> _FloatArray: ...
    def partial_linearization(self, q: _ArrayLike, qd: _ArrayLike) -> Dict[str, _FloatArray]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[int, float, float, float, float, float]]: ...

@final
class World:
    """Fixed obstacles (pegs ``{"circle": {"center": [x, y], "radius": R}}``, walls
    ``{"segment": {"from": [x, y], "to": [x, y]}}``) and the contact law between them and the
    links (``contact``: ``stiffness``, ``exponent``, ``dissipation``, ``friction``,
    ``smoothing``, ``link_radius``, ``points_per_link``, each optional). A scenario's
    ``"world"`` entry."""

    def __new__(
        cls, obstacles: Optional[Sequence[Mapping[str, Any]]] = None, contact: Optional[Mapping[str, Any]] = None
    ) -> World: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __len__(self) -> int: ...
    def link_wrenches(self, robot: Robot, q: _ArrayLike, qd: _ArrayLike) -> Tuple[_FloatArray, _FloatArray]:
        """The contact forces ``(N, 2)`` (N, global frame, at each link's centre of mass) and
        torques ``(N,)`` (N m) on ``robot``'s links at ``(q, qd)``."""

@final
class Controller:
    def __new__(cls, scenario: _ScenarioLike) -> Controller: ...
    @property
    def n_links(self) -> int: ...
    @property
    def period(self) -> float: ...
    @property
    def compensator(self) -> Tuple[float, float]: ...
    @property
    def los_integral(self) -> float: ...
    @property
    def friction_estimate(self) -> Optional[Tuple[float, float]]: ...
    @property
    def progress(self) -> Optional[Dict[str, Any]]: ...
    def reset(self, phi_o: float = 0.0, phi_o_dot: float = 0.0, los_integral: float = 0.0) -> None: ...
    def step(self, t: float, q: _ArrayLike, qd: _ArrayLike, dt: Optional[float] = None) -> _FloatArray: ...
    def torque_jacobians(
        self, t: float, q: _ArrayLike, qd: _ArrayLike
    ) -> Tuple[_FloatArray, _FloatArray, _FloatArray]:
        """``(torques, dtorques/dq, dtorques/dqd)``, shapes ``(N-1,)``, ``(N-1, N+2)``,
        ``(N-1, N+2)``, exact, at the controller's current state (not advanced)."""
    def step_diagnostics(
        self, t: float, q: _ArrayLike, qd: _ArrayLike, dt: Optional[float] = None
    ) -> Dict[str, Any]: ...
    def __reduce__(
        self,
    ) -> Tuple[Any, Tuple[str], Tuple[float, float, float, Optional[Tuple[int, float, float, float]]]]: ...
    def __setstate__(self, state: Any) -> None: ...

_Observation = _FloatArray
_StepTuple = Tuple[_FloatArray, float, bool, bool, Dict[str, Any]]
_PickledEpisode = Tuple[
    int, List[float], List[float], float, float, Optional[float], Tuple[int, float, float, float],
    float, float, float, float, Optional[List[float]],
]

@final
class Environment:
    """The learning environment of a scenario; `snakepf_rs.gym.PathFollowingEnv` wraps it."""

    def __new__(cls, scenario: _ScenarioLike, config: Union[Dict[str, Any], str, None] = None) -> Environment: ...
    @property
    def n_links(self) -> int: ...
    @property
    def scenario_json(self) -> str: ...
    @property
    def config_json(self) -> str: ...
    @property
    def action_bounds(self) -> Tuple[List[float], List[float]]: ...
    @property
    def observation_bounds(self) -> Tuple[List[float], List[float]]: ...
    @property
    def along_track(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> Tuple[_FloatArray, _FloatArray]: ...
    def reset(self, offset: float, heading: float) -> Tuple[_Observation, Dict[str, Any]]: ...
    def reset_to(self, q: _ArrayLike, qd: _ArrayLike) -> Tuple[_Observation, Dict[str, Any]]: ...
    def step(self, action: Union[_ArrayLike, float]) -> _StepTuple: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str, str], _PickledEpisode]: ...
    def __setstate__(self, state: Any) -> None: ...

@final
class VectorEnvironment:
    """Many environments stepped in one call; `snakepf_rs.gym.PathFollowingVectorEnv` wraps it."""

    def __new__(
        cls,
        scenario: _ScenarioLike,
        config: Optional[Dict[str, Any]],
        num_envs: int,
        threads: Optional[int] = None,
        same_step: bool = False,
    ) -> VectorEnvironment: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def config_json(self) -> str: ...
    def reset(self, offsets: _ArrayLike, headings: _ArrayLike) -> _FloatArray: ...
    def set_next_start(self, indices: Sequence[int], offsets: _ArrayLike, headings: _ArrayLike) -> None: ...
    def step(
        self, actions: _ArrayLike
    ) -> Tuple[
        _FloatArray,
        _FloatArray,
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        List[Tuple[int, str]],
        List[Tuple[int, _FloatArray]],
    ]: ...

def rollout(
    robot: Robot, q: _ArrayLike, qd: _ArrayLike, torques: _ArrayLike, dt: float
) -> Tuple[_FloatArray, _FloatArray]: ...
def step(
    robot: Robot, q: _ArrayLike, qd: _ArrayLike, torques: _ArrayLike, dt: float
) -> Tuple[_FloatArray, _FloatArray]: ...
def paper_scenario_json(n_links: int = 4) -> str: ...
def preset_scenario_json(name: str, n_links: Optional[int] = None, scaled: bool = False) -> str: ...
def path_points(scenario: _ScenarioLike, along_track: Sequence[float]) -> _FloatArray: ...
def validate_scenario_json(scenario: _ScenarioLike) -> str: ...
def scenario_toml_to_json(text: str) -> str: ...
def scenario_to_toml_text(scenario: _ScenarioLike) -> str: ...
def scenario_schema_json() -> str: ...

_RunOutput = Tuple[Dict[str, _FloatArray], str, str, str, Optional[BaseException], float]

def fluid_coefficients(
    half_length: float,
    semi_axes: Tuple[float, float],
    density: float = 1000.0,
    C_f: float = 0.03,
    C_D: float = 2.0,
    C_A: float = 1.0,
    C_M: float = 1.0,
) -> Dict[str, Any]: ...
def simulate_batch_raw(
    scenarios: Sequence[_ScenarioLike],
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Tuple[List[_RunOutput], Optional[BaseException]]: ...
def simulate_raw(
    scenario: _ScenarioLike,
    progress: Optional[Callable[[float, float], Any]] = None,
) -> _RunOutput: ...
