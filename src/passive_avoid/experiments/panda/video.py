"""MP4 of the first trial of each condition, side by side (``pip install "passive-avoid[video]"``).

Panels, left to right: the scene's first four conditions (paper scene: obstacle-aware,
robot tinted blue; velocity-preserving, vermillion; undisturbed, grey; whole-arm, bluish
green); a coloured band on top of each panel repeats the colour. The trials
are replayed from their logged joint positions (the simulation is not re-run); the push
is drawn as a purple arrow at the hand while it acts. Rendering needs an OpenGL context:
headless, set ``MUJOCO_GL=egl`` before MuJoCo is imported (done automatically on Linux
without a display, see :func:`._deps.require_mujoco`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ...exceptions import PassiveAvoidError
from ...robots.panda._deps import require_mujoco
from ...robots.panda.arm import PandaArm
from .results import PandaResults
from .trial import TrialResult, build_model

mujoco = require_mujoco()

TINTS = {
    "obstacle-aware": (0.0, 0.447, 0.698),
    "velocity-preserving": (0.835, 0.369, 0.0),
    "undisturbed": (0.5, 0.5, 0.5),
    "whole-arm": (0.0, 0.62, 0.451),
    "undisturbed-whole-arm": (0.337, 0.706, 0.914),
}
#: Panels of the MP4: the first conditions of the scene.
PANELS = 4
GREY = (0.5, 0.5, 0.5)
PUSH_RGBA = (0.8, 0.475, 0.655, 1.0)
BAND = 8  # px


class VideoUnavailableError(PassiveAvoidError, ImportError):
    """imageio/imageio-ffmpeg are missing, or no OpenGL context could be created."""


def _camera(settings):
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = settings.lookat
    camera.distance = settings.distance
    camera.azimuth, camera.elevation = settings.azimuth, settings.elevation
    return camera


def _push_arrow(renderer, hand: np.ndarray, force: np.ndarray) -> None:
    """Append an arrow along ``force`` that ends just short of the hand's centre of mass."""
    scene = renderer.scene
    if scene.ngeom >= scene.maxgeom:
        return
    geom = scene.geoms[scene.ngeom]
    rgba = np.array(PUSH_RGBA, dtype=np.float32)
    mujoco.mjv_initGeom(
        geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.eye(3).reshape(9), rgba
    )
    direction = force / np.linalg.norm(force)
    tail, head = hand - 0.32 * direction, hand - 0.05 * direction
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.02, tail, head)
    scene.ngeom += 1


def _panel(renderer, arm: PandaArm, trial: TrialResult, k: int, tint, option, camera, body):
    model, data = arm.model, arm.data
    rgba = model.geom_rgba
    rgba[arm.robot_geoms, :3] = 0.45 + 0.55 * np.asarray(tint)
    data.qpos[arm.qpos_index] = trial.log.qpos[k]
    if trial.log.mocap_pos is not None:  # obstacles on paths, where they were
        data.mocap_pos[:] = trial.log.mocap_pos[k]
    mujoco.mj_forward(model, data)
    renderer.update_scene(data, camera=camera, scene_option=option)
    push = trial.log.push_force[k]
    if np.any(push):
        _push_arrow(renderer, data.xipos[body].copy(), push)
    image = renderer.render().copy()
    image[:BAND] = (255 * np.asarray(tint)).astype(np.uint8)
    return image


def render_video(
    results: PandaResults,
    path: Path,
    *,
    progress: Callable[[str], None] | None = print,
) -> Path:
    """Write the MP4 (and ``<name>_frame.png``, the frame just after the push) to ``path``."""
    try:
        import imageio.v2 as imageio
    except ImportError as error:
        raise VideoUnavailableError(
            'the MP4 needs imageio and imageio-ffmpeg: pip install "passive-avoid[video]" '
            f"({error})"
        ) from error
    scene = results.scene
    settings = scene.video
    trials = [results.condition_trials(c.name)[0] for c in scene.conditions[:PANELS]]
    arm = PandaArm(build_model(scene))
    try:
        renderer = mujoco.Renderer(arm.model, height=settings.height, width=settings.width)
    except Exception as error:  # MuJoCo raises plain exceptions when no GL context exists
        raise VideoUnavailableError(
            f"cannot create an OpenGL context for rendering ({error}); headless, run with "
            "MUJOCO_GL=egl (needs libEGL) or MUJOCO_GL=osmesa"
        ) from error
    push_body = arm.body_id(scene.push.body)
    option = mujoco.MjvOption()
    option.geomgroup[:] = 1  # show group 1: the translucent margin box
    camera = _camera(settings)
    dt = scene.timestep
    every = max(1, round(1.0 / (settings.fps * dt)))
    indices = range(0, trials[0].steps, every)
    path.parent.mkdir(parents=True, exist_ok=True)
    still_time = scene.push.time + 0.5 * scene.push.duration + 0.15
    still_index = round(still_time / dt)
    still = None
    writer = imageio.get_writer(
        str(path), fps=settings.fps, codec="libx264", quality=7, macro_block_size=16
    )
    try:
        for count, k in enumerate(indices):
            frame = np.concatenate(
                [
                    _panel(
                        renderer,
                        arm,
                        trial,
                        k,
                        TINTS.get(trial.condition, GREY),
                        option,
                        camera,
                        push_body,
                    )
                    for trial in trials
                ],
                axis=1,
            )
            writer.append_data(frame)
            if still is None and k >= still_index:
                still = frame
            if progress is not None and count % (5 * settings.fps) == 0:
                progress(f"[panda] video: {k * dt:.1f} s of {trials[0].steps * dt:.1f} s")
    finally:
        writer.close()
        renderer.close()
    if still is not None:
        imageio.imwrite(str(path.with_name(path.stem + "_frame.png")), still)
    return path
