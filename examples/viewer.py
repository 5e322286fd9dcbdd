"""The HTML viewer's size and opening time for long runs, and the README's screenshot.

    python examples/viewer.py [--out out/viewer] [--screenshot docs/figures/viewer.png]

Writes the viewer of the paper's run (1,000 s), the circuit (2,000 s) and the paper's scenario
for the longest robot the bindings build (scaled), then opens each in Chromium (driven by
Playwright, by its path: snakepf_rs.viewer.browser_path) with the network blocked and prints a
table: samples, frames, file size, the time to write it, and the time to open it (from the
request to the first frame drawn and ``window.snakepf`` ready; the median of ``--repeat``).
Needs bokeh, playwright and a Chromium (Debian: apt-get install chromium).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any, List, Optional, Tuple

import snakepf_rs as sp
from snakepf_rs import viewer


def runs(duration: Optional[float]) -> List[Tuple[str, sp.SimulationResult]]:
    """The three runs, each of its scenario's duration or of ``duration`` seconds."""
    scenarios = [
        ("paper", sp.paper_scenario()),
        ("circuit", sp.preset_scenario("circuit")),
        (f"paper, N = {sp.MAX_LINKS}, scaled", sp.preset_scenario("paper", sp.MAX_LINKS, scaled=True)),
    ]
    done = []
    for name, scenario in scenarios:
        if duration is not None:
            scenario["simulation"]["duration"] = duration
        done.append((f"{name} ({scenario['simulation']['duration']:,g} s)", sp.simulate(scenario)))
    return done


def open_page(browser: Any, path: Path) -> Tuple[Any, Any, float]:
    """Opens ``path`` with every request but the file refused; returns the context, the page
    and the seconds until the viewer was ready."""
    context = browser.new_context(viewport={"width": 1000, "height": 1100})
    own = path.resolve().as_uri()
    context.route("**/*", lambda route: route.continue_() if route.request.url == own else route.abort())
    page = context.new_page()
    started = time.perf_counter()
    page.goto(own)
    page.wait_for_function("window.snakepf !== undefined", timeout=120_000)
    return context, page, time.perf_counter() - started


def main(argv: Optional[List[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/viewer", help="where the pages go (default: out/viewer)")
    parser.add_argument("--screenshot", default=None, help="also write a screenshot of the paper run's viewer here")
    parser.add_argument("--repeat", type=int, default=3, help="openings per page, the median is printed (default 3)")
    parser.add_argument("--duration", type=float, default=None, help="robot time per run, s (default: each scenario's)")
    args = parser.parse_args(argv)
    browser_path = viewer.browser_path()
    if browser_path is None:
        raise SystemExit("no Chromium found: install one (Debian/Ubuntu: apt-get install chromium) or set SNAKEPF_BROWSER")
    from playwright.sync_api import sync_playwright

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print("| run | samples | frames | file | written in | opened in |")
    print("|---|---:|---:|---:|---:|---:|")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=browser_path, args=["--no-sandbox"])
        for number, (label, result) in enumerate(runs(args.duration)):
            started = time.perf_counter()
            path = result.to_html(out / f"run{number + 1}.html", labels=[label])
            written = time.perf_counter() - started
            openings = []
            for _ in range(args.repeat):
                context, page, seconds = open_page(browser, path)
                openings.append(seconds)
                if number == 0 and args.screenshot and len(openings) == args.repeat:
                    page.evaluate("window.snakepf.time = 120")
                    page.wait_for_timeout(500)
                    page.screenshot(path=args.screenshot, clip={"x": 0, "y": 0, "width": 1000, "height": 1010})
                context.close()
            frames = len(viewer.frame_indices(result))
            size = path.stat().st_size / 1e6
            print(f"| {label} | {len(result.t):,} | {frames:,} | {size:.1f} MB | {written:.1f} s | {statistics.median(openings):.2f} s |")
        browser.close()
    if args.screenshot:
        print(f"wrote {args.screenshot}")


if __name__ == "__main__":
    main()
