"""Collision bound for a flat wall (lemma:damping_collision_avoidance).

A point mass ``m`` tracking a constant velocity parallel to a flat wall, hit at distance
``delta`` from the wall with an impact velocity ``v_I`` toward it, decelerates along the
normal as ``m dv/dt = -s_n v`` where ``s_n = n^T D n`` is the damping along the normal.
With constant ``s_n`` it travels ``v_I m / s_n`` before stopping, so it cannot reach the
wall if ``v_I < s_n delta / m``.

The paper states the bound with ``s_n = s_f``. For the obstacle-aware controller pushed
toward the wall the damping along the normal is ``w s_o + (1 - w)(w_p s_o + (1 - w_p) s_c)``
(it is ``s_c``, not ``s_f``, in ``D_f`` because ``f`` is parallel to the wall); it is
``>= s_f`` wherever ``w >= (s_f - s_c) / (s_o - s_c)``, and it grows toward ``s_o`` as the
agent approaches, which only shortens the stopping distance. ``passive-avoid verify``
checks the bound in simulation.
"""

from __future__ import annotations

from .._validation import as_scalar


def collision_free_impact_speed(normal_damping: float, distance: float, mass: float) -> float:
    """Largest impact speed ``s_n delta / m`` [m/s] that cannot reach the wall."""
    s = as_scalar(normal_damping, "normal_damping", positive=True)
    delta = as_scalar(distance, "distance", nonnegative=True)
    m = as_scalar(mass, "mass", positive=True)
    return s * delta / m


def stopping_distance(impact_speed: float, normal_damping: float, mass: float) -> float:
    """Distance travelled along the normal before stopping, ``v_I m / s_n`` [m]."""
    v = as_scalar(impact_speed, "impact_speed", nonnegative=True)
    s = as_scalar(normal_damping, "normal_damping", positive=True)
    m = as_scalar(mass, "mass", positive=True)
    return v * m / s
