"""Gymnasium environments: learn to steer a snake robot along a path.

``pip install snakepf-rs[gym]`` (Gymnasium >= 1.0). Importing this module registers
``snakepf/PathFollowing-v0``::

    import gymnasium
    import snakepf_rs.gym
    env = gymnasium.make("snakepf/PathFollowing-v0", action="offset")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Every step advances one control period (``control_period``, default 50 ms) of the closed loop
in Rust: the robot of a scenario (any robot, ground and path; the paper's by default) in RK4
steps of the scenario's ``simulation.integrator.rk4.step`` (1 ms by default), the action held as
the action mode says. ``docs/environment.md`` in the repository has the same reference with the
equations.

Action modes (``action=``), bounds taken from the scenario's gait ``α``, ``ω``:

* ``"offset"`` (default): ``[φ_o]``, rad, in ``±offset_bound`` (default ``2α``). The joint
  offset that steers the robot; the scenario's joint law (the paper's sliding mode) tracks the
  gait ``S + φ_o``. The offset moves linearly from the previous action to the new one over the
  period, so the joint references stay continuous. The policy learns the head-angle loop only,
  but an offset that swings with the gait changes the gait itself (a learned policy does
  exactly that; ``examples/learn_steering.py``): bound it tighter for a steering-only task.
* ``"gait"``: ``[φ_o, α, ω]``, in ``±offset_bound``, ``[0, 2α]`` rad, ``[0, 2ω]`` rad/s: the offset as
  above, amplitude and frequency held over the period, the gait's phase ``∫ω dt`` continuous.
* ``"torque"``: the ``N - 1`` joint torques, N m, in ``±torque_bound`` (default: the scenario's
  ``controller.joint_control.torque_limit``, or 1 N m), held over the period.
* ``"none"``: an empty action; the scenario's own controller steers (the paper's compensator
  and line-of-sight guidance), exactly as :func:`snakepf_rs.simulate` runs it: the baseline to
  compare a policy with on the same reward.

Actions outside the bounds are clipped to them; a wrong shape or a NaN raises ``ValueError``.

Observation (``Box`` of ``2N + 2`` float64, clipped to its bounds): the ``N - 1`` joint angles
(rad, ``±π``), the ``N - 1`` joint rates (rad/s, ``±max_rate``), the head angle relative to the
path's course ``θ_N - χ`` (rad, wrapped to ``[-π, π)``), the cross-track error ``e`` of the
centre of mass (m, positive to the left of the path, ``±corridor``), its rate ``ė`` (m/s) and the
speed along the path ``ṡ`` (m/s), both ``±max_rate`` (``simulation.limits.max_rate``, 1000).

Reward of a step: ``w_p Δs - w_e ∫e² dt - w_E ∫Σ|ψ_i φ̇_i| dt`` (progress along the path in
metres, squared cross-track error, joint work in joules; integrals by the rectangle rule on the
RK4 steps), minus ``w_T`` on the step that terminates. ``reward=`` sets any of the weights
``{"progress": 10, "cross_track": 1, "energy": 0.1, "termination": 10}`` (the defaults). The
unweighted terms are in ``info`` as ``progress``, ``squared_cross_track`` and ``work``.

An episode *terminates* when the simulation diverges (``info["termination"]`` says how) or the
centre of mass leaves the corridor ``|e| > corridor`` (default 2 m); it is *truncated* at
``time_limit`` (default 60 s of robot time). ``reset(seed=...)`` draws the start from
``self.np_random``: the centre of mass ``initial_offset`` m to the left of the path's start
(uniform in ``[-0.5, 0.5]`` by default) and the straight robot at rest, at ``initial_heading``
rad from the path's course there (uniform in ``[-π/6, π/6]``). ``options={"offset": d,
"heading": h}`` fixes either (the draws still happen, so the random stream stays the same).

``render_mode="rgb_array"`` draws the robot from above (``render()``, 400 × 400 RGB).
``gymnasium.make_vec(ENV_ID, num_envs=...)`` builds :class:`PathFollowingVectorEnv`, which steps
every copy in one Rust call.
"""

from __future__ import annotations

import json
from typing import Any, Sequence

import numpy as np

try:
    import gymnasium
except ImportError as missing:  # pragma: no cover - depends on the installation
    raise ImportError(
        "snakepf_rs.gym needs Gymnasium >= 1.0: pip install 'snakepf-rs[gym]' (or gymnasium)"
    ) from missing
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from snakepf_rs._api import Scenario, paper_scenario, path_points
from snakepf_rs._snakepf_rs import ENVIRONMENT_DEFAULTS, Environment, Robot, VectorEnvironment

__all__ = ["ENV_ID", "PathFollowingEnv", "PathFollowingVectorEnv"]

ENV_ID = "snakepf/PathFollowing-v0"

#: The configuration's defaults, the core's (``EnvironmentConfig::default``).
_DEFAULTS: dict[str, Any] = json.loads(ENVIRONMENT_DEFAULTS)


def _config(
    action: str,
    control_period: float,
    time_limit: float,
    corridor: float,
    initial_offset: Sequence[float],
    initial_heading: Sequence[float],
    offset_bound: float | None,
    torque_bound: float | None,
    reward: dict[str, float] | None,
) -> dict[str, Any]:
    config: dict[str, Any] = {
        "action": action,
        "control_period": control_period,
        "time_limit": time_limit,
        "corridor": corridor,
        "initial_offset": list(initial_offset),
        "initial_heading": list(initial_heading),
        "offset_bound": offset_bound,
        "torque_bound": torque_bound,
    }
    if reward is not None:
        config["reward"] = reward
    return config


def _scenario(scenario: Scenario | str | None, world: Any = None) -> Scenario | str:
    """The scenario (the paper's by default), with ``world`` (a :class:`snakepf_rs.World` or
    its dict) as its ``world`` section when given."""
    base = paper_scenario() if scenario is None else scenario
    if world is None:
        return base
    base = json.loads(base) if isinstance(base, str) else dict(base)
    base["world"] = world
    return base


def _spaces(env: Environment) -> tuple[spaces.Box, spaces.Box]:
    action_low, action_high = env.action_bounds
    observation_low, observation_high = env.observation_bounds
    action_space = spaces.Box(np.array(action_low), np.array(action_high), dtype=np.float64)
    observation_space = spaces.Box(
        np.array(observation_low), np.array(observation_high), dtype=np.float64
    )
    return action_space, observation_space


def _draw_start(rng: np.random.Generator, config: dict[str, Any]) -> tuple[float, float]:
    """The start of an episode: (offset, heading), drawn in this order."""
    offset = float(rng.uniform(*config["initial_offset"]))
    heading = float(rng.uniform(*config["initial_heading"]))
    return offset, heading


class PathFollowingEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """The path-following task of a scenario (the paper's by default); see the module docstring.

    Parameters are keyword-only after ``scenario`` (a dict or JSON text, as for
    :func:`snakepf_rs.simulate`; it must use RK4 and continuous control). ``world``: a
    :class:`snakepf_rs.World` (or its dict) of obstacles whose contact forces act on the robot,
    in place of the scenario's own ``world`` section (docs/model.md §12). Invalid values raise
    :class:`snakepf_rs.ConfigError` naming the field (``environment.corridor``, …).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        scenario: Scenario | str | None = None,
        *,
        action: str = _DEFAULTS["action"],
        control_period: float = _DEFAULTS["control_period"],
        time_limit: float = _DEFAULTS["time_limit"],
        corridor: float = _DEFAULTS["corridor"],
        initial_offset: Sequence[float] = tuple(_DEFAULTS["initial_offset"]),
        initial_heading: Sequence[float] = tuple(_DEFAULTS["initial_heading"]),
        offset_bound: float | None = None,
        torque_bound: float | None = None,
        reward: dict[str, float] | None = None,
        render_mode: str | None = None,
        world: Any = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: the render modes are None and 'rgb_array'")
        self.render_mode = render_mode
        config = _config(
            action, control_period, time_limit, corridor, initial_offset, initial_heading,
            offset_bound, torque_bound, reward,
        )
        self._env = Environment(_scenario(scenario, world), config)
        #: The complete configuration, every default filled in.
        self.config: dict[str, Any] = json.loads(self._env.config_json)
        #: The complete scenario.
        self.scenario: Scenario = json.loads(self._env.scenario_json)
        self.action_space, self.observation_space = _spaces(self._env)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self.config["control_period"]}
        self._robot: Robot | None = None

    @property
    def n_links(self) -> int:
        """Number of links ``N``."""
        return self._env.n_links

    @property
    def time(self) -> float:
        """Robot time since the reset, s."""
        return self._env.time

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The robot's ``(q, qd)``, each ``(N + 2,)`` (coordinates of ``docs/model.md``)."""
        return self._env.state

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        offset, heading = _draw_start(self.np_random, self.config)
        options = options or {}
        unknown = set(options) - {"offset", "heading"}
        if unknown:
            raise ValueError(f"reset options {sorted(unknown)} are unknown: use offset, heading")
        offset = float(options.get("offset", offset))
        heading = float(options.get("heading", heading))
        return self._env.reset(offset, heading)

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self._env.step(action)

    def render(self) -> np.ndarray | None:
        """With ``render_mode="rgb_array"``: a 400 × 400 RGB picture (uint8) of the robot seen
        from above, 2 m across around its centre of mass, the head red, the path dashed, the
        scenario's obstacles grey (matplotlib). ``None`` without a render mode."""
        if self.render_mode is None:
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from snakepf_rs.plotting import draw_obstacles, link_segments, robot_of

        if self._robot is None:
            self._robot = robot_of(self.scenario)
        q, _ = self.state
        segments = link_segments(self._robot, q)
        fig = Figure(figsize=(4, 4), dpi=100)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_axes((0, 0, 1, 1))
        along = self._env.along_track
        path = path_points(self.scenario, np.linspace(along - 3.0, along + 3.0, 200))
        ax.plot(path[:, 0], path[:, 1], "--", color="0.5", lw=1)
        draw_obstacles(self.scenario, ax)
        for k, (tail, tip) in enumerate(segments):
            colour = "C3" if k == len(segments) - 1 else "C0"
            ax.plot(*np.stack([tail, tip]).T, color=colour, lw=5, solid_capstyle="round")
        ax.set_xlim(q[-2] - 1.0, q[-2] + 1.0)
        ax.set_ylim(q[-1] - 1.0, q[-1] + 1.0)
        ax.set_aspect("equal")
        ax.set_axis_off()
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _autoreset_mode(mode: AutoresetMode | str) -> AutoresetMode:
    """``AutoresetMode.NEXT_STEP`` or ``SAME_STEP``, from the enum, its value or its name."""
    if isinstance(mode, str):
        by_name = {m.name.lower(): m for m in AutoresetMode} | {m.value.lower(): m for m in AutoresetMode}
        key = mode.lower()
        if key not in by_name:
            raise ValueError(f"autoreset_mode={mode!r}: use 'next_step' or 'same_step'")
        mode = by_name[key]
    if mode == AutoresetMode.DISABLED:
        raise ValueError("autoreset_mode=DISABLED is not supported: use NEXT_STEP or SAME_STEP")
    return AutoresetMode(mode)


class PathFollowingVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """``num_envs`` copies of :class:`PathFollowingEnv` stepped in one Rust call (GIL released)
    on ``threads`` threads (default: one per core), with Gymnasium's autoreset: by default
    ``AutoresetMode.NEXT_STEP``, the step after an episode ends resets that environment (reward
    0, neither terminated nor truncated) and ignores its action; with
    ``autoreset_mode=AutoresetMode.SAME_STEP`` (or ``"same_step"``) the step that ends an
    episode resets it at once and returns the new episode's first observation, the last one in
    ``infos["final_obs"]`` (mask ``infos["_final_obs"]``).

    Environment ``i`` draws its starts from its own generator, seeded ``seed + i`` by
    ``reset(seed=seed)`` (or ``seed[i]`` from a list), exactly as
    ``gymnasium.vector.SyncVectorEnv`` seeds its copies: both give the same trajectories, and
    the results do not depend on the thread count. ``infos`` holds ``termination`` messages
    (with the mask ``_termination``) on steps where an environment terminated.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        scenario: Scenario | str | None = None,
        *,
        threads: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **options: Any,
    ) -> None:
        mode = _autoreset_mode(autoreset_mode)
        single = PathFollowingEnv(scenario, **options)
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self._vec = VectorEnvironment(
            single.scenario, single.config, num_envs, threads, mode == AutoresetMode.SAME_STEP
        )
        self.num_envs = self._vec.num_envs
        self.config = single.config
        self.scenario = single.scenario
        self.single_action_space = single.action_space
        self.single_observation_space = single.observation_space
        self.action_space = batch_space(single.action_space, self.num_envs)
        self.observation_space = batch_space(single.observation_space, self.num_envs)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]

    @property
    def threads(self) -> int:
        """The number of threads that step the environments."""
        return self._vec.threads

    def _prepare_next(self, indices: Sequence[int]) -> None:
        starts = [_draw_start(self._rngs[i], self.config) for i in indices]
        self._vec.set_next_start(
            list(indices), [s[0] for s in starts], [s[1] for s in starts]
        )

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if options:
            raise ValueError("PathFollowingVectorEnv.reset takes no options")
        if seed is None:
            seeds: Sequence[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} entries, num_envs = {self.num_envs}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = seeding.np_random(s)[0]
        starts = [_draw_start(rng, self.config) for rng in self._rngs]
        observations = self._vec.reset([s[0] for s in starts], [s[1] for s in starts])
        self._prepare_next(range(self.num_envs))
        return observations, {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        observations, rewards, terminated, truncated, reset, failures, finals = self._vec.step(actions)
        if reset.any():
            self._prepare_next(np.flatnonzero(reset).tolist())
        infos: dict[str, Any] = {}
        for key, entries in (("termination", failures), ("final_obs", finals)):
            if entries:
                values = np.full(self.num_envs, None, dtype=object)
                mask = np.zeros(self.num_envs, dtype=bool)
                for i, value in entries:
                    values[i] = value
                    mask[i] = True
                infos[key], infos[f"_{key}"] = values, mask
        return observations, rewards, terminated, truncated, infos


gymnasium.register(
    id=ENV_ID,
    entry_point="snakepf_rs.gym:PathFollowingEnv",
    vector_entry_point="snakepf_rs.gym:PathFollowingVectorEnv",
)
