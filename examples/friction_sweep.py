"""Friction-mismatch sweep: the paper's controller (nominal c_t, c_n = 1, 10) on grounds whose true
friction is scaled over a grid, run in parallel by ``snakepf_rs.simulate_batch``.

    python examples/friction_sweep.py [--grid 5] [--duration 300] [--threads N]

Prints, for every (c_t, c_n), the head-angle and joint settling times (0.01 rad) and the
cross-track error at the end.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Dict, List, Sequence

import numpy as np

import snakepf_rs as sp


def sweep_scenarios(ct_factors: Sequence[float], cn_factors: Sequence[float], duration: float) -> List[Dict[str, Any]]:
    """The paper's scenario with true friction ``(f_t ĉ_t, f_n ĉ_n)`` for every pair of factors."""
    scenarios = []
    for ct_factor in ct_factors:
        for cn_factor in cn_factors:
            scenario = sp.paper_scenario()
            nominal = scenario["controller"]["nominal_friction"]
            scenario["robot"]["ct"] = ct_factor * nominal["ct"]
            scenario["robot"]["cn"] = cn_factor * nominal["cn"]
            scenario["simulation"]["duration"] = duration
            scenario["simulation"]["output_interval"] = 0.1
            scenarios.append(scenario)
    return scenarios


def summary_rows(results: Sequence[Any]) -> List[Dict[str, Any]]:
    """One row per run: true friction, settling times, final cross-track error (or the error)."""
    rows = []
    for item in results:
        result = item.result if isinstance(item, sp.SimulationError) else item
        summary = result.summary()
        rows.append(
            {
                "ct": result.scenario["robot"]["ct"],
                "cn": result.scenario["robot"]["cn"],
                "head_settling_time": summary["head_settling_time"],
                "joint_settling_time": summary["joint_settling_time"],
                "final_cross_track": summary["final_cross_track"],
                "error": str(item) if isinstance(item, sp.SimulationError) else None,
            }
        )
    return rows


def print_table(rows: Sequence[Dict[str, Any]]) -> None:
    def seconds(value: Any) -> str:
        return "  never" if value is None else f"{value:7.2f}"

    print(f"{'c_t':>6} {'c_n':>6} {'head [s]':>9} {'joints [s]':>10} {'e(end) [m]':>11}")
    for row in rows:
        line = f"{row['ct']:6.2f} {row['cn']:6.2f} {seconds(row['head_settling_time']):>9} "
        line += f"{seconds(row['joint_settling_time']):>10} {row['final_cross_track']:+11.4f}"
        print(line + (f"  ({row['error']})" if row["error"] else ""))


def main(argv: Sequence[str] = ()) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--grid", type=int, default=5, help="factors per axis, from 0.5 to 4 (default 5)")
    parser.add_argument("--duration", type=float, default=300.0, help="robot time per run, s")
    parser.add_argument("--threads", type=int, default=None, help="rayon threads (default: one per core)")
    args = parser.parse_args(list(argv) or None)
    factors = np.geomspace(0.5, 4.0, args.grid)
    scenarios = sweep_scenarios(factors, factors, args.duration)

    def progress(done: int, total: int) -> None:
        print(f"\r{done}/{total} runs", end="" if done < total else "\n", file=sys.stderr, flush=True)

    started = time.perf_counter()
    results = sp.simulate_batch(scenarios, threads=args.threads, errors="return", progress=progress)
    elapsed = time.perf_counter() - started
    print_table(summary_rows(results))
    print(f"{len(results)} runs of {args.duration:g} s in {elapsed:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
