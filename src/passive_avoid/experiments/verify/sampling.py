"""Random states of a scene for the verification checks."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..scenes import Scene


class States(NamedTuple):
    """Sampled states: positions ``x``, velocities ``xdot``, desired velocities ``f``."""

    x: np.ndarray
    xdot: np.ndarray
    f: np.ndarray


def scene_box(scene: Scene, pad: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner of a box around the scene's starts, attractor, obstacles."""
    points = [np.array(scene.start.positions)]
    if scene.dynamics.attractor is not None:
        points.append(np.array([scene.dynamics.attractor]))
    for obstacle in scene.build_obstacles():
        extent = obstacle.bounding_radius
        points.append(np.array([obstacle.center - extent, obstacle.center + extent]))
    stacked = np.concatenate(points)
    return stacked.min(axis=0) - pad, stacked.max(axis=0) + pad


def sample_states(scene: Scene, field, count: int, rng: np.random.Generator) -> States:
    """``count`` states: uniform positions in :func:`scene_box` (a quarter of them on or
    inside obstacle surfaces), velocities up to twice the largest desired speed."""
    low, high = scene_box(scene)
    x = rng.uniform(low, high, (count, scene.dimension))
    obstacles = scene.build_obstacles()
    if len(obstacles):
        # pull a quarter of the points onto the surfaces (Gamma = 1) and into obstacles
        quarter = count // 4
        references = np.array([o.reference_point for o in obstacles])
        chosen = references[rng.integers(len(obstacles), size=quarter)]
        direction = x[:quarter] - chosen
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        for scale in np.linspace(0.0, 1.5, 16):  # march out along the ray to the surface
            candidate = chosen + scale * direction
            inside = obstacles.min_gamma(candidate) <= 1.0
            x[:quarter] = np.where(inside[:, None], candidate, x[:quarter])
    f = field(x)
    speed = max(float(np.max(np.linalg.norm(f, axis=-1))), 1e-3)
    direction = rng.standard_normal((count, scene.dimension))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    xdot = direction * rng.uniform(0.0, 2.0 * speed, (count, 1))
    xdot[: count // 10] = 0.0  # zero velocity
    return States(x, xdot, f)
