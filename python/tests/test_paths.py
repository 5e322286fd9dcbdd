"""Paths from Python: presets, the path's geometry, the controller's state on a path, the new
result series and summary entries, errors naming the field, the CLI presets and figures."""

from __future__ import annotations

import copy
import json
import pickle
import re
import subprocess
import sys

import numpy as np
import pytest

import snakepf_rs as sp


def short(name: str, duration: float) -> dict:
    scenario = sp.preset_scenario(name)
    scenario["simulation"]["duration"] = duration
    return scenario


def test_presets_are_complete_valid_scenarios() -> None:
    assert sp.PRESETS == ("paper", "circle", "circuit", "swimming", "pegs", "channel")
    assert sp.preset_scenario("paper") == sp.paper_scenario()
    circle = sp.preset_scenario("circle")
    assert circle == sp.validate_scenario(circle)
    assert circle["controller"]["guidance"]["path"] == {"circle": {"center": [0.0, 5.0], "radius": 3.0, "clockwise": False}}
    assert circle["controller"]["guidance"]["course_preview"] == pytest.approx(0.3)
    circuit = sp.preset_scenario("circuit", n_links=6)
    route = circuit["controller"]["guidance"]["path"]["waypoints"]
    assert route["closed"] and route["corner_radius"] == 1.0 and len(route["points"]) == 4
    assert circuit["robot"]["n_links"] == 6
    with pytest.raises(sp.ConfigError, match="unknown preset") as error:
        sp.preset_scenario("square")
    assert error.value.field == "name"


def test_path_points_lie_on_the_path() -> None:
    circle = sp.preset_scenario("circle")
    along = np.linspace(0.0, 2 * np.pi * 3.0, 50)
    points = sp.path_points(circle, along)
    assert points.shape == (50, 2)
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1] - 5.0), 3.0, atol=1e-12)
    # Along-track 0 is the east point; counter-clockwise, a quarter lap later the north point.
    np.testing.assert_allclose(sp.path_points(circle, [0.0, 1.5 * np.pi]), [[3.0, 5.0], [0.0, 8.0]], atol=1e-12)
    circuit = sp.preset_scenario("circuit")
    lap = 2 * (4.0 + 2.0) + 2 * np.pi
    # The circuit starts at the end of the arc at (0, 0): (1, 0); its first leg is 4 m long,
    # then a quarter circle of radius 1 about (5, 1).
    np.testing.assert_allclose(
        sp.path_points(circuit, [0.0, 4.0, 4.0 + np.pi / 2, lap, -1.0]),
        # 1 m before the lap's end: on the arc about (1, 1), pi/2 - 1 rad after its start (0, 1).
        [[1.0, 0.0], [5.0, 0.0], [6.0, 1.0], [1.0, 0.0], [1.0 - np.sin(1.0), 1.0 - np.cos(1.0)]],
        atol=1e-12,
    )
    with pytest.raises(sp.ConfigError) as error:
        sp.path_points(circuit, [np.nan])
    assert error.value.field == "along_track"


def test_a_run_round_the_circuit_reports_legs_and_laps() -> None:
    result = sp.simulate(short("circuit", 400.0))
    assert set(np.unique(result.leg)) <= {0.0, 1.0, 2.0, 3.0} and result.leg[-1] >= 1.0
    assert np.all(result.los_integral == 0.0)
    # The projection moves on continuously (50 ms between samples, about 1 mm).
    assert np.abs(np.diff(result.along_track)).max() < 0.01
    summary = result.summary()
    assert summary["lap_length"] == pytest.approx(2 * (4.0 + 2.0) + 2 * np.pi)
    assert summary["laps"] == 0 and summary["route_length"] is None
    assert summary["path_entry_time"] is not None and summary["rms_cross_track_after_entry"] < 0.05
    assert 0.01 < summary["mean_along_track_speed"] < 0.03
    assert "laps completed" in result.summary_table and "mean speed along the path" in result.summary_table


def test_an_open_route_reports_its_last_waypoint() -> None:
    scenario = sp.paper_scenario()
    scenario["initial"]["q"] = [0.0] * 6
    scenario["controller"]["guidance"]["path"] = {"waypoints": {"points": [[0, 0], [3, 0], [3, 2]], "corner_radius": 0.5}}
    scenario["simulation"]["duration"] = 300.0
    summary = sp.simulate(scenario).summary()
    assert summary["route_length"] == pytest.approx(3.0 + 2.0 - 2 * 0.5 + 0.5 * np.pi / 2)
    assert summary["last_waypoint_time"] is not None and 150.0 < summary["last_waypoint_time"] < 300.0
    assert summary["laps"] is None


def test_integral_los_is_state_in_the_results_and_the_controller() -> None:
    scenario = short("circle", 60.0)
    scenario["controller"]["guidance"]["integral_gain"] = 0.05
    result = sp.simulate(scenario)
    # Outside the circle (e < 0) the integral runs negative.
    assert result.los_integral[0] == 0.0 and result.los_integral[-1] < -1.0

    controller = sp.Controller(scenario)
    assert controller.progress is None and controller.los_integral == 0.0
    q, qd = result.q[100], result.qd[100]
    out = controller.step_diagnostics(5.0, q, qd, dt=0.01)
    assert out["los_integral"] == 0.0 and out["los_integral_rate"] < 0.0
    assert controller.los_integral == pytest.approx(0.01 * out["los_integral_rate"])
    progress = controller.progress
    assert progress is not None and progress["leg"] == 0 and progress["along_track"] == out["along_track"]
    assert out["curvature"] == pytest.approx(1 / 3.0)
    # Pickled and copied with its whole state.
    clones = (pickle.loads(pickle.dumps(controller)), copy.deepcopy(controller))
    for clone in clones:
        assert clone.progress == controller.progress and clone.los_integral == controller.los_integral
    # The clones step as the original does (here, from the same state).
    expected = controller.step(5.01, q, qd)
    for clone in clones:
        np.testing.assert_array_equal(clone.step(5.01, q, qd), expected)
    # A pickle of an earlier version held only the compensator.
    restored = sp.Controller(scenario)
    restored.__setstate__((0.1, -0.2))
    assert restored.compensator == (0.1, -0.2) and restored.progress is None
    controller.reset()
    assert controller.progress is None and controller.los_integral == 0.0


def test_results_saved_before_paths_load(tmp_path) -> None:
    result = sp.simulate(short("paper", 2.0))
    path = tmp_path / "new.npz"
    result.to_npz(path)
    with np.load(path) as data:
        older = {k: data[k] for k in data.files if k not in ("leg", "los_integral")}
    np.savez(tmp_path / "old.npz", **older)
    loaded = sp.SimulationResult.load(tmp_path / "old.npz")
    np.testing.assert_array_equal(loaded.leg, np.zeros_like(result.t))
    np.testing.assert_array_equal(loaded.q, result.q)


@pytest.mark.parametrize(
    "path, field, message",
    [
        ({"waypoints": {"points": [[0, 0]]}}, "controller.guidance.path.waypoints.points", "at least 2"),
        ({"waypoints": {"points": [[0, 0], [1, 0], [1, 0]]}}, "controller.guidance.path.waypoints.points[2]", "repeats"),
        (
            {"waypoints": {"points": [[0, 0], [2, 0], [2, 2], [0, 2]], "corner_radius": 1.5, "closed": True}},
            "controller.guidance.path.waypoints.corner_radius",
            "largest corner radius that fits every leg is 1",
        ),
        ({"circle": {"center": [0, 0], "radius": -1.0}}, "controller.guidance.path.circle.radius", "> 0"),
        ({"circle": {"center": [0, 0]}}, "controller.guidance.path", "radius"),
        ({"waypoints": {"points": [[0, 0]] * 65}}, "controller.guidance.path", "at most 64"),
    ],
)
def test_invalid_paths_name_the_field(path, field, message) -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["guidance"]["path"] = path
    with pytest.raises(sp.ConfigError, match=message) as error:
        sp.validate_scenario(scenario)
    assert error.value.field.startswith(field)


def test_cli_runs_a_preset_and_draws_its_route(tmp_path) -> None:
    done = subprocess.run([sys.executable, "-m", "snakepf_rs", "scenario", "circuit", "--format", "json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == sp.preset_scenario("circuit")
    out = tmp_path / "circle"
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "run", "circle", "--out", str(out), "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "the circle preset" in done.stdout
    assert re.search(r"laps completed\s+1\n", done.stdout), done.stdout
    for name in ("fig5_path.png", "snapshots.png"):
        assert (out / name).stat().st_size > 10_000


def test_the_schema_describes_every_path() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(sp.scenario_schema())
    for name in sp.PRESETS:
        assert list(validator.iter_errors(sp.preset_scenario(name))) == []
    scenario = sp.paper_scenario()
    scenario["controller"]["guidance"]["path"] = {"waypoints": {"points": [[0, 0], [1, 0]], "corner": 1}}
    assert list(validator.iter_errors(scenario))
