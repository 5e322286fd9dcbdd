"""The HTML viewer (snakepf_rs.viewer), driven in a real browser: Playwright launching the
system's Chromium by its path, with every request that is not the page's own file refused.

Without a browser the browser tests are skipped with a message saying how to get one
(scripts/setup-browser.sh installs Debian's); SNAKEPF_REQUIRE_BROWSER=1 (CI) makes that a failure.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional

import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs import viewer

pytest.importorskip("bokeh")


def _skip_or_fail(reason: str) -> None:
    if os.environ.get("SNAKEPF_REQUIRE_BROWSER") == "1":
        pytest.fail(reason + " (SNAKEPF_REQUIRE_BROWSER=1)")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    path = viewer.browser_path()
    if path is None:
        _skip_or_fail(
            "no Chromium for the viewer's browser tests: install one (Debian/Ubuntu: sudo apt-get install chromium, "
            "or scripts/setup-browser.sh) or set SNAKEPF_BROWSER to its path"
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _skip_or_fail("the viewer's browser tests need Playwright: pip install playwright")
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=path, args=["--no-sandbox"])
        yield launched
        launched.close()


class Page:
    """A viewer page opened from ``file://`` with the network blocked; ``refused`` lists every
    request that tried to leave the file."""

    def __init__(self, browser: Any, path: Path) -> None:
        self.refused: List[str] = []
        self.context = browser.new_context(viewport={"width": 1000, "height": 900})
        own = path.resolve().as_uri()

        def route(request_route: Any) -> None:
            url = request_route.request.url
            if url == own or url.startswith(("data:", "blob:")):
                request_route.continue_()
            else:
                self.refused.append(url)
                request_route.abort()

        self.context.route("**/*", route)
        self.page = self.context.new_page()
        self.errors: List[str] = []
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))
        self.page.goto(own)
        self.page.wait_for_function("window.snakepf !== undefined", timeout=30_000)

    def js(self, expression: str) -> Any:
        return self.page.evaluate(expression)

    def scene_pixels(self) -> np.ndarray:
        """The scene's canvas as an RGB array (a screenshot of its element)."""
        import io

        from matplotlib.image import imread

        element = self.page.locator(".bk-Figure").first
        png = element.screenshot()
        return imread(io.BytesIO(png), format="png")[..., :3]

    def close(self) -> None:
        self.context.close()


@pytest.fixture(scope="module")
def paper_run() -> sp.SimulationResult:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 30.0
    return sp.simulate(scenario)


@pytest.fixture(scope="module")
def paper_page(browser: Any, paper_run: sp.SimulationResult, tmp_path_factory: Any) -> Iterator[Page]:
    path = paper_run.to_html(tmp_path_factory.mktemp("viewer") / "paper.html")
    page = Page(browser, path)
    yield page
    page.close()


# --- the file ------------------------------------------------------------------------------------


def test_frames_follow_the_documented_rule(paper_run: sp.SimulationResult) -> None:
    # The paper's 20 Hz samples are under 30 frames per simulated second: every one is shown.
    indices = viewer.frame_indices(paper_run)
    assert np.array_equal(indices, np.arange(len(paper_run.t)))

    def sampled(t: np.ndarray) -> sp.SimulationResult:
        return sp.SimulationResult(**{**paper_run.__dict__, "t": t})

    # At 100 Hz, every fourth (25 frames per second); 1,000 s at 50 Hz is capped at MAX_FRAMES.
    assert viewer.frame_stride(sampled(np.arange(0.0, 10.0, 0.01))) == 4
    long = sampled(np.linspace(0.0, 1000.0, 50_001))
    assert viewer.frame_stride(long) == 3
    assert len(viewer.frame_indices(long)) <= viewer.MAX_FRAMES + 1
    assert viewer.frame_stride(sampled(np.linspace(0.0, 1000.0, 20_001))) == 1
    assert list(viewer.frame_indices(paper_run, every=250)) == [0, 250, 500, 600]
    for bad in (0, -1, 1.5, True):
        with pytest.raises(sp.ConfigError) as raised:
            viewer.frame_indices(paper_run, every=bad)
        assert raised.value.field == "every"


#: The embedded Bokeh's only code that would fetch from the network: MathJax for TeX labels, the
#: Tabler icon font and Google Maps, for features the viewer never uses (its labels have no TeX,
#: its buttons no icons, its scene no map); the browser tests check that the page makes no
#: request at all.
LIBRARY_FETCHES = (
    "https://cdn.jsdelivr.net/npm/mathjax@3/",
    "https://cdn.jsdelivr.net/npm/@tabler/icons-webfont@",
    "https://maps.googleapis.com/maps/api/js",
)


def test_the_page_refers_to_nothing_outside_itself(paper_run: sp.SimulationResult) -> None:
    page = paper_run.to_html()
    assert isinstance(page, str) and page.startswith("<!DOCTYPE html>")
    # The drawing library's code, embedded whole: its licences, error messages and XML
    # namespaces name URLs; nothing else in the page may (markup, the player, the data).
    scripts = re.findall(r"<script[^>]*>(.*?)</script>", page, flags=re.S)
    library = [script for script in scripts if script.lstrip().startswith("/* BEGIN bokeh")]
    assert library
    outside = page
    for script in library:
        outside = outside.replace(script, "")
    assert re.findall(r"https?:|//[a-z0-9.-]+\.[a-z]{2,}/", outside, flags=re.I) == []
    assert re.findall(r"https?://", viewer._script()) == []
    # What the library itself would load: only the two fallbacks the viewer never triggers.
    fetched = set()
    for script in library:
        fetched |= set(re.findall(r"""\.(?:src|href)\s*=\s*["'`](https?://[^"'`]+)""", script))
        fetched |= set(re.findall(r"""["'`](https?://cdn[^"'`]+)""", script))
    assert fetched and all(url.startswith(LIBRARY_FETCHES) for url in fetched)


def test_a_result_writes_and_returns_its_viewer(paper_run: sp.SimulationResult, tmp_path: Path) -> None:
    written = paper_run.to_html(tmp_path / "run.html", every=10)
    assert written == tmp_path / "run.html" and written.stat().st_size > 1e6
    inline = paper_run._repr_html_()
    assert inline.startswith("<iframe srcdoc=") and "&lt;!DOCTYPE html&gt;" in inline
    with pytest.raises(TypeError, match=r"others\[0\]"):
        paper_run.to_html(others=[paper_run.scenario])
    with pytest.raises(sp.ConfigError, match="labels"):
        paper_run.to_html(others=[paper_run], labels=["one"])


def test_the_cli_writes_the_viewer(tmp_path: Path) -> None:
    out = tmp_path / "run.html"
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "run", "paper", "--duration", "2", "--out", str(tmp_path / "out"),
         "--no-figures", "--html", str(out)],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    assert out.exists() and "window.snakepf" in out.read_text(encoding="utf-8")
    # compare: every law on every ground, overlaid in one page.
    overlaid = tmp_path / "compare.html"
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "compare", "paper", "--duration", "1", "--grounds", "own,coulomb",
         "--out", str(tmp_path / "compare"), "--no-figures", "--html", str(overlaid)],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    text = overlaid.read_text(encoding="utf-8")
    assert "PD on coulomb" in text and "window.snakepf" in text


# --- in the browser ------------------------------------------------------------------------------


def test_the_page_loads_offline_and_draws(paper_page: Page) -> None:
    assert paper_page.refused == []
    assert paper_page.errors == []
    assert paper_page.js("window.snakepf.duration") == pytest.approx(30.0)
    pixels = paper_page.scene_pixels()
    # Not blank: the robot's green and the path's black are there among the white.
    colours = np.unique((pixels.reshape(-1, 3) * 255).round().astype(int), axis=0)
    assert len(colours) > 20
    green = np.all(np.abs(pixels - np.array([0x2C, 0xA0, 0x2C]) / 255) < 0.08, axis=2)
    assert green.sum() > 50


def test_links_are_the_runs_positions(paper_page: Page, paper_run: sp.SimulationResult) -> None:
    indices = viewer.frame_indices(paper_run)
    for index in (indices[0], indices[len(indices) // 3], indices[-1]):
        paper_page.js(f"window.snakepf.time = {float(paper_run.t[index])!r}")
        links: List[Dict[str, float]] = paper_page.js("window.snakepf.links()")
        drawn = np.array([[link["x"], link["y"]] for link in links])
        np.testing.assert_allclose(drawn, paper_run.link_positions[index], rtol=0, atol=1e-6)
        angles = np.array([link["angle"] for link in links])
        expected = sp.Robot(**{k: v for k, v in paper_run.scenario["robot"].items() if k != "ground_changes"}).link_angles(paper_run.q[index])
        np.testing.assert_allclose(angles, expected, rtol=0, atol=1e-6)


def test_setting_time_moves_the_robot_and_the_cursor(paper_page: Page) -> None:
    paper_page.js("window.snakepf.follow = false")
    paper_page.js("window.snakepf.time = 2")
    paper_page.page.wait_for_timeout(200)
    before = paper_page.scene_pixels()
    cursor = "Bokeh.documents[0].get_model_by_name('cursor-cross_track').location"
    assert paper_page.js(cursor) == pytest.approx(2.0)
    paper_page.js("window.snakepf.time = 20")
    paper_page.page.wait_for_timeout(200)
    after = paper_page.scene_pixels()
    assert paper_page.js(cursor) == pytest.approx(20.0)
    assert paper_page.js("window.snakepf.time") == pytest.approx(20.0)
    assert np.abs(after - before).max(axis=2).astype(bool).sum() > 50
    # The slider and the clock follow.
    assert paper_page.js("Bokeh.documents[0].get_model_by_name('time').value") == pytest.approx(20.0)
    assert paper_page.js("Bokeh.documents[0].get_model_by_name('clock').text") == "t = 20.00 s"
    # The trace so far ends at the robot: 401 frames (20 s at 20 Hz) up to its centre of mass.
    trace = paper_page.js("(() => { const d = Bokeh.documents[0].get_model_by_name('trace-0').data;"
                          " return [d.x.length, d.x[d.x.length - 1], d.y[d.y.length - 1]]; })()")
    assert trace[0] == 401
    links = np.array([[l["x"], l["y"]] for l in paper_page.js("window.snakepf.links()")])
    np.testing.assert_allclose(links.mean(axis=0), trace[1:], atol=1e-9)


def test_play_advances_time_and_pause_stops_it(paper_page: Page) -> None:
    paper_page.js("window.snakepf.time = 0; window.snakepf.speed = 10; window.snakepf.play()")
    paper_page.page.wait_for_timeout(600)
    assert paper_page.js("window.snakepf.playing") is True
    paper_page.js("window.snakepf.pause()")
    stopped = paper_page.js("window.snakepf.time")
    assert 1.0 < stopped < 30.0
    paper_page.page.wait_for_timeout(300)
    assert paper_page.js("window.snakepf.time") == stopped
    # Playing to the end stops there.
    paper_page.js("window.snakepf.time = 29.5; window.snakepf.speed = 100; window.snakepf.play()")
    paper_page.page.wait_for_function("!window.snakepf.playing", timeout=5_000)
    assert paper_page.js("window.snakepf.time") == pytest.approx(30.0)


def test_a_world_run_shows_its_obstacles(browser: Any, tmp_path: Path) -> None:
    scenario = sp.preset_scenario("pegs")
    scenario["simulation"]["duration"] = 5.0
    result = sp.simulate(scenario)
    page = Page(browser, result.to_html(tmp_path / "pegs.html"))
    try:
        assert page.refused == [] and page.errors == []
        drawn = page.js("Bokeh.documents[0].get_model_by_name('obstacles').data_source.data.x.length")
        assert drawn == len(scenario["world"]["obstacles"])
        # The contact force is one of the plots shown.
        assert page.js("Bokeh.documents[0].get_model_by_name('plot-contact_force').visible") is True
    finally:
        page.close()


def test_a_fluid_run_shows_its_current_and_overlays_runs(browser: Any, tmp_path: Path) -> None:
    scenario = sp.preset_scenario("swimming")
    scenario["simulation"]["duration"] = 4.0
    swimming = sp.simulate(scenario)
    still = dict(scenario, robot={**scenario["robot"], "fluid": {**scenario["robot"]["fluid"], "current": [0.0, 0.0]}})
    calm = sp.simulate(still)
    path = swimming.to_html(tmp_path / "swim.html", others=[calm], labels=["current", "still water"])
    page = Page(browser, path)
    try:
        assert page.refused == [] and page.errors == []
        arrows = page.js("Bokeh.documents[0].get_model_by_name('current').source.data.x0.length")
        assert arrows >= 4
        assert page.js("window.snakepf.runs") == 2
        page.js("window.snakepf.time = 4")
        for number, result in enumerate((swimming, calm)):
            links = page.js(f"window.snakepf.links({number})")
            np.testing.assert_allclose([[l["x"], l["y"]] for l in links], result.link_positions[-1], atol=1e-6)
    finally:
        page.close()


def test_ground_changes_are_marked_where_the_robot_was(browser: Any, tmp_path: Path) -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 4.0
    scenario["robot"]["ground_changes"] = [{"at": 2.0, "ground": {"viscous": {"ct": 2.0, "cn": 20.0}}}]
    result = sp.simulate(scenario)
    page = Page(browser, result.to_html(tmp_path / "changes.html"))
    try:
        assert page.errors == []
        data = page.js("(() => { const d = Bokeh.documents[0].get_model_by_name('ground-change-0').data_source.data;"
                       " return [Array.from(d.x), Array.from(d.y)]; })()")
        index = int(np.searchsorted(result.t, 2.0))
        np.testing.assert_allclose(np.array(data)[:, 0], result.q[index, -2:], atol=1e-12)
    finally:
        page.close()


def test_the_viewer_example_runs(browser: Any, tmp_path: Path) -> None:
    example = Path(__file__).resolve().parents[2] / "examples" / "viewer.py"
    shot = tmp_path / "viewer.png"
    done = subprocess.run(
        [sys.executable, str(example), "--duration", "3", "--repeat", "1", "--out", str(tmp_path), "--screenshot", str(shot)],
        capture_output=True, text=True, check=False, timeout=600,
    )
    assert done.returncode == 0, done.stderr
    rows = [line for line in done.stdout.splitlines() if line.startswith("| paper") or line.startswith("| circuit")]
    assert len(rows) == 3 and shot.stat().st_size > 10_000
