"""Controllers that exist for comparisons, not as recommendations.

:class:`AuthorsObstacleAwareController` is the obstacle-aware damping exactly as the
authors' published code computes it. It differs from the paper's text (and from
:class:`~passive_avoid.control.ObstacleAwareController`) in two places, documented in
``docs/paper-mapping.md`` ("The authors' code, point by point"):

* the danger weight is ``w = dGamma`` without the ``|n|`` factor of eq:weight_function;
* the velocity damping ``D_f`` has ``s_f`` along ``q_f = f / |f|`` and one value across
  ``f``, ``lambda_perp = wt s_c + (1 - wt) s_o`` with
  ``wt = min(1, |n - (q_f . n) q_f|^2 + sqrt(dGamma))``, followed by the zero-speed blend
  ``lambda_perp <- (1 - v) lambda_perp + v s_f``.

The formula lives in the compiled damping kernel as the control law
:data:`~passive_avoid.control.controller.AUTHORS` (one home for every shared piece:
``D_o``, the basis, the blend, the force cap); this class only selects it, so it runs in
the fused, batched closed loop of :func:`~passive_avoid.simulate` like ours. The authors'
code returns NaN at ``Gamma = 1`` and where ``|n| = 0``; this class returns the finite
limits of the shared kernel there.
"""

from __future__ import annotations

from ..control import ObstacleAwareController
from ..control.controller import AUTHORS


class AuthorsObstacleAwareController(ObstacleAwareController):
    """The authors' obstacle-aware damping; same constructor and methods as
    :class:`~passive_avoid.control.ObstacleAwareController` (see the module docstring for
    the two differences). Not passive in a narrow passage in the paper's sense: without
    ``|n|`` in ``w`` the obstacle damping stays on where the normals cancel."""

    law = AUTHORS

    def __repr__(self) -> str:
        return "Authors" + super().__repr__()


__all__ = ["AuthorsObstacleAwareController"]
