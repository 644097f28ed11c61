"""Sweep files (TOML): a base scene, parameter axes over its keys, epochs, controllers.

A sweep file names a base scene and the values to try::

    name = "gains"
    scene = "velocity_noise"     # a built-in scene, or a path relative to this file
    seed = 0                     # base seed of every task's seed
    epochs = 200                 # seeds (runs) per point and controller
    block = 100                  # epochs per task (default: all epochs of a point)
    controllers = ["baseline", "obstacle_aware"]   # default: all of the scene's
    metrics = ["min_distance", "collided", "max_force"]   # default: all

    [fixed]                      # set on the base scene for every point
    "experiment.levels" = [0.5]

    [[axes]]
    path = "controllers.obstacle_aware.s_obstacle"   # or a list of paths, one value
    values = [25.0, 50.0, 100.0]   # or linspace = [start, stop, num]
    name = "s_obstacle"            # column name (default: the path)
    label = "s_obstacle [N s/m]"   # axis label of the figures (default: the name)

    [report]                     # optional
    heatmap = ["s_obstacle", "gamma_critical"]   # default: the first two axes
    line = "s_obstacle"          # default: the first axis
    compare = ["obstacle_aware", "baseline"]     # difference map A - B (default: first two)

Paths are those of :func:`passive_avoid.experiments.scenes.with_values`. ``logspace =
[start, stop, num]`` gives ``num`` values from ``start`` to ``stop`` (the end values, not
exponents) evenly spaced in log. The points are the product of the axes (the first axis
varies slowest). Every axis value and every point is validated when the file is read:
an unknown path or a bad value raises :class:`SweepError` naming the sweep file and the
key, and point-mass gains above the discrete-time bound (``passive_avoid.analysis``) are
rejected there, not in a worker.

Base scenes: point-mass scenes of kind ``noise_sweep`` (every noise level of the scene
runs in each task; the level is an axis of its own when the scene has several) and Panda
scenes (``controllers`` then names ``[[conditions]]``).
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import os
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ... import __version__
from ..._validation import as_count
from ...analysis import check_discrete_stability
from ...exceptions import InvalidInputError, SceneError
from ..panda.metrics import TrialMetrics
from ..scenes import (
    BUILTIN_SCENES,
    PANDA_SCENE,
    PandaScene,
    Scene,
    load_scene,
    scene_from_dict,
    with_values,
)
from ..scenes.reader import Table, read_text

#: The sweeps shipped next to this module (``<name>.toml``), runnable by name.
BUILTIN_SWEEPS = ("quick", "gains", "panda-push", "damping", "distance-scaling")
#: Metrics kept per run, by the kind of the base scene (the point-mass run table's and
#: the Panda trial's, see ``docs/results.md`` and ``docs/panda.md``).
METRICS = {
    "point_mass": ("min_distance", "collided", "max_force", "final_distance", "closest_time"),
    "panda": TrialMetrics._fields,
}
#: Columns every row has besides the axes and the metrics.
ROW_KEYS = ("point", "level", "controller", "epoch", "seed")
#: Scene keys a sweep cannot vary: they change no simulation, or the sweep sets them.
_INERT = {
    "point_mass": ("name", "title", "figure", "description", "reference"),
    "panda": (
        "name", "title", "figure", "description", "reference", "video",
        "experiment.trials", "experiment.seed",
    ),
}  # fmt: skip


class SweepError(SceneError):
    """A sweep file is malformed; the message names the file and the key."""


class Axis(NamedTuple):
    """One parameter axis: every value is set at every path (one column ``name``)."""

    name: str
    paths: tuple[str, ...]
    values: tuple[Any, ...]
    label: str
    log: bool


class ReportSpec(NamedTuple):
    """Which axes the figures use and which controllers the difference map compares."""

    heatmap: tuple[str, str] | None
    line: str | None
    compare: tuple[str, str] | None


class Block(NamedTuple):
    """Epochs ``first .. first + count - 1`` of a point, run by one task."""

    index: int
    first: int
    count: int


class _Table(Table):
    """A table of the sweep file; errors are :class:`SweepError`."""

    def error(self, key: str, message: str) -> SweepError:
        return SweepError(f"{self.source}: '{self.key(key)}' {message}")

    def done(self) -> None:
        if self.data:
            keys = ", ".join(f"'{self.key(k)}'" for k in sorted(self.data))
            raise SweepError(f"{self.source}: unknown key{'s' * (len(self.data) > 1)} {keys}")

    def tables(self, key: str) -> list[_Table]:
        return [_Table(t.data, t.path, t.source) for t in super().tables(key)]

    def count(self, key: str, default: int | None, minimum: int) -> int:
        """An integer >= ``minimum``; ``default`` ``None``: required."""
        value = self.pop(key) if default is None else self.pop(key, default)
        try:
            return as_count(value, key, minimum=minimum)
        except InvalidInputError as error:
            raise self.error(key, str(error).split(": ", 1)[-1]) from error

    def strings(self, key: str, default: Any) -> tuple[str, ...] | None:
        value = self.pop(key, default)
        if value is None:
            return None
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(key, f"must be a non-empty list of strings, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(key, f"lists a name twice: {value!r}")
        return tuple(value)


@dataclass(frozen=True)
class Sweep:
    """A validated sweep file (see the module docstring).

    Attributes:
        name, title, description: From the file.
        source: Path of the sweep file.
        scene: The base scene with ``[fixed]`` applied and only the swept controllers
            (point mass) or conditions (Panda).
        kind: ``"point_mass"`` or ``"panda"``.
        fixed: The ``[fixed]`` values by path.
        axes: The parameter axes.
        epochs: Runs per point and controller; ``block``: epochs per task.
        seed: Base seed of the tasks' seeds (:func:`task_seed`).
        controllers: Controller (point mass) or condition (Panda) names, in row order.
        metrics: Metric columns kept.
        report: Figure options.
        scenes: The scene content (``to_dict``) of every point, validated.
    """

    name: str
    title: str
    description: str
    source: str
    scene: Scene | PandaScene
    kind: str
    fixed: dict[str, Any]
    axes: tuple[Axis, ...]
    epochs: int
    block: int
    seed: int
    controllers: tuple[str, ...]
    metrics: tuple[str, ...]
    report: ReportSpec
    scenes: tuple[dict[str, Any], ...]

    @property
    def levels(self) -> tuple[float, ...]:
        """The base scene's noise levels (point mass; empty for the Panda)."""
        return tuple(self.scene.experiment.levels) if self.kind == "point_mass" else ()

    @property
    def dimensions(self) -> tuple[Axis, ...]:
        """The axes of the results: the sweep's axes, and ``level`` when the base scene
        has several noise levels."""
        if len(self.levels) < 2:
            return self.axes
        unit = self.scene.experiment.unit
        noise = self.scene.experiment.noise
        level = Axis("level", (), self.levels, f"{noise} noise std [{unit}]", False)
        return (*self.axes, level)

    @functools.cached_property
    def points(self) -> list[tuple[Any, ...]]:
        """Axis values of every point (the first axis varies slowest)."""
        return list(itertools.product(*(axis.values for axis in self.axes)))

    def changes(self, point: int) -> dict[str, Any]:
        """The scene values of point ``point`` by path."""
        values = self.points[point]
        return {path: v for axis, v in zip(self.axes, values, strict=True) for path in axis.paths}

    def blocks(self) -> list[Block]:
        """The blocks of epochs of every point (the last one may be shorter)."""
        return [
            Block(index, first, min(self.block, self.epochs - first))
            for index, first in enumerate(range(0, self.epochs, self.block))
        ]

    def definition(self) -> dict[str, Any]:
        """What determines the results (the fingerprint's content)."""
        return {
            "version": __version__,
            "kind": self.kind,
            "scene": self.scene.to_dict(),
            "axes": [[a.name, list(a.paths), list(a.values)] for a in self.axes],
            "epochs": self.epochs,
            "block": self.block,
            "seed": self.seed,
            "controllers": list(self.controllers),
            "metrics": list(self.metrics),
        }

    @property
    def fingerprint(self) -> str:
        """SHA-256 of :meth:`definition`: tasks of equal fingerprints are interchangeable."""
        text = json.dumps(self.definition(), sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def tasks_count(self) -> int:
        return len(self.points) * len(self.blocks())


def builtin_sweep_path(name: str) -> Path:
    """Path of a shipped sweep file."""
    if name not in BUILTIN_SWEEPS:
        raise SweepError(
            f"sweep: unknown built-in sweep {name!r}; choose from {', '.join(BUILTIN_SWEEPS)}"
        )
    return Path(str(resources.files(__package__).joinpath(f"{name}.toml")))


def load_sweep(name_or_path: str | os.PathLike[str]) -> Sweep:
    """Read and validate a shipped sweep by name, or a sweep file by path."""
    if not isinstance(name_or_path, str | os.PathLike):
        raise SweepError(
            f"sweep: expected a built-in sweep name or a file path, got "
            f"{type(name_or_path).__name__}"
        )
    text = str(name_or_path)
    path = builtin_sweep_path(text) if text in BUILTIN_SWEEPS else Path(text)
    content = read_text(path, "sweep", SweepError)
    try:
        data = tomllib.loads(content)
    except tomllib.TOMLDecodeError as error:
        raise SweepError(f"{path}: not valid TOML: {error}") from error
    return sweep_from_dict(data, str(path), base_dir=path.parent)


def sweep_from_dict(data: dict[str, Any], source: str, base_dir: Path | None = None) -> Sweep:
    """Validate the content of a sweep file (``base_dir``: where relative scene paths are)."""
    if not isinstance(data, dict):
        raise SweepError(f"{source}: expected a table of sweep keys, got {type(data).__name__}")
    top = _Table(data, "", source)
    name = top.text("name")
    if not name.replace("_", "").replace("-", "").isalnum():
        raise top.error("name", f"must be letters, digits, '_' or '-', got {name!r}")
    title = top.text("title", name)
    description = top.text("description", "")
    base = _base_scene(top, base_dir)
    kind = "panda" if isinstance(base, PandaScene) else "point_mass"
    seed = top.count("seed", 0, minimum=0)
    epochs = top.count("epochs", None, minimum=1)
    block = top.count("block", epochs, minimum=1)
    available = [c.name for c in (base.conditions if kind == "panda" else base.controllers)]
    controllers = top.strings("controllers", None) or tuple(available)
    for index, controller in enumerate(controllers):
        if controller not in available:
            what = "conditions" if kind == "panda" else "controllers"
            raise top.error(
                f"controllers[{index}]",
                f"{controller!r} is not one of the scene's {what}: {', '.join(available)}",
            )
    metrics = top.strings("metrics", None) or METRICS[kind]
    for index, metric in enumerate(metrics):
        if metric not in METRICS[kind]:
            raise top.error(
                f"metrics[{index}]", f"{metric!r} is not one of {', '.join(METRICS[kind])}"
            )
    fixed = _flatten(top.pop("fixed", {}), top, "fixed")
    axes_tables = top.tables("axes")
    report = top.pop("report", {})
    top.done()
    if not axes_tables:
        raise top.error("axes", "at least one [[axes]] table is required")
    used = _used_controllers(base, kind, controllers)
    for path in fixed:
        _check_path(top, "fixed", path, kind, used)
    base = _select(base, kind, controllers, source)
    try:
        scene = with_values(base, fixed) if fixed else base
    except SceneError as error:
        raise top.error("fixed", _scene_message(error, base)) from error
    if kind == "point_mass" and scene.experiment.kind != "noise_sweep":
        raise top.error(
            "scene",
            f"sweeps run noise-sweep point-mass scenes and Panda scenes; {scene.name} is a "
            f"'{scene.experiment.kind}' experiment",
        )
    axes = tuple(_axis(t, kind, used) for t in axes_tables)
    _check_names(top, axes, metrics)
    for axis, table in zip(axes, axes_tables, strict=True):
        for value in axis.values:
            try:
                with_values(scene, dict.fromkeys(axis.paths, value))
            except SceneError as error:
                raise SweepError(
                    f"{source}: '{table.path}' ({', '.join(axis.paths)} = {value!r}): "
                    f"{_scene_message(error, scene)}"
                ) from error
    levels = len(scene.experiment.levels) if kind == "point_mass" else 0
    sweep = Sweep(
        name=name, title=title, description=description, source=source, scene=scene,
        kind=kind, fixed=fixed, axes=axes, epochs=epochs, block=block, seed=seed,
        controllers=controllers, metrics=metrics,
        report=_report(_Table(report, "report", source), axes, controllers, levels > 1),
        scenes=(),
    )  # fmt: skip
    object.__setattr__(sweep, "scenes", tuple(_point_scenes(sweep)))
    return sweep


def _base_scene(top: _Table, base_dir: Path | None) -> Scene | PandaScene:
    given = top.text("scene")
    path: str | Path = given
    if given not in (*BUILTIN_SCENES, PANDA_SCENE):
        path = Path(given).expanduser()
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
    try:
        return load_scene(path)
    except SceneError as error:
        raise top.error("scene", f"= {given!r}: {error}") from error


def _flatten(value: Any, top: _Table, key: str) -> dict[str, Any]:
    """``[fixed]`` as ``{path: value}``: dotted keys quoted or written as nested tables."""
    if not isinstance(value, dict):
        raise top.error(key, f"must be a table of scene paths and values, got {value!r}")
    flat: dict[str, Any] = {}
    for name, item in value.items():
        if isinstance(item, dict) and item:
            for sub, leaf in _flatten(item, top, f"{key}.{name}").items():
                flat[f"{name}.{sub}"] = leaf
        else:
            flat[name] = item
    return flat


def _used_controllers(base: Scene | PandaScene, kind: str, names: tuple[str, ...]) -> set[str]:
    """Names of the ``[controllers.NAME]`` tables the sweep runs."""
    if kind == "panda":
        return {c.controller for c in base.conditions if c.name in names}
    return set(names)


def _check_path(table: _Table, key: str, path: Any, kind: str, used: set[str]) -> None:
    if not isinstance(path, str) or not path.strip():
        raise table.error(key, f"must name scene keys by dotted path, got {path!r}")
    for inert in _INERT[kind]:
        if path == inert or path.startswith((f"{inert}.", f"{inert}[")):
            raise table.error(key, f"'{path}' changes no simulation of a sweep")
    steps = path.split(".")
    if steps[0] == "controllers" and len(steps) > 2 and steps[1] != "*":
        if steps[1] not in used:
            raise table.error(
                key,
                f"'{path}': the sweep does not run controller '{steps[1]}' "
                f"(it runs {', '.join(sorted(used))})",
            )


def _select(
    base: Scene | PandaScene, kind: str, names: tuple[str, ...], source: str
) -> Scene | PandaScene:
    """The base scene with only the swept controllers (point mass) or conditions (Panda),
    in the sweep's order."""
    data = base.to_dict()
    if kind == "panda":
        by_name = {c["name"]: c for c in data["conditions"]}
        data["conditions"] = [by_name[n] for n in names]
    else:
        data["controllers"] = {n: data["controllers"][n] for n in names}
    return scene_from_dict(data, base.source)


def _axis(table: _Table, kind: str, used: set[str]) -> Axis:
    paths = table.pop("path")
    paths = [paths] if isinstance(paths, str) else paths
    if not isinstance(paths, list) or not paths:
        raise table.error("path", f"must be a scene path or a list of them, got {paths!r}")
    for path in paths:
        _check_path(table, "path", path, kind, used)
    given = [k for k in ("values", "linspace", "logspace") if k in table.data]
    if len(given) != 1:
        raise table.error("values", "give exactly one of 'values', 'linspace', 'logspace'")
    spacing = given[0]
    raw = table.pop(spacing)
    if spacing == "values":
        values = _values(table, raw)
    else:
        values = _spaced(table, spacing, raw)
    name = table.text("name", paths[0])
    label = table.text("label", name)
    log = table.pop("log", spacing == "logspace")
    if not isinstance(log, bool):
        raise table.error("log", f"must be true or false, got {log!r}")
    if log and not all(isinstance(v, float) and v > 0 for v in values):
        raise table.error("log", "needs positive numbers")
    table.done()
    return Axis(name, tuple(paths), values, label, log)


def _values(table: _Table, raw: Any) -> tuple[Any, ...]:
    if not isinstance(raw, list) or not raw:
        raise table.error("values", f"must be a non-empty list, got {raw!r}")
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in raw)
    if numeric:
        values: tuple[Any, ...] = (
            tuple(float(v) for v in raw)
            if any(isinstance(v, float) for v in raw)
            else tuple(int(v) for v in raw)
        )
        if any(isinstance(v, float) and not math.isfinite(v) for v in values):
            raise table.error("values", f"must be finite numbers, got {raw!r}")
    elif all(isinstance(v, str) for v in raw) or all(isinstance(v, bool) for v in raw):
        values = tuple(raw)
    else:
        raise table.error("values", f"must be all numbers, all strings or all booleans: {raw!r}")
    if len(set(values)) != len(values):
        raise table.error("values", f"lists a value twice: {raw!r}")
    return values


def _spaced(table: _Table, spacing: str, raw: Any) -> tuple[float, ...]:
    numbers_ok = isinstance(raw, list) and len(raw) == 3
    numbers_ok = numbers_ok and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in raw
    )
    if not numbers_ok or (isinstance(raw[2], float) and not raw[2].is_integer()):
        raise table.error(spacing, f"must be [start, stop, num], got {raw!r}")
    start, stop, num = float(raw[0]), float(raw[1]), int(raw[2])
    if num < 2 or not (math.isfinite(start) and math.isfinite(stop)) or start == stop:
        raise table.error(spacing, f"needs num >= 2 and start != stop, got {raw!r}")
    if spacing == "logspace":
        if not (start > 0 and stop > 0):
            raise table.error(
                spacing, f"start and stop are the end values (not exponents), > 0: {raw!r}"
            )
        return tuple(float(v) for v in np.geomspace(start, stop, num))
    return tuple(float(v) for v in np.linspace(start, stop, num))


def _check_names(top: _Table, axes: tuple[Axis, ...], metrics: tuple[str, ...]) -> None:
    seen: set[str] = set()
    for index, axis in enumerate(axes):
        if axis.name in seen or axis.name in ROW_KEYS or axis.name in metrics:
            raise top.error(
                f"axes[{index}].name",
                f"{axis.name!r} is taken (by another axis or a column: "
                f"{', '.join(ROW_KEYS)}, the metrics)",
            )
        seen.add(axis.name)
    paths = [p for axis in axes for p in axis.paths]
    twice = sorted({p for p in paths if paths.count(p) > 1})
    if twice:
        raise top.error("axes", f"set the same path twice: {', '.join(twice)}")


def _report(
    table: _Table, axes: tuple[Axis, ...], controllers: tuple[str, ...], with_level: bool
) -> ReportSpec:
    names = [a.name for a in axes] + ["level"] * with_level
    heatmap = table.strings("heatmap", None)
    if heatmap is not None and len(heatmap) != 2:
        raise table.error("heatmap", f"must name two axes, got {list(heatmap)!r}")
    line = table.text("line", None)
    compare = table.strings("compare", None)
    if compare is not None and len(compare) != 2:
        raise table.error("compare", f"must name two controllers, got {list(compare)!r}")
    table.done()
    for key, given in (("heatmap", heatmap or ()), ("line", (line,) if line else ())):
        for name in given:
            if name not in names:
                raise table.error(key, f"{name!r} is not an axis: {', '.join(names)}")
    for name in compare or ():
        if name not in controllers:
            raise table.error("compare", f"{name!r} is not swept: {', '.join(controllers)}")
    if heatmap is None and len(names) >= 2:
        heatmap = tuple(names[:2])
    if compare is None and len(controllers) >= 2:
        compare = tuple(controllers[:2])
    return ReportSpec(heatmap, line or names[0], compare)  # type: ignore[arg-type]


def _scene_message(error: SceneError, scene: Any) -> str:
    """The scene reader's message without its ``source with changes:`` prefix."""
    text = str(error)
    return text.split(": ", 1)[-1] if text.startswith(scene.source) else text


def _point_scenes(sweep: Sweep) -> Iterator[dict[str, Any]]:
    """Validate every point (and, for the point mass, its gains against the discrete-time
    bound) and yield its scene content."""
    for index, values in enumerate(sweep.points):
        changes = sweep.changes(index)
        where = ", ".join(f"{a.name} = {v!r}" for a, v in zip(sweep.axes, values, strict=True))
        try:
            scene = with_values(sweep.scene, changes)
            if sweep.kind == "point_mass":
                obstacles = scene.build_obstacles()
                for part in scene.controllers:
                    check_discrete_stability(
                        part.build(obstacles), scene.plant.mass, scene.plant.dt
                    )
        except InvalidInputError as error:
            message = (
                _scene_message(error, sweep.scene) if isinstance(error, SceneError) else error
            )
            raise SweepError(f"{sweep.source}: point {index} ({where}): {message}") from error
        yield scene.to_dict()
