"""Friction adaptation from Python (``controller.adaptation``): the results' estimate, the
digital controller's state (stepping, resetting, pickling), exact Jacobians of the adaptive law,
the learning environment carrying the estimate, named errors, and the robustness study."""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs import robustness


def adaptive(duration: float, ct: float = 2.0, cn: float = 20.0) -> Dict[str, Any]:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = duration
    scenario["robot"]["ct"], scenario["robot"]["cn"] = ct, cn
    scenario["controller"]["adaptation"] = "friction"
    return scenario


def test_a_run_records_its_estimate() -> None:
    result = sp.simulate(adaptive(60.0, 0.3, 3.0))
    assert result.friction_estimate.shape == (len(result.t), 2)
    np.testing.assert_array_equal(result.friction_estimate[0], [1.0, 10.0])
    np.testing.assert_allclose(result.friction_estimate[-1], [0.3, 3.0], rtol=0.05)
    assert result.scenario["controller"]["adaptation"] == {
        "friction": {"filter": 5.0, "initial_covariance": 1000.0, "forgetting": 0.05, "max_covariance": 1e4, "bounds": [0.02, 50.0]}
    }
    assert result.columns()["friction_estimate"] == ["friction_estimate_ct", "friction_estimate_cn"]
    # The paper's law at 0.3x diverges (the finding adaptation answers).
    paper = adaptive(60.0, 0.3, 3.0)
    del paper["controller"]["adaptation"]
    with pytest.raises(sp.SimulationError):
        sp.simulate(paper)
    # Without adaptation the series is the nominal friction throughout.
    plain = sp.simulate(dict(sp.paper_scenario(), simulation={**sp.paper_scenario()["simulation"], "duration": 2.0}))
    assert np.all(plain.friction_estimate == [1.0, 10.0])
    assert "adaptation" not in plain.scenario["controller"]


def test_an_npz_without_the_estimate_loads_with_the_nominal_friction(tmp_path: Path) -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 1.0
    result = sp.simulate(scenario)
    path = tmp_path / "old.npz"
    result.to_npz(path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "friction_estimate"}
    np.savez(path, **arrays)
    loaded = sp.SimulationResult.load(path)
    assert loaded.friction_estimate.shape == (len(result.t), 2)
    assert np.all(loaded.friction_estimate == [1.0, 10.0])


def test_the_digital_controller_steps_resets_and_pickles_its_estimate() -> None:
    scenario = adaptive(10.0)
    controller = sp.Controller(scenario)
    assert controller.friction_estimate == (1.0, 10.0)
    assert sp.Controller(sp.paper_scenario()).friction_estimate is None
    robot = sp.Robot(**{k: v for k, v in scenario["robot"].items()})
    q, qd = np.array(scenario["initial"]["q"], dtype=float), np.zeros(6)
    dt = 0.01
    for k in range(300):
        tau = controller.step(k * dt, q, qd, dt)
        for _ in range(10):  # the plant at 1 ms, torques held
            qdd = robot.forward_dynamics(q, qd, tau)
            q, qd = q + 1e-3 * qd, qd + 1e-3 * qdd
    moved = controller.friction_estimate
    assert moved != (1.0, 10.0) and moved[1] > 10.0
    # The law uses the estimate it has (and then advances it).
    diagnostics = controller.step_diagnostics(3.0, q, qd, dt)
    assert tuple(diagnostics["friction_estimate"]) == moved
    # A pickled controller continues to the bit.
    copied = pickle.loads(pickle.dumps(controller))
    assert copied.friction_estimate == controller.friction_estimate
    np.testing.assert_array_equal(copied.step(3.01, q, qd, dt), controller.step(3.01, q, qd, dt))
    assert copied.friction_estimate == controller.friction_estimate
    # A reset starts again from the nominal friction.
    controller.reset()
    assert controller.friction_estimate == (1.0, 10.0)


def test_the_adaptive_laws_jacobians_are_exact() -> None:
    scenario = adaptive(1.0)
    scenario["controller"]["switching"] = {"tanh": {"boundary_layer": 0.5}}
    controller = sp.Controller(scenario)
    rng = np.random.default_rng(3)
    q = np.array([0.2, -0.1, 0.15, 0.3, 0.5, -4.0])
    qd = rng.normal(0.0, 0.1, 6)
    for k in range(20):  # move the estimate away from the nominal
        controller.step(0.01 * k, q + 0.01 * k * qd, qd * (1.0 + 0.05 * k), 0.01)
    assert controller.friction_estimate != (1.0, 10.0)
    state = pickle.dumps(controller)
    torques, d_q, _ = controller.torque_jacobians(0.3, q, qd)

    def law(x: np.ndarray) -> np.ndarray:
        probe = pickle.loads(state)
        return probe.step(0.3, x, qd, 0.0)

    assert np.array_equal(torques, law(q))
    h = 1e-6
    numeric = np.stack([(law(q + h * e) - law(q - h * e)) / (2 * h) for e in np.eye(6)], axis=1)
    assert np.max(np.abs(numeric - d_q)) < 1e-6 * max(1.0, np.max(np.abs(d_q)))


def test_the_learning_environment_carries_the_estimate() -> None:
    from snakepf_rs.gym import PathFollowingEnv

    env = PathFollowingEnv(adaptive(100.0, 0.5, 5.0), time_limit=20.0)
    env.reset(seed=1)
    for _ in range(20):
        env.step(np.zeros(env.action_space.shape))
    copied = pickle.loads(pickle.dumps(env))
    for _ in range(10):
        a = env.step(np.zeros(env.action_space.shape))
        b = copied.step(np.zeros(copied.action_space.shape))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1] == b[1]


@pytest.mark.parametrize(
    "adaptation, field",
    [
        ({"friction": {"filter": 0}}, "controller.adaptation.friction.filter"),
        ({"friction": {"initial_covariance": -1}}, "controller.adaptation.friction.initial_covariance"),
        ({"friction": {"forgetting": -1}}, "controller.adaptation.friction.forgetting"),
        ({"friction": {"max_covariance": 0}}, "controller.adaptation.friction.max_covariance"),
        ({"friction": {"bounds": [1.5, 10]}}, "controller.adaptation.friction.bounds[0]"),
        ({"friction": {"gain": 3}}, "controller.adaptation"),
        ("sometimes", "controller.adaptation"),
    ],
)
def test_bad_adaptation_is_named(adaptation: Any, field: str) -> None:
    scenario = adaptive(1.0)
    scenario["controller"]["adaptation"] = adaptation
    with pytest.raises(sp.ConfigError) as raised:
        sp.validate_scenario(scenario)
    assert raised.value.field.startswith(field), raised.value


def test_adaptation_needs_a_model_of_the_ground() -> None:
    scenario = adaptive(1.0)
    scenario["controller"]["law"] = "pd"
    with pytest.raises(sp.ConfigError, match="model-based") as raised:
        sp.validate_scenario(scenario)
    assert raised.value.field == "controller.adaptation"


def test_the_robustness_study_classifies_each_run(tmp_path: Path) -> None:
    rows, results = robustness.run_study(duration=8.0, laws=["sliding mode (paper)", "sliding mode, adaptive"])
    by = {(r["law"], r["ground"]): r for r in rows}
    assert len(rows) == 2 * len(robustness.grounds())
    assert by[("sliding mode (paper)", "viscous 0.1x")]["outcome"] == "diverged"
    assert by[("sliding mode, adaptive", "viscous 0.1x")]["outcome"] != "diverged"
    # From 900 % off (the model is ten times the ground) to within 50 % in 8 s.
    assert by[("sliding mode, adaptive", "viscous 0.1x")]["estimate_error"] < 0.5
    assert by[("sliding mode (paper)", "viscous 1x")]["estimate_error"] is None
    table = robustness.markdown_table(rows)
    assert table.count("\n") == len(rows) + 2
    robustness.write_csv(rows, tmp_path / "r.csv")
    assert robustness.region_figure(rows, tmp_path / "r.png").stat().st_size > 10_000


def test_the_robustness_command_and_example_run(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "robustness", "--duration", "2", "--out", str(tmp_path), "--no-figures"],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "robustness.md").exists() and "viscous 2x -> 0.2x" in done.stdout
    example = Path(__file__).resolve().parents[2] / "examples" / "adaptive_friction.py"
    done = subprocess.run([sys.executable, str(example), "--duration", "2"], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert "adaptive runs that diverged: 0 of 15" in done.stdout
