"""The sweep's report: per-cell statistics, heatmaps, difference maps, line plots.

A cell is one (point, noise level, controller). Its statistics are the project's
(:mod:`..reporting.statistics`): the collision rate with its Wilson interval, the mean
minimum distance and mean maximum force with their bootstrap intervals. The difference
map of two controllers pairs their runs by epoch (same seed, hence the same noise or the
same push draw: common random numbers) and gives the mean paired difference with the
bootstrap interval of that mean.

Outputs: ``DIR/report.md``, ``DIR/summary.csv`` (one row per cell), ``DIR/differences.csv``
and ``DIR/figures/*.png|svg``.
"""

from __future__ import annotations

import itertools
import platform
from datetime import UTC, datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ... import __version__
from ..reporting import plotting
from ..reporting.runs import RunTable
from ..reporting.statistics import bootstrap_mean_ci, summarize, wilson_interval
from ..reporting.tables import table_row
from .spec import Axis, Sweep
from .store import atomic_write


class Metric(NamedTuple):
    """A figure's quantity: the run column, its cell statistic and its label."""

    key: str
    column: str
    label: str
    unit: str


def headline_metrics(sweep: Sweep) -> list[Metric]:
    """Collision rate, minimum distance, maximum force and the final distance to the
    attractor: those the sweep keeps."""
    panda = sweep.kind == "panda"
    distance = "closest_distance" if panda else "min_distance"
    distance_label = "closest distance to the cube" if panda else "minimum distance"
    candidates = [
        Metric("collision_rate", "collided", "collision rate", ""),
        Metric("min_distance", distance, distance_label, "m"),
        Metric("max_force", "max_force", "maximum control force", "N"),
        Metric("final_distance", "final_error" if panda else "final_distance",
               "final distance to the attractor", "m"),
    ]  # fmt: skip
    return [m for m in candidates if m.column in sweep.metrics]


def _cells(sweep: Sweep, results: RunTable) -> list[tuple[int, float | None, str, np.ndarray]]:
    """``(point, level, controller, row indices)`` of every cell; the rows are sorted by
    (point, level, controller, epoch), so a cell is a run of equal keys."""
    if not len(results):
        return []
    point = results["point"]
    level = results["level"] if "level" in results.names else np.zeros(len(results))
    controller = results["controller"]
    change = (point[1:] != point[:-1]) | (level[1:] != level[:-1])
    change |= controller[1:] != controller[:-1]
    starts = np.concatenate([[0], np.flatnonzero(change) + 1])
    ends = np.concatenate([starts[1:], [len(results)]])
    with_level = "level" in results.names
    return [
        (int(point[a]), float(level[a]) if with_level else None, str(controller[a]),
         np.arange(a, b))
        for a, b in zip(starts, ends, strict=True)
    ]  # fmt: skip


def _axis_columns(sweep: Sweep, results: RunTable, row: int) -> dict[str, Any]:
    return {a.name: results[a.name][row].item() for a in sweep.axes}


def cell_statistics(sweep: Sweep, results: RunTable) -> RunTable:
    """One row per (point, level, controller): n, collisions, rates and means with CIs."""
    columns: dict[str, list[Any]] = {}
    metrics = headline_metrics(sweep)
    for point, level, controller, rows in _cells(sweep, results):
        record: dict[str, Any] = {"point": point, **_axis_columns(sweep, results, rows[0])}
        if level is not None:
            record["level"] = level
        record |= {"controller": controller, "n": len(rows)}
        for metric in metrics:
            values = results[metric.column][rows]
            if metric.key == "collision_rate":
                hits = int(np.count_nonzero(values))
                interval = wilson_interval(hits, len(rows))
                record |= {"collisions": hits, "collision_rate": hits / len(rows)}
                record |= {
                    "collision_rate_low": interval.low,
                    "collision_rate_high": interval.high,
                }
            else:
                stats = summarize(values.astype(np.float64), seed=sweep.seed)
                record |= {f"{metric.key}_mean": stats.mean, f"{metric.key}_std": stats.std}
                record |= {f"{metric.key}_low": stats.ci.low, f"{metric.key}_high": stats.ci.high}
        for name, value in record.items():
            columns.setdefault(name, []).append(value)
    return RunTable(columns)


def paired_differences(sweep: Sweep, results: RunTable) -> RunTable | None:
    """One row per (point, level): mean and 95 % bootstrap CI of ``A - B`` per metric,
    runs paired by epoch (``[report] compare = [A, B]``)."""
    if sweep.report.compare is None:
        return None
    first, second = sweep.report.compare
    by_cell = {(p, lv, c): rows for p, lv, c, rows in _cells(sweep, results)}
    columns: dict[str, list[Any]] = {}
    for (point, level, controller), rows_a in by_cell.items():
        if controller != first or (point, level, second) not in by_cell:
            continue
        rows_b = by_cell[(point, level, second)]
        if not np.array_equal(results["epoch"][rows_a], results["epoch"][rows_b]):
            continue  # pragma: no cover - every controller runs every epoch
        record: dict[str, Any] = {"point": point, **_axis_columns(sweep, results, rows_a[0])}
        if level is not None:
            record["level"] = level
        record |= {"compare": f"{first} - {second}", "n": len(rows_a)}
        for metric in headline_metrics(sweep):
            a = results[metric.column][rows_a].astype(np.float64)
            b = results[metric.column][rows_b].astype(np.float64)
            difference = a - b
            interval = bootstrap_mean_ci(difference, seed=sweep.seed)
            record |= {f"{metric.key}_diff": float(np.mean(difference))}
            record |= {f"{metric.key}_low": interval.low, f"{metric.key}_high": interval.high}
        for name, value in record.items():
            columns.setdefault(name, []).append(value)
    return RunTable(columns) if columns else None


# ---------------------------------------------------------------------------- figures


def _dimension(sweep: Sweep, name: str) -> Axis:
    return next(a for a in sweep.dimensions if a.name == name)


def _number(value: float, sign: str = "") -> str:
    """A cell's number: integers above 10, two significant digits below."""
    if abs(value) >= 9.95:
        return f"{value:{sign}.0f}"
    return f"{value:{sign}.2g}"


def _tick(value: Any) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _slices(sweep: Sweep, exclude: tuple[str, ...]) -> list[dict[str, Any]]:
    """Every combination of the values of the dimensions not in ``exclude``."""
    rest = [a for a in sweep.dimensions if a.name not in exclude]
    return [
        dict(zip([a.name for a in rest], values, strict=True))
        for values in itertools.product(*(a.values for a in rest))
    ]


def _select(table: RunTable, where: dict[str, Any]) -> np.ndarray:
    mask = np.ones(len(table), dtype=bool)
    for name, value in where.items():
        mask &= table[name] == value
    return mask


def _grid(table: RunTable, column: str, rows: Axis, cols: Axis, mask: np.ndarray):
    grid = np.full((len(rows.values), len(cols.values)), np.nan)
    for i, r in enumerate(rows.values):
        for j, c in enumerate(cols.values):
            hit = mask & (table[rows.name] == r) & (table[cols.name] == c)
            if hit.any():
                grid[i, j] = float(table[column][hit][0])
    return grid


def _slice_title(where: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {_tick(v)}" for k, v in where.items())


def _save(fig: Any, figure_dir: Path, stem: str) -> list[Path]:
    """PNG and SVG (the layout is computed once, for the PNG; SVG text stays text)."""
    import matplotlib

    paths = []
    for suffix in ("png", "svg"):
        path = figure_dir / f"{stem}.{suffix}"
        with matplotlib.rc_context({"svg.fonttype": "none"}):
            atomic_write(path, lambda temporary, s=suffix: fig.savefig(temporary, format=s))
        fig.set_layout_engine("none")
        paths.append(path)
    return paths


def _annotate(
    ax: Any, grid: np.ndarray, text: Any, dark: np.ndarray, bold: np.ndarray | None = None
) -> None:
    """Write ``text(i, j)`` in every finite cell (white on ``dark`` cells); small grids."""
    if grid.size > 150:
        return
    for (i, j), value in np.ndenumerate(grid):
        if np.isfinite(value):
            weight = "bold" if bold is not None and bold[i, j] else "normal"
            ax.text(j, i, text(i, j), ha="center", va="center", fontsize=6.5, weight=weight,
                    color="white" if dark[i, j] else "black")  # fmt: skip


def _heatmap_axes(ax: Any, rows: Axis, cols: Axis) -> None:
    ticks = [_tick(v) for v in cols.values]
    rotation = 45 if max(map(len, ticks)) * len(ticks) > 40 else 0
    ax.set_xticks(range(len(cols.values)), ticks, rotation=rotation)
    ax.set_yticks(range(len(rows.values)), [_tick(v) for v in rows.values])
    ax.set_xlabel(cols.label)
    ax.set_ylabel(rows.label)


def heatmap_figures(sweep: Sweep, stats: RunTable, figure_dir: Path) -> dict[str, list[Path]]:
    """Per headline metric: one panel per controller (columns) and slice (rows)."""
    if sweep.report.heatmap is None:
        return {}
    plt = plotting.pyplot()
    rows_axis, cols_axis = (_dimension(sweep, n) for n in sweep.report.heatmap)
    slices = _slices(sweep, sweep.report.heatmap)
    written = {}
    for metric in headline_metrics(sweep):
        column = "collision_rate" if metric.key == "collision_rate" else f"{metric.key}_mean"
        grids = [
            [_grid(stats, column, rows_axis, cols_axis, _select(stats, where | {"controller": c}))
             for c in sweep.controllers]
            for where in slices
        ]  # fmt: skip
        values = np.array(grids)
        finite = values[np.isfinite(values)]
        low, high = (0.0, 1.0) if metric.key == "collision_rate" else (finite.min(), finite.max())
        width = 0.5 * len(cols_axis.values) + 1.6
        height = 0.38 * len(rows_axis.values) + 1.3
        fig, axes = plt.subplots(
            len(slices), len(sweep.controllers), squeeze=False, constrained_layout=True,
            figsize=(min(width * len(sweep.controllers) + 1, 16), min(height * len(slices), 22)),
        )  # fmt: skip
        for r, where in enumerate(slices):
            for c, controller in enumerate(sweep.controllers):
                ax, grid = axes[r][c], grids[r][c]
                cmap = "magma" if metric.key == "collision_rate" else "viridis"
                image = ax.imshow(
                    grid, origin="lower", aspect="auto", vmin=low, vmax=high, cmap=cmap
                )
                dark = grid < low + 0.5 * (high - low)
                _annotate(ax, grid, lambda i, j, g=grid: _number(g[i, j]), dark)
                _heatmap_axes(ax, rows_axis, cols_axis)
                ax.set_title(" | ".join(filter(None, [controller, _slice_title(where)])))
        unit = f" [{metric.unit}]" if metric.unit else ""
        fig.colorbar(image, ax=axes, shrink=0.8, label=f"{metric.label}{unit}")
        fig.suptitle(f"{sweep.name}: {metric.label} ({sweep.epochs} runs per cell)")
        written[f"heatmap_{metric.key}"] = _save(fig, figure_dir, f"heatmap_{metric.key}")
        plt.close(fig)
    return written


def difference_figures(
    sweep: Sweep, differences: RunTable | None, figure_dir: Path
) -> dict[str, list[Path]]:
    """Per headline metric: mean paired difference ``A - B``; bold where its 95 % CI
    excludes 0."""
    if differences is None or sweep.report.heatmap is None:
        return {}
    plt = plotting.pyplot()
    rows_axis, cols_axis = (_dimension(sweep, n) for n in sweep.report.heatmap)
    slices = _slices(sweep, sweep.report.heatmap)
    first, second = sweep.report.compare
    written = {}
    for metric in headline_metrics(sweep):
        fig, axes = plt.subplots(
            1, len(slices), squeeze=False, constrained_layout=True,
            figsize=(min((0.6 * len(cols_axis.values) + 2) * len(slices) + 1, 18),
                     0.45 * len(rows_axis.values) + 1.8),
        )  # fmt: skip
        grids = []
        for where in slices:
            mask = _select(differences, where)
            grid, low, high = (
                _grid(differences, f"{metric.key}_{part}", rows_axis, cols_axis, mask)
                for part in ("diff", "low", "high")
            )
            grids.append((grid, low, high))
        finite = np.concatenate([g[0][np.isfinite(g[0])] for g in grids])
        bound = float(np.max(np.abs(finite))) if finite.size else 1.0
        bound = bound or 1.0
        for k, (where, (grid, low, high)) in enumerate(zip(slices, grids, strict=True)):
            ax = axes[0][k]
            image = ax.imshow(
                grid, origin="lower", aspect="auto", cmap="RdBu_r", vmin=-bound, vmax=bound
            )

            def text(i: int, j: int, g=grid, lo=low, hi=high) -> str:
                mean, low_, high_ = (_number(v[i, j], "+") for v in (g, lo, hi))
                return f"{mean}\n[{low_}, {high_}]"

            significant = (low > 0) | (high < 0)
            _annotate(ax, grid, text, np.abs(grid) > 0.6 * bound, significant)
            _heatmap_axes(ax, rows_axis, cols_axis)
            ax.set_title(_slice_title(where))
        unit = f" [{metric.unit}]" if metric.unit else ""
        fig.colorbar(image, ax=axes, shrink=0.8, label=f"difference of {metric.label}{unit}")
        fig.suptitle(
            f"{sweep.name}: {metric.label}, {first} - {second}\n"
            "mean of paired runs [95 % CI]; bold: the interval excludes 0"
        )
        stem = f"difference_{metric.key}"
        written[stem] = _save(fig, figure_dir, stem)
        plt.close(fig)
    return written


def line_figures(sweep: Sweep, stats: RunTable, figure_dir: Path) -> dict[str, list[Path]]:
    """Every headline metric (columns) along the ``[report] line`` axis, with 95 %
    intervals: one curve per controller (colour) and value of a second axis (shade: the
    heatmap's other axis, or the next one); one row of panels per value of the others."""
    metrics = headline_metrics(sweep)
    if not metrics:
        return {}
    plt = plotting.pyplot()
    axis = _dimension(sweep, sweep.report.line)
    others = [a.name for a in sweep.dimensions if a.name != axis.name]
    pair = [n for n in (sweep.report.heatmap or ()) if n != axis.name]
    series = (pair or others or [None])[0]
    series_values = (
        [{}]
        if series is None
        else _slices(sweep, (*[n for n in others if n != series], axis.name))
    )
    rows = _slices(sweep, (axis.name, *(() if series is None else (series,))))
    colours = [plotting.BLUE, plotting.VERMILLION, plotting.GREEN, plotting.REDDISH_PURPLE,
               plotting.ORANGE, plotting.GREY]  # fmt: skip
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in axis.values)
    x = np.array(axis.values, dtype=float) if numeric else np.arange(len(axis.values))
    fig, axes = plt.subplots(
        len(rows), len(metrics), squeeze=False, constrained_layout=True,
        figsize=(3.3 * len(metrics) + 0.4, 2.6 * len(rows) + 0.9),
    )  # fmt: skip
    for r, where in enumerate(rows):
        for m, metric in enumerate(metrics):
            ax = axes[r][m]
            column = "collision_rate" if metric.key == "collision_rate" else f"{metric.key}_mean"
            for c, controller in enumerate(sweep.controllers):
                for k, value in enumerate(series_values):
                    mask = _select(stats, where | value | {"controller": controller})
                    found = [np.flatnonzero(mask & (stats[axis.name] == v)) for v in axis.values]
                    have = [i for i, hit in enumerate(found) if hit.size]
                    pick = [found[i][0] for i in have]
                    y = stats[column][pick].astype(float)
                    lo = stats[f"{metric.key}_low"][pick].astype(float)
                    hi = stats[f"{metric.key}_high"][pick].astype(float)
                    shade = 1.0 - 0.7 * k / max(len(series_values) - 1, 1)
                    colour = colours[c % len(colours)]
                    ax.plot(x[have], y, "o-", ms=2.5, lw=1.2, color=colour, alpha=shade)
                    ax.fill_between(x[have], lo, hi, color=colour, alpha=0.1 * shade, lw=0)
            if axis.log:
                ax.set_xscale("log")
            if not numeric:
                ax.set_xticks(x, [_tick(v) for v in axis.values])
            unit = f" [{metric.unit}]" if metric.unit else ""
            ax.set_xlabel(axis.label)
            ax.set_ylabel(f"{metric.label}{unit}")
            if where:
                ax.set_title(_slice_title(where), fontsize=8)
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=colours[c % len(colours)], marker="o", ms=3, label=controller)
        for c, controller in enumerate(sweep.controllers)
    ]
    if len(series_values) > 1:
        handles += [
            Line2D(
                [],
                [],
                color="black",
                alpha=1.0 - 0.7 * k / (len(series_values) - 1),
                label=_slice_title(value),
            )
            for k, value in enumerate(series_values)
        ]
    fig.legend(handles=handles, loc="outside lower center", fontsize=7, ncols=min(len(handles), 6))
    fig.suptitle(f"{sweep.name}: along {axis.name} (mean, 95 % CI)")
    stem = f"lines_{_stem(axis.name)}"
    written = {stem: _save(fig, figure_dir, stem)}
    plt.close(fig)
    return written


def _stem(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name).strip("_")


# ---------------------------------------------------------------------------- report.md


def _versions() -> str:
    names = ("numpy", "dask", "distributed", "pyarrow", "mujoco", "matplotlib")
    found = []
    for name in names:
        try:
            found.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            pass
    return ", ".join(
        [f"passive-avoid {__version__}", f"Python {platform.python_version()}", *found]
    )


def _cell_text(record: dict[str, Any], metric: Metric) -> str:
    if metric.key == "collision_rate":
        return (
            f"{record['collisions']}/{record['n']} ({100 * record['collision_rate']:.0f} %, "
            f"{100 * record['collision_rate_low']:.0f}-{100 * record['collision_rate_high']:.0f})"
        )
    scale = 1000.0 if metric.unit == "m" else 1.0  # m -> mm
    mean, low, high = (record[f"{metric.key}_{p}"] * scale for p in ("mean", "low", "high"))
    return f"{mean:+.1f} [{low:+.1f}, {high:+.1f}]"


def write_report(
    sweep: Sweep,
    results: RunTable,
    records: list[dict[str, Any]],
    out: Path,
    *,
    command: str = "",
    elapsed: float = 0.0,
    workers: int = 0,
) -> dict[str, Path]:
    """Write ``report.md``, ``summary.csv``, ``differences.csv`` and the figures."""
    figure_dir = out / "figures"
    figure_dir.mkdir(parents=True, exist_ok=True)
    stats = cell_statistics(sweep, results)
    differences = paired_differences(sweep, results)
    files: dict[str, Path] = {"summary": out / "summary.csv"}
    atomic_write(files["summary"], stats.to_csv)
    if differences is not None:
        files["differences"] = out / "differences.csv"
        atomic_write(files["differences"], differences.to_csv)
    figures = heatmap_figures(sweep, stats, figure_dir)
    figures |= difference_figures(sweep, differences, figure_dir)
    figures |= line_figures(sweep, stats, figure_dir)
    compute = sum(r.get("elapsed", 0.0) for r in records)
    lines = [
        f"# Sweep `{sweep.name}`: {sweep.title}",
        "",
        sweep.description.strip(),
        "",
        f"- command: `{command}`" if command else "- command: (API call)",
        f"- sweep file: `{sweep.source}`",
        f"- base scene: `{sweep.scene.name}` (`{sweep.scene.source}`), {sweep.kind}",
        f"- points: {len(sweep.points)} ({' x '.join(str(len(a.values)) for a in sweep.axes)}), "
        f"{sweep.epochs} epochs per point and controller, {sweep.block} per task: "
        f"{sweep.tasks_count} tasks, {len(results)} rows",
        f"- controllers: {', '.join(sweep.controllers)}; metrics: {', '.join(sweep.metrics)}",
        f"- seeds: base seed {sweep.seed}; the task of point p, block b uses the first 32-bit "
        f"word of `numpy.random.SeedSequence([{sweep.seed}, p, b])` (column `seed`), the same "
        "for every controller of the task",
        f"- compute: {compute:.1f} s in the tasks; this run {elapsed:.1f} s wall"
        + (f" on {workers} workers" if workers else " (every task was already done)"),
        f"- versions: {_versions()}",
        f"- written: {datetime.now(UTC).strftime('%Y-%m-%d %H:%M UTC')}; fingerprint "
        f"`{sweep.fingerprint[:16]}`",
        "",
        "## Axes",
        "",
        "| name | scene paths | values |",
        "|---|---|---|",
    ]
    for axis in sweep.dimensions:
        paths = ", ".join(f"`{p}`" for p in axis.paths) or "the scene's noise levels"
        lines.append(table_row([axis.name, paths, ", ".join(_tick(v) for v in axis.values)]))
    if sweep.fixed:
        lines += ["", "Fixed for every point:", ""]
        lines += [f"- `{path}` = `{value!r}`" for path, value in sweep.fixed.items()]
    lines += ["", "## Figures", ""]
    for stem, paths in figures.items():
        png = paths[0].relative_to(out)
        lines += [
            f"![{stem}]({png.as_posix()})",
            "",
            f"(vector: `{paths[1].relative_to(out)}`)",
            "",
        ]
    if differences is not None:
        first, second = sweep.report.compare
        lines += [
            f"Difference maps: `{first}` minus `{second}`, runs paired by epoch (the same "
            "seed, so the same noise or push draw), mean with the 95 % bootstrap interval of "
            "the mean paired difference; bold cells exclude 0. Rows in `differences.csv`.",
            "",
        ]
    metrics = headline_metrics(sweep)
    if metrics:
        lines += [
            "## Cells",
            "",
            "Collision rate: collisions/runs (%, 95 % Wilson interval); means with their 95 % "
            "bootstrap intervals. Every row is in `summary.csv`.",
            "",
        ]
        names = [a.name for a in sweep.dimensions]
        units = {"collision_rate": "", "min_distance": " [mm]", "max_force": " [N]",
                 "final_distance": " [mm]"}  # fmt: skip
        header = [*names, "controller", *(m.label + units[m.key] for m in metrics)]
        lines += [table_row(header), "|" + "---|" * len(header)]
        for record in stats.rows():
            cells = [_tick(record[n]) for n in names]
            cells += [record["controller"], *(_cell_text(record, m) for m in metrics)]
            lines.append(table_row(cells))
    lines += [
        "",
        "## Files",
        "",
        "- `results.parquet`, `results.csv`: one row per (point, level, controller, epoch)",
        "- `summary.csv`, `differences.csv`: the statistics above",
        "- `tasks/*.parquet`: one file per finished task (seed, compute time, worker in "
        "its metadata); `sweep.json`: the definition and its fingerprint",
        "",
    ]
    text = "\n".join(lines)
    files["report"] = out / "report.md"
    atomic_write(files["report"], lambda path: path.write_text(text, encoding="utf-8"))
    for stem, paths in figures.items():
        files[stem] = paths[0]
    return files
