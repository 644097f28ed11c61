"""A torque-controlled Franka Panda in MuJoCo, driven by the library's controllers.

Needs ``pip install "passive-avoid[sim]"`` (MuJoCo and the Panda model of
``example-robot-data``; nothing is downloaded at run time). Importing this package does
not import MuJoCo: the names below are loaded on first use, and a missing simulator raises
:class:`MissingSimulatorError` with the install command. Modules:

* :mod:`.model`: the MuJoCo model (:func:`panda_spec`, :func:`add_obstacle`);
* :mod:`.arm`: :class:`PandaArm`, the robot as a controller sees it;
* :mod:`.task_control`: :class:`TaskSpaceController`, the paper's task-space torque law;
* :mod:`.spheres`: the sphere model of the links (:func:`link_spheres`, a shipped file);
* :mod:`.whole_arm`: :class:`WholeArmController`, the TCP law plus obstacle damping at
  spheres along the arm (whole-arm avoidance, beyond the paper);
* :mod:`.ik`, :mod:`.orientation`, :mod:`.posture`: start configuration, orientation
  error, rest postures.

The paper's robot experiment built on these lives in ``passive_avoid.experiments.panda``.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._deps import MissingSimulatorError, panda_description_dir, simulation_available

_LAZY = {
    "ARM_JOINTS": "model",
    "TCP_OFFSET": "model",
    "TORQUE_LIMITS": "model",
    "add_obstacle": "model",
    "panda_spec": "model",
    "PandaArm": "arm",
    "IKSolution": "ik",
    "solve_ik": "ik",
    "orientation_error": "orientation",
    "quaternion_to_matrix": "orientation",
    "READY_POSTURE": "posture",
    "posture_toward": "posture",
    "TaskCommand": "task_control",
    "TaskSpaceController": "task_control",
    "LinkSpheres": "spheres",
    "link_spheres": "spheres",
    "BodyPoints": "whole_arm",
    "WholeArmCommand": "whole_arm",
    "WholeArmController": "whole_arm",
}

__all__ = ["MissingSimulatorError", "panda_description_dir", "simulation_available", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
