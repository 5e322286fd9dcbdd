"""The cost per link of `Robot.forward_dynamics` from Python, at every length: the robots of up to
20 links run the core compiled for their size, longer ones the run-time-sized core
(`DynSnake`). Every size is timed in the same run, interleaved repeat by repeat.

    python benches/python_forward_dynamics.py [--quick]

Prints, per number of links, the median time of one call (the binding's conversions and checks
included), that time per link, and the per-link time relative to N = 20's.
"""

from __future__ import annotations

import argparse
import statistics
import timeit

import numpy as np

import snakepf_rs as sp

SIZES = (4, 10, 20, 50, 100, 200)


def call_of(n_links: int):
    """A forward-dynamics call of an `n_links` robot on the paper's ground at a moving state."""
    robot = sp.Robot(n_links=n_links)
    rng = np.random.default_rng(n_links)
    q, qd = rng.uniform(-0.5, 0.5, n_links + 2), rng.uniform(-0.5, 0.5, n_links + 2)
    torques = rng.uniform(-0.1, 0.1, n_links - 1)
    return lambda: robot.forward_dynamics(q, qd, torques)


def measure(sizes=SIZES, number: int = 20_000, repeats: int = 7) -> dict[int, float]:
    """Median seconds per call for each size, the sizes interleaved within every repeat."""
    calls = {n: call_of(n) for n in sizes}
    times: dict[int, list[float]] = {n: [] for n in sizes}
    for _ in range(repeats):
        for n, call in calls.items():
            # Fewer calls of the longer robots, for about the same time per size.
            count = max(number * 20 // max(n, 20), 1)
            times[n].append(timeit.timeit(call, number=count) / count)
    return {n: statistics.median(t) for n, t in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run: few calls")
    args = parser.parse_args()
    medians = measure(number=200, repeats=1) if args.quick else measure()
    per_link_20 = medians[20] / 20
    print("| N | core | call | per link | per link / N = 20's |")
    print("|---:|---|---:|---:|---:|")
    for n, seconds in medians.items():
        core = "fixed" if n <= sp.MAX_LINKS else "run-time"
        per_link = seconds / n
        print(f"| {n} | {core} | {seconds * 1e6:.2f} µs | {per_link * 1e9:.0f} ns | {per_link / per_link_20:.2f} |")


if __name__ == "__main__":
    main()
