"""The scenario and the API as a product: defaults, spellings, the schema, errors that name the
real field, overflow, runs that can be stopped and report progress, pickling, results on disk."""

from __future__ import annotations

import copy
import json
import math
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs import plotting

ROBOT = {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ct": 2.0, "cn": 20.0}


# --- defaults and spellings -------------------------------------------------------------------


def test_a_robot_alone_is_the_papers_scenario() -> None:
    assert sp.validate_scenario({"robot": dict(ROBOT)}) == sp.validate_scenario(sp.paper_scenario())
    short = sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 20}})
    assert short.t[-1] == 20.0
    reference = sp.paper_scenario()
    reference["simulation"]["duration"] = 20.0
    assert np.array_equal(short.q, sp.simulate(reference).q), "same numbers as the full document"
    # The result carries the complete scenario.
    assert short.scenario["controller"]["gait"] == reference["controller"]["gait"]


def test_validate_fills_every_default() -> None:
    complete = sp.validate_scenario({"robot": dict(ROBOT), "controller": {"head_control": {"lambda": 2.0}}})
    assert complete["controller"]["head_control"] == {"lambda": 2.0, "gamma_theta": 10.0, "min_beta_sum": 1e-6}
    assert complete["initial"]["q"] == [0.0, 0.0, 0.0, 0.0, 0.0, -5.0]
    assert set(complete["simulation"]) == {"duration", "output_interval", "integrator", "control", "limits"}


def test_variants_may_be_written_as_bare_names() -> None:
    scenario = {"robot": dict(ROBOT), "controller": {"switching": "saturation"}, "simulation": {"control": "sampled"}}
    complete = sp.validate_scenario(scenario)
    assert complete["controller"]["switching"] == {"saturation": {"boundary_layer": 0.05}}
    assert complete["simulation"]["control"] == {"sampled": {"period": 0.001}}
    assert sp.validate_scenario({"robot": dict(ROBOT), "simulation": {"integrator": "rk4"}})["simulation"]["integrator"] == {"rk4": {"step": 0.001}}


def test_numpy_values_are_taken_anywhere() -> None:
    scenario = sp.paper_scenario()
    scenario["robot"]["n_links"] = np.int64(4)
    scenario["robot"]["link_mass"] = np.float32(0.5)
    scenario["initial"]["q"] = np.zeros(6)
    scenario["initial"]["q"][5] = -5.0
    scenario["controller"]["joint_control"]["gamma"] = np.full(3, 15, dtype=np.int32)
    scenario["controller"]["guidance"]["path"]["straight"]["to"] = np.array([1.0, 0.0], dtype=np.float32)
    complete = sp.validate_scenario(scenario)
    assert complete == sp.validate_scenario(sp.paper_scenario())
    sp.Controller(scenario)
    scenario["initial"]["q"] = np.zeros((2, 3))
    with pytest.raises(sp.ConfigError) as info:
        sp.validate_scenario(scenario)
    assert info.value.field == "initial.q[0]"


def test_sign_switching_with_the_adaptive_integrator_is_refused_with_the_reason() -> None:
    scenario = {"robot": dict(ROBOT), "simulation": {"integrator": "dormand_prince", "duration": 1.0}}
    with pytest.raises(sp.ConfigError, match="discontinuous `sign`") as info:
        sp.simulate(scenario)
    assert info.value.field == "simulation.integrator"
    scenario["controller"] = {"switching": "tanh"}
    assert sp.simulate(scenario).t[-1] == 1.0


# --- the schema -------------------------------------------------------------------------------


def test_the_schema_accepts_every_complete_scenario_and_documents_every_field() -> None:
    schema = sp.scenario_schema()
    assert schema["required"] == ["robot"]
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for scenario in (
        sp.paper_scenario(),
        {"robot": dict(ROBOT)},
        {"robot": dict(ROBOT), "controller": {"switching": "saturation"}, "simulation": {"control": "sampled"}},
        sp.validate_scenario({"robot": dict(ROBOT), "simulation": {"integrator": "dormand_prince"}, "controller": {"switching": "tanh"}}),
    ):
        validator.validate(scenario)
    assert not validator.is_valid({"robot": dict(ROBOT), "controller": {"gait": {"amplitud": 1.0}}})
    assert not validator.is_valid({"controller": {}})

    def descriptions(node):
        if isinstance(node, dict):
            for key, value in node.items():
                if key == "oneOf":  # a tagged variant's table: its fields, not its tag
                    for variant in value:
                        for body in variant.get("properties", {}).values():
                            yield from descriptions(body)
                    continue
                if key == "properties":
                    for name, field in value.items():
                        yield name, field.get("description", "")
                yield from descriptions(value)
        elif isinstance(node, list):
            for value in node:
                yield from descriptions(value)

    fields = list(descriptions(schema))
    assert len(fields) > 30
    for name, description in fields:
        assert "default" in description.lower() or "required" in description.lower(), name
        assert "SPEC" not in description and "shared" not in description, name


def test_the_cli_prints_the_schema() -> None:
    done = subprocess.run([sys.executable, "-m", "snakepf_rs", "scenario", "schema"], capture_output=True, text=True, check=True)
    assert json.loads(done.stdout) == sp.scenario_schema()


def test_docs_scenario_md_is_in_the_repository() -> None:
    reference = Path(__file__).resolve().parents[2] / "docs" / "scenario.md"
    text = reference.read_text(encoding="utf-8")
    for field in sp.validate_scenario(sp.paper_scenario())["controller"]:
        assert f"`controller.{field}" in text


# --- errors that name the real thing ----------------------------------------------------------


def test_wrong_lengths_are_explained_in_the_users_terms() -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["joint_control"]["k"] = [2.0, 2.0]
    with pytest.raises(sp.ConfigError, match=r"expected 3 values, one per joint for N = 4, got 2") as info:
        sp.validate_scenario(scenario)
    assert info.value.field == "controller.joint_control.k"
    assert "line" not in str(info.value) and "column" not in str(info.value), "no JSON the user never wrote"


def test_toml_errors_give_the_line_and_column(tmp_path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(sp.scenario_to_toml(sp.paper_scenario()).replace("link_mass = 0.5", 'link_mass = "heavy"'))
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "heavy" in text)
    with pytest.raises(sp.ConfigError, match=rf"line {line}, column 13") as info:
        sp.load_scenario(path)
    assert info.value.field == "robot.link_mass"


@pytest.mark.parametrize("value", [-1, -(2**70), 2**70])
def test_out_of_range_integers_are_config_errors(value) -> None:
    with pytest.raises(sp.ConfigError) as info:
        sp.Robot(n_links=value)
    assert info.value.field == "robot.n_links"
    with pytest.raises(sp.ConfigError):
        sp.paper_scenario(value)
    with pytest.raises(sp.ConfigError) as info:
        sp.simulate_batch([sp.paper_scenario()], threads=value)
    assert info.value.field == "threads"
    scenario = sp.paper_scenario()
    scenario["robot"]["n_links"] = value
    with pytest.raises(sp.ConfigError) as info:
        sp.validate_scenario(scenario)
    assert info.value.field == "robot.n_links"


@pytest.mark.parametrize("value", [None, "4", 4.0])
def test_wrong_types_are_type_errors(value) -> None:
    with pytest.raises(TypeError):
        sp.Robot(n_links=value)
    with pytest.raises(TypeError):
        sp.paper_scenario(value)
    if value is not None:  # threads=None means one per core
        with pytest.raises(TypeError):
            sp.simulate_batch([sp.paper_scenario()], threads=value)


@pytest.mark.parametrize("value", [None, "0.5"])
def test_wrong_parameter_types_are_type_errors(value) -> None:
    with pytest.raises(TypeError):
        sp.Robot(link_mass=value)
    scenario = sp.paper_scenario()
    scenario["robot"]["link_mass"] = value
    # In a document, a wrong type is a schema error naming the field.
    with pytest.raises(sp.ConfigError) as info:
        sp.validate_scenario(scenario)
    assert info.value.field == "robot.link_mass"


def test_overflow_is_a_numerical_error_not_bad_input_or_nan() -> None:
    robot = sp.Robot()
    with pytest.raises(sp.NumericalError, match="overflowed") as info:
        robot.forward_dynamics(np.zeros(6), np.full(6, 1e200), np.zeros(3))
    assert not isinstance(info.value, ValueError) and isinstance(info.value, ArithmeticError)
    with pytest.raises(sp.NumericalError):
        robot.coriolis(np.zeros(6), np.full(6, 1e200))
    with pytest.raises(sp.NumericalError):
        robot.kinetic_energy(np.zeros(6), np.full(6, 1e200))
    scenario = sp.paper_scenario()
    scenario["controller"]["gait"]["frequency"] = 1e308
    with pytest.raises(sp.NumericalError, match="overflowed"):
        sp.Controller(scenario).step(1.0, np.zeros(6), np.zeros(6))


def test_rollout_detects_divergence_and_keeps_the_trajectory() -> None:
    robot = sp.Robot()
    q0 = [0.3, -0.2, 0.1, 0.5, 0.0, 0.0]
    huge = np.tile([1e150, 0.0, -1e150], (1000, 1))
    with pytest.raises(sp.SimulationError) as info:
        sp.rollout(robot, q0, np.zeros(6), huge, 1e-3)
    error = info.value
    qs, qds = error.result
    assert 0.0 < error.time <= 1.0
    assert qs.shape == qds.shape and qs.shape[1] == 6 and 1 <= len(qs) <= 1000
    assert np.all(np.isfinite(qs)) and np.array_equal(qs[0], q0)
    with pytest.raises(sp.SimulationError):
        sp.step(robot, q0, np.zeros(6), [1e200, 0.0, -1e200], 1e-3)


def test_rollout_takes_any_array_like() -> None:
    robot = sp.Robot()
    torques = [[0.1, 0.0, -0.1]] * 5
    reference = sp.rollout(robot, np.zeros(6), np.zeros(6), np.array(torques), 1e-3)
    for variant in (torques, np.array(torques, dtype=np.float32).astype(np.float64), [[0, 0, 0]] * 5):
        qs, _ = sp.rollout(robot, [0] * 6, (0.0,) * 6, variant, 1e-3)
        assert qs.shape == (6, 6)
    qs, qds = sp.rollout(robot, [0] * 6, [0] * 6, torques, 1e-3)
    assert np.array_equal(qs, reference[0]) and np.array_equal(qds, reference[1])
    with pytest.raises(sp.ConfigError, match=r"shape \(steps, 3\)") as info:
        sp.rollout(robot, [0] * 6, [0] * 6, [0.1, 0.0, -0.1], 1e-3)
    assert info.value.field == "torques"


def test_inverse_dynamics_and_joint_torques() -> None:
    robot = sp.Robot()
    q, qd, torques = np.array([0.3, -0.2, 0.1, 0.5, 1.0, 2.0]), np.array([0.1, 0.2, -0.3, 0.05, 0.01, 0.02]), np.array([0.1, -0.1, 0.05])
    qdd = robot.forward_dynamics(q, qd, torques)
    tau = robot.inverse_dynamics(q, qd, qdd)
    assert np.allclose(tau[3:], 0.0, atol=1e-12), "reachable: no force on the unactuated coordinates"
    assert np.allclose(robot.joint_torques(q, qd, qdd), torques, atol=1e-12)


# --- stopping and progress --------------------------------------------------------------------

LONG_RUN = textwrap.dedent(
    """
    import signal, sys, time, numpy as np, snakepf_rs as sp
    # A process started in the background may inherit SIGINT ignored: restore Python's handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    what = sys.argv[1]
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 1e6
    scenario["simulation"]["limits"]["max_steps"] = 10**12
    print("ready", flush=True)
    try:
        if what == "simulate":
            sp.simulate(scenario)
        elif what == "batch":
            sp.simulate_batch([scenario, scenario], threads=2)
        else:
            sp.rollout(sp.Robot(), np.zeros(6), np.zeros(6), np.zeros((3_000_000, 3)), 1e-3)
    except KeyboardInterrupt as error:
        stamp = time.perf_counter()
        # What was computed is kept: the samples (per run for a batch) and how far it got.
        if what == "simulate":
            kept = len(error.result.t) > 1 and error.result.t[-1] <= error.time
        elif what == "batch":
            kept = len(error.result) == 2 and all(len(r.t) > 1 for r in error.result)
        else:
            kept = error.result[0].shape[0] > 1 and error.time > 0
        print("interrupted", stamp, type(error).__name__, kept, flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize("what", ["simulate", "batch", "rollout"])
def test_ctrl_c_stops_a_long_run_within_half_a_second(what: str) -> None:
    process = subprocess.Popen([sys.executable, "-c", LONG_RUN, what], stdout=subprocess.PIPE, text=True)
    assert process.stdout is not None
    assert process.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # well inside the computation
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    try:
        out, _ = process.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        raise
    assert process.returncode == 0, out
    word, stamp, kind, kept = out.split()
    assert word == "interrupted"
    assert (kind, kept) == ("SimulationInterrupted", "True")
    # perf_counter is system-wide on Linux (CLOCK_MONOTONIC), so the two processes agree.
    assert float(stamp) - sent < 0.5


def test_the_cli_writes_what_an_interrupted_run_computed(tmp_path) -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 1e6
    scenario["simulation"]["limits"]["max_steps"] = 10**12
    path = tmp_path / "long.json"
    sp.save_scenario(scenario, path)
    script = (
        "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "from snakepf_rs.__main__ import main; print('ready', flush=True); "
        f"sys.exit(main(['run', {str(path)!r}, '--out', {str(tmp_path / 'out')!r}, '--no-figures', '--no-progress']))"
    )
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None
    assert process.stdout.readline().strip() == "ready"
    time.sleep(1.5)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted at t = " in err and "writing the samples" in err
    result = sp.SimulationResult.load(tmp_path / "out" / "timeseries.npz")
    assert len(result.t) > 10 and result.t[-1] < 1e6
    assert (tmp_path / "out" / "summary.json").exists()


def test_simulate_reports_progress() -> None:
    calls = []
    sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 300.0}}, progress=lambda t, total: calls.append((t, total)))
    assert calls, "a 300 s run takes longer than one report interval"
    assert all(total == 300.0 and 0.0 < t <= 300.0 for t, total in calls)
    assert [t for t, _ in calls] == sorted(t for t, _ in calls)
    with pytest.raises(TypeError, match="progress"):
        sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 1.0}}, progress="yes")


def test_an_exception_in_the_progress_callback_stops_the_run() -> None:
    def stop(t: float, total: float) -> None:
        raise RuntimeError(f"stop at {t}")

    with pytest.raises(RuntimeError, match="stop at"):
        sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 1000.0}}, progress=stop)


def test_an_interrupted_run_keeps_its_samples() -> None:
    def interrupt(t: float, total: float) -> None:
        raise KeyboardInterrupt

    with pytest.raises(sp.SimulationInterrupted) as caught:
        sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 1000.0}}, progress=interrupt)
    error = caught.value
    assert isinstance(error, KeyboardInterrupt)
    result = error.result
    assert 0.0 < error.time < 1000.0 and 1 < len(result.t) and result.t[-1] <= error.time
    assert result.summary()["final_time"] == result.t[-1]
    restored = pickle.loads(pickle.dumps(error))
    assert restored.time == error.time and np.array_equal(restored.result.q, result.q)


def test_an_interrupted_batch_keeps_the_finished_runs_and_the_partial_ones() -> None:
    def short(duration: float) -> dict:
        return {"robot": dict(ROBOT), "simulation": {"duration": duration, "limits": {"max_steps": 10**12}}}

    def interrupt(done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(sp.SimulationInterrupted, match="1 of 3 runs had finished") as caught:
        sp.simulate_batch([short(1.0), short(1e6), short(1e6)], threads=2, progress=interrupt)
    first, *others = caught.value.result
    assert first.t[-1] == 1.0
    for partial in others:
        assert isinstance(partial, sp.SimulationResult) and partial.t[-1] < 1e6


def test_simulate_progress_bar(capsys) -> None:
    sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 300.0}}, progress=True)  # ~0.4 s
    assert "simulating" in capsys.readouterr().err


# --- results and objects ----------------------------------------------------------------------


def test_robot_and_controller_pickle_and_deepcopy() -> None:
    robot = sp.Robot(n_links=7, link_mass=0.3, half_length=0.05, link_inertia=0.0002, ct=0.5, cn=4.0)
    for clone in (pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot)):
        assert clone.params() == robot.params()
        q = np.linspace(-0.3, 0.3, 9)
        assert np.array_equal(clone.mass_matrix(q), robot.mass_matrix(q))
    scenario = sp.paper_scenario()
    controller = sp.Controller(scenario)
    q, qd = np.array([0.1, -0.1, 0.2, 0.3, 0.0, -5.0]), np.zeros(6)
    for k in range(5):
        controller.step(0.01 * k, q, qd)
    assert controller.compensator != (0.0, 0.0)
    for clone in (pickle.loads(pickle.dumps(controller)), copy.deepcopy(controller)):
        assert clone.compensator == controller.compensator and clone.period == controller.period
        assert np.array_equal(clone.step(0.05, q, qd), copy.deepcopy(controller).step(0.05, q, qd))


def test_results_round_trip_through_npz_and_name_their_csv_columns(tmp_path, short_paper) -> None:
    result = sp.simulate(short_paper)
    result.to_npz(tmp_path / "run.npz")
    loaded = sp.SimulationResult.load(tmp_path / "run.npz")
    for name, array in result.series().items():
        assert np.array_equal(getattr(loaded, name), array), name
    assert loaded.scenario == result.scenario and loaded.summary() == result.summary()
    result.to_csv(tmp_path / "run.csv")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert header[:7] == ["t", "phi_1", "phi_2", "phi_3", "theta_N", "p_x", "p_y"]
    assert {"theta_N_dot", "torque_3", "phi_ref_1", "joint_error_2", "joint_surface_3", "torque_limited"} <= set(header)
    np.save(tmp_path / "other.npy", np.zeros(3))
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(sp.ConfigError, match="not a snakepf_rs result"):
        sp.SimulationResult.load(tmp_path / "other.npz")


def test_the_peak_torque_covers_every_control_evaluation_and_clipping_is_reported() -> None:
    scenario = {"robot": dict(ROBOT), "simulation": {"duration": 10.0}}
    result = sp.simulate(scenario)
    summary = result.summary()
    assert summary["peak_torque"] >= np.abs(result.torques).max()
    assert summary["control_evaluations"] == 4 * 10_000 + len(result.t)
    assert summary["clipped_evaluations"] == 0 and not result.torque_limited.any()
    scenario["controller"] = {"joint_control": {"torque_limit": 0.1}}
    limited = sp.simulate(scenario)
    assert limited.summary()["clipped_evaluations"] > 0 and limited.torque_limited.any()
    assert "torque limit active in" in limited.summary_table
    assert np.abs(limited.torques).max() <= 0.1


def test_figure_windows_follow_the_run() -> None:
    t = np.linspace(0.0, 100.0, 2001)
    assert plotting._window(t, 5.0, 2.0)[-1] == False and t[plotting._window(t, 5.0, 2.0)][-1] == 5.0  # noqa: E712
    assert t[plotting._window(t, 5.0, 27.0)][-1] == 54.0, "settles late: twice the settling time"
    assert t[plotting._window(t, 5.0, None)][-1] == 5.0
    short = np.linspace(0, 3, 61)
    assert short[plotting._window(short, 5.0, 2.0)][-1] == 3.0, "never past the run"


def test_snapshots_use_the_librarys_kinematics(short_paper) -> None:
    result = sp.simulate(short_paper)
    robot = sp.Robot(**result.scenario["robot"])
    segments = plotting.body_segments(result, 100)
    assert np.allclose(segments.mean(axis=1), robot.link_positions(result.q[100]))
    tip = segments[-1, 1]
    head = robot.head_position(result.q[100])
    assert np.allclose(tip, head), "the last segment ends at the head"


def test_one_vocabulary_with_the_former_names_kept() -> None:
    controller = sp.Controller(sp.paper_scenario())
    diagnostics = controller.step_diagnostics(0.5, np.array([0.1, -0.1, 0.2, 0.3, 0.0, -5.0]), np.zeros(6))
    assert np.array_equal(diagnostics["joint_acceleration_command"], diagnostics["vartheta"])
    assert diagnostics["torque_limited"] is False
    robot = sp.Robot()
    q, qd = np.array([0.3, -0.2, 0.1, 0.5, 1.0, 2.0]), np.array([0.1, 0.2, -0.3, 0.05, 0.01, 0.02])
    assert np.array_equal(robot.friction(q, qd), robot.dissipative_force(q, qd))
    assert np.array_equal(robot.metric_derivatives(q), robot.mass_matrix_derivatives(q))


def test_a_delayed_progress_bar_stays_hidden_on_short_runs(capsys) -> None:
    from snakepf_rs._api import ProgressBar

    bar = ProgressBar(delay=3.0)
    sp.simulate({"robot": dict(ROBOT), "simulation": {"duration": 5.0}}, progress=bar)
    bar.close()
    assert "simulating" not in capsys.readouterr().err


def test_forward_dynamics_per_link_benchmark_runs() -> None:
    """benches/python_forward_dynamics.py at a tiny size, so it never rots: a fixed-size and a
    run-time-sized robot timed side by side."""
    import importlib.util
    import pathlib

    script = pathlib.Path(__file__).resolve().parents[2] / "benches" / "python_forward_dynamics.py"
    spec = importlib.util.spec_from_file_location("python_forward_dynamics", script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    medians = module.measure(sizes=(4, 50), number=20, repeats=1)
    assert set(medians) == {4, 50} and all(t > 0.0 for t in medians.values())


def test_binding_overhead_benchmark_runs() -> None:
    """benches/binding_overhead.py (the README's figures) at a tiny size, so it never rots; its
    baseline, `Controller._noop_step`, returns a fresh zero torque vector and reads nothing."""
    import importlib.util
    import pathlib

    import numpy as np

    import snakepf_rs as sp

    script = pathlib.Path(__file__).resolve().parents[2] / "benches" / "binding_overhead.py"
    spec = importlib.util.spec_from_file_location("binding_overhead", script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for n_links in (4, 10):
        step, noop = module.measure(n_links, number=50, repeats=1)
        assert step > 0.0 and noop > 0.0
    controller = sp.Controller(sp.paper_scenario())
    first = controller._noop_step(0.0, "not read", None)
    second = controller._noop_step(0.0, np.zeros(6), np.zeros(6))
    assert first.shape == (3,) and not first.any() and first is not second
