"""What :func:`passive_avoid.simulate` needs from a plant (eq:robot_dynamics).

Any object with ``dt``, ``dimension`` and ``step(x, xdot, force) -> (x, xdot)`` on batches
is a :class:`Plant`: the simulation calls ``step`` once per control period. A plant that
also offers a :class:`CompiledPlant` (``compiled``) runs inside the fused compiled loop.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

#: Kind code of the point mass ``M xddot = force`` (eq:discrete_time_dynamics).
POINT_MASS = 0


@runtime_checkable
class Plant(Protocol):
    """A plant driven by a force, advanced by one control period per :meth:`step`.

    Attributes:
        dt: Control period [s].
        dimension: N, or ``None`` if the plant works in any dimension.
    """

    dt: float
    dimension: int | None

    def step(self, x: Any, xdot: Any, force: Any) -> tuple[np.ndarray, np.ndarray]:
        """Positions [m] and velocities [m/s] after one period under ``force`` [N]; all
        arrays ``(B, N)`` for ``B`` agents."""
        ...


class CompiledPlant(NamedTuple):
    """A plant in the form the compiled closed loop reads.

    Attributes:
        kind: :data:`POINT_MASS`.
        inverse_mass: ``M^{-1}`` [1/kg], shape ``(N, N)``, or ``()`` for a scalar mass
            (any N; see :meth:`inverse_matrix`).
        dt: Time step [s].
        scheme: Update rule (``passive_avoid.plants.INTEGRATORS``).
    """

    kind: int
    inverse_mass: np.ndarray
    dt: float
    scheme: int

    def inverse_matrix(self, dimension: int) -> np.ndarray:
        """``M^{-1}`` as an ``(N, N)`` C-ordered matrix for ``N = dimension``."""
        if self.inverse_mass.ndim == 0:
            return np.eye(dimension) * float(self.inverse_mass)
        return np.ascontiguousarray(self.inverse_mass)
