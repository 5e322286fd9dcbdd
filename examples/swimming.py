"""Swimming onto a path across a current: plain and integral line-of-sight guidance in water.

The ``swimming`` preset is Kelasidi et al.'s underwater snake robot (IEEE Robotics & Automation
Magazine 23(1), 2016: ten links of 0.14 m and 0.6597 kg, elliptic cross-section 3 cm x 5 cm) in
water, with the paper's sliding-mode controller using the water as its model
(``controller.nominal_fluid``), the eel-like gait and integral LOS guidance; it starts at rest
2 m to the right of the x-axis. This example sweeps the cross current from 0 to 0.1 m/s in both
directions (+y and -y) with plain LOS (``integral_gain = 0``) and with the preset's integral LOS,
and reports, over the last third of each run (after convergence), the mean cross-track offset
and the swimming speed along the path. Plain LOS settles where the robot's heading into the
current balances it: ``e = Δ V / sqrt(U² - V²)``, with ``U`` the speed through the water (the
still-water speed) and ``Δ`` the look-ahead distance; the table gives that prediction beside
the measured offset. Integral LOS removes the offset.

    python examples/swimming.py [--duration 150] [--figure docs/figures/swimming.png]
    python examples/swimming.py --gaits    # how the preset's gait was chosen
    python examples/swimming.py --gains    # how its integral gain was chosen
    python examples/swimming.py --variants # the preset with sign switching, without the water model, other laws

``--figure`` also draws the swimming run beside the paper's crawling one. ``--gaits`` swims
every gait of a grid (amplitude, frequency, phase shift, both envelopes) for 60 s from rest on
the path in still water and prints its speed and peak torque; ``--gains`` runs the preset with
integral gains 0.05 to 0.4 m/s and prints when each settles within the path band;
``--variants`` runs the preset as it is and changed one way at a time.
"""

from __future__ import annotations

import argparse
import itertools
import math
from typing import Any, Dict, List, Tuple

import numpy as np

import snakepf_rs as sp

MAGNITUDES = [0.025, 0.05, 0.075, 0.1]
CURRENTS = [0.0] + [sign * m for m in MAGNITUDES for sign in (1.0, -1.0)]


def case(current_y: float, integral: bool, duration: float) -> Dict[str, Any]:
    """The swimming preset with the cross current ``(0, current_y)`` m/s, plain or integral LOS."""
    scenario = sp.preset_scenario("swimming")  # a fresh document each call
    scenario["robot"]["fluid"]["current"] = [0.0, current_y]
    if not integral:
        scenario["controller"]["guidance"]["integral_gain"] = 0.0
    scenario["simulation"]["duration"] = duration
    return scenario


def settled(result: sp.SimulationResult) -> Tuple[float, float]:
    """Mean cross-track offset (m) and speed along the path (m/s) over the run's last third."""
    t = result.t
    window = t >= t[-1] * 2.0 / 3.0
    along = result.along_track[window]
    speed = (along[-1] - along[0]) / (t[window][-1] - t[window][0])
    return float(result.cross_track[window].mean()), float(speed)


def gaits() -> None:
    """Speed and peak torque of a grid of gaits, 60 s from rest on the path in still water."""
    grid = list(itertools.product(["lateral", "eel"], [20, 30, 45], [80, 150, 240], [40, 60, 120]))
    scenarios = []
    for envelope, amplitude, frequency, shift in grid:
        scenario = case(0.0, True, 60.0)
        scenario["initial"]["q"] = [0.0] * len(scenario["initial"]["q"])
        scenario["controller"]["gait"] = {
            "amplitude": math.radians(amplitude),
            "frequency": math.radians(frequency),
            "phase_shift": math.radians(shift),
            "envelope": envelope,
        }
        scenarios.append(scenario)
    print("| envelope | amplitude (°) | frequency (°/s) | phase shift (°) | speed (m/s) | peak torque (N m) |")
    print("|---|---|---|---|---|---|")
    for (envelope, amplitude, frequency, shift), result in zip(grid, sp.simulate_batch(scenarios)):
        summary = result.summary()
        print(
            f"| {envelope} | {amplitude} | {frequency} | {shift} | {summary['mean_along_track_speed']:.3f} "
            f"| {summary['peak_torque']:.2f} |"
        )


def gains() -> None:
    """When the preset settles within the path band, for several integral gains."""
    sigmas = [0.05, 0.1, 0.2, 0.4]
    scenarios = []
    for sigma in sigmas:
        scenario = case(0.05, True, 300.0)
        scenario["controller"]["guidance"]["integral_gain"] = sigma
        scenarios.append(scenario)
    print("| integral gain (m/s) | settles within the path band after (s) | mean offset, last 100 s (m) |")
    print("|---|---|---|")
    for sigma, result in zip(sigmas, sp.simulate_batch(scenarios)):
        summary = result.summary()
        late = result.cross_track[result.t >= result.t[-1] - 100.0]
        print(f"| {sigma} | {summary['path_settling_time']} | {late.mean():+.4f} |")


def variants() -> None:
    """The preset, and the preset changed one way at a time: torques and the path."""

    def changed(change: Any) -> Dict[str, Any]:
        scenario = case(0.05, True, 150.0)
        change(scenario["controller"])
        return scenario

    cases = {
        "the preset": lambda c: None,
        "sign switching (the paper's)": lambda c: c.update(switching="sign"),
        "model: the viscous ground nominal_friction": lambda c: c.pop("nominal_fluid"),
        "linear law": lambda c: c.update(law="linear"),
        "pd law (default gains)": lambda c: c.update(law="pd"),
    }
    print(
        "| controller | settles on the path after (s) | mean speed (m/s) | RMS joint error, last 100 s (rad) "
        "| RMS torque, last 100 s (N m) | peak sampled torque, last 100 s (N m) |"
    )
    print("|---|---|---|---|---|---|")
    for name, result in zip(cases, sp.simulate_batch([changed(c) for c in cases.values()])):
        summary = result.summary()
        window = result.t >= result.t[-1] - 100.0
        late, errors = result.torques[window], result.joint_errors[window]
        settles = summary["path_settling_time"]
        print(
            f"| {name} | {'never' if settles is None else f'{settles:.1f}'} | {summary['mean_along_track_speed']:.3f} "
            f"| {np.sqrt((errors**2).mean()):.4f} | {np.sqrt((late**2).mean()):.2f} | {np.abs(late).max():.2f} |"
        )


def figure(swimming: sp.SimulationResult, path: str) -> None:
    """The paper's crawling run and the swimming run side by side: path, centre of mass, body."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakepf_rs import plotting

    crawling = sp.simulate(sp.paper_scenario())
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.4), gridspec_kw={"height_ratios": [1.5, 1.0]})
    for ax, result, title in (
        (axes[0], crawling, "crawling: the paper's robot on its ground, 1000 s"),
        (axes[1], swimming, "swimming: Kelasidi's robot across a 0.05 m/s current, 150 s"),
    ):
        x, y = result.q[:, -2], result.q[:, -1]
        ax.axhline(0.0, color="0.6", lw=1, ls="--", label="path (x-axis)")
        ax.plot(x, y, color="tab:blue", lw=1, label="centre of mass")
        for index in np.linspace(0, len(result.t) - 1, 7).astype(int):
            segments = plotting.body_segments(result, int(index))
            for (x0, y0), (x1, y1) in segments:
                ax.plot([x0, x1], [y0, y1], color="k", lw=2, solid_capstyle="round")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(x.min() - 1.0, x.max() + 1.0)
        ax.set_ylim(min(y.min(), -1.0) - 1.5, max(y.max(), 1.0) + 0.5)
    current = swimming.scenario["robot"]["fluid"]["current"]
    x0, x1 = axes[1].get_xlim()
    y0 = axes[1].get_ylim()[0] + 0.3
    arrows = np.linspace(x0, x1, 8)[1:-1]
    axes[1].quiver(arrows, np.full_like(arrows, y0), current[0], current[1], color="tab:cyan", angles="xy",
                   scale_units="xy", scale=current[1] / 0.8, width=0.004, label=f"current ({current[1]:g} m/s)")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[1].legend(loc="lower right", fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=150.0, help="robot time per run, s (default: the preset's)")
    parser.add_argument("--figure", help="also write the crawling-and-swimming figure here (PNG)")
    parser.add_argument("--gaits", action="store_true", help="print the gait sweep instead")
    parser.add_argument("--gains", action="store_true", help="print the integral-gain sweep instead")
    parser.add_argument("--variants", action="store_true", help="print the controller variants instead")
    args = parser.parse_args()
    if args.variants:
        variants()
        return
    if args.gaits:
        gaits()
        return
    if args.gains:
        gains()
        return
    cases: List[Tuple[float, bool]] = [(v, integral) for v in CURRENTS for integral in (False, True)]
    # One sweep: every current, plain LOS (no integral gain) then the preset's integral LOS.
    base = case(0.0, True, args.duration)
    gain = base["controller"]["guidance"]["integral_gain"]
    study = sp.sweep(
        base, {"robot.fluid.current[1]": CURRENTS, "controller.guidance.integral_gain": [0.0, gain]}, progress=False
    )
    results = [study.result(i) for i in range(len(study))]
    look_ahead = sp.preset_scenario("swimming")["controller"]["guidance"]["look_ahead"]
    still = {integral: settled(r)[1] for (v, integral), r in zip(cases, results) if v == 0.0}
    print(f"swimming speed in still water: {still[True]:.3f} m/s (plain LOS {still[False]:.3f} m/s)")
    print(f"predicted offset: plain LOS Δ V / sqrt(U² - V²) with Δ = {look_ahead:g} m, U = {still[False]:.3f} m/s; integral LOS 0")
    print()
    print("| current V_y (m/s) | guidance | mean cross-track offset (m) | predicted (m) | speed along the path (m/s) |")
    print("|---|---|---|---|---|")
    speed_in_water = still[False]
    for (v, integral), result in zip(cases, results):
        offset, speed = settled(result)
        law = "integral LOS" if integral else "plain LOS"
        predicted = "0" if integral else f"{look_ahead * v / math.sqrt(speed_in_water**2 - v**2):+.3f}"
        print(f"| {v:+.3f} | {law} | {offset:+.3f} | {predicted} | {speed:.3f} |")
    if args.figure:
        swimming = results[cases.index((0.05, True))]
        figure(swimming, args.figure)
        print(f"\nwrote {args.figure}")


if __name__ == "__main__":
    main()
