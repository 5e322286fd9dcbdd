"""Grounds, control laws, the controller benchmark and ground identification from Python."""

from __future__ import annotations

import copy
import csv
import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs import compare

BODY = {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016}
COULOMB = {"coulomb": {"mu_t": 0.02, "mu_n": 0.2, "smoothing": 0.01}, "gravity": 9.81}
DIRECTIONAL = {"directional": {"mu_forward": 0.01, "mu_backward": 0.05, "mu_normal": 0.2, "smoothing": 0.02}, "gravity": 9.81}


def on_ground(ground: dict, duration: float = 20.0) -> dict:
    scenario = sp.paper_scenario()
    del scenario["robot"]["ct"], scenario["robot"]["cn"]
    scenario["robot"]["ground"] = ground
    scenario["simulation"]["duration"] = duration
    return scenario


def test_a_robot_on_another_ground() -> None:
    robot = sp.Robot(**BODY, ground=COULOMB)
    assert robot.ct is None and robot.cn is None
    assert robot.ground == COULOMB
    assert robot.params() == {**BODY, "ground": COULOMB}
    assert "coulomb" in repr(robot)
    clone = pickle.loads(pickle.dumps(robot))
    q, qd = np.linspace(-0.5, 0.5, 6), np.linspace(0.05, -0.05, 6)
    assert np.array_equal(clone.dissipative_force(q, qd), robot.dissipative_force(q, qd))
    # The paper's robot keeps its spelling, and its ground reads as viscous.
    paper = sp.Robot(**BODY, ct=2.0, cn=20.0)
    assert paper.ct == 2.0 and paper.ground == {"viscous": {"ct": 2.0, "cn": 20.0}, "gravity": 9.81}
    assert sp.Robot().params() == {**BODY, "ct": 2.0, "cn": 20.0}
    viscous = sp.Robot(**BODY, ground={"viscous": {"ct": 2.0, "cn": 20.0}})
    assert np.array_equal(viscous.forward_dynamics(q, qd, [0.1, 0.0, -0.1]), paper.forward_dynamics(q, qd, [0.1, 0.0, -0.1]))


@pytest.mark.parametrize("ground", [{"viscous": {"ct": 2.0, "cn": 20.0}}, COULOMB, DIRECTIONAL])
def test_every_ground_dissipates(ground: dict) -> None:
    robot = sp.Robot(**BODY, ground=ground)
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.uniform(-1.5, 1.5, 6)
        qd = rng.uniform(-0.3, 0.3, 6) * rng.choice([0.03, 1.0])
        assert robot.dissipative_force(q, qd) @ qd >= 0.0


def test_bad_grounds_name_the_field() -> None:
    with pytest.raises(sp.ConfigError, match="not both") as error:
        sp.Robot(**BODY, ct=1.0, ground=COULOMB)
    assert error.value.field == "ground"
    with pytest.raises(sp.ConfigError) as error:
        sp.Robot(**BODY, ground={"coulomb": {"mu_t": -0.1, "mu_n": 0.2}})
    assert error.value.field == "robot.ground.coulomb.mu_t"
    with pytest.raises(sp.ConfigError, match="exactly one law"):
        sp.Robot(**BODY, ground={"gravity": 9.81})
    scenario = on_ground(COULOMB)
    scenario["robot"]["ct"] = 2.0
    with pytest.raises(sp.ConfigError, match="not both") as error:
        sp.validate_scenario(scenario)
    assert error.value.field == "robot.ground"
    scenario = on_ground(COULOMB)
    scenario["robot"]["ground_changes"] = [{"at": 10.0, "ground": DIRECTIONAL}, {"at": 5.0, "ground": COULOMB}]
    with pytest.raises(sp.ConfigError, match="later than") as error:
        sp.validate_scenario(scenario)
    assert error.value.field == "robot.ground_changes[1].at"
    scenario["robot"]["ground_changes"] = [{"at": 10.0, "ground": {"coulomb": {"mu_t": 0.1, "mu_n": 0.2, "smoothing": 0.0}}}]
    with pytest.raises(sp.ConfigError) as error:
        sp.validate_scenario(scenario)
    assert error.value.field == "robot.ground_changes[0].ground.coulomb.smoothing"


def test_a_viscous_ground_runs_the_paper_scenario_to_the_last_bit() -> None:
    paper = sp.paper_scenario()
    paper["simulation"]["duration"] = 20.0
    ground = on_ground({"viscous": {"ct": 2.0, "cn": 20.0}})
    a, b = sp.simulate_batch([paper, ground])
    for name in ("q", "qd", "torques", "phi_o"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert sp.validate_scenario(paper)["robot"] == {**BODY, "ct": 2.0, "cn": 20.0}


def test_a_ground_change_changes_the_run_from_its_time_on() -> None:
    base = on_ground({"viscous": {"ct": 2.0, "cn": 20.0}}, duration=10.0)
    changed = copy.deepcopy(base)
    changed["robot"]["ground_changes"] = [{"at": 5.0, "ground": COULOMB}]
    a, b = sp.simulate_batch([base, changed])
    before = a.t <= 5.0
    assert np.array_equal(a.q[before], b.q[before])
    assert not np.allclose(a.q[a.t > 5.5], b.q[b.t > 5.5])
    assert sp.validate_scenario(changed)["robot"]["ground_changes"][0]["at"] == 5.0


@pytest.mark.parametrize("law", ["linear", "pd", {"pd": {"kp": 1.0, "kd": 0.0, "heading_gain": 0.2}}])
def test_the_baselines_run_from_a_scenario_and_a_controller(law) -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["law"] = law
    scenario["simulation"]["duration"] = 5.0
    complete = sp.validate_scenario(scenario)
    name = law if isinstance(law, str) else "pd"
    assert set(complete["controller"]["law"]) == {name}
    result = sp.simulate(scenario)
    assert np.all(np.isfinite(result.torques))
    controller = sp.Controller(scenario)
    torques = controller.step(0.0, result.q[0], result.qd[0])
    assert np.allclose(torques, result.torques[0])


def test_the_benchmark_table_and_files(tmp_path) -> None:
    rows, results = compare.run_benchmark(duration=10.0)
    assert len(rows) == len(compare.LAWS) * len(compare.GROUNDS) == len(results)
    assert {r["status"] for r in rows} == {"ok"}
    for row in rows:
        assert row["rms_torque"] > 0 and np.isfinite(row["chattering"])
    table = compare.markdown_table(rows)
    body, legend = table.split("\n\n")
    assert body.count("\n") == len(rows) + 1 and "sliding mode (paper)" in body
    assert legend.startswith("Settling:") and "0.05 rad" in legend
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "compare", "--duration", "10", "--out", str(tmp_path), "--no-figures"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "compare.csv", newline="", encoding="utf-8") as handle:
        written = list(csv.DictReader(handle))
    assert len(written) == len(rows) and written[0]["law"] == "sliding mode (paper)"
    assert (tmp_path / "compare.md").read_text(encoding="utf-8") == table


def test_metrics_of_a_known_run() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 20.0
    result = sp.simulate(scenario)
    m = compare.metrics(result)
    assert m["rms_torque"] == pytest.approx(np.sqrt(np.mean(result.torques**2)))
    assert m["speed"] == pytest.approx((result.along_track[-1] - result.along_track[0]) / 20.0)
    assert m["path_reached"] is None  # 5 m off the path after 20 s
    assert m["joint_settling"] is not None and m["joint_settling"] < 5.0


@pytest.fixture(scope="module")
def smooth_log() -> sp.SimulationResult:
    scenario = sp.paper_scenario()
    scenario["controller"]["switching"] = "saturation"
    scenario["simulation"]["duration"] = 60.0
    scenario["simulation"]["output_interval"] = 0.01
    return sp.simulate(scenario)


def test_identification_recovers_the_true_ground(smooth_log) -> None:
    robot = sp.Robot(**BODY)
    fit = sp.identify_ground(robot, smooth_log)
    assert fit["ct"] == pytest.approx(2.0, rel=1e-3) and fit["cn"] == pytest.approx(20.0, rel=1e-3)
    assert fit["residual"] < 0.01
    # With 1 mm/s of noise on q̇, the instrumental fit stays within 1 %; plain least squares
    # is biased towards zero.
    rng = np.random.default_rng(0)
    noisy = {"t": smooth_log.t, "q": smooth_log.q, "qd": smooth_log.qd + rng.normal(0, 1e-3, smooth_log.qd.shape), "torques": smooth_log.torques}
    fit = sp.identify_ground(robot, noisy)
    assert fit["ct"] == pytest.approx(2.0, rel=0.02) and fit["cn"] == pytest.approx(20.0, rel=0.02)
    biased = sp.identify_ground(robot, noisy, method="least_squares")
    assert biased["cn"] < 0.9 * 20.0
    # The wrong kind of ground does not explain the log.
    assert sp.identify_ground(robot, smooth_log, kind="coulomb")["residual"] > 0.3


def test_identification_of_the_papers_own_chattering_run_from_the_rows_without_torque() -> None:
    """The paper's run (sign switching, 50 ms samples): its sampled torques are not their
    interval means, and a fit of every row is far off; the head-angle and position rows carry no
    torque and recover the true ground within 1 %."""
    result = sp.simulate(sp.paper_scenario())
    robot = sp.Robot(**BODY)
    every_row = sp.identify_ground(robot, result)
    assert every_row["cn"] > 1.5 * 20.0
    fit = sp.identify_ground(robot, result, rows="unactuated")
    assert fit["ct"] == pytest.approx(2.0, rel=0.01) and fit["cn"] == pytest.approx(20.0, rel=0.01)
    # On a smooth log the two agree.
    smooth = sp.paper_scenario()
    smooth["controller"]["switching"] = "saturation"
    smooth["simulation"]["duration"] = 60.0
    smooth["simulation"]["output_interval"] = 0.01
    log = sp.simulate(smooth)
    assert sp.identify_ground(robot, log, rows="unactuated")["cn"] == pytest.approx(20.0, rel=2e-3)
    with pytest.raises(sp.ConfigError) as error:
        sp.identify_ground(robot, log, rows="joints")
    assert error.value.field == "rows"


def test_identification_of_a_coulomb_ground() -> None:
    scenario = on_ground({"coulomb": {"mu_t": 0.02, "mu_n": 0.2, "smoothing": 0.05}}, duration=40.0)
    scenario["controller"]["switching"] = "saturation"
    scenario["simulation"]["output_interval"] = 0.01
    result = sp.simulate(scenario)
    fit = sp.identify_ground(sp.Robot(**BODY), result, kind="coulomb", smoothing=0.05)
    assert fit["mu_t"] == pytest.approx(0.02, rel=1e-2) and fit["mu_n"] == pytest.approx(0.2, rel=1e-2)


def test_identification_rejects_bad_input(smooth_log) -> None:
    robot = sp.Robot(**BODY)
    with pytest.raises(sp.ConfigError) as error:
        sp.identify_ground(robot, smooth_log, kind="sand")
    assert error.value.field == "kind"
    with pytest.raises(sp.ConfigError) as error:
        sp.identify_ground(robot, {"t": smooth_log.t, "q": smooth_log.q, "qd": smooth_log.qd})
    assert error.value.field == "torques"
    bad = {"t": smooth_log.t, "q": smooth_log.q, "qd": smooth_log.qd[:, :4], "torques": smooth_log.torques}
    with pytest.raises(sp.ConfigError) as error:
        sp.identify_ground(robot, bad)
    assert error.value.field == "qd"
    nan = {"t": smooth_log.t, "q": smooth_log.q, "qd": smooth_log.qd.copy(), "torques": smooth_log.torques}
    nan["qd"][3, 2] = np.nan
    with pytest.raises(sp.ConfigError, match="NaN"):
        sp.identify_ground(robot, nan)
    with pytest.raises(sp.ConfigError) as error:
        sp.identify_ground(robot, smooth_log, kind="coulomb", smoothing=0.0)
    assert error.value.field == "smoothing"


def test_the_schema_documents_grounds_and_laws() -> None:
    schema = sp.scenario_schema()
    text = json.dumps(schema)
    for word in ("coulomb", "directional", "ground_changes", "sliding_mode", "heading_gain"):
        assert word in text, word


def test_figures_of_a_run_with_ground_changes(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from snakepf_rs import plotting

    scenario = on_ground(COULOMB, duration=4.0)
    scenario["robot"]["ground_changes"] = [{"at": 2.0, "ground": DIRECTIONAL}]
    written = plotting.paper_figures(sp.simulate(scenario), tmp_path)
    assert written and all(path.exists() for path in written)


def test_the_benchmark_on_grounds_of_ones_own(tmp_path) -> None:
    grounds = {"light": ({"viscous": {"ct": 0.3, "cn": 3.0}}, []), "heavy": ({"viscous": {"ct": 3.0, "cn": 30.0}}, [{"at": 2.0, "ground": COULOMB}])}
    laws = {"smc": "sliding_mode", "pd": {"pd": {"kp": 1.0}}}
    rows, results = compare.run_benchmark(duration=5.0, laws=laws, grounds=grounds)
    assert [(r["law"], r["ground"]) for r in rows] == [("smc", "light"), ("smc", "heavy"), ("pd", "light"), ("pd", "heavy")]
    # The sliding mode diverges on the light ground (0.3x its model's friction); the row says so.
    light = rows[0]
    assert light["status"].startswith("diverged") and light["rms_torque"] is None
    assert "diverged" in compare.markdown_table(rows)
    pytest.importorskip("matplotlib")
    assert compare.plot(results, tmp_path / "sweep.png").exists()


def test_the_benchmark_on_another_base_scenario(tmp_path) -> None:
    circle = sp.preset_scenario("circle")
    rows, results = compare.run_benchmark(
        duration=3.0, base=circle, laws={"smc": "sliding_mode"}, grounds={"dry": ({"coulomb": {"mu_t": 0.02, "mu_n": 0.2}}, [])}
    )
    run = results[("smc", "dry")]
    assert run.scenario["controller"]["guidance"]["path"] == circle["controller"]["guidance"]["path"]
    assert "ct" not in run.scenario["robot"] and run.t[-1] == 3.0
    scenario_file = tmp_path / "mine.json"
    sp.save_scenario(circle, scenario_file)
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "compare", str(scenario_file), "--duration", "2", "--out", str(tmp_path / "out"), "--no-figures"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "on " + str(scenario_file) in done.stdout


def test_identification_needs_a_moving_robot() -> None:
    t = np.linspace(0.0, 1.0, 50)
    rest = {"t": t, "q": np.zeros((50, 6)), "qd": np.zeros((50, 6)), "torques": np.zeros((50, 3))}
    with pytest.raises(sp.ConfigError, match="cannot tell") as error:
        sp.identify_ground(sp.Robot(**BODY), rest)
    assert error.value.field == "log"
    with pytest.raises(TypeError, match="Robot"):
        sp.identify_ground(BODY, rest)


def test_metrics_against_signals_with_known_values() -> None:
    import dataclasses

    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 20.0
    scenario["simulation"]["output_interval"] = 0.01
    run = sp.simulate(scenario)
    t = run.t
    amplitude, frequency = 0.2, 0.5  # N m, Hz: 10 whole periods
    torques = amplitude * np.sin(2 * np.pi * frequency * t)[:, None] * np.ones((1, 3))
    qd = np.zeros_like(run.qd)
    qd[:, :3] = 1.0  # constant joint rates: power |ψ| per joint
    synthetic = dataclasses.replace(
        run,
        torques=torques,
        qd=qd,
        joint_errors=0.5 * np.exp(-t)[:, None] * np.ones((1, 3)),
        head_error=np.where(t < 7.0, 0.1, 0.01),
        cross_track=np.linspace(-1.0, 1.0, len(t)),
        along_track=0.05 * t,
    )
    m = compare.metrics(synthetic)
    assert m["rms_torque"] == pytest.approx(amplitude / np.sqrt(2), rel=1e-3)
    assert m["chattering"] == pytest.approx(3 * 4 * amplitude * frequency, rel=1e-3)
    assert m["joint_settling"] == pytest.approx(np.log(10.0), abs=0.011)
    assert m["head_settling"] == pytest.approx(7.0, abs=0.011)
    assert m["path_reached"] == pytest.approx(9.5, abs=0.011)  # |e| < 0.05 m from e = -0.05
    assert m["speed"] == pytest.approx(0.05)
    # Work ∫ Σ|ψ_i| dt = 3 · (2/π) A · T over whole periods, per metre travelled (1 m).
    assert m["energy_per_metre"] == pytest.approx(3 * 2 / np.pi * amplitude * 20.0 / 1.0, rel=1e-3)
    assert m["rms_head_error"] == pytest.approx(0.01)


def test_a_misspelt_ground_names_the_entry() -> None:
    with pytest.raises(sp.ConfigError, match="unknown field") as error:
        sp.Robot(**BODY, ground={"coulomb": {"mu_t": 0.1, "mu": 0.2}})
    assert error.value.field == "ground.coulomb.mu"


def test_settling_needs_a_gait_period_before_the_end() -> None:
    t = np.arange(0.0, 100.01, 0.5)
    late = t < 98.0  # within the band only over the last 2 s
    assert compare._settling_time(t, late, window=4.5) is None
    assert compare._settling_time(t, late, window=1.0) == 98.0
    assert compare._settling_time(t, t < 10.0, window=4.5) == 10.0
    assert compare.gait_period(sp.paper_scenario()) == pytest.approx(4.5)
    # The run summary uses the same rule: the paper's joints settle within 2 s, but not in a
    # run of 4 s.
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 4.0
    summary = sp.simulate(scenario).summary()
    assert summary["joint_settling_time"] is None and summary["settling_window"] == pytest.approx(4.5)
    assert "never (within 0.01 rad for the last 4.50 s)" in sp.simulate(scenario).summary_table
    assert "Settling: the time after which" in compare.markdown_table([])


def test_the_pd_heading_is_the_mean_link_angle() -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["law"] = "pd"
    scenario["simulation"]["duration"] = 20.0
    result = sp.simulate(scenario)
    robot = sp.Robot(**scenario["robot"])
    mean = np.array([robot.link_angles(q).mean() for q in result.q])
    expected = np.angle(np.exp(1j * (result.theta_ref - mean)))
    assert compare.heading_error(result) == pytest.approx(expected, abs=1e-12)
    # The head swings with the gait; the mean link angle does not.
    assert np.ptp(compare.heading_error(result)[200:]) < np.ptp(result.head_error[200:]) / 2
    scenario["controller"]["law"] = "sliding_mode"
    assert np.array_equal(compare.heading_error(sp.simulate(scenario)), sp.simulate(scenario).head_error)
