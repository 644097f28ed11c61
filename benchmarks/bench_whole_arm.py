"""Time the whole-arm torque law on the Panda and the simulation with it in the loop.

Run:  python benchmarks/bench_whole_arm.py [--quick]      (needs passive-avoid[sim])

Prints, with the machine's load average before each block:

1. The torque law per 2 ms step (median and 90th percentile over the states of a recorded
   whole-arm trial, cycled): the TCP-only law, and the whole-arm law with about 20 spheres
   and 5 obstacles, with the shipped model (all spheres) and 5 obstacles, and with the
   shipped model on the whole-arm scene's 2 obstacles.
2. Its breakdown for the ~20-sphere, 5-obstacle case: MuJoCo calls (the TCP Jacobian and
   the mass-matrix solve of the null space), the library's compiled kernels
   (the TCP's geometry, modulation and damping force, and the one whole-arm call), and
   the rest (Python: argument handling, small NumPy products, result tuples).
3. The simulation's real-time factor: one 6 s trial of the whole-arm scene per condition
   (the whole trial loop: MuJoCo, the torque law, logging, contact and geom-distance
   metrics), median of the repeats.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from passive_avoid import _core
from passive_avoid.control import ObstacleAwareController
from passive_avoid.experiments.panda.push import draw_trials
from passive_avoid.experiments.panda.trial import (
    build_model,
    make_controller,
    run_trial,
    start_configuration,
)
from passive_avoid.experiments.scenes import PANDA_WHOLE_ARM_SCENE, load_scene
from passive_avoid.obstacles import Capsule, Cuboid, ObstacleSet
from passive_avoid.robots.panda import LinkSpheres, PandaArm, WholeArmController


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} / {five:.2f} / {fifteen:.2f} (1 / 5 / 15 min)"


def stats(samples: np.ndarray) -> tuple[float, float]:
    return float(np.median(samples)), float(np.percentile(samples, 90))


def five_obstacles(scene) -> ObstacleSet:
    """The scene's two obstacles as the body sees them, plus a shelf, a wall and a bar."""
    spec = scene.whole_arm
    extra = dict(margin=spec.margin, distance_scaling=spec.distance_scaling)
    return ObstacleSet(
        [
            *scene.body_obstacles(),
            Cuboid([0.45, 0.45, 0.6], [0.3, 0.2, 0.02], **extra),
            Cuboid([0.0, -0.8, 0.5], [1.0, 0.05, 1.0], **extra),
            Capsule([0.6, -0.3, 0.9], [0.6, 0.3, 0.9], 0.02, **extra),
        ]
    )


def subset(spheres: LinkSpheres, count: int) -> LinkSpheres:
    """``count`` spheres of the model, spread over the bodies a joint moves."""
    moving = [i for i, b in enumerate(spheres.bodies) if b != "panda_link0"]
    keep = np.array(moving)[np.linspace(0, len(moving) - 1, count).round().astype(int)]
    return LinkSpheres(
        tuple(spheres.bodies[i] for i in keep), spheres.centers[keep], spheres.radii[keep]
    )


def time_law(arm: PandaArm, controller, states, repeats: int) -> np.ndarray:
    samples = np.empty(repeats)
    clock = time.perf_counter_ns
    for i in range(repeats):
        q, qdot = states[i % len(states)]
        arm.data.qpos[:7], arm.data.qvel[:7] = q, qdot
        arm.forward()
        start = clock()
        controller.command(arm)
        samples[i] = clock() - start
    return samples / 1e3


def time_call(function, repeats: int) -> np.ndarray:
    function()
    samples = np.empty(repeats)
    clock = time.perf_counter_ns
    for i in range(repeats):
        start = clock()
        function()
        samples[i] = clock() - start
    return samples / 1e3


def breakdown(arm: PandaArm, controller: WholeArmController, states, repeats: int):
    """Median cost [us] of the MuJoCo calls and of the compiled kernels of one step."""
    q, qdot = states[len(states) // 3]
    arm.data.qpos[:7], arm.data.qvel[:7] = q, qdot
    arm.forward()
    task = controller.task
    jacobian = arm.jacobian()
    mujoco_us = np.median(time_call(arm.jacobian, repeats))
    mujoco_us += np.median(time_call(lambda: arm.solve_mass(jacobian), repeats))
    # the TCP's kernels, on prepared arrays
    x = arm.data.site_xpos[arm.site_id].reshape(1, 3).copy()
    xdot = (jacobian[:3] @ arm.qdot).reshape(1, 3)
    compiled = task.obstacles.compiled
    k = len(task.obstacles)
    gamma, distance = np.empty((1, k)), np.empty((1, k))
    normal, ref = np.empty((1, k, 3)), np.empty((1, k, 3))
    field = task.velocity_field.compiled
    f = np.empty((1, 3))
    force = np.empty((1, 3))

    def tcp_kernels():
        _core.evaluate_obstacles(1, x, compiled.kinds, compiled.parameters, gamma, normal, ref,
                                 distance, None)  # fmt: skip
        _core.avoid(1, x, compiled.kinds, compiled.parameters, False, field.kind,
                    field.parameters, x, False, False, f, None)  # fmt: skip
        _core.forces_from_geometry(1, gamma, normal, f, xdot, task.damping.compiled.parameters,
                                   force)  # fmt: skip

    kin, spheres = controller._kinematics(arm)
    s = len(spheres)
    outputs = [np.empty((s, 3)) for _ in range(6)]
    jacobians, torque = np.empty((s, 3, 7)), np.empty(7)
    body = controller._controller
    data = arm.data
    qdot_d = controller.nominal_joint_velocity(jacobian[:3], f[0])

    def body_kernel():
        _core.whole_arm(kin.body, spheres.centers, spheres.radii, kin.link, data.xpos, data.xmat,
                        kin.joints, data.xaxis, data.xanchor, kin.mask, arm.qdot, qdot_d,
                        body.obstacles.kinds, body.obstacles.parameters, False, False,
                        body.parameters, True, *outputs, jacobians, torque)  # fmt: skip

    tcp_us = np.median(time_call(tcp_kernels, repeats))
    body_us = np.median(time_call(body_kernel, repeats))
    return mujoco_us, tcp_us, body_us


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeats = 2000 if args.quick else 10000
    scene = load_scene(PANDA_WHOLE_ARM_SCENE)
    arm = PandaArm(build_model(scene))
    print(f"passive-avoid whole-arm benchmark; Python {platform.python_version()}, "
          f"{os.cpu_count()} cores")  # fmt: skip
    draw = draw_trials(scene, 1, 0)[0]
    q0 = start_configuration(arm, scene, draw.start)
    whole = make_controller(scene, scene.condition("whole-arm"))
    trial = run_trial(scene, arm, whole, scene.condition("whole-arm"), draw, q0)
    states = list(zip(trial.log.qpos, trial.log.qvel, strict=True))
    tcp = whole.task
    base = whole.body_damping
    body5 = ObstacleAwareController(five_obstacles(scene), base.s_obstacle, base.s_follow,
                                    base.s_compliant, base.gamma_critical)  # fmt: skip
    twenty = subset(whole.spheres, 20)
    cases = [
        ("TCP-only law (the paper's)", tcp, None),
        ("whole-arm, 20 spheres, 5 obstacles", WholeArmController(tcp, body5, spheres=twenty),
         20),
        ("whole-arm, shipped model, 5 obstacles", WholeArmController(tcp, body5), None),
        ("whole-arm, shipped model, scene (2 obstacles)", whole, None),
    ]  # fmt: skip
    print(f"\n1. torque law per step [us] ({load()})")
    print(f"{'case':<48} {'spheres':>7} {'median':>8} {'p90':>8}")
    for label, controller, _ in cases:
        samples = time_law(arm, controller, states, repeats)
        count = len(controller.spheres_for(arm)) if hasattr(controller, "spheres_for") else 0
        median, p90 = stats(samples)
        print(f"{label:<48} {count:>7} {median:>8.1f} {p90:>8.1f}")
    controller = cases[1][1]
    total = np.median(time_law(arm, controller, states, repeats))
    mujoco_us, tcp_us, body_us = breakdown(arm, controller, states, repeats)
    print(f"\n2. breakdown, 20 spheres x 5 obstacles [us] ({load()})")
    print(f"   total (median)                         {total:8.1f}")
    print(f"   MuJoCo (TCP Jacobian, solve M)         {mujoco_us:8.1f}")
    print(f"   library kernels: TCP geometry/DS/force {tcp_us:8.1f}")
    print(f"   library kernels: one whole-arm call    {body_us:8.1f}")
    print(f"   Python and NumPy (the rest)            {total - mujoco_us - tcp_us - body_us:8.1f}")
    print(f"\n3. simulation, 6 s trials of the whole-arm scene ({load()})")
    print(f"{'condition':<24} {'real-time factor':>17} {'torque law [us]':>16}")
    for condition in scene.conditions:
        factors, costs = [], []
        for _ in range(1 if args.quick else 3):
            result = run_trial(scene, arm, make_controller(scene, condition), condition, draw,
                               q0)  # fmt: skip
            factors.append(result.real_time_factor)
            costs.append(1e6 * result.controller_time / result.steps)
        print(f"{condition.name:<24} {np.median(factors):>17.1f} {np.median(costs):>16.1f}")
    print(f"\n({load()})")


if __name__ == "__main__":
    main()
