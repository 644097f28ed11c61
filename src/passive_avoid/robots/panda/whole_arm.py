"""``WholeArmController``: obstacle-aware damping at the TCP and at spheres along the arm.

The paper protects one point, the TCP, and names whole-arm control as future work. Here
every link carries a few spheres (:mod:`.spheres`); sphere ``i`` is a point
``x_i = p_i(q)`` with translational Jacobian ``J_i`` and radius ``r_i``, and sees the
obstacles grown by ``r_i`` (per-point inflation, exact for Euclidean shapes). The torque is

``tau = tau_tcp + sum_i J_i^T c_i F_i``,  ``F_i = w_i D_o,i (f_i - xdot_i)``

* ``tau_tcp``: the paper's task-space law of :class:`~.task_control.TaskSpaceController`
  (TCP damping, orientation PD, null-space posture, gravity/bias compensation), unchanged;
* ``F_i``: the *obstacle part* of eq:damping_summation only (``w_i`` of eq:weight_function,
  ``D_o,i`` of eq:obstacle_damping_values with the leaving compliance of
  eq:leaving_compliance), at the sphere's own geometry; the velocity-following part stays
  with the TCP. Far from obstacles ``w_i = 0``: the TCP-only controller exactly.
* ``f_i``: the obstacle-avoiding velocity at ``x_i``: the modulation (eq:modulated_ds, with
  the obstacles' velocities) of the sphere's nominal velocity ``J_i qdot_d``, where
  ``qdot_d = J^T (J J^T + lambda^2 I)^{-1} f`` (damped least squares, ``J`` the TCP's
  translational Jacobian, ``f`` the TCP's desired velocity) is the joint velocity that
  realises the TCP's motion. Without the modulation a link whose nominal motion runs into
  an obstacle would be carried into it (``f_i - xdot_i ~ 0``).
* ``c_i = w_i / sum_{j in link(i)} w_j`` (``average_links=True``): the forces of one link's
  spheres are averaged, a convex combination, so that a link's stiffness toward an
  obstacle does not grow with the number of spheres that cover it (a property of the
  sphere model, not of the danger). ``c_i w_i <= w_i``: the force is continuous where the
  link's weights vanish. ``average_links=False``: ``c_i = 1``.
* Body points have their own activation: their own obstacle set (margin, ``R0``) and
  ``Gamma_crit`` (``body_damping``), so that they act only close to an obstacle.

**Passivity.** ``qdot^T sum_i J_i^T c_i F_i = sum_i c_i xdot_i^T w_i D_o,i (f_i - xdot_i)``:
each term is eq:passivity_condition for the SPD damping ``c_i w_i D_o,i``, so it is <= 0
outside the point's non-passive region and at most ``c_i w_i f_i^T D_o,i f_i / 4`` inside
it; the TCP term obeys the paper's lemma as before. ``f_i`` is bounded (damped least squares
bounds ``qdot_d``; the modulation at most doubles a speed), hence BIBO as in the paper.

Kinematics are vectorised: sphere centres from the body frames (one product), the
Jacobians of all spheres from the joint axes and anchors (hinges: ``z_j x (x_i - a_j)``
for the joints that move the sphere's body), no ``mj_jac`` call; one compiled call
computes the kinematics, evaluates every sphere against every obstacle and sums the torque
(``passive_avoid._core.whole_arm``; the per-point part is ``_core.body_forces``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..._core import whole_arm
from ..._validation import as_flag, as_scalar
from ...control import ObstacleAwareController
from ...exceptions import InvalidParameterError, ShapeError
from ._deps import require_mujoco
from .arm import PandaArm
from .model import ARM_JOINTS
from .spheres import LinkSpheres, link_spheres
from .task_control import TaskCommand, TaskSpaceController

mujoco = require_mujoco()


class BodyPoints(NamedTuple):
    """The body spheres at one state (S spheres; per-point diagnostics).

    Attributes:
        position: Sphere centres ``x_i`` [m], (S, 3).
        velocity: ``xdot_i = J_i qdot`` [m/s], (S, 3).
        nominal_velocity: ``J_i qdot_d`` [m/s], (S, 3).
        desired_velocity: ``f_i``, the modulated nominal velocity [m/s], (S, 3).
        force: ``c_i F_i``, the force applied at the sphere [N], (S, 3).
        weight: ``w_i`` of eq:weight_function at the sphere (S,).
        share: ``c_i``, the sphere's share of its link's force (S,).
        gamma: ``Gamma_i = min_o Gamma_o`` of the inflated obstacles (S,).
    """

    position: np.ndarray
    velocity: np.ndarray
    nominal_velocity: np.ndarray
    desired_velocity: np.ndarray
    force: np.ndarray
    weight: np.ndarray
    share: np.ndarray
    gamma: np.ndarray


class WholeArmCommand(NamedTuple):
    """One evaluation of the whole-arm torque law.

    Attributes:
        torque: Joint torques before the actuator limits [N m], (7,).
        tcp: The TCP law's :class:`~.task_control.TaskCommand` (its ``torque`` is
            ``tau_tcp``).
        body_torque: ``sum_i J_i^T c_i F_i`` [N m], (7,).
        body: The body spheres' diagnostics.
        jacobians: Translational Jacobians ``J_i`` of the spheres, (S, 3, 7).
        nominal_joint_velocity: ``qdot_d`` [rad/s], (7,).
    """

    torque: np.ndarray
    tcp: TaskCommand
    body_torque: np.ndarray
    body: BodyPoints
    jacobians: np.ndarray
    nominal_joint_velocity: np.ndarray

    # the trial loop reads these of either command
    @property
    def force(self) -> np.ndarray:
        return self.tcp.force

    @property
    def position(self) -> np.ndarray:
        return self.tcp.position

    @property
    def velocity(self) -> np.ndarray:
        return self.tcp.velocity

    @property
    def desired_velocity(self) -> np.ndarray:
        return self.tcp.desired_velocity


def _solve_spd3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a^{-1} b`` for a symmetric positive definite 3 x 3 ``a`` (adjugate; no LAPACK call,
    which costs ~10 us of overhead at this size)."""
    (a00, a01, a02), (_, a11, a12), (_, _, a22) = a.tolist()
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    b0, b1, b2 = b.tolist()
    return np.array(
        [
            (c00 * b0 + c01 * b1 + c02 * b2) / det,
            (c01 * b0 + c11 * b1 + c12 * b2) / det,
            (c02 * b0 + c12 * b1 + c22 * b2) / det,
        ]
    )


class _Kinematics(NamedTuple):
    """Per model: body of each sphere, the joints that move it, the link groups."""

    body: np.ndarray  # (S,) body ids
    joints: np.ndarray  # (7,) joint ids
    moves: np.ndarray  # (S, 7) bool: joint j moves sphere i
    mask: np.ndarray  # (S, 7) float of moves
    link: np.ndarray  # (S,) int64 link group index 0..L-1
    links: int


class WholeArmController:
    """The TCP law plus the obstacle damping of every body sphere (module docstring).

    Args:
        task: The TCP's torque law (the paper's, unchanged).
        body_damping: The damping law of the body spheres: an
            :class:`~passive_avoid.control.ObstacleAwareController` on the obstacles as
            the body sees them (its own margin and ``R0``), with its own gains and
            ``Gamma_crit``; only its obstacle part ``w D_o`` is used. Its obstacle set must
            have a compiled form (no point clouds). It is read live at every call: obstacles
            that move must be updated in this set too (``set_poses``,
            ``update_from_mujoco``), not only in the TCP law's.
        spheres: The sphere model (default: the shipped Panda model, :func:`link_spheres`).
            Spheres of bodies that no arm joint moves (the base) are dropped.
        damped_least_squares: ``lambda`` of ``qdot_d`` [m] (> 0).
        average_links: Average the forces of one link's spheres (``c_i``; see above).
        tail_effect: The modulation's tail-effect option for ``f_i``.
    """

    def __init__(
        self,
        task: TaskSpaceController,
        body_damping: ObstacleAwareController,
        *,
        spheres: LinkSpheres | None = None,
        damped_least_squares: float = 0.05,
        average_links: bool = True,
        tail_effect: bool = False,
    ) -> None:
        if not isinstance(task, TaskSpaceController):
            raise InvalidParameterError(
                f"task: expected a TaskSpaceController, got {type(task).__name__}"
            )
        if not isinstance(body_damping, ObstacleAwareController):
            raise InvalidParameterError(
                "body_damping: expected an ObstacleAwareController, got "
                f"{type(body_damping).__name__}"
            )
        if body_damping.obstacles.dimension != 3:
            raise ShapeError("body_damping: expected 3-D obstacles")
        compiled = body_damping.compiled
        if compiled is None or compiled.obstacles is None:
            raise InvalidParameterError(
                "body_damping: needs obstacles with a compiled form (no point clouds) and no "
                "gravity compensation"
            )
        self.task = task
        self.body_damping = body_damping
        self._controller = compiled
        self.spheres = link_spheres() if spheres is None else spheres
        if not isinstance(self.spheres, LinkSpheres) or len(self.spheres) == 0:
            raise InvalidParameterError("spheres: expected a non-empty LinkSpheres")
        self._damped_least_squares = as_scalar(
            damped_least_squares, "damped_least_squares", positive=True
        )
        self._regulariser = self._damped_least_squares**2 * np.eye(3)
        self.average_links = as_flag(average_links, "average_links")
        self.tail_effect = as_flag(tail_effect, "tail_effect")
        self._model_kinematics: tuple[Any, _Kinematics, LinkSpheres] | None = None

    @property
    def damped_least_squares(self) -> float:
        """``lambda`` of ``qdot_d`` [m] (read-only: build a new controller to change it)."""
        return self._damped_least_squares

    # -- model set-up (once per MuJoCo model) ---------------------------------------------
    def _kinematics(self, arm: PandaArm) -> tuple[_Kinematics, LinkSpheres]:
        cached = self._model_kinematics
        if cached is not None and cached[0] is arm.model:
            return cached[1], cached[2]
        model = arm.model
        ids = mujoco.mjtObj
        joints = np.array([mujoco.mj_name2id(model, ids.mjOBJ_JOINT, n) for n in ARM_JOINTS])
        joint_body = model.jnt_bodyid[joints]
        bodies = []
        for name in self.spheres.bodies:
            body = mujoco.mj_name2id(model, ids.mjOBJ_BODY, name)
            if body < 0:
                raise InvalidParameterError(f"spheres: the model has no body {name!r}")
            bodies.append(body)
        body = np.array(bodies)

        def ancestors(b: int) -> set[int]:
            out = set()
            while b > 0:
                out.add(b)
                b = int(model.body_parentid[b])
            return out

        moves = np.array([[jb in ancestors(int(b)) for jb in joint_body] for b in body])
        keep = moves.any(axis=1)
        spheres = LinkSpheres(
            tuple(n for n, k in zip(self.spheres.bodies, keep, strict=True) if k),
            np.ascontiguousarray(self.spheres.centers[keep]),
            np.ascontiguousarray(self.spheres.radii[keep]),
        )
        # a link: the bodies welded together (same set of moving joints), e.g. hand+fingers
        signature = [tuple(row) for row in moves[keep]]
        groups = {s: i for i, s in enumerate(dict.fromkeys(signature))}
        link = np.array([groups[s] for s in signature], dtype=np.int64)
        kinematics = _Kinematics(
            np.ascontiguousarray(body[keep], dtype=np.int64),
            np.ascontiguousarray(joints, dtype=np.int64),
            moves[keep],
            np.ascontiguousarray(moves[keep], dtype=np.float64),
            link,
            len(groups),
        )
        self._model_kinematics = (model, kinematics, spheres)
        return kinematics, spheres

    def spheres_for(self, arm: PandaArm) -> LinkSpheres:
        """The spheres the controller uses on ``arm``'s model (those a joint moves), in the
        order of :class:`BodyPoints`."""
        return self._kinematics(arm)[1]

    # -- the torque law -------------------------------------------------------------------
    def sphere_kinematics(self, arm: PandaArm) -> tuple[np.ndarray, np.ndarray]:
        """Sphere centres ``x_i`` (S, 3) [m] and translational Jacobians ``J_i`` (S, 3, 7)
        at the arm's current kinematics (world frame): for each hinge ``j`` that moves the
        sphere's body, column ``j`` is ``z_j x (x_i - a_j)`` (axis ``z_j``, anchor ``a_j``).
        (The same formula as the compiled :meth:`command` uses, in NumPy, for checks.)"""
        kin, spheres = self._kinematics(arm)
        data = arm.data
        rotation = data.xmat[kin.body].reshape(-1, 3, 3)
        position = np.einsum("sij,sj->si", rotation, spheres.centers) + data.xpos[kin.body]
        lever = position[:, None, :] - data.xanchor[kin.joints][None, :, :]  # (S, 7, 3)
        jacobian = np.cross(data.xaxis[kin.joints][None, :, :], lever) * kin.mask[:, :, None]
        return position, np.ascontiguousarray(jacobian.transpose(0, 2, 1))

    def nominal_joint_velocity(self, jacobian: np.ndarray, f: np.ndarray) -> np.ndarray:
        """``qdot_d = J^T (J J^T + lambda^2 I)^{-1} f`` [rad/s] (7,) for the TCP's
        translational Jacobian ``J`` (3, 7) and desired velocity ``f`` [m/s] (damped least
        squares: ``|qdot_d| <= |f| / (2 lambda)``)."""
        return jacobian.T @ _solve_spd3(jacobian @ jacobian.T + self._regulariser, f)

    def command(self, arm: PandaArm) -> WholeArmCommand:
        """The torque law at the arm's current state (call after ``arm.forward()``)."""
        tcp = self.task.command(arm)
        kin, spheres = self._kinematics(arm)
        qdot_d = self.nominal_joint_velocity(tcp.jacobian[:3], tcp.desired_velocity)
        data = arm.data
        s = len(spheres)
        position, velocity, nominal, f, force, scalars = np.empty((6, s, 3))
        jacobian = np.empty((s, 3, 7))
        body_torque = np.empty(7)
        obstacles = self._controller.obstacles
        whole_arm(kin.body, spheres.centers, spheres.radii, kin.link, data.xpos, data.xmat,
                  kin.joints, data.xaxis, data.xanchor, kin.mask, arm.qdot, qdot_d,
                  obstacles.kinds, obstacles.parameters, obstacles.moving, self.tail_effect,
                  self._controller.parameters, self.average_links, position, velocity,
                  nominal, f, force, scalars, jacobian, body_torque)  # fmt: skip
        points = BodyPoints(position, velocity, nominal, f, force, scalars[:, 0],
                            scalars[:, 2], scalars[:, 1])  # fmt: skip
        return WholeArmCommand(tcp.torque + body_torque, tcp, body_torque, points, jacobian,
                               qdot_d)  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"WholeArmController({len(self.spheres)} spheres, body_damping="
            f"{self.body_damping!r}, average_links={self.average_links})"
        )
