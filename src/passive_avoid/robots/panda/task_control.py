"""Task-space torque law for the Panda (paper sec. V-D).

``tau = J^T [D(x, xdot) (f(x) - xdot); p_alpha e_rot - d_alpha omega] + N tau_0 + C qdot + g``

* ``D (f - xdot)`` is the library's damping force (eq:control_command) of the *same*
  controller classes as the point-mass experiments: :class:`~passive_avoid.control.\
ObstacleAwareController` or :class:`~passive_avoid.control.VelocityPreservingController`,
  with ``f`` from :class:`~passive_avoid.avoidance.ModulationAvoider` (eq:modulated_ds).
* ``e_rot = log(R_des R^T)``: the quaternion offset in angle-axis form (paper); the paper
  names only ``p_alpha`` (5.5); ``d_alpha`` damps the hand's rotation.
* **Reading (J^+):** the paper writes the pseudo-inverse ``J^+``. A task-space force maps
  to joint torques by the transpose, ``tau = J^T F`` (virtual work; the authors' lab code
  does this too); ``J^+`` would map a *velocity* to joint velocities.
* One call each of the velocity field and the damping per step, each with the obstacles
  evaluated inside its compiled kernel (cheaper than passing one evaluation around
  through the Python checks).
* ``N tau_0`` keeps the redundant seventh DoF in check: ``tau_0 = k (q_rest - q) - d qdot``
  projected by the dynamically consistent null-space projector
  ``N = I - J^T Lambda J M^{-1}``, ``Lambda = (J M^{-1} J^T)^{-1}`` (Khatib), so that the
  posture torque causes no TCP acceleration and does not pollute ``D (f - xdot)``.
  ``q_rest`` is the Franka ready pose turned about the base toward the TCP
  (``q_1 += phi``, ``q_7 += phi``, ``phi = atan2(x_2, x_1)``): the top-down pose at the
  TCP's azimuth, the natural posture for a top-down hand.
* ``C qdot + g`` (MuJoCo's ``qfrc_bias``) compensates gravity and Coriolis forces
  (``compensation="bias"``); ``compensation="gravity"`` compensates ``g`` only,
  the paper's eq:control_command, leaving ``C qdot`` in the plant (eq:robot_dynamics).

Nothing is stored on the object between calls; each call returns a :class:`TaskCommand`.
"""

from __future__ import annotations

from math import inf
from typing import Any, NamedTuple

import numpy as np
from scipy.linalg.lapack import dposv as _positive_definite_solve

from ..._validation import as_scalar
from ...avoidance import ModulationAvoider, VelocityField
from ...control import DampingController
from ...exceptions import InvalidParameterError, ShapeError
from ...obstacles import ObstacleSet
from .arm import PandaArm
from .orientation import orientation_error, quaternion_to_matrix
from .posture import posture_toward


class TaskCommand(NamedTuple):
    """One evaluation of the torque law at the arm's current state.

    Attributes:
        torque: Joint torques before the actuator limits [N m], (7,).
        force: Task-space control force ``D (f - xdot)`` [N], (3,).
        desired_velocity: ``f(x)`` [m/s], (3,).
        position: TCP position ``x`` [m], (3,).
        velocity: TCP velocity ``xdot`` [m/s], (3,).
        orientation_error: ``log(R_des R^T)`` [rad], (3,).
        margin_distance: Signed distance of ``x`` to the controller's obstacle (the
            margin-inflated cube) [m]; ``inf`` without obstacles.
        jacobian: The TCP's geometric Jacobian ``[J_p; J_r]`` at the state, (6, 7).
    """

    torque: np.ndarray
    force: np.ndarray
    desired_velocity: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    orientation_error: np.ndarray
    margin_distance: float
    jacobian: np.ndarray


class TaskSpaceController:
    """Passive damping in task space + orientation PD + null-space posture + bias.

    Args:
        damping: The damping controller giving ``D (f - xdot)`` (3-D).
        velocity_field: The desired velocity ``f(x)`` (e.g. a :class:`ModulationAvoider`
            on ``obstacles``).
        obstacles: The obstacles (3-D); ``TaskCommand.margin_distance`` is measured to
            them.
        orientation: Desired TCP orientation quaternion (w, x, y, z).
        p_alpha: Orientation stiffness [N m/rad] (paper: 5.5).
        d_alpha: Orientation damping [N m s/rad].
        rest_posture: Null-space rest configuration at azimuth 0 [rad], (7,).
        rest_follows_tcp: Turn ``rest_posture`` toward the TCP's azimuth (see above).
        null_stiffness: Null-space stiffness toward ``rest_posture`` [N m/rad].
        null_damping: Null-space joint damping [N m s/rad].
        compensation: ``"bias"`` adds ``C(q, qdot) qdot + g(q)`` (the default);
            ``"gravity"`` adds ``g(q)`` only, the paper's eq:control_command
            (``tau_c = g + D (f - xdot)``) with the Coriolis forces left in the plant
            (eq:robot_dynamics), as on a Franka, whose firmware compensates gravity.
    """

    def __init__(
        self,
        damping: DampingController,
        velocity_field: VelocityField,
        obstacles: ObstacleSet,
        *,
        orientation: Any,
        p_alpha: float,
        d_alpha: float,
        rest_posture: Any,
        rest_follows_tcp: bool = True,
        null_stiffness: float,
        null_damping: float,
        compensation: str = "bias",
    ) -> None:
        if not isinstance(damping, DampingController):
            raise ShapeError(
                f"damping: expected a DampingController, got {type(damping).__name__}"
            )
        if obstacles.dimension != 3:
            raise ShapeError(f"obstacles: expected 3-D obstacles, got {obstacles.dimension}-D")
        self.damping = damping
        self.velocity_field = velocity_field
        self.obstacles = obstacles
        self._fused_field = isinstance(velocity_field, ModulationAvoider)
        self.desired_rotation = quaternion_to_matrix(orientation)
        self.p_alpha = as_scalar(p_alpha, "p_alpha", nonnegative=True)
        self.d_alpha = as_scalar(d_alpha, "d_alpha", nonnegative=True)
        self.rest_posture = np.asarray(rest_posture, dtype=np.float64).copy()
        if self.rest_posture.shape != (7,):
            raise ShapeError(f"rest_posture: expected shape (7,), got {self.rest_posture.shape}")
        self.rest_follows_tcp = bool(rest_follows_tcp)
        self.null_stiffness = as_scalar(null_stiffness, "null_stiffness", nonnegative=True)
        self.null_damping = as_scalar(null_damping, "null_damping", nonnegative=True)
        if compensation not in ("bias", "gravity"):
            raise InvalidParameterError(
                f"compensation: expected 'bias' or 'gravity', got {compensation!r}"
            )
        self.compensation = compensation

    def command(self, arm: PandaArm) -> TaskCommand:
        """The torque law at the arm's current state (call after ``arm.forward()``)."""
        jacobian = arm.jacobian()
        q, qdot = arm.q, arm.qdot
        twist = jacobian @ qdot
        x = arm.data.site_xpos[arm.site_id].copy()
        xdot = twist[:3]
        omega = twist[3:]
        # the field and the damping each evaluate the obstacles inside their fused kernel:
        # twice the (compiled) geometry, but a third of the Python of passing it around
        f = self.velocity_field(x) if self._fused_field else self.velocity_field.evaluate(x)
        force = self.damping.force(x, xdot, f)
        margin_distance = (
            float(self.obstacles._evaluate(x.reshape(1, 3)).distance.min())
            if len(self.obstacles)
            else inf
        )
        rotation = arm.data.site_xmat[arm.site_id].reshape(3, 3)
        e_rot = orientation_error(self.desired_rotation, rotation)
        wrench = np.concatenate([force, self.p_alpha * e_rot - self.d_alpha * omega])
        torque = jacobian.T @ wrench + self._null_space(arm, jacobian, x, q, qdot)
        torque += arm.bias() if self.compensation == "bias" else arm.gravity()
        return TaskCommand(torque, force, f, x, xdot, e_rot, margin_distance, jacobian)

    def rest_configuration(self, x: np.ndarray) -> np.ndarray:
        """``q_rest`` for the TCP at ``x`` (the ready pose turned to the TCP's azimuth)."""
        if self.rest_follows_tcp:
            return posture_toward(x, self.rest_posture)
        return self.rest_posture.copy()

    def _null_space(
        self, arm: PandaArm, jacobian: np.ndarray, x: np.ndarray, q: np.ndarray, qdot: np.ndarray
    ) -> np.ndarray:
        """``N tau_0`` with the dynamically consistent ``N`` (not formed explicitly)."""
        posture = self.null_stiffness * (self.rest_configuration(x) - q)
        posture -= self.null_damping * qdot
        # rows of J M^{-1} (M is factorised by mj_step1); then Lambda^{-1} = J M^{-1} J^T.
        j_minv = arm.solve_mass(jacobian)
        inverse_inertia = j_minv @ jacobian.T
        rhs = j_minv @ posture
        _, task_part, info = _positive_definite_solve(inverse_inertia, rhs)  # LAPACK dposv
        if info != 0:  # singular J (not positive definite): least squares
            task_part = np.linalg.lstsq(inverse_inertia, rhs, rcond=None)[0]
        return posture - jacobian.T @ task_part
