"""Where the paper's sliding-mode controller stops working, and how sensitive its run is.

    python examples/sliding_mode_limits.py

Reproduces the findings docs/findings.md and the benchmark quote (about 30 s on 2 cores):

1. Lighter ground than the model: the true viscous friction at 0.3×, 0.35× and 0.4× the
   model's (ĉ_t, ĉ_n = 1, 10), with `sign` and `saturation` switching, RK4 at 1 ms and 0.25 ms;
   and Coulomb friction with μ_t, μ_n = 0.01, 0.1. A diverged run prints its time.
2. Dry friction's stiffness at rest: Coulomb μ_t, μ_n = 0.02, 0.2 with smoothing ε = 0.01 and
   0.05 m/s, at both steps: the RMS joint error over the last quarter of 200 s.
3. Sensitivity: the paper's scenario against itself with the initial p_y moved by one ulp, the
   largest difference in q after 1, 10, 100 and 1000 s.
"""

from __future__ import annotations

import copy

import numpy as np

import snakepf_rs as sp


def scenario(duration: float, step: float, switching: str, robot: dict) -> dict:
    s = sp.paper_scenario()
    del s["robot"]["ct"], s["robot"]["cn"]
    s["robot"].update(robot)
    s["controller"]["switching"] = switching
    s["simulation"]["duration"] = duration
    s["simulation"]["integrator"] = {"rk4": {"step": step}}
    return s


def describe(result) -> str:
    if isinstance(result, sp.SimulationError):
        return f"diverged at t = {result.time:.2f} s ({result.quantity})"
    steady = result.t >= 0.75 * result.t[-1]
    return f"bounded, RMS joint error over the last quarter {np.sqrt(np.mean(result.joint_errors[steady] ** 2)):.4f} rad"


def main() -> None:
    print("1. lighter grounds than the model (30 s runs)")
    cases = []
    for scale in (0.3, 0.35, 0.4):
        for switching in ("sign", "saturation"):
            for step in (1e-3, 2.5e-4):
                ground = {"ground": {"viscous": {"ct": 1.0 * scale, "cn": 10.0 * scale}}}
                cases.append((f"viscous x{scale:g}, {switching}, step {step * 1e3:g} ms", scenario(30.0, step, switching, ground)))
    coulomb = {"ground": {"coulomb": {"mu_t": 0.01, "mu_n": 0.1, "smoothing": 0.01}}}
    cases.append(("coulomb mu 0.01, 0.1, sign, step 1 ms", scenario(30.0, 1e-3, "sign", coulomb)))
    for (name, _), result in zip(cases, sp.simulate_batch([s for _, s in cases], errors="return")):
        print(f"  {name}: {describe(result)}")

    print("2. dry friction's stiffness at rest (200 s runs)")
    cases = []
    for smoothing in (0.01, 0.05):
        for step in (1e-3, 2.5e-4):
            ground = {"ground": {"coulomb": {"mu_t": 0.02, "mu_n": 0.2, "smoothing": smoothing}}}
            cases.append((f"coulomb eps {smoothing:g} m/s, step {step * 1e3:g} ms", scenario(200.0, step, "sign", ground)))
    for (name, _), result in zip(cases, sp.simulate_batch([s for _, s in cases], errors="return")):
        print(f"  {name}: {describe(result)}")

    print("3. the paper's run against itself with p_y(0) moved by one ulp")
    paper = sp.paper_scenario()
    moved = copy.deepcopy(paper)
    moved["initial"]["q"][-1] = float(np.nextafter(paper["initial"]["q"][-1], 0.0))
    a, b = sp.simulate_batch([paper, moved])
    difference = np.abs(a.q - b.q).max(axis=1)
    for time in (1.0, 10.0, 100.0, 1000.0):
        print(f"  largest |dq| up to {time:g} s: {difference[a.t <= time].max():.2g}")


if __name__ == "__main__":
    main()
