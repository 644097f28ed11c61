"""The paper's Franka Panda experiment (sec. V-D, tab:evaluation_on_robot_arm) in MuJoCo.

Needs ``pip install "passive-avoid[sim]"`` (MuJoCo and the Panda model of
``example-robot-data``; nothing is downloaded at run time) and, for ``--video``,
``[video]``. Importing this package does not import MuJoCo: the names below are loaded on
first use, and a missing simulator raises :class:`MissingSimulatorError` with the install
command. Modules:

* :mod:`.config`: the scene file ``panda_scene.toml`` (every parameter), validated;
* :mod:`.model`: the MuJoCo scene (Panda, floor, cube + margin);
* :mod:`.arm`: :class:`PandaArm`, the robot as the controller sees it;
* :mod:`.task_control`: :class:`TaskSpaceController`, the task-space torque law;
* :mod:`.ik`, :mod:`.orientation`: start configuration and orientation error;
* :mod:`.conditions`, :mod:`.push`, :mod:`.trial`, :mod:`.metrics`, :mod:`.experiment`:
  the experiment; :mod:`.report`, :mod:`.figures`, :mod:`.video`: its outputs;
* :mod:`.cli`: ``passive-avoid panda``.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._deps import MissingSimulatorError, panda_description_dir, simulation_available

_LAZY = {
    "PandaScene": "config",
    "SceneFileError": "config",
    "default_scene_path": "config",
    "load_scene": "config",
    "build_model": "model",
    "build_spec": "model",
    "PandaArm": "arm",
    "IKSolution": "ik",
    "solve_ik": "ik",
    "TaskCommand": "task_control",
    "TaskSpaceController": "task_control",
    "CONDITIONS": "conditions",
    "Condition": "conditions",
    "Push": "push",
    "TrialDraw": "push",
    "draw_trials": "push",
    "TrialResult": "trial",
    "make_controller": "trial",
    "run_trial": "trial",
    "start_configuration": "trial",
    "ConditionSummary": "metrics",
    "TrialMetrics": "metrics",
    "PandaResults": "experiment",
    "Timing": "experiment",
    "run_experiment": "experiment",
    "PAPER_TABLE": "report",
    "markdown_table": "report",
    "text_table": "report",
    "results_record": "report",
    "render_video": "video",
}

__all__ = ["MissingSimulatorError", "panda_description_dir", "simulation_available", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
