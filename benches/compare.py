"""snakepf_rs against Pinocchio and MuJoCo on the same planar chain, a NumPy control step, and
batch scaling, all timed in this one process.

    pip install pin mujoco          # optional peers: benchmark-only dependencies
    python benches/compare.py [--quick]

1. Agreement first: at a random state the three engines must give the same accelerations
   (link angular accelerations and the tail's linear acceleration, which do not depend on the
   coordinates) to ~1e-10, with the same anisotropic friction forces applied.
2. Forward dynamics per call from Python, N = 4, 10, 20: `Robot.forward_dynamics`,
   `pinocchio.aba` (friction as external forces), `mujoco.mj_forward` (friction in
   `xfrc_applied`). Medians of repeated loops (wall clock), and ratios to snakepf_rs.
3. A whole open-loop trajectory (RK4, 1 ms, frictionless, sinusoidal joint torques):
   `snakepf_rs.rollout` in one call, MuJoCo's `rollout` (RK4), a Python loop over
   `pinocchio.aba` with RK4. Final states are checked to agree. Then one simulated second of
   the paper's closed loop (`simulate`, the controller at every RK4 stage) against MuJoCo's
   open-loop rollout of a second.
4. One control step: `Controller.step` against the same law written in NumPy the way a
   researcher would (dense metric, blocks, Schur complement, eq. (26) and (57)).
5. `simulate_batch` on 1 and 2 threads.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

import snakepf_rs as sp

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - optional peer
    pin = None
try:
    import mujoco
    from mujoco import rollout as mj_rollout
except ImportError:  # pragma: no cover - optional peer
    mujoco = None

ROBOT = dict(link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=1.0, cn=10.0)


def median_call_time(call: Callable[[], Any], calls: int, repeats: int) -> float:
    """Median over `repeats` loops of the time per call, s."""
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        for _ in range(calls):
            call()
        samples.append((time.perf_counter() - started) / calls)
    return statistics.median(samples)


def random_state(n: int, rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = np.concatenate([rng.uniform(-0.6, 0.6, n), rng.uniform(-1.0, 1.0, 2)])
    qd = rng.uniform(-1.0, 1.0, n + 2)
    return q, qd, rng.uniform(-0.2, 0.2, n - 1)


# --------------------------------------------------------------------------- coordinates


def chain_coordinates(robot: Any, q: np.ndarray, qd: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Our `(q, q̇)` as the chain coordinates of Pinocchio and MuJoCo: the tail's back end
    `(x, y)`, the tail's absolute angle, then relative angles `θ_{i+1} − θ_i` (= −φ_i)."""
    l = robot.half_length
    theta, theta_dot = robot.link_angles(q), robot.link_angles(qd)
    e1 = np.array([np.cos(theta[0]), np.sin(theta[0])])
    n1 = np.array([-e1[1], e1[0]])
    end = robot.link_positions(q)[0] - l * e1
    end_velocity = robot.link_velocities(q, qd)[0] - l * theta_dot[0] * n1
    return (
        np.concatenate([end, [theta[0]], np.diff(theta)]),
        np.concatenate([end_velocity, [theta_dot[0]], np.diff(theta_dot)]),
    )


def coordinate_free_from_chain(qacc: np.ndarray) -> np.ndarray:
    """`[θ̈_1 … θ̈_N, ẍ_end, ÿ_end]` from chain accelerations."""
    return np.concatenate([np.cumsum(qacc[2:]), qacc[:2]])


def coordinate_free_from_ours(robot: Any, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """`[θ̈_1 … θ̈_N, ẍ_end, ÿ_end]` from our `q̈`, by the exact chain kinematics."""
    l, n = robot.half_length, robot.n_links
    theta, w, alpha = robot.link_angles(q), robot.link_angles(qd), robot.link_angles(qdd)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    nrm = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    lever = l * (alpha[:, None] * nrm - (w**2)[:, None] * e)  # d²/dt² of l e_i
    relative = np.zeros((n, 2))
    for i in range(n - 1):
        relative[i + 1] = relative[i] + lever[i] + lever[i + 1]
    centres = relative - relative.mean(axis=0) + qdd[n:]
    return np.concatenate([alpha, centres[0] - lever[0]])


# --------------------------------------------------------------------------- peers


class MujocoChain:
    """The snake as a MuJoCo model: slide x, slide y and a hinge at the tail's back end, a
    hinge per joint, no geoms (no contacts), zero gravity, RK4, a motor per joint."""

    def __init__(self, n: int, dt: float = 1e-3) -> None:
        m, l, inertia = ROBOT["link_mass"], ROBOT["half_length"], ROBOT["link_inertia"]
        inertial = f'<inertial pos="{l} 0 0" mass="{m}" diaginertia="{inertia} {inertia} {inertia}"/>'
        body = ""
        for i in range(n, 1, -1):
            body = f'<body name="link{i}" pos="{2 * l} 0 0"><joint name="j{i}" type="hinge" axis="0 0 1"/>{inertial}{body}</body>'
        xml = f"""<mujoco><option timestep="{dt}" integrator="RK4" gravity="0 0 0"/>
          <worldbody><body name="link1"><joint name="x" type="slide" axis="1 0 0"/>
          <joint name="y" type="slide" axis="0 1 0"/><joint name="j1" type="hinge" axis="0 0 1"/>
          {inertial}{body}</body></worldbody>
          <actuator>{''.join(f'<motor joint="j{i}"/>' for i in range(2, n + 1))}</actuator></mujoco>"""
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.bodies = [self.model.body(f"link{i}").id for i in range(1, n + 1)]

    def set(self, qpos: np.ndarray, qvel: np.ndarray, torques: np.ndarray, link_forces: Optional[np.ndarray]) -> None:
        self.data.qpos[:], self.data.qvel[:] = qpos, qvel
        self.data.qfrc_applied[:] = np.concatenate([np.zeros(3), -torques])
        self.data.xfrc_applied[:] = 0.0
        if link_forces is not None:
            self.data.xfrc_applied[self.bodies, :2] = link_forces

    def accelerations(self) -> np.ndarray:
        mujoco.mj_forward(self.model, self.data)
        return self.data.qacc.copy()


class PinocchioChain:
    """The snake as a Pinocchio model: PX, PY, RZ joints at the tail's back end (the first two
    massless), an RZ joint per snake joint."""

    def __init__(self, n: int) -> None:
        m, l, inertia = ROBOT["link_mass"], ROBOT["half_length"], ROBOT["link_inertia"]
        self.model = pin.Model()
        link_inertia = pin.Inertia(m, np.array([l, 0.0, 0.0]), np.diag([inertia] * 3))
        joint = self.model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x")
        joint = self.model.addJoint(joint, pin.JointModelPY(), pin.SE3.Identity(), "y")
        for i in range(n):
            placement = pin.SE3(np.eye(3), np.array([2 * l if i else 0.0, 0.0, 0.0]))
            joint = self.model.addJoint(joint, pin.JointModelRZ(), placement, f"j{i + 1}")
            self.model.appendBodyToJoint(joint, link_inertia, pin.SE3.Identity())
        self.data = self.model.createData()
        self.half_length = l

    def external_forces(self, qpos: np.ndarray, link_forces: Optional[np.ndarray]) -> Any:
        """Friction at each link's CM (world frame) as wrenches in the joints' frames."""
        forces = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            forces.append(pin.Force.Zero())
        if link_forces is not None:
            theta = np.cumsum(qpos[2:])
            for i, (fx, fy) in enumerate(link_forces):
                c, s = np.cos(theta[i]), np.sin(theta[i])
                local = np.array([c * fx + s * fy, -s * fx + c * fy, 0.0])
                forces[3 + i] = pin.Force(local, np.array([0.0, 0.0, self.half_length * local[1]]))
        return forces

    def accelerations(self, qpos, qvel, torques, forces) -> np.ndarray:
        return pin.aba(self.model, self.data, qpos, qvel, np.concatenate([np.zeros(3), -torques]), forces)


# --------------------------------------------------------------------------- the NumPy baseline


def numpy_control_step(scenario: Dict[str, Any], t: float, q: np.ndarray, qd: np.ndarray, phi_o: float, phi_o_dot: float) -> np.ndarray:
    """The paper's control law (eq. (26), (40)–(46), (52)–(59)) in NumPy, the straightforward
    way: dense closed-form metric, bias force, blocks and Schur complement."""
    robot, ctrl = scenario["robot"], scenario["controller"]
    n = robot["n_links"]
    m, l, inertia = robot["link_mass"], robot["half_length"], robot["link_inertia"]
    ct, cn = ctrl["nominal_friction"]["ct"], ctrl["nominal_friction"]["cn"]
    a, d = np.zeros((n - 1, n)), np.zeros((n - 1, n))
    for i in range(n - 1):
        a[i, i] = a[i, i + 1] = 1.0
        d[i, i], d[i, i + 1] = 1.0, -1.0
    ddt = np.linalg.inv(d @ d.T)
    k_mat, v_mat = a.T @ ddt @ d, a.T @ ddt @ a
    tri = np.triu(np.ones((n, n)))
    theta, w = tri @ q[:n], tri @ qd[:n]
    s, c = np.diag(np.sin(theta)), np.diag(np.cos(theta))
    g = np.zeros((n + 2, n + 2))
    g[:n, :n] = tri.T @ (inertia * np.eye(n) + m * l**2 * (s @ v_mat @ s + c @ v_mat @ c)) @ tri
    g[n:, n:] = n * m * np.eye(2)
    coriolis = tri.T @ (m * l**2 * (s @ v_mat @ c - c @ v_mat @ s) @ w**2)
    xd, yd = l * k_mat.T @ s @ w + qd[n], -l * k_mat.T @ c @ w + qd[n + 1]
    vt, vn = np.cos(theta) * xd + np.sin(theta) * yd, -np.sin(theta) * xd + np.cos(theta) * yd
    fx = -(ct * vt * np.cos(theta) - cn * vn * np.sin(theta))
    fy = -(ct * vt * np.sin(theta) + cn * vn * np.cos(theta))
    h = np.concatenate([coriolis - tri.T @ (l * s @ k_mat @ fx - l * c @ k_mat @ fy), [-fx.sum(), -fy.sum()]])
    ja = n - 1
    g_aa, g_au, g_ua, g_uu = g[:ja, :ja], g[:ja, ja:], g[ja:, :ja], g[ja:, ja:]
    m_bar = g_aa - g_au @ np.linalg.solve(g_uu, g_ua)
    f = -np.linalg.solve(g_uu, h[ja:])
    beta = -np.linalg.solve(g_uu, g_ua)[0]
    gait, jc, hc = ctrl["gait"], ctrl["joint_control"], ctrl["head_control"]
    phase = gait["frequency"] * t + np.arange(ja) * gait["phase_shift"]
    alpha, omega = gait["amplitude"], gait["frequency"]
    s_ref, s_dot, s_ddot = alpha * np.sin(phase), alpha * omega * np.cos(phase), -alpha * omega**2 * np.sin(phase)
    gains_k, gains_gamma = np.array(jc["k"]), np.array(jc["gamma"])
    err = s_ref + phi_o - q[:ja]
    err_dot = s_dot + phi_o_dot - qd[:ja]
    surface = err_dot + gains_k * err
    delta = scenario["controller"]["guidance"]["look_ahead"]
    u, u_dot, u_ddot = q[n + 1] / delta, qd[n + 1] / delta, f[2] / delta
    theta_ref = -np.arctan(u)
    theta_ref_dot = -u_dot / (1 + u**2)
    theta_ref_ddot = -(u_ddot / (1 + u**2) - 2 * u * u_dot**2 / (1 + u**2) ** 2)
    head_err = (theta_ref - q[ja] + np.pi) % (2 * np.pi) - np.pi
    head_err_dot = theta_ref_dot - qd[ja]
    head_surface = head_err_dot + hc["lambda"] * head_err
    base = s_ddot + gains_k * err_dot + gains_gamma * np.sign(surface)
    phi_o_ddot = (theta_ref_ddot - f[0] - beta @ base + hc["lambda"] * head_err_dot + hc["gamma_theta"] * np.sign(head_surface)) / beta.sum()
    vartheta = base + phi_o_ddot
    return m_bar @ vartheta - g_au @ np.linalg.solve(g_uu, h[ja:]) + h[:ja]


# --------------------------------------------------------------------------- the runs


def forward_dynamics_table(calls: int, repeats: int, rng: np.random.Generator) -> List[str]:
    rows = ["| N | snakepf_rs | Pinocchio `aba` | MuJoCo `mj_forward` | agreement (max rel. diff) |", "|---|---|---|---|---|"]
    for n in (4, 10, 20):
        robot = sp.Robot(n_links=n, **ROBOT)
        q, qd, torques = random_state(n, rng)
        ours = coordinate_free_from_ours(robot, q, qd, robot.forward_dynamics(q, qd, torques))
        forces = robot.link_friction_forces(q, qd)
        qpos, qvel = chain_coordinates(robot, q, qd)
        cells, worst = [median_call_time(lambda: robot.forward_dynamics(q, qd, torques), calls, repeats)], 0.0
        if pin is not None:
            chain = PinocchioChain(n)
            fext = chain.external_forces(qpos, forces)
            theirs = coordinate_free_from_chain(chain.accelerations(qpos, qvel, torques, fext))
            worst = max(worst, np.max(np.abs(theirs - ours)) / np.max(np.abs(ours)))
            cells.append(median_call_time(lambda: chain.accelerations(qpos, qvel, torques, fext), calls, repeats))
        if mujoco is not None:
            mj = MujocoChain(n)
            mj.set(qpos, qvel, torques, forces)
            theirs = coordinate_free_from_chain(mj.accelerations())

            def mj_call() -> None:
                mj.data.qpos[:], mj.data.qvel[:] = qpos, qvel
                mujoco.mj_forward(mj.model, mj.data)

            worst = max(worst, np.max(np.abs(theirs - ours)) / np.max(np.abs(ours)))
            cells.append(median_call_time(mj_call, calls, repeats))
        if worst > 1e-9:
            raise SystemExit(f"N = {n}: the engines disagree (relative difference {worst:.1e}); the race would not be fair")
        base = cells[0]
        text = [f"{1e6 * base:.2f} µs"] + [f"{1e6 * c:.2f} µs ({c / base:.1f}×)" for c in cells[1:]]
        text += ["n/a"] * (3 - len(cells))
        rows.append(f"| {n} | " + " | ".join(text) + f" | {worst:.1e} |")
    return rows


def rollout_table(steps: int, repeats: int, rng: np.random.Generator) -> List[str]:
    dt = 1e-3
    rows = [f"| N | snakepf_rs `rollout` | MuJoCo `rollout` | Pinocchio loop (RK4 in Python) | final-state agreement |", "|---|---|---|---|---|"]
    for n in (4, 10, 20):
        robot = sp.Robot(n_links=n, **{**ROBOT, "ct": 0.0, "cn": 0.0})
        q, qd, _ = random_state(n, rng)
        torques = sinusoidal_torques(n, steps, dt)
        ours_q, ours_qd = sp.rollout(robot, q, qd, torques, dt)
        final = np.concatenate(chain_coordinates(robot, ours_q[-1], ours_qd[-1]))
        cells = [statistics.median(_timed(lambda: sp.rollout(robot, q, qd, torques, dt)) for _ in range(repeats))]
        worst = 0.0
        qpos, qvel = chain_coordinates(robot, q, qd)
        if mujoco is not None:
            mj_run = mujoco_rollout(n, dt, qpos, qvel, torques)
            states, _ = mj_run()
            nq = n + 2
            theirs = np.concatenate([states[0, -1, 1 : 1 + nq], states[0, -1, 1 + nq : 1 + 2 * nq]])
            worst = max(worst, np.max(np.abs(theirs - final)))
            cells.append(statistics.median(_timed(mj_run) for _ in range(repeats)))
        if pin is not None:
            chain = PinocchioChain(n)
            fext = chain.external_forces(qpos, None)

            def pin_loop() -> np.ndarray:
                x, v = qpos.copy(), qvel.copy()
                for k in range(steps):
                    tau = torques[k]
                    a1 = chain.accelerations(x, v, tau, fext)
                    a2 = chain.accelerations(x + 0.5 * dt * v, v + 0.5 * dt * a1, tau, fext)
                    a3 = chain.accelerations(x + 0.5 * dt * (v + 0.5 * dt * a1), v + 0.5 * dt * a2, tau, fext)
                    a4 = chain.accelerations(x + dt * (v + 0.5 * dt * a2), v + dt * a3, tau, fext)
                    x, v = x + dt * (v + dt / 6 * (a1 + a2 + a3)), v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
                return np.concatenate([x, v])

            worst = max(worst, np.max(np.abs(pin_loop() - final)))
            cells.append(statistics.median(_timed(pin_loop) for _ in range(max(1, repeats // 2))))
        base = cells[0]
        text = [f"{1e3 * base:.2f} ms"] + [f"{1e3 * c:.2f} ms ({c / base:.0f}×)" for c in cells[1:]]
        text += ["n/a"] * (3 - len(cells))
        rows.append(f"| {n} | " + " | ".join(text) + f" | {worst:.1e} |")
    return rows


def sinusoidal_torques(n: int, steps: int, dt: float) -> np.ndarray:
    """The open-loop runs' joint torques, one row per step: `0.05 sin(2t + i)` N m on joint `i`."""
    t = np.arange(steps)[:, None] * dt
    return 0.05 * np.sin(2 * t + np.arange(n - 1)[None, :])


def mujoco_rollout(n: int, dt: float, qpos: np.ndarray, qvel: np.ndarray, torques: np.ndarray) -> Callable[[], Any]:
    """MuJoCo's `rollout` (RK4, frictionless) of the chain from `(qpos, qvel)` under the joint
    torques `torques` (one row per step), ready to call."""
    mj = MujocoChain(n, dt)
    mj.set(qpos, qvel, np.zeros(n - 1), None)
    mj.data.qfrc_applied[:] = 0.0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(mj.model, spec))
    mujoco.mj_getState(mj.model, mj.data, state0, spec)
    control = -torques[None, :, :]
    return lambda: mj_rollout.rollout(mj.model, mj.data, state0, control)


def closed_loop_table(repeats: int, rng: np.random.Generator) -> List[str]:
    """One simulated second of the paper's closed loop (`simulate`, N = 4, RK4 at 1 kHz, the
    controller at every stage) against MuJoCo's open-loop `rollout` of a second at 1 kHz of the
    same chain (RK4, frictionless, sinusoidal torques), interleaved."""
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 1.0
    ours: List[float] = []
    theirs: List[float] = []
    mj_run = None
    if mujoco is not None:
        robot = sp.Robot(n_links=4, **{**ROBOT, "ct": 0.0, "cn": 0.0})
        q, qd, _ = random_state(4, rng)
        qpos, qvel = chain_coordinates(robot, q, qd)
        mj_run = mujoco_rollout(4, 1e-3, qpos, qvel, sinusoidal_torques(4, 1000, 1e-3))
    for _ in range(repeats):
        ours.append(_timed(lambda: sp.simulate(scenario)))
        if mj_run is not None:
            theirs.append(_timed(mj_run))
    mine = statistics.median(ours)
    if not theirs:
        return ["| `simulate`, 1 s closed loop | MuJoCo `rollout`, 1 s open loop | ratio |", "|---|---|---|", f"| {1e3 * mine:.2f} ms | n/a | n/a |"]
    other = statistics.median(theirs)
    return [
        "| `simulate`, 1 s closed loop | MuJoCo `rollout`, 1 s open loop | ratio |",
        "|---|---|---|",
        f"| {1e3 * mine:.2f} ms | {1e3 * other:.2f} ms | {mine / other:.3f}× |",
    ]


def _timed(call: Callable[[], Any]) -> float:
    started = time.perf_counter()
    call()
    return time.perf_counter() - started


def control_step_table(calls: int, repeats: int, rng: np.random.Generator) -> List[str]:
    rows = ["| N | `Controller.step` | NumPy control step | ratio | torque agreement |", "|---|---|---|---|---|"]
    for n in (4, 10, 20):
        scenario = sp.paper_scenario(n)
        controller = sp.Controller(scenario)
        q, qd, _ = random_state(n, rng)
        ours = controller.step(1.3, q, qd, dt=0.0)
        theirs = numpy_control_step(scenario, 1.3, q, qd, 0.0, 0.0)
        agreement = np.max(np.abs(ours - theirs)) / np.max(np.abs(ours))
        fast = median_call_time(lambda: controller.step(1.3, q, qd, dt=0.0), calls, repeats)
        slow = median_call_time(lambda: numpy_control_step(scenario, 1.3, q, qd, 0.0, 0.0), max(calls // 20, 10), repeats)
        rows.append(f"| {n} | {1e6 * fast:.2f} µs | {1e6 * slow:.1f} µs | {slow / fast:.0f}× | {agreement:.1e} |")
    return rows


def batch_table(runs: int, duration: float, repeats: int) -> List[str]:
    scenarios = []
    for i in range(runs):
        scenario = sp.paper_scenario()
        scenario["simulation"]["duration"] = duration
        scenario["robot"]["cn"] = 10.0 + 2.0 * i
        scenarios.append(scenario)
    samples: Dict[int, List[float]] = {1: [], 2: []}
    for _ in range(repeats):  # interleaved, so that a noisy neighbour hits both alike
        for threads in (1, 2):
            samples[threads].append(_timed(lambda: sp.simulate_batch(scenarios, threads=threads)))
    times = {threads: statistics.median(values) for threads, values in samples.items()}
    return [
        "| threads | wall time | speed-up |",
        "|---|---|---|",
        f"| 1 | {times[1]:.2f} s | 1.00× |",
        f"| 2 | {times[2]:.2f} s | {times[1] / times[2]:.2f}× |",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (seconds instead of a minute)")
    args = parser.parse_args()
    calls, repeats = (2000, 3) if args.quick else (20000, 7)
    rng = np.random.default_rng(2026)
    peers = ", ".join(
        f"{name} {module.__version__}" for name, module in (("pinocchio", pin), ("mujoco", mujoco)) if module is not None
    )
    print(f"snakepf_rs {sp.__version__}; {peers or 'no peers installed'}; numpy {np.__version__}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; {time.strftime('%Y-%m-%d')}\n")
    print("Forward dynamics with friction, per call from Python (median):\n")
    print("\n".join(forward_dynamics_table(calls, repeats, rng)))
    print("\nOpen-loop trajectory, 1000 RK4 steps of 1 ms, frictionless (median):\n")
    print("\n".join(rollout_table(1000, repeats, rng)))
    print("\nThe paper's closed loop against MuJoCo's open-loop rollout, one simulated second at 1 kHz, N = 4 (median):\n")
    print("\n".join(closed_loop_table(max(repeats, 15), rng)))
    print("\nOne control step from Python (median):\n")
    print("\n".join(control_step_table(calls, repeats, rng)))
    print("\nsimulate_batch, 8 paper scenarios of 100 s (median):\n")
    print("\n".join(batch_table(8, 100.0, repeats)))


if __name__ == "__main__":
    main()
