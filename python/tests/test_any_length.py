"""Robots longer than the bindings' compiled sizes (``n_links`` > 20): the run-time-sized core
behind ``Robot`` against the independent NumPy model, the model's identities, the Jacobians,
integration, loads, closed-loop runs, the learning environments, and the errors for link counts
no robot can have."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import snakepf_rs as sp
from conftest import central, numpy_model

LONG = [21, 50, 100, 200]


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def random_state(rng: np.random.Generator, n: int):
    return rng.uniform(-0.6, 0.6, n + 2), rng.uniform(-1.0, 1.0, n + 2), rng.uniform(-0.5, 0.5, n - 1)


@pytest.mark.parametrize("n", LONG)
def test_long_robots_match_the_numpy_model(n: int) -> None:
    rng = np.random.default_rng(n)
    params = {"n_links": n, "link_mass": 0.3, "half_length": 0.05, "link_inertia": 3e-4, "ct": 1.5, "cn": 12.0}
    robot = sp.Robot(**params)
    assert (robot.n_links, robot.n_dof) == (n, n + 2)
    q, qd, torques = random_state(rng, n)
    ref = numpy_model(params, q, qd, torques)
    assert relative(robot.mass_matrix(q), ref["metric"]) < 1e-10
    assert relative(robot.coriolis(q, qd), ref["coriolis"]) < 1e-10
    assert relative(robot.dissipative_force(q, qd), ref["friction"]) < 1e-10
    # The solve of an (N+2)-square metric loses a digit or two per decade of N in the dense
    # reference; the chain solve does not.
    assert relative(robot.forward_dynamics(q, qd, torques), ref["qdd"]) < 1e-8
    assert relative(robot.link_positions(q), ref["positions"]) < 1e-12
    tau = robot.inverse_dynamics(q, qd, ref["qdd"])
    assert np.allclose(tau, np.concatenate([torques, np.zeros(3)]), atol=1e-8)
    assert np.array_equal(robot.joint_torques(q, qd, ref["qdd"]), tau[: n - 1])


def test_a_long_robot_keeps_the_models_identities() -> None:
    rng = np.random.default_rng(30)
    n = 30
    robot = sp.Robot(n_links=n)
    q, qd, _ = random_state(rng, n)
    first = robot.christoffel(q, kind=1)
    assert first.shape == (n + 2, n + 2, n + 2)
    assert np.allclose(np.einsum("kij,i,j->k", first, qd, qd), robot.coriolis(q, qd), rtol=1e-10, atol=1e-12)
    second = robot.christoffel(q, kind=2)
    assert np.allclose(np.einsum("kl,lij->kij", robot.mass_matrix(q), second), first, atol=1e-11)
    h = 1e-6
    derivatives = robot.mass_matrix_derivatives(q)
    for k in (0, n // 2, n - 2):
        e = np.zeros(n + 2)
        e[k] = h
        fd = (robot.mass_matrix(q + e) - robot.mass_matrix(q - e)) / (2 * h)
        assert np.allclose(derivatives[k], fd, atol=1e-8)
    assert not derivatives[n - 1].any() and not derivatives[n].any()
    assert robot.dissipative_force(q, qd) @ qd >= 0.0
    assert np.allclose(robot.damping_matrix(q) @ qd, robot.dissipative_force(q, qd), atol=1e-11)
    assert np.isclose(robot.kinetic_energy(q, qd), 0.5 * qd @ robot.mass_matrix(q) @ qd, rtol=1e-12)
    assert np.allclose(robot.linear_momentum(qd), n * 0.5 * qd[n:])


@pytest.mark.parametrize("swims", [False, True])
def test_partial_linearization_of_a_long_robot_gives_the_commanded_accelerations(swims: bool) -> None:
    rng = np.random.default_rng(50)
    n = 50
    if swims:
        fluid = sp.fluid_coefficients(0.07, (0.03, 0.05))
        fluid["current"] = [0.0, 0.05]
        robot = sp.Robot(n_links=n, half_length=0.07, fluid=fluid)
    else:
        robot = sp.Robot(n_links=n)
    q, qd, _ = random_state(rng, n)
    pfl = robot.partial_linearization(q, qd)
    vartheta = rng.uniform(-3, 3, n - 1)
    torques = pfl["m_bar"] @ vartheta + pfl["torque_offset"]
    qdd = robot.forward_dynamics(q, qd, torques)
    assert np.allclose(qdd[: n - 1], vartheta, atol=1e-8)
    assert np.isclose(qdd[n - 1], pfl["f"][0] + pfl["beta"] @ vartheta, atol=1e-8)
    assert np.allclose(pfl["beta"], robot.beta(q))


def test_jacobians_of_a_long_robot_match_central_differences() -> None:
    rng = np.random.default_rng(25)
    n = 25
    robot = sp.Robot(n_links=n)
    q, qd, tau = random_state(rng, n)

    d_q, d_qd, d_tau = robot.forward_dynamics_jacobians(q, qd, tau)
    assert d_q.shape == (n + 2, n + 2) and d_tau.shape == (n + 2, n - 1)
    assert relative(central(lambda x: robot.forward_dynamics(x, qd, tau), q), d_q) < 1e-6
    assert relative(central(lambda x: robot.forward_dynamics(q, x, tau), qd), d_qd) < 1e-6
    assert relative(central(lambda x: robot.forward_dynamics(q, qd, x), tau), d_tau) < 1e-6
    params = robot.forward_dynamics_parameter_jacobian(q, qd, tau)
    assert params.shape == (n + 2, 4)
    heavier = sp.Robot(n_links=n, link_mass=0.5 + 1e-6).forward_dynamics(q, qd, tau)
    lighter = sp.Robot(n_links=n, link_mass=0.5 - 1e-6).forward_dynamics(q, qd, tau)
    assert relative((heavier - lighter) / 2e-6, params[:, 0]) < 1e-6


def test_a_long_robot_integrates_and_dissipates() -> None:
    n = 40
    robot = sp.Robot(n_links=n)
    rng = np.random.default_rng(40)
    q0, qd0, _ = random_state(rng, n)
    qs, qds = sp.rollout(robot, q0, qd0, np.zeros((200, n - 1)), 1e-3)
    assert qs.shape == qds.shape == (201, n + 2)
    energies = [robot.kinetic_energy(q, qd) for q, qd in zip(qs, qds)]
    assert np.all(np.diff(energies) < 0.0)  # friction only: the energy falls at every step
    q, qd = q0, qd0
    for k in range(3):
        q, qd = sp.step(robot, q, qd, np.zeros(n - 1), 1e-3)
        assert np.array_equal(qs[k + 1], q) and np.array_equal(qds[k + 1], qd)
    # Without friction the energy and the angular momentum are conserved up to RK4's error,
    # which falls as h⁴ (this chain whips its joints up to 30 rad/s in 0.5 s); the linear
    # momentum is conserved exactly (no force on p).
    frictionless = sp.Robot(n_links=n, ct=0.0, cn=0.0)
    energy, spin = frictionless.kinetic_energy(q0, qd0), frictionless.angular_momentum(q0, qd0)
    drifts = []
    for dt in (1e-3, 5e-4):
        qs, qds = sp.rollout(frictionless, q0, qd0, np.zeros((round(0.5 / dt), n - 1)), dt)
        drifts.append((
            abs(frictionless.kinetic_energy(qs[-1], qds[-1]) - energy) / energy,
            abs(frictionless.angular_momentum(qs[-1], qds[-1]) - spin),
        ))
        assert np.array_equal(frictionless.linear_momentum(qds[-1]), frictionless.linear_momentum(qd0))
    assert drifts[0][0] < 1e-6 and drifts[0][1] < 1e-4
    for coarse, fine in zip(*drifts):
        assert 12.0 < coarse / fine < 20.0  # 2⁴ = 16


def test_loads_on_a_long_robot_are_read_at_its_length() -> None:
    n = 30
    robot = sp.Robot(n_links=n)
    rng = np.random.default_rng(31)
    q, qd, tau = random_state(rng, n)
    forces = rng.uniform(-0.2, 0.2, (n, 2))
    loaded = robot.forward_dynamics(q, qd, tau, link_forces=forces, link_torques=np.zeros(n))
    # A force on the links is the generalised force J_iᵀ f_i: on p, its sum over the links.
    plain = robot.forward_dynamics(q, qd, tau)
    assert np.allclose((loaded - plain)[n:] * n * 0.5, forces.sum(axis=0), atol=1e-12)
    heavier = robot.forward_dynamics(q, qd, tau, added_mass=np.zeros((n, 2, 2)), added_rotational_inertia=0.0)
    assert np.allclose(heavier, plain, atol=1e-12)
    with pytest.raises(sp.ConfigError, match=rf"\({n}, 2\)") as info:
        robot.forward_dynamics(q, qd, tau, link_forces=np.zeros((n - 1, 2)))
    assert info.value.field == "link_forces"
    with pytest.raises(sp.ConfigError) as info:
        robot.forward_dynamics(q, qd, tau, added_mass=np.zeros((4, 2, 2)))
    assert info.value.field == "added_mass"
    with pytest.raises(sp.ConfigError) as info:
        robot.forward_dynamics(q[:-1], qd, tau)
    assert info.value.field == "q" and f"length {n + 2}" in str(info.value)


@pytest.mark.parametrize("n_links", [1, 0, -1, 10**9, 10_001])
def test_impossible_link_counts_are_config_errors(n_links: int) -> None:
    with pytest.raises(sp.ConfigError) as info:
        sp.Robot(n_links=n_links)
    assert info.value.field == "robot.n_links"
    assert "n_links" in str(info.value)


def long_robot_scenario(n: int, duration: float) -> dict:
    """The scaled paper preset for `n` links with its gait spread over the body: one and a half
    waves (`phase_shift = 2π·1.5/(n − 1)`), 0.2 rad per joint; the gains `k = 2`, `γ = 15` for
    every joint (the preset's own)."""
    scenario = sp.preset_scenario("paper", n_links=n, scaled=True)
    scenario["controller"]["gait"]["phase_shift"] = 2 * np.pi * 1.5 / (n - 1)
    scenario["controller"]["gait"]["amplitude"] = 0.2
    scenario["simulation"]["duration"] = duration
    return scenario


def test_a_thirty_link_robot_follows_its_path_from_python() -> None:
    """Closed loop beyond the compiled sizes: the 30-link robot of tests/long_robots.rs turns to
    its path, reaches it (within 5 cm in about 18 s) and is on it at the end of 120 s."""
    scenario = long_robot_scenario(30, 120.0)
    assert scenario["controller"]["joint_control"]["k"] == [2.0] * 29
    result = sp.simulate(scenario)
    assert result.q.shape == (2401, 32)
    assert result.torques.shape == (2401, 29)
    assert result.link_positions.shape == (2401, 30, 2)
    assert result.summary()["status"] == "completed"
    assert result.summary()["path_entry_time"] < 30.0
    assert abs(result.summary()["final_cross_track"]) < 0.05


def test_a_controller_of_a_long_robot_is_the_simulations_law() -> None:
    """`Controller.step` at N = 25 gives the torques the simulation records at t = 0, and its
    Jacobians match central differences."""
    scenario = long_robot_scenario(25, 0.05)
    result = sp.simulate(scenario)
    controller = sp.Controller(scenario)
    assert controller.n_links == 25
    q0, qd0 = result.q[0], result.qd[0]
    torques = controller.step(0.0, q0, qd0)
    np.testing.assert_array_equal(torques, result.torques[0])
    # Continuous switching, so that the law is differentiable.
    scenario["controller"]["switching"] = "tanh"
    smooth = sp.Controller(scenario)
    rng = np.random.default_rng(3)
    q, qd = q0 + 0.1 * rng.standard_normal(27), 0.1 * rng.standard_normal(27)
    tau, d_q, d_qd = smooth.torque_jacobians(0.5, q, qd)
    assert d_q.shape == (24, 27) and d_qd.shape == (24, 27)
    for k in (0, 12, 24, 26):
        step = np.zeros(27)
        step[k] = 1e-6
        numeric = (smooth.torque_jacobians(0.5, q + step, qd)[0] - smooth.torque_jacobians(0.5, q - step, qd)[0]) / 2e-6
        np.testing.assert_allclose(d_q[:, k], numeric, rtol=1e-5, atol=1e-6 * np.abs(tau).max())


def test_a_batch_mixes_fixed_and_run_time_sizes() -> None:
    scenarios = [long_robot_scenario(n, 0.2) for n in (4, 21, 40)]
    results = sp.simulate_batch(scenarios)
    assert [r.torques.shape[1] for r in results] == [3, 20, 39]
    assert all(r.summary()["status"] == "completed" for r in results)


def test_run_time_documents_fill_and_check_their_lists() -> None:
    scenario = sp.paper_scenario(n_links=50)
    assert len(scenario["initial"]["q"]) == 52 and scenario["initial"]["q"][-1] == -5.0
    del scenario["controller"]["joint_control"]["k"]
    del scenario["initial"]["qd"]
    complete = sp.validate_scenario(scenario)
    assert complete["controller"]["joint_control"]["k"] == [2.0] * 49
    assert complete["initial"]["qd"] == [0.0] * 52
    scenario["controller"]["joint_control"]["gamma"] = [15.0] * 3
    with pytest.raises(sp.ConfigError) as info:
        sp.simulate(scenario)
    assert info.value.field == "controller.joint_control.gamma"
    assert "49" in str(info.value)


def test_a_thirty_link_environment_is_its_simulation_and_pickles() -> None:
    """The learning environment beyond the compiled sizes (the run-time core): in the `none`
    mode it is the simulation step for step, its spaces have one entry per joint, it pickles and
    continues to the bit, and a vector of them steps as the single environments do."""
    gym = pytest.importorskip("snakepf_rs.gym")
    n = 30
    scenario = long_robot_scenario(n, 1.0)
    scenario["simulation"]["output_interval"] = 0.05
    result = sp.simulate(scenario)
    env = gym.PathFollowingEnv(scenario, action="none", corridor=10.0)
    env.reset(seed=0)
    env.unwrapped._env.reset_to(result.q[0], result.qd[0])
    for k in range(1, len(result.t)):
        env.step(np.zeros(0))
        q, qd = env.state
        np.testing.assert_array_equal(q, result.q[k])
        np.testing.assert_array_equal(qd, result.qd[k])

    options = {"action": "torque", "time_limit": 2.0, "torque_bound": 0.5}
    torque = gym.PathFollowingEnv(scenario, **options)
    assert torque.n_links == n
    assert torque.action_space.shape == (n - 1,)
    assert torque.observation_space.shape == (2 * (n - 1) + 4,)
    torque.reset(seed=3)
    action = 0.2 * np.sin(np.arange(n - 1))
    for _ in range(3):
        torque.step(action)
    clone = pickle.loads(pickle.dumps(torque))
    for _ in range(3):
        a, b = torque.step(-action), clone.step(-action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
    with pytest.raises(ValueError, match="action"):
        torque.step(action[:-1])

    vector = gym.PathFollowingVectorEnv(2, scenario, threads=2, **options)
    singles = [gym.PathFollowingEnv(scenario, **options) for _ in range(2)]
    observations, _ = vector.reset(seed=[5, 6])
    for i, single in enumerate(singles):
        np.testing.assert_array_equal(observations[i], single.reset(seed=5 + i)[0])
    stepped = vector.step(np.stack([action, -action]))
    for i, single in enumerate(singles):
        np.testing.assert_array_equal(stepped[0][i], single.step(action * (1 - 2 * i))[0])


def test_contacts_act_on_a_long_robot() -> None:
    """A peg under the middle joint of a straight 30-link robot pushes on the two links beside
    it only, and the world's wrenches are the loads forward dynamics takes."""
    n = 30
    robot = sp.Robot(n_links=n)
    # Straight along x, centred at the origin: joint k (between links k+1 and k+2, 0-based
    # k = n/2 - 1) sits at x = 0; a peg 2 mm into the links' 3 cm radius below it.
    world = sp.World(obstacles=[{"circle": {"center": [0.0, -0.048], "radius": 0.02}}])
    q, qd, torques = np.zeros(n + 2), np.zeros(n + 2), np.zeros(n - 1)
    forces, moments = world.link_wrenches(robot, q, qd)
    assert forces.shape == (n, 2) and moments.shape == (n,)
    touched = np.flatnonzero(np.abs(forces).sum(axis=1) > 0)
    assert list(touched) == [n // 2 - 1, n // 2]
    assert forces[:, 1].sum() == pytest.approx(2 * 1e6 * 0.002**1.5, rel=1e-9)
    with_world = robot.forward_dynamics(q, qd, torques, world=world)
    given = robot.forward_dynamics(q, qd, torques, link_forces=forces, link_torques=moments)
    np.testing.assert_allclose(with_world, given, rtol=1e-12, atol=1e-12)
    d_q, _, _ = robot.forward_dynamics_jacobians(q, qd, torques, world=world)
    assert d_q[n + 1, n + 1] < 0


def test_a_long_robot_pickles_and_copies() -> None:
    import copy

    robot = sp.Robot(n_links=120, link_mass=0.2)
    for clone in (pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot)):
        assert clone.params() == robot.params()
        q = np.linspace(-0.3, 0.3, 122)
        assert np.array_equal(clone.forward_dynamics(q, q, np.zeros(119)), robot.forward_dynamics(q, q, np.zeros(119)))
