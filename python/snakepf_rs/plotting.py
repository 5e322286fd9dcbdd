"""Figures of a run, after the paper's figures 2–5, plus body snapshots and an animation.

Needs matplotlib (``pip install 'snakepf-rs[plot]'``). Each figure function writes its figure
to the path it is given and returns the path, or, given none, returns the matplotlib Figure
(for a notebook, or to draw more on it); ``fig=`` (and ``ax=`` for the one-panel figures) draws
on one's own. Nothing is shown on screen by the library (the Agg backend is used).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from snakepf_rs._api import SimulationResult, path_points
from snakepf_rs._snakepf_rs import Robot

PathLike = Union[str, "os.PathLike[str]"]


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("snakepf_rs.plotting needs matplotlib: pip install 'snakepf-rs[plot]'") from error
    return plt


def robot_of(scenario: Dict[str, Any]) -> Robot:
    """The robot of a scenario on its initial ground (drawing needs only its geometry)."""
    robot = dict(scenario["robot"])
    robot.pop("ground_changes", None)
    return Robot(**robot)


def _robot(result: SimulationResult) -> Robot:
    return robot_of(result.scenario)


def link_segments(robot: Robot, q: npt.ArrayLike, centres: Optional[npt.ArrayLike] = None) -> npt.NDArray[np.float64]:
    """The links of ``robot`` at ``q`` as segments, shape ``(N, 2, 2)``: ``[link, end, xy]``,
    tail first (the head is the last link; ``[-1, 1]`` is the head's tip). ``centres``: the
    link centres if already known (``(N, 2)``), else from :meth:`Robot.link_positions`."""
    theta = robot.link_angles(q)
    middle = robot.link_positions(q) if centres is None else np.asarray(centres, dtype=float)
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=1) * robot.half_length
    return np.stack([middle - direction, middle + direction], axis=1)


def link_angles(result: SimulationResult) -> npt.NDArray[np.float64]:
    """Absolute link angles ``θ`` (tail first), shape ``(T, N)``, from the library's
    kinematics (:meth:`Robot.link_angles`)."""
    robot = _robot(result)
    return np.array([robot.link_angles(q) for q in result.q]).reshape(len(result.t), result.n_links)


def body_segments(result: SimulationResult, index: int) -> npt.NDArray[np.float64]:
    """The links at sample ``index`` as segments, shape ``(N, 2, 2)``: ``[link, end, xy]``,
    tail first (the head is the last link; ``[-1, 1]`` is the head's tip)."""
    # The centres were computed by the library's kinematics with the run.
    return link_segments(_robot(result), result.q[index], result.link_positions[index])


def _window(t: npt.NDArray[np.float64], paper_end: float, settled: Optional[float]) -> npt.NDArray[np.bool_]:
    """The samples up to the paper's window end, or, when the run settles later than that or
    is shorter, up to about twice the settling time (and never past the run)."""
    end = paper_end
    if settled is not None and settled > 0.5 * paper_end:
        end = 2.0 * settled
    return t <= min(end, float(t[-1]))


def _settling(result: SimulationResult, key: str) -> Optional[float]:
    value = result.summary().get(key)
    return None if value is None else float(value)


#: What a figure function returns: the path it wrote, or the Figure when given no path.
Drawn = Union[Path, Any]


def _axes(fig: Any, ax: Any, rows: int, figsize: Sequence[float], sharex: bool = False) -> Tuple[Any, List[Any], bool]:
    """The figure and its ``rows`` axes to draw into: ``ax`` (one-axis figures), or new axes on
    ``fig``, or a new figure; and whether the figure is ours (then saving closes it)."""
    if ax is not None:  # the one-axis figures only take it
        return ax.figure, [ax], False
    if fig is None:
        fig, created = _pyplot().figure(figsize=figsize), True
    else:
        created = False
    axes = fig.subplots(rows, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, list(axes), created


def _finish(fig: Any, path: Optional[PathLike], created: bool) -> Drawn:
    """With ``path``: writes the figure there (closing it if it is ours) and returns the path;
    without: returns the Figure, for a notebook or further drawing."""
    fig.tight_layout()
    if path is None:
        return fig
    fig.savefig(Path(path), dpi=120)
    if created:
        _pyplot().close(fig)
    return Path(path)


#: The gait periods that :func:`compensator_figure`'s zoom shows.
ZOOM_PERIODS = 3
#: A run longer than this many gait periods gets the zoom beside the whole run.
ZOOM_AFTER_PERIODS = 10


def gait_period(scenario: Dict[str, Any]) -> float:
    """One period of the scenario's gait, ``2π/ω``, s."""
    return 2.0 * np.pi / float(scenario["controller"]["gait"]["frequency"])


def compensator_figure(result: SimulationResult, path: Optional[PathLike] = None, *, fig: Any = None) -> Drawn:
    """Figure 2: the compensator states ``φ_o`` and ``φ̇_o``. A run longer than
    :data:`ZOOM_AFTER_PERIODS` gait periods shows, beside the whole run, its last
    :data:`ZOOM_PERIODS` periods, where the gait is seen (over a long run the lines of the
    oscillation merge into a band). Written to ``path`` (its path returned), or returned as a
    Figure when no path is given; ``fig``: draw on this figure."""
    period = gait_period(result.scenario)
    t = result.t
    zoom = len(t) > 1 and float(t[-1] - t[0]) > ZOOM_AFTER_PERIODS * period
    created = fig is None
    if created:
        fig = _pyplot().figure(figsize=(11, 5) if zoom else (7, 5))
    grid = fig.subplots(2, 2 if zoom else 1, sharex="col", squeeze=False, gridspec_kw={"width_ratios": [2, 1]} if zoom else None)
    columns = [(grid[:, 0], np.ones(len(t), dtype=bool))]
    if zoom:
        columns.append((grid[:, 1], t >= float(t[-1]) - ZOOM_PERIODS * period))
    for (top, bottom), shown in columns:
        top.plot(t[shown], result.phi_o[shown], lw=0.8)
        top.set_ylabel(r"$\phi_o$ [rad]")
        bottom.plot(t[shown], result.phi_o_dot[shown], lw=0.8, color="tab:orange")
        bottom.set_ylabel(r"$\dot\phi_o$ [rad/s]")
        bottom.set_xlabel("Time [s]")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    grid[0, 0].set_title("Dynamic compensator states (paper fig. 2)")
    if zoom:
        grid[0, 1].set_title(f"the last {ZOOM_PERIODS} gait periods ({ZOOM_PERIODS * period:.1f} s)")
    return _finish(fig, path, created)


def joints_figure(result: SimulationResult, path: Optional[PathLike] = None, *, fig: Any = None) -> Drawn:
    """Figure 3: joint angles over the first 18 s and joint errors over the first 5 s (the
    paper's windows), longer when the joints settle later. ``path``, ``fig`` and the return
    value as for :func:`compensator_figure`."""
    fig, axes, created = _axes(fig, None, 2, (7, 6))
    settled = _settling(result, "joint_settling_time")
    early = _window(result.t, 18.0, settled)
    for i in range(result.n_links - 1):
        axes[0].plot(result.t[early], result.q[early, i], lw=1, label=rf"$\phi_{i + 1}$")
    axes[0].set_ylabel(r"$\phi_i$ [rad]")
    axes[0].set_xlabel("Time [s]")
    axes[0].legend(loc="upper right", ncol=min(4, result.n_links - 1))
    axes[0].set_title("Joint angles and joint tracking errors (paper fig. 3)")
    first = _window(result.t, 5.0, settled)
    for i in range(result.n_links - 1):
        axes[1].plot(result.t[first], result.joint_errors[first, i], lw=1, label=rf"$\tilde\phi_{i + 1}$")
    axes[1].set_ylabel(r"$\tilde\phi_i$ [rad]")
    axes[1].set_xlabel("Time [s]")
    axes[1].legend(loc="upper right", ncol=min(4, result.n_links - 1))
    for ax in axes:
        ax.grid(alpha=0.3)
    return _finish(fig, path, created)


def head_error_figure(
    result: SimulationResult, path: Optional[PathLike] = None, *, fig: Any = None, ax: Any = None
) -> Drawn:
    """Figure 4: the head-angle error ``θ̃`` over the first 15 s (the paper's window), longer
    when the head settles later. ``path``, ``fig`` and the return value as for
    :func:`compensator_figure`; ``ax``: draw into these axes."""
    fig, (ax,), created = _axes(fig, ax, 1, (7, 3.5))
    early = _window(result.t, 15.0, _settling(result, "head_settling_time"))
    ax.plot(result.t[early], result.head_error[early], lw=1)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel(r"$\tilde\theta$ [rad]")
    ax.set_title("Head-angle tracking error (paper fig. 4)")
    ax.grid(alpha=0.3)
    return _finish(fig, path, created)


def desired_path_points(result: SimulationResult) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]:
    """The path the robot was to follow, as points ``(2000, 2)`` from the library's geometry
    (arcs included): a closed path once round, a line or an open route over the stretch the
    robot covered (and the whole route); and the route's waypoints ``(W, 2)`` (``None`` for
    a path without waypoints). The figures and the HTML viewer draw it."""
    path = result.scenario["controller"]["guidance"]["path"]
    summary = result.summary()
    along = result.along_track
    lap = summary.get("lap_length")
    if lap is not None:
        start, end = 0.0, float(lap)
    else:
        start = min(0.0, float(along.min())) - 0.5
        end = max(float(summary.get("route_length") or 0.0), float(along.max())) + 0.5
    points = path_points(result.scenario, np.linspace(start, end, 2000))
    waypoints = np.asarray(path["waypoints"]["points"], dtype=float) if "waypoints" in path else None
    return points, waypoints


def _desired_path(result: SimulationResult, ax: Any) -> None:
    """Draws :func:`desired_path_points` on ``ax``, the waypoints marked."""
    points, waypoints = desired_path_points(result)
    ax.plot(points[:, 0], points[:, 1], "k--", lw=1, label="desired path")
    if waypoints is not None:
        ax.plot(waypoints[:, 0], waypoints[:, 1], "s", color="0.4", ms=4, label="waypoints")


def draw_obstacles(scenario: Dict[str, Any], ax: Any, **style: Any) -> int:
    """Draws the obstacles of ``scenario``'s ``world`` section on ``ax``: pegs as grey discs,
    walls as thick grey lines (``style`` overrides the colour, ``color=...``). Returns how many
    it drew (0 for a scenario without a world)."""
    plt = _pyplot()
    colour = style.pop("color", "0.6")
    obstacles = (scenario.get("world") or {}).get("obstacles", [])
    for number, obstacle in enumerate(obstacles):
        label = "obstacles" if number == 0 else None
        if "circle" in obstacle:
            centre, radius = obstacle["circle"]["center"], obstacle["circle"]["radius"]
            ax.add_patch(plt.Circle(centre, radius, color=colour, zorder=0, label=label, **style))
        else:
            ends = np.array([obstacle["segment"]["from"], obstacle["segment"]["to"]], dtype=float)
            ax.plot(ends[:, 0], ends[:, 1], color=colour, lw=3, zorder=0, label=label, **style)
    return len(obstacles)


def path_figure(
    result: SimulationResult, path: Optional[PathLike] = None, snapshots: int = 0, *, fig: Any = None, ax: Any = None
) -> Drawn:
    """Figure 5: the robot's CM against the desired path; with ``snapshots > 0``, the body is
    drawn at that many instants along the way. ``path``, ``fig``, ``ax`` and the return value
    as for :func:`head_error_figure`."""
    plt = _pyplot()
    fig, (ax,), created = _axes(fig, ax, 1, (9, 4.5))
    _desired_path(result, ax)
    among_obstacles = draw_obstacles(result.scenario, ax) > 0
    if among_obstacles:
        # Walls and rows of pegs reach far beyond the run: the view is the robot's, with two
        # link lengths around it (and the axes box takes the view's proportions).
        points = result.link_positions.reshape(-1, 2)
        margin = 4.0 * float(result.scenario["robot"]["half_length"])
        ax.set_xlim(points[:, 0].min() - margin, points[:, 0].max() + margin)
        ax.set_ylim(points[:, 1].min() - margin, points[:, 1].max() + margin)
    ax.plot(result.q[:, -2], result.q[:, -1], lw=1, label="centre of mass")
    if snapshots > 0:
        # On a closed path, the first lap (later laps would draw over it).
        lap = result.summary().get("lap_length")
        last = len(result.t) - 1
        if lap is not None:
            last = int(np.searchsorted(result.along_track - result.along_track[0], float(lap)))
            last = min(last, len(result.t) - 1)
        indices = np.linspace(0, last, snapshots).astype(int)
        colours = plt.cm.viridis(np.linspace(0, 1, snapshots))
        for number, (colour, index) in enumerate(zip(colours, indices)):
            segments = body_segments(result, int(index))
            for (a, b) in segments:
                ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=2.5, solid_capstyle="round")
            head = segments[-1, 1]
            ax.plot(*head, marker="o", color=colour, ms=5, mec="k", mew=0.6, label="head" if number == 0 else None)
            ax.annotate(f"{result.t[index]:.0f} s", head, fontsize=7)
    ax.set_xlabel(r"$p_x$ [m]")
    ax.set_ylabel(r"$p_y$ [m]")
    ax.set_aspect("equal", adjustable="box" if among_obstacles else "datalim")
    ax.legend(loc="lower right")
    title = "Robot body along its path" if snapshots else "Centre of mass and desired path (paper fig. 5)"
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return _finish(fig, path, created)


def paper_figures(result: SimulationResult, outdir: PathLike) -> List[Path]:
    """Writes the paper's figures 2–5 and a snapshot figure into ``outdir``; returns the paths."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    return [
        compensator_figure(result, out / "fig2_compensator.png"),
        joints_figure(result, out / "fig3_joints.png"),
        head_error_figure(result, out / "fig4_head_error.png"),
        path_figure(result, out / "fig5_path.png"),
        path_figure(result, out / "snapshots.png", snapshots=8),
    ]


#: The fraction of a gait period the body advances from one animation frame to the next.
PHASE_PER_FRAME = 1.0 / 8.0


def animation_times(result: SimulationResult, frames: int, window: Optional[Sequence[float]] = None) -> npt.NDArray[np.float64]:
    """The times :func:`animate` draws: ``frames`` instants from the start of ``window`` (default
    the whole run), spaced by a whole number of gait periods plus :data:`PHASE_PER_FRAME` of
    one, the largest such spacing that fits the window (or the even spacing, when that is
    shorter than an eighth of a period). Frames an arbitrary interval apart would alias the
    gait (at a whole number of periods the body would look frozen, just short of one it would
    undulate backwards); these advance the gait an eighth per frame, so the body is seen
    undulating as it does, while the frames still cover the run."""
    t0, t1 = (float(result.t[0]), float(result.t[-1])) if window is None else (float(window[0]), float(window[1]))
    if frames < 2:
        return np.array([t0])
    even = (t1 - t0) / (frames - 1)
    period = gait_period(result.scenario)
    step = PHASE_PER_FRAME * period
    if even > step:
        step += np.floor((even - step) / period) * period
    else:
        step = even
    return t0 + step * np.arange(frames)


def follow_view(result: SimulationResult, index: int) -> Tuple[Tuple[float, float], Tuple[float, float]]:
    """The ``(x, y)`` limits of :func:`animate`'s view at sample ``index``: a square of four
    body lengths (at least 1 m) centred on the robot's centre of mass."""
    robot = result.scenario["robot"]
    half = max(4.0 * robot["n_links"] * robot["half_length"], 0.5)
    x, y = float(result.q[index, -2]), float(result.q[index, -1])
    return (x - half, x + half), (y - half, y + half)


def animate(
    result: SimulationResult,
    path: PathLike,
    frames: int = 120,
    fps: int = 15,
    window: Optional[Sequence[float]] = None,
    follow: bool = True,
) -> Path:
    """An animated GIF of the body moving along the path: ``frames`` frames over the run, or
    over ``window = (t0, t1)`` seconds, at the times of :func:`animation_times` (which never
    alias the gait). ``follow``: the view follows the robot (:func:`follow_view`); otherwise it
    shows the whole run. Uses matplotlib's Pillow writer."""
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    times = animation_times(result, frames, window)
    indices = np.searchsorted(result.t, times - 1e-9).clip(0, len(result.t) - 1)
    fig, ax = plt.subplots(figsize=(6, 6) if follow else (8, 4))
    _desired_path(result, ax)
    draw_obstacles(result.scenario, ax)
    ax.plot(result.q[:, -2], result.q[:, -1], lw=0.6, color="0.6")
    (body,) = ax.plot([], [], "o-", color="tab:green", lw=3, ms=3)
    (head,) = ax.plot([], [], "o", color="tab:red", ms=6, label="head")
    label = ax.text(0.02, 0.92, "", transform=ax.transAxes)
    ax.set_aspect("equal", adjustable="box" if follow else "datalim")
    ax.set_xlabel(r"$x$ [m]")
    ax.set_ylabel(r"$y$ [m]")

    def draw(frame: int) -> Any:
        index = int(indices[frame])
        segments = body_segments(result, index)
        points = np.vstack([segments[:, 0, :], segments[-1:, 1, :]])
        body.set_data(points[:, 0], points[:, 1])
        head.set_data([points[-1, 0]], [points[-1, 1]])
        label.set_text(f"t = {result.t[index]:.1f} s")
        if follow:
            xlim, ylim = follow_view(result, index)
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
        return body, head, label

    # A view that moves redraws the axes: no blitting then.
    animation = FuncAnimation(fig, draw, frames=len(indices), blit=not follow)
    target = Path(path)
    animation.save(target, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return target
