"""Obstacle-aided locomotion: a snake robot on an isotropic floor moves only among pegs.

    python examples/pegs.py [--duration 60] [--figure pegs.png]

The `pegs` preset (`preset_scenario("pegs")`, docs/model.md §12): eight of the paper's links on
an isotropic viscous floor (`ct = cn = 3` N s/m), the gait alone (`pd` joint control, no
heading feedback), between two staggered rows of pegs 0.18 m either side of the x-axis. On
such a floor no gait can move the centre of mass (the floor's force is `-c` times the sum of
the link velocities); the pegs give the body something to push against. The table gives the
distance the centre of mass travels along x in `--duration` seconds with the pegs 0.25 m apart
(the preset), 0.4 m apart, and without pegs, with the deepest penetration and the largest
contact force on a link; `--figure` draws the pegs and the trajectories of the centre of mass.
"""

from __future__ import annotations

import argparse
import copy

import numpy as np

import snakepf_rs as sp


def with_spacing(scenario: dict, spacing: float) -> dict:
    """The preset with its two rows of pegs `spacing` m apart (staggered by half of it, radius
    0.04 m, 0.18 m either side of the x-axis, from 10 m behind the start to 30 m ahead), the
    preset's own layout at another spacing."""
    out = copy.deepcopy(scenario)
    count = int(np.ceil(40.0 / spacing))
    pegs = []
    for k in range(count):
        x = -10.0 + k * spacing
        pegs.append({"circle": {"center": [x, -0.18], "radius": 0.04}})
        pegs.append({"circle": {"center": [x + 0.5 * spacing, 0.18], "radius": 0.04}})
    out["world"]["obstacles"] = pegs
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="seconds per run (default 60)")
    parser.add_argument("--figure", help="write the trajectories and the pegs to this image")
    args = parser.parse_args()
    preset = sp.preset_scenario("pegs")
    preset["simulation"]["duration"] = args.duration
    runs = {
        "pegs 0.25 m apart (preset)": preset,
        "pegs 0.40 m apart": with_spacing(preset, 0.4),
        "no pegs": copy.deepcopy(preset),
    }
    runs["no pegs"]["world"]["obstacles"] = []
    results = dict(zip(runs, sp.simulate_batch(list(runs.values()))))
    print(f"{'world':<28}{'distance in %g s' % args.duration:>18}{'deepest':>12}{'peak force':>13}")
    for name, result in results.items():
        summary = result.summary()
        distance = round(float(result.q[-1, -2] - result.q[0, -2]), 3) + 0.0  # no "-0.000"
        depth = summary["max_penetration"]
        force = summary["peak_contact_force"]
        depth_text = "-" if depth is None else f"{1000 * depth:.2f} mm"
        force_text = "-" if force is None else f"{force:.1f} N"
        print(f"{name:<28}{distance:>16.3f} m{depth_text:>12}{force_text:>13}")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from snakepf_rs.plotting import body_segments, draw_obstacles

        fig, ax = plt.subplots(figsize=(9, 3))
        draw_obstacles(preset, ax)
        for name, result in results.items():
            if "0.40" not in name:
                ax.plot(result.q[:, -2], result.q[:, -1], label=f"centre of mass, {name}")
        ax.set(xlim=(-1.0, 1.6), ylim=(-0.3, 0.3), aspect="equal", xlabel="x (m)", ylabel="y (m)")
        fig.tight_layout()
        # The body as wide as it is for the contact (2 × link_radius), in points.
        width = 2.0 * preset["world"]["contact"]["link_radius"]
        (x0, _), (x1, _) = ax.transData.transform([(0.0, 0.0), (width, 0.0)])
        points = (x1 - x0) * 72.0 / fig.dpi
        among = results["pegs 0.25 m apart (preset)"]
        for index, shade in ((0, "0.75"), (len(among.t) - 1, "0.25")):
            for number, (a, b) in enumerate(body_segments(among, index)):
                label = f"body at {among.t[index]:.0f} s" if number == 0 else None
                ax.plot([a[0], b[0]], [a[1], b[1]], color=shade, lw=points, solid_capstyle="round", label=label, alpha=0.8)
        ax.legend(loc="upper left", fontsize=7, ncol=2, bbox_to_anchor=(0.0, 1.35))
        fig.savefig(args.figure, dpi=120, bbox_inches="tight")
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
