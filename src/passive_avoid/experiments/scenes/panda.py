"""Scene files of the Franka Panda experiments (MuJoCo; needs ``[sim]``).

Shared with the point-mass scenes (:mod:`.reader`): the header keys, ``[dynamics]``,
``[[obstacles]]`` and ``[controllers.NAME]``. Of its own: ``[robot]`` (the keywords of
:func:`passive_avoid.robots.panda.panda_spec`), ``[task_control]`` (the keywords of
:class:`~passive_avoid.robots.panda.TaskSpaceController`), ``[start]``, ``[push]``,
``[[conditions]]``, ``[metrics]``, ``[experiment]`` (``kind = "panda"``), ``[video]`` and,
optionally, ``[whole_arm]`` (the body spheres of the whole-arm conditions).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..._validation import as_count, as_flag, as_scalar, as_vector
from ...exceptions import InvalidParameterError
from .reader import Part, SceneBase, Table, build_obstacles, convert, read_header


@dataclass(frozen=True)
class StartSpec:
    """TCP start position [m] and the std of its per-trial offset along each axis [m]."""

    position: Any
    jitter: float = 0.0

    def __post_init__(self) -> None:
        convert(self, as_vector, ("position",), dimension=3)
        convert(self, as_scalar, ("jitter",), nonnegative=True)


#: Where a push points: from the TCP toward the target obstacle's centre (the paper's
#: push), or from the pushed body's centre of mass toward the closest point of the target
#: obstacle's surface.
PUSH_TOWARD = ("center", "surface")


@dataclass(frozen=True)
class PushSpec:
    """A push on ``body`` (default the hand) toward obstacle ``target``: force [N] for
    ``duration`` [s] centred at ``time`` [s]; per trial ``magnitude * (1 + U(-j, j))``,
    ``time + U(-j, j)`` and a tilt ``U(0, j)`` [deg] of its direction; ``toward`` one of
    :data:`PUSH_TOWARD`."""

    magnitude: float
    time: float
    duration: float
    magnitude_jitter: float = 0.0
    time_jitter: float = 0.0
    direction_jitter: float = 0.0
    body: str = "panda_hand"
    toward: str = "center"
    target: int = 0

    def __post_init__(self) -> None:
        convert(self, as_scalar, ("magnitude", "time", "time_jitter"), nonnegative=True)
        convert(self, as_scalar, ("duration",), positive=True)
        convert(self, as_count, ("target",))
        if not isinstance(self.body, str) or not self.body:
            raise InvalidParameterError(f"body: expected a body name, got {self.body!r}")
        if self.toward not in PUSH_TOWARD:
            raise InvalidParameterError(
                f"toward: expected one of {', '.join(PUSH_TOWARD)}, got {self.toward!r}"
            )
        for name, limit in (("magnitude_jitter", 1.0), ("direction_jitter", 90.0)):
            value = as_scalar(getattr(self, name), name, nonnegative=True)
            if value >= limit:
                raise InvalidParameterError(f"{name}: must be < {limit:g}, got {value}")


@dataclass(frozen=True)
class Condition:
    """One column of the results table: a controller (by name) at the TCP, pushed or not,
    with the body spheres' obstacle damping of ``[whole_arm]`` (``whole_arm``) or not."""

    name: str
    controller: str
    pushed: bool
    whole_arm: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not isinstance(self.controller, str):
            raise InvalidParameterError("name, controller: expected strings")
        convert(self, as_flag, ("pushed", "whole_arm"))


@dataclass(frozen=True)
class WholeArmSpec:
    """The body spheres of the whole-arm conditions: their damping law (``controller``,
    a ``[controllers.NAME]`` of type ``obstacle_aware``, with its own ``Gamma_crit``), the
    obstacles as they see them (the scene's obstacles with the body ``margin`` [m] and
    ``distance_scaling`` R0 [m]), and the keywords of
    :class:`~passive_avoid.robots.panda.WholeArmController`."""

    controller: str
    margin: float
    distance_scaling: float
    damped_least_squares: float = 0.05
    average_links: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.controller, str):
            raise InvalidParameterError("controller: expected a [controllers.NAME] name")
        convert(self, as_scalar, ("margin",), nonnegative=True)
        convert(self, as_scalar, ("distance_scaling", "damped_least_squares"), positive=True)
        convert(self, as_flag, ("average_links",))


#: The closest distance of the table: the TCP's to the obstacles (the paper's metric), or
#: that of any robot collision geom (``mj_geomDistance``, no margin).
DISTANCE_METRICS = ("tcp", "geoms")


@dataclass(frozen=True)
class MetricsSpec:
    """Maximum force over ``t >= force_window_start`` [s] (the start-up transient is not
    part of the experiment); "reached" within ``reach_tolerance`` [m] of the attractor;
    ``distance`` one of :data:`DISTANCE_METRICS` (both are always recorded), measured to
    the obstacles of index ``obstacles`` (default: all; contacts count with all)."""

    force_window_start: float
    reach_tolerance: float
    distance: str = "tcp"
    obstacles: Any = None

    def __post_init__(self) -> None:
        convert(self, as_scalar, ("force_window_start",), nonnegative=True)
        convert(self, as_scalar, ("reach_tolerance",), positive=True)
        if self.obstacles is not None:
            if not isinstance(self.obstacles, list | tuple) or not self.obstacles:
                raise InvalidParameterError(
                    f"obstacles: expected a list of obstacle indices, got {self.obstacles!r}"
                )
            indices = tuple(as_count(i, "obstacles") for i in self.obstacles)
            object.__setattr__(self, "obstacles", indices)
        if self.distance not in DISTANCE_METRICS:
            raise InvalidParameterError(
                f"distance: expected one of {', '.join(DISTANCE_METRICS)}, got {self.distance!r}"
            )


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
    """Panel size [px], frame rate and camera (``lookat`` [m], ``distance`` [m],
    ``azimuth`` and ``elevation`` [deg], MuJoCo's free camera) of the MP4."""

    width: int
    height: int
    fps: int
    lookat: Any = (0.2, -0.08, 0.34)
    distance: float = 1.6
    azimuth: float = 215.0
    elevation: float = -30.0

    def __post_init__(self) -> None:
        convert(self, as_count, ("width", "height"), minimum=16, maximum=4096)
        convert(self, as_count, ("fps",), minimum=1, maximum=120)
        convert(self, as_vector, ("lookat",), dimension=3)
        convert(self, as_scalar, ("distance",), positive=True)
        convert(self, as_scalar, ("azimuth", "elevation"))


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
    whole_arm: WholeArmSpec | None = None

    def body_obstacles(self) -> Any:
        """The obstacles as the body spheres see them: the scene's, with ``[whole_arm]``'s
        margin and ``distance_scaling`` (a fresh set)."""
        if self.whole_arm is None:
            raise InvalidParameterError(f"{self.source}: the scene has no [whole_arm] table")
        spec = self.whole_arm
        tables = [
            Table(
                {**t.data, "margin": spec.margin, "distance_scaling": spec.distance_scaling},
                t.path,
                t.source,
            )
            for t in self.obstacles
        ]
        return build_obstacles(tables, self.dimension)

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
    whole_arm = top.table("whole_arm") if "whole_arm" in top.data else None
    scene = PandaScene(
        **header, **SceneBase.parts(top, 3), robot=dict(robot.data),
        dynamics=Part(top.table("dynamics")), task_control=dict(task.data),
        start=top.table("start").build(StartSpec), push=top.table("push").build(PushSpec),
        conditions=tuple(t.build(Condition) for t in top.tables("conditions")),
        metrics=top.table("metrics").build(MetricsSpec),
        experiment=top.table("experiment").build(ExperimentSpec),
        video=top.table("video").build(VideoSpec), data=data, source=source,
        whole_arm=None if whole_arm is None else whole_arm.build(WholeArmSpec),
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
        if item.whole_arm and scene.whole_arm is None:
            raise top.error(f"conditions[{index}].whole_arm", "needs a [whole_arm] table")
    if scene.whole_arm is not None:
        if scene.whole_arm.controller not in names:
            raise top.error("whole_arm.controller", f"must be one of {names}")
        from ...control import ObstacleAwareController

        body = scene.controller(scene.whole_arm.controller).build(scene.body_obstacles())
        if not isinstance(body, ObstacleAwareController):
            raise top.error("whole_arm.controller", "must name an obstacle_aware controller")
    for index in scene.metrics.obstacles or ():
        if index >= len(obstacles):
            raise top.error("metrics.obstacles", f"indices must be < {len(obstacles)}")
    if scene.push.target >= len(obstacles):
        raise top.error("push.target", f"must be < the number of obstacles ({len(obstacles)})")
    push, duration = scene.push, scene.experiment.duration
    if not 0 <= push.time - push.time_jitter - 0.5 * push.duration:
        raise top.error("push.time", "starts the push window before t = 0")
    if push.time + push.time_jitter + 0.5 * push.duration > duration:
        raise top.error("push.time", f"ends the push window after the trial ({duration} s)")
    if scene.metrics.force_window_start >= duration:
        raise top.error("metrics.force_window_start", "must be < experiment.duration")
    return scene
