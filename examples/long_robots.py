"""What sets the joint torque of a longer robot, and what the scaled presets change.

    python examples/long_robots.py [--duration 600] [--links 4,10,20]

For each number of links, the paper's preset as it is (`preset_scenario("paper", n_links=N)`,
`sign` switching), its scaled preset (`scaled=True`: `saturation`, boundary layer 0.05), and
two gaits slowed in proportion to the length (amplitude `α 4/N`, frequency `ω 4/N`), all with
the paper's gains, in one `simulate_batch`. The table gives the peak joint torque over every
control evaluation against the robot's holding torque `N² m g l / 4` (the torque that holds
half the robot out against gravity, the summary's `holding_torque`), the RMS torque after the
first 100 s, the mean speed along the path and when the robot first comes within 5 cm of it.

The finding: the torque of a long robot is not the gait's. Slowing the gait by `4/N` leaves the
peak where it was and the robot 3 to 17 times slower; the boundary layer divides the peak by
5.7 at `N = 20` with the same speed and path, because `sign` switching chatters through the
joint-space mass matrix, whose entries grow about as `N³` (docs/guide.md, "Robots of another
length").
"""

from __future__ import annotations

import argparse

import numpy as np

import snakepf_rs as sp


def variants(n_links: int):
    """`(name, scenario)` for each variant at `n_links` links."""
    preset = sp.preset_scenario("paper", n_links=n_links)
    gait = preset["controller"]["gait"]
    yield "preset (sign)", preset
    yield "scaled preset (saturation)", sp.preset_scenario("paper", n_links=n_links, scaled=True)
    for name, key in (("amplitude x 4/N", "amplitude"), ("frequency x 4/N", "frequency")):
        slowed = sp.preset_scenario("paper", n_links=n_links)
        slowed["controller"]["gait"][key] = gait[key] * 4 / n_links
        yield name, slowed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=600.0, help="robot time per run, s (default 600)")
    parser.add_argument("--links", default="4,10,20", help="comma-separated numbers of links (default 4,10,20)")
    args = parser.parse_args()

    cases = []
    for n_links in (int(n) for n in args.links.split(",")):
        for name, scenario in variants(n_links):
            scenario["simulation"]["duration"] = args.duration
            cases.append((n_links, name, scenario))
    results = sp.simulate_batch([scenario for _, _, scenario in cases], errors="return")

    print("| N | controller | peak torque (N m) | holding torque (N m) | peak / holding | RMS torque after 100 s (N m) | mean speed (cm/s) | within 5 cm at (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for (n_links, name, _), result in zip(cases, results):
        if isinstance(result, sp.SimulationError):
            print(f"| {n_links} | {name} | {result} | | | | | |")
            continue
        summary = result.summary()
        later = result.t > 100.0
        rms = float(np.sqrt(np.mean(result.torques[later] ** 2))) if later.any() else float("nan")
        entry = summary["path_entry_time"]
        print(
            f"| {n_links} | {name} | {summary['peak_torque']:.3g} | {summary['holding_torque']:.3g} | "
            f"{summary['peak_torque'] / summary['holding_torque']:.2f} | {rms:.3g} | "
            f"{100 * summary['mean_along_track_speed']:.2f} | {'never' if entry is None else f'{entry:.0f}'} |"
        )


if __name__ == "__main__":
    main()
