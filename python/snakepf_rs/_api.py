"""Scenarios and whole runs: the Python face of the Rust core."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from snakepf_rs import _snakepf_rs as _rs
from snakepf_rs._errors import ConfigError, SimulationError

Scenario = Dict[str, Any]
"""A scenario: a plain, JSON/TOML-compatible dict with the Rust serde schema
(``robot``, ``controller``, ``initial``, ``simulation``); see :func:`paper_scenario`."""

FloatArray = npt.NDArray[np.float64]


def paper_scenario(n_links: int = 4) -> Scenario:
    """The paper's scenario (§VI): true friction ``c_t, c_n = 2, 20``, nominal ``1, 10``, gains
    ``K = 2, γ = 15, Λ = 4, γ_θ = 10, Δ = 3 m``, the robot at rest 5 m off the x-axis; 1000 s
    with RK4 at 1 ms, output every 50 ms. ``n_links`` other than 4 keeps everything else."""
    return json.loads(_rs.paper_scenario_json(n_links))


def validate_scenario(scenario: Union[Scenario, str]) -> Scenario:
    """Checks a scenario (dict or JSON text) and returns it normalised (every field present).
    Raises :class:`ConfigError` naming the offending field."""
    return json.loads(_rs.validate_scenario_json(scenario))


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


#: The per-sample arrays of a run, in :attr:`SimulationResult.series` order.
SERIES = (
    "t",
    "q",
    "qd",
    "phi_o",
    "phi_o_dot",
    "phi_o_ddot",
    "torques",
    "joint_references",
    "joint_errors",
    "joint_surfaces",
    "head_error",
    "head_surface",
    "theta_ref",
    "cross_track",
    "along_track",
    "beta_sum",
    "link_positions",
)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The samples of a closed-loop run; every array has time along axis 0 (``T`` samples).

    Shapes: ``t (T,)``; ``q, qd (T, N+2)``; ``phi_o, phi_o_dot, phi_o_ddot (T,)``;
    ``torques, joint_references, joint_errors, joint_surfaces (T, N-1)``;
    ``head_error, head_surface, theta_ref, cross_track, along_track, beta_sum (T,)``;
    ``link_positions (T, N, 2)`` (link CMs, tail first).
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
    beta_sum: FloatArray
    link_positions: FloatArray
    scenario: Scenario = field(repr=False)
    summary_json: str = field(repr=False)
    summary_table: str = field(repr=False)

    @property
    def n_links(self) -> int:
        """Number of links ``N``."""
        return int(self.scenario["robot"]["n_links"])

    def summary(self) -> Dict[str, Any]:
        """The paper summary (the same numbers the Rust example prints): settling times of the
        joint and head errors (0.01 rad) and of the path (0.05 m), cross-track error at
        10/20/60/120/300 s and at the end, forward speed on the path, peak torque, range of
        ``phi_o``."""
        return json.loads(self.summary_json)

    def series(self) -> Dict[str, FloatArray]:
        """Every per-sample array by name."""
        return {name: getattr(self, name) for name in SERIES}

    def to_npz(self, path: Union[str, os.PathLike]) -> None:
        """Writes every array to a compressed ``.npz`` (plus the scenario as JSON text)."""
        np.savez_compressed(path, scenario=np.array(json.dumps(self.scenario)), **self.series())

    def to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the time series as CSV, one row per sample (vectors as ``name_i`` columns;
        link positions are left to the ``.npz``)."""
        columns: List[str] = []
        data: List[FloatArray] = []
        for name, array in self.series().items():
            if name == "link_positions":
                continue
            if array.ndim == 1:
                columns.append(name)
                data.append(array[:, None])
            else:
                columns.extend(f"{name}_{i}" for i in range(array.shape[1]))
                data.append(array)
        table = np.hstack(data) if data else np.zeros((0, 0))
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(columns)
            writer.writerows(table.tolist())


def _result(scenario: Union[Scenario, str], output: Tuple[Any, str, str, Optional[BaseException]]) -> SimulationResult:
    arrays, summary_json, summary_table, error = output
    normalised = scenario if isinstance(scenario, dict) else json.loads(scenario)
    result = SimulationResult(**arrays, scenario=normalised, summary_json=summary_json, summary_table=summary_table)
    if error is not None:
        error.result = result  # type: ignore[attr-defined]
        raise error
    return result


def simulate(scenario: Union[Scenario, str]) -> SimulationResult:
    """Runs a scenario to its end in Rust (the GIL is released meanwhile).

    Raises :class:`ConfigError` for an invalid scenario, and :class:`SimulationError` if the
    run diverges; its ``result`` attribute then holds the samples recorded before the failure.
    """
    return _result(scenario, _rs.simulate_raw(scenario))


def simulate_batch(
    scenarios: Sequence[Union[Scenario, str]],
    threads: Optional[int] = None,
    errors: str = "raise",
    progress: Optional[Callable[[int, int], None]] = None,
    chunk_size: Optional[int] = None,
) -> List[Union[SimulationResult, SimulationError]]:
    """Runs many scenarios in parallel in Rust (rayon, ``threads`` threads, default one per
    core; the GIL is released) and returns their results in order. Robot sizes may differ.

    Every scenario is validated before any runs (a bad one raises :class:`ConfigError` naming
    its index). ``errors="raise"`` raises the first :class:`SimulationError` once all have run;
    ``errors="return"`` puts the error (with its ``.result``) in that scenario's place.
    ``progress(done, total)`` is called after each chunk of ``chunk_size`` scenarios (default
    ``4 × threads``) when given.
    """
    if errors not in ("raise", "return"):
        raise ConfigError(f"errors must be 'raise' or 'return', got {errors!r}", "errors")
    scenarios = list(scenarios)
    size = len(scenarios) if progress is None else (chunk_size or 4 * (threads or os.cpu_count() or 1))
    if size < len(scenarios):
        # Chunked: fail fast, before any chunk runs (one call validates a whole chunk itself).
        for index, scenario in enumerate(scenarios):
            try:
                _rs.validate_scenario_json(scenario)
            except ConfigError as error:
                raise ConfigError(f"scenarios[{index}]: {error}", error.field) from None
    results: List[Union[SimulationResult, SimulationError]] = []
    for start in range(0, len(scenarios), max(size, 1)):
        chunk = scenarios[start : start + max(size, 1)]
        for scenario, output in zip(chunk, _rs.simulate_batch_raw(chunk, threads)):
            try:
                results.append(_result(scenario, output))
            except SimulationError as error:
                results.append(error)
        if progress is not None:
            progress(len(results), len(scenarios))
    if errors == "raise":
        for item in results:
            if isinstance(item, SimulationError):
                raise item
    return results
