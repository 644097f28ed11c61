"""What the robot experiment produced: every trial, the summaries and the timing."""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

from ..scenes import PandaScene
from .metrics import ConditionSummary
from .trial import TrialResult


class Timing(NamedTuple):
    """Cost of the simulation with the controller in the loop (all trials).

    Attributes:
        steps: 2 ms steps simulated.
        simulated_time: [s].
        wall_time: Wall-clock time of the control loops [s] (IK and set-up excluded).
        controller_time: Part of ``wall_time`` spent in the torque law [s].
    """

    steps: int
    simulated_time: float
    wall_time: float
    controller_time: float

    @property
    def real_time_factor(self) -> float:
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf

    @property
    def step_cost(self) -> float:
        """Wall time per step, everything included [s]."""
        return self.wall_time / self.steps

    @property
    def controller_cost(self) -> float:
        """Torque-law time per step (obstacle geometry, DS, damping, J^T map) [s]."""
        return self.controller_time / self.steps


class PandaResults(NamedTuple):
    """Everything :func:`run_experiment` produced.

    Attributes:
        summaries: One :class:`ConditionSummary` per condition, in the paper's order.
        trials: Every :class:`TrialResult` (with its time series).
        scene: The parameters used.
        seed: Seed of the randomisation.
        version: ``passive_avoid.__version__``.
        timing: Cost of the closed loop.
        files: Written outputs by kind (empty without ``out_dir``).
    """

    summaries: tuple[ConditionSummary, ...]
    trials: tuple[TrialResult, ...]
    scene: PandaScene
    seed: int
    version: str
    timing: Timing
    files: dict[str, Path]

    def condition_trials(self, name: str) -> list[TrialResult]:
        """The trials of one condition, in trial order."""
        return [t for t in self.trials if t.condition == name]
