"""Learn to steer the paper's snake robot onto its path from scratch, with NumPy only, and compare
the learned policy with the paper's head-angle compensator on the same reward and the same starts.

    python examples/learn_steering.py                      # about 90 s on 2 cores
    python examples/learn_steering.py --figure docs/figures/learning.png

The task is `snakepf_rs.gym`'s default: the `offset` action (the joint offset `φ_o` that steers
the robot; the paper's sliding-mode joint controller tracks the gait), 50 ms control period,
60 s episodes starting up to 0.5 m off the path and ±30° off its course, reward
`10 Δs − ∫e² dt − 0.1 ∫Σ|ψφ̇| dt`. The policy is linear in the scaled observation,
`φ_o = clip(w · (o / scale) + b)` (11 parameters), trained by Augmented Random Search (Mania,
Guy and Recht, 2018: antithetic perturbations, the best directions, steps scaled by the spread
of their returns) with common random numbers: each perturbation pair is scored on the same
starts. One iteration is one call of `PathFollowingVectorEnv` per control period for all its
episodes. The baselines on the same 16 evaluation starts (seeds 1000–1015, never trained on):
the paper's compensator and line-of-sight guidance (`action="none"`) and the zero offset (the
gait alone, which never turns).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from snakepf_rs.gym import PathFollowingEnv, PathFollowingVectorEnv

#: Divides each observation component: joint angles and rates, head angle, cross-track error,
#: its rate, speed along the path (rad, rad/s, rad, m, m/s, m/s), so that every feature is O(1).
SCALE = np.array([0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 0.5, 0.5, 0.02, 0.02])
EVALUATION_SEEDS = list(range(1000, 1016))


def episode_returns(vec: PathFollowingVectorEnv, policies: np.ndarray, seeds: list[int]) -> np.ndarray:
    """The return of one episode per environment: environment `i` runs `policies[i]` (weights and
    a bias) from the start drawn by `seeds[i]`, or the scenario's own controller when the
    environment's action is empty."""
    obs, _ = vec.reset(seed=seeds)
    low, high = vec.single_action_space.low, vec.single_action_space.high
    totals = np.zeros(vec.num_envs)
    done = np.zeros(vec.num_envs, dtype=bool)
    while not done.all():
        if vec.single_action_space.shape == (0,):
            actions = np.zeros((vec.num_envs, 0))
        else:
            features = obs / SCALE
            offsets = np.einsum("ij,ij->i", policies[:, :-1], features) + policies[:, -1]
            actions = np.clip(offsets, low, high)[:, None]
        obs, rewards, terminated, truncated, _ = vec.step(actions)
        totals += np.where(done, 0.0, rewards)
        done |= terminated | truncated
    return totals


def evaluate(action: str, policy: np.ndarray | None, offset_bound: float | None) -> dict[str, np.ndarray]:
    """Per evaluation start, one episode of `PathFollowingEnv`: the return, the distance
    travelled along the path, the RMS and final cross-track error, the joint work, and how the
    offset moved: its dominant frequency (Hz), the fraction of steps at its bound, the largest
    joint angle (rad)."""
    rows = []
    for seed in EVALUATION_SEEDS:
        env = PathFollowingEnv(action=action, offset_bound=offset_bound)
        obs, info = env.reset(seed=seed)
        start, total, work, squared, done = info["along_track"], 0.0, 0.0, 0.0, False
        offsets, peak_joint = [], 0.0
        while not done:
            if policy is None:
                act = np.zeros(0)
            else:
                act = np.clip([policy[:-1] @ (obs / SCALE) + policy[-1]], env.action_space.low, env.action_space.high)
                offsets.append(act[0])
            obs, reward, terminated, truncated, info = env.step(act)
            total, work, squared = total + reward, work + info["work"], squared + info["squared_cross_track"]
            peak_joint = max(peak_joint, float(np.abs(env.state[0][: env.n_links - 1]).max()))
            done = terminated or truncated
        offsets = np.array(offsets)
        if offsets.size:
            spectrum = np.abs(np.fft.rfft(offsets - offsets.mean()))
            frequency = np.fft.rfftfreq(offsets.size, env.config["control_period"])[spectrum.argmax()]
            at_bound = np.mean(np.abs(offsets) >= env.action_space.high[0] * (1 - 1e-9))
        else:
            frequency, at_bound = np.nan, np.nan
        rows.append((
            total, info["along_track"] - start, np.sqrt(squared / env.time), abs(info["cross_track"]), work,
            frequency, at_bound, peak_joint,
        ))
    names = ("return", "distance", "rms_cross_track", "final_cross_track", "work", "frequency", "at_bound", "peak_joint")
    return dict(zip(names, np.array(rows).T))


def train(
    iterations: int, directions: int, top: int, starts: int, step_size: float, noise: float, seed: int,
    offset_bound: float | None,
):
    """ARS on the linear offset policy; returns the policy, the training curve and the
    evaluation curve (iteration, mean return on the evaluation starts)."""
    rng = np.random.default_rng(seed)
    size = SCALE.size + 1
    theta = np.zeros(size)
    vec = PathFollowingVectorEnv(2 * directions * starts, offset_bound=offset_bound)
    evaluation = PathFollowingVectorEnv(len(EVALUATION_SEEDS), offset_bound=offset_bound)
    curve, evaluations = [], []
    for iteration in range(iterations):
        if iteration % 5 == 0:
            score = episode_returns(evaluation, np.tile(theta, (len(EVALUATION_SEEDS), 1)), EVALUATION_SEEDS)
            evaluations.append((iteration, float(score.mean())))
        deltas = rng.standard_normal((directions, size))
        # Environments: direction k's +δ on every start, then its −δ on the same starts.
        policies = np.concatenate(
            [np.repeat(theta + noise * deltas, starts, axis=0), np.repeat(theta - noise * deltas, starts, axis=0)]
        )
        episode_seeds = [int(s) for s in rng.integers(0, 2**31, size=starts)] * (2 * directions)
        returns = episode_returns(vec, policies, episode_seeds).reshape(2, directions, starts).mean(axis=2)
        plus, minus = returns
        best = np.argsort(np.maximum(plus, minus))[::-1][:top]
        spread = np.concatenate([plus[best], minus[best]]).std() + 1e-8
        theta = theta + step_size / (top * spread) * ((plus[best] - minus[best]) @ deltas[best])
        curve.append(float(returns.mean()))
    score = episode_returns(evaluation, np.tile(theta, (len(EVALUATION_SEEDS), 1)), EVALUATION_SEEDS)
    evaluations.append((iterations, float(score.mean())))
    return theta, curve, evaluations


def main() -> None:
    parser = argparse.ArgumentParser(description="Learn a steering policy by random search, compare with the paper's compensator.")
    parser.add_argument("--iterations", type=int, default=80)
    parser.add_argument("--directions", type=int, default=8)
    parser.add_argument("--top", type=int, default=4)
    parser.add_argument("--starts", type=int, default=2, help="starts per perturbation (common to +δ and −δ)")
    parser.add_argument("--step-size", type=float, default=0.05)
    parser.add_argument("--noise", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--offset-bound", type=float, help="bound of the offset action, rad (default 2α = 1.047)")
    parser.add_argument("--figure", help="write the learning curve here (PNG)")
    args = parser.parse_args()

    began = time.perf_counter()
    theta, curve, evaluations = train(
        args.iterations, args.directions, args.top, args.starts, args.step_size, args.noise, args.seed,
        args.offset_bound,
    )
    elapsed = time.perf_counter() - began
    n = len(EVALUATION_SEEDS)
    paper = episode_returns(PathFollowingVectorEnv(n, action="none"), np.zeros((n, 0)), EVALUATION_SEEDS)
    zero_policy = np.zeros(SCALE.size + 1)
    zero = episode_returns(
        PathFollowingVectorEnv(n, offset_bound=args.offset_bound), np.tile(zero_policy, (n, 1)), EVALUATION_SEEDS
    )

    episodes = args.iterations * 2 * args.directions * args.starts
    print(f"trained in {elapsed:.0f} s: {args.iterations} iterations, {episodes} episodes of 60 s ({episodes * 1200} environment steps)")
    print(f"policy: w = {np.array2string(theta[:-1], precision=3)}, b = {theta[-1]:.3f}")
    print()
    print("| controller (16 evaluation starts, seeds 1000-1015) | mean return | worst return | distance along the path (m) | RMS cross-track (m) | final abs cross-track (m) | joint work (J) |")
    print("|---|---|---|---|---|---|---|")
    rows = {}
    for name, action, policy in (
        ("learned linear offset policy", "offset", theta),
        ("paper's compensator + LOS", "none", None),
        ("zero offset (gait only)", "offset", zero_policy),
    ):
        m = rows[name] = evaluate(action, policy, args.offset_bound)
        print(
            f"| {name} | {m['return'].mean():.2f} | {m['return'].min():.2f} | {m['distance'].mean():.2f} | "
            f"{m['rms_cross_track'].mean():.3f} | {m['final_cross_track'].mean():.3f} | {m['work'].mean():.2f} |"
        )
    learned, paper_row = rows["learned linear offset policy"], rows["paper's compensator + LOS"]
    gait = PathFollowingEnv().scenario["controller"]["gait"]
    print()
    print(
        f"learned policy: offset's dominant frequency {np.median(learned['frequency']):.3f} Hz "
        f"(the gait's {gait['frequency'] / (2 * np.pi):.3f} Hz), at its bound {learned['at_bound'].mean():.0%} of the steps, "
        f"joints up to {learned['peak_joint'].max():.2f} rad (paper: {paper_row['peak_joint'].max():.2f} rad); "
        f"work per metre {learned['work'].sum() / learned['distance'].sum():.1f} J/m "
        f"(paper: {paper_row['work'].sum() / paper_row['distance'].sum():.1f} J/m)"
    )

    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
        ax.plot(np.arange(1, len(curve) + 1), curve, color="0.6", lw=1, label="training (perturbed policies, their starts)")
        it, score = zip(*evaluations)
        ax.plot(it, score, "o-", color="C0", label="learned policy, evaluation starts")
        ax.axhline(paper.mean(), color="C3", ls="--", label="paper's compensator, evaluation starts")
        ax.axhline(zero.mean(), color="k", ls=":", label="zero offset, evaluation starts")
        ax.set_xlabel("ARS iteration")
        ax.set_ylabel("mean episode return")
        ax.set_title("Learning to steer (offset action, 60 s episodes)")
        ax.legend(loc="lower right", fontsize=8)
        fig.savefig(args.figure, dpi=120)
        print(f"\nwrote {args.figure}")


if __name__ == "__main__":
    main()
