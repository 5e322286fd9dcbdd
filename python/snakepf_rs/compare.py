"""The controller benchmark: every control law on every ground, one table.

The paper claims robustness: its sliding-mode controller keeps the snake on the path when the
ground is not the one its model assumes. :func:`run_benchmark` tests that claim against the
two baselines of ``controller.law`` (``linear``: the paper's structure with linear feedback in
place of both sliding-mode terms; ``pd``: model-free PD joint control with a proportional
heading offset) on grounds of the model's kind and of other kinds, all in one
:func:`~snakepf_rs.sweep` (which can store and resume it, and run it on a cluster). ``python -m snakepf_rs compare`` runs it and writes
``compare.csv``, ``compare.md`` and ``compare.png``.

Every run is the paper's scenario (the robot at rest 5 m off the x-axis, line-of-sight
guidance with Δ = 3 m, the controller's model viscous with ĉ_t, ĉ_n = 1, 10) with only the
law and the ground changed. The metrics (:func:`metrics`) come from the output samples.
"""

from __future__ import annotations

import copy
import csv
import itertools
import math
from pathlib import Path
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from snakepf_rs._api import Scenario, SimulationResult, paper_scenario, validate_scenario
from snakepf_rs._errors import SimulationError
from snakepf_rs.plotting import gait_period, link_angles

#: The control laws compared, by the name the table gives them: ``controller.law`` values.
LAWS: Dict[str, Any] = {
    "sliding mode (paper)": "sliding_mode",
    "linear (PFL)": "linear",
    "PD": "pd",
}

#: Time of the ground change in the ``"viscous x2 -> coulomb"`` ground, s.
CHANGE_TIME = 400.0

#: The Coulomb ground: dry friction whose full force, μ m g, is about the paper's viscous force
#: at the gait's speeds (μ_n m g ≈ 1 N; c_n v_n ≈ 20 × 0.05 N), with the same 1 : 10 ratio.
COULOMB = {"mu_t": 0.02, "mu_n": 0.2, "smoothing": 0.01}

#: The grounds, by the name the table gives them: ``(robot.ground, robot.ground_changes)``.
#: ``viscous x1`` is the controller's own model (ĉ_t, ĉ_n = 1, 10); ``x2`` is the paper's true
#: ground (2, 20).
GROUNDS: Dict[str, Tuple[Dict[str, Any], List[Dict[str, Any]]]] = {
    "viscous x1 (model)": ({"viscous": {"ct": 1.0, "cn": 10.0}}, []),
    "viscous x2 (paper)": ({"viscous": {"ct": 2.0, "cn": 20.0}}, []),
    "viscous x4": ({"viscous": {"ct": 4.0, "cn": 40.0}}, []),
    "coulomb": ({"coulomb": dict(COULOMB)}, []),
    "directional": (
        {"directional": {"mu_forward": 0.01, "mu_backward": 0.05, "mu_normal": 0.2, "smoothing": 0.01}},
        [],
    ),
    "viscous x2 -> coulomb": (
        {"viscous": {"ct": 2.0, "cn": 20.0}},
        [{"at": CHANGE_TIME, "ground": {"coulomb": dict(COULOMB)}}],
    ),
}

#: Error below which the joint and heading angles count as settled, rad.
ANGLE_BAND = 0.05
#: Distance from the path that counts as on it, m.
PATH_BAND = 0.05
#: The steady state over which the RMS errors are taken: this last fraction of the run.
STEADY_FRACTION = 0.25

#: The metrics, in table order: ``(key, heading, unit)``.
COLUMNS: Tuple[Tuple[str, str, str], ...] = (
    ("joint_settling", "joint settling", "s"),
    ("head_settling", "heading settling", "s"),
    ("rms_joint_error", "RMS joint error", "rad"),
    ("rms_head_error", "RMS heading error", "rad"),
    ("path_reached", "reaches path", "s"),
    ("rms_cross_track", "RMS cross-track", "m"),
    ("speed", "speed along path", "m/s"),
    ("rms_torque", "RMS torque", "N m"),
    ("energy_per_metre", "energy per metre", "J/m"),
    ("chattering", "torque variation", "N m/s"),
)


#: The name of the base scenario's own ground (or water) in a table: the row whose robot is
#: the base's as it is (ground, ground changes or fluid), only the law replaced.
OWN = "the scenario's own"

Laws = Dict[str, Any]
Grounds = Dict[str, Optional[Tuple[Dict[str, Any], List[Dict[str, Any]]]]]


def default_laws(base: Scenario) -> Laws:
    """The laws a benchmark on ``base`` compares: :data:`LAWS`, except that a base whose
    ``controller.law`` is a baseline with its own gains (``{"pd": {...}}`` or ``{"linear":
    {...}}``) compares that baseline with those gains."""
    laws = dict(LAWS)
    own = validate_scenario(base)["controller"]["law"]
    for name, law in LAWS.items():
        if isinstance(own, dict) and law in own:
            laws[name] = own
    return laws


#: The gains :func:`tune_baselines` tries for each baseline, every combination.
TUNING_GRIDS: Dict[str, Dict[str, List[float]]] = {
    "linear": {"joint_gain": [5, 10, 20, 50, 100, 200], "head_gain": [1, 2, 5, 10, 20, 50]},
    "pd": {"kp": [0.5, 1.0, 2.0, 5.0, 10.0], "kd": [0.0, 0.01, 0.05], "heading_gain": [0.05, 0.1, 0.2]},
}


def nominal_scenario(base: Scenario) -> Scenario:
    """``base`` with the robot in the controller's own model of its medium: the viscous
    ground ``controller.nominal_friction`` (no ground changes), or for a robot that swims the
    water ``controller.nominal_fluid`` (no current); the sliding-mode law."""
    scenario = validate_scenario(base)
    robot, controller = scenario["robot"], scenario["controller"]
    for key in ("ct", "cn", "ground", "ground_changes", "fluid"):
        robot.pop(key, None)
    if controller.get("nominal_fluid") is not None:
        robot["fluid"] = copy.deepcopy(controller["nominal_fluid"])
    else:
        robot["ct"], robot["cn"] = controller["nominal_friction"]["ct"], controller["nominal_friction"]["cn"]
    controller["law"] = "sliding_mode"
    return scenario


def tune_baselines(
    base: Scenario,
    duration: Optional[float] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> "Tuning":
    """Tunes both baselines on ``base`` by the rule that chose their defaults: on the
    controller's own model of the medium (:func:`nominal_scenario`), every gain combination of
    :data:`TUNING_GRIDS` is run; those whose peak torque (over every control evaluation) is at
    most the sliding mode's there are kept; among them, the ones that first come within
    :data:`PATH_BAND` of the path win (times within one gait period of the best are ties),
    ties broken by the smaller RMS joint error over the last :data:`STEADY_FRACTION` of the run
    (to 4 decimals), then by the larger gains. (On its own model the linear law tracks exactly,
    so the torque budget alone picks its gains.) Returns a :class:`Tuning`. One :func:`~snakepf_rs.sweep` of every run,
    ``progress(done, total)`` as it goes; ``duration`` defaults to the base's."""
    nominal = nominal_scenario(base)
    if duration is not None:
        nominal["simulation"]["duration"] = duration
    nominal["simulation"]["output_interval"] = 0.02
    cases: List[Tuple[str, Dict[str, float]]] = [("sliding_mode", {})]
    for law, grid in TUNING_GRIDS.items():
        names = list(grid)
        cases += [(law, dict(zip(names, combo))) for combo in itertools.product(*grid.values())]
    from snakepf_rs.studies import sweep

    over = {"controller.law": [{law: gains} if gains else law for law, gains in cases]}
    study = sweep(nominal, over, mode="zip", threads=threads, progress=progress or False)
    outputs = [study.outcome(i) for i in range(len(cases))]
    reference = outputs[0]
    if isinstance(reference, SimulationError):
        raise reference
    budget = reference.summary()["peak_torque"]
    period = gait_period(nominal)
    grids: Dict[str, List[Tuple[Dict[str, float], Optional[Row]]]] = {law: [] for law in TUNING_GRIDS}
    for (law, gains), output in zip(cases[1:], outputs[1:]):
        row: Optional[Row] = None
        if not isinstance(output, SimulationError):
            row = dict(metrics(output), peak_torque=output.summary()["peak_torque"])
        grids[law].append((gains, row))
    laws = dict(LAWS)
    for name, law in LAWS.items():
        if law in grids:
            laws[name] = {law: _choose(law, grids[law], budget, period)}
    return Tuning(laws, grids, budget)


class Tuning(NamedTuple):
    """What :func:`tune_baselines` found."""

    #: :data:`LAWS` with the chosen gains of each baseline.
    laws: Laws
    #: Each baseline's grid, ``(gains, metrics)``: the metrics of :func:`metrics` with
    #: ``peak_torque``, or ``None`` for a run that diverged.
    grids: Dict[str, List[Tuple[Dict[str, float], Optional[Row]]]]
    #: The sliding mode's peak torque on the controller's model, N m: the budget.
    budget: float


def _choose(
    law: str, grid: List[Tuple[Dict[str, float], Optional[Row]]], budget: float, period: float
) -> Dict[str, float]:
    """:func:`tune_baselines`'s rule on one law's grid."""
    feasible = [(gains, row) for gains, row in grid if row is not None and row["peak_torque"] <= budget]
    if not feasible:
        raise ValueError(
            f"no gains of TUNING_GRIDS[{law!r}] keep the peak torque within the sliding mode's "
            f"({budget:.4g} N m) on the controller's model of the medium"
        )

    def reached(row: Row) -> float:
        return math.inf if row["path_reached"] is None else row["path_reached"]

    best = min(reached(row) for _, row in feasible)
    candidates = [(gains, row) for gains, row in feasible if reached(row) <= best + period]
    gains, _ = min(candidates, key=lambda c: (round(c[1]["rms_joint_error"], 4), [-g for g in c[0].values()]))
    return gains


def own_ground(base: Scenario) -> Optional[Tuple[Dict[str, Any], List[Dict[str, Any]]]]:
    """The base scenario's ground as ``(robot.ground, robot.ground_changes)`` (a viscous
    ``ct``, ``cn`` as its tagged form), or ``None`` for a robot that swims."""
    robot = validate_scenario(base)["robot"]
    if "fluid" in robot:
        return None
    ground = robot.get("ground", {"viscous": {"ct": robot.get("ct"), "cn": robot.get("cn")}})
    return ground, list(robot.get("ground_changes", []))


def default_grounds(base: Scenario) -> Grounds:
    """The grounds a benchmark on ``base`` compares: the base's own first (:data:`OWN`), then
    :data:`GROUNDS`; the own row is left out when it is one of them (the paper's scenario is
    on ``viscous x2``)."""
    own = own_ground(base)
    fixed: Grounds = dict(GROUNDS)
    if own is not None and any(own == (g, list(c)) for g, c in GROUNDS.values()):
        return fixed
    return {OWN: None, **fixed}


def scenarios(
    duration: Optional[float] = None,
    output_interval: float = 0.02,
    laws: Optional[Laws] = None,
    grounds: Optional[Grounds] = None,
    base: Optional[Scenario] = None,
) -> List[Tuple[str, str, Scenario]]:
    """``(law, ground, scenario)`` for every cell of the table, laws outermost. ``laws`` maps a
    name to a ``controller.law`` value, ``grounds`` a name to ``(robot.ground,
    robot.ground_changes)``, or to ``None`` for the base's own ground (or water); by default
    :func:`default_laws` and :func:`default_grounds`. Every cell is ``base`` (default: the paper's
    scenario; any robot, path and controller gains) with its ground (a swimming robot's water
    too) and law replaced, run for ``duration`` seconds (default: the base's own) and sampled
    every ``output_interval`` seconds."""
    base = paper_scenario() if base is None else validate_scenario(base)
    laws = default_laws(base) if laws is None else laws
    grounds = default_grounds(base) if grounds is None else grounds
    if duration is not None:
        base["simulation"]["duration"] = duration
    base["simulation"]["output_interval"] = output_interval
    cells = []
    for law_name, law in laws.items():
        for ground_name, medium in grounds.items():
            scenario = copy.deepcopy(base)
            if medium is not None:
                ground, changes = medium
                robot = scenario["robot"]
                for key in ("ct", "cn", "ground", "ground_changes", "fluid"):
                    robot.pop(key, None)
                robot["ground"] = copy.deepcopy(ground)
                if changes:
                    robot["ground_changes"] = copy.deepcopy(changes)
            scenario["controller"]["law"] = copy.deepcopy(law)
            cells.append((law_name, ground_name, scenario))
    return cells


def _settling_time(t: np.ndarray, violation: np.ndarray, window: float) -> Optional[float]:
    """The time after which ``violation`` is false to the end, if that is at least ``window``
    seconds before the end (one gait period: the run summary's rule); ``None`` (never)
    otherwise: a run that meets the band only in its last moments has not settled."""
    if violation[-1]:
        return None
    bad = np.flatnonzero(violation)
    settled = float(t[0]) if len(bad) == 0 else float(t[bad[-1] + 1])
    return settled if float(t[-1]) - settled >= window else None


def heading_error(result: SimulationResult) -> np.ndarray:
    """The error of the heading the run's law steers, rad, wrapped to ``(-π, π]``: the head's
    angle for the model-based laws (``result.head_error``), the mean link angle for ``pd``
    (which steers it: docs/model.md §8)."""
    law = result.scenario["controller"]["law"]
    if not (law == "pd" or (isinstance(law, dict) and "pd" in law)):
        return np.asarray(result.head_error)
    mean_angle = np.asarray(link_angles(result)).mean(axis=1)
    return np.angle(np.exp(1j * (np.asarray(result.theta_ref) - mean_angle)))


def metrics(result: SimulationResult) -> Dict[str, Optional[float]]:
    """The benchmark's numbers for one run, from its output samples:

    - ``joint_settling``, ``head_settling``: the time after which every joint error (the
      heading error, :func:`heading_error`: the head's angle, or the mean link angle for
      ``pd``) stays below :data:`ANGLE_BAND` to the end, at least one gait period before it,
      s (``None``: never; the run summary's rule, with its own band);
    - ``rms_joint_error``, ``rms_head_error``: RMS over the last :data:`STEADY_FRACTION` of the
      run (all joints together; the heading error), rad;
    - ``path_reached``: the first time the cross-track error is within :data:`PATH_BAND`, s;
      ``rms_cross_track``: its RMS from then on, m;
    - ``speed``: mean speed along the path, ``(s*(end) − s*(0))/duration``, m/s;
    - ``rms_torque``: RMS of every joint torque over the run, N m;
    - ``energy_per_metre``: the actuators' absolute mechanical work ``∫ Σ|ψ_i φ̇_i| dt``
      (trapezoidal) over the distance along the path, J/m;
    - ``chattering``: the torques' total variation per second, ``Σ_k Σ_i |ψ_i(t_{k+1}) −
      ψ_i(t_k)| / duration`` at the output rate, N m/s (a smooth gait's torques vary by
      about ``4 α_ψ f`` per joint, with amplitude ``α_ψ`` and frequency ``f``; chattering adds
      sample-to-sample jumps).
    """
    t = result.t
    duration = float(t[-1] - t[0])
    window = gait_period(result.scenario)
    steady = t >= t[0] + (1.0 - STEADY_FRACTION) * duration
    joint = np.abs(result.joint_errors).max(axis=1)
    heading = heading_error(result)
    cross = np.abs(result.cross_track)
    inside = np.flatnonzero(cross < PATH_BAND)
    reached = float(t[inside[0]]) if len(inside) else None
    distance = float(result.along_track[-1] - result.along_track[0])
    torques = result.torques
    joint_rates = result.qd[:, : torques.shape[1]]
    power = np.abs(torques * joint_rates).sum(axis=1)
    work = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
    return {
        "joint_settling": _settling_time(t, joint >= ANGLE_BAND, window),
        "head_settling": _settling_time(t, np.abs(heading) >= ANGLE_BAND, window),
        "rms_joint_error": float(np.sqrt(np.mean(result.joint_errors[steady] ** 2))),
        "rms_head_error": float(np.sqrt(np.mean(heading[steady] ** 2))),
        "path_reached": reached,
        "rms_cross_track": float(np.sqrt(np.mean(result.cross_track[inside[0] :] ** 2))) if reached is not None else None,
        "speed": distance / duration,
        "rms_torque": float(np.sqrt(np.mean(torques**2))),
        "energy_per_metre": work / distance if distance > 0 else math.inf,
        "chattering": float(np.abs(np.diff(torques, axis=0)).sum() / duration),
    }


Row = Dict[str, Any]


def run_benchmark(
    duration: Optional[float] = None,
    output_interval: float = 0.02,
    threads: Optional[int] = None,
    laws: Optional[Laws] = None,
    grounds: Optional[Grounds] = None,
    base: Optional[Scenario] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    store: Union[None, str, Path] = None,
    executor: Any = None,
) -> Tuple[List[Row], Dict[Tuple[str, str], Union[SimulationResult, SimulationError]]]:
    """Runs every law on every ground (``laws`` × ``grounds``, by default :func:`default_laws` ×
    :func:`default_grounds`, on ``base``, as in :func:`scenarios`) as one
    :func:`~snakepf_rs.sweep` (``progress(done, total)`` as it goes; ``store`` and ``executor``
    as there: a stored benchmark resumes, and it runs on any executor) and returns the table's
    rows (``law``, ``ground``, the :data:`COLUMNS` metrics, and ``status``: ``"ok"`` or the
    divergence) and the results by ``(law, ground)``. A run that diverges keeps its samples up to
    the failure; its metrics are then ``None``."""
    from snakepf_rs.studies import sweep

    cells = scenarios(duration, output_interval, laws, grounds, base)
    over = {"controller.law": [s["controller"]["law"] for _, _, s in cells], "robot": [s["robot"] for _, _, s in cells]}
    study = sweep(cells[0][2], over, mode="zip", store=store, executor=executor, threads=threads, progress=progress or False)
    rows: List[Row] = []
    results: Dict[Tuple[str, str], Union[SimulationResult, SimulationError]] = {}
    for number, (law, ground, _) in enumerate(cells):
        output = study.outcome(number)
        results[(law, ground)] = output
        row: Row = {"law": law, "ground": ground}
        if isinstance(output, SimulationError):
            row.update({key: None for key, _, _ in COLUMNS})
            row["status"] = f"diverged at t = {output.time:.1f} s ({output.quantity})"
        else:
            row.update(metrics(output))
            row["status"] = "ok"
        rows.append(row)
    return rows, results


def _cell(value: Any, key: str) -> str:
    if value is None:
        return "never" if key.endswith("settling") or key == "path_reached" else "—"
    if isinstance(value, str):
        return value
    if key.endswith("settling") or key == "path_reached":
        return f"{value:.0f}"
    return f"{value:.3g}"


def markdown_table(rows: Sequence[Row]) -> str:
    """The rows as a Markdown table, one row per (ground, law), in the rows' order of grounds
    and laws."""
    header = ["ground", "law"] + [f"{name} ({unit})" for _, name, unit in COLUMNS]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    grounds = list(dict.fromkeys(r["ground"] for r in rows))
    laws = list(dict.fromkeys(r["law"] for r in rows))
    for row in sorted(rows, key=lambda r: (grounds.index(r["ground"]), laws.index(r["law"]))):
        cells = [row["ground"], row["law"]] + [_cell(row[key], key) for key, _, _ in COLUMNS]
        if row["status"] != "ok":
            cells[-1] += f" ({row['status']})"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n\n" + LEGEND + "\n"


#: What the table's columns mean (printed under it).
LEGEND = (
    f"Settling: the time after which the error stays within the band to the end, at least one "
    f"gait period before it (else never); bands {ANGLE_BAND} rad for the joints and the heading, "
    f"{PATH_BAND} m for the path. Heading: the head's angle for the model-based laws, the mean "
    f"link angle for PD (the heading each law steers). RMS errors over the last "
    f"{STEADY_FRACTION:.0%} of the run; reaches path: first within the band, RMS cross-track "
    f"from then on; energy: the actuators' absolute work per metre along the path; torque "
    f"variation: the torques' total variation per second at the output rate."
)


def write_csv(rows: Sequence[Row], path: Union[str, Path]) -> None:
    """The rows as CSV (empty cells for metrics a run does not have)."""
    keys = ["law", "ground"] + [key for key, _, _ in COLUMNS] + ["status"]
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row[k] is None else row[k]) for k in keys})


def plot(results: Dict[Tuple[str, str], Union[SimulationResult, SimulationError]], path: Union[str, Path]) -> Path:
    """One panel per ground: the cross-track error of every law over time (the laws and
    grounds of ``results``, in their order)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grounds = list(dict.fromkeys(ground for _, ground in results))
    laws = list(dict.fromkeys(law for law, _ in results))
    columns = 3
    rows = math.ceil(len(grounds) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.0 * rows), sharex=True, sharey=True)
    for ax, ground in zip(np.ravel(axes), grounds):
        for law in laws:
            output = results[(law, ground)]
            run = output.result if isinstance(output, SimulationError) else output
            if run is not None and len(run.t):
                ax.plot(run.t, run.cross_track, label=law, lw=1.0)
        output = results[(laws[0], ground)]
        run = output.result if isinstance(output, SimulationError) else output
        for change in (run.scenario["robot"].get("ground_changes", []) if run is not None else []):
            ax.axvline(change["at"], color="0.5", ls=":", lw=1.0)
        ax.set_title(ground, fontsize=10)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, alpha=0.3)
    for ax in np.ravel(axes)[len(grounds) :]:
        ax.set_visible(False)
    for ax in np.atleast_2d(axes)[:, 0]:
        ax.set_ylabel("cross-track error e (m)")
    for ax in np.atleast_2d(axes)[-1, :]:
        ax.set_xlabel("t (s)")
    np.ravel(axes)[0].legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
