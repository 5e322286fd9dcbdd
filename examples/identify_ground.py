"""Recover the paper's true ground from a logged run, with and without measurement noise.

The paper's controller believes the ground is viscous with (ĉ_t, ĉ_n) = (1, 10); the true
ground of its scenario is (2, 20). A robot that logs ``q``, ``q̇`` and its torques can measure
the truth: ``snakepf_rs.identify_ground`` fits the coefficients by least squares (instrumental
variables) on the equations of motion.

    python examples/identify_ground.py

The log is 200 s of the paper's scenario sampled at 100 Hz, with the continuous ``saturation``
switching (the ``sign`` law's torque chatters at the integrator's rate, so its samples are not
the torque that acted over each interval). Noise is white and Gaussian, on every coordinate of
``q`` (rad, m) and ``q̇`` (rad/s, m/s); seed 0.
"""

from __future__ import annotations

import numpy as np

import snakepf_rs as sp

TRUE = {"ct": 2.0, "cn": 20.0}
NOISE = [(0.0, 0.0), (1e-4, 1e-3), (3e-4, 3e-3), (1e-3, 1e-2)]


def main() -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["switching"] = "saturation"
    scenario["simulation"]["duration"] = 200.0
    scenario["simulation"]["output_interval"] = 0.01
    result = sp.simulate(scenario)
    body = {k: scenario["robot"][k] for k in ("n_links", "link_mass", "half_length", "link_inertia")}
    robot = sp.Robot(**body)
    rng = np.random.default_rng(0)
    print(f"true ground: ct = {TRUE['ct']}, cn = {TRUE['cn']} (the controller assumes 1, 10)")
    print(f"{'noise q':>8} {'noise qd':>9}  {'method':<14} {'ct':>8} {'cn':>8} {'error ct':>9} {'error cn':>9} {'residual':>9}")
    for sigma_q, sigma_v in NOISE:
        log = {
            "t": result.t,
            "q": result.q + rng.normal(0.0, sigma_q, result.q.shape),
            "qd": result.qd + rng.normal(0.0, sigma_v, result.qd.shape),
            "torques": result.torques,
        }
        for method in ("instrumental", "least_squares"):
            fit = sp.identify_ground(robot, log, method=method)
            errors = [abs(fit[k] - TRUE[k]) / TRUE[k] for k in ("ct", "cn")]
            print(
                f"{sigma_q:8.0e} {sigma_v:9.0e}  {method:<14} {fit['ct']:8.4f} {fit['cn']:8.4f} "
                f"{errors[0]:9.3%} {errors[1]:9.3%} {fit['residual']:9.3g}"
            )
    wrong = sp.identify_ground(robot, result, kind="coulomb")
    print(
        f"a Coulomb law fitted to the same (noise-free) log: mu_t = {wrong['mu_t']:.4f}, "
        f"mu_n = {wrong['mu_n']:.4f}, residual {wrong['residual']:.3g} (the viscous fit's is far smaller)"
    )


if __name__ == "__main__":
    main()
