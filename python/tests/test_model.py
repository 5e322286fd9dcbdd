"""Robot methods against an independent NumPy model, and the model's identities."""

from __future__ import annotations

import numpy as np
import pytest

import snakepf_rs as sp
from conftest import numpy_model


def random_robot(rng: np.random.Generator, n: int) -> dict:
    return {
        "n_links": n,
        "link_mass": rng.uniform(0.2, 2.0),
        "half_length": rng.uniform(0.05, 0.3),
        "link_inertia": rng.uniform(5e-4, 2e-2),
        "ct": rng.uniform(0.5, 3.0),
        "cn": rng.uniform(5.0, 30.0),
    }


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.parametrize("n", list(range(2, 21)))
def test_robot_matches_numpy_model_for_every_supported_size(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(5):
        params = random_robot(rng, n)
        robot = sp.Robot(**params)
        q = rng.uniform(-np.pi, np.pi, n + 2)
        qd = rng.uniform(-2.0, 2.0, n + 2)
        torques = rng.uniform(-1.0, 1.0, n - 1)
        ref = numpy_model(params, q, qd, torques)
        assert relative(robot.mass_matrix(q), ref["metric"]) < 1e-10
        assert relative(robot.coriolis(q, qd), ref["coriolis"]) < 1e-10
        assert relative(robot.dissipative_force(q, qd), ref["friction"]) < 1e-10
        assert relative(robot.forward_dynamics(q, qd, torques), ref["qdd"]) < 1e-9
        assert relative(robot.link_positions(q), ref["positions"]) < 1e-10
        qdd = ref["qdd"]
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert np.allclose(tau, np.concatenate([torques, np.zeros(3)]), atol=1e-9)


def test_shapes_and_properties() -> None:
    robot = sp.Robot(n_links=4, link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=1.0, cn=10.0)
    assert (robot.n_links, robot.n_dof) == (4, 6)
    assert robot.params() == {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ct": 1.0, "cn": 10.0}
    q, qd = np.linspace(-0.5, 0.5, 6), np.linspace(0.2, -0.3, 6)
    assert robot.mass_matrix(q).shape == (6, 6)
    assert robot.christoffel(q).shape == (6, 6, 6)
    assert robot.christoffel(q, kind=2).shape == (6, 6, 6)
    assert robot.mass_matrix_derivatives(q).shape == (6, 6, 6)
    # The former names stay as aliases.
    assert np.array_equal(robot.metric_derivatives(q), robot.mass_matrix_derivatives(q))
    assert np.array_equal(robot.friction(q, qd), robot.dissipative_force(q, qd))
    assert robot.coriolis(q, qd).shape == (6,)
    assert robot.dissipative_force(q, qd).shape == (6,)
    assert robot.link_friction_forces(q, qd).shape == (4, 2)
    assert robot.damping_matrix(q).shape == (6, 6)
    assert robot.forward_dynamics(q, qd, np.zeros(3)).shape == (6,)
    assert robot.link_positions(q).shape == (4, 2)
    assert robot.link_velocities(q, qd).shape == (4, 2)
    assert robot.link_angles(q).shape == (4,)
    assert robot.head_position(q).shape == (2,)
    assert robot.beta(q).shape == (3,)
    assert robot.linear_momentum(qd).shape == (2,)
    assert isinstance(robot.kinetic_energy(q, qd), float)
    assert isinstance(robot.angular_momentum(q, qd), float)
    for array in (robot.mass_matrix(q), robot.coriolis(q, qd)):
        assert array.dtype == np.float64


def test_the_default_robot_is_the_papers() -> None:
    """`Robot()` is the robot of the paper's scenario (its defaults are the core's)."""
    robot = sp.paper_scenario()["robot"]
    assert sp.Robot().params() == {k: robot[k] for k in ("n_links", "link_mass", "half_length", "link_inertia", "ct", "cn")}
    assert sp.Robot(n_links=7).params()["ct"] == robot["ct"]


def test_christoffel_symbols_contract_to_the_coriolis_force() -> None:
    rng = np.random.default_rng(7)
    robot = sp.Robot(n_links=6)
    q, qd = rng.uniform(-1, 1, 8), rng.uniform(-1, 1, 8)
    first = robot.christoffel(q, kind=1)
    assert np.allclose(np.einsum("kij,i,j->k", first, qd, qd), robot.coriolis(q, qd), rtol=1e-10, atol=1e-14)
    assert np.array_equal(first, np.swapaxes(first, 1, 2))
    second = robot.christoffel(q, kind=2)
    assert np.allclose(np.einsum("kl,lij->kij", robot.mass_matrix(q), second), first, atol=1e-12)
    # The metric derivatives match finite differences.
    h = 1e-6
    for k in range(8):
        e = np.zeros(8)
        e[k] = h
        fd = (robot.mass_matrix(q + e) - robot.mass_matrix(q - e)) / (2 * h)
        assert np.allclose(robot.metric_derivatives(q)[k], fd, atol=1e-8)


def test_friction_dissipates_and_energy_is_a_quadratic_form() -> None:
    rng = np.random.default_rng(3)
    robot = sp.Robot(n_links=5)
    for _ in range(20):
        q, qd = rng.uniform(-3, 3, 7), rng.uniform(-2, 2, 7)
        assert robot.friction(q, qd) @ qd >= 0.0
        assert np.allclose(robot.damping_matrix(q) @ qd, robot.friction(q, qd), atol=1e-12)
        assert np.isclose(robot.kinetic_energy(q, qd), 0.5 * qd @ robot.mass_matrix(q) @ qd, rtol=1e-12)


def test_partial_linearization_gives_the_commanded_joint_accelerations() -> None:
    rng = np.random.default_rng(11)
    robot = sp.Robot(n_links=4)
    q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    pfl = robot.partial_linearization(q, qd)
    vartheta = rng.uniform(-3, 3, 3)
    torques = pfl["m_bar"] @ vartheta + pfl["torque_offset"]
    qdd = robot.forward_dynamics(q, qd, torques)
    assert np.allclose(qdd[:3], vartheta, atol=1e-9)
    assert np.isclose(qdd[3], pfl["f"][0] + pfl["beta"] @ vartheta, atol=1e-9)
    assert np.allclose(pfl["beta"], robot.beta(q))


def test_module_step_integrates_the_robot() -> None:
    robot = sp.Robot(n_links=3, ct=0.0, cn=0.0)
    q, qd = np.array([0.3, -0.2, 0.1, 0.0, 0.0]), np.array([0.5, 0.1, -0.2, 0.0, 0.0])
    energy = robot.kinetic_energy(q, qd)
    for _ in range(1000):
        q, qd = sp.step(robot, q, qd, np.zeros(2), 1e-3)
    assert np.isclose(robot.kinetic_energy(q, qd), energy, rtol=1e-9)
    assert np.allclose(robot.linear_momentum(qd), 0.0, atol=1e-12)


def test_inputs_may_be_lists_ints_float32_or_strided() -> None:
    robot = sp.Robot(n_links=4)
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.0, 0.0])
    expected = robot.mass_matrix(q)
    assert np.array_equal(robot.mass_matrix(list(q)), expected)
    assert np.array_equal(robot.mass_matrix(np.zeros(6, dtype=np.int64)), robot.mass_matrix(np.zeros(6)))
    assert np.allclose(robot.mass_matrix(q.astype(np.float32)), expected, atol=1e-7)
    strided = np.zeros(12)
    strided[::2] = q
    assert np.array_equal(robot.mass_matrix(strided[::2]), expected)


def test_rollout_is_repeated_steps_in_one_call() -> None:
    robot = sp.Robot(n_links=5)
    rng = np.random.default_rng(5)
    q0, qd0 = rng.uniform(-0.5, 0.5, 7), rng.uniform(-0.5, 0.5, 7)
    torques = rng.uniform(-0.1, 0.1, (50, 4))
    qs, qds = sp.rollout(robot, q0, qd0, torques, 2e-3)
    assert qs.shape == qds.shape == (51, 7)
    assert np.array_equal(qs[0], q0) and np.array_equal(qds[0], qd0)
    q, qd = q0, qd0
    for k in range(50):
        q, qd = sp.step(robot, q, qd, torques[k], 2e-3)
        assert np.array_equal(qs[k + 1], q) and np.array_equal(qds[k + 1], qd)
