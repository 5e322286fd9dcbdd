"""The friction sweep of ``friction_sweep.py`` spread over a dask.distributed cluster.

    python examples/friction_sweep_dask.py                          # a LocalCluster on this machine
    python examples/friction_sweep_dask.py --scheduler tcp://host:8786   # an existing cluster

Scenarios are plain dicts and results are picklable ``SimulationResult`` objects, so dask ships
them as they are; every worker needs ``snakepf_rs`` installed. Each task is one
``snakepf_rs.simulate`` call, which releases the GIL, so a worker's threads run in parallel.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

import snakepf_rs as sp

sys.path.insert(0, str(Path(__file__).resolve().parent))
from friction_sweep import print_table, summary_rows, sweep_scenarios  # noqa: E402


def run_on_cluster(client: Any, scenarios: Sequence[Dict[str, Any]]) -> List[Any]:
    """Runs every scenario as one task; returns results (or the SimulationError) in order."""
    futures = client.map(_simulate_or_error, list(scenarios), pure=False)
    return client.gather(futures)


def _simulate_or_error(scenario: Dict[str, Any]) -> Any:
    try:
        return sp.simulate(scenario)
    except sp.SimulationError as error:
        return error


def main(argv: Sequence[str] = ()) -> int:
    from dask.distributed import Client, LocalCluster, progress

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scheduler", default=None, help="address of a running dask scheduler")
    parser.add_argument("--grid", type=int, default=4)
    parser.add_argument("--duration", type=float, default=120.0)
    args = parser.parse_args(list(argv) or None)
    factors = np.geomspace(0.5, 4.0, args.grid)
    scenarios = sweep_scenarios(factors, factors, args.duration)
    cluster: Optional[Any] = None if args.scheduler else LocalCluster(n_workers=2, threads_per_worker=1)
    with Client(args.scheduler or cluster) as client:
        futures = client.map(_simulate_or_error, scenarios, pure=False)
        progress(futures)
        print_table(summary_rows(client.gather(futures)))
    if cluster is not None:
        cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
