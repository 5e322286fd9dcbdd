"""``python -m snakepf_rs``: run scenarios and print presets.

    python -m snakepf_rs run [SCENARIO|PRESET] --out DIR [--duration S] [--no-figures] [--gif] [--no-progress]
    python -m snakepf_rs scenario paper|circle|circuit|swimming [--n-links N [--scaled]] [--format toml|json]
    python -m snakepf_rs scenario schema
    python -m snakepf_rs sweep [SCENARIO|PRESET] --over PATH=v1,v2,... [--over ...] [--zip | --samples N --seed S] [--store DIR] [--workers K | --dask ADDRESS | --ray ADDRESS]
    python -m snakepf_rs compare [SCENARIO|PRESET] --out DIR [--duration S] [--threads K] [--grounds own,coulomb,...] [--tune] [--store DIR] [--no-figures]

PRESET is one of paper (the default), circle, circuit, swimming; SCENARIO a .toml or .json file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

from snakepf_rs import (
    SimulationError,
    SimulationInterrupted,
    SnakeError,
    PRESETS,
    load_scenario,
    preset_scenario,
    scenario_schema,
    scenario_to_toml,
    simulate,
)
from snakepf_rs._api import ProgressBar, SimulationResult


def _write_outputs(result: SimulationResult, out: Path, figures: bool, gif: bool) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "summary.json", out / "timeseries.npz", out / "timeseries.csv", out / "scenario.toml"]
    written[0].write_text(json.dumps(result.summary(), indent=2), encoding="utf-8")
    result.to_npz(written[1])
    result.to_csv(written[2])
    written[3].write_text(scenario_to_toml(result.scenario), encoding="utf-8")
    if figures:
        try:
            from snakepf_rs import plotting
        except ImportError as error:  # pragma: no cover - depends on the environment
            print(f"warning: no figures ({error})", file=sys.stderr)
        else:
            written += plotting.paper_figures(result, out)
            if gif:
                written.append(plotting.animate(result, out / "snake.gif"))
    return written


#: Runs that take longer than this (wall time, s) show a progress bar.
PROGRESS_AFTER = 3.0


def _run(args: argparse.Namespace) -> int:
    scenario, name = _load(args.scenario)
    if args.duration is not None:
        scenario["simulation"]["duration"] = args.duration
    robot = scenario["robot"]
    print(f"snakepf_rs: {name} (N = {robot['n_links']}, {scenario['simulation']['duration']:g} s)")
    started = time.perf_counter()
    status = 0
    bar = None if args.no_progress else ProgressBar(delay=PROGRESS_AFTER, terminal_only=True)
    try:
        result = simulate(scenario, progress=bar)
    except SimulationError as error:
        print(f"error: {error}", file=sys.stderr)
        result, status = error.result, 1
    except SimulationInterrupted as error:
        print(f"interrupted at t = {error.time:g} s: writing the samples recorded until then", file=sys.stderr)
        result, status = error.result, 130
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - started
    print(result.summary_table)
    print(f"simulated {result.t[-1] if len(result.t) else 0:.0f} s of robot time in {elapsed:.2f} s")
    written = _write_outputs(result, Path(args.out), figures=not args.no_figures, gif=args.gif)
    print(f"wrote {len(written)} files to {args.out}: " + ", ".join(p.name for p in written))
    if args.html is not None:
        from snakepf_rs.viewer import to_html

        print(f"wrote the viewer to {to_html(result, args.html, labels=[name])} (open it in a browser)")
    return status


def _scenario(args: argparse.Namespace) -> int:
    if args.name == "schema":
        print(json.dumps(scenario_schema(), indent=2))
        return 0
    scenario = preset_scenario(args.name, args.n_links, scaled=args.scaled)
    print(scenario_to_toml(scenario) if args.format == "toml" else json.dumps(scenario, indent=2))
    return 0


def _load(given: Optional[str]) -> Tuple[Dict[str, Any], str]:
    """A scenario from a preset name or a file, and how to name it."""
    given = "paper" if given is None else given
    if given in PRESETS and not Path(given).exists():
        name = "the paper's scenario" if given == "paper" else f"the {given} preset"
        return preset_scenario(given), name
    return load_scenario(given), given


def _compare(args: argparse.Namespace) -> int:
    from snakepf_rs import compare

    base, name = _load(args.scenario)
    duration = base["simulation"]["duration"] if args.duration is None else args.duration
    grounds = compare.default_grounds(base)
    if args.grounds is not None:
        known = {"own": (compare.OWN, None), **{g: (g, medium) for g, medium in compare.GROUNDS.items()}}
        chosen = [g.strip() for g in args.grounds.split(",") if g.strip()]
        if not chosen or any(g not in known for g in chosen):
            print(f"error: --grounds takes a comma-separated list of: {', '.join(known)}", file=sys.stderr)
            return 2
        grounds = dict(known[g] for g in chosen)
    from tqdm.auto import tqdm

    started = time.perf_counter()
    laws = compare.default_laws(base)
    if args.tune:
        total = 1 + sum(math.prod(len(v) for v in grid.values()) for grid in compare.TUNING_GRIDS.values())
        print(f"snakepf_rs: tuning the baselines on {name}'s own model of the medium ({total} runs of {duration:g} s)")
        with tqdm(total=total, unit="run", desc="tuning", delay=PROGRESS_AFTER, disable=None) as bar:
            laws = compare.tune_baselines(
                base, duration, args.threads, progress=lambda done, total: bar.update(done - bar.n)
            ).laws
        for law_name, law in laws.items():
            if isinstance(law, dict):
                print(f"  {law_name}: {json.dumps(law)}")
    cells = len(laws) * len(grounds)
    print(
        f"snakepf_rs: {len(laws)} control laws x {len(grounds)} grounds on {name} "
        f"({cells} runs of {duration:g} s)"
    )

    with tqdm(total=cells, unit="run", desc="comparing", delay=PROGRESS_AFTER, disable=None) as bar:
        rows, results = compare.run_benchmark(
            duration=duration,
            threads=args.threads,
            base=base,
            laws=laws,
            grounds=grounds,
            progress=lambda done, total: bar.update(done - bar.n),
            store=args.store,
        )
    elapsed = time.perf_counter() - started
    table = compare.markdown_table(rows)
    print(table)
    print(f"ran {cells} closed loops in {elapsed:.1f} s")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "compare.csv", out / "compare.md"]
    compare.write_csv(rows, written[0])
    written[1].write_text(table, encoding="utf-8")
    if not args.no_figures:
        try:
            written.append(compare.plot(results, out / "compare.png"))
        except ImportError as error:  # pragma: no cover - depends on the environment
            print(f"warning: no figure ({error})", file=sys.stderr)
    print(f"wrote {len(written)} files to {out}: " + ", ".join(p.name for p in written))
    if args.html is not None:
        from snakepf_rs.viewer import to_html

        # Every cell overlaid; a diverged run shows the samples it recorded.
        runs = {f"{law} on {ground}": getattr(output, "result", output) for (law, ground), output in results.items()}
        shown = [(label, run) for label, run in runs.items() if run is not None and len(run.t)]
        first, *others = [run for _, run in shown]
        print(f"wrote the viewer to {to_html(first, args.html, others=others, labels=[label for label, _ in shown])}")
    return 0


def _robustness(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    from snakepf_rs import robustness

    base, name = _load(args.scenario)
    cells = len(robustness.LAWS) * len(robustness.grounds(base))
    duration = base["simulation"]["duration"] if args.duration is None else args.duration
    print(f"snakepf_rs: {len(robustness.LAWS)} laws on {cells // len(robustness.LAWS)} grounds from {name} ({cells} runs of {duration:g} s)")
    started = time.perf_counter()
    with tqdm(total=cells, unit="run", desc="robustness", delay=PROGRESS_AFTER, disable=None) as bar:
        rows, _ = robustness.run_study(
            duration=args.duration,
            threads=args.threads,
            store=args.store,
            progress=lambda done, total: bar.update(done - bar.n),
            base=base,
        )
    table = robustness.markdown_table(rows)
    print(table)
    print(f"ran {cells} closed loops in {time.perf_counter() - started:.1f} s")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "robustness.csv", out / "robustness.md"]
    robustness.write_csv(rows, written[0])
    written[1].write_text(table, encoding="utf-8")
    if not args.no_figures:
        written.append(robustness.region_figure(rows, out / "robustness.png"))
    print(f"wrote {len(written)} files to {out}: " + ", ".join(p.name for p in written))
    return 0


def _swept(text: str) -> Tuple[str, Any]:
    """``PATH=v1,v2,…`` (each value JSON, else a string) or ``PATH=uniform:lo,hi`` (also
    ``log_uniform``, ``normal:mean,sd``)."""
    path, equals, values = text.partition("=")
    if not equals or not path or not values:
        raise argparse.ArgumentTypeError(f"--over takes PATH=v1,v2,... or PATH=uniform:lo,hi, got {text!r}")
    kind, colon, parameters = values.partition(":")
    if colon and kind in ("uniform", "log_uniform", "normal"):
        try:
            return path, {kind: [float(p) for p in parameters.split(",")]}
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: {kind} takes two numbers, e.g. {kind}:1,4") from None

    def value(item: str) -> Any:
        try:
            return json.loads(item)
        except ValueError:
            return item

    return path, [value(item) for item in values.split(",")]


def _sweep(args: argparse.Namespace) -> int:
    from snakepf_rs.studies import sweep

    base, name = _load(args.scenario)
    if args.duration is not None:
        base["simulation"]["duration"] = args.duration
    over = dict(args.over)
    executor: Any = None
    client: Any = None
    if args.workers is not None:
        import concurrent.futures

        executor = concurrent.futures.ProcessPoolExecutor(args.workers)
    elif args.dask is not None:
        from dask.distributed import Client

        client = Client(args.dask)
        executor = client.get_executor()
    elif args.ray is not None:
        import ray

        ray.init(address=args.ray)
        executor = "ray"
    print(f"snakepf_rs: sweeping {name} over {', '.join(over)}", flush=True)
    started = time.perf_counter()
    try:
        study = sweep(
            base, over, mode="zip" if args.zip else "grid", samples=args.samples, seed=args.seed,
            store=args.store, executor=executor,
        )
    finally:
        if client is not None:
            client.close()
        elif executor is not None and executor != "ray":
            executor.shutdown()
    columns = [*over, "status", "final_cross_track", "path_entry_time", "peak_torque", "wall_time"]
    print(study.table[[c for c in columns if c in study.table]].to_string(index=False))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    study.to_csv(out / "sweep.csv")
    print(
        f"{len(study)} cases ({study.ran} run now, {len(study) - study.ran} from the store) in "
        f"{time.perf_counter() - started:.1f} s; wrote {out / 'sweep.csv'}"
    )
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m snakepf_rs", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scenario: summary, time series and figures")
    run.add_argument(
        "scenario",
        nargs="?",
        help=f"a .toml or .json scenario, or a preset: {', '.join(PRESETS)} (default: paper)",
    )
    run.add_argument("--out", default="out", help="output directory (default: out)")
    run.add_argument("--duration", type=float, default=None, help="robot time to simulate, s (default: the scenario's)")
    run.add_argument("--no-figures", action="store_true", help="skip the figures")
    run.add_argument("--gif", action="store_true", help="also write an animation (snake.gif)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar on long runs")
    run.add_argument("--html", default=None, metavar="FILE", help="also write the run's viewer, one HTML file (needs bokeh)")
    run.set_defaults(handler=_run)
    preset = commands.add_parser("scenario", help="print a preset scenario, or the scenario's JSON Schema")
    preset.add_argument("name", choices=[*PRESETS, "schema"])
    preset.add_argument(
        "--n-links", type=int, default=None, help="links of the robot (default: the preset's, 10 for swimming, else 4)"
    )
    preset.add_argument(
        "--scaled",
        action="store_true",
        help="for another number of links: saturation switching in place of sign, whose chatter sets the torque of a long robot",
    )
    preset.add_argument("--format", choices=["toml", "json"], default="toml")
    preset.set_defaults(handler=_scenario)
    bench = commands.add_parser(
        "compare", help="benchmark the control laws on other grounds: table (CSV, Markdown) and figure"
    )
    bench.add_argument(
        "scenario",
        nargs="?",
        help=f"the base scenario (its robot, path and gains; its own ground is the first row, then the fixed grounds): a .toml or .json file, or a preset: {', '.join(PRESETS)} (default: paper)",
    )
    bench.add_argument("--out", default="out/compare", help="output directory (default: out/compare)")
    bench.add_argument("--duration", type=float, default=None, help="robot time per run, s (default: the scenario's)")
    bench.add_argument("--threads", type=int, default=None, help="threads (default: one per core)")
    bench.add_argument(
        "--grounds",
        default=None,
        help="comma-separated grounds to compare on: own (the scenario's own ground or water) and any of the fixed ones "
        "(default: own, unless it is one of them, then the fixed ones)",
    )
    bench.add_argument("--store", default=None, help="keep each run here; a second call runs only the missing ones")
    bench.add_argument(
        "--tune",
        action="store_true",
        help="first retune both baselines' gains on this scenario (the rule of compare.tune_baselines), "
        "in place of their defaults or the scenario's",
    )
    bench.add_argument("--no-figures", action="store_true", help="skip the figure")
    bench.add_argument("--html", default=None, metavar="FILE", help="also write every run overlaid in one HTML viewer (needs bokeh)")
    bench.set_defaults(handler=_compare)
    robust = commands.add_parser(
        "robustness",
        help="the paper's law, the adaptive law and the baselines on grounds from 0.1x to 10x the model, dry grounds "
        "and a mid-run change: outcome table and region figure",
    )
    robust.add_argument("scenario", nargs="?", help="the base scenario (default: paper)")
    robust.add_argument("--out", default="out/robustness", help="output directory (default: out/robustness)")
    robust.add_argument("--duration", type=float, default=None, help="robot time per run, s (default: the scenario's)")
    robust.add_argument("--threads", type=int, default=None, help="threads (default: one per core)")
    robust.add_argument("--store", default=None, help="keep each run here; a second call runs only the missing ones")
    robust.add_argument("--no-figures", action="store_true", help="skip the figure")
    robust.set_defaults(handler=_robustness)
    study = commands.add_parser("sweep", help="a parameter study: every case of the swept fields, resumable with --store")
    study.add_argument("scenario", nargs="?", help="a .toml or .json scenario, or a preset (default: paper)")
    study.add_argument(
        "--over", type=_swept, action="append", required=True,
        help="PATH=v1,v2,... (a dotted scenario path and its values) or PATH=uniform:lo,hi "
        "(log_uniform:lo,hi, normal:mean,sd, with --samples); repeat for more paths",
    )
    study.add_argument("--zip", action="store_true", help="pair the lists instead of taking every combination")
    study.add_argument("--samples", type=int, default=None, help="draw this many cases from the distributions")
    study.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    study.add_argument("--store", default=None, help="directory that keeps each case; a second call runs only the missing ones")
    study.add_argument("--duration", type=float, default=None, help="robot time per case, s (default: the scenario's)")
    study.add_argument("--out", default="out/sweep", help="where the table goes (default: out/sweep)")
    where = study.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="a process pool of this many workers")
    where.add_argument("--dask", default=None, metavar="ADDRESS", help="a Dask scheduler (tcp://host:8786)")
    where.add_argument("--ray", default=None, metavar="ADDRESS", help="a Ray cluster (auto, or ray://host:10001)")
    study.set_defaults(handler=_sweep)
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except SnakeError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
