"""The Gymnasium environments: API conformance, determinism, autoreset, pickling, and the
vector environment against Gymnasium's own SyncVectorEnv."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import snakepf_rs as sp  # noqa: E402
from snakepf_rs.gym import ENV_ID, PathFollowingEnv, PathFollowingVectorEnv  # noqa: E402

MODES = ["offset", "gait", "torque", "none"]


def rollout(env, actions, seed):
    """Observations and rewards of `env` under `actions` from reset(seed)."""
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("mode", MODES)
def test_check_env_passes(mode: str) -> None:
    from gymnasium.utils.env_checker import check_env

    env = PathFollowingEnv(action=mode, time_limit=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium recommends normalised Box actions; ours are in physical units (see the docs).
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space")
        check_env(env, skip_render_check=True)


def test_make_by_id() -> None:
    env = gymnasium.make(ENV_ID, action="gait", time_limit=2.0)
    assert env.spec.id == "snakepf/PathFollowing-v0"
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.action_space.shape == (3,)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert np.isfinite(reward) and not terminated and not truncated
    assert set(info) >= {"time", "along_track", "cross_track", "progress", "squared_cross_track", "work"}


def test_the_defaults_are_the_cores() -> None:
    """With no keyword, the Gymnasium class's configuration is the core's default one (the
    keyword defaults are read from it, not written twice)."""
    import json

    from snakepf_rs._snakepf_rs import Environment

    core = json.loads(Environment(sp.paper_scenario()).config_json)
    assert PathFollowingEnv().config == core
    assert core["control_period"] == 0.05 and core["initial_heading"] == [-np.pi / 6, np.pi / 6]


def test_spaces_follow_the_scenario() -> None:
    env = PathFollowingEnv(action="gait")
    alpha, omega = np.pi / 6, 80 * np.pi / 180
    np.testing.assert_allclose(env.action_space.low, [-2 * alpha, 0, 0])
    np.testing.assert_allclose(env.action_space.high, [2 * alpha, 2 * alpha, 2 * omega])
    assert PathFollowingEnv(offset_bound=0.2).action_space.high.tolist() == [0.2]
    assert env.observation_space.shape == (2 * 3 + 4,)
    limited = sp.paper_scenario()
    limited["controller"]["joint_control"]["torque_limit"] = 0.3
    assert PathFollowingEnv(limited, action="torque").action_space.high.tolist() == [0.3] * 3
    assert PathFollowingEnv(limited, action="torque", torque_bound=2.0).action_space.high[0] == 2.0
    six = sp.paper_scenario(n_links=6)
    env = PathFollowingEnv(six, action="torque")
    assert env.action_space.shape == (5,) and env.observation_space.shape == (14,)


def test_reset_draws_reproducibly_from_the_ranges() -> None:
    env = PathFollowingEnv(initial_offset=(0.2, 0.4), initial_heading=(-0.1, 0.1))
    starts = []
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        again, _ = env.reset(seed=seed)
        np.testing.assert_array_equal(obs, again)
        starts.append(obs[-4:-2])
    starts = np.array(starts)
    assert (starts[:, 1] >= 0.2).all() and (starts[:, 1] <= 0.4).all()
    assert (np.abs(starts[:, 0]) <= 0.1 + 1e-12).all()
    assert len(np.unique(starts[:, 1])) == 20
    obs, _ = env.reset(seed=0, options={"offset": 1.0, "heading": 0.0})
    assert obs[-3] == pytest.approx(1.0) and obs[-4] == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError, match="speed"):
        env.reset(options={"speed": 1.0})


@pytest.mark.parametrize("mode", MODES)
def test_same_seed_same_episode(mode: str) -> None:
    env = PathFollowingEnv(action=mode, time_limit=2.0)
    rng = np.random.default_rng(5)
    actions = [env.action_space.low + (env.action_space.high - env.action_space.low) * rng.random(env.action_space.shape) for _ in range(40)]
    a = rollout(env, actions, seed=11)
    b = rollout(PathFollowingEnv(action=mode, time_limit=2.0), actions, seed=11)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = rollout(env, actions, seed=12)
    assert not np.array_equal(a[0][0], c[0][0])


def test_pickled_environment_continues_identically() -> None:
    env = PathFollowingEnv(action="gait", time_limit=3.0)
    env.reset(seed=2)
    for _ in range(10):
        env.step(np.array([0.2, 0.4, 1.0]))
    clone = pickle.loads(pickle.dumps(env))
    assert clone.time == env.time
    for _ in range(10):
        a = env.step(np.array([-0.1, 0.5, 1.5]))
        b = clone.step(np.array([-0.1, 0.5, 1.5]))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
    # The random stream travels too: the next reset draws the same start.
    np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])


def test_an_episode_pickled_before_the_friction_estimate_still_loads() -> None:
    """Pickles of earlier versions hold the episode without its last entry (the friction
    estimate, `None` for a controller that does not adapt): they load, and continue to the bit."""
    env = PathFollowingEnv(action="gait", time_limit=3.0)
    env.reset(seed=4)
    for _ in range(5):
        env.step(np.array([0.2, 0.4, 1.0]))
    native = env._env
    kind, arguments, state = native.__reduce__()
    assert len(state) == 12 and state[-1] is None
    earlier = kind(*arguments)
    earlier.__setstate__(state[:-1])
    assert earlier.__reduce__()[2] == state
    with pytest.raises(ValueError, match="length 12"):
        earlier.__setstate__(state[:5])


def test_none_mode_is_simulate() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"] = {"duration": 1.0, "output_interval": 0.05}
    result = sp.simulate(scenario)
    env = PathFollowingEnv(scenario, action="none", corridor=10.0)
    env.reset(seed=0)
    obs, _ = env.unwrapped._env.reset_to(result.q[0], result.qd[0])
    for k in range(1, len(result.t)):
        env.step(np.zeros(0))
        q, qd = env.state
        np.testing.assert_array_equal(q, result.q[k])
        np.testing.assert_array_equal(qd, result.qd[k])


def test_divergence_terminates_with_the_reason() -> None:
    light = sp.paper_scenario()
    light["robot"]["ct"], light["robot"]["cn"] = 0.3, 3.0
    env = PathFollowingEnv(light, action="none", corridor=10.0)
    env.reset(seed=0, options={"offset": -5.0, "heading": 0.0})
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(np.zeros(0))
        if terminated:
            break
    assert terminated and "diverged" in info["termination"]
    assert np.isfinite(obs).all() and env.observation_space.contains(obs)
    assert reward < -env.config["reward"]["termination"] + 1.0


def test_leaving_the_corridor_terminates() -> None:
    env = PathFollowingEnv(corridor=0.55)
    env.reset(seed=0, options={"offset": 0.5, "heading": np.pi / 2})
    for _ in range(2000):
        obs, _, terminated, truncated, info = env.step(np.zeros(1))
        if terminated:
            break
    assert terminated and "corridor" in info["termination"]
    assert obs[-3] == pytest.approx(0.55)


def test_truncation_at_the_time_limit() -> None:
    env = PathFollowingEnv(time_limit=0.5)
    env.reset(seed=0)
    flags = [env.step(np.zeros(1))[3] for _ in range(10)]
    assert flags == [False] * 9 + [True]


def test_bad_input_is_named() -> None:
    env = PathFollowingEnv(action="gait")
    env.reset(seed=0)
    with pytest.raises(sp.ConfigError, match="action") as error:
        env.step(np.zeros(2))
    assert error.value.field == "action"
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([0.0, np.nan, 1.0]))
    with pytest.raises(TypeError):
        env.step("fast")
    with pytest.raises(sp.ConfigError) as error:
        PathFollowingEnv(corridor=-1.0)
    assert error.value.field == "environment.corridor"
    with pytest.raises(sp.ConfigError) as error:
        PathFollowingEnv(reward={"speed": 1.0})
    assert error.value.field == "environment.reward.speed"
    with pytest.raises(sp.ConfigError, match="action"):
        PathFollowingEnv(action="steer")
    adaptive = sp.paper_scenario()
    adaptive["simulation"] = {"integrator": "dormand_prince"}
    adaptive["controller"]["switching"] = "saturation"
    with pytest.raises(sp.ConfigError) as error:
        PathFollowingEnv(adaptive)
    assert error.value.field == "simulation.integrator"
    with pytest.raises(ValueError, match="render"):
        PathFollowingEnv(render_mode="human")
    with pytest.raises(sp.ConfigError):
        PathFollowingVectorEnv(0)
    with pytest.raises(ValueError, match="DISABLED"):
        PathFollowingVectorEnv(2, autoreset_mode="disabled")
    with pytest.raises(ValueError, match="same_step"):
        PathFollowingVectorEnv(2, autoreset_mode="sometimes")
    assert PathFollowingVectorEnv(1, autoreset_mode="same_step").metadata["autoreset_mode"].name == "SAME_STEP"
    vec = PathFollowingVectorEnv(2)
    vec.reset(seed=0)
    with pytest.raises(sp.ConfigError, match=r"shape \(2, 1\)"):
        vec.step(np.zeros((3, 1)))


def _random_actions(space, steps, seed):
    rng = np.random.default_rng(seed)
    return [space.low + (space.high - space.low) * rng.random(space.shape) for _ in range(steps)]


@pytest.mark.parametrize(
    "mode, autoreset",
    [("offset", "NEXT_STEP"), ("torque", "NEXT_STEP"), ("offset", "SAME_STEP")],
)
def test_vector_env_equals_sync_vector_env(mode: str, autoreset: str) -> None:
    options = {"action": mode, "time_limit": 0.5, "initial_offset": (-1.0, 1.0)}
    n = 3
    autoreset_mode = gymnasium.vector.AutoresetMode[autoreset]
    vec = PathFollowingVectorEnv(n, threads=2, autoreset_mode=autoreset_mode, **options)
    sync = gymnasium.vector.SyncVectorEnv(
        [lambda: PathFollowingEnv(**options) for _ in range(n)],
        autoreset_mode=autoreset_mode,
    )
    a, _ = vec.reset(seed=7)
    b, _ = sync.reset(seed=7)
    np.testing.assert_array_equal(a, b)
    # Across two autoresets (episodes of 10 steps).
    finals = 0
    for action in _random_actions(vec.action_space, 25, seed=1):
        va = vec.step(action)
        sa = sync.step(action)
        for x, y in zip(va[:4], sa[:4]):
            np.testing.assert_array_equal(x, y)
        if "final_obs" in sa[4]:
            finals += 1
            np.testing.assert_array_equal(va[4]["_final_obs"], sa[4]["_final_obs"])
            for x, y in zip(va[4]["final_obs"][sa[4]["_final_obs"]], sa[4]["final_obs"][sa[4]["_final_obs"]]):
                np.testing.assert_array_equal(x, y)
    assert finals == (2 if autoreset == "SAME_STEP" else 0)
    assert vec.metadata["autoreset_mode"] == autoreset_mode


def test_vector_env_autoreset_and_threads() -> None:
    options = {"time_limit": 0.25}
    one = PathFollowingVectorEnv(4, threads=1, **options)
    two = PathFollowingVectorEnv(4, threads=2, **options)
    assert (one.threads, two.threads) == (1, 2)
    oa, _ = one.reset(seed=3)
    ob, _ = two.reset(seed=3)
    np.testing.assert_array_equal(oa, ob)
    actions = _random_actions(one.action_space, 12, seed=2)
    for k, action in enumerate(actions):
        a = one.step(action)
        b = two.step(action)
        for x, y in zip(a[:4], b[:4]):
            np.testing.assert_array_equal(x, y)
        obs, rewards, terminated, truncated, _ = a
        if k == 4:
            assert truncated.all() and not terminated.any()
        if k == 5:
            # The step after the end resets: reward 0, neither flag, a fresh straight robot.
            assert (rewards == 0).all() and not truncated.any() and not terminated.any()
            np.testing.assert_array_equal(obs[:, :6], 0.0)
            assert (np.abs(obs[:, -3]) <= 0.5).all()
        if k == 6:
            assert (rewards != 0).all()


def test_vector_env_reports_terminations() -> None:
    light = sp.paper_scenario()
    light["robot"]["ct"], light["robot"]["cn"] = 0.3, 3.0
    vec = PathFollowingVectorEnv(2, light, action="none", initial_offset=(-0.1, 0.1))
    vec.reset(seed=0)
    for _ in range(200):
        _, _, terminated, _, infos = vec.step(np.zeros((2, 0)))
        if terminated.any():
            break
    assert terminated.any()
    assert infos["_termination"].tolist() == terminated.tolist()
    assert all("diverged" in m for m in infos["termination"][terminated])


def test_throughput_benchmark_runs() -> None:
    """benches/gym_throughput.py (the README's numbers) in its smoke mode, so it never rots."""
    import pathlib
    import runpy
    import sys

    script = pathlib.Path(__file__).resolve().parents[2] / "benches" / "gym_throughput.py"
    argv = sys.argv
    sys.argv = [str(script), "--quick"]
    try:
        with pytest.raises(SystemExit) as done:
            runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.argv = argv
    assert done.value.code == 0


def learning_example():
    """examples/learn_steering.py as a module."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / "learn_steering.py"
    spec = importlib.util.spec_from_file_location("learn_steering", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return path, module


#: A tiny training run: enough directions that the update sums several products.
TINY_TRAINING = ["--iterations", "4", "--directions", "3", "--top", "2", "--starts", "1", "--episode-length", "5"]


def test_learning_example_runs() -> None:
    """examples/learn_steering.py's pieces at a tiny size (the README's run is the full one)."""
    import io

    _, module = learning_example()
    log = io.StringIO()
    theta, curve, evaluations = module.train(module.parse_arguments(TINY_TRAINING), log=log)
    assert theta.shape == (11,) and np.isfinite(theta).all() and np.any(theta != 0)
    assert len(curve) == 4 and [i for i, _ in evaluations] == [0, 4]
    assert "iteration 4/4: mean return" in log.getvalue()
    paper = module.evaluate("none", None, {"time_limit": 5.0})
    assert paper["return"].shape == (16,) and np.isfinite(paper["return"]).all()
    assert (paper["distance"] > 0).all()


def test_learning_examples_policy_update_needs_no_blas() -> None:
    """The update and the policy's offsets are correctly rounded sums of IEEE products: the
    same bits as an element-by-element Python reference (BLAS's `@` sums in an order its
    CPU-specific kernel chooses)."""
    import math

    _, module = learning_example()
    rng = np.random.default_rng(7)
    theta, deltas = rng.standard_normal(11), rng.standard_normal((5, 11))
    plus, minus = rng.standard_normal(5) * 10, rng.standard_normal(5) * 10
    best = sorted(range(5), key=lambda k: -max(plus[k], minus[k]))[:3]
    returns = [float(plus[k]) for k in best] + [float(minus[k]) for k in best]
    centre = math.fsum(returns) / 6
    sigma = math.sqrt(math.fsum((r - centre) ** 2 for r in returns) / 6) + 1e-8
    step = [math.fsum((float(plus[k]) - float(minus[k])) * float(deltas[k, i]) for k in best) for i in range(11)]
    expected = [float(theta[i]) + 0.05 / (3 * sigma) * step[i] for i in range(11)]
    assert module.ars_update(theta, deltas, plus, minus, 3, 0.05).tolist() == expected
    policies, observations = rng.standard_normal((4, 11)), rng.standard_normal((4, 10))
    offsets = [
        math.fsum(float(p[i]) * float(o[i] / module.SCALE[i]) for i in range(10)) + float(p[10])
        for p, o in zip(policies, observations)
    ]
    assert module.policy_offsets(policies, observations).tolist() == offsets


def test_learning_example_is_the_same_on_any_blas_kernel_thread_count_and_load(tmp_path) -> None:
    """The learning example run three times at once (each a load on the others, beside a busy
    process): with OpenBLAS's SSE3 kernels, its AVX2 ones where the CPU has them and the
    machine's own, on 1 and 2 threads; the same policy to the bit and the same table. Before,
    OpenBLAS's Haswell and SkylakeX kernels gave the README's run mean returns 38.95 and 44.39."""
    import os
    import pathlib
    import subprocess
    import sys

    path, _ = learning_example()
    flags = pathlib.Path("/proc/cpuinfo").read_text() if pathlib.Path("/proc/cpuinfo").exists() else ""
    kernels = [None, "Prescott"] + (["Haswell"] if " avx2" in flags else [])
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        runs = []
        for index, kernel in enumerate(kernels):
            env = dict(os.environ)
            env.pop("OPENBLAS_CORETYPE", None)
            if kernel is not None:
                env["OPENBLAS_CORETYPE"] = kernel
            policy = tmp_path / f"policy{index}.json"
            threads = ["--threads", str(1 + index % 2)]
            command = [sys.executable, str(path), *TINY_TRAINING, *threads, "--policy-out", str(policy)]
            runs.append((policy, subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
        outputs = []
        for policy, process in runs:
            out, err = process.communicate(timeout=600)
            assert process.returncode == 0, err
            # The first line is the wall time; the rest is the policy and the table.
            outputs.append((policy.read_text(), [line for line in out.splitlines()[1:] if not line.startswith("wrote")]))
    finally:
        busy.kill()
    assert all(output == outputs[0] for output in outputs[1:]), outputs


def test_rgb_array_rendering() -> None:
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(ENV_ID, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space")
        check_env(env.unwrapped)
    env.reset(seed=0)
    env.step(np.array([0.2]))
    image = env.render()
    assert image.shape == (400, 400, 3) and image.dtype == np.uint8
    # The robot (blue) and its head (red) are drawn on white.
    assert (image[..., 2] > 150).any() and (image[..., 0] > 150).any() and (image < 250).any()
    assert PathFollowingEnv().render() is None
    assert env.metadata["render_fps"] == pytest.approx(20.0)


def test_make_vec_uses_the_native_vector_env() -> None:
    vec = gymnasium.make_vec(ENV_ID, num_envs=3, threads=2, action="torque")
    assert isinstance(vec, PathFollowingVectorEnv) and vec.num_envs == 3 and vec.threads == 2
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (3, 10) and vec.action_space.shape == (3, 3)
    sync = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync")
    assert isinstance(sync, gymnasium.vector.SyncVectorEnv)
