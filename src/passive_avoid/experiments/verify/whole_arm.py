"""Whole-arm passivity and the per-trial energy balance on the Panda (needs ``[sim]``).

* **Passivity on sampled arm states.** The damping torque of the whole-arm law is
  ``tau_d = J^T D (f - xdot) + sum_i J_i^T c_i F_i`` (TCP + body spheres), so
  ``qdot^T tau_d = sum_p xdot_p^T D_p (f_p - xdot_p)`` over the control points ``p`` with
  ``D_tcp = D`` and ``D_i = c_i w_i D_o,i``. Each term is <= 0 outside the point's
  non-passive region (lemma:passivity) and at most ``f_p^T D_p f_p / 4`` inside it. The
  check computes ``qdot^T tau_d`` from the controller's torques and the bound from each
  point's damping matrix (the damping controllers' ``damping`` / ``diagnostics``, an
  independent path), and counts the states where the power exceeds the sum of the bounds
  of the points inside their regions. States are drawn around a whole-arm trial's path
  (joint noise) and uniformly in the joint ranges; joint velocities at random.
* **Energy balance per trial.** In MuJoCo, ``Delta(KE + PE)`` of a trial against the work
  of the motors, the push and the contacts (:mod:`...panda.metrics`); the residual is the
  integrator's error and must stay small against the work exchanged. Also reported: the
  damping terms' net work and the energy they inject.
"""

from __future__ import annotations

import numpy as np

from ...analysis import non_passive_region, passivity_margin
from ..scenes import PandaScene
from .result import CheckResult

#: Relative tolerance on the power bound (of the larger of the power and the bound).
TOLERANCE = 1e-9
#: Largest energy residual of a trial, relative to the work exchanged with the arm.
RESIDUAL_TOLERANCE = 0.02


def _point_bounds(damping: np.ndarray, f: np.ndarray, xdot: np.ndarray):
    """Per point: power ``xdot^T D (f - xdot)``, whether it lies in its non-passive region,
    and the region's bound ``f^T D f / 4`` (0 for a zero damping)."""
    power = -passivity_margin(xdot, damping, f)
    definite = np.linalg.eigvalsh(damping)[:, 0] > 0
    inside = np.zeros(len(f), dtype=bool)
    bound = np.zeros(len(f))
    if definite.any():
        region = non_passive_region(damping[definite], f[definite])
        inside[definite] = region.contains(xdot[definite])
        bound[definite] = np.einsum("pi,pij,pj->p", f[definite], damping[definite],
                                    f[definite]) / 4.0  # fmt: skip
    return power, inside, bound, definite


def _sample_states(scene, arm, controller, samples: int, rng):
    from ..panda.push import draw_trials
    from ..panda.trial import run_trial, start_configuration

    condition = next(c for c in scene.conditions if c.whole_arm and c.pushed)
    draw = draw_trials(scene, 1, int(rng.integers(1 << 31)))[0]
    trial = run_trial(
        scene, arm, controller, condition, draw, start_configuration(arm, scene, draw.start)
    )
    near = samples // 2
    steps = rng.integers(0, trial.steps, near)
    q = trial.log.qpos[steps] + 0.05 * rng.standard_normal((near, 7))
    qdot = trial.log.qvel[steps] + 0.3 * rng.standard_normal((near, 7))
    low, high = arm.joint_range[:, 0], arm.joint_range[:, 1]
    span = high - low
    far = samples - near
    q = np.concatenate([q, low + 0.05 * span + 0.9 * span * rng.random((far, 7))])
    qdot = np.concatenate([qdot, 0.5 * rng.standard_normal((far, 7))])
    return np.clip(q, low, high), qdot, trial


def check_whole_arm_passivity(scene: PandaScene, samples: int, rng) -> list[CheckResult]:
    """The whole-arm passivity check on ``samples`` sampled arm states (module docstring)."""
    from ...robots.panda.arm import PandaArm
    from ..panda.trial import build_model, make_controller

    arm = PandaArm(build_model(scene))
    condition = next(c for c in scene.conditions if c.whole_arm)
    controller = make_controller(scene, condition)
    q, qdot, _ = _sample_states(scene, arm, controller, samples, rng)
    body_damping = controller.body_damping
    body_obstacles = body_damping.obstacles
    radii = controller.spheres_for(arm).radii
    excess, outside_positive, active, inside_any = 0, 0, 0, 0
    worst = -np.inf
    for state in range(len(q)):
        arm.reset(q[state], qdot[state])
        command = controller.command(arm)
        tcp, body = command.tcp, command.body
        torque = arm.jacobian()[:3].T @ tcp.force + command.body_torque
        power = float(arm.qdot @ torque)
        # the points' damping matrices, from the controllers' own diagnostics
        d_tcp = controller.task.damping.damping(tcp.position, tcp.velocity, tcp.desired_velocity)
        geometry = body_obstacles.evaluate(body.position, inflation=radii)
        terms = body_damping.diagnostics(body.position, body.velocity, body.desired_velocity,
                                         geometry)  # fmt: skip
        d_body = (body.share * terms.danger_weight)[:, None, None] * terms.obstacle_damping
        damping = np.concatenate([d_tcp[None], d_body])
        f = np.concatenate([tcp.desired_velocity[None], body.desired_velocity])
        xdot = np.concatenate([tcp.velocity[None], body.velocity])
        _, inside, bound, _ = _point_bounds(damping, f, xdot)
        total_bound = float(bound[inside].sum())
        scale = max(abs(power), total_bound, 1e-12)
        if power > total_bound + TOLERANCE * scale:
            excess += 1
        if not inside.any() and power > TOLERANCE * scale:
            outside_positive += 1
        worst = max(worst, power - total_bound)
        active += bool(np.any(terms.danger_weight > 0))
        inside_any += bool(inside.any())
    subject = f"{scene.name} / whole-arm"
    details = {
        "states": len(q),
        "states_with_active_body_spheres": active,
        "states_with_a_point_in_its_region": inside_any,
        "power_above_bound": excess,
        "positive_power_outside_all_regions": outside_positive,
        "largest_power_minus_bound_W": worst,
    }
    return [
        CheckResult(
            "whole-arm passivity",
            subject,
            "lemma:passivity per control point: qdot^T tau_d <= sum of f^T D f / 4 over the "
            "points inside their non-passive regions (<= 0 outside all of them)",
            "holds",
            "holds" if excess == 0 and outside_positive == 0 else "fails",
            f"{excess} states above the bound, {outside_positive} with positive power outside "
            f"every region, in {len(q)} states ({active} with active body spheres, "
            f"{inside_any} with a point in its region)",
            details,
        )
    ]


def check_energy_balance(scene: PandaScene, trials: int, seed: int) -> list[CheckResult]:
    """The per-trial energy balance of the whole-arm and TCP-only pushed conditions."""
    from ...robots.panda.arm import PandaArm
    from ..panda.push import draw_trials
    from ..panda.trial import build_model, make_controller, run_trial, start_configuration

    arm = PandaArm(build_model(scene))
    results = []
    for condition in (c for c in scene.conditions if c.pushed):
        controller = make_controller(scene, condition)
        rows = []
        for draw in draw_trials(scene, trials, seed):
            q0 = start_configuration(arm, scene, draw.start)
            m = run_trial(scene, arm, controller, condition, draw, q0).metrics
            exchanged = abs(m.motor_work) + abs(m.push_work) + abs(m.contact_work)
            rows.append((m, abs(m.energy_residual) / max(exchanged, 1e-12)))
        worst = max(r for _, r in rows)
        details = {
            "trials": trials,
            "per_trial": [
                {
                    "energy_change_J": m.energy_change,
                    "motor_work_J": m.motor_work,
                    "push_work_J": m.push_work,
                    "contact_work_J": m.contact_work,
                    "damping_work_J": m.damping_work,
                    "energy_injected_J": m.energy_injected,
                    "residual_J": m.energy_residual,
                }
                for m, _ in rows
            ],
        }
        first = rows[0][0]
        results.append(
            CheckResult(
                "energy balance",
                f"{scene.name} / {condition.name}",
                "theorem:passivity (bookkeeping): Delta(KE + PE) = W_motor + W_push + "
                "W_constraints per trial, up to the integrator's error",
                "holds",
                "holds" if worst <= RESIDUAL_TOLERANCE else "fails",
                f"largest residual {100 * worst:.2f} % of the work exchanged over {trials} "
                f"trials; first trial: Delta E {first.energy_change:.3f} J, motors "
                f"{first.motor_work:.3f} J, push {first.push_work:.3f} J, contacts and joint "
                f"limits {first.contact_work:.3f} J; damping terms net "
                f"{first.damping_work:.3f} J, injected {first.energy_injected:.3f} J",
                details,
            )
        )
    return results


def verify_panda(scene: PandaScene, samples: int, seed: int) -> list[CheckResult]:
    """Every whole-arm check of a Panda scene with a whole-arm condition."""
    if not any(c.whole_arm for c in scene.conditions):
        return []
    rng = np.random.default_rng(seed)
    return check_whole_arm_passivity(scene, samples, rng) + check_energy_balance(scene, 2, seed)
