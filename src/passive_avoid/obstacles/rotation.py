"""Orientation of an obstacle: parsing user input into an N x N rotation matrix.

Accepted forms (columns of the matrix are the obstacle's local axes in world coordinates,
so ``x_local = R^T (x - center)``):

* ``None``: identity (any N);
* a number: a 2-D rotation angle [rad], counter-clockwise;
* 4 numbers in 3-D: a unit quaternion ``(w, x, y, z)`` (scalar first);
* an ``(N, N)`` proper rotation matrix (orthonormal, det +1), any N.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from .._validation import as_float_array, check_finite
from ..exceptions import InvalidGeometryError, ShapeError

_ORTHONORMAL_TOLERANCE = 1e-8


def rotation_matrix(rotation: Any, dimension: int, name: str = "rotation") -> np.ndarray:
    """Return the ``(dimension, dimension)`` rotation matrix described by ``rotation``."""
    if rotation is None:
        return np.eye(dimension)
    array = as_float_array(rotation, name)
    check_finite(array, name)
    if array.ndim == 0:
        if dimension != 2:
            raise ShapeError(
                f"{name}: a scalar angle is only valid in 2-D; give an ({dimension}, "
                f"{dimension}) matrix"
            )
        angle = float(array)
        c, s = np.cos(angle), np.sin(angle)
        return np.array([[c, -s], [s, c]])
    if array.shape == (4,) and dimension == 3:
        norm = float(np.linalg.norm(array))
        if not abs(norm - 1.0) < 1e-6:
            raise InvalidGeometryError(
                f"{name}: quaternion (w, x, y, z) must have unit norm, got norm {norm:.6g}"
            )
        w, x, y, z = array / norm
        return Rotation.from_quat([x, y, z, w]).as_matrix()
    if array.shape != (dimension, dimension):
        raise ShapeError(
            f"{name}: expected an angle (2-D), a quaternion (w, x, y, z) (3-D) or a "
            f"({dimension}, {dimension}) matrix, got shape {tuple(array.shape)}"
        )
    error = float(np.max(np.abs(array.T @ array - np.eye(dimension))))
    if error > _ORTHONORMAL_TOLERANCE or np.linalg.det(array) < 0:
        raise InvalidGeometryError(
            f"{name}: matrix must be a proper rotation (R^T R = I, det R = +1); "
            f"max |R^T R - I| = {error:.3g}, det = {np.linalg.det(array):.3g}"
        )
    return np.array(array)


def integrate_rotation(matrix: np.ndarray, angular_velocity: np.ndarray, dt: float) -> np.ndarray:
    """Rotate ``matrix`` by the world-frame angular velocity over ``dt`` seconds."""
    if matrix.shape[0] == 2:
        angle = float(angular_velocity[0]) * dt
        c, s = np.cos(angle), np.sin(angle)
        return np.array([[c, -s], [s, c]]) @ matrix
    return Rotation.from_rotvec(np.asarray(angular_velocity) * dt).as_matrix() @ matrix


def frame_with_axis(axis: np.ndarray) -> np.ndarray:
    """A proper rotation matrix whose last column is the unit vector ``axis`` (any N).

    The other columns complete an orthonormal basis (QR of ``[axis, I]``); shapes that are
    symmetric about their axis (capsules, cylinders, half-spaces) do not depend on them.
    """
    n = axis.shape[0]
    basis, _ = np.linalg.qr(np.column_stack([axis, np.eye(n)]))
    basis = basis[:, :n]
    basis[:, 0] *= np.sign(basis[:, 0] @ axis)  # first column exactly +axis (up to round-off)
    frame = np.roll(basis, -1, axis=1)  # axis last
    frame[:, -1] = axis
    if np.linalg.det(frame) < 0:
        frame[:, 0] *= -1.0
    return frame
