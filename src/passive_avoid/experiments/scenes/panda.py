"""Scene files of the Franka Panda experiments (MuJoCo; needs ``[sim]``).

Shared with the point-mass scenes (:mod:`.reader`): the header keys, ``[dynamics]``,
``[[obstacles]]`` and ``[controllers.NAME]``. Of its own: ``[robot]`` (the keywords of
:func:`passive_avoid.robots.panda.panda_spec`), ``[task_control]`` (the keywords of
:class:`~passive_avoid.robots.panda.TaskSpaceController`), ``[start]``, ``[push]``,
``[[conditions]]``, ``[metrics]``, ``[experiment]`` (``kind = "panda"``) and ``[video]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..._validation import as_count, as_flag, as_scalar, as_vector
from ...exceptions import InvalidParameterError
from .reader import Part, SceneBase, Table, convert, read_header


@dataclass(frozen=True)
class StartSpec:
    """TCP start position [m] and the std of its per-trial offset along each axis [m]."""

    position: Any
    jitter: float = 0.0

    def __post_init__(self) -> None:
        convert(self, as_vector, ("position",), dimension=3)
        convert(self, as_scalar, ("jitter",), nonnegative=True)


@dataclass(frozen=True)
class PushSpec:
    """A push on the hand toward the obstacle: force [N] for ``duration`` [s] centred at
    ``time`` [s]; per trial ``magnitude * (1 + U(-j, j))``, ``time + U(-j, j)`` and a tilt
    ``U(0, j)`` [deg] of its direction."""

    magnitude: float
    time: float
    duration: float
    magnitude_jitter: float = 0.0
    time_jitter: float = 0.0
    direction_jitter: float = 0.0

    def __post_init__(self) -> None:
        convert(self, as_scalar, ("magnitude", "time", "time_jitter"), nonnegative=True)
        convert(self, as_scalar, ("duration",), positive=True)
        for name, limit in (("magnitude_jitter", 1.0), ("direction_jitter", 90.0)):
            value = as_scalar(getattr(self, name), name, nonnegative=True)
            if value >= limit:
                raise InvalidParameterError(f"{name}: must be < {limit:g}, got {value}")


@dataclass(frozen=True)
class Condition:
    """One column of the results table: a controller (by name), pushed or not."""

    name: str
    controller: str
    pushed: bool

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not isinstance(self.controller, str):
            raise InvalidParameterError("name, controller: expected strings")
        convert(self, as_flag, ("pushed",))


@dataclass(frozen=True)
class MetricsSpec:
    """Maximum force over ``t >= force_window_start`` [s] (the start-up transient is not
    part of the experiment); "reached" within ``reach_tolerance`` [m] of the attractor."""

    force_window_start: float
    reach_tolerance: float

    def __post_init__(self) -> None:
        convert(self, as_scalar, ("force_window_start",), nonnegative=True)
        convert(self, as_scalar, ("reach_tolerance",), positive=True)


@dataclass(frozen=True)
class ExperimentSpec:
    """Trials per condition, the seed of their randomisation, the trial length [s]."""

    kind: str
    trials: int
    seed: int
    duration: float

    def __post_init__(self) -> None:
        convert(self, as_count, ("trials",), minimum=1)
        convert(self, as_count, ("seed",))
        convert(self, as_scalar, ("duration",), positive=True)


@dataclass(frozen=True)
class VideoSpec:
    """Panel size [px] and frame rate of the MP4."""

    width: int
    height: int
    fps: int

    def __post_init__(self) -> None:
        convert(self, as_count, ("width", "height"), minimum=16, maximum=4096)
        convert(self, as_count, ("fps",), minimum=1, maximum=120)


@dataclass(frozen=True)
class PandaScene(SceneBase):
    """A Franka Panda experiment read from a scene file (see the module docstring)."""

    robot: dict[str, Any]
    dynamics: Part
    task_control: dict[str, Any]
    start: StartSpec
    push: PushSpec
    conditions: tuple[Condition, ...]
    metrics: MetricsSpec
    experiment: ExperimentSpec
    video: VideoSpec

    @property
    def timestep(self) -> float:
        """Control and physics period [s]."""
        return float(self.robot.get("timestep", 0.002))

    def condition(self, name: str) -> Condition:
        for candidate in self.conditions:
            if candidate.name == name:
                return candidate
        names = [c.name for c in self.conditions]
        raise InvalidParameterError(f"condition: expected one of {names}, got {name!r}")


def read_panda_scene(data: dict[str, Any], source: str) -> PandaScene:
    """Validate the content of a Panda scene file."""
    from ...robots.panda.model import panda_spec
    from ...robots.panda.task_control import TaskSpaceController

    top = Table(data, "", source)
    header = read_header(top)
    robot, task = top.table("robot"), top.table("task_control")
    scene = PandaScene(
        **header, **SceneBase.parts(top, 3), robot=dict(robot.data),
        dynamics=Part(top.table("dynamics")), task_control=dict(task.data),
        start=top.table("start").build(StartSpec), push=top.table("push").build(PushSpec),
        conditions=tuple(t.build(Condition) for t in top.tables("conditions")),
        metrics=top.table("metrics").build(MetricsSpec),
        experiment=top.table("experiment").build(ExperimentSpec),
        video=top.table("video").build(VideoSpec), data=data, source=source,
    )  # fmt: skip
    top.done()
    if header["dimension"] != 3 or scene.experiment.kind != "panda":
        raise top.error("dimension", "must be 3 and [experiment] kind 'panda'")
    scene.validate()
    robot.build(panda_spec)
    obstacles = scene.build_obstacles()
    if not scene.controllers or not scene.conditions:
        raise top.error("conditions", "needs [controllers.NAME] and [[conditions]] tables")
    controller = scene.controllers[0].build(obstacles)
    task.build(TaskSpaceController, controller, scene.dynamics.build(obstacles), obstacles)
    names = [c.name for c in scene.controllers]
    for index, item in enumerate(scene.conditions):
        if item.controller not in names:
            raise top.error(f"conditions[{index}].controller", f"must be one of {names}")
    push, duration = scene.push, scene.experiment.duration
    if not 0 <= push.time - push.time_jitter - 0.5 * push.duration:
        raise top.error("push.time", "starts the push window before t = 0")
    if push.time + push.time_jitter + 0.5 * push.duration > duration:
        raise top.error("push.time", f"ends the push window after the trial ({duration} s)")
    if scene.metrics.force_window_start >= duration:
        raise top.error("metrics.force_window_start", "must be < experiment.duration")
    return scene
