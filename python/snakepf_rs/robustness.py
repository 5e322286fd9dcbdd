"""How far from its model of the ground each control law still works: the paper's law, the
adaptive law (``controller.adaptation = "friction"``, docs/model.md §13) and the two baselines
on viscous grounds from a tenth to ten times the controller's model, on Coulomb and directional
grounds of several levels, and through a mid-run change from twice to a fifth of the model.

:func:`run_study` runs every law on every ground of :data:`grounds` (one
:func:`~snakepf_rs.sweep`, so a ``store`` resumes it) and returns one row per run with its
outcome (:func:`outcome`), the time it first came within :data:`PATH_BAND` of the path, the RMS
cross-track error from then on, the RMS torque and, for the adaptive law, how far its final
estimate is from the true viscous coefficients. ``python -m snakepf_rs robustness`` prints the
table and draws the region figure (:func:`region_figure`).
"""

from __future__ import annotations

import copy
import csv
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from snakepf_rs._api import Scenario, SimulationResult, paper_scenario, validate_scenario
from snakepf_rs._errors import SimulationError
from snakepf_rs.compare import ANGLE_BAND, COULOMB, PATH_BAND, STEADY_FRACTION

#: The laws compared: ``controller.law`` and ``controller.adaptation``.
LAWS: Dict[str, Tuple[Any, Any]] = {
    "sliding mode (paper)": ("sliding_mode", "none"),
    "sliding mode, adaptive": ("sliding_mode", "friction"),
    "linear (PFL)": ("linear", "none"),
    "PD": ("pd", "none"),
}

#: The viscous grounds, as multiples of the controller's model (``nominal_friction``).
VISCOUS_LEVELS = (0.1, 0.2, 0.35, 0.5, 1.0, 2.0, 5.0, 10.0)
#: The Coulomb and directional grounds, as multiples of :data:`compare.COULOMB` and of the
#: directional ground below.
DRY_LEVELS = (0.25, 1.0, 4.0)
#: The directional ground at level 1 (the benchmark's).
DIRECTIONAL = {"mu_forward": 0.01, "mu_backward": 0.05, "mu_normal": 0.2, "smoothing": 0.01}
#: The mid-run change: from twice to a fifth of the model at this time, s.
CHANGE_TIME = 300.0

#: A run's outcomes, worst first.
OUTCOMES = ("diverged", "joints fail", "misses the path", "reaches the path")


def grounds(base: Optional[Scenario] = None) -> Dict[str, Dict[str, Any]]:
    """The grounds of the study, by name: each ``{"ground", "changes", "viscous"}``, the last
    the true viscous coefficients ``(c_t, c_n)`` at the end of the run (``None`` for a dry
    ground), for the estimate's error."""
    nominal = validate_scenario(base or paper_scenario())["controller"]["nominal_friction"]
    ct, cn = float(nominal["ct"]), float(nominal["cn"])
    out: Dict[str, Dict[str, Any]] = {}
    for level in VISCOUS_LEVELS:
        out[f"viscous {level:g}x"] = {
            "ground": {"viscous": {"ct": level * ct, "cn": level * cn}},
            "changes": [],
            "viscous": (level * ct, level * cn),
        }
    for level in DRY_LEVELS:
        coulomb = {**COULOMB, "mu_t": level * COULOMB["mu_t"], "mu_n": level * COULOMB["mu_n"]}
        out[f"coulomb {level:g}x"] = {"ground": {"coulomb": coulomb}, "changes": [], "viscous": None}
    for level in DRY_LEVELS:
        directional = {key: (value if key == "smoothing" else level * value) for key, value in DIRECTIONAL.items()}
        out[f"directional {level:g}x"] = {"ground": {"directional": directional}, "changes": [], "viscous": None}
    out["viscous 2x -> 0.2x"] = {
        "ground": {"viscous": {"ct": 2.0 * ct, "cn": 2.0 * cn}},
        "changes": [{"at": CHANGE_TIME, "ground": {"viscous": {"ct": 0.2 * ct, "cn": 0.2 * cn}}}],
        "viscous": (0.2 * ct, 0.2 * cn),
    }
    return out


def outcome(result: Union[SimulationResult, SimulationError]) -> str:
    """``diverged`` (the run stopped), ``joints fail`` (it completed but the RMS joint error
    over its last :data:`compare.STEADY_FRACTION` is above :data:`compare.ANGLE_BAND`: the
    joints do not follow the gait), ``reaches the path`` (within :data:`PATH_BAND`) or
    ``misses the path``."""
    if isinstance(result, SimulationError):
        return "diverged"
    t = result.t
    steady = t >= t[0] + (1.0 - STEADY_FRACTION) * (t[-1] - t[0])
    if float(np.sqrt(np.mean(result.joint_errors[steady] ** 2))) > ANGLE_BAND:
        return "joints fail"
    return "reaches the path" if np.any(np.abs(result.cross_track) < PATH_BAND) else "misses the path"


Row = Dict[str, Any]


def _row(law: str, ground: str, true: Optional[Tuple[float, float]], output: Union[SimulationResult, SimulationError]) -> Row:
    row: Row = {"ground": ground, "law": law, "outcome": outcome(output)}
    result = output.result if isinstance(output, SimulationError) else output
    row["stopped_at"] = float(output.time) if isinstance(output, SimulationError) else None
    cross = np.abs(result.cross_track) if result is not None and len(result.t) else np.zeros(0)
    inside = np.flatnonzero(cross < PATH_BAND)
    row["path_reached"] = float(result.t[inside[0]]) if len(inside) else None
    row["rms_cross_track"] = float(np.sqrt(np.mean(result.cross_track[inside[0] :] ** 2))) if len(inside) else None
    row["rms_torque"] = float(np.sqrt(np.mean(result.torques**2))) if result is not None and len(result.t) else None
    estimate = result.friction_estimate[-1] if result is not None and len(result.t) else None
    row["estimate"] = None if estimate is None else (float(estimate[0]), float(estimate[1]))
    adaptive = LAWS[law][1] != "none"
    row["estimate_error"] = (
        max(abs(estimate[0] / true[0] - 1.0), abs(estimate[1] / true[1] - 1.0))
        if adaptive and true is not None and estimate is not None
        else None
    )
    return row


def run_study(
    duration: Optional[float] = None,
    threads: Optional[int] = None,
    store: Union[None, str, Path] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    base: Optional[Scenario] = None,
    laws: Optional[Sequence[str]] = None,
) -> Tuple[List[Row], Dict[Tuple[str, str], Union[SimulationResult, SimulationError]]]:
    """Every law of :data:`LAWS` (or the named ``laws``) on every ground of :func:`grounds`,
    from ``base`` (default the paper's scenario, 1,000 s; ``duration`` shortens it), as one
    :func:`~snakepf_rs.sweep`; returns the rows and the results by ``(law, ground)``."""
    from snakepf_rs.studies import sweep

    scenario = copy.deepcopy(base or paper_scenario())
    if duration is not None:
        scenario["simulation"]["duration"] = float(duration)
    chosen = list(LAWS) if laws is None else list(laws)
    study_grounds = grounds(scenario)
    cells = [(law, name) for name in study_grounds for law in chosen]
    robots = []
    for _, name in cells:
        robot = {k: v for k, v in scenario["robot"].items() if k not in ("ct", "cn", "ground", "ground_changes", "fluid")}
        robot["ground"] = study_grounds[name]["ground"]
        robot["ground_changes"] = study_grounds[name]["changes"]
        robots.append(robot)
    over = {
        "controller.law": [LAWS[law][0] for law, _ in cells],
        "controller.adaptation": [LAWS[law][1] for law, _ in cells],
        "robot": robots,
    }
    study = sweep(scenario, over, mode="zip", store=store, threads=threads, progress=progress or False)
    rows, results = [], {}
    for number, (law, name) in enumerate(cells):
        output = study.outcome(number)
        results[(law, name)] = output
        rows.append(_row(law, name, study_grounds[name]["viscous"], output))
    return rows, results


def _cell(row: Row, key: str) -> str:
    value = row[key]
    if key == "outcome":
        return value + (f" at {row['stopped_at']:.1f} s" if row["stopped_at"] is not None else "")
    if value is None:
        return "never" if key == "path_reached" else "—"
    if key == "path_reached":
        return f"{value:.0f}"
    if key == "estimate_error":
        return f"{100 * value:.2g} %"
    if key == "estimate":
        return f"({value[0]:.3g}, {value[1]:.3g})"
    return f"{value:.3g}"


#: The table's columns: ``(key, heading)``.
COLUMNS = (
    ("outcome", "outcome"),
    ("path_reached", "reaches path (s)"),
    ("rms_cross_track", "RMS cross-track after (m)"),
    ("rms_torque", "RMS torque (N m)"),
    ("estimate", "final (ĉ_t, ĉ_n)"),
    ("estimate_error", "estimate error"),
)


def markdown_table(rows: Sequence[Row]) -> str:
    """The rows as a Markdown table, one row per (ground, law)."""
    header = ["ground", "law"] + [name for _, name in COLUMNS]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join([row["ground"], row["law"]] + [_cell(row, key) for key, _ in COLUMNS]) + " |")
    return "\n".join(lines) + "\n"


def write_csv(rows: Sequence[Row], path: Union[str, Path]) -> None:
    """The rows as CSV."""
    keys = ["ground", "law", "outcome", "stopped_at", "path_reached", "rms_cross_track", "rms_torque", "estimate_ct", "estimate_cn", "estimate_error"]
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            flat = {k: row.get(k) for k in keys}
            flat["estimate_ct"], flat["estimate_cn"] = row["estimate"] if row["estimate"] else (None, None)
            writer.writerow({k: ("" if v is None else v) for k, v in flat.items()})


def region_figure(rows: Sequence[Row], path: Union[str, Path]) -> Path:
    """The region figure: grounds across, laws down, each cell coloured by its outcome and
    labelled with the time it reached the path."""
    from snakepf_rs.plotting import _pyplot

    plt = _pyplot()
    from matplotlib.colors import ListedColormap

    ground_names = list(dict.fromkeys(r["ground"] for r in rows))
    law_names = list(dict.fromkeys(r["law"] for r in rows))
    grid = np.full((len(law_names), len(ground_names)), np.nan)
    fig, ax = plt.subplots(figsize=(max(8.0, 0.75 * len(ground_names) + 2.5), 0.6 * len(law_names) + 2.6))
    colours = ListedColormap(["#d62728", "#ff7f0e", "#bcbd22", "#2ca02c"])
    for row in rows:
        i, j = law_names.index(row["law"]), ground_names.index(row["ground"])
        grid[i, j] = OUTCOMES.index(row["outcome"])
        label = "" if row["path_reached"] is None else f"{row['path_reached']:.0f}"
        ax.text(j, i, label, ha="center", va="center", fontsize=7)
    ax.imshow(grid, cmap=colours, vmin=-0.5, vmax=len(OUTCOMES) - 0.5, aspect="auto")
    ax.set_xticks(range(len(ground_names)), ground_names, rotation=50, ha="right", fontsize=8)
    ax.set_yticks(range(len(law_names)), law_names, fontsize=8)
    handles = [plt.Rectangle((0, 0), 1, 1, color=colours(k)) for k in range(len(OUTCOMES))]
    ax.legend(handles, OUTCOMES, loc="upper center", bbox_to_anchor=(0.5, -0.45), ncol=4, fontsize=8, frameon=False)
    ax.set_title("Each law on each ground (numbers: seconds until within 5 cm of the path)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
