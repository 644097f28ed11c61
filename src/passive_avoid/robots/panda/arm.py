"""``PandaArm``: the simulated robot as the controller sees it (eq:robot_dynamics).

One control step is ``forward()`` (MuJoCo's ``mj_step1``: kinematics, contacts, the bias
``C(q, qdot) qdot + g(q)`` at the current state), reading the state and setting torques
and pushes, then ``integrate()`` (``mj_step2``). Torques computed between the two see the
same state the integrator uses; computing them from the previous step's bias would lag
one step (the gravity-compensation test checks the drift).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...exceptions import InvalidParameterError, ShapeError
from ._deps import require_mujoco
from .model import ACTUATOR_PREFIX, ARM_JOINTS, BASE_BODY, EE_SITE, HAND_BODY, panda_spec

mujoco = require_mujoco()


class PandaArm:
    """MuJoCo model + data of a scene with a Panda, with task-space accessors at the TCP.

    Args:
        model: A compiled :class:`mujoco.MjModel` that contains the Panda of
            :func:`~.model.panda_spec` (default: the Panda on a floor, nothing else).
    """

    def __init__(self, model: Any = None) -> None:
        self.model = panda_spec().compile() if model is None else model
        self.data = mujoco.MjData(self.model)
        m = self.model
        ids = mujoco.mjtObj
        joints = [mujoco.mj_name2id(m, ids.mjOBJ_JOINT, name) for name in ARM_JOINTS]
        self.qpos_index = np.array([m.jnt_qposadr[j] for j in joints])
        self.dof_index = np.array([m.jnt_dofadr[j] for j in joints])
        self.joint_range = np.array([m.jnt_range[j] for j in joints])
        self.actuator_index = np.array(
            [mujoco.mj_name2id(m, ids.mjOBJ_ACTUATOR, ACTUATOR_PREFIX + n) for n in ARM_JOINTS]
        )
        self.torque_limits = m.actuator_ctrlrange[self.actuator_index, 1].copy()
        self.site_id = mujoco.mj_name2id(m, ids.mjOBJ_SITE, EE_SITE)
        self.hand_id = mujoco.mj_name2id(m, ids.mjOBJ_BODY, HAND_BODY)
        base = mujoco.mj_name2id(m, ids.mjOBJ_BODY, BASE_BODY)
        robot_bodies = {b for b in range(m.nbody) if self._descends_from(b, base)}
        self.robot_geoms = np.array(
            [g for g in range(m.ngeom) if m.geom_bodyid[g] in robot_bodies and m.geom_contype[g]]
        )
        #: Robot geoms of the bodies an arm joint moves (not the base).
        self.moving_geoms = np.array(
            [g for g in self.robot_geoms if self._moved(int(m.geom_bodyid[g]))]
        )
        self._is_robot_geom = np.zeros(m.ngeom, dtype=bool)
        self._is_robot_geom[self.robot_geoms] = True
        self._contiguous = bool(
            np.array_equal(self.dof_index, np.arange(m.nv))
            and np.array_equal(self.qpos_index, np.arange(m.nq))
            and m.nv == len(ARM_JOINTS)
        )
        self._static = mujoco.MjData(m)  # for g(q): same q, zero velocity
        self._gravity = np.zeros(m.nv)
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        self._jacobian = np.zeros((6, len(ARM_JOINTS)))

    def _moved(self, body: int) -> bool:
        """Whether a joint moves ``body`` (it or an ancestor has a degree of freedom)."""
        while body > 0:
            if self.model.body_dofnum[body] > 0:
                return True
            body = int(self.model.body_parentid[body])
        return False

    def _descends_from(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = int(self.model.body_parentid[body])
        return False

    # -- state -------------------------------------------------------------------------
    def reset(self, q: Any, qdot: Any = None) -> None:
        """Set the joint state (rest unless ``qdot``), clear pushes and time, run forward."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (7,):
            raise ShapeError(f"q: expected shape (7,), got {q.shape}")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.qpos_index] = q
        if qdot is not None:
            qdot = np.asarray(qdot, dtype=np.float64)
            if qdot.shape != (7,):
                raise ShapeError(f"qdot: expected shape (7,), got {qdot.shape}")
            self.data.qvel[self.dof_index] = qdot
        mujoco.mj_forward(self.model, self.data)

    def set_configuration(self, q: np.ndarray) -> None:
        """Set ``q`` and update the kinematics only (for IK and rendering)."""
        self.data.qpos[self.qpos_index] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    @property
    def q(self) -> np.ndarray:
        """Joint positions [rad], (7,), a copy."""
        if self._contiguous:
            return self.data.qpos[:7].copy()
        return self.data.qpos[self.qpos_index]

    @property
    def qdot(self) -> np.ndarray:
        """Joint velocities [rad/s], (7,), a copy."""
        if self._contiguous:
            return self.data.qvel[:7].copy()
        return self.data.qvel[self.dof_index]

    def ee_position(self) -> np.ndarray:
        """TCP position [m] (world frame = robot base frame), a copy."""
        return self.data.site_xpos[self.site_id].copy()

    def ee_rotation(self) -> np.ndarray:
        """TCP orientation as a rotation matrix (world frame), a copy."""
        return self.data.site_xmat[self.site_id].reshape(3, 3).copy()

    def jacobian(self) -> np.ndarray:
        """Geometric Jacobian ``[J_p; J_r]`` of the TCP site, (6, 7), world frame (a copy)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site_id)
        if self._contiguous:
            self._jacobian[:3] = self._jacp
            self._jacobian[3:] = self._jacr
        else:
            self._jacobian[:3] = self._jacp[:, self.dof_index]
            self._jacobian[3:] = self._jacr[:, self.dof_index]
        return self._jacobian.copy()

    def ee_twist(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP linear [m/s] and angular [rad/s] velocity, world frame: ``J qdot``."""
        twist = self.jacobian() @ self.qdot
        return twist[:3], twist[3:]

    def bias(self) -> np.ndarray:
        """Gravity + Coriolis/centrifugal joint torques ``C qdot + g`` [N m], (7,), a copy."""
        if self._contiguous:
            return self.data.qfrc_bias[:7].copy()
        return self.data.qfrc_bias[self.dof_index]

    def gravity(self) -> np.ndarray:
        """Gravity joint torques ``g(q)`` [N m], (7,): the bias at zero velocity."""
        static = self._static
        static.qpos[:] = self.data.qpos
        mujoco.mj_kinematics(self.model, static)
        mujoco.mj_comPos(self.model, static)
        mujoco.mj_comVel(self.model, static)  # zero velocity: cvel = 0, cdof_dot = 0
        mujoco.mj_rne(self.model, static, 0, self._gravity)
        return self._gravity[self.dof_index].copy()

    def mass_matrix(self) -> np.ndarray:
        """Joint-space inertia ``M(q)`` [kg m^2], (7, 7)."""
        full = np.zeros((self.model.nv, self.model.nv))
        try:
            mujoco.mj_fullM(self.model, self.data, full)  # MuJoCo >= 4: (m, d, dst)
        except TypeError:  # MuJoCo 3.x: (m, dst, qM)
            mujoco.mj_fullM(self.model, full, self.data.qM)
        return full[np.ix_(self.dof_index, self.dof_index)]

    def solve_mass(self, rows: np.ndarray) -> np.ndarray:
        """``rows @ M^{-1}`` for ``rows`` of shape (k, 7), from MuJoCo's factorised ``M``.

        Valid after :meth:`forward` (``mj_step1`` factorises the inertia).
        """
        rows = np.ascontiguousarray(rows, dtype=np.float64)
        if rows.ndim != 2 or rows.shape[1] != 7:
            raise ShapeError(f"rows: expected shape (k, 7), got {rows.shape}")
        if not self._contiguous:
            full = np.zeros((rows.shape[0], self.model.nv))
            full[:, self.dof_index] = rows
            out = np.empty_like(full)
            mujoco.mj_solveM(self.model, self.data, out, full)
            return out[:, self.dof_index]
        out = np.empty_like(rows)
        mujoco.mj_solveM(self.model, self.data, out, rows)
        return out

    # -- actuation ---------------------------------------------------------------------
    def apply_torque(self, tau: np.ndarray) -> np.ndarray:
        """Command joint torques [N m]; clipped at the Franka limits. Returns the applied."""
        applied = np.clip(tau, -self.torque_limits, self.torque_limits)
        self.data.ctrl[self.actuator_index] = applied
        return applied

    def apply_push(
        self, force: Any, torque: Any = (0.0, 0.0, 0.0), body: int | None = None
    ) -> None:
        """External wrench on ``body`` (default: the hand) at its centre of mass
        (``xfrc_applied``), world frame.

        Stays applied until changed; ``apply_push((0, 0, 0))`` removes it.
        """
        body = self.hand_id if body is None else int(body)
        self.data.xfrc_applied[body, :3] = force
        self.data.xfrc_applied[body, 3:] = torque

    def body_id(self, name: str) -> int:
        """Id of the body called ``name``; raises if the model has none."""
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:
            names = [self.model.body(b).name for b in range(self.model.nbody)]
            raise InvalidParameterError(f"body: no body {name!r}; the model has {names}")
        return int(body)

    def push_joint_torque(self, force: np.ndarray, body: int | None = None) -> np.ndarray:
        """Joint torques [N m] (7,) of a force [N] on ``body``'s centre of mass (default: the
        hand): ``J_com^T force``, the push as the joints feel it (its power is
        ``qdot . J_com^T force``)."""
        body = self.hand_id if body is None else int(body)
        out = np.zeros(self.model.nv)
        mujoco.mj_applyFT(self.model, self.data, np.asarray(force, dtype=np.float64),
                          np.zeros(3), self.data.xipos[body].copy(), body, out)  # fmt: skip
        return out[self.dof_index]

    def kinetic_energy(self) -> float:
        """``qdot^T M(q) qdot / 2`` [J] at the current state (valid after :meth:`forward`)."""
        out = np.zeros(self.model.nv)
        mujoco.mj_mulM(self.model, self.data, out, self.data.qvel)
        return 0.5 * float(self.data.qvel @ out)

    def potential_energy(self) -> float:
        """Gravitational potential energy of the bodies [J], ``-sum_b m_b gravity . c_b``
        (``c_b`` the bodies' centres of mass; valid after the kinematics)."""
        m = self.model
        return -float(m.body_mass @ (self.data.xipos @ m.opt.gravity))

    def geom_distances(self, geoms: np.ndarray, max_distance: float = 0.25) -> tuple[float, int]:
        """Smallest signed distance [m] of any moving robot collision geom (not the base) to
        any geom of ``geoms`` (``mj_geomDistance``, no margin), and that robot geom; pairs
        whose bounding spheres are farther apart than ``max_distance`` are skipped
        (reported as ``max_distance``, geom -1)."""
        m, d = self.model, self.data
        robot = self.moving_geoms
        best, which = max_distance, -1
        for geom in np.asarray(geoms).tolist():
            # the bounding spheres' gap is a lower bound of the distance: nearest pairs
            # first, and none whose gap cannot beat the best distance so far
            gap = np.linalg.norm(d.geom_xpos[robot] - d.geom_xpos[geom], axis=1)
            gap -= m.geom_rbound[robot] + m.geom_rbound[geom]
            for index in np.argsort(gap).tolist():
                if gap[index] >= best:
                    break
                robot_geom = int(robot[index])
                value = mujoco.mj_geomDistance(m, d, robot_geom, geom, best, None)
                if value < best:
                    best, which = value, robot_geom
        return best, which

    def forward(self) -> None:
        """``mj_step1``: positions, contacts, velocities and bias at the current state."""
        mujoco.mj_step1(self.model, self.data)

    def integrate(self) -> None:
        """``mj_step2``: accelerations from the set torques/pushes, then one time step."""
        mujoco.mj_step2(self.model, self.data)

    # -- contacts ----------------------------------------------------------------------
    def geom_label(self, geom: int) -> str:
        """Geom name, else its body's name (the URDF collision geoms are unnamed)."""
        name = self.model.geom(int(geom)).name
        return name or self.model.body(int(self.model.geom_bodyid[int(geom)])).name

    def geom_id(self, name: str) -> int:
        """Id of the geom called ``name``; raises if the model has none."""
        geom = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)
        if geom < 0:
            names = sorted(
                n for n in (self.model.geom(g).name for g in range(self.model.ngeom)) if n
            )
            raise InvalidParameterError(f"name: no geom {name!r}; the model has {names}")
        return int(geom)

    def contacts_with(self, geom: int) -> list[tuple[int, float]]:
        """``(robot geom id, signed distance [m])`` of every robot contact with ``geom`` now."""
        data = self.data
        if data.ncon == 0:
            return []
        pairs = data.contact.geom
        dist = data.contact.dist
        out = []
        for i in range(data.ncon):
            g1, g2 = int(pairs[i, 0]), int(pairs[i, 1])
            other = g2 if g1 == geom else g1 if g2 == geom else -1
            if other >= 0 and self._is_robot_geom[other]:
                out.append((other, float(dist[i])))
        return out

    def closest_distance(self, geom: int, max_distance: float = 1.0) -> tuple[float, int]:
        """Smallest signed distance [m] of any moving robot geom to ``geom``, and that geom.

        Uses ``mj_geomDistance`` (convex hulls of the meshes); about 2 us per geom.
        Distances beyond ``max_distance`` are reported as ``max_distance`` (geom -1).
        """
        return self.geom_distances(np.array([int(geom)]), max_distance)
