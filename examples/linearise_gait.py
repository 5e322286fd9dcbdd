"""Linearise the snake about a point of its gait and read the eigenvalues, with exact Jacobians.

The state is the paper's robot 60 s into its run (on the gait, steering to the path). Around
it, with ``x = (q, q̇)``:

* the plant alone, torques held: ``ẋ = A x`` with ``A = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]]``
  (``Robot.forward_dynamics_jacobians``);
* the joints under the controller, its compensator state held (the inner loop):
  ``∂q̈/∂q + ∂q̈/∂ψ ∂ψ/∂q`` and the same in ``q̇`` (``Controller.torque_jacobians``), for the
  paper's ``sign`` switching and for ``tanh`` with a boundary layer ``ε``.

The sliding-mode design predicts the inner loop. On the nominal model the PFL makes
``q̈_a = ϑ``, so each joint error obeys ``s = Φ̇ + kΦ``, ``ṡ = −γσ(s)``: eigenvalues ``−k`` and
``−γσ'(0) = −γ/ε`` with ``tanh``; the head angle, steered through the compensator input ``φ̈_o``
(eq. (57)), obeys ``s_θ = θ̃̇ + Λθ̃``, ``ṡ_θ = −γ_θσ(s_θ)``: ``−Λ`` and ``−γ_θ/ε``. With the
compensator's state ``(φ_o, φ̇_o)`` held, the joints' common mode is what ``φ̈_o`` uses to turn
the head, so two of the three joint pairs keep the design's values and the head loop takes the
third. ``sign`` has no slope (``σ' = 0`` away from zero): its restoring action is the switching
itself, which a linearisation cannot see. The controller's model has half the true friction
(``ĉ = c/2``), so the design's eigenvalues show only approximately; with the true friction as
the nominal one they come out exactly (third table: −30, −30, −2, −2 for the joints, −20 and −4
for the head).

Finally the exact Jacobian is compared with central differences of ``forward_dynamics``:
time per call (median of repeated timings in this process) and the largest difference.

    python examples/linearise_gait.py
"""

from __future__ import annotations

import timeit

import numpy as np

import snakepf_rs as sp


def state_matrix(d_q: np.ndarray, d_qd: np.ndarray) -> np.ndarray:
    """``[[0, I], [d_q, d_qd]]`` for ``x = (q, q̇)``."""
    n = d_q.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)], [d_q, d_qd]])


def central_jacobians(robot: sp.Robot, q, qd, torques, h: float = 1e-6):
    """``(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂ψ)`` by central differences: two evaluations per column."""

    def columns(f, x):
        out = []
        for k in range(x.size):
            step = np.zeros_like(x)
            step[k] = h
            out.append((f(x + step) - f(x - step)) / (2 * h))
        return np.stack(out, axis=1)

    return (
        columns(lambda x: robot.forward_dynamics(x, qd, torques), q),
        columns(lambda x: robot.forward_dynamics(q, x, torques), qd),
        columns(lambda x: robot.forward_dynamics(q, qd, x), torques),
    )


def show(title: str, eigenvalues: np.ndarray) -> None:
    values = sorted(eigenvalues, key=lambda z: (z.real, z.imag))
    print(f"\n{title}")
    print("  " + "  ".join(f"{z.real:8.3f}{z.imag:+7.3f}j" for z in values[:6]))
    print("  " + "  ".join(f"{z.real:8.3f}{z.imag:+7.3f}j" for z in values[6:]))


def inner_loop(scenario: dict, robot: sp.Robot, t: float, q, qd, offset) -> np.ndarray:
    controller = sp.Controller(scenario)
    controller.reset(phi_o=offset[0], phi_o_dot=offset[1])
    torques, dpsi_dq, dpsi_dqd = controller.torque_jacobians(t, q, qd)
    d_q, d_qd, d_tau = robot.forward_dynamics_jacobians(q, qd, torques)
    return np.linalg.eigvals(state_matrix(d_q + d_tau @ dpsi_dq, d_qd + d_tau @ dpsi_dqd))


def main() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 60.0
    run = sp.simulate(scenario)
    t, q, qd = float(run.t[-1]), run.q[-1], run.qd[-1]
    offset = (float(run.phi_o[-1]), float(run.phi_o_dot[-1]))
    torques = run.torques[-1]
    robot = sp.Robot(**scenario["robot"])
    print(f"the paper's robot at t = {t:.0f} s: q = {np.array2string(q, precision=3)}")

    d_q, d_qd, _ = robot.forward_dynamics_jacobians(q, qd, torques)
    show("plant, torques held (two zero eigenvalues: the position p does not enter; the state\n"
         "moves, so these are the local Jacobian's, not a stability verdict)",
         np.linalg.eigvals(state_matrix(d_q, d_qd)))

    gains = scenario["controller"]["joint_control"]
    k, gamma = float(np.ravel(gains["k"])[0]), float(np.ravel(gains["gamma"])[0])
    epsilon = 0.5
    smooth = {**scenario, "controller": {**scenario["controller"],
                                         "switching": {"tanh": {"boundary_layer": epsilon}}}}
    show(f"inner loop, sign switching (design: -k = {-k} and 0 per joint)",
         inner_loop(scenario, robot, t, q, qd, offset))
    show(f"inner loop, tanh switching, eps = {epsilon} (design: -k = {-k}, -gamma/eps = {-gamma / epsilon})",
         inner_loop(smooth, robot, t, q, qd, offset))
    exact_model = {**smooth, "controller": {**smooth["controller"],
                                            "nominal_friction": {"ct": 2.0, "cn": 20.0}}}
    show("inner loop, tanh, nominal friction = true friction (joints -k, -gamma/eps; head\n"
         f"-Lambda = -4, -gamma_theta/eps = {-10.0 / epsilon}: exactly)",
         inner_loop(exact_model, robot, t, q, qd, offset))

    exact = robot.forward_dynamics_jacobians(q, qd, torques)
    approximate = central_jacobians(robot, q, qd, torques)
    difference = max(float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
                     for a, b in zip(approximate, exact))
    repeats = 200
    exact_time = min(timeit.repeat(lambda: robot.forward_dynamics_jacobians(q, qd, torques),
                                   number=repeats, repeat=5)) / repeats
    central_time = min(timeit.repeat(lambda: central_jacobians(robot, q, qd, torques),
                                     number=repeats, repeat=5)) / repeats
    print("\nthe three Jacobians of forward dynamics, from Python:")
    print(f"  exact (dual numbers, one call):        {exact_time * 1e6:8.1f} us")
    print(f"  central differences ({2 * (2 * q.size + torques.size)} calls):      "
          f"{central_time * 1e6:8.1f} us  ({central_time / exact_time:.0f}x)")
    print(f"  largest relative difference between them: {difference:.1e}")


if __name__ == "__main__":
    main()
