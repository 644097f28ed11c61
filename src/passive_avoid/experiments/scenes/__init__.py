"""The experiments as data: scene files (TOML) and their reader.

Built-in scenes live next to this module (``*.toml``): the paper's five point-mass
simulations and its Franka Panda experiment, and the scenes of the studies beyond the
paper (:data:`BEYOND_SCENES`). :func:`load_scene` takes a built-in name or
a path to a user's own file; ``[experiment] kind`` selects the reader (``panda`` or one of
the point-mass kinds).
"""

from __future__ import annotations

import os
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from ...exceptions import SceneError
from .panda import PandaScene, read_panda_scene
from .reader import Part, read_text
from .scene import DisturbanceSpec, ExperimentSpec, PlantSpec, Scene, StartSpec, read_scene

#: The paper's point-mass simulation scenes, in the order of the paper.
BUILTIN_SCENES = (
    "qualitative",
    "velocity_noise",
    "position_noise",
    "discrete_time_1",
    "discrete_time_2",
)
#: The paper's robot experiment.
PANDA_SCENE = "panda"
#: Whole-arm avoidance on the Panda: a link, not the TCP, is at risk (beyond the paper).
PANDA_WHOLE_ARM_SCENE = "panda_whole_arm"
#: A person's forearm reaches into the Panda's path (beyond the paper).
PANDA_MOVING_SCENE = "panda_moving"
#: The Panda experiments of ``passive-avoid panda --experiment NAME``: their scenes.
PANDA_EXPERIMENTS = {
    "paper": PANDA_SCENE,
    "whole-arm": PANDA_WHOLE_ARM_SCENE,
    "moving": PANDA_MOVING_SCENE,
}
#: Point-mass scenes of the studies beyond the paper (``docs/moving_obstacles.md``).
BEYOND_SCENES = ("moving_obstacles",)


def builtin_scene_path(name: str) -> Path:
    """Path of a built-in scene file."""
    names = (*BUILTIN_SCENES, PANDA_SCENE, PANDA_WHOLE_ARM_SCENE, PANDA_MOVING_SCENE,
             *BEYOND_SCENES)  # fmt: skip
    if name not in names:
        raise SceneError(f"scene: unknown built-in scene {name!r}; choose from {', '.join(names)}")
    return Path(str(resources.files(__name__).joinpath(f"{name}.toml")))


def scene_from_dict(data: dict[str, Any], source: str = "<memory>") -> Scene | PandaScene:
    """Validate a scene given as the dict :mod:`tomllib` returns."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: expected a table of scene keys, got {type(data).__name__}")
    data = _present(data)
    experiment = data.get("experiment")
    if isinstance(experiment, dict) and experiment.get("kind") == "panda":
        return read_panda_scene(data, source)
    return read_scene(data, source)


def _present(value: Any) -> Any:
    """``value`` without ``None`` entries (TOML has no null: ``None`` means absent)."""
    if isinstance(value, dict):
        return {k: _present(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_present(v) for v in value]
    return value


def scene_from_toml(text: str, source: str = "<memory>") -> Scene | PandaScene:
    """Validate a scene given as TOML text."""
    if not isinstance(text, str):
        raise SceneError(f"{source}: expected the TOML text as a str, got {type(text).__name__}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneError(f"{source}: not valid TOML: {error}") from error
    return scene_from_dict(data, source)


_STEP = re.compile(r"([^.\[\]]+)|\[(\d+|\*)\]")


def with_values(scene: Scene | PandaScene, changes: dict[str, Any]) -> Scene | PandaScene:
    """A copy of ``scene`` with values set at dotted key paths, validated like a file.

    Paths name tables and keys as in the file: ``plant.dt``, ``push.magnitude``,
    ``controllers.obstacle_aware.gamma_critical``, ``obstacles[1].margin``; ``[*]`` sets
    the key in every table of an array (``obstacles[*].distance``) and ``*`` in every table
    of a table (``controllers.*.s_follow``: every controller). The tables on the path
    must exist; the last key may be new (the reader then checks that the constructor takes
    it). Raises :class:`SceneError` naming the path.
    """
    data = scene.to_dict()
    for path, value in changes.items():
        steps = [m.group(1) or m.group(2) for m in _STEP.finditer(str(path))]
        if not steps:
            raise SceneError(f"{scene.source}: '{path}' is not a key path (e.g. plant.dt)")
        targets = [data]
        for step in steps[:-1]:
            targets = [
                t for target in targets for t in _children(target, step, path, scene.source)
            ]
        for target in targets:
            if not isinstance(target, dict):
                raise SceneError(f"{scene.source}: '{path}' does not name a key of a table")
            target[steps[-1]] = value
    given = ", ".join(f"{key}={value!r}" for key, value in changes.items())
    return scene_from_dict(data, f"{scene.source} with {given}")


def _children(node: Any, step: str, path: str, source: str) -> list[Any]:
    if isinstance(node, list) and step == "*":
        return list(node)
    if isinstance(node, dict) and step == "*" and node:
        return list(node.values())
    if isinstance(node, list) and step.isdigit() and int(step) < len(node):
        return [node[int(step)]]
    if isinstance(node, dict) and step in node:
        return [node[step]]
    raise SceneError(f"{source}: '{path}': the scene has no '{step}' there")


def load_scene(name_or_path: str | os.PathLike[str]) -> Scene | PandaScene:
    """Load a built-in scene by name, or a scene file by path."""
    if not isinstance(name_or_path, str | os.PathLike):
        raise SceneError(
            f"scene: expected a built-in scene name or a file path, got "
            f"{type(name_or_path).__name__}"
        )
    text = str(name_or_path)
    builtin = (*BUILTIN_SCENES, PANDA_SCENE, PANDA_WHOLE_ARM_SCENE, PANDA_MOVING_SCENE,
               *BEYOND_SCENES)  # fmt: skip
    path = builtin_scene_path(text) if text in builtin else Path(text)
    return scene_from_toml(read_text(path, "scene"), str(path))


__all__ = [
    "BEYOND_SCENES",
    "BUILTIN_SCENES",
    "PANDA_EXPERIMENTS",
    "PANDA_MOVING_SCENE",
    "PANDA_SCENE",
    "PANDA_WHOLE_ARM_SCENE",
    "DisturbanceSpec",
    "ExperimentSpec",
    "PandaScene",
    "Part",
    "PlantSpec",
    "Scene",
    "SceneError",
    "StartSpec",
    "builtin_scene_path",
    "load_scene",
    "scene_from_dict",
    "scene_from_toml",
    "with_values",
]
