"""Watch a run: one self-contained HTML file that plays, scrubs and zooms it, with plots in step.

:func:`to_html` (also :meth:`SimulationResult.to_html`) writes a page that needs nothing but a
browser: the drawing library (Bokeh, whose JavaScript is embedded in the page) and the run's
numbers are inside it, so it opens from ``file://``, offline, and can be mailed to someone
without Python. It shows the robot drawn to scale (links as capsules of the contact law's link
radius, the head marked), its centre-of-mass trace, the path, the obstacles of a ``world``, the
current of a ``fluid`` as arrows, and marks where the ground changes; play/pause, speed 0.1× to
100× real time, a time slider, previous/next frame, follow-the-robot or fixed view, zoom and pan
(mouse wheel, drag, box); plots of every series the run has with a cursor at the current time
(cross-track and heading error and joint torques shown first, the others a tick away); several
runs overlaid (``others=``), each in its colour; and each run's scenario and summary.

The page exposes ``window.snakepf``: ``time`` (s, read and set: setting it shows the last frame
at or before it), ``duration``, ``play()``, ``pause()``, ``playing``, ``speed``, ``follow``,
``runs`` and ``links(run=0)`` (the drawn link centres and angles, ``[{x, y, angle}, …]`` tail
first, m and rad), for tests and one's own scripts.

Frames (:func:`frame_indices`): every ``every``-th sample and the last; by default the smallest
stride that keeps frames at most :data:`FRAME_RATE` per simulated second (what the eye needs at
1× real time; faster playing skips frames) and at most :data:`MAX_FRAMES` after the first. The positions
at a shown frame are the run's own (centres of mass to the bit, link offsets from it as 32-bit
floats: within 1e-7 m for robots a few metres long); the plots use the same frames, or every
``k``-th of them beyond :data:`PLOT_POINTS` per line.

Why Bokeh: its canvas renderer redraws a changed data source without rebuilding the figure
(Plotly's ``react`` rebuilds, and its bundle is three times the size), it draws glyphs in data
units (capsules stay to scale under zoom), gives zoom, pan and linked axes as tools, and embeds
in one file (about 1.7 MB of JavaScript). Needs ``pip install 'snakepf-rs[view]'``.
"""

from __future__ import annotations

import html
import json
import os
import shutil
from importlib import resources as _resources
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from snakepf_rs._api import SimulationResult
from snakepf_rs._errors import ConfigError
from snakepf_rs.plotting import desired_path_points, follow_view, robot_of

PathLike = Union[str, "os.PathLike[str]"]

#: At most this many frames per simulated second by default: smooth at 1× real time.
FRAME_RATE = 30.0
#: At most this many frames per run by default after the first (the paper's 1,000 s run at
#: 20 Hz shows every sample; at 50 Hz it would show every third).
MAX_FRAMES = 20_000
#: At most this many frames per run in a notebook's inline viewer (``_repr_html_``).
INLINE_MAX_FRAMES = 2_000
#: At most this many points per plotted line (every ``k``-th frame): 4 bytes each, so that the
#: dozens of lines a run has stay a few hundred kilobytes.
PLOT_POINTS = 5_000
#: The links' drawn radius when the scenario has no ``world``: the contact law's default.
DEFAULT_LINK_RADIUS = 0.03
#: The playing speeds offered, × real time.
SPEEDS = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
#: The series plotted when the page opens (when the run has them); every other series the run
#: has is one tick away.
SHOWN_SERIES = ("cross_track", "head_error", "torques", "contact_force", "friction_estimate")

#: Plot titles with units, by series name; a series not listed is titled by its name.
SERIES_LABELS: Dict[str, str] = {
    "cross_track": "cross-track error, m",
    "head_error": "heading error θ̃_N, rad",
    "torques": "joint torques u, N m",
    "contact_force": "contact force on each link, N",
    "friction_estimate": "friction estimate (c_t, c_n), N s/m",
    "joint_errors": "joint errors φ̃, rad",
    "joint_references": "joint references φ_ref, rad",
    "joint_surfaces": "joint sliding surfaces, rad/s",
    "head_surface": "head sliding surface, rad/s",
    "theta_ref": "heading reference θ_ref, rad",
    "along_track": "along-track position, m",
    "phi_o": "head-angle compensator φ_o, rad",
    "phi_o_dot": "φ̇_o, rad/s",
    "phi_o_ddot": "φ̈_o, rad/s²",
    "beta_sum": "Σβ, rad",
    "leg": "route leg",
    "los_integral": "integral LOS state, s",
    "torque_limited": "torque limit clipped (1) or not (0)",
    "q": "coordinates q = (φ, θ_N, p_x, p_y), rad and m",
    "qd": "velocities q̇, rad/s and m/s",
}
_NOT_PLOTTED = ("t", "link_positions")


def _bokeh() -> Any:
    try:
        import bokeh  # noqa: F401
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("snakepf_rs.viewer needs bokeh: pip install 'snakepf-rs[view]'") from error
    import bokeh.models
    import bokeh.plotting

    return bokeh


def browser_path() -> Optional[str]:
    """The Chromium that the viewer's tests and ``examples/viewer.py`` drive (with Playwright,
    by its path): ``$SNAKEPF_BROWSER``, else ``chromium``, ``chromium-browser`` or
    ``google-chrome`` on the ``PATH``; ``None`` when there is none."""
    for candidate in (os.environ.get("SNAKEPF_BROWSER"), "chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(candidate) if candidate else None
        if found:
            return found
    return None


def frame_stride(result: SimulationResult, max_frames: int = MAX_FRAMES) -> int:
    """The default stride between shown samples: the smallest that keeps the frames at most
    :data:`FRAME_RATE` per simulated second and at most ``max_frames`` after the first."""
    samples = len(result.t)
    if samples < 2:
        return 1
    interval = float(result.t[1] - result.t[0])
    by_rate = int(np.ceil(1.0 / (FRAME_RATE * interval) - 1e-9)) if interval > 0 else 1
    by_count = -(-(samples - 1) // max(max_frames, 1))
    return max(1, by_rate, by_count)


def frame_indices(result: SimulationResult, every: Optional[int] = None, max_frames: int = MAX_FRAMES) -> npt.NDArray[np.int64]:
    """The samples the viewer shows: every ``every``-th (default :func:`frame_stride`) from the
    first, and the last."""
    if every is None:
        every = frame_stride(result, max_frames)
    elif isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ConfigError(f"every: a whole number of samples >= 1, got {every!r}", "every")
    indices = np.arange(0, len(result.t), int(every))
    if len(result.t) and indices[-1] != len(result.t) - 1:
        indices = np.append(indices, len(result.t) - 1)
    return indices


def _link_radius(scenario: Dict[str, Any]) -> float:
    contact = (scenario.get("world") or {}).get("contact") or {}
    return float(contact.get("link_radius", DEFAULT_LINK_RADIUS))


def _plottable(result: SimulationResult) -> List[str]:
    """The series of ``result`` that get a plot: the shown ones first (those the run has and
    that are not all zeros for want of their feature), then the others in the run's order."""
    names = [name for name in result.series() if name not in _NOT_PLOTTED]
    if not (result.scenario.get("world") or {}).get("obstacles"):
        names = [name for name in names if name != "contact_force"]
    first = [name for name in SHOWN_SERIES if name in names]
    return first + [name for name in names if name not in first]


def _run_data(result: SimulationResult, indices: npt.NDArray[np.int64]) -> Dict[str, Any]:
    """What the page's script needs of one run at its frames."""
    robot = result.scenario["robot"]
    com = result.q[indices, -2:]
    centres = result.link_positions[indices]
    theta = _link_angles(result, indices)
    return {
        "t": np.ascontiguousarray(result.t[indices], dtype=np.float64),
        "cx": np.ascontiguousarray(com[:, 0], dtype=np.float64),
        "cy": np.ascontiguousarray(com[:, 1], dtype=np.float64),
        # Offsets from the centre of mass: small numbers, exact enough as 32-bit floats.
        "offsets": np.ascontiguousarray((centres - com[:, None, :]).reshape(-1), dtype=np.float32),
        "angles": np.ascontiguousarray(theta.reshape(-1), dtype=np.float32),
        "n": int(robot["n_links"]),
        "half_length": float(robot["half_length"]),
    }


def _link_angles(result: SimulationResult, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
    """Absolute link angles ``θ`` at the frames, ``(F, N)``, tail first, from the library's
    kinematics (:meth:`Robot.link_angles`)."""
    robot = robot_of(result.scenario)
    return np.array([robot.link_angles(q) for q in result.q[indices]]).reshape(len(indices), result.n_links)


def _bounds(results: Sequence[SimulationResult]) -> Tuple[float, float, float, float]:
    points = np.concatenate([r.link_positions.reshape(-1, 2) for r in results])
    margin = max(4.0 * max(float(r.scenario["robot"]["half_length"]) for r in results), 0.1)
    return (
        float(points[:, 0].min()) - margin,
        float(points[:, 0].max()) + margin,
        float(points[:, 1].min()) - margin,
        float(points[:, 1].max()) + margin,
    )


def _fit(bounds: Tuple[float, float, float, float], aspect: float) -> Tuple[float, float, float, float]:
    """``bounds`` widened to the view's ``aspect`` (width/height), so a metre is as long on
    both axes."""
    x0, x1, y0, y1 = bounds
    width, height = x1 - x0, y1 - y0
    if width / height < aspect:
        grow = (height * aspect - width) / 2.0
        x0, x1 = x0 - grow, x1 + grow
    else:
        grow = (width / aspect - height) / 2.0
        y0, y1 = y0 - grow, y1 + grow
    return x0, x1, y0, y1


_SCENE_WIDTH, _SCENE_HEIGHT = 960, 540
_PLOT_HEIGHT = 190


def _scene(results: Sequence[SimulationResult], colours: Sequence[str], labels: Sequence[str], follow: bool) -> Tuple[Any, List[Dict[str, Any]], Tuple[float, ...]]:
    """The scene figure and, per run, the data sources the script updates."""
    _bokeh()
    from bokeh.models import ColumnDataSource, Label, Range1d
    from bokeh.plotting import figure

    aspect = _SCENE_WIDTH / _SCENE_HEIGHT
    whole = _fit(_bounds(results), aspect)
    if follow:
        (x0, x1), (y0, y1) = follow_view(results[0], 0)
        view = _fit((x0, x1, y0, y1), aspect)
    else:
        view = whole
    scene = figure(
        width=_SCENE_WIDTH,
        height=_SCENE_HEIGHT,
        x_range=Range1d(view[0], view[1]),
        y_range=Range1d(view[2], view[3]),
        tools="pan,wheel_zoom,box_zoom,reset,save",
        active_scroll="wheel_zoom",
        match_aspect=True,
        x_axis_label="x, m",
        y_axis_label="y, m",
        name="scene",
        output_backend="canvas",
    )
    scene.toolbar.logo = None
    first = results[0]
    points, waypoints = desired_path_points(first)
    scene.line(points[:, 0], points[:, 1], line_dash="dashed", color="black", line_width=1, legend_label="path")
    if waypoints is not None:
        scene.scatter(waypoints[:, 0], waypoints[:, 1], marker="square", size=7, color="grey", legend_label="waypoints")
    obstacles = (first.scenario.get("world") or {}).get("obstacles", [])
    circles = [o["circle"] for o in obstacles if "circle" in o]
    segments = [o["segment"] for o in obstacles if "segment" in o]
    if circles:
        scene.circle(
            [c["center"][0] for c in circles],
            [c["center"][1] for c in circles],
            radius=[c["radius"] for c in circles],
            color="#999999",
            legend_label="obstacles",
            name="obstacles",
        )
    if segments:
        scene.segment(
            [s["from"][0] for s in segments],
            [s["from"][1] for s in segments],
            [s["to"][0] for s in segments],
            [s["to"][1] for s in segments],
            color="#999999",
            line_width=4,
            legend_label="walls",
            name="walls",
        )
    current = (first.scenario["robot"].get("fluid") or {}).get("current")
    if current is not None and (current[0] != 0.0 or current[1] != 0.0):
        _current_arrows(scene, whole, current)
    sources: List[Dict[str, Any]] = []
    for number, (result, colour, label) in enumerate(zip(results, colours, labels)):
        com = result.q[:, -2:]
        # The whole trace (faint; the script fills it from the frames) and the trace so far.
        whole_trace = ColumnDataSource({"x": [], "y": []}, name=f"whole-trace-{number}")
        scene.line("x", "y", source=whole_trace, color=colour, alpha=0.3, line_width=1)
        trace = ColumnDataSource({"x": com[:1, 0], "y": com[:1, 1]}, name=f"trace-{number}")
        scene.line("x", "y", source=trace, color=colour, line_width=1.5, legend_label=f"{label}: centre of mass")
        n = result.n_links
        body = ColumnDataSource({"x": np.zeros(n), "y": np.zeros(n), "angle": np.zeros(n)}, name=f"body-{number}")
        ends = ColumnDataSource({"x": np.zeros(n + 1), "y": np.zeros(n + 1)}, name=f"ends-{number}")
        head = ColumnDataSource({"x": [0.0], "y": [0.0]}, name=f"head-{number}")
        radius = _link_radius(result.scenario)
        half_length = float(result.scenario["robot"]["half_length"])
        style = {"fill_color": colour, "line_color": colour}
        scene.rect("x", "y", width=2.0 * half_length, height=2.0 * radius, angle="angle", source=body, legend_label=label, **style)
        scene.circle("x", "y", radius=radius, source=ends, **style)
        scene.circle("x", "y", radius=0.6 * radius, source=head, fill_color="black", line_color="white", legend_label="head" if number == 0 else label)
        for change in result.scenario["robot"].get("ground_changes") or []:
            at = float(change["at"])
            index = int(np.clip(np.searchsorted(result.t, at), 0, len(result.t) - 1))
            x, y = float(result.q[index, -2]), float(result.q[index, -1])
            scene.scatter([x], [y], marker="x", size=14, line_width=2, color=colour, legend_label="ground changes", name=f"ground-change-{number}")
            scene.add_layout(Label(x=x, y=y, text=f" {at:g} s: {_ground_name(change['ground'])}", text_font_size="9pt", text_color=colour))
        sources.append({"body": body, "ends": ends, "head": head, "trace": trace, "whole_trace": whole_trace})
    scene.legend.location = "top_left"
    scene.legend.click_policy = "hide"
    scene.legend.background_fill_alpha = 0.7
    return scene, sources, whole


def _ground_name(ground: Dict[str, Any]) -> str:
    law = next(name for name in ground if name != "gravity")
    values = ", ".join(f"{key} {value:g}" for key, value in ground[law].items() if isinstance(value, (int, float)))
    return f"{law} ({values})"


def _current_arrows(scene: Any, bounds: Tuple[float, ...], current: Sequence[float]) -> None:
    """The fluid's current as a grid of arrows over the run's area (at most 12 × 7), each
    0.6 of the spacing long in the current's direction, with the speed written once."""
    from bokeh.models import Arrow, ColumnDataSource, Label, NormalHead

    x0, x1, y0, y1 = bounds
    speed = float(np.hypot(current[0], current[1]))
    spacing = max((x1 - x0) / 12.0, (y1 - y0) / 7.0)
    xs, ys = np.meshgrid(np.arange(x0 + spacing / 2, x1, spacing), np.arange(y0 + spacing / 2, y1, spacing))
    length = 0.6 * spacing
    dx, dy = current[0] / speed * length, current[1] / speed * length
    source = ColumnDataSource({"x0": xs.ravel() - dx / 2, "y0": ys.ravel() - dy / 2, "x1": xs.ravel() + dx / 2, "y1": ys.ravel() + dy / 2})
    scene.add_layout(
        Arrow(
            x_start="x0", y_start="y0", x_end="x1", y_end="y1", source=source, line_color="#4a90d9", line_alpha=0.6,
            end=NormalHead(size=8, fill_color="#4a90d9", line_color="#4a90d9", fill_alpha=0.6), name="current",
        )
    )
    scene.add_layout(Label(x=x0, y=y1, text=f"current {speed:g} m/s", text_color="#4a90d9", text_font_size="10pt", y_offset=-18, x_offset=8))


def _plot_indices(frames: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """The frames the plots draw: every frame, or every ``k``-th and the last when there are
    more than :data:`PLOT_POINTS`."""
    stride = -(-(len(frames) - 1) // PLOT_POINTS) if len(frames) > PLOT_POINTS else 1
    picked = frames[::stride]
    return picked if picked[-1] == frames[-1] else np.append(picked, frames[-1])


def _plots(results: Sequence[SimulationResult], frames: Sequence[npt.NDArray[np.int64]], colours: Sequence[str], labels: Sequence[str], duration: float) -> Tuple[List[Any], List[str], List[Any]]:
    """One figure per series (shared time axis), its cursor span, and the series names. Each
    run's plotted numbers are one data source (its times stored once), as 32-bit floats."""
    _bokeh()
    from bokeh.models import ColumnDataSource, Range1d, Span
    from bokeh.palettes import Category10_10
    from bokeh.plotting import figure

    names = _plottable(results[0])
    for result in results[1:]:
        names += [name for name in _plottable(result) if name not in names]
    sources, widths = [], []
    for result, indices in zip(results, frames):
        shown = _plot_indices(indices)
        columns: Dict[str, Any] = {"t": result.t[shown]}
        width: Dict[str, int] = {}
        for name, series in result.series().items():
            if name in names:
                values = np.asarray(series)[shown].reshape(len(shown), -1).astype(np.float32)
                width[name] = values.shape[1]
                columns.update({f"{name}:{column}": values[:, column] for column in range(values.shape[1])})
        sources.append(ColumnDataSource(columns))
        widths.append(width)
    time_range = Range1d(0.0, duration, bounds=(0.0, duration))
    figures, cursors = [], []
    for name in names:
        plot = figure(
            height=_PLOT_HEIGHT, width=_SCENE_WIDTH, x_range=time_range, tools="xpan,xwheel_zoom,box_zoom,reset",
            title=SERIES_LABELS.get(name, name), name=f"plot-{name}", visible=name in SHOWN_SERIES, output_backend="canvas",
        )
        plot.toolbar.logo = None
        for result, source, width, colour, label in zip(results, sources, widths, colours, labels):
            for column in range(width.get(name, 0)):
                if len(results) > 1:  # a run's colour, its name in the legend
                    plot.line("t", f"{name}:{column}", source=source, color=colour, line_width=1, alpha=0.8, legend_label=label)
                else:  # one colour per component (joint, link)
                    plot.line("t", f"{name}:{column}", source=source, color=Category10_10[column % 10], line_width=1)
            for change in result.scenario["robot"].get("ground_changes") or []:
                plot.add_layout(Span(location=float(change["at"]), dimension="height", line_color=colour, line_dash="dotted"))
        if len(results) > 1:
            plot.legend.location = "top_right"
            plot.legend.label_text_font_size = "8pt"
        cursor = Span(location=0.0, dimension="height", line_color="red", line_width=1.5, name=f"cursor-{name}")
        plot.add_layout(cursor)
        figures.append(plot)
        cursors.append(cursor)
    figures[-1].xaxis.axis_label = "t, s"
    return figures, names, cursors


def _text(results: Sequence[SimulationResult], labels: Sequence[str]) -> str:
    """Each run's summary and scenario, as HTML."""
    parts = []
    for result, label in zip(results, labels):
        scenario = html.escape(json.dumps(result.scenario, indent=2))
        parts.append(
            f"<h3 style='margin:8px 0 4px'>{html.escape(label)}</h3>"
            f"<pre style='font-size:11px;margin:0'>{html.escape(result.summary_table)}</pre>"
            f"<details><summary>scenario</summary><pre style='font-size:11px'>{scenario}</pre></details>"
        )
    return "".join(parts)


def _script() -> str:
    return _resources.files("snakepf_rs").joinpath("viewer.js").read_text(encoding="utf-8")


def _document(results: Sequence[SimulationResult], labels: Sequence[str], every: Optional[int], max_frames: int, follow: Optional[bool]) -> Any:
    """The Bokeh document of the page."""
    _bokeh()
    from bokeh.document import Document
    from bokeh.events import DocumentReady
    from bokeh.layouts import column, row
    from bokeh.models import Button, CustomJS, Div, MultiChoice, Select, Slider, Toggle
    from bokeh.palettes import Category10_10

    colours = [Category10_10[number % 10] for number in range(len(results))] if len(results) > 1 else ["#2ca02c"]
    frames = [frame_indices(result, every, max_frames) for result in results]
    duration = max(float(result.t[-1]) for result in results)
    if follow is None:
        # Follow a robot that travels further than its view shows.
        x0, x1, y0, y1 = _bounds(results)
        (fx0, fx1), _ = follow_view(results[0], 0)
        follow = max(x1 - x0, y1 - y0) > 1.5 * (fx1 - fx0)
    scene, sources, whole = _scene(results, colours, labels, follow)
    plots, names, cursors = _plots(results, frames, colours, labels, duration)
    step = min(float(np.min(np.diff(result.t[indices]))) if len(indices) > 1 else 1.0 for result, indices in zip(results, frames))
    play = Button(label="▶ play", width=90, name="play")
    previous = Button(label="◀ frame", width=80, name="previous")
    following = Button(label="frame ▶", width=80, name="next")
    slider = Slider(start=0.0, end=max(duration, step), value=0.0, step=step, title="t, s", width=300, name="time")
    speed = Select(title="", value="1", options=[f"{s:g}" for s in SPEEDS], width=64, name="speed")
    speed_label = Div(text="× real time", width=76)
    follow_toggle = Toggle(label="follow the robot", active=follow, width=130, name="follow")
    clock = Div(text="t = 0 s", width=120, name="clock")
    choose = MultiChoice(
        title="plots",
        options=[(name, SERIES_LABELS.get(name, name)) for name in names],
        value=[name for name in names if name in SHOWN_SERIES],
        width=_SCENE_WIDTH,
        name="series",
    )
    runs = [_run_data(result, indices) for result, indices in zip(results, frames)]
    controls = row(play, previous, following, slider, speed, speed_label, follow_toggle, clock)
    page = column(
        Div(text=f"<h2 style='margin:4px 0'>{html.escape(labels[0]) if len(results) == 1 else 'Runs: ' + ', '.join(html.escape(l) for l in labels)}</h2>"),
        controls,
        scene,
        choose,
        *plots,
        Div(text=_text(results, labels), width=_SCENE_WIDTH),
    )
    document = Document()
    document.add_root(page)
    document.title = "snakepf: " + ", ".join(labels)
    document.js_on_event(
        DocumentReady,
        CustomJS(
            args={
                "runs": runs, "sources": sources, "cursors": cursors, "plots": dict(zip(names, plots)), "duration": duration,
                "slider": slider, "play_button": play, "previous": previous, "next_button": following,
                "speed": speed, "follow_toggle": follow_toggle, "clock": clock, "choose": choose, "scene": scene,
                "whole": list(whole),
            },
            code=_script(),
        ),
    )
    return document


def _labels(results: Sequence[SimulationResult], labels: Optional[Sequence[str]]) -> List[str]:
    if labels is None:
        if len(results) == 1:
            return ["run"]
        return [f"run {number + 1}" for number in range(len(results))]
    labels = [str(label) for label in labels]
    if len(labels) != len(results):
        raise ConfigError(f"labels: one per run ({len(results)}), got {len(labels)}", "labels")
    return labels


def to_html(
    result: SimulationResult,
    path: Optional[PathLike] = None,
    *,
    others: Sequence[SimulationResult] = (),
    every: Optional[int] = None,
    labels: Optional[Sequence[str]] = None,
    follow: Optional[bool] = None,
    max_frames: int = MAX_FRAMES,
) -> Union[Path, str]:
    """The viewer of ``result`` (and of ``others``, overlaid, each in its colour) as one
    self-contained HTML page: written to ``path`` (the path is returned), or returned as text.

    ``every``: show every ``every``-th sample (default: :func:`frame_stride`, at most
    :data:`FRAME_RATE` frames per simulated second and ``max_frames`` in all). ``labels``: the
    runs' names in the legend (default ``run 1``, ``run 2``, …). ``follow``: start with the
    view following the (first) robot, or fixed on the whole run (default: follow when the run
    covers more than the follow view shows)."""
    _bokeh()  # a clear ImportError first, when bokeh is missing
    results = [result, *others]
    for number, run in enumerate(results):
        if not isinstance(run, SimulationResult):
            field = "result" if number == 0 else f"others[{number - 1}]"
            raise TypeError(f"{field}: a SimulationResult, got {type(run).__name__}")
        if len(run.t) == 0:
            raise ConfigError("result: the run has no samples to show", "result")
    from bokeh.embed import file_html
    from bokeh.resources import INLINE

    document = _document(results, _labels(results, labels), every, max_frames, follow)
    page = file_html(document, INLINE, title=document.title)
    if path is None:
        return page
    Path(path).write_text(page, encoding="utf-8")
    return Path(path)


def inline_html(result: SimulationResult) -> str:
    """The viewer for a notebook cell: the page in an ``iframe`` (its scripts kept apart from
    the notebook's), at most :data:`INLINE_MAX_FRAMES` frames."""
    page = to_html(result, max_frames=INLINE_MAX_FRAMES)
    assert isinstance(page, str)
    return f'<iframe srcdoc="{html.escape(page, quote=True)}" style="width:100%;height:900px;border:0"></iframe>'
