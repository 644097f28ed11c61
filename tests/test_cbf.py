"""The HOCBF safety filter (control/cbf.py)."""

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.control.cbf import CBFSafetyFilter, CBFStatus
from passive_avoid.exceptions import InvalidParameterError, ShapeError

pytest.importorskip("qpsolvers")

BOX = pa.ObstacleSet([pa.Cuboid([0.0, 0.0], [1.0, 1.0], margin=0.0)])
NOMINAL = pa.VelocityPreservingController(40.0, 5.0)


def cbf(**kwargs):
    options = dict(alpha1=10.0, alpha0=25.0)
    options.update(kwargs)
    return CBFSafetyFilter(NOMINAL, BOX, **options)


def test_far_away_the_nominal_force_is_unchanged(rng):
    x = rng.uniform(3.0, 5.0, (40, 2))
    v, f = rng.standard_normal((40, 2)), rng.standard_normal((40, 2))
    d = cbf().diagnostics(x, v, f)
    np.testing.assert_array_equal(d.force, NOMINAL.force(x, v, f))
    assert np.all(d.status == CBFStatus.NOMINAL) and d.solved == 0


def _solver(name: str):
    import qpsolvers

    missing = name not in qpsolvers.available_solvers
    return pytest.param(name, marks=pytest.mark.skipif(missing, reason=f"{name} not installed"))


@pytest.mark.parametrize("solver", [_solver(n) for n in ("clarabel", "osqp", "proxqp")])
def test_one_active_face_gives_the_closed_form_projection(solver):
    """Beside the face x = 0.5, h = x - 0.5, grad h = e_1, no curvature: the QP's answer is
    tau_nom projected onto a . tau >= b."""
    x, v, f = np.array([[0.7, 0.0]]), np.array([[-1.0, 0.0]]), np.array([[-1.0, 0.0]])
    d = cbf(solver=solver).diagnostics(x, v, f)
    b = -(10.0 * -1.0 + 25.0 * 0.2)
    tau_nom = NOMINAL.force(x, v, f)[0]
    expected = tau_nom + max(0.0, b - tau_nom[0]) * np.array([1.0, 0.0])
    np.testing.assert_allclose(d.force[0], expected, atol=1e-5)
    assert d.status[0] == CBFStatus.FILTERED
    assert d.residual[0, 0] >= -1e-6
    np.testing.assert_allclose(d.barrier[0], [0.2], atol=1e-9)
    np.testing.assert_allclose(d.barrier_rate[0], [-1.0], atol=1e-6)


def test_on_the_surface_moving_in_it_pushes_out():
    x, v, f = np.array([[0.5, 0.1]]), np.array([[-0.5, 0.0]]), np.array([[-1.0, 0.0]])
    d = cbf().diagnostics(x, v, f)
    assert d.status[0] == CBFStatus.FILTERED
    np.testing.assert_allclose(d.force[0, 0], 10.0 * 0.5, atol=1e-5)  # hddot = -a1 hdot


def test_curvature_term_of_a_round_obstacle():
    """Circle of radius 1: h = |x| - 1, xdot^T Hess(h) xdot = |xdot_tangential|^2 / |x|."""
    circle = pa.ObstacleSet([pa.Ellipsoid([0.0, 0.0], [1.0, 1.0])])
    f = CBFSafetyFilter(NOMINAL, circle, alpha1=1.0, alpha0=1.0)
    h, grad, curvature = f.barriers(np.array([[2.0, 0.0]]), np.array([[0.3, 1.5]]))
    np.testing.assert_allclose(h, [[1.0]], atol=1e-9)
    np.testing.assert_allclose(grad[0, 0], [1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(curvature, [[1.5**2 / 2.0]], rtol=1e-4)


def test_zero_velocity_gives_finite_forces():
    d = cbf().diagnostics([[0.6, 0.0]], [[0.0, 0.0]], [[-1.0, 0.0]])
    assert np.all(np.isfinite(d.force)) and d.status[0] in (CBFStatus.NOMINAL, CBFStatus.FILTERED)
    assert d.residual[0, 0] >= -1e-6


def test_infeasible_under_the_force_bound_is_relaxed_with_a_slack():
    x, v, f = np.array([[0.6, 0.0]]), np.array([[-3.0, 0.0]]), np.array([[-1.0, 0.0]])
    d = cbf(max_force=5.0).diagnostics(x, v, f)
    assert d.status[0] == CBFStatus.RELAXED and d.slack[0] > 0
    np.testing.assert_allclose(d.force[0, 0], 5.0, atol=1e-5)  # as hard as allowed
    assert np.all(np.abs(d.force) <= 5.0 + 1e-6)


def test_a_failing_solver_returns_the_clipped_nominal_force(monkeypatch):
    import qpsolvers

    class Failed:
        found, x = False, None

    monkeypatch.setattr(qpsolvers, "solve_problem", lambda *a, **k: Failed())
    x, v, f = np.array([[0.6, 0.0]]), np.array([[-3.0, 0.0]]), np.array([[-1.0, 0.0]])
    d = cbf(max_force=5.0).diagnostics(x, v, f)
    assert d.status[0] == CBFStatus.FAILED
    np.testing.assert_allclose(d.force, np.clip(d.nominal_force, -5.0, 5.0))


def test_batches_are_one_qp_and_agree_with_single_agents(rng):
    x = np.column_stack([rng.uniform(0.55, 0.9, 30), rng.uniform(-0.4, 0.4, 30)])
    v = np.column_stack([rng.uniform(-2, 0, 30), rng.standard_normal(30)])
    f = np.tile([-1.0, 0.0], (30, 1))
    filt = cbf()
    batch = filt.diagnostics(x, v, f)
    single = np.array([filt.force(x[i], v[i], f[i]) for i in range(30)])
    np.testing.assert_allclose(batch.force, single, atol=1e-5)
    assert batch.solved == np.count_nonzero(batch.status != CBFStatus.NOMINAL)


def test_reduces_collisions_in_a_closed_loop():
    x0, v0 = np.array([[2.0, 0.05]]), np.array([[-3.0, 0.0]])
    field = pa.ConstantVelocity([-1.0, 0.0])
    plant = pa.PointMass(1.0, 0.01)
    plain = pa.simulate(NOMINAL, field, plant, x0, v0, steps=200, obstacles=BOX)
    safe = pa.simulate(cbf(), field, plant, x0, v0, steps=200, obstacles=BOX)
    assert plain.distance.min() < 0 < safe.distance.min()


def test_bad_arguments_are_named():
    with pytest.raises(InvalidParameterError, match="nominal"):
        CBFSafetyFilter(object(), BOX, alpha1=1.0, alpha0=1.0)
    with pytest.raises(InvalidParameterError, match="solver"):
        cbf(solver="gurobi")
    with pytest.raises(InvalidParameterError, match="alpha0"):
        cbf(alpha0=0.0)
    with pytest.raises(ShapeError, match="mass"):
        cbf(mass=np.eye(3))


def test_the_library_does_not_import_the_solver_at_import_time():
    import subprocess
    import sys

    code = "import sys, passive_avoid; print('qpsolvers' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
