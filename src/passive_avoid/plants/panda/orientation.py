"""Orientation error of the end effector (paper sec. V-D, the ``p_alpha`` term).

The paper subtracts orientations as quaternions and turns the offset into a torque in
angle-axis form. :func:`orientation_error` does exactly that: ``e = log(R_des R^T)`` as a
rotation vector (world frame, angle in ``[0, pi]``), so ``p_alpha * e`` rotates the hand
toward the desired orientation along the shortest path.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...exceptions import ShapeError


def quaternion_to_matrix(quaternion: Any) -> np.ndarray:
    """Rotation matrix of a unit quaternion ``(w, x, y, z)``."""
    q = np.asarray(quaternion, dtype=np.float64)
    if q.shape != (4,):
        raise ShapeError(f"quaternion: expected shape (4,), got {q.shape}")
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis * angle (angle in ``[0, pi]``) of a rotation matrix, via its quaternion."""
    r = rotation
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    # Shepperd's method: build the quaternion from its largest component (stable).
    candidates = (trace, r[0, 0], r[1, 1], r[2, 2])
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(max(1.0 + trace, 0.0))
        q = np.array([0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s,
                      (r[1, 0] - r[0, 1]) / s])  # fmt: skip
    elif k == 1:
        s = 2.0 * np.sqrt(max(1.0 + r[0, 0] - r[1, 1] - r[2, 2], 0.0))
        q = np.array([(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s,
                      (r[0, 2] + r[2, 0]) / s])  # fmt: skip
    elif k == 2:
        s = 2.0 * np.sqrt(max(1.0 - r[0, 0] + r[1, 1] - r[2, 2], 0.0))
        q = np.array([(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s,
                      (r[1, 2] + r[2, 1]) / s])  # fmt: skip
    else:
        s = 2.0 * np.sqrt(max(1.0 - r[0, 0] - r[1, 1] + r[2, 2], 0.0))
        q = np.array([(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s,
                      (r[1, 2] + r[2, 1]) / s, 0.25 * s])  # fmt: skip
    if q[0] < 0:  # the shorter of the two rotations
        q = -q
    sine = float(np.linalg.norm(q[1:]))
    if sine < 1e-15:
        return np.zeros(3)
    return q[1:] * (2.0 * np.arctan2(sine, q[0]) / sine)


def orientation_error(desired: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World-frame rotation vector ``log(R_des R^T)``: zero iff ``R = R_des``."""
    return rotation_vector(desired @ rotation.T)
