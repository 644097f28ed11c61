"""Inverse kinematics for the start configuration: damped least squares on the TCP pose.

The paper starts the robot "approximately at [0.3, 0.4, 0.3] m" pointing down; we solve
for a joint configuration with the TCP exactly there. Iteration:
``dq = J^T (J J^T + lambda^2 I)^{-1} e + (I - J^+ J) k (q_rest - q)`` with the 6-D pose
error ``e = [x_des - x; log(R_des R^T)]``, steps capped, joint limits respected; the last
``polish_iterations`` drop the posture term so that the pose error converges to ~1e-8.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ...exceptions import InvalidParameterError
from .arm import PandaArm
from .orientation import orientation_error, quaternion_to_matrix


class IKSolution(NamedTuple):
    """Result of :func:`solve_ik`.

    Attributes:
        q: Joint configuration [rad], (7,).
        position_error: ``|x_des - x(q)|`` [m].
        orientation_error: Angle between desired and reached orientation [rad].
        iterations: Iterations used.
    """

    q: np.ndarray
    position_error: float
    orientation_error: float
    iterations: int


def solve_ik(
    arm: PandaArm,
    position: Any,
    quaternion: Any,
    q_seed: Any,
    q_rest: Any = None,
    *,
    damping: float = 1e-2,
    max_iterations: int = 400,
    polish_iterations: int = 50,
    posture_gain: float = 0.1,
    max_step: float = 0.2,
    tolerance: float = 1e-6,
) -> IKSolution:
    """Joint configuration with the TCP at ``position`` and orientation ``quaternion``.

    Args:
        arm: The robot (its kinematics are used and left at the solution).
        position: Desired TCP position [m], (3,).
        quaternion: Desired TCP orientation (w, x, y, z).
        q_seed: Initial guess [rad], (7,).
        q_rest: Posture the redundancy is pulled toward (default: ``q_seed``).
        tolerance: Stop when position error [m] and orientation error [rad] are below it.

    Raises:
        InvalidParameterError: if the pose is not reached within 1 mm / 0.01 rad.
    """
    target = np.asarray(position, dtype=np.float64)
    desired = quaternion_to_matrix(quaternion)
    q = np.array(q_seed, dtype=np.float64)
    rest = q.copy() if q_rest is None else np.asarray(q_rest, dtype=np.float64)
    low, high = arm.joint_range[:, 0] + 1e-3, arm.joint_range[:, 1] - 1e-3
    identity6, identity7 = np.eye(6), np.eye(7)
    gain = posture_gain
    iteration = 0
    for iteration in range(1, max_iterations + 1):
        arm.set_configuration(q)
        error = np.concatenate(
            [target - arm.ee_position(), orientation_error(desired, arm.ee_rotation())]
        )
        if gain == 0.0 and np.all(np.abs(error) < tolerance):
            break
        if iteration == max_iterations - polish_iterations:
            gain = 0.0
        jacobian = arm.jacobian()
        inverse = jacobian.T @ np.linalg.inv(jacobian @ jacobian.T + damping**2 * identity6)
        step = inverse @ error + (identity7 - inverse @ jacobian) @ (gain * (rest - q))
        norm = float(np.linalg.norm(step))
        if norm > max_step:
            step *= max_step / norm
        q = np.clip(q + step, low, high)
    arm.set_configuration(q)
    position_error = float(np.linalg.norm(target - arm.ee_position()))
    angle_error = float(np.linalg.norm(orientation_error(desired, arm.ee_rotation())))
    if position_error > 1e-3 or angle_error > 1e-2:
        raise InvalidParameterError(
            f"position: IK did not reach {target.tolist()} (error {position_error:.3g} m, "
            f"{angle_error:.3g} rad); is it inside the Panda's workspace?"
        )
    return IKSolution(q, position_error, angle_error, iteration)
