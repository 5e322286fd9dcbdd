"""Obstacles and contact (docs/model.md §12) from Python: the World class and its errors, the
contact wrenches in forward dynamics, the ``pegs`` preset's obstacle-aided locomotion (it moves
among the pegs, not without them, and its distance holds when the step is halved), the
``channel`` preset (progress, contact forces, no lateral drift), and a scenario's world read and
written back."""

import numpy as np
import pytest

import snakepf_rs as sp

PEG = {"circle": {"center": [0.0, -0.048], "radius": 0.02}}


def test_a_world_names_its_bad_fields() -> None:
    cases = [
        ({"obstacles": [{"segment": {"from": [0, 0], "to": [0, 0]}}]}, "world.obstacles[0].segment.to"),
        ({"obstacles": [PEG, {"circle": {"center": [1, 1], "radius": -1.0}}]}, "world.obstacles[1].circle.radius"),
        ({"contact": {"stiffness": -1.0}}, "world.contact.stiffness"),
        ({"contact": {"points_per_link": 1}}, "world.contact.points_per_link"),
        ({"contact": {"stifness": 1.0}}, "world.contact"),
        ({"obstacles": [{"box": {}}]}, "world.obstacles[0]"),
    ]
    for arguments, field in cases:
        with pytest.raises(sp.ConfigError) as raised:
            sp.World(**arguments)
        assert raised.value.field.startswith(field), (arguments, raised.value.field)
    with pytest.raises(TypeError):
        sp.World(contact=[1.0])


def test_contact_wrenches_enter_forward_dynamics() -> None:
    robot = sp.Robot()
    world = sp.World(obstacles=[PEG])
    q, qd, torques = np.zeros(6), np.zeros(6), np.zeros(3)
    forces, moments = world.link_wrenches(robot, q, qd)
    assert forces.shape == (4, 2) and moments.shape == (4,)
    # The peg under the middle joint pushes up on the two middle links only, 2 mm deep at the
    # joint: f = k δ^1.5 with the default k = 1e6.
    assert np.allclose(forces[[0, 3]], 0.0) and np.all(forces[1:3, 1] > 0)
    assert forces[:, 1].sum() == pytest.approx(2 * 1e6 * 0.002**1.5, rel=1e-9)
    with_world = robot.forward_dynamics(q, qd, torques, world=world)
    given = robot.forward_dynamics(q, qd, torques, link_forces=forces, link_torques=moments)
    np.testing.assert_allclose(with_world, given, rtol=1e-12, atol=1e-12)
    assert with_world[5] > 0
    # Exact Jacobians see the contact's stiffness: pushing the robot down raises the force.
    d_q, _, _ = robot.forward_dynamics_jacobians(q, qd, torques, world=world)
    assert d_q[5, 5] < 0


def test_a_scenario_world_reads_and_writes_back() -> None:
    scenario = sp.paper_scenario()
    scenario["world"] = sp.World(obstacles=[PEG], contact={"friction": 0.5})
    complete = sp.validate_scenario(scenario)
    assert complete["world"]["contact"]["friction"] == 0.5
    assert complete["world"]["contact"]["stiffness"] == 1e6
    assert complete["world"]["obstacles"] == [PEG]
    assert sp.validate_scenario(complete) == complete
    # No world, no `world` section: a scenario reads back as it was.
    assert "world" not in sp.validate_scenario(sp.paper_scenario())
    bad = sp.paper_scenario()
    bad["world"] = {"obstacles": [{"circle": {"center": [0, 0], "radius": 0}}]}
    with pytest.raises(sp.ConfigError) as raised:
        sp.validate_scenario(bad)
    assert raised.value.field == "world.obstacles[0].circle.radius"


def test_without_obstacles_a_run_is_the_run_without_a_world() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 5.0
    plain = sp.simulate(scenario)
    scenario["world"] = {"obstacles": []}
    empty = sp.simulate(scenario)
    np.testing.assert_array_equal(plain.q, empty.q)
    assert plain.contact_force.shape == (len(plain.t), 4) and not plain.contact_force.any()
    assert plain.summary()["max_penetration"] is None


def distance(result: sp.SimulationResult) -> float:
    return float(result.q[-1, -2] - result.q[0, -2])


def test_the_pegs_preset_moves_among_the_pegs_and_not_without_them() -> None:
    scenario = sp.preset_scenario("pegs")
    among = sp.simulate(scenario)
    summary = among.summary()
    assert distance(among) > 0.3, distance(among)
    # The default contact law keeps the penetration under 5 % of the links' 3 cm radius.
    assert 0 < summary["max_penetration"] < 0.05 * 0.03
    assert summary["samples_in_contact"] > 100 and among.contact_force.max() > 1.0
    assert "contact with obstacles" in among.summary_table
    # On the isotropic floor alone no gait moves the centre of mass.
    scenario["world"]["obstacles"] = []
    alone = sp.simulate(scenario)
    assert abs(distance(alone)) < 1e-9 and np.abs(alone.q[:, -2:]).max() < 1e-9


def test_halving_the_step_keeps_the_pegs_distance() -> None:
    scenario = sp.preset_scenario("pegs")
    coarse = distance(sp.simulate(scenario))
    scenario["simulation"]["integrator"] = {"rk4": {"step": 5e-4}}
    fine = distance(sp.simulate(scenario))
    assert abs(fine - coarse) < 0.02 * abs(coarse), (coarse, fine)


def test_the_channel_guides_the_robot_without_lateral_drift() -> None:
    scenario = sp.preset_scenario("channel")
    inside = sp.simulate(scenario)
    summary = inside.summary()
    assert summary["status"] == "completed"
    assert distance(inside) > 0.5
    assert summary["samples_in_contact"] > 100 and summary["peak_contact_force"] > 0.5
    # The walls are symmetric about the path: the robot does not drift to either side.
    assert abs(inside.q[:, -1].mean()) < 2e-3 and np.abs(inside.q[:, -1]).max() < 0.04
    # The walls' pushes and friction slow the robot down.
    scenario["world"]["obstacles"] = []
    assert distance(inside) < 0.8 * distance(sp.simulate(scenario))
    # The links stay between the walls, 0.07 m either side, up to the contact's penetration.
    assert np.abs(inside.link_positions[:, :, 1]).max() < 0.07 - 0.03 + summary["max_penetration"] + 1e-9


def test_the_path_following_environment_runs_among_obstacles() -> None:
    gym = pytest.importorskip("snakepf_rs.gym")
    import pickle

    # Walls 5 cm either side of the path, where the robot starts: its undulation reaches them.
    walls = [{"segment": {"from": [-2.0, y], "to": [40.0, y]}} for y in (-0.05, 0.05)]
    start = {"initial_offset": (0.0, 0.0), "initial_heading": (0.0, 0.0)}
    free = gym.PathFollowingEnv(sp.paper_scenario(), **start)
    walled = gym.PathFollowingEnv(sp.paper_scenario(), **start, world=sp.World(obstacles=walls), render_mode="rgb_array")
    assert walled.scenario["world"]["obstacles"] == walls
    free.reset(seed=1)
    walled.reset(seed=1)
    action = np.zeros(free.action_space.shape)
    for _ in range(40):
        free.step(action)
        walled.step(action)
    q_free, _ = free.state
    q_walled, _ = walled.state
    assert not np.allclose(q_free, q_walled)
    assert np.abs(q_walled[-1]) < 0.05
    clone = pickle.loads(pickle.dumps(walled))
    clone.step(action)
    walled.step(action)
    np.testing.assert_array_equal(clone.state[0], walled.state[0])
    picture = walled.render()
    assert picture.shape == (400, 400, 3)


def test_figures_draw_the_obstacles(tmp_path) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from snakepf_rs import plotting

    scenario = sp.preset_scenario("channel")
    scenario["world"]["obstacles"].append({"circle": {"center": [0.5, 0.2], "radius": 0.05}})
    scenario["simulation"]["duration"] = 3.0
    result = sp.simulate(scenario)
    figure = plotting.path_figure(result)
    (ax,) = figure.axes
    assert len(ax.patches) == 1  # the peg
    walls = [line for line in ax.lines if line.get_linewidth() == 3 and line.get_color() == "0.6"]
    assert len(walls) == 2
    gif = plotting.animate(result, tmp_path / "channel.gif", frames=3)
    assert gif.stat().st_size > 1000


def test_the_obstacles_example_prints_its_tables() -> None:
    """examples/obstacles.py (the README's pegs and channel numbers) on short runs, so it never
    rots."""
    import pathlib
    import subprocess
    import sys

    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "obstacles.py"
    printed = subprocess.run(
        [sys.executable, str(script), "--duration", "2"], capture_output=True, text=True, check=True
    ).stdout
    for row in ("pegs 0.25 m apart (preset)", "no pegs", "c = 1", "channel without walls"):
        assert row in printed, printed
    assert "no pegs                                0.000 m" in printed
