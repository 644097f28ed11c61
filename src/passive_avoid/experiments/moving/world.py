"""Obstacles that move on paths in a Panda scene: the person's arm and what the robot sees.

A shape table of a Panda scene with a ``motion`` is a mocap body in MuJoCo
(:func:`~..panda.trial.build_model`). :class:`MovingWorld` plays the scene:

* ``move(data)``: before each step it writes every such obstacle's pose at time ``t -
  offset`` into ``data.mocap_pos`` (the trial's ``offset`` shifts the whole path: the
  person reaches a little earlier or later in each trial);
* ``observe(data)``: after ``mj_step1`` it refreshes the obstacle sets the controllers read
  from MuJoCo (:meth:`~passive_avoid.obstacles.ObstacleSet.update_from_mujoco`: poses,
  and the mocap velocities as the backward differences of the poses, as a motion-capture
  tracker gives them). The controllers never see the path;
* ``distances(x)``: the distances of the TCP's positions to the obstacle cores where they
  were at each step (the TCP's distance of the table).

The tracked sets are :meth:`~passive_avoid.obstacles.ObstacleSet.from_mujoco` of the
scene's obstacle geoms, with one margin and ``R0`` (the scene's obstacles must share them)
for the TCP, and ``[whole_arm]``'s for the body spheres.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...exceptions import InvalidParameterError
from ...obstacles import ObstacleSet
from ..panda.trial import OBSTACLE_NAME
from ..scenes import PandaScene

#: Half-width of the uniform per-trial shift of the obstacles' paths in time [s].
TIME_JITTER = 0.1


def has_moving_obstacles(scene: PandaScene) -> bool:
    """Whether a shape table of the scene has a ``motion``."""
    return any("motion" in table.data for table in scene.obstacles)


def _uniform(scene: PandaScene, key: str, default: float) -> float:
    values = {float(table.data.get(key, default)) for table in scene.obstacles}
    if len(values) != 1:
        raise InvalidParameterError(
            f"{scene.source}: obstacles: a scene whose obstacles move is tracked from MuJoCo "
            f"with one {key} for all of its obstacles, got {sorted(values)}"
        )
    return values.pop()


class MovingWorld:
    """The moving obstacles of ``scene`` in the MuJoCo model of ``arm`` (module docstring).

    Args:
        scene: A Panda scene with at least one obstacle on a path (shape tables only).
        arm: The :class:`~passive_avoid.robots.panda.PandaArm` of ``build_model(scene)``.
        seed: Seed of the per-trial time shifts (:meth:`start`).
        time_jitter: Half-width of the uniform time shift [s].
    """

    def __init__(
        self, scene: PandaScene, arm: Any, seed: int = 0, time_jitter: float = TIME_JITTER
    ) -> None:
        if any(table.data.get("type") == "mjcf" for table in scene.obstacles):
            raise InvalidParameterError(
                f"{scene.source}: obstacles: moving obstacles are shape tables; 'mjcf' tables "
                "cannot be mixed with them"
            )
        self.scene, self.seed, self.time_jitter = scene, int(seed), float(time_jitter)
        self.cores = scene.build_obstacles(without_margin=True)
        self.moving = [i for i, o in enumerate(self.cores) if o.motion is not None]
        if not self.moving:
            raise InvalidParameterError(f"{scene.source}: obstacles: none has a 'motion'")
        model, data = arm.model, arm.data
        self.mocap = [
            int(model.body_mocapid[arm.body_id(OBSTACLE_NAME.format(i))]) for i in self.moving
        ]
        if min(self.mocap) < 0:  # pragma: no cover - build_model makes them mocap bodies
            raise InvalidParameterError("obstacles: moving obstacles must be mocap bodies")
        arm.forward()  # the geoms' poses (the model's own, at t = 0)
        names = [OBSTACLE_NAME.format(i) for i in range(len(self.cores))]
        margin = _uniform(scene, "margin", 0.0)
        scaling = _uniform(scene, "distance_scaling", 1.0)
        self.tracked = ObstacleSet.from_mujoco(
            model, data, geoms=names, margin=margin, distance_scaling=scaling
        )
        self.body = None
        if scene.whole_arm is not None:
            spec = scene.whole_arm
            self.body = ObstacleSet.from_mujoco(
                model, data, geoms=names, margin=spec.margin,
                distance_scaling=spec.distance_scaling,
            )  # fmt: skip
        self.offset = 0.0
        self.times = np.zeros(1)
        self.path = np.array([[self.cores[i].center for i in self.moving]])

    def start(self, index: int, times: np.ndarray) -> float:
        """Prepare trial ``index`` at the control times ``times`` [s] (``k dt``): its time
        shift ``U(-j, j)`` from ``default_rng([seed, index, 1])`` (the same for every
        condition), and the moving obstacles' centres at every step; returns the shift."""
        rng = np.random.default_rng([self.seed, int(index), 1])
        self.offset = float(self.time_jitter * rng.uniform(-1.0, 1.0))
        self.times = np.asarray(times, dtype=np.float64)
        self.path = np.stack(
            [self.cores[i].center_at(self.times - self.offset) for i in self.moving], axis=1
        )  # (T, M, 3)
        return self.offset

    def _step(self, time: float) -> int:
        k = round(time / self.times[1]) if self.times.size > 1 else 0
        return min(max(k, 0), self.times.size - 1)

    def move(self, data: Any) -> None:
        """Place the moving obstacles (mocap bodies) where they are at ``data.time``."""
        data.mocap_pos[self.mocap] = self.path[self._step(float(data.time))]

    def observe(self, data: Any) -> None:
        """Refresh the controllers' obstacle sets from MuJoCo (after ``mj_step1``)."""
        self.tracked.update_from_mujoco(data)
        if self.body is not None:
            self.body.update_from_mujoco(data)

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Signed distances of the points ``(T, 3)`` of the trial's steps to every obstacle
        core where it was at that step [m], ``(T, K)``. A path moves a core's centre only:
        the distance of ``x`` to the core moved by ``d`` is that of ``x - d`` to the core
        at its place at t = 0 (the cores' own set)."""
        points = np.asarray(points, dtype=np.float64)
        out = self.cores.distance(points)
        start = np.array([self.cores[i].center for i in self.moving])
        for column, index in enumerate(self.moving):
            shifted = points - (self.path[: len(points), column] - start[column])
            out[:, index] = self.cores.distance(shifted)[:, index]
        return out

    def controller_sets(self) -> dict[str, ObstacleSet | None]:
        """The keyword arguments of :func:`~..panda.trial.make_controller`."""
        return {"obstacles": self.tracked, "body_obstacles": self.body}


__all__ = ["TIME_JITTER", "MovingWorld", "has_moving_obstacles"]
