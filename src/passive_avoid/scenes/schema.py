"""Typed scene descriptions, parsed from TOML with strict validation.

A scene file describes one of the paper's experiments (or a user's own): the plant, the
desired velocity, the obstacles, the controllers to compare, the starts and the
experiment to run. Unknown keys and bad values raise :class:`SceneError` naming the key
and the file. See the built-in files in this folder for complete examples.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import avoidance, control, obstacles, plants
from .._core import MAX_MAGNITUDE
from ..exceptions import InvalidInputError
from ._toml import dumps


class SceneError(InvalidInputError):
    """A scene file is malformed: unknown key, missing key or bad value."""


# --------------------------------------------------------------------------------------
# small typed readers


class _Table:
    """A TOML table being read: every key must be consumed, or it is reported unknown."""

    def __init__(self, data: Any, where: str, source: str):
        if not isinstance(data, dict):
            raise SceneError(f"{source}: [{where}] must be a table")
        self.data = dict(data)
        self.where = where
        self.source = source
        self.used: set[str] = set()

    def _key(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def error(self, key: str, message: str) -> SceneError:
        return SceneError(f"{self.source}: '{self._key(key)}' {message}")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if self.data.get(key) is None:  # absent (a None from from_dict counts as absent)
            if default is ...:
                raise self.error(key, "is required")
            return default
        return self.data[key]

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        positive=False,
        nonnegative=False,
        above: float | None = None,
        integer=False,
    ) -> Any:
        value = self.raw(key, default)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"must be a number, got {value!r}")
        if not _finite(value):
            raise self.error(
                key, f"must be finite (|value| <= {MAX_MAGNITUDE:.0e}), got {value!r}"
            )
        if integer and not (isinstance(value, int) or float(value).is_integer()):
            raise self.error(key, f"must be an integer, got {value!r}")
        if positive and not value > 0:
            raise self.error(key, f"must be > 0, got {value!r}")
        if nonnegative and not value >= 0:
            raise self.error(key, f"must be >= 0, got {value!r}")
        if above is not None and not value > above:
            raise self.error(key, f"must be > {above}, got {value!r}")
        return int(value) if integer else float(value)

    def text(self, key: str, default: Any = ..., choices: tuple[str, ...] | None = None) -> Any:
        value = self.raw(key, default)
        if value is None:
            return None
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"must be one of {', '.join(choices)}; got {value!r}")
        return value

    def flag(self, key: str, default: bool) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def vector(self, key: str, length: int | None = None, default: Any = ...) -> Any:
        value = self.raw(key, default)
        if value is None:
            return None
        if not isinstance(value, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            raise self.error(key, f"must be a list of numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise self.error(key, f"must have {length} entries, got {len(value)}")
        if not all(_finite(v) for v in value):
            raise self.error(key, f"must contain finite numbers (|value| <= {MAX_MAGNITUDE:.0e})")
        return tuple(float(v) for v in value)

    def matrix(self, key: str, columns: int, default: Any = ...) -> Any:
        value = self.raw(key, default)
        if value is None:
            return None
        if not isinstance(value, list) or not value:
            raise self.error(key, "must be a non-empty list of rows")
        rows = []
        for index, row in enumerate(value):
            if (
                not isinstance(row, list)
                or len(row) != columns
                or not all(
                    isinstance(v, int | float) and not isinstance(v, bool) and _finite(v)
                    for v in row
                )
            ):
                raise self.error(key, f"row {index} must be {columns} finite numbers, got {row!r}")
            rows.append(tuple(float(v) for v in row))
        return tuple(rows)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise SceneError(
                f"{self.source}: unknown key{'s' if len(unknown) > 1 else ''} "
                + ", ".join(f"'{self._key(k)}'" for k in unknown)
            )


def _finite(value: int | float) -> bool:
    """Whether a TOML number is finite and within the supported magnitude (TOML integers
    are unbounded; one beyond the float range is not finite)."""
    try:
        number = float(value)
    except OverflowError:
        return False
    return math.isfinite(number) and abs(number) <= MAX_MAGNITUDE


def _clean(mapping: dict[str, Any]) -> dict[str, Any]:
    """Drop ``None`` entries and turn tuples into lists (for TOML output)."""
    out = {}
    for key, value in mapping.items():
        if value is None:
            continue
        if isinstance(value, tuple):
            value = [list(v) if isinstance(v, tuple) else v for v in value]
        out[key] = value
    return out


# --------------------------------------------------------------------------------------
# parts of a scene


@dataclass(frozen=True)
class PlantSpec:
    """Point mass ``mass`` [kg], time step ``dt`` [s], ``steps`` per run, integrator."""

    mass: float = 1.0
    dt: float = 0.01
    steps: int = 400
    integrator: str = "euler"

    @classmethod
    def parse(cls, table: _Table) -> PlantSpec:
        spec = cls(
            mass=table.number("mass", 1.0, positive=True),
            dt=table.number("dt", positive=True),
            steps=table.number("steps", positive=True, integer=True),
            integrator=table.text("integrator", "euler", tuple(plants.INTEGRATORS)),
        )
        table.done()
        return spec

    def build(self) -> plants.PointMass:
        return plants.PointMass(self.mass, self.dt, self.integrator)

    def to_dict(self) -> dict[str, Any]:
        return _clean(self.__dict__)


_DYNAMICS = ("linear", "constant", "rotated_linear")


@dataclass(frozen=True)
class DynamicsSpec:
    """The desired velocity: base field, optionally modulated around the obstacles."""

    type: str
    attractor: tuple[float, ...] | None = None
    gain: float = 1.0
    max_speed: float | None = None
    velocity: tuple[float, ...] | None = None
    angle_deg: float | None = None
    speed: float | None = None
    radius: float | None = None
    modulate: bool = True
    tail_effect: bool = False

    @classmethod
    def parse(cls, table: _Table, dimension: int) -> DynamicsSpec:
        kind = table.text("type", choices=_DYNAMICS)
        kwargs: dict[str, Any] = {"type": kind}
        if kind == "linear":
            kwargs["attractor"] = table.vector("attractor", dimension)
            kwargs["gain"] = table.number("gain", 1.0, positive=True)
            kwargs["max_speed"] = table.number("max_speed", None, positive=True)
        elif kind == "constant":
            kwargs["velocity"] = table.vector("velocity", dimension)
        else:
            if dimension != 2:
                raise table.error("type", "'rotated_linear' is 2-D only")
            kwargs["attractor"] = table.vector("attractor", 2)
            kwargs["angle_deg"] = table.number("angle_deg")
            kwargs["gain"] = table.number("gain", 1.0, positive=True)
            kwargs["speed"] = table.number("speed", None, positive=True)
            kwargs["radius"] = table.number("radius", 1.0, positive=True)
        kwargs["modulate"] = table.flag("modulate", True)
        kwargs["tail_effect"] = table.flag("tail_effect", False)
        table.done()
        return cls(**kwargs)

    def build(self, obstacle_set: obstacles.ObstacleSet) -> avoidance.VelocityField:
        if self.type == "linear":
            base: avoidance.VelocityField = avoidance.LinearAttractor(
                self.attractor, self.gain, self.max_speed
            )
        elif self.type == "constant":
            base = avoidance.ConstantVelocity(self.velocity)
        else:
            base = avoidance.RotatedLinear(
                self.attractor,
                np.deg2rad(self.angle_deg),
                self.gain,
                self.speed,
                self.radius,
            )
        if self.modulate and len(obstacle_set):
            return avoidance.ModulationAvoider(base, obstacle_set, tail_effect=self.tail_effect)
        return base

    def to_dict(self) -> dict[str, Any]:
        data = _clean(self.__dict__)
        if self.type != "linear" and self.type != "rotated_linear":
            data.pop("gain", None)
        return data


_SHAPES = ("cuboid", "ellipsoid", "star")


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle (see :mod:`passive_avoid.obstacles` for the meaning of each field)."""

    type: str
    center: tuple[float, ...]
    axes_lengths: tuple[float, ...] | None = None
    semi_axes: tuple[float, ...] | None = None
    radius: float | None = None
    amplitude: float | None = None
    n_lobes: int | None = None
    margin: float = 0.0
    rotation_deg: float | None = None
    rotation: tuple[tuple[float, ...], ...] | None = None
    quaternion: tuple[float, ...] | None = None
    reference_point: tuple[float, ...] | None = None
    distance: str | None = None
    distance_scaling: float = 1.0
    linear_velocity: tuple[float, ...] | None = None
    angular_velocity: tuple[float, ...] | None = None

    @classmethod
    def parse(cls, table: _Table, dimension: int) -> ObstacleSpec:
        kind = table.text("type", choices=_SHAPES)
        kwargs: dict[str, Any] = {"type": kind, "center": table.vector("center", dimension)}
        if kind == "cuboid":
            kwargs["axes_lengths"] = table.vector("axes_lengths", dimension)
            kwargs["distance"] = table.text("distance", None, ("euclidean", "ray"))
        elif kind == "ellipsoid":
            kwargs["semi_axes"] = table.vector("semi_axes", dimension)
        else:
            if dimension != 2:
                raise table.error("type", "'star' is 2-D only")
            kwargs["radius"] = table.number("radius", positive=True)
            kwargs["amplitude"] = table.number("amplitude")
            kwargs["n_lobes"] = table.number("n_lobes", positive=True, integer=True)
        kwargs["margin"] = table.number("margin", 0.0)
        kwargs["distance_scaling"] = table.number("distance_scaling", 1.0, positive=True)
        given = [k for k in ("rotation_deg", "rotation", "quaternion") if table.has(k)]
        if len(given) > 1:
            raise table.error(given[1], f"conflicts with '{given[0]}': give one orientation")
        if dimension == 2:
            kwargs["rotation_deg"] = table.number("rotation_deg", None)
        kwargs["rotation"] = table.matrix("rotation", dimension, None)
        if dimension == 3:
            kwargs["quaternion"] = table.vector("quaternion", 4, None)
        if kind != "star":
            kwargs["reference_point"] = table.vector("reference_point", dimension, None)
        kwargs["linear_velocity"] = table.vector("linear_velocity", dimension, None)
        if dimension in (2, 3):
            kwargs["angular_velocity"] = table.vector(
                "angular_velocity", 1 if dimension == 2 else 3, None
            )
        table.done()
        spec = cls(**kwargs)
        try:
            spec.build()
        except InvalidInputError as error:
            raise SceneError(f"{table.source}: [{table.where}] {error}") from error
        return spec

    def build(self) -> obstacles.Obstacle:
        rotation: Any = None
        if self.rotation_deg is not None:
            rotation = np.deg2rad(self.rotation_deg)
        elif self.rotation is not None:
            rotation = np.array(self.rotation)
        elif self.quaternion is not None:
            rotation = np.array(self.quaternion)
        common: dict[str, Any] = dict(
            rotation=rotation,
            margin=self.margin,
            distance_scaling=self.distance_scaling,
            linear_velocity=self.linear_velocity,
            angular_velocity=None
            if self.angular_velocity is None
            else np.array(self.angular_velocity),
        )
        if self.type == "cuboid":
            return obstacles.Cuboid(
                self.center,
                self.axes_lengths,
                distance=self.distance or "euclidean",
                reference_point=self.reference_point,
                **common,
            )
        if self.type == "ellipsoid":
            return obstacles.Ellipsoid(
                self.center, self.semi_axes, reference_point=self.reference_point, **common
            )
        return obstacles.StarShape(
            self.center, self.radius, self.amplitude, self.n_lobes, **common
        )

    def to_dict(self) -> dict[str, Any]:
        data = _clean(self.__dict__)
        if data.get("distance_scaling") == 1.0:
            data.pop("distance_scaling")
        return data


_CONTROLLERS = ("velocity_preserving", "obstacle_aware")


@dataclass(frozen=True)
class ControllerSpec:
    """A damping controller to compare (gains in N s/m)."""

    name: str
    type: str
    s_follow: float
    s_compliant: float
    s_obstacle: float | None = None
    gamma_critical: float = 3.0
    speed_critical: float = 0.1
    max_force: float | None = None

    @classmethod
    def parse(cls, name: str, table: _Table) -> ControllerSpec:
        kind = table.text("type", choices=_CONTROLLERS)
        spec = cls(
            name=name,
            type=kind,
            s_follow=table.number("s_follow", positive=True),
            s_compliant=table.number("s_compliant", positive=True),
            s_obstacle=table.number("s_obstacle", positive=True)
            if kind == "obstacle_aware"
            else None,
            gamma_critical=table.number("gamma_critical", 3.0, above=1.0)
            if kind == "obstacle_aware"
            else 3.0,
            speed_critical=table.number("speed_critical", 0.1, positive=True),
            max_force=table.number("max_force", None, positive=True),
        )
        table.done()
        return spec

    @property
    def label(self) -> str:
        return {"velocity_preserving": "velocity-preserving", "obstacle_aware": "obstacle-aware"}[
            self.type
        ]

    def build(self, obstacle_set: obstacles.ObstacleSet) -> control.DampingController:
        if self.type == "velocity_preserving":
            return control.VelocityPreservingController(
                self.s_follow,
                self.s_compliant,
                speed_critical=self.speed_critical,
                max_force=self.max_force,
            )
        return control.ObstacleAwareController(
            obstacle_set,
            self.s_obstacle,
            self.s_follow,
            self.s_compliant,
            self.gamma_critical,
            speed_critical=self.speed_critical,
            max_force=self.max_force,
        )

    def to_dict(self) -> dict[str, Any]:
        data = _clean({k: v for k, v in self.__dict__.items() if k != "name"})
        if self.type == "velocity_preserving":
            data.pop("gamma_critical", None)
        return data


@dataclass(frozen=True)
class StartSpec:
    """Initial positions ``(S, N)`` [m], optional velocities and labels."""

    positions: tuple[tuple[float, ...], ...]
    velocities: tuple[tuple[float, ...], ...] | None = None
    labels: tuple[str, ...] | None = None

    @classmethod
    def parse(cls, table: _Table, dimension: int) -> StartSpec:
        positions = table.matrix("positions", dimension)
        velocities = table.matrix("velocities", dimension, None)
        if velocities is not None and len(velocities) != len(positions):
            raise table.error("velocities", f"must have one row per start ({len(positions)})")
        labels = table.raw("labels", None)
        if labels is not None:
            if not isinstance(labels, list) or not all(isinstance(v, str) for v in labels):
                raise table.error("labels", "must be a list of strings")
            if len(labels) != len(positions):
                raise table.error("labels", f"must have one label per start ({len(positions)})")
            labels = tuple(labels)
        table.done()
        return cls(positions, velocities, labels)

    @property
    def count(self) -> int:
        return len(self.positions)

    def to_dict(self) -> dict[str, Any]:
        return _clean(self.__dict__)


@dataclass(frozen=True)
class DisturbanceSpec:
    """A one-step force ``force`` [N] on start ``start`` at step ``step``."""

    start: int
    step: int
    force: tuple[float, ...]

    @classmethod
    def parse(cls, table: _Table, dimension: int, starts: int, steps: int) -> DisturbanceSpec:
        spec = cls(
            start=table.number("start", nonnegative=True, integer=True),
            step=table.number("step", nonnegative=True, integer=True),
            force=table.vector("force", dimension),
        )
        if spec.start >= starts:
            raise table.error("start", f"must index one of the {starts} starts, got {spec.start}")
        if spec.step >= steps:
            raise table.error("step", f"must be < plant.steps = {steps}, got {spec.step}")
        table.done()
        return spec

    def to_dict(self) -> dict[str, Any]:
        return _clean(self.__dict__)


_KINDS = ("disturbance", "noise_sweep", "gain_sweep")
_NOISES = ("velocity", "position", "measurement")


@dataclass(frozen=True)
class ExperimentSpec:
    """What to run: ``disturbance`` (each controller plus undisturbed), ``noise_sweep``
    (levels x epochs x controllers) or ``gain_sweep`` (baseline damping ``k m/dt``)."""

    kind: str
    noise: str | None = None
    levels: tuple[float, ...] | None = None
    unit: str | None = None
    example_level: float | None = None
    gain_factors: tuple[float, ...] | None = None
    follow_factor: float = 1.0
    compliant_factor: float = 1.0
    integrators: tuple[str, ...] | None = None

    @classmethod
    def parse(cls, table: _Table) -> ExperimentSpec:
        kind = table.text("kind", choices=_KINDS)
        kwargs: dict[str, Any] = {"kind": kind}
        if kind == "noise_sweep":
            kwargs["noise"] = table.text("noise", choices=_NOISES)
            levels = table.vector("levels")
            if not levels or any(v < 0 for v in levels):
                raise table.error("levels", "must be a non-empty list of standard deviations >= 0")
            kwargs["levels"] = levels
            kwargs["unit"] = table.text("unit", "m/s" if kwargs["noise"] != "position" else "m")
            example = table.number("example_level", levels[-1], nonnegative=True)
            if example not in levels:
                raise table.error("example_level", f"must be one of the levels, got {example}")
            kwargs["example_level"] = example
        elif kind == "gain_sweep":
            factors = table.vector("gain_factors")
            if not factors or any(v <= 0 for v in factors):
                raise table.error("gain_factors", "must be a non-empty list of numbers > 0")
            kwargs["gain_factors"] = factors
            kwargs["follow_factor"] = table.number("follow_factor", 1.0, positive=True)
            kwargs["compliant_factor"] = table.number("compliant_factor", 1.0, positive=True)
            integrators = table.raw("integrators", None)
            if integrators is not None:
                if (
                    not isinstance(integrators, list)
                    or not integrators
                    or any(
                        not isinstance(i, str) or i not in plants.INTEGRATORS for i in integrators
                    )
                ):
                    raise table.error(
                        "integrators", f"must be a list of {', '.join(plants.INTEGRATORS)}"
                    )
                kwargs["integrators"] = tuple(integrators)
        table.done()
        return cls(**kwargs)

    def to_dict(self) -> dict[str, Any]:
        data = _clean(self.__dict__)
        if self.kind != "gain_sweep":
            data.pop("follow_factor", None)
            data.pop("compliant_factor", None)
        return data


# --------------------------------------------------------------------------------------
# the scene


@dataclass(frozen=True)
class Scene:
    """A complete experiment description (one TOML file)."""

    name: str
    title: str
    dimension: int
    plant: PlantSpec
    dynamics: DynamicsSpec
    start: StartSpec
    experiment: ExperimentSpec
    obstacles: tuple[ObstacleSpec, ...] = ()
    controllers: tuple[ControllerSpec, ...] = ()
    disturbances: tuple[DisturbanceSpec, ...] = ()
    figure: str | None = None
    description: str = ""
    reference: dict[str, Any] = field(default_factory=dict)
    source: str = "<memory>"

    # -- building the objects ------------------------------------------------------------
    def build_obstacles(self) -> obstacles.ObstacleSet:
        """A fresh :class:`ObstacleSet` (moving obstacles start at their initial pose)."""
        return obstacles.ObstacleSet([o.build() for o in self.obstacles], dimension=self.dimension)

    def build_plant(self) -> plants.PointMass:
        return self.plant.build()

    def controller(self, name: str) -> ControllerSpec:
        for spec in self.controllers:
            if spec.name == name:
                return spec
        raise SceneError(f"{self.source}: no controller named {name!r}")

    # -- (de)serialisation -------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"name": self.name, "title": self.title}
        if self.figure:
            data["figure"] = self.figure
        if self.description:
            data["description"] = self.description
        data["dimension"] = self.dimension
        data["plant"] = self.plant.to_dict()
        data["dynamics"] = self.dynamics.to_dict()
        if self.obstacles:
            data["obstacles"] = [o.to_dict() for o in self.obstacles]
        if self.controllers:
            data["controllers"] = {c.name: c.to_dict() for c in self.controllers}
        data["start"] = self.start.to_dict()
        data["experiment"] = self.experiment.to_dict()
        if self.disturbances:
            data["disturbances"] = [d.to_dict() for d in self.disturbances]
        if self.reference:
            data["reference"] = dict(self.reference)
        return data

    def to_toml(self) -> str:
        return dumps(self.to_dict())

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "<memory>") -> Scene:
        top = _Table(data, "", source)
        name = top.text("name")
        if not name.replace("_", "").replace("-", "").isalnum():
            raise top.error("name", f"must be letters, digits, '_' or '-', got {name!r}")
        dimension = top.number("dimension", positive=True, integer=True)
        if dimension < 2:
            raise top.error("dimension", f"must be >= 2, got {dimension}")
        plant = PlantSpec.parse(_Table(top.raw("plant"), "plant", source))
        dynamics = DynamicsSpec.parse(_Table(top.raw("dynamics"), "dynamics", source), dimension)
        raw_obstacles = top.raw("obstacles", [])
        if not isinstance(raw_obstacles, list):
            raise top.error("obstacles", "must be an array of tables [[obstacles]]")
        obstacle_specs = tuple(
            ObstacleSpec.parse(_Table(o, f"obstacles[{i}]", source), dimension)
            for i, o in enumerate(raw_obstacles)
        )
        raw_controllers = top.raw("controllers", {})
        if not isinstance(raw_controllers, dict):
            raise top.error("controllers", "must be a table of [controllers.NAME] tables")
        controllers = tuple(
            ControllerSpec.parse(key, _Table(value, f"controllers.{key}", source))
            for key, value in raw_controllers.items()
        )
        start = StartSpec.parse(_Table(top.raw("start"), "start", source), dimension)
        experiment = ExperimentSpec.parse(_Table(top.raw("experiment"), "experiment", source))
        raw_disturbances = top.raw("disturbances", [])
        if not isinstance(raw_disturbances, list):
            raise top.error("disturbances", "must be an array of tables [[disturbances]]")
        disturbances = tuple(
            DisturbanceSpec.parse(
                _Table(d, f"disturbances[{i}]", source), dimension, start.count, plant.steps
            )
            for i, d in enumerate(raw_disturbances)
        )
        reference = top.raw("reference", {})
        if not isinstance(reference, dict):
            raise top.error("reference", "must be a table")
        try:
            dumps({"reference": reference})
        except (TypeError, AttributeError) as error:
            raise top.error("reference", f"must hold TOML values only ({error})") from error
        scene = cls(
            name=name,
            title=top.text("title", name),
            dimension=dimension,
            plant=plant,
            dynamics=dynamics,
            start=start,
            experiment=experiment,
            obstacles=obstacle_specs,
            controllers=controllers,
            disturbances=disturbances,
            figure=top.text("figure", None),
            description=top.text("description", ""),
            reference=reference,
            source=source,
        )
        top.done()
        if experiment.kind != "gain_sweep" and not controllers:
            raise top.error("controllers", "at least one controller is required")
        if experiment.kind == "disturbance" and not disturbances:
            raise top.error("disturbances", "a 'disturbance' experiment needs [[disturbances]]")
        scene._check_buildable()
        return scene

    def _check_buildable(self) -> None:
        """Build every object once, so that a bad value fails at load time as a SceneError
        naming the section (not later, inside an experiment)."""
        built: dict[str, Any] = {}
        parts: list[tuple[str, Any]] = [
            ("obstacles", lambda: built.setdefault("obstacles", self.build_obstacles())),
            ("plant", self.build_plant),
            ("dynamics", lambda: self.dynamics.build(built["obstacles"])),
        ]
        parts += [
            (f"controllers.{spec.name}", lambda spec=spec: spec.build(built["obstacles"]))
            for spec in self.controllers
        ]
        for where, build in parts:
            try:
                build()
            except InvalidInputError as error:
                raise SceneError(f"{self.source}: [{where}] {error}") from error

    @classmethod
    def from_toml(cls, text: str, source: str = "<memory>") -> Scene:
        if not isinstance(text, str):
            raise SceneError(
                f"{source}: expected the TOML text as a str, got {type(text).__name__}"
            )
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise SceneError(f"{source}: not valid TOML: {error}") from error
        return cls.from_dict(data, source)

    @classmethod
    def load(cls, path: str | Path) -> Scene:
        if not isinstance(path, str | os.PathLike):
            raise SceneError(f"path: expected a file path, got {type(path).__name__}")
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as error:
            raise SceneError(f"{path}: cannot read the scene file ({error.strerror})") from error
        except UnicodeDecodeError as error:
            raise SceneError(f"{path}: not a UTF-8 text file ({error.reason})") from error
        return cls.from_toml(text, str(path))
