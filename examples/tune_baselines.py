"""How the baseline controllers' default gains were chosen (``controller.law``).

Both baselines are tuned on the nominal ground, the controller's own model (viscous
ĉ_t, ĉ_n = 1, 10), with the paper's scenario otherwise, under one rule: **no larger torques
than the paper's sliding-mode controller** there (peak torque over every control evaluation at
most the sliding mode's), and among the gains that respect it, the ones that reach the path
(within 5 cm) first (times within one gait period of the best are ties), ties broken by the RMS
joint error over the last quarter of the run, then by the larger gains. (On the nominal ground the linear law's model is exact, so every gain
tracks perfectly and reaches the path at the same time: the peak-torque budget alone picks its
gains, the most aggressive that ask no more of the actuators than the sliding mode.)

    python examples/tune_baselines.py [--duration 1000]

prints both grids and the chosen gains (the defaults of ``ControlLaw::linear()`` and
``ControlLaw::pd()``).
"""

from __future__ import annotations

import argparse
import itertools
import math

import snakepf_rs as sp
from snakepf_rs import compare


def nominal(duration: float) -> dict:
    scenario = sp.paper_scenario()
    scenario["robot"]["ct"], scenario["robot"]["cn"] = 1.0, 10.0
    scenario["simulation"]["duration"] = duration
    scenario["simulation"]["output_interval"] = 0.02
    return scenario


def grid(duration: float, law: str, gains: dict) -> list:
    names = list(gains)
    combos = list(itertools.product(*gains.values()))
    scenarios = []
    for combo in combos:
        scenario = nominal(duration)
        scenario["controller"]["law"] = {law: dict(zip(names, combo))}
        scenarios.append(scenario)
    results = sp.simulate_batch(scenarios, errors="return")
    rows = []
    for combo, result in zip(combos, results):
        if isinstance(result, sp.SimulationError):
            rows.append((dict(zip(names, combo)), None))
        else:
            m = compare.metrics(result)
            m["peak_torque"] = result.summary()["peak_torque"]
            rows.append((dict(zip(names, combo)), m))
    return rows


def choose(rows: list, budget: float, gait_period: float) -> dict:
    feasible = [r for r in rows if r[1] is not None and r[1]["peak_torque"] <= budget]

    def reached(row):
        time = row[1]["path_reached"]
        return float("inf") if time is None else time

    # Reaching times within one gait period of the best are ties.
    best = min(reached(r) for r in feasible)
    candidates = [r for r in feasible if reached(r) <= best + gait_period]
    return min(candidates, key=lambda r: (round(r[1]["rms_joint_error"], 4), [-g for g in r[0].values()]))


def show(rows: list, budget: float) -> None:
    for gains, m in rows:
        if m is None:
            print(f"  {gains}: diverged")
            continue
        flag = "" if m["peak_torque"] <= budget else "  (over budget)"
        reached = "never" if m["path_reached"] is None else f"{m['path_reached']:.0f} s"
        print(
            f"  {gains}: reaches path {reached}, RMS joint error {m['rms_joint_error']:.3g} rad, "
            f"peak torque {m['peak_torque']:.3g} N m{flag}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=1000.0)
    args = parser.parse_args()
    paper = sp.simulate(nominal(args.duration))
    budget = paper.summary()["peak_torque"]
    print(f"sliding mode on the nominal ground: peak torque {budget:.4g} N m (the budget)")
    linear = grid(
        args.duration,
        "linear",
        {"joint_gain": [5, 10, 20, 50, 100, 200], "head_gain": [1, 2, 5, 10, 20, 50]},
    )
    print("linear (PFL) law:")
    show(linear, budget)
    period = 2 * math.pi / paper.scenario["controller"]["gait"]["frequency"]
    print("chosen:", choose(linear, budget, period)[0])
    pd = grid(
        args.duration,
        "pd",
        {"kp": [0.5, 1.0, 2.0, 5.0, 10.0], "kd": [0.0, 0.01, 0.05], "heading_gain": [0.05, 0.1, 0.2]},
    )
    print("PD law:")
    show(pd, budget)
    print("chosen:", choose(pd, budget, period)[0])


if __name__ == "__main__":
    main()
