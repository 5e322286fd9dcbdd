"""How the baseline controllers' default gains were chosen (``controller.law``).

Both baselines are tuned on the nominal ground, the controller's own model (viscous
ĉ_t, ĉ_n = 1, 10), with the paper's scenario otherwise, under one rule
(``snakepf_rs.compare.tune_baselines``, which ``python -m snakepf_rs compare --tune`` applies
to any scenario): **no larger torques than the paper's sliding-mode controller** there (peak
torque over every control evaluation at most the sliding mode's), and among the gains that
respect it, the ones that reach the path (within 5 cm) first (times within one gait period of
the best are ties), ties broken by the RMS joint error over the last quarter of the run, then by
the larger gains. (On the nominal ground the linear law's model is exact, so every gain tracks
perfectly and reaches the path at the same time: the peak-torque budget alone picks its gains,
the most aggressive that ask no more of the actuators than the sliding mode.)

    python examples/tune_baselines.py [--duration 1000]

prints both grids and the chosen gains (the defaults of ``ControlLaw::linear()`` and
``ControlLaw::pd()``).
"""

from __future__ import annotations

import argparse

import snakepf_rs as sp
from snakepf_rs import compare


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=1000.0)
    args = parser.parse_args()
    tuning = compare.tune_baselines(sp.paper_scenario(), args.duration)
    print(f"sliding mode on the nominal ground: peak torque {tuning.budget:.4g} N m (the budget)")
    for law_name, law in tuning.laws.items():
        if not isinstance(law, dict):
            continue
        (key,) = law
        print(f"{law_name} law:")
        for gains, row in tuning.grids[key]:
            if row is None:
                print(f"  {gains}: diverged")
                continue
            reached = "never" if row["path_reached"] is None else f"{row['path_reached']:.0f} s"
            flag = "" if row["peak_torque"] <= tuning.budget else "  (over budget)"
            print(
                f"  {gains}: reaches path {reached}, RMS joint error {row['rms_joint_error']:.3g} rad, "
                f"peak torque {row['peak_torque']:.3g} N m{flag}"
            )
        print("chosen:", law[key])


if __name__ == "__main__":
    main()
