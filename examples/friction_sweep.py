"""Friction-mismatch sweep: the paper's controller (nominal c_t, c_n = 1, 10) on grounds whose true
friction is scaled over a grid, one ``snakepf_rs.sweep`` in this process, on a Dask cluster or on
a Ray cluster.

    python examples/friction_sweep.py [--grid 5] [--duration 300] [--store DIR]
    python examples/friction_sweep.py --dask                       # a two-worker Dask LocalCluster
    python examples/friction_sweep.py --dask tcp://host:8786       # an existing Dask cluster
    python examples/friction_sweep.py --ray                        # a local Ray cluster (pip install ray)
    python examples/friction_sweep.py --ray auto                   # the Ray cluster this machine is in

Prints, for every (c_t, c_n), the head-angle and joint settling times (0.01 rad) and the
cross-track error at the end. With ``--store`` a second call (or one after Ctrl-C) runs only
the cases not stored yet. Every Dask or Ray worker needs ``snakepf_rs`` installed.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

import snakepf_rs as sp

#: The controller's model of the ground: the factors scale it.
NOMINAL = sp.paper_scenario()["controller"]["nominal_friction"]


def base(duration: float) -> Dict[str, Any]:
    """The paper's scenario for ``duration`` seconds, sampled every 0.1 s."""
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = duration
    scenario["simulation"]["output_interval"] = 0.1
    return scenario


def friction_grid(ct_factors: Sequence[float], cn_factors: Sequence[float]) -> Dict[str, List[float]]:
    """The swept true friction ``(f_t ĉ_t, f_n ĉ_n)`` for every pair of factors."""
    return {
        "robot.ct": [float(f) * NOMINAL["ct"] for f in ct_factors],
        "robot.cn": [float(f) * NOMINAL["cn"] for f in cn_factors],
    }


def summary_rows(study: sp.SweepResult) -> List[Dict[str, Any]]:
    """One row per case: true friction, settling times, final cross-track error (or the error)."""
    columns = ["robot.ct", "robot.cn", "head_settling_time", "joint_settling_time", "final_cross_track", "error"]
    table = study.table[columns].astype(object).where(study.table[columns].notna(), None)
    return [
        {"ct": row[0], "cn": row[1], "head_settling_time": row[2], "joint_settling_time": row[3],
         "final_cross_track": row[4], "error": row[5]}
        for row in table.itertuples(index=False)
    ]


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
    parser.add_argument("--threads", type=int, default=None, help="threads in this process (default: one per core)")
    parser.add_argument("--store", default=None, help="keep each case here; a second call runs only the missing ones")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--dask", nargs="?", const="local", default=None, metavar="ADDRESS", help="run on Dask")
    where.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS", help="run on Ray")
    args = parser.parse_args(list(argv) or None)
    factors = np.geomspace(0.5, 4.0, args.grid)
    over = friction_grid(factors, factors)
    executor: Optional[Any] = None
    cleanup: List[Any] = []
    if args.dask is not None:
        from dask.distributed import Client, LocalCluster

        if args.dask == "local":
            cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
            cleanup.append(cluster)
        client = Client(cluster if args.dask == "local" else args.dask)
        cleanup.insert(0, client)
        executor = client.get_executor()
    elif args.ray is not None:
        import ray

        ray.init(address=None if args.ray == "local" else args.ray, include_dashboard=False)
        executor = "ray"
    try:
        study = sp.sweep(base(args.duration), over, store=args.store, executor=executor, threads=args.threads)
    finally:
        for item in cleanup:
            item.close()
        if executor == "ray":
            import ray

            ray.shutdown()
    print_table(summary_rows(study))
    print(f"{len(study)} runs of {args.duration:g} s, {study.ran} run now", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
