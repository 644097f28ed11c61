"""Reproduce the paper's evaluation: batched runs, statistics, claims, figures, report."""

from .point_mass.metrics import RunMetrics, run_metrics
from .point_mass.runner import GainRun, LevelSummary, SceneResult, run_scene, total_steps
from .reporting.runs import RunTable
from .reporting.statistics import (
    Estimate,
    Interval,
    SampleSummary,
    bootstrap_ci,
    bootstrap_mean_ci,
    summarize,
    wilson_interval,
)
from .reporting.verdicts import Claim, ClaimSection, Verdict, count_verdicts

__all__ = [
    "Claim",
    "ClaimSection",
    "Estimate",
    "GainRun",
    "Interval",
    "LevelSummary",
    "RunMetrics",
    "RunTable",
    "SampleSummary",
    "SceneResult",
    "Verdict",
    "bootstrap_ci",
    "bootstrap_mean_ci",
    "count_verdicts",
    "run_metrics",
    "run_scene",
    "summarize",
    "total_steps",
    "wilson_interval",
]
