"""Whole runs from Python: the same numbers as the Rust core, the GIL released, determinism."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs._api import SERIES

ROOT = Path(__file__).resolve().parents[2]


def rust_paper_summary() -> str:
    """What `cargo run --release --example paper` prints (the binary if the test command built
    it, else through cargo)."""
    binary = os.environ.get("SNAKEPF_PAPER_EXAMPLE")
    command = [binary] if binary else ["cargo", "run", "--quiet", "--release", "--example", "paper"]
    try:
        return subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    except FileNotFoundError:
        pytest.skip("neither the example binary nor cargo is available")


def test_paper_summary_is_what_the_rust_example_prints() -> None:
    result = sp.simulate(sp.paper_scenario())
    assert result.summary_table in rust_paper_summary()
    summary = result.summary()
    assert summary["joint_settling_time"] < 5.0
    assert summary["head_settling_time"] < 10.0
    assert summary["path_settling_time"] < 900.0
    assert abs(summary["final_cross_track"]) < 0.05
    assert summary["forward_speed"] > 0.01
    assert -1.0 < summary["phi_o_range"][0] < summary["phi_o_range"][1] < 1.0


def test_result_arrays_have_the_documented_shapes(short_paper) -> None:
    result = sp.simulate(short_paper)
    t = len(result.t)
    assert t == 401 and result.t[-1] == 20.0
    n = result.n_links
    for name, shape in {
        "q": (t, n + 2),
        "qd": (t, n + 2),
        "torques": (t, n - 1),
        "joint_errors": (t, n - 1),
        "joint_references": (t, n - 1),
        "joint_surfaces": (t, n - 1),
        "link_positions": (t, n, 2),
    }.items():
        assert getattr(result, name).shape == shape, name
    for name in ("phi_o", "phi_o_dot", "head_error", "theta_ref", "cross_track", "along_track", "beta_sum"):
        assert getattr(result, name).shape == (t,), name
    assert np.allclose(result.cross_track, result.q[:, -1])  # the path is the x-axis
    assert np.allclose(result.theta_ref, -np.arctan(result.q[:, -1] / 3.0))
    robot = sp.Robot(**short_paper["robot"])
    assert np.allclose(result.link_positions[123], robot.link_positions(result.q[123]))


def test_python_controller_step_reproduces_the_sampled_simulation(short_paper) -> None:
    scenario = short_paper
    scenario["simulation"]["duration"] = 2.0
    scenario["simulation"]["output_interval"] = 0.01
    scenario["simulation"]["control"] = {"sampled": {"period": 0.01}}
    result = sp.simulate(scenario)
    controller = sp.Controller(scenario)
    assert controller.period == 0.01
    robot = sp.Robot(**scenario["robot"])
    q, qd = np.array(scenario["initial"]["q"]), np.array(scenario["initial"]["qd"])
    for k, t in enumerate(result.t[:-1]):
        assert np.allclose(q, result.q[k], atol=1e-12)
        torques = controller.step(t, q, qd)
        assert np.allclose(torques, result.torques[k], atol=1e-12)
        for _ in range(10):
            q, qd = robot_step(robot, q, qd, torques)
    assert controller.compensator[0] == pytest.approx(result.phi_o[-1], abs=1e-12)


def test_the_result_and_the_step_diagnostics_read_one_table_of_series(short_paper) -> None:
    """The core's table names the result's fields, in order, and the key of each control
    output in a step's diagnostics: at every control instant of a sampled run, the diagnostics
    under that key are the result's series."""
    import dataclasses

    fields = [f.name for f in dataclasses.fields(sp.SimulationResult)]
    assert tuple(fields[: len(SERIES)]) == SERIES
    assert set(fields[len(SERIES):]) == {"scenario", "summary_json", "summary_table", "wall_time"}
    scenario = short_paper
    scenario["simulation"].update(duration=0.2, output_interval=0.01, control={"sampled": {"period": 0.01}})
    scenario["controller"]["guidance"]["integral_gain"] = 0.05
    # The estimator too: a digital controller's estimate is the sampled run's.
    scenario["controller"]["adaptation"] = "friction"
    result = sp.simulate(scenario)
    controller = sp.Controller(scenario)
    keyed = [(name, key) for name, _, _, key in sp._snakepf_rs.SERIES if key is not None]
    assert len(keyed) == 17
    for k, t in enumerate(result.t[:-1]):
        diagnostics = controller.step_diagnostics(t, result.q[k], result.qd[k])
        for name, key in keyed:
            series = getattr(result, name)[k]
            assert np.allclose(np.asarray(diagnostics[key], dtype=float), series, rtol=0, atol=1e-12), (name, t)


def robot_step(robot, q, qd, torques):
    return sp.step(robot, q, qd, torques, 1e-3)


def test_controller_diagnostics_and_reset(short_paper) -> None:
    controller = sp.Controller(short_paper)
    q, qd = short_paper["initial"]["q"], short_paper["initial"]["qd"]
    diagnostics = controller.step_diagnostics(0.0, q, qd, dt=0.0)
    assert diagnostics["head_error"] == pytest.approx(np.arctan(5.0 / 3.0))
    assert diagnostics["cross_track"] == -5.0
    assert diagnostics["torques"].shape == (3,)
    assert np.array_equal(controller.step(0.0, q, qd, dt=0.0), diagnostics["torques"])
    controller.step(0.0, q, qd, dt=0.1)
    assert controller.compensator != (0.0, 0.0)
    controller.reset()
    assert controller.compensator == (0.0, 0.0)


def test_simulate_releases_the_gil() -> None:
    # A Python thread keeps appending timestamps while the main thread runs a long simulation.
    # Were the GIL held by the Rust loop, the ticker would stall for the whole run.
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 300.0
    stamps: list = []
    stop = threading.Event()

    def tick() -> None:
        while not stop.is_set():
            stamps.append(time.perf_counter())

    ticker = threading.Thread(target=tick)
    ticker.start()
    time.sleep(0.01)
    started = time.perf_counter()
    sp.simulate(scenario)
    finished = time.perf_counter()
    stop.set()
    ticker.join()
    inside = [s for s in stamps if started <= s <= finished]
    gaps = np.diff([started, *inside, finished])
    assert gaps.max() < 0.5 * (finished - started), f"ticker stalled for {gaps.max():.3f} s of {finished - started:.3f} s"


def test_threads_give_the_sequential_results(short_paper) -> None:
    expected = sp.simulate(short_paper)
    results = {}

    def work(key: int) -> None:
        results[key] = sp.simulate(short_paper)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(results) == 4
    for result in results.values():
        assert np.array_equal(result.q, expected.q)
        assert result.summary() == expected.summary()


def test_scenarios_and_results_pickle(short_paper) -> None:
    result = sp.simulate(short_paper)
    clone = pickle.loads(pickle.dumps(result))
    assert np.array_equal(clone.q, result.q) and clone.summary() == result.summary()
    assert pickle.loads(pickle.dumps(short_paper)) == short_paper
    error = sp.ConfigError("bad", "robot.link_mass")
    assert pickle.loads(pickle.dumps(error)).field == "robot.link_mass"


def test_scenario_files_round_trip(tmp_path, short_paper) -> None:
    for name in ("run.toml", "run.json"):
        sp.save_scenario(short_paper, tmp_path / name)
        assert sp.load_scenario(tmp_path / name) == sp.validate_scenario(short_paper)
    text = sp.scenario_to_toml(short_paper)
    assert "[controller.gait]" in text
    assert json.loads(json.dumps(sp.paper_scenario(7)))["robot"]["n_links"] == 7


@pytest.mark.parametrize("n", [2, 7, 20])
def test_other_sizes_run(n: int) -> None:
    scenario = sp.paper_scenario(n)
    scenario["simulation"]["duration"] = 2.0
    result = sp.simulate(scenario)
    assert result.q.shape == (41, n + 2)
    assert np.isfinite(result.q).all()


def test_threads_stepping_controllers_and_simulating_agree_with_sequential_runs(short_paper) -> None:
    rng = np.random.default_rng(9)
    states = [(rng.uniform(-0.5, 0.5, 6), rng.uniform(-0.5, 0.5, 6)) for _ in range(500)]

    def control_run() -> np.ndarray:
        controller = sp.Controller(short_paper)
        return np.array([controller.step(0.001 * k, q, qd) for k, (q, qd) in enumerate(states)])

    expected_torques = control_run()
    expected_run = sp.simulate(short_paper)
    outputs: dict = {}

    def work(key: int) -> None:
        outputs[key] = control_run() if key % 2 else sp.simulate(short_paper)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(outputs) == 8
    for key, value in outputs.items():
        if key % 2:
            assert np.array_equal(value, expected_torques)
        else:
            assert np.array_equal(value.q, expected_run.q)
