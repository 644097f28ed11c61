"""The authors' obstacle-aware damping (experiments/baselines.py)."""

import numpy as np
import pytest

import passive_avoid as pa
from helpers import random_scene
from passive_avoid.control.controller import AUTHORS, DAMPING
from passive_avoid.experiments.baselines import AuthorsObstacleAwareController
from passive_avoid.experiments.scenes import load_scene, with_values

S_O, S_F, S_C = 200.0, 100.0, 20.0


def authors_reference(controller, x, xdot, f):
    """The authors' D written out with explicit bases (slow, clear): their D_f and w, the
    shared D_o."""
    n = x.shape[0]
    s_o, s_f, s_c = controller.s_obstacle, controller.s_follow, controller.s_compliant
    speed = np.linalg.norm(f)
    v = max(0.0, 1 - speed / controller.speed_critical)
    s_cb = s_c + v * (s_f - s_c)
    q_f = f / speed if speed > 0 else np.zeros(n)
    geometry = controller.obstacles.evaluate(x)
    gammas, normals = geometry.gamma, geometry.normal
    inside = gammas <= 1
    weights = inside.astype(float) if inside.any() else 1 / (gammas - 1)
    normal = (weights / weights.sum()) @ normals
    d_gamma = np.clip(
        (controller.gamma_critical - gammas.min()) / (controller.gamma_critical - 1), 0, 1
    )
    w = d_gamma
    across = normal - (q_f @ normal) * q_f
    wt = min(1.0, across @ across + np.sqrt(d_gamma))
    lam = (1 - v) * (wt * s_c + (1 - wt) * s_o) + v * s_f
    Q_f = pa.orthonormal_basis(q_f if speed > 0 else np.eye(n)[0])
    D_f = Q_f @ np.diag([s_f if speed > 0 else lam] + [lam] * (n - 1)) @ Q_f.T
    q_1 = normal / np.linalg.norm(normal)
    p = q_1 @ q_f
    Q_o = pa.orthonormal_basis(q_1, q_f)
    s_1 = s_o if (f - xdot) @ normal > 0 else s_cb
    S_o = np.array([s_1, abs(p) * s_cb + (1 - abs(p)) * s_f] + [s_cb] * (n - 2))
    D_o = Q_o @ np.diag(S_o) @ Q_o.T
    return (1 - w) * D_f + w * D_o


@pytest.mark.parametrize("n", [2, 3, 5])
def test_damping_is_the_authors_formula(n, rng):
    scene = random_scene(rng, n, 4)
    controller = AuthorsObstacleAwareController(scene, S_O, S_F, S_C, 3.0, speed_critical=0.3)
    x = rng.uniform(-4, 4, (60, n))
    xdot = rng.standard_normal((60, n))
    f = rng.standard_normal((60, n)) * rng.uniform(0, 1, (60, 1))
    D = controller.damping(x, xdot, f)
    for p in range(60):
        np.testing.assert_allclose(
            D[p], authors_reference(controller, x[p], xdot[p], f[p]), rtol=1e-10, atol=1e-9
        )
    np.testing.assert_allclose(
        controller.force(x, xdot, f), np.einsum("pij,pj->pi", D, f - xdot), rtol=1e-10, atol=1e-9
    )
    eig = np.linalg.eigvalsh(D)
    assert np.all(eig > 0) and np.all(eig <= S_O * (1 + 1e-12))


def test_differs_from_ours_only_where_the_paper_mapping_says(rng):
    """Far from a single box, with f along the surface, both laws are the baseline; with f
    toward the box the authors' D is stiff (s_o) across f, ours compliant."""
    box = pa.ObstacleSet([pa.Cuboid([0.0, 0.0], [1.0, 1.0], margin=0.1)])
    ours = pa.ObstacleAwareController(box, S_O, S_F, S_C, 3.0)
    theirs = AuthorsObstacleAwareController(box, S_O, S_F, S_C, 3.0)
    x = np.array([[0.0, 30.0]])  # Gamma > Gamma_crit: dGamma = 0, n = (0, 1)
    along, toward = np.array([[1.0, 0.0]]), np.array([[0.0, -1.0]])
    zero = np.zeros((1, 2))
    np.testing.assert_allclose(theirs.damping(x, zero, along), ours.damping(x, zero, along))
    np.testing.assert_allclose(ours.damping(x, zero, toward)[0], np.diag([S_C, S_F]))
    np.testing.assert_allclose(theirs.damping(x, zero, toward)[0], np.diag([S_O, S_F]))
    diagnostics = theirs.diagnostics(x, zero, toward)
    assert diagnostics.passage_weight[0] == pytest.approx(1.0)  # weight of s_o across f
    np.testing.assert_allclose(diagnostics.velocity_damping[0], np.diag([S_O, S_F]))


def test_danger_weight_has_no_normal_factor():
    """In a symmetric passage (|n| = 0) ours switches the obstacle terms off (w = 0), the
    authors' keeps w = dGamma (their code returns NaN there; this class the finite limit)."""
    walls = pa.ObstacleSet([pa.Cuboid([0.0, 1.0], [4.0, 1.0]), pa.Cuboid([0.0, -1.0], [4.0, 1.0])])
    theirs = AuthorsObstacleAwareController(walls, S_O, S_F, S_C, 3.0)
    ours = pa.ObstacleAwareController(walls, S_O, S_F, S_C, 3.0)
    x, v, f = np.zeros((1, 2)), np.zeros((1, 2)), np.array([[1.0, 0.0]])
    d_theirs, d_ours = theirs.diagnostics(x, v, f), ours.diagnostics(x, v, f)
    gamma = d_theirs.min_gamma[0]
    assert d_ours.danger_weight[0] == 0.0
    assert d_theirs.danger_weight[0] == pytest.approx(min(1.0, (3.0 - gamma) / 2.0))
    assert np.all(np.isfinite(d_theirs.damping))


def test_compiled_form_selects_the_authors_law():
    box = pa.ObstacleSet([pa.Cuboid([0.0, 0.0], [1.0, 1.0])])
    assert AuthorsObstacleAwareController(box, S_O, S_F, S_C).compiled.kind == AUTHORS
    assert pa.ObstacleAwareController(box, S_O, S_F, S_C).compiled.kind == DAMPING
    assert AuthorsObstacleAwareController.law == AUTHORS
    assert "Authors" in repr(AuthorsObstacleAwareController(box, S_O, S_F, S_C))


class _PublicCalls:
    """The same controller seen only through ``force`` (simulate takes the general loop)."""

    def __init__(self, controller):
        self.inner = controller

    def force(self, x, xdot, f):
        return self.inner.force(x, xdot, f)


def _qualitative(integrator="trapezoid"):
    scene = with_values(load_scene("qualitative"), {"plant.integrator": integrator})
    obstacles = scene.build_obstacles()
    table = dict(scene.controller("obstacle_aware").table.data)
    table.pop("type")
    controller = AuthorsObstacleAwareController(obstacles, **table)
    forces = np.zeros((3, 2))
    for d in scene.disturbances:
        forces[d.start] += d.force
    return scene, obstacles, controller, [pa.Impulse(100, forces)]


def test_reproduces_the_authors_closed_loop_numbers():
    """Qualitative scene with the authors' trapezoid update: +0.232 / +0.113 / +0.412 m."""
    scene, obstacles, controller, impulses = _qualitative()
    run = pa.simulate(
        controller, scene.dynamics.build(obstacles), scene.build_plant(),
        np.array(scene.start.positions), steps=scene.plant.steps, impulses=impulses,
    )  # fmt: skip
    np.testing.assert_allclose(run.distance.min(axis=0), [0.232, 0.113, 0.412], atol=5e-4)


def test_fused_and_public_loops_agree():
    scene, obstacles, controller, impulses = _qualitative("euler")
    field, plant = scene.dynamics.build(obstacles), scene.build_plant()
    x0 = np.array(scene.start.positions)
    fused = pa.simulate(controller, field, plant, x0, steps=150, impulses=impulses)
    general = pa.simulate(_PublicCalls(controller), field, plant, x0, steps=150,
                          impulses=impulses, obstacles=obstacles)  # fmt: skip
    np.testing.assert_allclose(fused.position, general.position, rtol=0, atol=1e-12)
    ours = pa.simulate(
        pa.ObstacleAwareController(obstacles, S_O, S_F, S_C), field, plant, x0, steps=150,
        impulses=impulses,
    )  # fmt: skip
    assert np.max(np.abs(ours.position - fused.position)) > 1e-3  # a different law
