"""What the Python binding adds to one control step: `Controller.step` against
`Controller._noop_step`, a method of the same class that takes the same arguments, reads
nothing and returns a new `(N-1,)` array, timed in the same run, interleaved.

    python benches/binding_overhead.py [--quick]

The difference of the medians is what the step costs beyond a call through the binding: the
conversion of `q` and `qd`, the checks, and the control law itself (criterion's
`control/control_step` times the law alone in Rust: `cargo bench -p snake-benches --bench step
-- control_step`).
"""

from __future__ import annotations

import argparse
import statistics
import timeit

import numpy as np

import snakepf_rs as sp


def per_call(call, number: int, repeats: int) -> list[float]:
    """Seconds per call of `call`, one figure per repeat."""
    return [t / number for t in timeit.repeat(call, number=number, repeat=repeats)]


def measure(n_links: int, number: int, repeats: int) -> tuple[float, float]:
    """Medians (s) of `step` and `_noop_step` for an `n_links` robot on the paper's ground and
    path, at a state of the paper's start, the two interleaved repeat by repeat."""
    scenario = sp.paper_scenario(n_links)
    controller = sp.Controller(scenario)
    q = np.array(scenario["initial"]["q"], dtype=float)
    q[:3] = [0.1, -0.1, 0.05]
    qd = np.zeros(n_links + 2)
    step = lambda: controller.step(0.0, q, qd)  # noqa: E731
    noop = lambda: controller._noop_step(0.0, q, qd)  # noqa: E731
    steps, noops = [], []
    for _ in range(repeats):
        steps += per_call(step, number, 1)
        noops += per_call(noop, number, 1)
    return statistics.median(steps), statistics.median(noops)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run: few calls")
    args = parser.parse_args()
    number, repeats = (2_000, 3) if args.quick else (200_000, 7)
    print("| N | `Controller.step` | no-op method | difference |")
    print("|---|---|---|---|")
    for n_links in (4, 10, 20):
        step, noop = measure(n_links, number, repeats)
        print(f"| {n_links} | {step * 1e6:.3f} µs | {noop * 1e6:.3f} µs | {(step - noop) * 1e6:.3f} µs |")


if __name__ == "__main__":
    main()
