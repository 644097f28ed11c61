"""The compiled fast path against a plain-NumPy evaluation of the paper's equations.

The reference below is written from the equations, point by point, with explicit bases.
It shares no code with the library: it imports nothing from passive_avoid, reads none of
its objects' attributes, and builds its geometry from the raw parameters the test draws
(the library objects are built from the same parameters only to be tested). Relative
error must stay below 1e-9.

Equations: eq:distance_function (``Gamma = 1 + d / R0``; boxes with the exact Euclidean
distance to the margin-inflated box, ellipsoids with the ray distance), eq:modulated_ds
and eq:eigenvalues (with the tail-effect reading), the multi-obstacle combination in
direction space, eq:averaged_normal, eq:weight_function, eq:velocity_damping,
eq:obstacle_damping_values / eq:leaving_compliance and eq:damping_summation (with the
library's documented readings of ``w_p``, ``s^s`` and the zero-speed blend, see
docs/paper-mapping.md).
"""

from __future__ import annotations

import numpy as np
import pytest

# the functions under test, built from the test's raw parameters
from passive_avoid import (
    ConstantVelocity,
    Cuboid,
    Ellipsoid,
    ModulationAvoider,
    ObstacleAwareController,
    ObstacleSet,
)

S_OBSTACLE, S_FOLLOW, S_COMPLIANT, GAMMA_CRITICAL, SPEED_CRITICAL = 200.0, 100.0, 20.0, 3.0, 0.05


# -- plain NumPy helpers -----------------------------------------------------------------


def rotation(rng: np.random.Generator, n: int) -> np.ndarray:
    """A random rotation matrix (QR of a Gaussian matrix, determinant +1)."""
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def basis(first: np.ndarray, second: np.ndarray | None = None) -> np.ndarray:
    """Columns q_1 = first / |first|, q_2 = the normalised part of ``second`` orthogonal to
    q_1 (when it exists), completed by Gram-Schmidt on the standard basis."""
    n = first.shape[0]
    columns = [unit(first)]
    candidates = ([second] if second is not None else []) + list(np.eye(n))
    for v in candidates:
        w = v - sum((v @ q) * q for q in columns)
        if np.linalg.norm(w) > 1e-8 and len(columns) < n:
            columns.append(unit(w))
    return np.column_stack(columns)


# -- the scene: raw parameters -------------------------------------------------------------


def draw_scene(rng: np.random.Generator, n: int) -> list[dict]:
    """Four obstacles as dictionaries of raw parameters: two boxes, two ellipsoids."""
    scene = []
    for index in range(4):
        common = dict(
            center=rng.uniform(-4, 4, n),
            rotation=rotation(rng, n),
            margin=float(rng.uniform(0, 0.2)),
            r0=float(rng.uniform(0.5, 2)),
        )
        if index % 2:
            scene.append(dict(common, kind="box", half=rng.uniform(0.4, 1.5, n) / 2))
        else:
            scene.append(dict(common, kind="ellipsoid", semi=rng.uniform(0.3, 1.0, n)))
    return scene


def build(scene: list[dict]) -> ObstacleSet:
    """The library's obstacles from the same parameters (the objects under test)."""
    obstacles = []
    for o in scene:
        common = dict(rotation=o["rotation"], margin=o["margin"], distance_scaling=o["r0"])
        if o["kind"] == "box":
            obstacles.append(Cuboid(o["center"], 2 * o["half"], **common))
        else:
            obstacles.append(Ellipsoid(o["center"], o["semi"], **common))
    return ObstacleSet(obstacles)


# -- the reference -----------------------------------------------------------------------


def geometry(o: dict, x: np.ndarray) -> tuple[float, np.ndarray, float]:
    """Gamma, the unit outward normal (grad Gamma / |grad Gamma|, world frame) and the
    distance outside the inflated surface (ray distance for ellipsoids) of one obstacle
    at a point outside it."""
    local = o["rotation"].T @ (x - o["center"])
    if o["kind"] == "box":
        # signed distance to the box rounded by the margin (Minkowski sum with a ball)
        excess = np.abs(local) - o["half"]
        outside = np.linalg.norm(np.maximum(excess, 0.0))
        distance = outside + min(float(np.max(excess)), 0.0) - o["margin"]
        nearest = np.clip(local, -o["half"], o["half"])
        offset = local - nearest
        normal = unit(offset) if np.any(offset) else np.zeros_like(offset)  # (inside: unused)
        return 1.0 + distance / o["r0"], o["rotation"] @ normal, distance
    # ellipsoid, ray distance: Gamma = 1 + (|q| - rho(q)) / R0, rho = |q| / |q / a|
    a = o["semi"] + o["margin"]
    size, scaled = np.linalg.norm(local), np.linalg.norm(local / a)
    distance = size - size / scaled
    gradient = (local / size) * (1.0 - 1.0 / scaled) + size * (local / a**2) / scaled**3
    return 1.0 + distance / o["r0"], o["rotation"] @ unit(gradient), distance


def modulated_velocity(scene: list[dict], x: np.ndarray, f_b: np.ndarray) -> np.ndarray:
    """eq:modulated_ds per obstacle with E = [r, tangents], combined in direction space."""
    parts = [geometry(o, x) for o in scene]
    velocities = []
    for o, (gamma, normal, _) in zip(scene, parts, strict=True):
        r = unit(x - o["center"])  # reference point at the centre
        tangents = basis(normal)[:, 1:]
        E = np.column_stack([r, tangents])
        c = np.linalg.solve(E, f_b)
        eigenvalues = np.full(len(x), 1 + 1 / gamma)
        eigenvalues[0] = 1.0 if c[0] > 0 else 1 - 1 / gamma  # tail effect: no braking
        velocities.append(E @ (eigenvalues * c))
    gammas = np.array([g for g, _, _ in parts])
    weights = 1 / (gammas - 1)
    weights /= weights.sum()
    b = unit(f_b)
    tangent = np.zeros(len(x))
    for weight, f_o in zip(weights, velocities, strict=True):
        k = unit(f_o)
        perp = k - (k @ b) * b
        tangent += weight * np.arctan2(np.linalg.norm(perp), k @ b) * unit(perp)
    angle = np.linalg.norm(tangent)
    direction = np.cos(angle) * b + np.sin(angle) * tangent / angle
    magnitude = sum(w * np.linalg.norm(f_o) for w, f_o in zip(weights, velocities, strict=True))
    return magnitude * direction


def damping_matrix(scene: list[dict], x: np.ndarray, xdot: np.ndarray, f: np.ndarray):
    """D of eq:damping_summation from the equations with explicit bases."""
    n = x.shape[0]
    parts = [geometry(o, x) for o in scene]
    gammas = np.array([g for g, _, _ in parts])
    normals = np.array([normal for _, normal, _ in parts])
    weights = 1 / (gammas - 1)
    averaged = (weights / weights.sum()) @ normals  # eq:averaged_normal
    gamma = gammas.min()
    speed = np.linalg.norm(f)
    s_c = S_COMPLIANT + max(0.0, 1 - speed / SPEED_CRITICAL) * (S_FOLLOW - S_COMPLIANT)
    d_gamma = np.clip((GAMMA_CRITICAL - gamma) / (GAMMA_CRITICAL - 1), 0.0, 1.0)
    w = d_gamma * np.linalg.norm(averaged)  # eq:weight_function, with |n|
    w_p = d_gamma**2 * (1 - np.linalg.norm(averaged) ** 2)
    q_f = f / speed
    Q_f = basis(q_f)
    S_f = w_p * S_OBSTACLE + (1 - w_p) * np.array([S_FOLLOW] + [s_c] * (n - 1))
    D_f = Q_f @ np.diag(S_f) @ Q_f.T  # eq:velocity_damping
    if w == 0:
        return D_f
    q_1 = unit(averaged)
    p = q_1 @ q_f
    Q_o = basis(q_1, q_f)
    s_1 = S_OBSTACLE if (f - xdot) @ averaged > 0 else s_c  # eq:leaving_compliance
    S_o = np.array([s_1, abs(p) * s_c + (1 - abs(p)) * S_FOLLOW] + [s_c] * (n - 2))
    D_o = Q_o @ np.diag(S_o) @ Q_o.T  # eq:obstacle_damping_values
    return (1 - w) * D_f + w * D_o


# -- the tests ---------------------------------------------------------------------------


def outside(scene: list[dict], x: np.ndarray, clearance: float) -> bool:
    return all(geometry(o, x)[2] > clearance for o in scene)


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_fast_avoidance_and_force_match_the_reference(n, rng):
    scene = draw_scene(rng, n)
    obstacles = build(scene)
    f_b = rng.standard_normal(n)
    ds = ModulationAvoider(ConstantVelocity(f_b), obstacles)
    controller = ObstacleAwareController(
        obstacles, S_OBSTACLE, S_FOLLOW, S_COMPLIANT, GAMMA_CRITICAL, speed_critical=SPEED_CRITICAL
    )
    checked = near = 0
    for _ in range(400):
        x = rng.uniform(-6, 6, n)
        if not outside(scene, x, 0.05):
            continue  # outside every obstacle, away from the surfaces
        expected_f = modulated_velocity(scene, x, f_b)
        f = ds(x)
        np.testing.assert_allclose(f, expected_f, rtol=1e-9, atol=1e-9 * np.linalg.norm(f))
        xdot = rng.standard_normal(n)
        expected_force = damping_matrix(scene, x, xdot, f) @ (f - xdot)
        np.testing.assert_allclose(
            controller.force(x, xdot, f),
            expected_force,
            rtol=1e-9,
            atol=1e-9 * np.linalg.norm(expected_force),
        )
        checked += 1
        near += min(geometry(o, x)[0] for o in scene) < GAMMA_CRITICAL
    assert checked > 50
    assert near > 10  # the obstacle terms of D are exercised, not only the far field


def test_fast_geometry_matches_the_reference(rng):
    for n in (2, 3, 5):
        scene = draw_scene(rng, n)
        obstacles = build(scene)
        checked = 0
        for _ in range(200):
            x = rng.uniform(-6, 6, n)
            gamma, normal = obstacles.gamma(x), obstacles.normal(x)
            for k, o in enumerate(scene):
                expected_gamma, expected_normal, distance = geometry(o, x)
                if distance <= 0.01:
                    continue
                assert gamma[k] == pytest.approx(expected_gamma, rel=1e-12)
                np.testing.assert_allclose(normal[k], expected_normal, atol=1e-9)
                checked += 1
        assert checked > 400
