"""The paper's law against the adaptive law (and the baselines) from a tenth to ten times the
controller's model of the ground, on dry grounds, and through a mid-run change.

    python examples/adaptive_friction.py [--duration 1000] [--figure docs/figures/robustness.png]

Runs :func:`snakepf_rs.robustness.run_study` (4 laws x 15 grounds of the paper's scenario,
1,000 s each), prints the outcome table that the README and docs/model.md §13 quote, and the
summary lines the issue's targets ask for: whether any adaptive run diverged, whether every
viscous run reached the path, and the largest final estimate error on a viscous ground.
"""

from __future__ import annotations

import argparse
from typing import List, Optional

from snakepf_rs import robustness


def main(argv: Optional[List[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=None, help="robot time per run, s (default 1000)")
    parser.add_argument("--threads", type=int, default=None, help="threads (default one per core)")
    parser.add_argument("--figure", default=None, help="also write the region figure here")
    args = parser.parse_args(argv)
    rows, _ = robustness.run_study(duration=args.duration, threads=args.threads)
    print(robustness.markdown_table(rows))
    adaptive = [r for r in rows if r["law"] == "sliding mode, adaptive"]
    viscous = [r for r in adaptive if r["ground"].startswith("viscous")]
    print(f"adaptive runs that diverged: {sum(r['outcome'] == 'diverged' for r in adaptive)} of {len(adaptive)}")
    print(f"viscous adaptive runs that reached the path: {sum(r['outcome'] == 'reaches the path' for r in viscous)} of {len(viscous)}")
    errors = [r["estimate_error"] for r in viscous if r["estimate_error"] is not None]
    if errors:
        print(f"largest final estimate error on a viscous ground: {100 * max(errors):.2f} %")
    if args.figure:
        print(f"wrote {robustness.region_figure(rows, args.figure)}")


if __name__ == "__main__":
    main()
