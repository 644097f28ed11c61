"""The robot-arm experiment (tab:evaluation_on_robot_arm): trials of the three conditions.

:func:`run_experiment` draws ``trials`` seeded randomisations (start offset, push time,
magnitude and direction), runs every condition on every draw (common random numbers:
trial ``i`` of each condition gets the same draw), summarises the metrics and, given an
output folder, writes the table, the JSON record and the figures. Obstacles that move on
paths are played on mocap bodies and tracked from MuJoCo
(:class:`~..moving.world.MovingWorld`; trial ``i`` shifts their paths in time by the same
amount in every condition). The conditions can run side by side in worker processes
(``workers``); every trial depends only on the scene, the seed and its index, so the
results do not depend on it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np

from ... import __version__
from ...exceptions import InvalidParameterError
from ...robots.panda.arm import PandaArm
from ..moving.world import MovingWorld, has_moving_obstacles
from ..scenes import PANDA_SCENE, PandaScene, load_scene
from ..workers import worker_count, worker_pool
from .metrics import summarize
from .push import draw_trials
from .results import PandaResults, Timing
from .trial import (
    TrialResult,
    build_model,
    make_controller,
    run_trial,
    start_configuration,
    trial_steps,
)

Progress = Callable[[str], None]


def _progress_line(result: TrialResult, trials: int) -> str:
    m = result.metrics
    reach = "never" if math.isnan(m.time_to_reach) else f"{m.time_to_reach:.2f} s"
    return (
        f"[panda] {result.condition:<21} trial {result.draw.index + 1:>2}/{trials}: closest "
        f"{1000 * m.table_distance:6.1f} mm, max force {m.max_force:5.1f} N, collision "
        f"{'yes' if m.collided else 'no '}, reached {reach} ({result.wall_time:.2f} s wall, "
        f"{result.real_time_factor:.0f}x real time)"
    )


def run_experiment(
    trials: int | None = None,
    seed: int | None = None,
    out_dir: Path | str | None = None,
    progress: Progress | None = print,
    *,
    scene: PandaScene | None = None,
    video: Path | str | None = None,
    rerun: Path | str | None = None,
    workers: int | Executor | None = 1,
) -> PandaResults:
    """Run the robot experiment and (optionally) write its outputs.

    Args:
        trials: Trials per condition (default: the scene file's ``[experiment] trials``).
        seed: Seed of the randomisation (default: the scene file's ``[experiment] seed``).
        out_dir: Folder for ``panda_table.md``, ``panda_table.txt``, ``panda_results.json``,
            ``panda_trajectories.png`` and ``panda_distance_force.png`` (with whole-arm
            conditions also ``panda_geom_distance.png`` and ``panda_closest_approach.png``;
            none if ``None``).
        progress: Called with one line per trial (``None``: silent); with workers, the
            lines of a condition come when it is done.
        scene: Parameters (default: the built-in scene ``panda``).
        video: Also render an MP4 of the first trial of the first four conditions (needs
            the ``[video]`` extra and an OpenGL context, e.g. ``MUJOCO_GL=egl``); a relative
            path is taken inside ``out_dir``.
        rerun: Also write a 3-D recording of the first trial of each condition (``.rrd``,
            needs the ``[viz]`` extra); a relative path is taken inside ``out_dir``.
        workers: ``1``: every condition in this process; an integer ``N > 1`` (or
            ``None``, one per core): the conditions in a pool of ``N`` worker processes
            started for this call; an :class:`~concurrent.futures.Executor` (e.g. from
            :func:`~..workers.worker_pool`, shared by several calls): the conditions run there.
    """
    scene = load_scene(PANDA_SCENE) if scene is None else scene
    trials = scene.experiment.trials if trials is None else int(trials)
    seed = scene.experiment.seed if seed is None else int(seed)
    if trials < 1:
        raise InvalidParameterError(f"trials: must be >= 1, got {trials}")
    if not isinstance(workers, Executor):
        workers = min(worker_count(workers), len(scene.conditions))
    if workers == 1:
        results = _run_conditions(scene, trials, seed, range(len(scene.conditions)), progress)
    elif isinstance(workers, Executor):
        results = _run_in(workers, scene, trials, seed, progress)
    else:
        with worker_pool(workers) as pool:
            results = _run_in(pool, scene, trials, seed, progress)
    output = panda_results(scene, seed, results)
    if out_dir is not None:
        from .report import write_outputs

        started = time.perf_counter()
        output.files.update(write_outputs(output, Path(out_dir)))
        if video is not None:
            from .video import render_video

            path = Path(video)
            if not path.is_absolute():
                path = Path(out_dir) / path
            output.files["video"] = render_video(output, path, progress=progress)
        if rerun is not None:
            from .recording import write_recording

            path = Path(rerun)
            if not path.is_absolute():
                path = Path(out_dir) / path
            output.files["rerun"] = write_recording(output, path, progress=progress)
        if progress is not None:
            progress(
                f"[panda] outputs written to {out_dir} ({time.perf_counter() - started:.1f} s)"
            )
    else:
        if video is not None:
            from .video import render_video

            output.files["video"] = render_video(output, Path(video), progress=progress)
        if rerun is not None:
            from .recording import write_recording

            output.files["rerun"] = write_recording(output, Path(rerun), progress=progress)
    return output


def _run_conditions(
    scene: PandaScene, trials: int, seed: int, indices: Any, progress: Progress | None
) -> list[TrialResult]:
    """Every trial of the conditions ``indices`` of the scene, in order."""
    arm = PandaArm(build_model(scene))
    draws = draw_trials(scene, trials, seed)
    starts = [start_configuration(arm, scene, draw.start) for draw in draws]
    world = None  # obstacles on paths: played on mocap bodies, tracked from MuJoCo
    if has_moving_obstacles(scene):
        world = MovingWorld(scene, arm, seed)
    results: list[TrialResult] = []
    for index in indices:
        condition = scene.conditions[index]
        sets = {} if world is None else world.controller_sets()
        controller = make_controller(scene, condition, **sets)
        for draw, q_start in zip(draws, starts, strict=True):
            if world is not None:
                world.start(draw.index, scene.timestep * np.arange(trial_steps(scene)))
            result = run_trial(scene, arm, controller, condition, draw, q_start, world)
            results.append(result)
            if progress is not None:
                progress(_progress_line(result, trials))
    return results


def panda_results(scene: PandaScene, seed: int, results: list[TrialResult]) -> PandaResults:
    """The :class:`PandaResults` of the trials (no outputs written yet)."""
    summaries = tuple(
        summarize(c.name, [r.metrics for r in results if r.condition == c.name])
        for c in scene.conditions
    )
    timing = Timing(
        steps=sum(r.steps for r in results),
        simulated_time=sum(r.steps for r in results) * scene.timestep,
        wall_time=sum(r.wall_time for r in results),
        controller_time=sum(r.controller_time for r in results),
    )
    return PandaResults(summaries, tuple(results), scene, seed, __version__, timing, {})


def submit_conditions(pool: Executor, scene: PandaScene, trials: int, seed: int) -> list[Any]:
    """The scene's conditions as tasks of ``pool``, one each, in the scene's order (futures of
    lists of :class:`~.trial.TrialResult`)."""
    return [
        pool.submit(_run_conditions, scene, trials, seed, (index,), None)
        for index in range(len(scene.conditions))
    ]


def _run_in(
    pool: Executor, scene: PandaScene, trials: int, seed: int, progress: Progress | None
) -> list[TrialResult]:
    """The conditions as tasks of ``pool``; the results in the scene's order."""
    futures = submit_conditions(pool, scene, trials, seed)
    results: list[TrialResult] = []
    for future in futures:
        done = future.result()
        results.extend(done)
        if progress is not None:
            for result in done:
                progress(_progress_line(result, trials))
    return results
