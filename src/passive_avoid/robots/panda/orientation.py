"""Orientation error of the end effector (paper sec. V-D, the ``p_alpha`` term).

The paper subtracts orientations as quaternions and turns the offset into a torque in
angle-axis form. :func:`orientation_error` does exactly that: ``e = log(R_des R^T)`` as a
rotation vector (world frame, angle in ``[0, pi]``), so ``p_alpha * e`` rotates the hand
toward the desired orientation along the shortest path.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...obstacles.rotation import rotation_matrix
from ._deps import require_mujoco

mujoco = require_mujoco()


def quaternion_to_matrix(quaternion: Any) -> np.ndarray:
    """Rotation matrix of a unit quaternion ``(w, x, y, z)`` (the library's rotation parser)."""
    return rotation_matrix(quaternion, 3, "quaternion")


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis * angle (angle in ``[0, pi]``) of a rotation matrix, via its quaternion."""
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation, dtype=np.float64).reshape(9))
    out = np.empty(3)
    mujoco.mju_quat2Vel(out, quaternion, 1.0)  # shortest rotation: angle wrapped to [-pi, pi]
    return out


def orientation_error(desired: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World-frame rotation vector ``log(R_des R^T)``: zero iff ``R = R_des``."""
    return rotation_vector(desired @ rotation.T)
