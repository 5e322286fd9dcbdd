"""Ground identification: friction coefficients from a logged run, by least squares on the
equations of motion.

Every ground law of snakepf is linear in its coefficients for a fixed smoothing speed: the
generalised friction force is ``F_diss(q, q̇) = Σ_j c_j Y_j(q, q̇)``, where ``Y_j`` is the
friction force of the same robot on the *unit* ground (coefficient ``j`` one, the others
zero). The equations of motion ``G(q) q̈ + c(q, q̇) + F_diss = τ`` then give, at every sample,
``N + 2`` linear equations in the coefficients:

    Σ_j c_j Y_j(q_k, q̇_k) = τ_k − G(q_k) q̈_k − c(q_k, q̇_k),

with ``q̈`` from the logged ``q̇`` by central differences, solved for the coefficients over
every sample at once (by instrumental variables, which measurement noise does not bias).

The logged torques must be the torques that acted over each sample interval: a sliding-mode
torque with the discontinuous ``sign`` switching chatters at the integrator's rate, and its
value at the sample instants is not its mean over the interval. For such a log, fit on the
rows that carry no torque (``rows="unactuated"``: the head angle's and the position's, three
equations a sample). Those need no torque, and their accelerations, central differences of the
logged ``q̇``, are the interval means that the chatter averages out of. On the paper's own run
(``sign``, 50 ms samples) they give ``c_t, c_n = 2.007, 20.19`` against the true ``2, 20``,
where every row gives ``3.29, 32.8``.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Tuple, Union

import numpy as np

from snakepf_rs import _snakepf_rs as _rs
from snakepf_rs._api import FloatArray, SimulationResult
from snakepf_rs._errors import ConfigError

#: The coefficients each ground kind is fitted by, in the order of the returned dict.
COEFFICIENTS: Dict[str, Tuple[str, ...]] = {
    "viscous": ("ct", "cn"),
    "coulomb": ("mu_t", "mu_n"),
    "directional": ("mu_forward", "mu_backward", "mu_normal"),
}

Log = Union[SimulationResult, Mapping[str, Any]]


def _unit_grounds(kind: str, smoothing: float, gravity: float) -> List[Dict[str, Any]]:
    """One ground per coefficient, that coefficient 1 and the others 0."""
    names = COEFFICIENTS[kind]
    grounds = []
    for name in names:
        law: Dict[str, Any] = {other: float(other == name) for other in names}
        if kind != "viscous":
            law["smoothing"] = smoothing
        grounds.append({kind: law, "gravity": gravity})
    return grounds


def _log_arrays(log: Log, n_links: int) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    arrays = []
    for name, width in (("t", None), ("q", n_links + 2), ("qd", n_links + 2), ("torques", n_links - 1)):
        try:
            value = log[name] if isinstance(log, Mapping) else getattr(log, name)
        except (KeyError, AttributeError):
            raise ConfigError(f"the log has no `{name}` (it needs t, q, qd and torques)", name) from None
        array = np.asarray(value, dtype=float)
        expected = (array.shape[0],) if width is None else (array.shape[0], width)
        if array.shape != expected:
            raise ConfigError(f"`{name}` must have shape {('T',) if width is None else ('T', width)}, got {array.shape}", name)
        if not np.all(np.isfinite(array)):
            raise ConfigError(f"`{name}` holds NaN or infinite values", name)
        arrays.append(array)
    t, q, qd, torques = arrays
    if len(t) < 3 or not np.all(np.diff(t) > 0):
        raise ConfigError("`t` needs at least 3 samples, strictly increasing", "t")
    return t, q, qd, torques


def identify_ground(
    robot: "_rs.Robot",
    log: Log,
    kind: str = "viscous",
    *,
    smoothing: float = 0.01,
    gravity: float = 9.81,
    method: str = "instrumental",
    rows: str = "all",
) -> Dict[str, float]:
    """Fits the coefficients of a ground of ``kind`` to a logged run of ``robot``.

    ``robot``: a :class:`Robot` (its geometry and inertia are used; its ground is not).
    ``log``: a :class:`SimulationResult`, or a mapping with ``t (T,)``, ``q (T, N+2)``,
    ``qd (T, N+2)``, ``torques (T, N-1)`` (measured on a robot, for instance), sampled finely
    enough for central differences of ``qd`` (a few tens of samples per gait period).
    ``kind``: ``"viscous"`` (fits ``ct``, ``cn``), ``"coulomb"`` (``mu_t``, ``mu_n``) or
    ``"directional"`` (``mu_forward``, ``mu_backward``, ``mu_normal``); the Coulomb laws are
    fitted for the given ``smoothing`` speed (m/s) and ``gravity`` (m/s²).
    ``method``: ``"instrumental"`` (the default) or ``"least_squares"``. Measurement noise in
    ``qd`` enters the regressors ``Y_j``, and plain least squares is then biased towards zero
    (by the ratio of the noise's variance to the signal's in ``Y``: 25 % for 1 mm/s of noise
    on the paper's robot). The instrumental-variable fit uses ``Y_j`` evaluated at the mean
    of the neighbouring samples' ``q̇`` as instruments: their noise is independent of the
    regressors' and uncorrelated with the central difference ``q̈_k``, so white noise leaves
    the fit unbiased. On noise-free logs both agree.
    ``rows``: ``"all"`` (the default: every equation of motion) or ``"unactuated"`` (the head
    angle's and the position's only, which carry no torque: for logs whose torques chatter,
    like the paper's ``sign`` switching; see the module's documentation).

    Returns the coefficients by name and ``"residual"``, the relative residual
    ``‖b − A c‖/‖b‖`` of the fit (near 0 when the law explains the log, larger for noise or
    the wrong kind of ground). The first and last samples (one-sided differences) are left out.
    """
    if not isinstance(robot, _rs.Robot):
        raise TypeError(f"`robot` must be a snakepf_rs.Robot, got {type(robot).__name__}")
    if kind not in COEFFICIENTS:
        raise ConfigError(f"kind must be one of {', '.join(COEFFICIENTS)}, got {kind!r}", "kind")
    if method not in ("instrumental", "least_squares"):
        raise ConfigError(f"method must be 'instrumental' or 'least_squares', got {method!r}", "method")
    if rows not in ("all", "unactuated"):
        raise ConfigError(f"rows must be 'all' or 'unactuated', got {rows!r}", "rows")
    for name, value in (("smoothing", smoothing), ("gravity", gravity)):
        if not (np.isfinite(value) and value > 0):
            raise ConfigError(f"{name} must be finite and > 0, got {value!r}", name)
    n = int(robot.n_links)
    t, q, qd, torques = _log_arrays(log, n)
    body: Dict[str, Any] = {
        "n_links": n,
        "link_mass": robot.link_mass,
        "half_length": robot.half_length,
        "link_inertia": robot.link_inertia,
    }
    frictionless = _rs.Robot(**body, ct=0.0, cn=0.0)
    units = [_rs.Robot(**body, ground=g) for g in _unit_grounds(kind, smoothing, gravity)]
    qdd = np.gradient(qd, t, axis=0)
    inner = range(1, len(t) - 1)
    dof = n + 2
    regressors = np.empty((len(inner), dof, len(units)))
    instruments = np.empty_like(regressors)
    rhs = np.empty((len(inner), dof))
    for row, k in enumerate(inner):
        tau = np.zeros(dof)
        tau[: n - 1] = torques[k]
        rhs[row] = tau - frictionless.inverse_dynamics(q[k], qd[k], qdd[k])
        neighbours = 0.5 * (qd[k - 1] + qd[k + 1])
        for j, unit in enumerate(units):
            regressors[row, :, j] = unit.dissipative_force(q[k], qd[k])
            instruments[row, :, j] = unit.dissipative_force(q[k], neighbours)
    first = 0 if rows == "all" else n - 1  # the joints' rows come first
    a = regressors[:, first:].reshape(-1, len(units))
    z = instruments[:, first:].reshape(-1, len(units))
    b = rhs[:, first:].reshape(-1)
    if np.linalg.matrix_rank(a) < len(units):
        raise ConfigError(
            f"the log cannot tell the {kind} coefficients apart (the links barely move, or move "
            "in one direction only): identify from a run of the gait",
            "log",
        )
    if method == "least_squares":
        coefficients, *_ = np.linalg.lstsq(a, b, rcond=None)
    else:
        coefficients = np.linalg.solve(z.T @ a, z.T @ b)
    fit: Dict[str, float] = {name: float(c) for name, c in zip(COEFFICIENTS[kind], coefficients)}
    scale = max(float(np.linalg.norm(b)), 1e-300)
    fit["residual"] = float(np.linalg.norm(b - a @ coefficients)) / scale
    return fit
