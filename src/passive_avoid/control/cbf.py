"""A second-order control-barrier-function (HOCBF) safety filter on a control force.

Beyond the paper: the field's other answer to safe control (CBF quadratic programs; e.g.
cbfpy, OSCBF), implemented here for a comparison with the passive obstacle-aware damping
(``docs/comparison.md``). For every obstacle ``o`` the barrier is its signed distance
``h_o(x)`` to the margin-inflated surface [m]; on ``M xddot = tau`` the filter solves, per
agent and control step,

    min_tau,s  |tau - tau_nom|^2 / 2 + rho s
    s.t.       hddot_o + a1 hdot_o + a0 h_o + s >= 0   for every obstacle o,
               s >= 0,   |tau_i| <= F (optional force bound, per axis),

with ``hdot = grad h . xdot`` and ``hddot = xdot^T Hess(h) xdot + grad h . M^-1 tau``
(``tau_nom`` the nominal controller's force). The constraint is linear in ``tau``. The
gradient and the curvature term ``xdot^T Hess(h) xdot`` come from central differences of
the obstacles' signed distance (steps ``1e-6`` m and ``1e-4`` m: one batched geometry
evaluation per step). The slack ``s`` (exact linear penalty ``rho``) keeps the QP feasible
when the force bound cannot satisfy the barrier; the status says so.

The filter does not see external forces (a push): it is a model-based filter of the
commanded force, and an unmodelled push is what the passive damping is designed for. It
also injects energy: ``xdot^T (tau - tau_nom) > 0`` whenever it accelerates the agent
away from a surface it approaches.

The QPs of all agents of a batch form one block-diagonal sparse QP, solved by one call of
a real QP solver through :mod:`qpsolvers` (optional dependency, ``pip install
"passive-avoid[compare]"``; imported on first use). Agents whose nominal force already
satisfies every constraint keep it exactly (it is the QP's optimum) and are not sent to the
solver. ``benchmarks/bench_cbf.py`` measures the solvers; Clarabel is the default.
"""

from __future__ import annotations

import time
from enum import IntEnum
from typing import Any, NamedTuple

import numpy as np

from .._validation import as_float_array, as_points, as_scalar, check_finite
from ..analysis.discrete import smallest_mass
from ..exceptions import InvalidParameterError, ShapeError
from ..obstacles import ObstacleSet

#: Steps of the central differences of the signed distance [m] (gradient, curvature).
GRADIENT_STEP = 1e-6
CURVATURE_STEP = 1e-4


class CBFStatus(IntEnum):
    """How the force of one agent was obtained."""

    #: The nominal force satisfies every constraint and bound: returned unchanged.
    NOMINAL = 0
    #: The QP changed the force; every barrier constraint holds without slack.
    FILTERED = 1
    #: The force bound cannot satisfy the barrier: solved with a positive slack.
    RELAXED = 2
    #: The solver failed: the nominal force, clipped to the force bound, is returned.
    FAILED = 3


class CBFDiagnostics(NamedTuple):
    """One filter step for a batch (shape ``(...)``; ``K`` obstacles).

    Attributes:
        force: Filtered force [N], ``(..., N)``.
        nominal_force: The nominal controller's force [N], ``(..., N)``.
        status: :class:`CBFStatus` codes, ``(...)`` int.
        slack: ``s`` [m/s^2] (0 unless relaxed), ``(...)``.
        barrier: ``h_o`` [m], ``(..., K)``.
        barrier_rate: ``hdot_o`` [m/s], ``(..., K)``.
        residual: ``hddot_o + a1 hdot_o + a0 h_o`` with the filtered force [m/s^2]
            (>= 0 where the constraint holds), ``(..., K)``.
        solve_time: Wall time of the QP solve of this step [s] (0 if none was needed).
        solved: Number of agents sent to the solver.
    """

    force: np.ndarray
    nominal_force: np.ndarray
    status: np.ndarray
    slack: np.ndarray
    barrier: np.ndarray
    barrier_rate: np.ndarray
    residual: np.ndarray
    solve_time: float
    solved: int


#: Solvers this filter accepts (qpsolvers names).
SOLVERS = ("clarabel", "osqp", "proxqp")


class CBFSafetyFilter:
    """HOCBF safety filter around a nominal controller (see the module docstring).

    Args:
        nominal: Any controller with ``force(x, xdot, f) -> (..., N)`` [N], e.g. a
            :class:`~passive_avoid.control.VelocityPreservingController`.
        obstacles: The obstacles; the barriers are their signed distances [m].
        alpha1, alpha0: Gains of ``hddot + a1 hdot + a0 h >= 0`` [1/s, 1/s^2], > 0
            (``a1 = 2 lambda``, ``a0 = lambda^2``: the barrier may decay no faster than a
            critically damped system of rate ``lambda``).
        mass: Plant mass ``M`` [kg], scalar or SPD ``(N, N)`` matrix.
        max_force: Optional bound on each force component ``|tau_i|`` [N].
        slack_weight: ``rho`` [N^2 s^2/m] of the linear slack penalty, > 0.
        solver: ``"clarabel"`` (default), ``"osqp"`` or ``"proxqp"``.
        tolerance: Constraint tolerance [m/s^2] of the screen and of the status.
    """

    def __init__(
        self,
        nominal: Any,
        obstacles: ObstacleSet,
        *,
        alpha1: float,
        alpha0: float,
        mass: Any = 1.0,
        max_force: float | None = None,
        slack_weight: float = 1e6,
        solver: str = "clarabel",
        tolerance: float = 1e-7,
    ) -> None:
        if not callable(getattr(nominal, "force", None)):
            raise InvalidParameterError(
                f"nominal: expected a controller with force(x, xdot, f), got "
                f"{type(nominal).__name__}"
            )
        if not isinstance(obstacles, ObstacleSet):
            raise InvalidParameterError(
                f"obstacles: expected an ObstacleSet, got {type(obstacles).__name__}"
            )
        self.nominal = nominal
        self.obstacles = obstacles
        self.alpha1 = as_scalar(alpha1, "alpha1", positive=True)
        self.alpha0 = as_scalar(alpha0, "alpha0", positive=True)
        m = as_float_array(mass, "mass")
        smallest_mass(m)
        n = obstacles.dimension
        if m.ndim and m.shape != (n, n):
            raise ShapeError(f"mass: expected a scalar or ({n}, {n}) matrix, got {m.shape}")
        self.mass = float(m) if m.ndim == 0 else np.array(m)
        self._inverse_mass = np.eye(n) / float(m) if m.ndim == 0 else np.linalg.inv(m)
        self.max_force = None if max_force is None else as_scalar(max_force, "max_force",
                                                                  positive=True)  # fmt: skip
        self.slack_weight = as_scalar(slack_weight, "slack_weight", positive=True)
        if solver not in SOLVERS:
            raise InvalidParameterError(f"solver: expected one of {SOLVERS}, got {solver!r}")
        self.solver = solver
        self.tolerance = as_scalar(tolerance, "tolerance", positive=True)

    @property
    def damping_values(self) -> tuple[float, ...] | None:
        """The nominal controller's damping values (for the discrete-time check)."""
        return getattr(self.nominal, "damping_values", None)

    def force(self, x: Any, xdot: Any, f: Any, geometry: Any = None) -> np.ndarray:
        """The filtered force [N], ``(..., N)`` (``geometry`` is accepted and unused)."""
        return self.diagnostics(x, xdot, f).force

    # -- the filter --------------------------------------------------------------------
    def barriers(self, x: Any, xdot: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``h (M, K)``, ``grad h (M, K, N)`` and ``xdot^T Hess(h) xdot (M, K)`` at
        flattened states."""
        xs = np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(-1, self._n))
        vs = np.asarray(xdot, dtype=np.float64).reshape(-1, self._n)
        m, n = xs.shape
        speed = np.linalg.norm(vs, axis=-1)
        direction = np.divide(vs, speed[:, None], out=np.zeros_like(vs), where=speed[:, None] > 0)
        offsets = [np.zeros((m, n))]
        for i in range(n):
            e = np.zeros(n)
            e[i] = GRADIENT_STEP
            offsets += [np.broadcast_to(e, (m, n)), np.broadcast_to(-e, (m, n))]
        offsets += [CURVATURE_STEP * direction, -CURVATURE_STEP * direction]
        points = np.concatenate([xs + o for o in offsets])
        distance = self.obstacles.evaluate(points, check=False).distance
        distance = distance.reshape(len(offsets), m, -1)
        h = distance[0]
        gradient = np.stack(
            [(distance[1 + 2 * i] - distance[2 + 2 * i]) / (2 * GRADIENT_STEP) for i in range(n)],
            axis=-1,
        )
        second = (distance[-2] - 2 * h + distance[-1]) / CURVATURE_STEP**2
        return h, gradient, second * (speed**2)[:, None]

    @property
    def _n(self) -> int:
        return self.obstacles.dimension

    def diagnostics(self, x: Any, xdot: Any, f: Any) -> CBFDiagnostics:
        """The filter step at a batch of states, with every intermediate term."""
        n = self._n
        xs = as_points(x, "x", n)
        vs = as_points(xdot, "xdot", n)
        fs = as_points(f, "f", n)
        for values, name in ((xs, "x"), (vs, "xdot"), (fs, "f")):
            check_finite(values, name)
        if not xs.shape == vs.shape == fs.shape:
            raise ShapeError(
                f"x, xdot, f: expected equal shapes, got {xs.shape}, {vs.shape}, {fs.shape}"
            )
        batch = xs.shape[:-1]
        nominal = np.asarray(self.nominal.force(xs, vs, fs), dtype=np.float64)
        if nominal.shape != xs.shape:
            raise ShapeError(f"nominal.force: expected shape {xs.shape}, got {nominal.shape}")
        flat_x, flat_v = xs.reshape(-1, n), vs.reshape(-1, n)
        tau_nom = nominal.reshape(-1, n)
        m = flat_x.shape[0]
        h, gradient, curvature = self.barriers(flat_x, flat_v)
        rate = np.einsum("mkn,mn->mk", gradient, flat_v)
        rows = np.einsum("mkn,nj->mkj", gradient, self._inverse_mass)  # a_o = M^-1 grad h
        bound = -(curvature + self.alpha1 * rate + self.alpha0 * h)  # a_o . tau >= bound
        force = tau_nom.copy()
        status = np.zeros(m, dtype=np.int64)
        slack = np.zeros(m)
        ok = np.all(np.einsum("mkn,mn->mk", rows, tau_nom) >= bound - self.tolerance, axis=-1)
        if self.max_force is not None:
            ok &= np.all(np.abs(tau_nom) <= self.max_force, axis=-1)
        active = np.flatnonzero(~ok)
        solve_time = 0.0
        if active.size:
            started = time.perf_counter()
            tau, s, found = self._solve(tau_nom[active], rows[active], bound[active])
            solve_time = time.perf_counter() - started
            if found:
                force[active] = tau
                slack[active] = np.maximum(s, 0.0)
                status[active] = np.where(slack[active] > self.tolerance, CBFStatus.RELAXED,
                                          CBFStatus.FILTERED)  # fmt: skip
            else:
                clipped = tau_nom[active]
                if self.max_force is not None:
                    clipped = np.clip(clipped, -self.max_force, self.max_force)
                force[active] = clipped
                status[active] = CBFStatus.FAILED
        residual = np.einsum("mkn,mn->mk", rows, force) - bound
        k = h.shape[-1]
        return CBFDiagnostics(
            force=force.reshape(*batch, n),
            nominal_force=nominal,
            status=status.reshape(batch),
            slack=slack.reshape(batch),
            barrier=h.reshape(*batch, k),
            barrier_rate=rate.reshape(*batch, k),
            residual=residual.reshape(*batch, k),
            solve_time=solve_time,
            solved=int(active.size),
        )

    def _solve(self, tau_nom: np.ndarray, rows: np.ndarray, bound: np.ndarray):
        """One block-diagonal QP for ``A`` agents: variables ``(tau_j, s_j)`` per agent."""
        from qpsolvers import Problem, solve_problem
        from scipy import sparse

        a, k, n = rows.shape
        width = n + 1
        nvar = a * width
        diagonal = np.tile(np.r_[np.ones(n), 0.0], a)
        p = sparse.diags(diagonal, format="csc")
        q = np.zeros((a, width))
        q[:, :n] = -tau_nom
        q[:, n] = self.slack_weight
        # -a_o . tau_j - s_j <= -bound_jo, one row per (agent, obstacle)
        row_index = np.repeat(np.arange(a * k), width)
        column = np.arange(a)[:, None, None] * width + np.arange(width)[None, None, :]
        column = np.broadcast_to(column, (a, k, width)).reshape(-1)
        values = np.concatenate([-rows, -np.ones((a, k, 1))], axis=-1).reshape(-1)
        g = sparse.csc_matrix((values, (row_index, column)), shape=(a * k, nvar))
        limit = np.inf if self.max_force is None else self.max_force
        lower = np.tile(np.r_[np.full(n, -limit), 0.0], a)
        upper = np.tile(np.r_[np.full(n, limit), np.inf], a)
        if self.solver in ("osqp", "proxqp"):  # these solvers take large finite bounds
            lower, upper = np.maximum(lower, -1e20), np.minimum(upper, 1e20)
        problem = Problem(p, q.reshape(-1), g, -bound.reshape(-1), lb=lower, ub=upper)
        options = {"verbose": False}
        if self.solver == "osqp":
            options.update(eps_abs=1e-8, eps_rel=1e-8, max_iter=20000)
        elif self.solver == "proxqp":
            options.update(eps_abs=1e-9)
        solution = solve_problem(problem, solver=self.solver, **options)
        if not solution.found or solution.x is None or not np.all(np.isfinite(solution.x)):
            return None, None, False
        z = solution.x.reshape(a, width)
        return z[:, :n], z[:, n], True

    def __repr__(self) -> str:
        return (
            f"CBFSafetyFilter({self.nominal!r}, {len(self.obstacles)} obstacles, "
            f"alpha1={self.alpha1}, alpha0={self.alpha0}, solver={self.solver!r})"
        )


__all__ = ["SOLVERS", "CBFDiagnostics", "CBFSafetyFilter", "CBFStatus"]
