"""Per-batch statistics of the moving-obstacle study (for its tables and figures)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..reporting.statistics import Interval, summarize, wilson_interval
from .study import GAMMA, MAIN, SCALING, MovingResult


class SpeedSummary(NamedTuple):
    """Statistics of one batch (a controller, noise level, speed and parameter set).

    Attributes:
        controller, level, speed, gamma_critical, distance_scaling: The batch.
        n: Runs.
        collisions: Runs with a negative minimum distance.
        rate: Collision rate, with its Wilson 95 % interval ``rate_ci``.
        mean_distance: Mean minimum distance [m], with its bootstrap interval.
        mean_max_force: Mean of the runs' largest control force [N].
        max_desired_speed: Largest ``|f|`` over the runs [m/s] (NaN where not measured).
        max_speed: Largest agent speed over the runs [m/s].
        injected_energy: Mean energy injected by the control force per run [J], with its
            bootstrap interval.
        injecting_share: Mean share of the steps in which the control force injects energy.
    """

    controller: str
    level: float
    speed: float
    gamma_critical: float
    distance_scaling: float
    n: int
    collisions: int
    rate: float
    rate_ci: Interval
    mean_distance: float
    distance_ci: Interval
    mean_max_force: float
    max_desired_speed: float
    max_speed: float
    injected_energy: float
    energy_ci: Interval
    injecting_share: float


def _nanmax(values: np.ndarray) -> float:
    return float(np.nanmax(values)) if np.any(np.isfinite(values)) else math.nan


def batch_summary(result: MovingResult, part: str = MAIN, **conditions) -> SpeedSummary:
    """:class:`SpeedSummary` of the runs of ``part`` that match ``conditions``
    (``controller``, ``level``, ``speed`` and optionally the parameters)."""
    rows = result.batch(part=part, **conditions)
    hits = int(np.count_nonzero(rows["collided"]))
    n = len(rows["collided"])
    distance = summarize(rows["min_distance"].astype(float), seed=result.seed)
    energy = rows["injected_energy"].astype(float)
    measured = np.all(np.isfinite(energy)) and n > 0
    energy_stats = summarize(energy, seed=result.seed) if measured else None
    first = {k: rows[k][0] if n else math.nan for k in ("gamma_critical", "distance_scaling")}
    return SpeedSummary(
        str(conditions.get("controller", "")),
        float(conditions.get("level", math.nan)),
        float(conditions.get("speed", math.nan)),
        float(first["gamma_critical"]),
        float(first["distance_scaling"]),
        n,
        hits,
        hits / max(n, 1),
        wilson_interval(hits, n),
        distance.mean,
        distance.ci,
        float(np.mean(rows["max_force"].astype(float))) if n else math.nan,
        _nanmax(rows["max_desired_speed"].astype(float)),
        _nanmax(rows["max_speed"].astype(float)),
        energy_stats.mean if energy_stats else math.nan,
        energy_stats.ci if energy_stats else Interval(math.nan, math.nan),
        float(np.mean(rows["injecting_share"].astype(float))) if measured else math.nan,
    )


def main_summaries(result: MovingResult) -> list[SpeedSummary]:
    """Every (controller, level, speed) batch of the main part."""
    return [
        batch_summary(result, controller=c, level=level, speed=speed)
        for c in result.controllers
        for level in result.levels
        for speed in result.spec.speeds
    ]


def own_values(result: MovingResult, controller: str) -> tuple[float, float]:
    """The scene's own ``Gamma_crit`` (NaN for a controller without one) and ``R0``."""
    rows = result.batch(part=MAIN, controller=controller)
    return float(rows["gamma_critical"][0]), float(rows["distance_scaling"][0])


def series(
    result: MovingResult,
    controller: str,
    gamma_critical: float | None = None,
    distance_scaling: float | None = None,
) -> list[SpeedSummary]:
    """One summary per speed at the noisy level for ``controller`` with ``gamma_critical``
    or ``distance_scaling`` changed (``None``: the scene's own; the main runs then)."""
    own_gamma, own_r0 = own_values(result, controller)
    part, extra = MAIN, {}
    if gamma_critical is not None and not math.isclose(gamma_critical, own_gamma):
        part, extra = GAMMA, {"gamma_critical": float(gamma_critical)}
    if distance_scaling is not None and not math.isclose(distance_scaling, own_r0):
        part, extra = SCALING, {"distance_scaling": float(distance_scaling)}
    return [
        batch_summary(
            result, part, controller=controller, level=result.noisy_level, speed=speed, **extra
        )
        for speed in result.spec.speeds
    ]


__all__ = ["SpeedSummary", "batch_summary", "main_summaries", "own_values", "series"]
