"""How fast the avoidance can ask the agent to move (the premise of theorem:passivity's
BIBO statement, eq:bibo_velocity: bounded desired velocities give bounded velocities).

The modulation (eq:modulated_ds) scales each component of the velocity by an eigenvalue in
``[0, 2]`` in the basis ``E = [r, e_1, ...]``, so that ``|M u| <= 2 |u| / (r . n)``. Around
static obstacles ``|f| <= 2 |f_b| / min(r . n)``. A moving obstacle is avoided in its own
frame, ``f_o = M (f_b - v_o) + v_o`` (``v_o`` the velocity of its body at ``x``); the
combination of several obstacles takes a weighted mean of the ``|f_o|``, hence

``|f| <= 2 (|f_b| + V) / min(r . n) + V``,  ``V = max_o |v_o|``.

The bound stays finite for bounded obstacle speeds, so the BIBO argument carries over, but
it grows with the obstacles' speed: beyond the paper (``docs/moving_obstacles.md``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_float_array, check_finite
from ..exceptions import InvalidParameterError


def _nonnegative(value: Any, name: str, *, positive: bool = False) -> np.ndarray:
    array = np.asarray(as_float_array(value, name), dtype=np.float64)
    check_finite(array, name)
    if np.any(array <= 0) if positive else np.any(array < 0):
        raise InvalidParameterError(f"{name}: must be {'> 0' if positive else '>= 0'}")
    return array


def desired_speed_bound(base_speed: Any, obstacle_speed: Any = 0.0, alignment: Any = 1.0) -> Any:
    """Upper bound of the avoidance velocity's norm ``|f|`` [m/s] (module docstring).

    Args:
        base_speed: ``|f_b|`` at the point (or its maximum) [m/s], >= 0.
        obstacle_speed: Largest speed of an obstacle's body at the point, ``max_o |v_o|``
            [m/s], >= 0 (0: static obstacles, the paper's bound).
        alignment: ``min_o r_o . n_o`` at the point, in ``(0, 1]`` (1 for a sphere about
            its reference point).

    Returns:
        ``2 (base_speed + obstacle_speed) / alignment + obstacle_speed``, broadcast over the
        arguments (a float for scalar arguments).
    """
    base = _nonnegative(base_speed, "base_speed")
    speed = _nonnegative(obstacle_speed, "obstacle_speed")
    rn = _nonnegative(alignment, "alignment", positive=True)
    if np.any(rn > 1.0):
        raise InvalidParameterError("alignment: r . n of unit vectors is at most 1")
    bound = 2.0 * (base + speed) / rn + speed
    return float(bound) if bound.ndim == 0 else bound


__all__ = ["desired_speed_bound"]
