"""Hostile input at every entry point, in a subprocess: the interpreter survives, every failure
is a SnakeError or TypeError (never a Rust panic), and property tests with hypothesis."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import snakepf_rs as sp

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

HOSTILE_SCRIPT = textwrap.dedent(
    """
    import itertools, math, sys
    import numpy as np
    import snakepf_rs as sp

    values = [None, "x", b"x", 1, -1, 0, 2**70, 1.5, math.nan, math.inf, -math.inf, [], [1.0], [math.nan] * 6,
              np.zeros(6), np.zeros((6, 1)), np.zeros(0), np.full(6, np.inf), np.zeros(6, dtype=complex),
              np.array(["a"] * 6), {}, {"robot": None}, object(), np.zeros(22), np.zeros((3, 3))]
    robot = sp.Robot()
    controller = sp.Controller(sp.paper_scenario())
    calls = {
        "Robot": lambda v: sp.Robot(n_links=v),
        "Robot.link_mass": lambda v: sp.Robot(link_mass=v),
        "mass_matrix": lambda v: robot.mass_matrix(v),
        "christoffel": lambda v: robot.christoffel(np.zeros(6), kind=v),
        "coriolis": lambda v: robot.coriolis(np.zeros(6), v),
        "forward_dynamics": lambda v: robot.forward_dynamics(np.zeros(6), np.zeros(6), v),
        "inverse_dynamics": lambda v: robot.inverse_dynamics(v, np.zeros(6), np.zeros(6)),
        "step": lambda v: sp.step(robot, np.zeros(6), np.zeros(6), np.zeros(3), v),
        "rollout": lambda v: sp.rollout(robot, np.zeros(6), np.zeros(6), v, 1e-3),
        "Controller": lambda v: sp.Controller(v),
        "Controller.step": lambda v: controller.step(v, np.zeros(6), np.zeros(6)),
        "Controller.step.q": lambda v: controller.step(0.0, v, np.zeros(6)),
        "Controller.step.dt": lambda v: controller.step(0.0, np.zeros(6), np.zeros(6), v),
        "simulate": lambda v: sp.simulate(v),
        "simulate_batch": lambda v: sp.simulate_batch([v]),
        "paper_scenario": lambda v: sp.paper_scenario(v),
        "validate_scenario": lambda v: sp.validate_scenario(v),
    }
    bad = []
    count = 0
    for (name, call), value in itertools.product(calls.items(), values):
        count += 1
        try:
            call(value)
        except (sp.SnakeError, TypeError, OverflowError):
            pass
        except BaseException as error:  # a PanicException is a BaseException
            bad.append(f"{name}({value!r:.40}): {type(error).__name__}: {error}")
    print(count)
    print("\\n".join(bad))
    sys.exit(1 if bad else 0)
    """
)


def test_every_entry_point_survives_hostile_input() -> None:
    done = subprocess.run([sys.executable, "-c", HOSTILE_SCRIPT], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert int(done.stdout.split()[0]) > 400


finite = st.floats(min_value=-3.0, max_value=3.0, allow_nan=False)


@st.composite
def robots_and_states(draw):
    n = draw(st.integers(min_value=2, max_value=20))
    params = dict(
        n_links=n,
        link_mass=draw(st.floats(0.05, 5.0)),
        half_length=draw(st.floats(0.02, 0.5)),
        link_inertia=draw(st.floats(1e-4, 0.1)),
        ct=draw(st.floats(0.0, 10.0)),
        cn=draw(st.floats(0.0, 50.0)),
    )
    q = np.array(draw(st.lists(finite, min_size=n + 2, max_size=n + 2)))
    qd = np.array(draw(st.lists(finite, min_size=n + 2, max_size=n + 2)))
    torques = np.array(draw(st.lists(finite, min_size=n - 1, max_size=n - 1)))
    return params, q, qd, torques


@settings(max_examples=300, deadline=None)
@given(robots_and_states())
def test_dynamics_invariants_hold_for_random_robots(case) -> None:
    params, q, qd, torques = case
    robot = sp.Robot(**params)
    g = robot.mass_matrix(q)
    assert np.array_equal(g, g.T)
    assert np.linalg.eigvalsh(g).min() > 0
    assert robot.friction(q, qd) @ qd >= -1e-12 * max(1.0, np.abs(qd).max() ** 2)
    qdd = robot.forward_dynamics(q, qd, torques)
    tau = robot.inverse_dynamics(q, qd, qdd)
    scale = max(1.0, np.abs(tau).max())
    assert np.allclose(tau, np.concatenate([torques, np.zeros(3)]), atol=1e-8 * scale)
    pfl = robot.partial_linearization(q, qd)
    vartheta = torques  # any joint accelerations
    psi = pfl["m_bar"] @ vartheta + pfl["torque_offset"]
    assert np.allclose(robot.forward_dynamics(q, qd, psi)[: params["n_links"] - 1], vartheta, atol=1e-7 * max(1, np.abs(psi).max()))


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(["link_mass", "half_length", "link_inertia", "ct", "cn"]),
    st.one_of(st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.floats(max_value=-1e-300), st.just(0.0)),
)
def test_invalid_parameters_raise_config_error(field: str, value: float) -> None:
    if value == 0.0 and field in ("ct", "cn"):
        sp.Robot(**{field: value})  # zero friction is valid
        return
    with pytest.raises(sp.ConfigError) as info:
        sp.Robot(**{field: value})
    assert info.value.field == f"robot.{field}"


@settings(max_examples=150, deadline=None)
@given(st.integers(min_value=2, max_value=20), st.integers(min_value=0, max_value=40))
def test_wrong_lengths_raise_config_error(n: int, length: int) -> None:
    robot = sp.Robot(n_links=n)
    if length == n + 2:
        robot.mass_matrix(np.zeros(length))
        return
    with pytest.raises(sp.ConfigError) as info:
        robot.mass_matrix(np.zeros(length))
    assert info.value.field == "q"
