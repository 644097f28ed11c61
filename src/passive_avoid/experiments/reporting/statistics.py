"""Summary statistics of Monte-Carlo runs: bootstrap CI of the mean, Wilson interval."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.stats import norm

from ..._validation import as_float_array
from ...exceptions import InvalidParameterError


class Interval(NamedTuple):
    """A confidence interval ``[low, high]``."""

    low: float
    high: float


def bootstrap_mean_ci(
    values, confidence: float = 0.95, resamples: int = 4000, seed: int = 0
) -> Interval:
    """Percentile bootstrap confidence interval of the mean (seeded, vectorised).

    A single value gives the degenerate interval ``[v, v]``; an empty input NaNs.
    """
    data = as_float_array(values, "values").reshape(-1)
    if not 0 < confidence < 1:
        raise InvalidParameterError(f"confidence: must be in (0, 1), got {confidence}")
    if data.size == 0:
        return Interval(float("nan"), float("nan"))
    if data.size == 1:
        return Interval(float(data[0]), float(data[0]))
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, data.size, (resamples, data.size))].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha])
    return Interval(float(low), float(high))


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> Interval:
    """Wilson score interval of a binomial proportion (e.g. a collision rate)."""
    if trials <= 0:
        return Interval(float("nan"), float("nan"))
    if not 0 <= successes <= trials:
        raise InvalidParameterError(f"successes: must be in 0..{trials}, got {successes}")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / trials
    denominator = 1.0 + z * z / trials
    center = (p + z * z / (2 * trials)) / denominator
    half = z * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return Interval(float(max(0.0, center - half)), float(min(1.0, center + half)))


class SampleSummary(NamedTuple):
    """Mean, sample standard deviation and 95 % bootstrap CI of the mean of ``n`` values."""

    n: int
    mean: float
    std: float
    ci: Interval


def summarize(values, seed: int = 0) -> SampleSummary:
    """:class:`SampleSummary` of ``values`` (std with ``ddof=1``; 0 for one value)."""
    data = as_float_array(values, "values").reshape(-1)
    std = float(np.std(data, ddof=1)) if data.size > 1 else 0.0
    mean = float(np.mean(data)) if data.size else float("nan")
    return SampleSummary(int(data.size), mean, std, bootstrap_mean_ci(data, seed=seed))
