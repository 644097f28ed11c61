"""Your own control loop: call ``ds(x)`` and ``ctrl.force(x, xdot, f)`` each period.

A 1 kHz loop on a 2-D point mass written by hand (no ``simulate``): the robot's state comes
in, the control force goes out. Someone pushes the agent toward the obstacle at t = 1 s.
Prints the distance to the surface and the control force around the push, and the cost of
one control step.

    python examples/torque_loop.py [--seconds 6]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import passive_avoid as pa


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=6.0)
    args = parser.parse_args()

    obstacles = pa.ObstacleSet([pa.Ellipsoid(center=[0.0, 0.0], semi_axes=[0.8, 0.4], margin=0.1)])
    ds = pa.ModulationAvoider(pa.LinearAttractor([3.0, 0.0], max_speed=0.8), obstacles)
    dt, mass = 0.001, 2.0  # 1 kHz, 2 kg
    # the appendix lemma: every damping value <= 2 m / dt; recommended_gains gives the paper's
    gains = pa.recommended_gains(mass, dt)
    print(f"recommended for m = {mass} kg, dt = {dt} s: {gains}")
    ctrl = pa.ObstacleAwareController(
        obstacles, s_obstacle=400.0, s_follow=200.0, s_compliant=40.0, strict=False
    )
    pa.check_discrete_stability(ctrl, mass, dt)

    x, xdot = np.array([-1.8, 0.15]), np.zeros(2)
    cost = []
    for k in range(int(args.seconds / dt)):
        t = k * dt
        tic = time.perf_counter()
        f = ds(x)  # desired velocity [m/s]
        tau = ctrl.force(x, xdot, f)  # control force [N]
        cost.append(time.perf_counter() - tic)
        push = np.array([0.0, -60.0]) if 1.0 <= t < 1.05 else np.zeros(2)  # [N]
        xdot = xdot + dt * (tau + push) / mass  # your robot's dynamics go here
        x = x + dt * xdot
        if (k % 50 == 0 and 0.8 <= t <= 1.5) or k == int(args.seconds / dt) - 1:
            distance = float(obstacles.min_distance(x))
            print(
                f"  t = {t:4.2f} s  distance {distance:+.3f} m  |tau| {np.linalg.norm(tau):6.1f} N"
            )
    print(f"final position {np.round(x, 3)}, goal (3, 0)")
    print(f"control step (ds + force): median {1e6 * np.median(cost):.1f} us")


if __name__ == "__main__":
    main()
