"""The exceptions of snakepf_rs. Each refines a builtin, so callers may catch either."""

from __future__ import annotations

from typing import Any, Optional


class SnakeError(Exception):
    """Base class of every error snakepf_rs raises on purpose."""


class ConfigError(SnakeError, ValueError):
    """An invalid value: a parameter out of range, an array of the wrong length, a NaN, an
    unknown or missing scenario key. ``field`` names the offending argument or the dotted path
    of the scenario field from its root, list entries included
    (``"controller.joint_control.gamma[2]"``), when known."""

    def __init__(self, message: str, field: Optional[str] = None) -> None:
        super().__init__(message)
        self.field = field

    def __reduce__(self) -> Any:
        return (type(self), (str(self), self.field))


class NumericalError(SnakeError, ArithmeticError):
    """A computation whose inputs are finite but so extreme that an intermediate quantity
    overflowed (for example ``forward_dynamics`` with velocities of ``1e200``): not bad input,
    but no finite answer either. ``quantity`` names what overflowed."""

    def __init__(self, message: str, quantity: Optional[str] = None) -> None:
        super().__init__(message)
        self.quantity = quantity

    def __reduce__(self) -> Any:
        return (type(self), (str(self), self.quantity))


class SimulationError(SnakeError, RuntimeError):
    """A run or a control step failed numerically: the state diverged (non-finite, or beyond
    ``simulation.limits``), the head-angle compensator became singular, or the adaptive
    integrator's step collapsed. ``time`` (s) and ``quantity`` say when and what; for
    :func:`snakepf_rs.simulate`, ``result`` holds every sample recorded before the failure, and
    for :func:`snakepf_rs.rollout` the ``(q, qd)`` arrays of the states computed until then."""

    def __init__(self, message: str, time: Optional[float] = None, quantity: Optional[str] = None) -> None:
        super().__init__(message)
        self.time = time
        self.quantity = quantity
        self.result: Any = None

    def __reduce__(self) -> Any:
        return (_rebuild_simulation_error, (str(self), self.time, self.quantity, self.result))


def _rebuild_simulation_error(message: str, time: Optional[float], quantity: Optional[str], result: Any) -> SimulationError:
    error = SimulationError(message, time, quantity)
    error.result = result
    return error


class SimulationInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (or by a ``KeyboardInterrupt`` its progress callback raised):
    what was computed is kept. ``time`` (s) is how far the run got; ``result`` holds the
    samples recorded until then: for :func:`snakepf_rs.simulate` the partial
    :class:`SimulationResult`, for :func:`snakepf_rs.simulate_batch` the list of every run's
    result in order (finished runs complete, interrupted ones partial), for
    :func:`snakepf_rs.rollout` the ``(q, qd)`` arrays so far. A ``KeyboardInterrupt``, so that
    ``except KeyboardInterrupt`` catches it as before."""

    def __init__(self, message: str, time: Optional[float] = None) -> None:
        super().__init__(message)
        self.time = time
        self.result: Any = None

    def __reduce__(self) -> Any:
        return (_rebuild_interrupted, (str(self), self.time, self.result))


def _rebuild_interrupted(message: str, time: Optional[float], result: Any) -> SimulationInterrupted:
    error = SimulationInterrupted(message, time)
    error.result = result
    return error
