"""The paper's controller on Kelasidi's underwater snake robot: does the crawling law swim?

Kelasidi et al. (IEEE Robotics & Automation Magazine 23(1), 2016) give the robot (10 links of
0.14 m, 0.6597 kg, neutrally buoyant; elliptic cross-section with semi-axes 3 cm and 5 cm) and
the water's coefficients (``snakepf_rs.fluid_coefficients``). The paper's controller, gait and
gains are kept, and so is its belief in a viscous ground (``nominal_friction``): it does not know
the water. The robot starts at rest 5 m to the right of the x-axis, in still water or in a
cross current.

    python examples/swimming.py [--duration 120]

Prints, for each current, the cross-track error at the end, the mean speed along the path and
the peak torque.
"""

from __future__ import annotations

import argparse

import snakepf_rs as sp

ROBOT = {"n_links": 10, "link_mass": 0.6597, "half_length": 0.07, "link_inertia": 0.0016}
CURRENTS = [(0.0, 0.0), (0.0, 0.02), (0.0, -0.02)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=120.0, help="robot time per run, s")
    args = parser.parse_args()
    scenarios = []
    for current in CURRENTS:
        scenario = sp.paper_scenario(ROBOT["n_links"])
        fluid = sp.fluid_coefficients(ROBOT["half_length"], (0.03, 0.05))
        fluid["current"] = list(current)
        scenario["robot"] = {**ROBOT, "fluid": fluid}
        scenario["simulation"]["duration"] = args.duration
        scenarios.append(scenario)
    print(f"| current (m/s) | cross-track at {args.duration:g} s (m) | mean speed along the path (cm/s) | peak torque (N m) |")
    print("|---|---|---|---|")
    for current, result in zip(CURRENTS, sp.simulate_batch(scenarios)):
        summary = result.summary()
        print(
            f"| {current} | {summary['final_cross_track']:+.3f} | {100 * summary['mean_along_track_speed']:.2f} "
            f"| {summary['peak_torque']:.2f} |"
        )


if __name__ == "__main__":
    main()
