"""The Panda's task-space controller in your own MuJoCo loop (needs ``passive-avoid[sim]``).

Builds the Panda with a box on a table-height support, puts the TCP above the box with
IK, and runs 2 s at 500 Hz: ``mj_step1``, the torque law, ``mj_step2``. A push of 30 N
toward the box during 0.15 s tests the obstacle-aware damping. Prints the TCP's closest
distance to the box.

    python examples/panda_mujoco_loop.py [--seconds 2] [--controller obstacle-aware]
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_avoid as pa
from passive_avoid.robots import panda


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument(
        "--controller", choices=("obstacle-aware", "velocity-preserving"), default="obstacle-aware"
    )
    args = parser.parse_args()

    box = pa.Cuboid([0.4, 0.0, 0.15], [0.16, 0.16, 0.16], margin=0.1, distance_scaling=0.1)
    spec = panda.panda_spec(timestep=0.002)
    panda.add_obstacle(spec, box, "box", support=True)
    arm = panda.PandaArm(spec.compile())

    obstacles = pa.ObstacleSet([box])
    ds = pa.ModulationAvoider(
        pa.LinearAttractor([0.3, -0.4, 0.35], gain=2.0, max_speed=0.25), obstacles
    )
    if args.controller == "obstacle-aware":
        damping = pa.ObstacleAwareController(obstacles, 160.0, 64.0, 16.0, strict=False)
    else:
        damping = pa.VelocityPreservingController(64.0, 16.0, strict=False)
    down = (0.0, 1.0, 0.0, 0.0)  # TCP pointing down, quaternion (w, x, y, z)
    law = panda.TaskSpaceController(
        damping, ds, obstacles, orientation=down, p_alpha=5.5, d_alpha=2.4,
        rest_posture=panda.READY_POSTURE, null_stiffness=10.0, null_damping=3.0,
    )  # fmt: skip

    start = np.array([0.35, 0.35, 0.35])
    q0 = panda.solve_ik(arm, start, down, panda.posture_toward(start)).q
    arm.reset(q0)
    core = pa.ObstacleSet([pa.Cuboid(box.center, box.axes_lengths)])  # the box without margin
    closest = np.inf
    steps = int(args.seconds / arm.model.opt.timestep)
    for k in range(steps):
        arm.forward()  # mj_step1: kinematics and bias at time t
        command = law.command(arm)
        arm.apply_torque(command.torque)
        t = arm.time
        arm.apply_push([0.0, -30.0, -10.0] if 0.6 <= t < 0.75 else [0.0, 0.0, 0.0])
        arm.integrate()  # mj_step2
        closest = min(closest, float(core.min_distance(command.position)))
        if k % 100 == 0:
            force = np.linalg.norm(command.force)
            print(f"  t = {t:4.2f} s  TCP {np.round(command.position, 3)}  |F| {force:5.1f} N")
    print(f"{args.controller}: closest TCP distance to the box {1000 * closest:.0f} mm")


if __name__ == "__main__":
    main()
