"""Reading scene files: TOML tables mapped onto constructors.

A table's keys are the keyword arguments of the constructor it maps to, chosen by its
``type`` where there is a choice (``[[obstacles]] type = "cuboid"`` is
:class:`~passive_avoid.obstacles.Cuboid`). The constructors own every range check; this
module only maps tables to calls. A key the constructor does not take, a missing required
key, or a value the constructor rejects raises :class:`~passive_avoid.exceptions.SceneError`
naming the file and the key path. Orientations are written ``rotation_deg`` (2-D angle),
``quaternion`` (3-D, ``w x y z``) or ``rotation`` (a matrix); ``angle_deg`` for
``rotated_linear``. An obstacle's ``motion`` sub-table (``type`` = ``linear``,
``waypoints``, ``sinusoid``) maps onto :mod:`passive_avoid.obstacles.motion` and gives the
shape its path (``center`` is the path's anchor).
"""

from __future__ import annotations

import copy
import inspect
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..._validation import as_count, as_flag, as_scalar, as_vector
from ...avoidance import ConstantVelocity, LinearAttractor, ModulationAvoider, RotatedLinear
from ...control import ObstacleAwareController, VelocityPreservingController
from ...exceptions import InvalidInputError, InvalidParameterError, SceneError
from ...obstacles import (
    Boundary,
    Capsule,
    Cuboid,
    Cylinder,
    Ellipsoid,
    HalfSpace,
    LinearMotion,
    ObstacleSet,
    PointCloud,
    SinusoidalMotion,
    StarShape,
    WaypointMotion,
)

_REQUIRED = object()
#: The argument a constructor's message starts with: ``name``, ``name[2]``, ``name.sub``.
_ARGUMENT = re.compile(r"([A-Za-z_]\w*(?:\[\d+\]|\.\w+)*)(?: \([^)]*\))?: ")
SHAPES = {
    "cuboid": Cuboid,
    "ellipsoid": Ellipsoid,
    "star": StarShape,
    "capsule": Capsule,
    "cylinder": Cylinder,
    "half_space": HalfSpace,
    "point_cloud": PointCloud,
}
#: Obstacle table types that are not one shape's constructor: a boundary around a nested
#: ``shape`` table, and the geoms of an MJCF file (``file``, ``geoms`` or ``bodies``).
COMPOSITES = ("boundary", "mjcf")
#: Paths of an obstacle's ``[obstacles.motion]`` table, by ``type``.
MOTIONS = {"linear": LinearMotion, "waypoints": WaypointMotion, "sinusoid": SinusoidalMotion}
#: The key naming a shape's position, for dimension errors.
_POSITION_KEY = {"capsule": "start", "half_space": "point", "point_cloud": "points"}
FIELDS = {"linear": LinearAttractor, "constant": ConstantVelocity, "rotated_linear": RotatedLinear}
CONTROLLERS = {
    "velocity_preserving": VelocityPreservingController,
    "obstacle_aware": ObstacleAwareController,
}


class Table:
    """One TOML table of a scene file at its key path; every key must be read."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, dict):
            raise SceneError(f"{source}: '{path}' must be a table, got {data!r}")
        self.data, self.path, self.source = dict(data), path, source

    def copy(self) -> Table:
        return Table(self.data, self.path, self.source)

    def key(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> SceneError:
        return SceneError(f"{self.source}: '{self.key(key)}' {message}")

    def pop(self, key: str, default: Any = _REQUIRED) -> Any:
        if key not in self.data and default is _REQUIRED:
            raise self.error(key, "is required")
        return self.data.pop(key, default)

    def text(self, key: str, default: Any = _REQUIRED, choices: Any = None) -> Any:
        value = self.pop(key, default)
        if value is not default and not isinstance(value, str):
            raise self.error(key, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"must be one of {', '.join(choices)}; got {value!r}")
        return value

    def table(self, key: str) -> Table:
        return Table(self.pop(key), self.key(key), self.source)

    def tables(self, key: str) -> list[Table]:
        """An array of tables ``[[key]]`` (empty if absent)."""
        value = self.pop(key, [])
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of tables [[{self.key(key)}]]")
        return [Table(item, f"{self.key(key)}[{i}]", self.source) for i, item in enumerate(value)]

    def named_tables(self, key: str) -> dict[str, Table]:
        """Tables ``[key.NAME]`` by name (empty if absent)."""
        value = self.pop(key, {})
        if not isinstance(value, dict):
            raise self.error(key, f"must be a table of [{self.key(key)}.NAME] tables")
        return {k: Table(v, f"{self.key(key)}.{k}", self.source) for k, v in value.items()}

    def done(self) -> None:
        """Raise for the keys nobody read."""
        if self.data:
            keys = ", ".join(f"'{self.key(k)}'" for k in sorted(self.data))
            raise SceneError(f"{self.source}: unknown key{'s' * (len(self.data) > 1)} {keys}")

    def wrap(self, call: Callable[[], Any]) -> Any:
        """``call()``; a value it rejects is re-raised naming the file and the key path
        (the constructors' messages start with the argument's name)."""
        try:
            return call()
        except SceneError:
            raise
        except InvalidInputError as error:
            message = str(error)
            named = _ARGUMENT.match(message)
            if named is None:
                raise SceneError(f"{self.source}: [{self.path}] {message}") from error
            key = self.key(named.group(1))
            raise SceneError(f"{self.source}: '{key}' {message[named.end() :]}") from error

    def build(self, constructor: Callable[..., Any], *args: Any, **fixed: Any) -> Any:
        """``constructor(*args, **fixed, **every remaining key)``."""
        parameters = _parameters(constructor)[len(args) :]
        accepted = [
            p.name for p in parameters if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
        ]
        accepted = [name for name in accepted if name not in fixed]
        for key in self.data:
            if key not in accepted:
                raise self.error(key, f"is not a parameter; expected one of {accepted}")
        for p in parameters:
            if p.default is p.empty and p.name in accepted and p.name not in self.data:
                raise self.error(p.name, "is required")
        kwargs, self.data = self.data, {}
        return self.wrap(lambda: constructor(*args, **fixed, **kwargs))


def read_text(path: Path, kind: str, error: type[SceneError] = SceneError) -> str:
    """The UTF-8 text of a ``kind`` file (``"scene"``, ``"sweep"``); unreadable or undecodable
    files raise ``error`` naming the path."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError as failure:
        raise error(f"{path}: cannot read the {kind} file ({failure.strerror})") from failure
    except UnicodeDecodeError as failure:
        raise error(f"{path}: not a UTF-8 text file ({failure.reason})") from failure


def _parameters(constructor: Callable[..., Any]) -> list[inspect.Parameter]:
    """The parameters of ``constructor``, with those a ``**kwargs`` passes to the base
    classes' ``__init__`` (e.g. a shape's ``margin``, which :class:`Obstacle` takes)."""
    parameters = list(inspect.signature(constructor).parameters.values())
    if not any(p.kind is p.VAR_KEYWORD for p in parameters) or not isinstance(constructor, type):
        return parameters
    names = {p.name for p in parameters}
    for base in constructor.__mro__[1:]:
        if "__init__" in vars(base):
            extra = list(inspect.signature(base.__init__).parameters.values())[1:]
            parameters += [p for p in extra if p.name not in names and p.kind is p.KEYWORD_ONLY]
            names |= {p.name for p in extra}
    return parameters


def convert(spec: Any, converter: Callable[..., Any], names: tuple[str, ...], **options) -> None:
    """Replace fields of a frozen dataclass by ``converter(value, name, **options)``."""
    for name in names:
        object.__setattr__(spec, name, converter(getattr(spec, name), name, **options))


def vectors(value: Any, name: str, dimension: int, rows: int | None = None) -> tuple:
    """A non-empty list of ``dimension``-vectors (``rows`` of them, if given)."""
    if not isinstance(value, list | tuple) or not value or rows not in (None, len(value)):
        raise InvalidParameterError(f"{name}: expected {rows or 'a list of'} {dimension}-vectors")
    return tuple(
        tuple(as_vector(v, f"{name}[{i}]", dimension).tolist()) for i, v in enumerate(value)
    )


def read_header(top: Table) -> dict[str, Any]:
    """The top-level keys every scene file has."""
    name = top.text("name")
    if not name.replace("_", "").replace("-", "").isalnum():
        raise top.error("name", f"must be letters, digits, '_' or '-', got {name!r}")
    reference = top.pop("reference", {})
    if not isinstance(reference, dict):
        raise top.error("reference", "must be a table")
    return dict(
        name=name,
        title=top.text("title", name),
        dimension=top.wrap(lambda: as_count(top.pop("dimension"), "dimension", minimum=2)),
        figure=top.text("figure", None),
        description=top.text("description", ""),
        reference=reference,
    )


def _orientation(table: Table) -> Any:
    given = [k for k in ("rotation_deg", "quaternion", "rotation") if k in table.data]
    if len(given) > 1:
        raise table.error(given[1], f"conflicts with '{given[0]}': give one orientation")
    if "rotation_deg" in table.data:
        return np.deg2rad(table.wrap(lambda: as_scalar(table.pop("rotation_deg"), "rotation_deg")))
    return table.pop(given[0], None) if given else None


def _check_dimension(table: Table, built: Any, dimension: int, key: str) -> Any:
    if built.dimension not in (None, dimension):
        raise table.error(key, f"is {built.dimension}-D; the scene is {dimension}-D")
    return built


def _build_shape(table: Table, dimension: int) -> Any:
    kind = table.text("type", choices=(*SHAPES, *COMPOSITES))
    if kind == "mjcf":
        raise table.error("type", "'mjcf' tables belong in [[obstacles]] directly")
    if kind == "boundary":
        if "motion" in table.data:
            raise table.error("motion", "belongs in the boundary's [shape] table")
        inner = _build_shape(table.table("shape"), dimension)
        return table.build(Boundary, inner)
    if kind == "point_cloud" and "file" in table.data:
        if "points" in table.data:
            raise table.error("file", "conflicts with 'points': give one")
        path = _relative_path(table, table.text("file"))
        table.data["points"] = table.wrap(lambda: _load_points(path))
    rotation = _orientation(table)
    fixed = {} if "motion" not in table.data else {"motion": _build_motion(table, dimension)}
    obstacle = table.build(SHAPES[kind], rotation=rotation, **fixed)
    return _check_dimension(table, obstacle, dimension, _POSITION_KEY.get(kind, "center"))


def _build_motion(table: Table, dimension: int) -> Any:
    """An obstacle's ``motion`` sub-table as a :class:`~passive_avoid.obstacles.Motion`."""
    motion = table.table("motion")
    kind = motion.text("type", choices=tuple(MOTIONS))
    built = motion.build(MOTIONS[kind])
    key = {"linear": "velocity", "waypoints": "points", "sinusoid": "amplitude"}[kind]
    return _check_dimension(motion, built, dimension, key)


def _relative_path(table: Table, name: str) -> Path:
    """``name`` relative to the scene file's folder (the working directory for a scene
    that is not a file)."""
    path = Path(name)
    source = Path(table.source)
    if not path.is_absolute() and source.suffix == ".toml":
        path = source.parent / path
    return path


def _load_points(path: Path) -> np.ndarray:
    try:
        if path.suffix == ".npy":
            return np.load(path, allow_pickle=False)
        return np.loadtxt(path, delimiter="," if path.suffix == ".csv" else None, ndmin=2)
    except (OSError, ValueError) as error:
        raise InvalidParameterError(f"file: cannot read the points of {path} ({error})") from error


def mjcf_obstacles(table: Table, dimension: int) -> ObstacleSet:
    """``[[obstacles]] type = "mjcf"``: the geoms ``geoms`` (names) or of ``bodies`` of the
    MJCF ``file`` at the poses the file gives them (needs the ``[sim]`` extra)."""
    table = table.copy()
    table.text("type")
    if dimension != 3:
        raise table.error("type", f"'mjcf' obstacles are 3-D; the scene is {dimension}-D")
    path = _relative_path(table, table.text("file"))
    try:
        import mujoco
    except ImportError as error:
        raise table.error(
            "type", "'mjcf' needs MuJoCo: pip install 'passive-avoid[sim]'"
        ) from error
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except (ValueError, OSError) as error:
        raise table.error("file", f"cannot load the MJCF file {path}: {error}") from error
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return table.build(ObstacleSet.from_mujoco, model, data)


def build_obstacles(tables: list[Table], dimension: int) -> ObstacleSet:
    """``[[obstacles]]`` (``type`` = a shape of :data:`SHAPES`, ``boundary`` or ``mjcf``)
    as a fresh :class:`ObstacleSet`."""
    built = []
    for table in (t.copy() for t in tables):
        if table.data.get("type") == "mjcf":
            built.extend(mjcf_obstacles(table, dimension))
        else:
            built.append(_build_shape(table, dimension))
    return ObstacleSet(built, dimension=dimension)


def build_dynamics(table: Table, obstacles: ObstacleSet) -> Any:
    """``[dynamics]``: a base field (``type`` = linear, constant, rotated_linear), modulated
    around the obstacles unless ``modulate = false``."""
    table = table.copy()
    kind = table.text("type", choices=tuple(FIELDS))
    modulate = table.wrap(lambda: as_flag(table.pop("modulate", True), "modulate"))
    tail_effect = table.wrap(lambda: as_flag(table.pop("tail_effect", False), "tail_effect"))
    fixed = {}
    if kind == "rotated_linear":
        fixed["angle"] = np.deg2rad(
            table.wrap(lambda: as_scalar(table.pop("angle_deg"), "angle_deg"))
        )
    key = "attractor" if "attractor" in table.data else "velocity"
    base = _check_dimension(table, table.build(FIELDS[kind], **fixed), obstacles.dimension, key)
    if modulate and len(obstacles):
        return ModulationAvoider(base, obstacles, tail_effect=tail_effect)
    return base


def build_controller(table: Table, obstacles: ObstacleSet) -> Any:
    """``[controllers.NAME]``: ``type`` = velocity_preserving, obstacle_aware."""
    table = table.copy()
    kind = table.text("type", choices=tuple(CONTROLLERS))
    args = (obstacles,) if kind == "obstacle_aware" else ()
    return table.build(CONTROLLERS[kind], *args)


@dataclass(frozen=True)
class Part:
    """A table that is built anew, around each fresh obstacle set, on every call."""

    table: Table

    name = property(lambda self: self.table.path.rsplit(".", 1)[-1])
    type = property(lambda self: self.table.data.get("type"))
    label = property(lambda self: str(self.type).replace("_", "-"))

    @property
    def attractor(self) -> tuple[float, ...] | None:
        value = self.table.data.get("attractor")
        return None if value is None else tuple(float(v) for v in value)

    def build(self, obstacles: ObstacleSet) -> Any:
        builder = build_dynamics if self.table.path == "dynamics" else build_controller
        return builder(self.table, obstacles)


@dataclass(frozen=True)
class SceneBase:
    """What every scene has: its header, obstacles, controllers and the file's content."""

    name: str
    title: str
    dimension: int
    figure: str | None
    description: str
    reference: dict[str, Any]
    obstacles: tuple[Table, ...]
    controllers: tuple[Part, ...]
    data: dict[str, Any]
    source: str

    @staticmethod
    def parts(top: Table, dimension: int) -> dict[str, Any]:
        return dict(
            obstacles=tuple(top.tables("obstacles")),
            controllers=tuple(Part(t) for t in top.named_tables("controllers").values()),
        )

    def build_obstacles(self, *, without_margin: bool = False) -> ObstacleSet:
        """A fresh :class:`ObstacleSet`; ``without_margin``: the obstacles' cores."""
        tables = list(self.obstacles)
        if without_margin:
            tables = [Table({**t.data, "margin": 0.0}, t.path, t.source) for t in tables]
        return build_obstacles(tables, self.dimension)

    def controller(self, name: str) -> Part:
        for part in self.controllers:
            if part.name == name:
                return part
        raise SceneError(f"{self.source}: no controller named {name!r}")

    def validate(self) -> None:
        """Build every part once, so that a bad value fails when the file is read."""
        obstacles = self.build_obstacles()
        for part in (getattr(self, "dynamics", None), *self.controllers):
            if part is not None:
                part.build(obstacles)

    def to_dict(self) -> dict[str, Any]:
        """The scene file's content (a deep copy)."""
        return copy.deepcopy(self.data)

    def to_toml(self) -> str:
        """The scene file's content as TOML."""
        return tomli_w.dumps(self.data)
