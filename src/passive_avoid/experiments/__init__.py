"""Reproduce the paper's evaluation: batched runs, statistics, claims, figures, report."""

from .metrics import RunMetrics, run_metrics
from .runner import GainRun, LevelSummary, SceneResult, run_scene, total_steps
from .runs import RunTable
from .statistics import Interval, SampleSummary, bootstrap_mean_ci, summarize, wilson_interval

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
