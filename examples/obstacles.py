"""Robots among obstacles: obstacle-aided locomotion between pegs, and a channel.

    python examples/obstacles.py [--duration 60] [--figure pegs.png]

**Pegs** (the `pegs` preset, `preset_scenario("pegs")`, docs/model.md §12): eight of the
paper's links on an isotropic viscous floor (`ct = cn = 3` N s/m), the gait alone (`pd` joint
control, no heading feedback), between two staggered rows of pegs 0.18 m either side of the
x-axis. On such a floor no gait can move the centre of mass (the floor's force is `-c` times the
sum of the link velocities); the pegs give the body something to push against. The first table
gives the distance the centre of mass travels along x in `--duration` seconds with the pegs
0.25 m apart (the preset), 0.4 m apart and without pegs, with the deepest penetration and the
largest contact force on a link. The second gives the preset's distance at RK4 steps of 1, 0.5
and 0.25 ms, on its floor and on one of a third of its friction (`c = 1`), where the contact
sequence is sensitive to the step. `--figure` draws the pegs, the trajectories of the centre of
mass and the body at the start and at the end.

**Channel** (the `channel` preset): the paper's robot and controller following the x-axis
between two walls 0.07 m either side; the third table gives its progress with and without the
walls, the samples in contact, the largest contact force, the deepest penetration and the RMS
cross-track error after reaching the path.
"""

from __future__ import annotations

import argparse
import copy

import snakepf_rs as sp


def with_spacing(preset: dict, spacing: float) -> dict:
    """The `pegs` preset with its rows of pegs `spacing` m apart: the preset's own layout (its
    first peg where it is, each row's pegs one spacing apart, the rows staggered by half of
    one) stretched along x."""
    out = copy.deepcopy(preset)
    pegs = out["world"]["obstacles"]
    start = pegs[0]["circle"]["center"][0]
    own = pegs[2]["circle"]["center"][0] - start  # pegs alternate rows: 0 and 2 share one
    for peg in pegs:
        centre = peg["circle"]["center"]
        centre[0] = start + (centre[0] - start) * spacing / own
    return out


def with_floor(scenario: dict, c: float, step: float) -> dict:
    """`scenario` on an isotropic viscous floor `ct = cn = c`, integrated with RK4 at `step` s."""
    out = copy.deepcopy(scenario)
    out["robot"]["ct"] = out["robot"]["cn"] = c
    out["simulation"]["integrator"] = {"rk4": {"step": step}}
    return out


def without_obstacles(scenario: dict) -> dict:
    out = copy.deepcopy(scenario)
    out["world"]["obstacles"] = []
    return out


def distance(result: sp.SimulationResult, digits: int) -> str:
    """How far the centre of mass moved along x, m, to `digits` decimals (no "-0.000")."""
    return f"{round(float(result.q[-1, -2] - result.q[0, -2]), digits) + 0.0:.{digits}f} m"


def millimetres(value) -> str:
    return "-" if value is None else f"{1000 * value:.2f} mm"


def newtons(value) -> str:
    return "-" if value is None else f"{value:.1f} N"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="seconds per run (default 60)")
    parser.add_argument("--figure", help="write the pegs, the trajectories and the body to this image")
    args = parser.parse_args()
    pegs = sp.preset_scenario("pegs")
    channel = sp.preset_scenario("channel")
    for scenario in (pegs, channel):
        scenario["simulation"]["duration"] = args.duration
    runs = {
        "pegs 0.25 m apart (preset)": pegs,
        "pegs 0.40 m apart": with_spacing(pegs, 0.4),
        "no pegs": without_obstacles(pegs),
        "channel": channel,
        "channel without walls": without_obstacles(channel),
    }
    steps = (1e-3, 5e-4, 2.5e-4)
    floors = {"c = 3 (preset)": 3.0, "c = 1": 1.0}
    for floor, c in floors.items():
        for step in steps:
            runs[(floor, step)] = with_floor(pegs, c, step)
    results = dict(zip(runs, sp.simulate_batch(list(runs.values()))))

    print(f"{'world':<28}{'distance in %g s' % args.duration:>18}{'deepest':>12}{'peak force':>13}")
    for name in ("pegs 0.25 m apart (preset)", "pegs 0.40 m apart", "no pegs"):
        summary = results[name].summary()
        print(
            f"{name:<28}{distance(results[name], 3):>18}"
            f"{millimetres(summary['max_penetration']):>12}{newtons(summary['peak_contact_force']):>13}"
        )
    print()
    print(f"{'the preset among its pegs':<28}" + "".join(f"{'RK4 %g ms' % (1000 * h):>13}" for h in steps))
    for floor in floors:
        print(f"{floor:<28}" + "".join(f"{distance(results[(floor, h)], 4):>13}" for h in steps))
    print()
    print(f"{'channel':<24}{'distance':>10}{'in contact':>16}{'peak force':>12}{'deepest':>11}{'RMS cross-track':>17}")
    for name in ("channel", "channel without walls"):
        summary = results[name].summary()
        touching = summary["samples_in_contact"]
        contact = "-" if touching is None else f"{touching} of {summary['samples']}"
        rms = summary["rms_cross_track_after_entry"]
        print(
            f"{name:<24}{distance(results[name], 2):>10}{contact:>16}{newtons(summary['peak_contact_force']):>12}"
            f"{millimetres(summary['max_penetration']):>11}{1000 * rms:>14.1f} mm"
        )

    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from snakepf_rs.plotting import body_segments, draw_obstacles

        fig, ax = plt.subplots(figsize=(9, 3))
        draw_obstacles(pegs, ax)
        for name in ("pegs 0.25 m apart (preset)", "no pegs"):
            result = results[name]
            ax.plot(result.q[:, -2], result.q[:, -1], label=f"centre of mass, {name}")
        ax.set(xlim=(-1.0, 1.6), ylim=(-0.3, 0.3), aspect="equal", xlabel="x (m)", ylabel="y (m)")
        fig.tight_layout()
        # The body as wide as it is for the contact (2 × link_radius), in points.
        width = 2.0 * pegs["world"]["contact"]["link_radius"]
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
