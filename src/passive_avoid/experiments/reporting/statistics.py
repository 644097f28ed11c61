"""Statistics of Monte-Carlo runs and trials: bootstrap intervals and the Wilson interval.

Every interval the reports print comes from here:

* :func:`bootstrap_ci`: the bootstrap interval of any statistic of one or more samples,
  resampled *paired* (the same draw of indices for every sample, so that runs that share
  their noise sequence, or trials that share their randomisation, stay together);
* :func:`bootstrap_mean_ci`: the same for the mean of one sample;
* :func:`wilson_interval`: the Wilson score interval of a proportion (a collision rate).

The bootstrap is the *expanded* percentile bootstrap (Hesterberg 2015, "What teachers
should know about the bootstrap"): the percentile interval undercovers for small samples
(about 91 % instead of 95 % for normal data at n = 10), so its quantiles are taken at
``Phi(-sqrt(n / (n - 1)) t_{n-1})`` instead of ``alpha / 2``; for n = 1000 the two agree
to 0.1 %.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.stats import norm
from scipy.stats import t as student_t

from ..._validation import as_float_array
from ...exceptions import InvalidParameterError


class Interval(NamedTuple):
    """A confidence interval ``[low, high]`` (NaN bounds: nothing to estimate from)."""

    low: float
    high: float


class Estimate(NamedTuple):
    """A point estimate with its confidence interval."""

    value: float
    ci: Interval


NAN_INTERVAL = Interval(float("nan"), float("nan"))


def _confidence(confidence: float) -> float:
    if not 0 < confidence < 1:
        raise InvalidParameterError(f"confidence: must be in (0, 1), got {confidence}")
    return float(confidence)


def expanded_tail(n: int, confidence: float = 0.95) -> float:
    """Lower quantile level of the expanded percentile bootstrap for ``n`` values."""
    alpha = (1.0 - _confidence(confidence)) / 2.0
    if n < 2:
        return alpha
    widened = np.sqrt(n / (n - 1.0)) * student_t.ppf(1.0 - alpha, n - 1)
    return float(norm.cdf(-widened))


def bootstrap_ci(
    statistic: Callable[..., np.ndarray],
    *samples,
    confidence: float = 0.95,
    resamples: int = 4000,
    seed: int = 0,
) -> Estimate:
    """Paired, expanded-percentile bootstrap interval of ``statistic(*samples)``.

    Args:
        statistic: Maps arrays of shape ``(R, n)`` (one per sample, rows are resamples) to
            shape ``(R,)``; e.g. ``lambda a, b: a.mean(1) - b.mean(1)``.
        samples: One or more samples of equal length ``n``; row ``i`` of every sample is
            resampled together.
        confidence: Coverage of the interval.
        resamples: Number of bootstrap resamples.
        seed: Seed of the resampling.

    Returns:
        The statistic of the samples and its interval; NaN for empty samples, the
        degenerate interval ``[v, v]`` for a single value.
    """
    data = [as_float_array(s, "samples").reshape(-1) for s in samples]
    if not data:
        raise InvalidParameterError("samples: at least one sample is required")
    n = data[0].size
    if any(d.size != n for d in data):
        raise InvalidParameterError(
            f"samples: paired samples must have equal lengths, got {[d.size for d in data]}"
        )
    _confidence(confidence)
    if n == 0:
        return Estimate(float("nan"), NAN_INTERVAL)
    value = float(np.asarray(statistic(*(d[None, :] for d in data))).reshape(-1)[0])
    if n == 1:
        return Estimate(value, Interval(value, value))
    rng = np.random.default_rng(seed)
    index = rng.integers(0, n, (int(resamples), n))
    values = np.asarray(statistic(*(d[index] for d in data)), dtype=float).reshape(-1)
    tail = expanded_tail(n, confidence)
    finite = values[np.isfinite(values)]
    if finite.size < values.size / 2:
        return Estimate(value, NAN_INTERVAL)
    low, high = np.quantile(finite, [tail, 1.0 - tail])
    return Estimate(value, Interval(float(low), float(high)))


def _mean(a: np.ndarray) -> np.ndarray:
    return a.mean(axis=-1)


def bootstrap_mean_ci(
    values, confidence: float = 0.95, resamples: int = 4000, seed: int = 0
) -> Interval:
    """Expanded-percentile bootstrap interval of the mean (seeded, vectorised).

    A single value gives the degenerate interval ``[v, v]``; an empty input NaNs.
    """
    return bootstrap_ci(_mean, values, confidence=confidence, resamples=resamples, seed=seed).ci


def mean_difference(a, b, seed: int = 0) -> Estimate:
    """``mean(a) - mean(b)`` of paired samples, with its bootstrap interval."""
    return bootstrap_ci(lambda x, y: x.mean(axis=-1) - y.mean(axis=-1), a, b, seed=seed)


def std_difference(a, b, seed: int = 0) -> Estimate:
    """``std(a) - std(b)`` (ddof 1) of paired samples, with its bootstrap interval."""
    return bootstrap_ci(
        lambda x, y: x.std(axis=-1, ddof=1) - y.std(axis=-1, ddof=1), a, b, seed=seed
    )


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> Interval:
    """Wilson score interval of a binomial proportion (e.g. a collision rate)."""
    if trials <= 0:
        return NAN_INTERVAL
    if not 0 <= successes <= trials:
        raise InvalidParameterError(f"successes: must be in 0..{trials}, got {successes}")
    z = float(norm.ppf(0.5 + _confidence(confidence) / 2.0))
    p = successes / trials
    denominator = 1.0 + z * z / trials
    center = (p + z * z / (2 * trials)) / denominator
    half = z * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    low = 0.0 if successes == 0 else max(0.0, center - half)  # exact ends, no rounding
    high = 1.0 if successes == trials else min(1.0, center + half)
    return Interval(float(low), float(high))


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
