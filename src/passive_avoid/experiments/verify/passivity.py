"""Passivity (lemma:passivity, eq:passivity_condition) on sampled states."""

from __future__ import annotations

import numpy as np

from ...analysis import non_passive_region, passivity_margin
from .result import CheckResult

#: Relative tolerance on ``xdot^T D (xdot - f) >= 0``.
TOLERANCE = 1e-9


def check_passivity(subject: str, controller, states) -> list[CheckResult]:
    """Outside the non-passive ellipsoid (lemma:passivity) the controller must not inject energy.

    Also reports the fraction of states inside the region, and whether the paper's
    sufficient condition ``|xdot| >= |f|`` (stated for ``D = I``) carries over to the
    anisotropic ``D``: the region is bounded by ``|xdot| <= |f| sqrt(lambda_max /
    lambda_min)``, but for ``s_1 / s_i >> 1`` it reaches beyond ``|f|`` (the paper's remark
    after theorem:passivity).
    """
    x, xdot, f = states
    damping = controller.damping(x, xdot, f)
    margin = passivity_margin(xdot, damping, f)
    eigenvalues = np.linalg.eigvalsh(0.5 * (damping + np.swapaxes(damping, -1, -2)))
    definite = eigenvalues[:, 0] > 0
    inside = np.zeros(len(x), dtype=bool)
    if definite.any():
        region = non_passive_region(damping[definite], f[definite])
        inside[definite] = region.contains(xdot[definite])
    scale = (
        np.linalg.norm(xdot, axis=-1)
        * np.linalg.norm(f - xdot, axis=-1)
        * np.linalg.norm(damping, ord=2, axis=(-2, -1))
    )
    negative = margin < -TOLERANCE * np.maximum(scale, 1e-300)
    # a damping matrix that is not positive definite is a violation wherever it injects energy
    violations = int(np.count_nonzero(negative & ~inside))
    ratio = np.sqrt(np.abs(eigenvalues[:, -1] / np.where(definite, eigenvalues[:, 0], np.inf)))
    speed = np.linalg.norm(xdot, axis=-1)
    f_speed = np.linalg.norm(f, axis=-1)
    non_passive = margin < 0
    beyond_bound = int(np.count_nonzero(non_passive & (speed > ratio * f_speed * (1 + 1e-9))))
    fast_but_active = int(np.count_nonzero(non_passive & (speed >= f_speed)))
    details = {
        "states": len(x),
        "violations_outside_region": violations,
        "states_with_indefinite_damping": int(np.count_nonzero(~definite)),
        "fraction_inside_region": float(inside.mean()),
        "non_passive_beyond_ratio_bound": beyond_bound,
        "non_passive_with_speed_at_least_f": fast_but_active,
    }
    return [
        CheckResult(
            "passivity",
            subject,
            "eq:passivity_condition: outside the non-passive region xdot^T D (xdot - f) >= 0",
            "holds",
            "holds" if violations == 0 else "fails",
            f"{violations} violations in {len(x)} states; {100 * inside.mean():.1f} % of the "
            "states lie inside the region",
            details,
        ),
        CheckResult(
            "passivity",
            subject,
            "theorem:passivity (proof): the non-passive region is bounded, |xdot| <= |f| "
            "sqrt(lambda_max / lambda_min)",
            "holds",
            "holds" if beyond_bound == 0 else "fails",
            f"{beyond_bound} non-passive states beyond the bound; {fast_but_active} non-passive "
            "states are at least as fast as f (possible for anisotropic D, as the paper notes)",
            details,
        ),
    ]
