"""Continuity of the control force across the design's switching surfaces."""

from __future__ import annotations

import numpy as np

from ...control import ObstacleAwareController
from ...obstacles import Cuboid, ObstacleSet
from .result import CheckResult

#: Step lengths along each path (the path parameter runs over [-1, 1]).
STEPS = (1e-2, 1e-3, 1e-4)


def _largest_jump(force_of, step: float) -> float:
    s = np.arange(-1.0, 1.0 + step / 2, step)
    forces = force_of(s)
    return float(np.max(np.linalg.norm(np.diff(forces, axis=0), axis=-1)))


def _paths(controller: ObstacleAwareController, rng: np.random.Generator):
    """``{surface: force_of(s)}`` for paths crossing each switching surface at s = 0."""
    obstacles = controller.obstacles
    n = obstacles.dimension
    obstacle = obstacles[0]
    direction = rng.standard_normal(n)
    direction /= np.linalg.norm(direction)
    # a point just outside obstacle 0 along a random ray, where the danger weight is > 0
    single = ObstacleSet([obstacle])
    lo, hi = 0.0, 50.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if single.gamma(obstacle.reference_point + mid * direction)[0] > 1.5:
            hi = mid
        else:
            lo = mid
    x = obstacle.reference_point + hi * direction
    normal = controller.diagnostics(x, np.zeros(n), np.ones(n)).averaged_normal
    normal = normal / max(np.linalg.norm(normal), 1e-300)
    tangent = rng.standard_normal(n)
    tangent -= (tangent @ normal) * normal
    tangent /= np.linalg.norm(tangent)
    f = 0.7 * tangent + 0.2 * normal
    paths = {}

    def at(xs, xdots, fs):
        return controller.force(xs, xdots, fs)

    def leaving(s):
        xdot = f - 0.3 * tangent + np.outer(s, normal) * 0.5  # (f - xdot) . n = -0.5 s
        return at(np.tile(x, (len(s), 1)), xdot, np.tile(f, (len(s), 1)))

    def aligned(s):
        fs = np.outer(np.ones_like(s), normal) + np.outer(s, tangent)
        return at(np.tile(x, (len(s), 1)), np.zeros((len(s), n)), fs)

    def slow(s):
        return at(np.tile(x, (len(s), 1)), np.tile(0.2 * normal, (len(s), 1)), np.outer(s, f))

    # Gamma = Gamma_crit: march along the normal through the critical level set
    lo, hi = 0.0, 50.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if single.gamma(obstacle.reference_point + mid * direction)[0] > controller.gamma_critical:
            hi = mid
        else:
            lo = mid
    x_crit = obstacle.reference_point + hi * direction

    def critical(s):
        xs = x_crit + np.outer(0.05 * s, direction)
        return at(xs, np.tile(-0.3 * direction, (len(s), 1)), np.tile(f, (len(s), 1)))

    # |n| -> 0: across the middle of a symmetric passage between two boxes
    e = np.eye(n)[0]
    passage = ObstacleSet([Cuboid(-0.6 * e, np.ones(n)), Cuboid(0.6 * e, np.ones(n))])
    between = ObstacleAwareController(
        passage,
        controller.s_obstacle,
        controller.s_follow,
        controller.s_compliant,
        controller.gamma_critical,
    )

    def narrow(s):
        xs = np.outer(0.05 * s, e)
        return between.force(
            xs, np.tile(-0.4 * e, (len(s), 1)), np.tile(np.eye(n)[1], (len(s), 1))
        )

    paths["leaving compliance ((f - xdot) . n = 0)"] = leaving
    paths["|p| -> 1 (f parallel to n)"] = aligned
    paths["|f| -> 0 (zero desired velocity)"] = slow
    paths["Gamma = Gamma_crit"] = critical
    paths["|n| -> 0 (symmetric passage)"] = narrow
    return paths


def check_continuity(subject: str, controller, rng: np.random.Generator) -> list[CheckResult]:
    """The largest force jump per step must shrink with the step (no discontinuity)."""
    if not isinstance(controller, ObstacleAwareController) or not len(controller.obstacles):
        return []
    results = []
    for surface, force_of in _paths(controller, rng).items():
        jumps = [_largest_jump(force_of, h) for h in STEPS]
        shrinks = jumps[-1] <= 0.05 * max(jumps[0], 1e-300) or jumps[-1] < 1e-9
        results.append(
            CheckResult(
                "continuity",
                subject,
                f"the control force is continuous across {surface}",
                "holds",
                "holds" if shrinks else "fails",
                "largest jump per step "
                + ", ".join(f"{j:.2e} N (step {h:g})" for j, h in zip(jumps, STEPS, strict=True)),
                {"surface": surface, "steps": list(STEPS), "jumps": jumps},
            )
        )
    return results
