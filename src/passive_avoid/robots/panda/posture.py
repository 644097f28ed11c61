"""Joint postures of the Panda: Franka's ready pose, turned toward a TCP position."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...exceptions import ShapeError

#: Franka's "ready" pose [rad] (elbow up, hand pointing down at azimuth 0).
READY_POSTURE = (0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4)


def posture_toward(position: Any, posture: Any = READY_POSTURE) -> np.ndarray:
    """``posture`` turned about the base toward ``position``: ``q_1``, ``q_7`` += ``phi``.

    ``phi = atan2(x_2, x_1)`` is the azimuth of the TCP position [m]. Turning the first
    and the last joint by the same angle keeps a top-down hand's orientation about the
    vertical: for the ready pose this is the top-down posture at the TCP's azimuth, the
    natural rest pose (and IK seed) for a hand that points down.
    """
    q = np.array(posture, dtype=np.float64)
    if q.shape != (7,):
        raise ShapeError(f"posture: expected shape (7,), got {q.shape}")
    x = np.asarray(position, dtype=np.float64)
    if x.shape != (3,):
        raise ShapeError(f"position: expected shape (3,), got {x.shape}")
    azimuth = float(np.arctan2(x[1], x[0]))
    q[0] += azimuth
    q[6] += azimuth
    return q
