"""The controller benchmark on your own grounds: the three control laws across a sweep of the
true viscous friction, from a third of the controller's model to four times it.

    python examples/compare_controllers.py [--duration 300] [--out out/compare_sweep]

``python -m snakepf_rs compare`` runs the standard table (other kinds of ground, a mid-run
change); this example shows the same machinery with a ground list of one's own: any
``{name: (robot.ground, robot.ground_changes)}`` and any ``{name: controller.law}``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from snakepf_rs import compare

SCALES = (0.3, 0.4, 0.5, 1.0, 2.0, 3.0, 4.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--out", default="out/compare_sweep")
    args = parser.parse_args()
    grounds = {
        f"viscous x{scale:g}": ({"viscous": {"ct": 1.0 * scale, "cn": 10.0 * scale}}, []) for scale in SCALES
    }
    rows, results = compare.run_benchmark(duration=args.duration, grounds=grounds)
    table = compare.markdown_table(rows)
    print(table)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    compare.write_csv(rows, out / "compare.csv")
    (out / "compare.md").write_text(table, encoding="utf-8")
    try:
        compare.plot(results, out / "compare.png")
    except ImportError:
        pass
    print(f"wrote {out}/compare.csv, compare.md, compare.png")


if __name__ == "__main__":
    main()
