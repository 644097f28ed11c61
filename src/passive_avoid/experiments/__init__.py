"""Reproduce the paper's evaluation: batched runs, statistics, claims, figures, report."""

from .point_mass.metrics import RunMetrics, run_metrics
from .point_mass.runner import GainRun, LevelSummary, SceneResult, run_scene, total_steps
from .reporting.runs import RunTable
from .reporting.statistics import (
    Interval,
    SampleSummary,
    bootstrap_mean_ci,
    summarize,
    wilson_interval,
)

__all__ = [
    "GainRun",
    "Interval",
    "LevelSummary",
    "RunMetrics",
    "RunTable",
    "SampleSummary",
    "SceneResult",
    "bootstrap_mean_ci",
    "run_metrics",
    "run_scene",
    "summarize",
    "total_steps",
    "wilson_interval",
]
