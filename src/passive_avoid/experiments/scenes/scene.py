"""Scene files of the point-mass experiments (the paper's simulations, or a user's own).

Top-level keys ``name``, ``title``, ``figure``, ``description``, ``dimension``; tables
``[plant]`` (:class:`~passive_avoid.plants.PointMass` and ``steps``), ``[dynamics]``,
``[[obstacles]]``, ``[controllers.NAME]`` (the library's constructors, see :mod:`.reader`),
``[start]``, ``[experiment]``, ``[[disturbances]]`` and ``[reference]`` (free-form numbers
quoted in the report).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..._validation import as_count, as_scalar, as_vector
from ...exceptions import InvalidParameterError
from ...plants import INTEGRATORS, PointMass
from .reader import Part, SceneBase, Table, convert, read_header, vectors


@dataclass(frozen=True)
class PlantSpec:
    """Point mass ``mass`` [kg], time step ``dt`` [s], ``steps`` per run, integrator."""

    dt: float
    steps: int
    mass: Any = 1.0
    integrator: str = "euler"

    def __post_init__(self) -> None:
        self.build()  # the point mass checks mass, dt and the integrator
        convert(self, as_count, ("steps",), minimum=1)

    def build(self) -> PointMass:
        return PointMass(self.mass, self.dt, self.integrator)


@dataclass(frozen=True)
class StartSpec:
    """Initial positions ``(S, N)`` [m], optional velocities ``(S, N)`` [m/s] and labels."""

    positions: Any
    velocities: Any = None
    labels: Any = None
    dimension: int = 2

    def __post_init__(self) -> None:
        convert(self, vectors, ("positions",), dimension=self.dimension)
        if self.velocities is not None:
            convert(self, vectors, ("velocities",), dimension=self.dimension, rows=self.count)
        if self.labels is not None:
            labels = self.labels if isinstance(self.labels, list | tuple) else ()
            if not all(isinstance(v, str) for v in labels) or len(labels) != self.count:
                raise InvalidParameterError(f"labels: expected {self.count} strings")
            object.__setattr__(self, "labels", tuple(self.labels))

    @property
    def count(self) -> int:
        return len(self.positions)


@dataclass(frozen=True)
class DisturbanceSpec:
    """A one-step force ``force`` [N] on start ``start`` at step ``step``."""

    start: int
    step: int
    force: Any
    starts: int = 1
    steps: int = 1
    dimension: int = 2

    def __post_init__(self) -> None:
        convert(self, as_count, ("start",), maximum=self.starts - 1)
        convert(self, as_count, ("step",), maximum=self.steps - 1)
        convert(self, as_vector, ("force",), dimension=self.dimension)


@dataclass(frozen=True)
class ExperimentSpec:
    """``disturbance`` (each controller with and without the disturbances), ``noise_sweep``
    (``noise`` std ``levels`` x epochs x controllers) or ``gain_sweep`` (the baseline with
    damping ``k m / dt`` for each of ``gain_factors``, beyond the discrete bound on purpose)."""

    kind: str
    noise: str | None = None
    levels: Any = None
    unit: str | None = None
    example_level: float | None = None
    gain_factors: Any = None
    follow_factor: float = 1.0
    compliant_factor: float = 1.0
    integrators: Any = None

    def __post_init__(self) -> None:
        needs = {"noise_sweep": ("noise", "levels"), "gain_sweep": ("gain_factors",)}
        if self.kind not in ("disturbance", *needs):
            raise InvalidParameterError(f"kind: expected disturbance, {', '.join(needs)}")
        for name in needs.get(self.kind, ()):
            if getattr(self, name) is None:
                raise InvalidParameterError(f"{name}: required by a {self.kind}")
        if self.kind == "noise_sweep":
            if self.noise not in ("velocity", "position", "measurement"):
                raise InvalidParameterError("noise: expected velocity, position or measurement")
            levels = tuple(as_vector(self.levels, "levels").tolist())
            if min(levels) < 0:
                raise InvalidParameterError("levels: standard deviations must be >= 0")
            example = levels[-1] if self.example_level is None else self.example_level
            if example not in levels:
                raise InvalidParameterError("example_level: must be one of the levels")
            unit = self.unit or ("m" if self.noise == "position" else "m/s")
            for name, value in (("levels", levels), ("example_level", example), ("unit", unit)):
                object.__setattr__(self, name, value)
        if self.kind == "gain_sweep":
            factors = tuple(as_vector(self.gain_factors, "gain_factors").tolist())
            if min(factors) <= 0:
                raise InvalidParameterError("gain_factors: must all be > 0")
            object.__setattr__(self, "gain_factors", factors)
            convert(self, as_scalar, ("follow_factor", "compliant_factor"), positive=True)
            if self.integrators is not None:
                names = self.integrators if isinstance(self.integrators, list | tuple) else ()
                if not names or not all(isinstance(n, str) and n in INTEGRATORS for n in names):
                    raise InvalidParameterError(f"integrators: names from {list(INTEGRATORS)}")
                object.__setattr__(self, "integrators", tuple(self.integrators))


@dataclass(frozen=True)
class Scene(SceneBase):
    """A point-mass experiment read from a scene file (see the module docstring)."""

    plant: PlantSpec
    dynamics: Part
    start: StartSpec
    experiment: ExperimentSpec
    disturbances: tuple[DisturbanceSpec, ...]

    def build_plant(self) -> PointMass:
        return self.plant.build()


def read_scene(data: dict[str, Any], source: str) -> Scene:
    """Validate the content of a point-mass scene file (see :func:`~.load_scene`)."""
    top = Table(data, "", source)
    header = read_header(top)
    n = header["dimension"]
    plant = top.table("plant").build(PlantSpec)
    start = top.table("start").build(StartSpec, dimension=n)
    experiment = top.table("experiment").build(ExperimentSpec)
    disturbances = tuple(
        t.build(DisturbanceSpec, starts=start.count, steps=plant.steps, dimension=n)
        for t in top.tables("disturbances")
    )
    scene = Scene(
        **header, **SceneBase.parts(top, n), plant=plant, dynamics=Part(top.table("dynamics")),
        start=start, experiment=experiment, disturbances=disturbances, data=data, source=source,
    )  # fmt: skip
    top.done()
    if experiment.kind != "gain_sweep" and not scene.controllers:
        raise top.error("controllers", "at least one controller is required")
    if experiment.kind == "disturbance" and not disturbances:
        raise top.error("disturbances", "a 'disturbance' experiment needs [[disturbances]]")
    scene.validate()
    return scene


__all__ = ["DisturbanceSpec", "ExperimentSpec", "PlantSpec", "Scene", "StartSpec", "read_scene"]
