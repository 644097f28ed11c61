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
