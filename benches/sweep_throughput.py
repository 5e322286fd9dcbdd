"""What a parameter study costs where it runs: `snakepf_rs.sweep` of the paper's scenario,
each way against the serial sweep, in one process run so the ratios share the machine's state.

    python benches/sweep_throughput.py [--cases 200] [--duration 5] [--workers 2]

Rows: serial (in process, one thread), in process on `--workers` threads, a
`ProcessPoolExecutor(--workers)`, a Dask `LocalCluster` of `--workers` single-threaded worker
processes (started before its timing), a local Ray cluster of `--workers` CPUs when Ray is
installed, each the median of `--repeats` sweeps; then the store:
the same sweep writing every case (its cost per case over the in-process sweep), and resuming it
once all are stored (per case); last, one full paper run (1000 s) as a stored case, at the
50 ms output interval and at 1 s: its wall time and its file's size, the numbers from which a
large study's cost follows. The cases vary the true friction (`robot.ct`), so no two share a
key.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import snakepf_rs as sp


def timed(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        function()
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    base = sp.paper_scenario()
    base["simulation"]["duration"] = args.duration
    over = {"robot.ct": list(np.linspace(1.0, 3.0, args.cases))}

    def run(**options):
        return lambda: sp.sweep(base, over, progress=False, **options)

    rows = [("serial (in process, 1 thread)", timed(run(threads=1), args.repeats))]
    rows.append((f"in process, {args.workers} threads", timed(run(threads=args.workers), args.repeats)))
    with concurrent.futures.ProcessPoolExecutor(args.workers) as pool:
        pool.submit(sum, [0]).result()  # the workers started
        rows.append((f"ProcessPoolExecutor({args.workers})", timed(run(executor=pool), args.repeats)))
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        print("(dask.distributed not installed: no Dask row)")
    else:
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                executor = client.get_executor()
                rows.append((f"Dask LocalCluster, {args.workers} workers", timed(run(executor=executor), args.repeats)))

    try:
        import ray
    except ImportError:
        print("(ray not installed: no Ray row)")
    else:
        ray.init(num_cpus=args.workers, include_dashboard=False)
        try:
            sp.sweep(base, {"robot.ct": [1.0, 2.0]}, executor="ray", progress=False)  # workers started
            rows.append((f"Ray, {args.workers} CPUs", timed(run(executor="ray"), args.repeats)))
        finally:
            ray.shutdown()

    serial = rows[0][1]
    print(f"{args.cases} cases of the paper's scenario, {args.duration:g} s each (median of {args.repeats}):")
    print("| where | wall time (s) | per case (ms) | speed-up over serial |")
    print("|---|---|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds:.2f} | {1000 * seconds / args.cases:.2f} | {serial / seconds:.2f} |")

    here = rows[1][1]
    with tempfile.TemporaryDirectory() as store:
        began = time.perf_counter()
        sp.sweep(base, over, progress=False, store=store, threads=args.workers)
        writing = time.perf_counter() - began
        resuming = timed(lambda: sp.sweep(base, over, progress=False, store=store), args.repeats)
    print()
    print(
        f"store: writing every case costs {1000 * (writing - here) / args.cases:.2f} ms per case over the in-process "
        f"sweep ({writing:.2f} s against {here:.2f} s); resuming a finished sweep reads {1000 * resuming / args.cases:.2f} ms "
        f"per case ({resuming:.2f} s)"
    )
    for interval in (0.05, 1.0):
        paper = sp.paper_scenario()
        paper["simulation"]["output_interval"] = interval
        with tempfile.TemporaryDirectory() as store:
            study = sp.sweep(paper, {"robot.ct": [2.0]}, progress=False, store=store)
            (case,) = Path(store, "cases").glob("*.npz")
            print(
                f"one paper run (1000 s), output every {interval:g} s: {study.table['wall_time'][0]:.2f} s of wall time, "
                f"a case file of {os.path.getsize(case) / 1e6:.2f} MB"
            )


if __name__ == "__main__":
    main()
