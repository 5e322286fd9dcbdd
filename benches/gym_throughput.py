"""Environment steps per second of snakepf_rs.gym, against the pure-Rust closed loop and
Gymnasium's SyncVectorEnv, all measured in this process.

    python benches/gym_throughput.py            # the table of docs/performance.md (about a minute)
    python benches/gym_throughput.py --quick    # a smoke run (seconds)

Every figure is the median of `--repeats` timed runs. The pure-Rust reference is
`snakepf_rs.simulate` of the paper's scenario (its controller and plant, 1 ms RK4) over many
control periods, divided by their number: the cost of simulating one control period with no
Python in the loop. The environment's `none` mode runs exactly that computation (bit for bit),
one period per `step`; the `offset` mode (the learners' default) skips the head-angle law and is
cheaper. Targets (issue 14): one `step` costs at most 1.3x the reference plus 5 us; the vector
environment on 2 threads reaches at least 1.8x its 1-thread throughput.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import gymnasium
import numpy as np

import snakepf_rs as sp
from snakepf_rs.gym import PathFollowingEnv, PathFollowingVectorEnv


def median_time(run, repeats: int) -> float:
    """Median wall time of `run()`, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def rust_period(control_period: float, periods: int, repeats: int) -> float:
    """Seconds of pure-Rust closed loop per control period."""
    scenario = sp.paper_scenario()
    scenario["simulation"] = {"duration": periods * control_period, "output_interval": control_period}
    return median_time(lambda: sp.simulate(scenario), repeats) / periods


def single_step(mode: str, steps: int, repeats: int) -> float:
    """Seconds per PathFollowingEnv.step in `mode` (a constant action)."""
    env = PathFollowingEnv(action=mode, time_limit=1e9, corridor=100.0)
    env.reset(seed=0)
    action = np.full(env.action_space.shape, 0.1)

    def run() -> None:
        for _ in range(steps):
            env.step(action)

    return median_time(run, repeats) / steps


def vector_steps(make, num_envs: int, steps: int, repeats: int) -> float:
    """Environment steps per second of a vector environment built by `make()`."""
    env = make()
    env.reset(seed=0)
    actions = np.full((num_envs, 1), 0.1)

    def run() -> None:
        for _ in range(steps):
            env.step(actions)

    return num_envs * steps / median_time(run, repeats)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run: few steps, one repeat")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else args.repeats
    scale = 0.02 if args.quick else 1.0
    period = 0.05

    rust = rust_period(period, max(int(2000 * scale), 20), repeats)
    steps = max(int(4000 * scale), 20)
    none = single_step("none", steps, repeats)
    offset = single_step("offset", steps, repeats)
    print(f"control period {period * 1e3:.0f} ms, 1 ms RK4, paper scenario; medians of {repeats}")
    print(f"pure-Rust closed loop (simulate)  {rust * 1e6:8.1f} us per period")
    print(
        f"PathFollowingEnv.step, none       {none * 1e6:8.1f} us  = {none / rust:.3f}x the reference; "
        f"target <= 1.3x + 5 us = {(1.3 * rust + 5e-6) * 1e6:.1f} us"
    )
    print(f"PathFollowingEnv.step, offset     {offset * 1e6:8.1f} us  ({1 / offset:.0f} steps/s)")
    print()
    print("vector environments, offset mode:")
    print(f"{'environments':>12} {'vector 1 thread':>16} {'vector 2 threads':>17} {'2/1':>6} {'SyncVectorEnv':>14} {'vector 2 / sync':>16}")
    options = {"time_limit": 1e9}
    for num_envs in (8, 64):
        steps = max(int((4000 if num_envs == 8 else 600) * scale), 5)
        one = vector_steps(lambda: PathFollowingVectorEnv(num_envs, threads=1, **options), num_envs, steps, repeats)
        two = vector_steps(lambda: PathFollowingVectorEnv(num_envs, threads=2, **options), num_envs, steps, repeats)
        sync = vector_steps(
            lambda: gymnasium.vector.SyncVectorEnv([lambda: PathFollowingEnv(**options) for _ in range(num_envs)]),
            num_envs,
            max(steps // 2, 5),
            repeats,
        )
        print(f"{num_envs:>12} {one:>16.0f} {two:>17.0f} {two / one:>6.2f} {sync:>14.0f} {two / sync:>16.2f}")
    print("(environment steps per second; the target for 2/1 is >= 1.8)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
