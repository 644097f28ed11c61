"""The paper's experiments as data: scene files (TOML) and their typed description.

Built-in scenes live next to this module (``*.toml``); :func:`load_scene` accepts either
a built-in name or a path to a user's own file.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from .schema import (
    ControllerSpec,
    DisturbanceSpec,
    DynamicsSpec,
    ExperimentSpec,
    ObstacleSpec,
    PlantSpec,
    Scene,
    SceneError,
    StartSpec,
)

#: The paper's simulation scenes, in the order of the paper.
BUILTIN_SCENES = (
    "qualitative",
    "velocity_noise",
    "position_noise",
    "discrete_time_1",
    "discrete_time_2",
)


def builtin_scene_path(name: str) -> Path:
    """Path of a built-in scene file."""
    if name not in BUILTIN_SCENES:
        raise SceneError(
            f"scene: unknown built-in scene {name!r}; choose from {', '.join(BUILTIN_SCENES)}"
        )
    return Path(str(resources.files(__name__).joinpath(f"{name}.toml")))


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a built-in scene by name, or a scene file by path."""
    if not isinstance(name_or_path, str | os.PathLike):
        raise SceneError(
            f"scene: expected a built-in scene name or a file path, got "
            f"{type(name_or_path).__name__}"
        )
    text = str(name_or_path)
    if text in BUILTIN_SCENES:
        return Scene.load(builtin_scene_path(text))
    return Scene.load(Path(name_or_path))


__all__ = [
    "BUILTIN_SCENES",
    "ControllerSpec",
    "DisturbanceSpec",
    "DynamicsSpec",
    "ExperimentSpec",
    "ObstacleSpec",
    "PlantSpec",
    "Scene",
    "SceneError",
    "StartSpec",
    "builtin_scene_path",
    "load_scene",
]
