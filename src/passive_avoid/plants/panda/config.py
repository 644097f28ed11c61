"""The scene file ``panda_scene.toml``: every parameter of the Panda experiment.

:func:`load_scene` parses the file with :mod:`tomllib` and validates it against the
schema below: an unknown section or key, a missing key, a wrong type, a wrong length or
a value out of range raises :class:`SceneFileError` naming the file and the key. The
result is a :class:`PandaScene` of NamedTuples; change a value with ``_replace``, e.g.
``scene._replace(push=scene.push._replace(magnitude=50.0))``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

from ...exceptions import InvalidParameterError

DEFAULT_SCENE_NAME = "panda_scene.toml"


class SceneFileError(InvalidParameterError):
    """The scene file is malformed; the message names the file and the key."""


class SimulationConfig(NamedTuple):
    timestep: float
    duration: float
    gravity: tuple[float, ...]


class RobotConfig(NamedTuple):
    torque_limits: tuple[float, ...]
    tcp_offset: float
    rest_posture: tuple[float, ...]
    rest_follows_tcp: bool


class TaskConfig(NamedTuple):
    start: tuple[float, ...]
    attractor: tuple[float, ...]
    orientation: tuple[float, ...]
    ds_gain: float
    ds_max_speed: float
    start_jitter: float


class ObstacleConfig(NamedTuple):
    center: tuple[float, ...]
    side: float
    margin: float
    distance_scaling: float


class ControllerConfig(NamedTuple):
    s_obstacle: float
    s_follow: float
    s_compliant: float
    gamma_critical: float
    speed_critical: float
    p_alpha: float
    d_alpha: float
    null_stiffness: float
    null_damping: float
    compensation: str


class PushConfig(NamedTuple):
    magnitude: float
    time: float
    duration: float
    magnitude_jitter: float
    time_jitter: float
    direction_jitter: float


class MetricsConfig(NamedTuple):
    force_window_start: float
    reach_tolerance: float


class ExperimentConfig(NamedTuple):
    trials: int
    seed: int


class VideoConfig(NamedTuple):
    width: int
    height: int
    fps: int


class PandaScene(NamedTuple):
    """All parameters of the experiment, section by section (see ``panda_scene.toml``)."""

    simulation: SimulationConfig
    robot: RobotConfig
    task: TaskConfig
    obstacle: ObstacleConfig
    controller: ControllerConfig
    push: PushConfig
    metrics: MetricsConfig
    experiment: ExperimentConfig
    video: VideoConfig
    source: str

    def as_dict(self) -> dict[str, Any]:
        """Plain nested dict (JSON-ready) of every parameter, plus ``source``."""
        out: dict[str, Any] = {
            name: {
                key: list(v) if isinstance(v, tuple) else v for key, v in section._asdict().items()
            }
            for name, section in self._asdict().items()
            if name != "source"
        }
        out["source"] = self.source
        return out


# -- schema ----------------------------------------------------------------------------
Check = Callable[[float], bool]

_POSITIVE: tuple[Check, str] = (lambda v: v > 0, "> 0")
_NONNEGATIVE: tuple[Check, str] = (lambda v: v >= 0, ">= 0")
_ANY: tuple[Check, str] = (lambda v: True, "finite")


class _Field(NamedTuple):
    kind: str  # "float", "int", "bool", "choice" or "vector"
    length: int = 0
    check: tuple[Check, str] = _ANY
    choices: tuple[str, ...] = ()


_SCHEMA: dict[str, tuple[type[NamedTuple], dict[str, _Field]]] = {
    "simulation": (
        SimulationConfig,
        {
            "timestep": _Field("float", check=(lambda v: 0 < v <= 0.01, "in (0, 0.01]")),
            "duration": _Field("float", check=_POSITIVE),
            "gravity": _Field("vector", 3),
        },
    ),
    "robot": (
        RobotConfig,
        {
            "torque_limits": _Field("vector", 7, _POSITIVE),
            "tcp_offset": _Field("float", check=_NONNEGATIVE),
            "rest_posture": _Field("vector", 7),
            "rest_follows_tcp": _Field("bool"),
        },
    ),
    "task": (
        TaskConfig,
        {
            "start": _Field("vector", 3),
            "attractor": _Field("vector", 3),
            "orientation": _Field("vector", 4),
            "ds_gain": _Field("float", check=_POSITIVE),
            "ds_max_speed": _Field("float", check=_POSITIVE),
            "start_jitter": _Field("float", check=_NONNEGATIVE),
        },
    ),
    "obstacle": (
        ObstacleConfig,
        {
            "center": _Field("vector", 3),
            "side": _Field("float", check=_POSITIVE),
            "margin": _Field("float", check=_NONNEGATIVE),
            "distance_scaling": _Field("float", check=_POSITIVE),
        },
    ),
    "controller": (
        ControllerConfig,
        {
            "s_obstacle": _Field("float", check=_POSITIVE),
            "s_follow": _Field("float", check=_POSITIVE),
            "s_compliant": _Field("float", check=_POSITIVE),
            "gamma_critical": _Field("float", check=(lambda v: v > 1, "> 1")),
            "speed_critical": _Field("float", check=_POSITIVE),
            "p_alpha": _Field("float", check=_NONNEGATIVE),
            "d_alpha": _Field("float", check=_NONNEGATIVE),
            "null_stiffness": _Field("float", check=_NONNEGATIVE),
            "null_damping": _Field("float", check=_NONNEGATIVE),
            "compensation": _Field("choice", choices=("bias", "gravity")),
        },
    ),
    "push": (
        PushConfig,
        {
            "magnitude": _Field("float", check=_NONNEGATIVE),
            "time": _Field("float", check=_NONNEGATIVE),
            "duration": _Field("float", check=_POSITIVE),
            "magnitude_jitter": _Field("float", check=(lambda v: 0 <= v < 1, "in [0, 1)")),
            "time_jitter": _Field("float", check=_NONNEGATIVE),
            "direction_jitter": _Field("float", check=(lambda v: 0 <= v < 90, "in [0, 90)")),
        },
    ),
    "metrics": (
        MetricsConfig,
        {
            "force_window_start": _Field("float", check=_NONNEGATIVE),
            "reach_tolerance": _Field("float", check=_POSITIVE),
        },
    ),
    "experiment": (
        ExperimentConfig,
        {
            "trials": _Field("int", check=(lambda v: v >= 1, ">= 1")),
            "seed": _Field("int", check=_NONNEGATIVE),
        },
    ),
    "video": (
        VideoConfig,
        {
            "width": _Field("int", check=(lambda v: 16 <= v <= 4096, "in [16, 4096]")),
            "height": _Field("int", check=(lambda v: 16 <= v <= 4096, "in [16, 4096]")),
            "fps": _Field("int", check=(lambda v: 1 <= v <= 120, "in [1, 120]")),
        },
    ),
}


def _number(value: Any, where: str, *, integer: bool) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SceneFileError(f"{where}: expected a number, got {value!r}")
    if integer:
        if not isinstance(value, int):
            raise SceneFileError(f"{where}: expected an integer, got {value!r}")
        return value
    if not math.isfinite(value):
        raise SceneFileError(f"{where}: must be finite, got {value!r}")
    return float(value)


def _parse_field(value: Any, field: _Field, where: str) -> Any:
    check, description = field.check
    if field.kind == "choice":
        if value not in field.choices:
            raise SceneFileError(f"{where}: expected one of {list(field.choices)}, got {value!r}")
        return value
    if field.kind == "bool":
        if not isinstance(value, bool):
            raise SceneFileError(f"{where}: expected true or false, got {value!r}")
        return value
    if field.kind == "vector":
        if not isinstance(value, list) or len(value) != field.length:
            raise SceneFileError(
                f"{where}: expected a list of {field.length} numbers, got {value!r}"
            )
        numbers = tuple(_number(v, f"{where}[{i}]", integer=False) for i, v in enumerate(value))
        for i, number in enumerate(numbers):
            if not check(number):
                raise SceneFileError(f"{where}[{i}]: must be {description}, got {number}")
        return numbers
    number = _number(value, where, integer=field.kind == "int")
    if not check(number):
        raise SceneFileError(f"{where}: must be {description}, got {number}")
    return number


def parse_scene(data: dict[str, Any], source: str = "<dict>") -> PandaScene:
    """Validate a parsed scene (the dict :func:`tomllib.load` returns)."""
    unknown = sorted(set(data) - set(_SCHEMA))
    if unknown:
        raise SceneFileError(
            f"{source}: unknown section [{unknown[0]}] (expected one of {sorted(_SCHEMA)})"
        )
    sections: dict[str, Any] = {}
    for name, (config_type, fields) in _SCHEMA.items():
        table = data.get(name)
        if not isinstance(table, dict):
            raise SceneFileError(f"{source}: missing section [{name}]")
        extra = sorted(set(table) - set(fields))
        if extra:
            raise SceneFileError(
                f"{source}: [{name}] {extra[0]}: unknown key (expected one of {sorted(fields)})"
            )
        values = {}
        for key, field in fields.items():
            where = f"{source}: [{name}] {key}"
            if key not in table:
                raise SceneFileError(f"{where}: missing key")
            values[key] = _parse_field(table[key], field, where)
        sections[name] = config_type(**values)
    scene = PandaScene(**sections, source=source)
    _check_consistency(scene)
    return scene


def _check_consistency(scene: PandaScene) -> None:
    where = scene.source
    quaternion_norm = math.sqrt(sum(v * v for v in scene.task.orientation))
    if abs(quaternion_norm - 1.0) > 1e-6:
        raise SceneFileError(
            f"{where}: [task] orientation: must be a unit quaternion (w, x, y, z), "
            f"got norm {quaternion_norm:.6g}"
        )
    controller = scene.controller
    if not controller.s_obstacle >= controller.s_follow >= controller.s_compliant:
        raise SceneFileError(
            f"{where}: [controller] s_obstacle, s_follow, s_compliant: expected "
            f"s_obstacle >= s_follow >= s_compliant, got {controller.s_obstacle}, "
            f"{controller.s_follow}, {controller.s_compliant}"
        )
    push = scene.push
    earliest = push.time - push.time_jitter - 0.5 * push.duration
    latest = push.time + push.time_jitter + 0.5 * push.duration
    if earliest < 0 or latest > scene.simulation.duration:
        raise SceneFileError(
            f"{where}: [push] time: the push window [{earliest:.3g}, {latest:.3g}] s must lie "
            f"within the trial [0, {scene.simulation.duration}] s"
        )
    if scene.metrics.force_window_start >= scene.simulation.duration:
        raise SceneFileError(
            f"{where}: [metrics] force_window_start: must be < [simulation] duration "
            f"{scene.simulation.duration}, got {scene.metrics.force_window_start}"
        )


def default_scene_path() -> Path:
    """Path of the scene file shipped with the package."""
    return Path(str(resources.files(__package__).joinpath(DEFAULT_SCENE_NAME)))


def load_scene(path: str | Path | None = None) -> PandaScene:
    """Load and validate a scene file (default: the shipped ``panda_scene.toml``)."""
    file = default_scene_path() if path is None else Path(path)
    try:
        with file.open("rb") as handle:
            data = tomllib.load(handle)
    except FileNotFoundError as error:
        raise SceneFileError(f"{file}: scene file not found") from error
    except tomllib.TOMLDecodeError as error:
        raise SceneFileError(f"{file}: not valid TOML: {error}") from error
    return parse_scene(data, str(file))
