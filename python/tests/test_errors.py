"""Every bad input raises at once, with the named exception and the offending argument."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import snakepf_rs as sp


def test_exception_hierarchy() -> None:
    assert issubclass(sp.ConfigError, ValueError) and issubclass(sp.ConfigError, sp.SnakeError)
    assert issubclass(sp.SimulationError, RuntimeError) and issubclass(sp.SimulationError, sp.SnakeError)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"n_links": 1}, "robot.n_links"),
        ({"n_links": 10_001}, "robot.n_links"),
        ({"link_mass": -0.5}, "robot.link_mass"),
        ({"link_mass": math.nan}, "robot.link_mass"),
        ({"half_length": 0.0}, "robot.half_length"),
        ({"link_inertia": math.inf}, "robot.link_inertia"),
        ({"ct": -1.0}, "robot.ct"),
        ({"cn": math.nan}, "robot.cn"),
    ],
)
def test_bad_robot_parameters(kwargs: dict, field: str) -> None:
    with pytest.raises(sp.ConfigError) as info:
        sp.Robot(**kwargs)
    assert info.value.field == field
    assert field.split(".")[-1] in str(info.value)


def test_wrong_types_are_type_errors() -> None:
    robot = sp.Robot()
    with pytest.raises(TypeError):
        sp.Robot(n_links="four")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="`q`"):
        robot.mass_matrix("not an array")
    with pytest.raises(TypeError, match="`qd`"):
        robot.coriolis(np.zeros(6), {"a": 1})
    with pytest.raises(TypeError, match="scenario"):
        sp.simulate(42)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda r: r.mass_matrix(np.zeros(5)), "q"),
        (lambda r: r.mass_matrix(np.zeros((2, 3))), "q"),
        (lambda r: r.coriolis(np.zeros(6), np.zeros(7)), "qd"),
        (lambda r: r.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(4)), "torques"),
        (lambda r: r.forward_dynamics(np.full(6, np.nan), np.zeros(6), np.zeros(3)), "q"),
        (lambda r: r.friction(np.zeros(6), np.array([0, 0, 0, np.inf, 0, 0])), "qd"),
        (lambda r: r.christoffel(np.zeros(6), kind=3), "kind"),
        (lambda r: sp.step(r, np.zeros(6), np.zeros(6), np.zeros(3), -1.0), "dt"),
    ],
)
def test_bad_arrays_name_the_argument(call, argument: str) -> None:
    with pytest.raises(sp.ConfigError) as info:
        call(sp.Robot(n_links=4))
    assert info.value.field == argument
    assert f"`{argument}`" in str(info.value)


def mutate(path: str, value):
    scenario = sp.paper_scenario()
    *parents, last = path.split(".")
    node = scenario
    for key in parents:
        node = node[key]
    node[last] = value
    return scenario


@pytest.mark.parametrize(
    "path, value, field",
    [
        ("robot.link_mass", -1.0, "robot.link_mass"),
        ("robot.link_mass", math.nan, "robot.link_mass"),
        # A 4-link document made 30 links long: its per-joint lists are the wrong length.
        ("robot.n_links", 30, "controller.joint_control.k"),
        ("robot.n_links", 10_001, "robot.n_links"),
        ("robot.link_mas", 1.0, "robot.link_mas"),
        ("controller.joint_control.k", [2.0, 2.0], "controller.joint_control.k"),
        ("controller.joint_control.k", [2.0, -2.0, 2.0], "controller.joint_control.k[1]"),
        ("controller.joint_control.gamma", [15.0, 15.0, -1.0], "controller.joint_control.gamma[2]"),
        ("controller.joint_control.gamma", [15.0, "x", 15.0], "controller.joint_control.gamma[1]"),
        ("controller.gait.frequency", 0.0, "controller.gait.frequency"),
        ("controller.switching", {"tanh": {"boundary_layer": -1.0}}, "controller.switching.tanh.boundary_layer"),
        ("controller.guidance.look_ahead", 0.0, "controller.guidance.look_ahead"),
        ("controller.guidance.path", {"straight": {"from": [0.0, 0.0], "to": [0.0, 0.0]}}, "controller.guidance.path.straight.to"),
        ("controller.guidance.path", {"straight": {"from": [0.0, 0.0], "to": [1.0, None]}}, "controller.guidance.path.straight.to[1]"),
        ("simulation.integrator", {"rk4": {"step": -1.0}}, "simulation.integrator.rk4.step"),
        ("simulation.control", {"sampled": {"period": 0.0}}, "simulation.control.sampled.period"),
        ("initial.q", [0.0, 0.0, math.nan, 0.0, 0.0, 0.0], "initial.q[2]"),
        ("controller.gait.amplitude", "big", "controller.gait.amplitude"),
        ("controller.switching", "bang_bang", "controller.switching"),
        ("controller.head_control.lambda", math.inf, "controller.head_control.lambda"),
        ("simulation.duration", -5.0, "simulation.duration"),
        ("initial.q", [0.0] * 5, "initial.q"),
    ],
)
def test_bad_scenarios_name_the_field(path: str, value, field: str) -> None:
    scenario = mutate(path, value)
    for entry in (sp.simulate, sp.Controller, sp.validate_scenario):
        with pytest.raises(sp.ConfigError) as info:
            entry(copy.deepcopy(scenario))
        assert info.value.field == field, (entry, str(info.value))


def test_missing_keys_take_defaults_except_in_robot() -> None:
    scenario = sp.paper_scenario()
    del scenario["simulation"]["duration"]
    assert sp.validate_scenario(scenario)["simulation"]["duration"] == 1000.0
    del scenario["robot"]["link_mass"]
    with pytest.raises(sp.ConfigError, match="link_mass") as info:
        sp.simulate(scenario)
    assert info.value.field == "robot"
    del scenario["robot"]
    with pytest.raises(sp.ConfigError) as info:
        sp.simulate(scenario)
    assert info.value.field == "robot"


def test_divergence_raises_simulation_error_with_the_samples_so_far() -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["joint_control"]["k"] = [1e6] * 3
    scenario["controller"]["joint_control"]["gamma"] = [1e6] * 3
    scenario["simulation"]["integrator"] = {"rk4": {"step": 0.05}}
    scenario["simulation"]["duration"] = 10.0
    with pytest.raises(sp.SimulationError) as info:
        sp.simulate(scenario)
    error = info.value
    assert 0.0 < error.time < 10.0
    assert error.quantity and error.quantity in str(error) and f"t = {error.time}" in str(error)
    assert error.result is not None and len(error.result.t) >= 1
    assert error.result.t[-1] <= error.time


def test_singular_compensator_in_a_control_step() -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["head_control"]["min_beta_sum"] = 10.0
    controller = sp.Controller(scenario)
    with pytest.raises(sp.SimulationError, match="beta"):
        controller.step(0.0, scenario["initial"]["q"], scenario["initial"]["qd"])


def test_load_scenario_rejects_unknown_formats(tmp_path) -> None:
    path = tmp_path / "run.yaml"
    path.write_text("robot: {}")
    with pytest.raises(sp.ConfigError):
        sp.load_scenario(path)
    broken = tmp_path / "run.toml"
    broken.write_text("[robot\nn_links = 4")
    with pytest.raises(sp.ConfigError):
        sp.load_scenario(broken)


def test_rollout_rejects_bad_torques() -> None:
    robot = sp.Robot(n_links=4)
    with pytest.raises(sp.ConfigError) as info:
        sp.rollout(robot, np.zeros(6), np.zeros(6), np.zeros((10, 2)), 1e-3)
    assert info.value.field == "torques"
    with pytest.raises(sp.ConfigError):
        sp.rollout(robot, np.zeros(6), np.zeros(6), np.full((10, 3), np.nan), 1e-3)
    with pytest.raises(sp.ConfigError) as info:
        sp.rollout(robot, np.zeros(6), np.zeros(6), np.zeros((10, 3)), 0.0)
    assert info.value.field == "dt"
