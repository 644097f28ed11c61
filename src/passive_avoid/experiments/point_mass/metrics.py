"""Per-run metrics of a simulated trajectory batch."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...simulation import Trajectory


class RunMetrics(NamedTuple):
    """Metrics of each of ``B`` runs (arrays of shape ``(B,)``).

    Attributes:
        min_distance: Minimum signed distance to the inflated surfaces [m].
        collided: Whether the distance was negative at any step.
        max_force: Maximum control-force norm [N].
        final_distance: Distance of the final position to the attractor [m] (NaN if the
            desired velocity has no attractor).
        closest_time: Time of closest approach to an obstacle [s].
    """

    min_distance: np.ndarray
    collided: np.ndarray
    max_force: np.ndarray
    final_distance: np.ndarray
    closest_time: np.ndarray


def run_metrics(trajectory: Trajectory, attractor: np.ndarray | None) -> RunMetrics:
    """Compute :class:`RunMetrics` from a :class:`~passive_avoid.simulation.Trajectory`."""
    distance = trajectory.distance
    with np.errstate(invalid="ignore"):
        min_distance = np.min(distance, axis=0)
        closest = np.argmin(np.where(np.isnan(distance), np.inf, distance), axis=0)
        max_force = (
            np.max(trajectory.force_norm, axis=0)
            if trajectory.force_norm.size
            else np.zeros(distance.shape[1])
        )
    if attractor is None:
        final = np.full(distance.shape[1], np.nan)
    else:
        final = np.linalg.norm(trajectory.final_position - attractor, axis=-1)
    return RunMetrics(
        min_distance=min_distance,
        collided=min_distance < 0.0,
        max_force=max_force,
        final_distance=final,
        closest_time=trajectory.time[closest],
    )


#: Fraction of a gain-sweep run, at its end, over which orbits are judged.
TAIL = 0.5
#: A position counts as "at the attractor" within this distance [m].
SETTLE_TOLERANCE = 0.05
#: An orbit is closed (periodic) if it returns within this fraction of its spread, and
#: clearly not closed beyond :data:`OPEN_ORBIT`; in between, the sampling cannot tell (a
#: closed curve sampled every 36 degrees leaves its chords by 5 % of its radius).
PERIOD_TOLERANCE = 0.02
OPEN_ORBIT = 0.1
#: Positions beyond this norm [m] count as diverged.
BOUND = 1e6


class OrbitMetrics(NamedTuple):
    """How a single-agent run ends (the last :data:`TAIL` of its steps).

    Attributes:
        bounded: Every position finite and within :data:`BOUND` [m].
        spread: Largest distance of a tail position from the tail's mean [m] (inf if
            unbounded).
        period: Smallest ``p`` (at most half the tail) with ``|x_{t+p} - x_t|`` below
            :data:`PERIOD_TOLERANCE` times the spread over the whole tail; 0 if none (and
            for a run at rest, whose spread is below 1 mm).
        closure: How far the path is from a closed curve: the largest distance of a
            position of the tail's second half from the path the run traced before it
            (the tail's segments that end at least one spread of path length earlier),
            divided by the spread. 0 for an exactly periodic orbit, small for a closed
            orbit sampled at an irrational rotation, large for a spiral or an irregular
            motion; inf if the tail is too short to tell or the run is at rest.
        tail_distance: ``(min, max)`` distance to the attractor over the tail [m] (NaN
            without an attractor).
        settle_step: First step from which the distance to the attractor stays below
            :data:`SETTLE_TOLERANCE` (-1 if never or without an attractor).
    """

    bounded: bool
    spread: float
    period: int
    closure: float
    tail_distance: tuple[float, float]
    settle_step: int


def orbit_metrics(position: np.ndarray, attractor: np.ndarray | None) -> OrbitMetrics:
    """:class:`OrbitMetrics` of the positions ``(T + 1, N)`` of one run."""
    steps = position.shape[0] - 1
    tail = position[-max(round(TAIL * steps), 4) :]
    with np.errstate(all="ignore"):
        bounded = bool(np.all(np.isfinite(position)) and np.max(np.abs(position)) < BOUND)
        if attractor is None:
            distance = np.full(position.shape[0], np.nan)
        else:
            distance = np.linalg.norm(position - attractor, axis=-1)
    if not bounded:
        return OrbitMetrics(False, float("inf"), 0, float("inf"), (float("nan"), float("nan")), -1)
    spread = float(np.max(np.linalg.norm(tail - tail.mean(axis=0), axis=-1)))
    period = 0
    if spread > 1e-3:
        for p in range(1, len(tail) // 2 + 1):
            returns = np.linalg.norm(tail[p:] - tail[:-p], axis=-1)
            if np.max(returns) <= PERIOD_TOLERANCE * spread:
                period = p
                break
    closure = _closure(tail, spread) if spread > 1e-3 else float("inf")
    tail_distance = distance[-len(tail) :]
    far = np.flatnonzero(~(distance < SETTLE_TOLERANCE))
    if attractor is None or (far.size and far[-1] == steps):
        settle = -1
    else:
        settle = int(far[-1] + 1) if far.size else 0
    return OrbitMetrics(
        True,
        spread,
        period,
        closure,
        (float(np.min(tail_distance)), float(np.max(tail_distance))),
        settle,
    )


def _closure(tail: np.ndarray, spread: float) -> float:
    """:attr:`OrbitMetrics.closure` of the tail positions ``(L, N)``."""
    start, step = tail[:-1], np.diff(tail, axis=0)
    length = np.linalg.norm(step, axis=-1)
    arc = np.concatenate([[0.0], np.cumsum(length)])
    points = tail[len(tail) // 2 :]
    offset = points[:, None, :] - start[None, :, :]
    along = np.einsum("psi,si->ps", offset, step) / np.maximum(length**2, 1e-300)
    nearest = start + np.clip(along, 0.0, 1.0)[..., None] * step
    gap = np.linalg.norm(nearest - points[:, None, :], axis=-1)
    earlier = arc[len(tail) // 2 :, None] - arc[None, 1:] >= spread
    if not np.all(earlier.any(axis=1)):
        return float("inf")
    return float(np.max(np.min(np.where(earlier, gap, np.inf), axis=1)) / spread)


class ErrorMetrics(NamedTuple):
    """The velocity error ``e_t = xdot_t - f(x_t)`` of one run.

    Attributes:
        growth: Per-step factor ``(|e_T| / |e_0|)^(1 / T)`` (inf if the error diverged,
            0 if it vanished).
        alternation: Fraction of steps with ``e_{t+1} . e_t < 0`` (an oscillation that
            flips sign every step gives 1), over the steps where ``e`` is not negligible.
    """

    growth: float
    alternation: float


def error_metrics(error: np.ndarray) -> ErrorMetrics:
    """:class:`ErrorMetrics` of the error vectors ``(T + 1, N)`` of one run."""
    steps = error.shape[0] - 1
    with np.errstate(all="ignore"):
        norm = np.linalg.norm(error, axis=-1)
        first, last = norm[0], norm[-1]
        if not np.isfinite(last) or last > 1e100:
            growth = float("inf")
        elif first == 0:
            growth = 0.0 if last == 0 else float("inf")
        else:
            growth = float((last / first) ** (1.0 / max(steps, 1)))
        dots = np.einsum("ti,ti->t", error[1:], error[:-1])
        relevant = (norm[1:] > 1e-9 * first) & (norm[:-1] > 1e-9 * first) & np.isfinite(dots)
    alternation = float(np.mean(dots[relevant] < 0)) if relevant.any() else 0.0
    return ErrorMetrics(growth, alternation)
