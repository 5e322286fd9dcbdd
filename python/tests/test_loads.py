"""The model hooks from Python: link forces, link torques and added inertia in
``Robot.forward_dynamics`` and its Jacobians, against the model's own identities."""

from __future__ import annotations

import numpy as np
import pytest

import snakepf_rs as sp


def state(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = rng.uniform(-1.0, 1.0, n + 2)
    qd = rng.uniform(-0.5, 0.5, n + 2)
    return q, qd, rng.uniform(-0.3, 0.3, n - 1)


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def test_no_loads_is_the_plain_call_to_the_bit() -> None:
    rng = np.random.default_rng(1)
    robot = sp.Robot(n_links=6)
    q, qd, tau = state(rng, 6)
    plain = robot.forward_dynamics(q, qd, tau)
    zero = robot.forward_dynamics(q, qd, tau, link_forces=np.zeros((6, 2)), link_torques=np.zeros(6))
    assert np.array_equal(plain, zero)


def test_link_forces_obey_the_momentum_balance() -> None:
    """N m p̈ = Σ (ground forces + external forces): the joints and constraints are internal."""
    rng = np.random.default_rng(2)
    robot = sp.Robot(n_links=5)
    q, qd, tau = state(rng, 5)
    forces = rng.uniform(-1.0, 1.0, (5, 2))
    qdd = robot.forward_dynamics(q, qd, tau, link_forces=forces, link_torques=rng.uniform(-0.1, 0.1, 5))
    ground = robot.link_friction_forces(q, qd)
    total_mass = 5 * robot.params()["link_mass"]
    np.testing.assert_allclose(total_mass * qdd[5:], ground.sum(axis=0) + forces.sum(axis=0), rtol=1e-12)


def test_isotropic_added_inertia_is_a_heavier_robot() -> None:
    rng = np.random.default_rng(3)
    robot = sp.Robot(n_links=4)
    p = robot.params()
    heavier = sp.Robot(
        n_links=4,
        link_mass=p["link_mass"] + 0.3,
        half_length=p["half_length"],
        link_inertia=p["link_inertia"] + 1e-3,
        ct=p["ct"],
        cn=p["cn"],
    )
    q, qd, tau = state(rng, 4)
    qdd = robot.forward_dynamics(q, qd, tau, added_mass=0.3 * np.eye(2), added_rotational_inertia=1e-3)
    assert relative(qdd, heavier.forward_dynamics(q, qd, tau)) < 1e-11
    # Per link, the same numbers.
    per_link = robot.forward_dynamics(
        q, qd, tau, added_mass=np.stack([0.3 * np.eye(2)] * 4), added_rotational_inertia=np.full(4, 1e-3)
    )
    assert relative(per_link, qdd) < 1e-14


def test_added_mass_across_the_links_slows_sideways_motion() -> None:
    """A fluid's added mass across the links (diag(0, μ_n)) resists sideways acceleration, not
    motion along the links: a straight robot pushed sideways accelerates less, pushed along as
    before."""
    robot = sp.Robot(n_links=4)
    q, qd, tau = np.zeros(6), np.zeros(6), np.zeros(3)
    sideways = np.tile([0.0, 1.0], (4, 1))
    along = np.tile([1.0, 0.0], (4, 1))
    added = np.diag([0.0, 0.5])
    free = robot.forward_dynamics(q, qd, tau, link_forces=sideways)
    loaded = robot.forward_dynamics(q, qd, tau, link_forces=sideways, added_mass=added)
    assert loaded[5] == pytest.approx(free[5] * 0.5 / (0.5 + 0.5), rel=1e-12)
    free = robot.forward_dynamics(q, qd, tau, link_forces=along)
    loaded = robot.forward_dynamics(q, qd, tau, link_forces=along, added_mass=added)
    assert loaded[4] == pytest.approx(free[4], rel=1e-12)


def test_jacobians_with_loads_match_central_differences() -> None:
    rng = np.random.default_rng(4)
    robot = sp.Robot(n_links=4)
    q, qd, tau = state(rng, 4)
    loads = {
        "link_forces": rng.uniform(-1, 1, (4, 2)),
        "link_torques": rng.uniform(-0.1, 0.1, 4),
        "added_mass": np.diag([0.0, 0.4]),
        "added_rotational_inertia": 2e-4,
    }
    d_q, d_qd, d_tau = robot.forward_dynamics_jacobians(q, qd, tau, **loads)
    h = 1e-6
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        column = (robot.forward_dynamics(q + e, qd, tau, **loads) - robot.forward_dynamics(q - e, qd, tau, **loads)) / (2 * h)
        np.testing.assert_allclose(d_q[:, k], column, rtol=1e-6, atol=1e-7)
        column = (robot.forward_dynamics(q, qd + e, tau, **loads) - robot.forward_dynamics(q, qd - e, tau, **loads)) / (2 * h)
        np.testing.assert_allclose(d_qd[:, k], column, rtol=1e-6, atol=1e-7)
    assert d_tau.shape == (6, 3)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"link_forces": np.zeros((3, 2))}, "link_forces"),
        ({"link_forces": np.full((4, 2), np.nan)}, "link_forces"),
        ({"link_torques": np.zeros(5)}, "link_torques"),
        ({"added_mass": np.zeros((3, 3))}, "added_mass"),
        ({"added_mass": np.array([[1.0, 2.0], [2.0, 1.0]])}, "added_inertia"),
        ({"added_mass": np.array([[1.0, 0.5], [0.0, 1.0]])}, "added_inertia"),
        ({"added_rotational_inertia": -1.0}, "added_inertia"),
        ({"added_rotational_inertia": float("inf")}, "added_rotational_inertia"),
    ],
)
def test_bad_loads_name_their_field(kwargs: dict, field: str) -> None:
    robot = sp.Robot(n_links=4)
    with pytest.raises(sp.ConfigError) as error:
        robot.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(3), **kwargs)
    assert error.value.field == field


def test_loads_of_the_wrong_type_are_type_errors() -> None:
    robot = sp.Robot(n_links=4)
    with pytest.raises(TypeError):
        robot.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(3), added_mass="heavy")
