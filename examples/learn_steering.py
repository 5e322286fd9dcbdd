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

The numbers are the same on any machine, with any number of threads and under any load: the
simulation is Rust with its own transcendental functions, and the policy's arithmetic here never
goes through numpy's BLAS, whose kernels (chosen for the CPU at run time) sum products in
different orders, a last-bit difference that training amplifies into a different policy. Every
dot product and mean below is `math.fsum` of IEEE products, correctly rounded whatever the
order; the random perturbations are numpy's `Generator` stream, the same on every machine for one
numpy version. Progress goes to stderr; `--policy-out` writes the learned policy exactly.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from snakepf_rs.gym import PathFollowingEnv, PathFollowingVectorEnv

#: Divides each observation component: joint angles and rates, head angle, cross-track error,
#: its rate, speed along the path (rad, rad/s, rad, m, m/s, m/s), so that every feature is O(1).
SCALE = np.array([0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 0.5, 0.5, 0.02, 0.02])
EVALUATION_SEEDS = list(range(1000, 1016))


def dot(weights: np.ndarray, features: np.ndarray) -> float:
    """`weights · features`, correctly rounded (`math.fsum` of the IEEE products): the same bits
    on any CPU, unlike BLAS's `@`."""
    return math.fsum(float(w) * float(f) for w, f in zip(weights, features))


def mean(values: np.ndarray) -> float:
    """The mean, its sum correctly rounded."""
    return math.fsum(float(v) for v in values) / len(values)


def spread(values: np.ndarray) -> float:
    """The population standard deviation, its sums correctly rounded."""
    centre = mean(values)
    return math.sqrt(math.fsum((float(v) - centre) ** 2 for v in values) / len(values))


def policy_offsets(policies: np.ndarray, observations: np.ndarray) -> np.ndarray:
    """The offset of environment `i`'s linear policy, `w_i · (o_i / scale) + b_i` (unclipped)."""
    features = observations / SCALE
    return np.array([dot(policy[:-1], feature) + float(policy[-1]) for policy, feature in zip(policies, features)])


def ars_update(
    theta: np.ndarray, deltas: np.ndarray, plus: np.ndarray, minus: np.ndarray, top: int, step_size: float
) -> np.ndarray:
    """One ARS step (Mania et al. 2018, V1-t): the `top` directions whose better side returned
    most, `θ + step / (top σ) Σ_k (r⁺_k − r⁻_k) δ_k` with `σ` the spread of their returns. The
    sort is stable, so that equal returns keep their order."""
    best = np.argsort(-np.maximum(plus, minus), kind="stable")[:top]
    sigma = spread(np.concatenate([plus[best], minus[best]])) + 1e-8
    differences = plus[best] - minus[best]
    step = np.array([dot(differences, deltas[best, k]) for k in range(theta.size)])
    return theta + step_size / (top * sigma) * step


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
            actions = np.clip(policy_offsets(policies, obs), low, high)[:, None]
        obs, rewards, terminated, truncated, _ = vec.step(actions)
        totals += np.where(done, 0.0, rewards)
        done |= terminated | truncated
    return totals


def environment_options(args: argparse.Namespace) -> dict:
    """The environment's keyword arguments that the command line sets."""
    return {"offset_bound": args.offset_bound, "time_limit": args.episode_length}


def evaluate(action: str, policy: np.ndarray | None, options: dict) -> dict[str, np.ndarray]:
    """Per evaluation start, one episode of `PathFollowingEnv`: the return, the distance
    travelled along the path, the RMS and final cross-track error, the joint work, and how the
    offset moved: its dominant frequency (Hz), the fraction of steps at its bound, the largest
    joint angle (rad)."""
    rows = []
    for seed in EVALUATION_SEEDS:
        env = PathFollowingEnv(action=action, **options)
        obs, info = env.reset(seed=seed)
        start, total, work, squared, done = info["along_track"], 0.0, 0.0, 0.0, False
        offsets, peak_joint = [], 0.0
        while not done:
            if policy is None:
                act = np.zeros(0)
            else:
                offset = policy_offsets(policy[None, :], obs[None, :])
                act = np.clip(offset, env.action_space.low, env.action_space.high)
                offsets.append(act[0])
            obs, reward, terminated, truncated, info = env.step(act)
            total, work, squared = total + reward, work + info["work"], squared + info["squared_cross_track"]
            peak_joint = max(peak_joint, float(np.abs(env.state[0][: env.n_links - 1]).max()))
            done = terminated or truncated
        offsets = np.array(offsets)
        if offsets.size:
            spectrum = np.abs(np.fft.rfft(offsets - mean(offsets)))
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


def train(args: argparse.Namespace, log=sys.stderr):
    """ARS on the linear offset policy; returns the policy, the training curve and the
    evaluation curve (iteration, mean return on the evaluation starts). Writes progress to
    `log` at every evaluation."""
    rng = np.random.default_rng(args.seed)
    size = SCALE.size + 1
    theta = np.zeros(size)
    options = environment_options(args)
    vec = PathFollowingVectorEnv(2 * args.directions * args.starts, threads=args.threads, **options)
    evaluation = PathFollowingVectorEnv(len(EVALUATION_SEEDS), threads=args.threads, **options)
    curve, evaluations = [], []
    began = time.perf_counter()

    def evaluate_policy(iteration: int) -> None:
        score = episode_returns(evaluation, np.tile(theta, (len(EVALUATION_SEEDS), 1)), EVALUATION_SEEDS)
        evaluations.append((iteration, mean(score)))
        print(
            f"iteration {iteration}/{args.iterations}: mean return {evaluations[-1][1]:.2f} on the evaluation starts "
            f"({time.perf_counter() - began:.0f} s)",
            file=log,
            flush=True,
        )

    for iteration in range(args.iterations):
        if iteration % 5 == 0:
            evaluate_policy(iteration)
        deltas = rng.standard_normal((args.directions, size))
        # Environments: direction k's +δ on every start, then its −δ on the same starts.
        policies = np.concatenate([
            np.repeat(theta + args.noise * deltas, args.starts, axis=0),
            np.repeat(theta - args.noise * deltas, args.starts, axis=0),
        ])
        episode_seeds = [int(s) for s in rng.integers(0, 2**31, size=args.starts)] * (2 * args.directions)
        returns = episode_returns(vec, policies, episode_seeds).reshape(2, args.directions, args.starts)
        plus, minus = (np.array([mean(starts) for starts in side]) for side in returns)
        theta = ars_update(theta, deltas, plus, minus, args.top, args.step_size)
        curve.append(mean(returns.ravel()))
    evaluate_policy(args.iterations)
    return theta, curve, evaluations


def parse_arguments(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line's options (`argv`, default `sys.argv[1:]`)."""
    parser = argparse.ArgumentParser(description="Learn a steering policy by random search, compare with the paper's compensator.")
    parser.add_argument("--iterations", type=int, default=80)
    parser.add_argument("--directions", type=int, default=8)
    parser.add_argument("--top", type=int, default=4)
    parser.add_argument("--starts", type=int, default=2, help="starts per perturbation (common to +δ and −δ)")
    parser.add_argument("--step-size", type=float, default=0.05)
    parser.add_argument("--noise", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--offset-bound", type=float, help="bound of the offset action, rad (default 2α = 1.047)")
    parser.add_argument("--episode-length", type=float, default=60.0, help="robot time per episode, s (default 60)")
    parser.add_argument("--threads", type=int, help="threads of the vector environments (default: one per core)")
    parser.add_argument("--figure", help="write the learning curve here (PNG)")
    parser.add_argument("--policy-out", help="write the learned policy here (JSON: weights and bias, exact)")
    return parser.parse_args(argv)


def main() -> None:
    args = parse_arguments()

    began = time.perf_counter()
    theta, curve, evaluations = train(args)
    elapsed = time.perf_counter() - began
    n = len(EVALUATION_SEEDS)
    options = environment_options(args)
    paper = episode_returns(
        PathFollowingVectorEnv(n, action="none", threads=args.threads, time_limit=args.episode_length),
        np.zeros((n, 0)),
        EVALUATION_SEEDS,
    )
    zero_policy = np.zeros(SCALE.size + 1)
    zero = episode_returns(
        PathFollowingVectorEnv(n, threads=args.threads, **options), np.tile(zero_policy, (n, 1)), EVALUATION_SEEDS
    )

    episodes = args.iterations * 2 * args.directions * args.starts
    steps = episodes * round(args.episode_length / PathFollowingEnv().config["control_period"])
    print(
        f"trained in {elapsed:.0f} s: {args.iterations} iterations, {episodes} episodes of "
        f"{args.episode_length:g} s ({steps} environment steps)"
    )
    print(f"policy: w = {np.array2string(theta[:-1], precision=3)}, b = {theta[-1]:.3f}")
    if args.policy_out:
        with open(args.policy_out, "w") as file:
            json.dump({"weights": theta[:-1].tolist(), "bias": float(theta[-1]), "scale": SCALE.tolist()}, file, indent=1)
        print(f"wrote {args.policy_out}")
    print()
    print("| controller (16 evaluation starts, seeds 1000-1015) | mean return | worst return | distance along the path (m) | RMS cross-track (m) | final abs cross-track (m) | joint work (J) |")
    print("|---|---|---|---|---|---|---|")
    rows = {}
    for name, action, policy in (
        ("learned linear offset policy", "offset", theta),
        ("paper's compensator + LOS", "none", None),
        ("zero offset (gait only)", "offset", zero_policy),
    ):
        m = rows[name] = evaluate(action, policy, options if action == "offset" else {"time_limit": args.episode_length})
        print(
            f"| {name} | {mean(m['return']):.2f} | {m['return'].min():.2f} | {mean(m['distance']):.2f} | "
            f"{mean(m['rms_cross_track']):.3f} | {mean(m['final_cross_track']):.3f} | {mean(m['work']):.2f} |"
        )
    learned, paper_row = rows["learned linear offset policy"], rows["paper's compensator + LOS"]
    gait = PathFollowingEnv().scenario["controller"]["gait"]
    print()
    print(
        f"learned policy: offset's dominant frequency {np.median(learned['frequency']):.3f} Hz "
        f"(the gait's {gait['frequency'] / (2 * np.pi):.3f} Hz), at its bound {mean(learned['at_bound']):.0%} of the steps, "
        f"joints up to {learned['peak_joint'].max():.2f} rad (paper: {paper_row['peak_joint'].max():.2f} rad); "
        f"work per metre {mean(learned['work']) / mean(learned['distance']):.1f} J/m "
        f"(paper: {mean(paper_row['work']) / mean(paper_row['distance']):.1f} J/m)"
    )

    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
        ax.plot(np.arange(1, len(curve) + 1), curve, color="0.6", lw=1, label="training (perturbed policies, their starts)")
        it, score = zip(*evaluations)
        ax.plot(it, score, "o-", color="C0", label="learned policy, evaluation starts")
        ax.axhline(mean(paper), color="C3", ls="--", label="paper's compensator, evaluation starts")
        ax.axhline(mean(zero), color="k", ls=":", label="zero offset, evaluation starts")
        ax.set_xlabel("ARS iteration")
        ax.set_ylabel("mean episode return")
        ax.set_title(f"Learning to steer (offset action, {args.episode_length:g} s episodes)")
        ax.legend(loc="lower right", fontsize=8)
        fig.savefig(args.figure, dpi=120)
        print(f"\nwrote {args.figure}")


if __name__ == "__main__":
    main()
