"""Scenarios and whole runs: the Python face of the Rust core."""

from __future__ import annotations

import csv
import html
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from snakepf_rs import _snakepf_rs as _rs
from snakepf_rs._errors import ConfigError, SimulationError, SimulationInterrupted

Scenario = Dict[str, Any]
"""A scenario: a plain, JSON/TOML-compatible dict (``robot``, ``controller``, ``initial``,
``simulation``). Only ``robot`` is required; every other section and field takes the paper's
value. NumPy arrays and scalars may stand anywhere a list or a number does. The format is
documented field by field in ``docs/scenario.md`` and by :func:`scenario_schema`."""

FloatArray = npt.NDArray[np.float64]


def paper_scenario(n_links: int = 4) -> Scenario:
    """The paper's scenario (§VI): true friction ``c_t, c_n = 2, 20``, nominal ``1, 10``, gains
    ``K = 2, γ = 15, Λ = 4, γ_θ = 10, Δ = 3 m``, the robot at rest 5 m off the x-axis; 1000 s
    with RK4 at 1 ms, output every 50 ms. ``n_links`` other than 4 keeps everything else."""
    return json.loads(_rs.paper_scenario_json(n_links))


#: The names :func:`preset_scenario` knows (the core's ``snakepf::PRESETS``, then the presets
#: with a world, ``snakepf::WORLD_PRESETS``).
PRESETS = tuple(_rs.PRESETS)


def preset_scenario(name: str, n_links: Optional[int] = None, *, scaled: bool = False) -> Scenario:
    """A preset scenario, complete with every default, for ``n_links`` links (default: the
    preset's own robot's, 10 for ``"swimming"``, 8 for ``"pegs"``, 4 for the others).

    ``scaled=True`` makes the one change a robot of another size than the preset's own needs:
    ``sign`` switching becomes ``saturation`` (boundary layer 0.05). The gait and the gains
    stay (the law turns its gains, accelerations, into torques through the joint-space mass
    matrix, which grows with the robot), but ``sign`` switching chatters through that matrix,
    and on a long robot the chatter sets the torque: ``preset_scenario("paper", n_links=20)``
    peaks at 129 N m, 2.6 times what holds half the robot out against gravity (the summary's
    ``holding_torque``; its ``implausible_torque`` flags it), and its scaled preset at 23 N m
    on the same path at the same speed. Without ``scaled`` a preset is the same for any
    ``n_links`` as it always was.

    The presets:

    - ``"paper"``: :func:`paper_scenario`;
    - ``"circle"``: the paper's robot at rest at the origin heading +x, 2 m outside the
      counter-clockwise circle of radius 3 m about (0, 5); the guidance previews the course
      ``(N - 1) l`` ahead (0.3 m: centre of mass to head), which removes the 0.28 m steady
      offset the paper's law leaves outside this circle; 1200 s;
    - ``"circuit"``: the same robot and controller round a closed 6 m × 4 m rectangle (corners
      at (0, 0), (6, 0), (6, 4), (0, 4), rounded to 1 m), starting at rest at (1, -1); 2000 s;
    - ``"swimming"``: Kelasidi's underwater snake robot (links of 0.14 m and 0.6597 kg, elliptic
      cross-section 3 cm × 5 cm) in water with a cross current of 0.05 m/s towards +y; the
      paper's sliding mode with the water as its model (``controller.nominal_fluid``), the
      eel-like gait (``envelope = "eel"``, 30°, 150°/s, 40°) and integral line-of-sight
      guidance (``look_ahead = 1.5`` m, ``integral_gain = 0.1`` m/s), starting at rest 2 m to
      the right of the x-axis; 150 s (docs/model.md §11);
    - ``"pegs"``: obstacle-aided locomotion (8 links; a ``world`` of pegs): the paper's links
      on an isotropic floor (``ct = cn = 3``), where no gait moves the centre of mass, between
      two staggered rows of pegs (radius 0.04 m, 0.18 m either side of the x-axis, 0.25 m
      apart); the gait alone (``pd`` joint control, no heading feedback; 0.6 rad, phase shift
      -0.6 rad), starting straight at the origin; 60 s (docs/model.md §12);
    - ``"channel"``: the paper's robot and controller following the x-axis from a start on it,
      between two walls 0.07 m either side; 60 s.
    """
    return json.loads(_rs.preset_scenario_json(name, n_links, scaled))


def path_points(scenario: Union[Scenario, str], along_track: npt.ArrayLike) -> FloatArray:
    """The points ``(M, 2)`` of the scenario's path at the along-track positions
    ``along_track`` (m), arcs included: for drawing the path. Closed paths repeat every lap;
    lines and open routes extend beyond their ends."""
    return _rs.path_points(scenario, np.asarray(along_track, dtype=float).ravel().tolist())


def validate_scenario(scenario: Union[Scenario, str]) -> Scenario:
    """Checks a scenario (dict or JSON text) and returns it complete: every default filled in,
    every variant in its tagged form. Raises :class:`ConfigError` whose ``field`` is the dotted
    path of the offending field from the root (``"controller.joint_control.gamma[2]"``)."""
    return json.loads(_rs.validate_scenario_json(scenario))


def scenario_schema() -> Dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a scenario document, generated from the Rust types:
    every field with its description (unit, valid range, default). Lists of one value per joint
    have ``N - 1`` entries and state vectors ``N + 2``; their defaults are shown for ``N = 4``.
    Validation by :func:`validate_scenario` is stricter (ranges, lengths, multiples)."""
    return json.loads(_rs.scenario_schema_json())


def load_scenario(path: Union[str, os.PathLike]) -> Scenario:
    """Reads and validates a scenario from a ``.toml`` or ``.json`` file."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return json.loads(_rs.scenario_toml_to_json(text))
    if suffix == ".json":
        return validate_scenario(text)
    raise ConfigError(f"scenario file must end in .toml or .json, got {path.name!r}", "path")


def scenario_to_toml(scenario: Union[Scenario, str]) -> str:
    """A scenario as TOML text (validated first)."""
    return _rs.scenario_to_toml_text(scenario)


def save_scenario(scenario: Scenario, path: Union[str, os.PathLike]) -> None:
    """Writes a scenario to a ``.toml`` or ``.json`` file (validated first)."""
    path = Path(path)
    if path.suffix.lower() == ".toml":
        path.write_text(scenario_to_toml(scenario), encoding="utf-8")
    elif path.suffix.lower() == ".json":
        path.write_text(json.dumps(validate_scenario(scenario), indent=2), encoding="utf-8")
    else:
        raise ConfigError(f"scenario file must end in .toml or .json, got {path.name!r}", "path")


#: The per-sample arrays of a run, in :attr:`SimulationResult.series` order: the core's table
#: (``snakepf::Series``), which also gives each one's shape and CSV columns.
SERIES = tuple(name for name, _, _, _ in _rs.SERIES)

#: The CSV column stem of each series that has columns (see :meth:`SimulationResult.columns`).
_COLUMN_STEMS = {name: stem for name, _, stem, _ in _rs.SERIES if stem is not None}

#: The shape of each series per sample: ``scalar``, ``coordinates``, ``joints``, ``link_points``.
_SHAPES = {name: shape for name, shape, _, _ in _rs.SERIES}

#: Series added after the first release: older ``.npz`` files load with them as zeros (their
#: value then: a line has one leg, the paper's law no integral state).
_ADDED_SERIES = ("leg", "los_integral", "contact_force", "friction_estimate")


@dataclass(frozen=True, eq=False, repr=False)
class SimulationResult:
    """The samples of a closed-loop run; every array has time along axis 0 (``T`` samples).

    Shapes: ``t (T,)``; ``q, qd (T, N+2)``; ``phi_o, phi_o_dot, phi_o_ddot (T,)``;
    ``torques, joint_references, joint_errors, joint_surfaces (T, N-1)``;
    ``head_error, head_surface, theta_ref, cross_track, along_track, beta_sum (T,)``;
    ``leg (T,)`` (the route leg the projection is on, a corner counting with the leg it ends;
    0 for a line or a circle); ``los_integral (T,)`` (the integral LOS state ``e_int``, s; 0
    without ``integral_gain``);
    ``torque_limited (T,)`` (1.0 where ``torque_limit`` clipped a control evaluation since the
    previous sample, else 0.0); ``link_positions (T, N, 2)`` (link CMs, tail first);
    ``friction_estimate (T, 2)`` (the viscous ``(c_t, c_n)`` the controller used, N s/m: its
    estimate with ``controller.adaptation = "friction"``, else ``nominal_friction``);
    ``contact_force (T, N)`` (the normal force of the scenario's ``world`` obstacles on each
    link, summed over its contacts, N; zeros without obstacles).

    One convention: what the run stored is an attribute (the arrays above, ``scenario``,
    ``summary_json`` and ``summary_table``, the texts the core wrote, ``wall_time``, ``n_links``); what is
    computed from them on each call is a method, and returns a new object the caller may change:
    :meth:`summary` (the summary as a dict), :meth:`series` (the arrays by name), :meth:`columns`
    (the CSV column names for this ``N``): ``result.columns()["q"][:5]``. ``repr`` is one line;
    ``print(result.summary_table)`` shows the summary.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    phi_o: FloatArray
    phi_o_dot: FloatArray
    phi_o_ddot: FloatArray
    torques: FloatArray
    joint_references: FloatArray
    joint_errors: FloatArray
    joint_surfaces: FloatArray
    head_error: FloatArray
    head_surface: FloatArray
    theta_ref: FloatArray
    cross_track: FloatArray
    along_track: FloatArray
    leg: FloatArray
    los_integral: FloatArray
    beta_sum: FloatArray
    torque_limited: FloatArray
    link_positions: FloatArray
    friction_estimate: FloatArray
    contact_force: FloatArray
    scenario: Scenario = field(repr=False)
    """The scenario of the run, complete with every default."""
    summary_json: str = field(repr=False)
    summary_table: str = field(repr=False)
    wall_time: Optional[float] = field(default=None, repr=False)
    """The seconds the run took (on its thread, collecting the arrays excluded); ``None`` for a
    result loaded from a file written before it was recorded."""

    @property
    def n_links(self) -> int:
        """Number of links ``N``."""
        return int(self.scenario["robot"]["n_links"])

    def __repr__(self) -> str:
        """One line: the robot's size, the samples and how far the run got of its duration
        (``print(result.summary_table)`` shows the summary, :meth:`series` the arrays)."""
        duration = float(self.scenario["simulation"]["duration"])
        end = float(self.t[-1]) if len(self.t) else 0.0
        return f"SimulationResult(N={self.n_links}, {len(self.t)} samples, t = 0 to {end:g} s of {duration:g} s)"

    def summary(self) -> Dict[str, Any]:
        """The paper summary (the same numbers the Rust example prints): settling times of the
        joint and head errors (0.01 rad) and of the path (0.05 m), cross-track error at
        10/20/60/120/300 s and at the end, forward speed on the path, peak torque over every
        control evaluation judged against the robot's ``holding_torque`` (``N² m g l / 4``,
        N m: what holds half the robot out against gravity, a scale of what its actuators can
        plausibly give; ``implausible_torque`` is true when the peak exceeds it, and the
        printed summary says so), how many evaluations the torque limit clipped
        (``clipped_evaluations`` of ``control_evaluations``), range of ``phi_o``; for any path,
        the first time within the band (``path_entry_time``) and the RMS cross-track error
        from then on, the mean speed along the path over the run; the time the last waypoint
        of an open route was passed (``last_waypoint_time``, with ``route_length``), and the
        laps completed on a closed path (``laps``, with ``lap_length``). How the run ended:
        ``status`` (``"completed"``, ``"diverged"``, ``"interrupted"`` or ``"failed"``),
        ``stopped_at`` (the time it stopped, s; ``None`` when completed) and ``error`` (the
        message, or ``None``); ``settling_window``: how long before the end a criterion must have
        held for its settling time to count (one gait period), s."""
        return json.loads(self.summary_json)

    def to_html(
        self,
        path: Union[str, os.PathLike, None] = None,
        *,
        others: Sequence["SimulationResult"] = (),
        every: Optional[int] = None,
        **options: Any,
    ) -> Union[Path, str]:
        """The run's viewer, one self-contained HTML file (:func:`snakepf_rs.viewer.to_html`,
        where ``options`` are described): written to ``path``, or returned as text. Needs
        bokeh (``pip install 'snakepf-rs[view]'``)."""
        from snakepf_rs.viewer import to_html

        return to_html(self, path, others=others, every=every, **options)

    def _repr_html_(self) -> str:
        """In a notebook, the run's viewer (at most ``viewer.INLINE_MAX_FRAMES`` frames); the
        one-line ``repr`` when bokeh is not installed."""
        try:
            from snakepf_rs.viewer import inline_html

            return inline_html(self)
        except ImportError:
            return html.escape(repr(self))

    def series(self) -> Dict[str, FloatArray]:
        """Every per-sample array by name."""
        return {name: getattr(self, name) for name in SERIES}

    def to_npz(self, path: Union[str, os.PathLike]) -> None:
        """Writes every array to a compressed ``.npz``, with the scenario and the summary as
        JSON text; :meth:`load` reads it back."""
        extra = {} if self.wall_time is None else {"wall_time": np.array(self.wall_time)}
        np.savez_compressed(
            path,
            scenario=np.array(json.dumps(self.scenario)),
            summary_json=np.array(self.summary_json),
            summary_table=np.array(self.summary_table),
            **extra,
            **self.series(),
        )

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "SimulationResult":
        """Reads a result written by :meth:`to_npz`."""
        with np.load(path, allow_pickle=False) as data:
            missing = [name for name in (*SERIES, "scenario") if name not in data and name not in _ADDED_SERIES]
            if missing:
                raise ConfigError(f"{path}: not a snakepf_rs result (missing {', '.join(missing)})", "path")
            arrays = {name: np.array(data[name]) for name in SERIES if name in data}
            # Results saved before a series existed: its value then (zeros).
            scenario = json.loads(str(data["scenario"]))
            for name in _ADDED_SERIES:
                width = (int(scenario["robot"]["n_links"]),) if _SHAPES[name] == "links" else ()
                arrays.setdefault(name, np.zeros((len(arrays["t"]), *width)))
            if "friction_estimate" not in data:
                # Written before the series existed, by a controller that did not adapt: its
                # nominal friction throughout (zeros for a model that swam).
                controller = scenario["controller"]
                nominal = controller["nominal_friction"]
                value = [0.0, 0.0] if controller.get("nominal_fluid") else [nominal["ct"], nominal["cn"]]
                arrays["friction_estimate"] = np.tile(np.asarray(value, dtype=float), (len(arrays["t"]), 1))
            summary_json = str(data["summary_json"]) if "summary_json" in data else "{}"
            summary_table = str(data["summary_table"]) if "summary_table" in data else ""
            return cls(
                **arrays,
                scenario=scenario,
                summary_json=summary_json,
                summary_table=summary_table,
                wall_time=float(data["wall_time"]) if "wall_time" in data else None,
            )

    def columns(self) -> Dict[str, List[str]]:
        """The CSV column names of each series: vectors get one named column per entry
        (``q`` → ``phi_1 … phi_{N-1}, theta_N, p_x, p_y``; ``torques`` → ``torque_1 …``)."""
        n = self.n_links
        joints = [str(i) for i in range(1, n)]
        coordinates = [f"phi_{i}" for i in joints] + ["theta_N", "p_x", "p_y"]
        names: Dict[str, List[str]] = {}
        for name in SERIES:
            if name not in _COLUMN_STEMS:
                continue
            stem, shape = _COLUMN_STEMS[name], _SHAPES[name]
            if shape == "scalar":
                names[name] = [stem]
            elif shape == "coordinates":
                names[name] = [f"{c}{stem}" for c in coordinates]
            elif shape == "links":
                names[name] = [f"{stem}_{i}" for i in range(1, n + 1)]
            elif shape == "friction":
                names[name] = [f"{stem}_ct", f"{stem}_cn"]
            else:
                names[name] = [f"{stem}_{i}" for i in joints]
        return names

    def to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the time series as CSV, one row per sample, columns named by :meth:`columns`
        (link positions are left to the ``.npz``)."""
        names = self.columns()
        columns = [column for name in names for column in names[name]]
        data = [getattr(self, name).reshape(len(self.t), -1) for name in names]
        table = np.hstack(data) if data else np.zeros((0, 0))
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(columns)
            writer.writerows(table.tolist())


def _result(output: Tuple[Any, str, str, str, Optional[BaseException], float]) -> SimulationResult:
    arrays, summary_json, summary_table, scenario_json, error, wall_time = output
    complete = json.loads(scenario_json)
    result = SimulationResult(
        **arrays, scenario=complete, summary_json=summary_json, summary_table=summary_table, wall_time=wall_time
    )
    if error is not None:
        error.result = result  # type: ignore[attr-defined]
        raise error
    return result


Progress = Union[None, bool, Callable[[float, float], Any]]
"""``None``: silent; ``True``: a progress bar on stderr (tqdm); a callable: called as
``progress(t, duration)`` about every 100 ms of wall time."""


class ProgressBar:
    """A progress bar (tqdm, on stderr) over the robot time of a run: pass it as
    ``simulate(..., progress=bar)`` and close it afterwards. The run tells it its duration (the
    bar appears with the first report, about 100 ms into the run). With ``delay`` (wall time, s)
    it appears only if the run takes longer than that; ``terminal_only`` hides it when stderr is
    not a terminal (logs, CI)."""

    def __init__(self, delay: float = 0.0, terminal_only: bool = False) -> None:
        self._delay = delay
        self._terminal_only = terminal_only
        self._bar: Any = None

    def __call__(self, t: float, duration: float) -> None:
        if self._bar is None:
            from tqdm.auto import tqdm

            self._bar = tqdm(
                total=duration,
                unit="s",
                desc="simulating",
                delay=self._delay,
                disable=None if self._terminal_only else False,
                bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} s of robot time [{elapsed}<{remaining}]",
            )
        # `update` (not setting `n`) honours the delay.
        self._bar.update(max(0.0, min(t, duration) - self._bar.n))

    def close(self) -> None:
        """Removes the bar."""
        if self._bar is not None:
            self._bar.close()


def simulate(scenario: Union[Scenario, str], progress: Progress = None) -> SimulationResult:
    """Runs a scenario to its end in Rust (the GIL is released meanwhile). Ctrl-C stops the run
    within a fraction of a second and raises :class:`SimulationInterrupted` (a
    ``KeyboardInterrupt``) whose ``result`` holds the samples recorded until then and ``time``
    how far the run got.

    ``progress``: ``True`` shows a progress bar, a callable is called as
    ``progress(t, duration)`` about every 100 ms of wall time.

    Raises :class:`ConfigError` for an invalid scenario, and :class:`SimulationError` if the
    run diverges; its ``result`` attribute then holds the samples recorded before the failure.
    """
    if progress is None or progress is False:
        return _result(_rs.simulate_raw(scenario, None))
    if progress is True:
        bar = ProgressBar()
        try:
            return _result(_rs.simulate_raw(scenario, bar))
        finally:
            bar.close()
    if not callable(progress):
        raise TypeError(f"`progress` must be None, a bool or a callable, got {type(progress).__name__}")
    return _result(_rs.simulate_raw(scenario, progress))


def simulate_batch(
    scenarios: Sequence[Union[Scenario, str]],
    threads: Optional[int] = None,
    errors: str = "raise",
    progress: Optional[Callable[[int, int], None]] = None,
    chunk_size: Optional[int] = None,
) -> List[Union[SimulationResult, SimulationError]]:
    """Runs many scenarios in parallel in Rust (rayon, ``threads`` threads, default one per
    core; the GIL is released) and returns their results in order. Robot sizes may differ.
    Ctrl-C stops every run and raises :class:`SimulationInterrupted`, whose ``result`` is the
    list of every run's result in order: the finished ones, and the partial samples of the
    interrupted ones (a run that had not started has its initial sample).

    Every scenario is validated before any runs (a bad one raises :class:`ConfigError` naming
    its index). ``errors="raise"`` raises the first :class:`SimulationError` once all have run;
    ``errors="return"`` puts the error (with its ``.result``) in that scenario's place.
    ``progress(done, total)`` is called each time a scenario finishes. ``chunk_size`` is
    accepted for compatibility and has no effect (progress no longer needs chunks).
    """
    del chunk_size
    if errors not in ("raise", "return"):
        raise ConfigError(f"errors must be 'raise' or 'return', got {errors!r}", "errors")
    scenarios = list(scenarios)
    results: List[Union[SimulationResult, SimulationError]] = []
    outputs, interrupt = _rs.simulate_batch_raw(scenarios, threads, progress)
    stopped = 0
    for output in outputs:
        try:
            results.append(_result(output))
        except SimulationError as error:
            results.append(error)
        except SimulationInterrupted as error:
            results.append(error.result)
            stopped += 1
    if interrupt is not None:
        finished = len(results) - stopped
        error = SimulationInterrupted(f"interrupted: {finished} of {len(results)} runs had finished; the others kept their samples so far")
        error.result = results
        raise error from interrupt
    if errors == "raise":
        for item in results:
            if isinstance(item, SimulationError):
                raise item
    return results
