"""The exact Jacobians of the bindings: shapes, central finite differences, the chain rule,
and their errors."""

from __future__ import annotations

import numpy as np
import pytest

import snakepf_rs as sp
from conftest import central


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.fixture
def point():
    rng = np.random.default_rng(1)
    return rng.uniform(-0.8, 0.8, 6), rng.uniform(-0.6, 0.6, 6), rng.uniform(-0.3, 0.3, 3)


def test_forward_dynamics_jacobians_match_central_differences(point):
    robot = sp.Robot()
    q, qd, tau = point
    d_q, d_qd, d_tau = robot.forward_dynamics_jacobians(q, qd, tau)
    assert d_q.shape == (6, 6) and d_qd.shape == (6, 6) and d_tau.shape == (6, 3)
    numerical = central(lambda x: robot.forward_dynamics(x, qd, tau), q)
    assert relative(numerical, d_q) < 1e-6
    assert relative(central(lambda x: robot.forward_dynamics(q, x, tau), qd), d_qd) < 1e-6
    assert relative(central(lambda x: robot.forward_dynamics(q, qd, x), tau), d_tau) < 1e-6
    # Translation invariance (why the exact Jacobian skips them): the differences see no p.
    assert np.all(numerical[:, 4:] == 0.0)


def test_parameter_jacobian_matches_central_differences(point):
    q, qd, tau = point
    params = {"link_mass": 0.5, "link_inertia": 0.0016, "ct": 2.0, "cn": 20.0}
    jac = sp.Robot(**params).forward_dynamics_parameter_jacobian(q, qd, tau)
    assert jac.shape == (6, 4)
    for k, name in enumerate(["link_mass", "link_inertia", "ct", "cn"]):
        h = 1e-6 * params[name]
        plus = sp.Robot(**{**params, name: params[name] + h}).forward_dynamics(q, qd, tau)
        minus = sp.Robot(**{**params, name: params[name] - h}).forward_dynamics(q, qd, tau)
        assert relative((plus - minus) / (2 * h), jac[:, k]) < 1e-6, name


def test_parameter_jacobian_needs_the_viscous_ground(point):
    robot = sp.Robot(ground={"coulomb": {"mu_t": 0.02, "mu_n": 0.2}})
    with pytest.raises(sp.ConfigError, match="robot.ground") as raised:
        robot.forward_dynamics_parameter_jacobian(*point)
    assert isinstance(raised.value, ValueError)


def test_jacobian_arguments_are_checked():
    robot = sp.Robot()
    with pytest.raises(ValueError, match="torques"):
        robot.forward_dynamics_jacobians(np.zeros(6), np.zeros(6), np.zeros(2))
    with pytest.raises(ValueError, match="qd"):
        robot.forward_dynamics_jacobians(np.zeros(6), [0.0, np.nan, 0, 0, 0, 0], np.zeros(3))


def test_torque_jacobians_match_central_differences_and_hold_the_state(point):
    scenario = sp.paper_scenario()
    scenario["controller"]["switching"] = {"tanh": {"boundary_layer": 0.5}}
    controller = sp.Controller(scenario)
    controller.reset(phi_o=0.05, phi_o_dot=-0.02)
    q, qd, _ = point
    t = 1.3
    torques, d_q, d_qd = controller.torque_jacobians(t, q, qd)
    assert d_q.shape == (3, 6) and d_qd.shape == (3, 6)
    probe = sp.Controller(scenario)

    def law(q_, qd_):
        probe.reset(phi_o=0.05, phi_o_dot=-0.02)
        return probe.step(t, q_, qd_, 0.0)

    assert np.array_equal(torques, law(q, qd))
    assert relative(central(lambda x: law(x, qd), q), d_q) < 1e-6
    assert relative(central(lambda x: law(q, x), qd), d_qd) < 1e-6
    # Nothing advanced: the same call gives the same numbers.
    again = controller.torque_jacobians(t, q, qd)
    assert all(np.array_equal(a, b) for a, b in zip(again, (torques, d_q, d_qd)))


def test_closed_loop_linearisation_composes_the_two(point):
    """δq̈ of the closed loop: the plant's Jacobians plus ∂q̈/∂ψ times the law's."""
    scenario = sp.paper_scenario()
    scenario["controller"]["switching"] = {"tanh": {"boundary_layer": 0.5}}
    controller = sp.Controller(scenario)
    robot = sp.Robot()
    q, qd, _ = point
    torques, dpsi_dq, _ = controller.torque_jacobians(1.3, q, qd)
    d_q, _, d_tau = robot.forward_dynamics_jacobians(q, qd, torques)
    probe = sp.Controller(scenario)

    def closed_loop(q_):
        probe.reset()
        return robot.forward_dynamics(q_, qd, probe.step(1.3, q_, qd, 0.0))

    assert relative(central(closed_loop, q), d_q + d_tau @ dpsi_dq) < 1e-6


def test_linearised_inner_loop_has_the_sliding_mode_design_eigenvalues():
    """With the true friction as the nominal one (an exact PFL) and ``tanh`` switching
    (boundary layer ε), the linearised inner loop has the design's eigenvalues: ``−k`` and
    ``−γ/ε`` for two joint pairs, ``−Λ`` and ``−γ_θ/ε`` for the head angle
    (examples/linearise_gait.py)."""
    epsilon = 0.5
    scenario = sp.paper_scenario()
    scenario["controller"]["switching"] = {"tanh": {"boundary_layer": epsilon}}
    scenario["controller"]["nominal_friction"] = {"ct": 2.0, "cn": 20.0}
    scenario["simulation"]["duration"] = 20.0
    run = sp.simulate(scenario)
    q, qd = run.q[-1], run.qd[-1]
    controller = sp.Controller(scenario)
    controller.reset(phi_o=float(run.phi_o[-1]), phi_o_dot=float(run.phi_o_dot[-1]))
    torques, dpsi_dq, dpsi_dqd = controller.torque_jacobians(float(run.t[-1]), q, qd)
    d_q, d_qd, d_tau = sp.Robot().forward_dynamics_jacobians(q, qd, torques)
    a = np.block([[np.zeros((6, 6)), np.eye(6)], [d_q + d_tau @ dpsi_dq, d_qd + d_tau @ dpsi_dqd]])
    eigenvalues = np.linalg.eigvals(a)
    for designed in [-2.0, -2.0, -15.0 / epsilon, -15.0 / epsilon, -4.0, -10.0 / epsilon]:
        nearest = int(np.argmin(np.abs(eigenvalues - designed)))
        assert abs(eigenvalues[nearest] - designed) < 1e-2 * abs(designed), (designed, eigenvalues)
        eigenvalues = np.delete(eigenvalues, nearest)
