"""Shared fixtures: short scenarios and an independent NumPy model."""

from __future__ import annotations

from typing import Any, Dict

import numpy as np
import pytest

import snakepf_rs as sp


@pytest.fixture
def short_paper() -> Dict[str, Any]:
    """The paper's scenario cut to 20 s of robot time."""
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 20.0
    return scenario


def numpy_model(params: Dict[str, Any], q: np.ndarray, qd: np.ndarray, torques: np.ndarray) -> Dict[str, np.ndarray]:
    """The absolute-angle model of Liljebäck et al. (docs/model.md §2), written from scratch in NumPy:
    metric, Coriolis force, friction and accelerations in the coordinates q = [φ, θ_N, p]."""
    n, m, l, inertia = params["n_links"], params["link_mass"], params["half_length"], params["link_inertia"]
    ct, cn = params["ct"], params["cn"]
    a = np.zeros((n - 1, n))
    d = np.zeros((n - 1, n))
    for i in range(n - 1):
        a[i, i] = a[i, i + 1] = 1.0
        d[i, i], d[i, i + 1] = 1.0, -1.0
    ddt_inv = np.linalg.inv(d @ d.T)
    k = a.T @ ddt_inv @ d
    v = a.T @ ddt_inv @ a
    t = np.triu(np.ones((n, n)))
    theta, theta_dot = t @ q[:n], t @ qd[:n]
    s, c = np.diag(np.sin(theta)), np.diag(np.cos(theta))
    m_theta = inertia * np.eye(n) + m * l**2 * (s @ v @ s + c @ v @ c)
    w = m * l**2 * (s @ v @ c - c @ v @ s)
    g = np.zeros((n + 2, n + 2))
    g[:n, :n] = t.T @ m_theta @ t
    g[n:, n:] = n * m * np.eye(2)
    coriolis = np.concatenate([t.T @ (w @ theta_dot**2), np.zeros(2)])
    xd = l * k.T @ s @ theta_dot + qd[n]
    yd = -l * k.T @ c @ theta_dot + qd[n + 1]
    fx, fy = np.zeros(n), np.zeros(n)
    for i in range(n):
        rot = np.array([[np.cos(theta[i]), -np.sin(theta[i])], [np.sin(theta[i]), np.cos(theta[i])]])
        fx[i], fy[i] = -rot @ np.diag([ct, cn]) @ rot.T @ np.array([xd[i], yd[i]])
    generalized_friction_theta = l * s @ k @ fx - l * c @ k @ fy
    friction = -np.concatenate([t.T @ generalized_friction_theta, [fx.sum(), fy.sum()]])
    tau = np.concatenate([torques, np.zeros(3)])
    qdd = np.linalg.solve(g, tau - coriolis - friction)
    positions = np.stack([-l * k.T @ np.cos(theta) + q[n], -l * k.T @ np.sin(theta) + q[n + 1]], axis=1)
    return {"metric": g, "coriolis": coriolis, "friction": friction, "qdd": qdd, "positions": positions}


def central(f, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of ``f`` at ``x``: column ``k`` is ``∂f/∂x_k``."""
    columns = []
    for k in range(x.size):
        step = np.zeros_like(x)
        step[k] = h
        columns.append((f(x + step) - f(x - step)) / (2 * h))
    return np.stack(columns, axis=1)
