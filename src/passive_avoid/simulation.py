"""Closed-loop simulation of many point-mass agents at once (paper sec. V).

Per step ``t`` (the authors' loop): ``f = ds(x)``, ``F = ctrl.force(x, xdot_measured, f)``,
then the disturbances (impulse forces, velocity noise and position noise, all persistent:
they change the true state), then the plant update. Every agent of the batch is simulated
in the same array operations; noise levels may differ per agent.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, NamedTuple

import numpy as np

from ._core import GIVEN, closed_loop_step
from ._validation import (
    as_count,
    as_flag,
    as_float_array,
    as_points,
    behaved,
    check_finite,
    describe,
    infer_dimension,
)
from .analysis.discrete import check_discrete_stability
from .avoidance import ModulationAvoider, as_velocity_field
from .avoidance.base import CompiledField
from .control import DampingController, ObstacleAwareController
from .exceptions import InvalidParameterError, ShapeError
from .obstacles import ObstacleSet
from .plants import PointMass


class Impulse(NamedTuple):
    """An external force acting during one time step (an impact, eq:impact_velocity).

    Attributes:
        step: Index of the time step during which the force acts.
        force: Force [N], shape ``(N,)`` (all agents) or ``(B, N)`` (per agent).
    """

    step: int
    force: Any


class Trajectory(NamedTuple):
    """Result of :func:`simulate` for ``B`` agents over ``T`` steps.

    Attributes:
        time: ``(T + 1,)`` [s].
        position: ``(T + 1, B, N)`` [m] (``None`` with ``store_states=False``).
        velocity: ``(T + 1, B, N)`` true velocities [m/s] (or ``None``).
        desired_velocity: ``(T, B, N)`` ``f(x_t)`` [m/s] (or ``None``).
        force: ``(T, B, N)`` control forces [N] (or ``None``).
        force_norm: ``(T, B)`` norms of the control forces [N].
        gamma: ``(T + 1, B)`` ``min_o Gamma_o`` (``inf`` without obstacles).
        distance: ``(T + 1, B)`` signed distance to the closest inflated surface [m].
        final_position: ``(B, N)`` [m].
        final_velocity: ``(B, N)`` [m/s].
        seed: The seed of the noise generator.
    """

    time: np.ndarray
    position: np.ndarray | None
    velocity: np.ndarray | None
    desired_velocity: np.ndarray | None
    force: np.ndarray | None
    force_norm: np.ndarray
    gamma: np.ndarray
    distance: np.ndarray
    final_position: np.ndarray
    final_velocity: np.ndarray
    seed: int | None


def _noise_levels(value: Any, batch: int, name: str) -> np.ndarray | None:
    levels = as_float_array(value, name)
    check_finite(levels, name)
    if levels.ndim == 0:
        levels = np.full(batch, float(levels))
    if levels.shape != (batch,):
        raise ShapeError(f"{name}: expected a scalar or shape ({batch},), got {levels.shape}")
    if np.any(levels < 0):
        raise InvalidParameterError(f"{name}: standard deviations must be >= 0")
    return np.array(levels[:, None], order="C") if np.any(levels > 0) else None


def _impulse_table(impulses: Sequence[Impulse], steps: int, batch: int, dim: int):
    if isinstance(impulses, Impulse) or not isinstance(impulses, Iterable):
        raise InvalidParameterError(
            f"impulses: expected a sequence of Impulse(step, force), got {describe(impulses)}"
        )
    table: dict[int, np.ndarray] = {}
    for index, impulse in enumerate(impulses):
        try:
            raw_step, raw_force = impulse
        except (TypeError, ValueError) as error:
            raise InvalidParameterError(
                f"impulses[{index}]: expected an Impulse(step, force), got {describe(impulse)}"
            ) from error
        step = as_count(raw_step, f"impulses[{index}].step")
        if not step < steps:
            raise InvalidParameterError(
                f"impulses[{index}].step: {step} is outside the simulated steps 0..{steps - 1}"
            )
        name = f"impulses[{index}].force"
        force = as_points(raw_force, name, dim)
        if force.shape != (dim,) and force.shape != (batch, dim):
            raise ShapeError(
                f"{name}: expected shape ({dim},) or ({batch}, {dim}), got {tuple(force.shape)}"
            )
        force = np.broadcast_to(force, (batch, dim))
        table[step] = np.ascontiguousarray(table.get(step, 0.0) + force)
    return table


def _check_dimensions(dim: int, controller, plant: PointMass, obstacles) -> None:
    """Every part of a simulation must live in the dimension of the states."""
    parts = [("obstacles", obstacles)]
    if isinstance(controller, ObstacleAwareController):
        parts.append(("controller.obstacles", controller.obstacles))
    for name, part in parts:
        if part is not None and part.dimension != dim:
            raise ShapeError(
                f"{name}: dimension {part.dimension} does not match the states' dimension {dim}"
            )
    if isinstance(plant.mass, np.ndarray) and plant.mass.shape != (dim, dim):
        raise ShapeError(
            f"plant: mass matrix of shape {plant.mass.shape} does not match the states' "
            f"dimension {dim}"
        )


def _shared_obstacles(field, controller, recorded) -> ObstacleSet | bool | None:
    """The one obstacle set used by the avoidance, the controller and the recording, or
    ``None`` if none uses any, or ``False`` if they use different sets."""
    sets = []
    if isinstance(field, ModulationAvoider):
        sets.append(field.obstacles)
    if isinstance(controller, ObstacleAwareController):
        sets.append(controller.obstacles)
    if recorded is not None:
        sets.append(recorded)
    if not sets:
        return None
    return sets[0] if all(s is sets[0] for s in sets) else False


def _run_fused(controller, field, plant, obstacle_set, x, v, steps, sigma_v, sigma_x, sigma_m,
               kicks, rng, keep, storing, positions, velocities, desired, forces, force_norm,
               gamma, distance, moving_sets, progress):  # fmt: skip
    """The loop of :func:`simulate` on :func:`closed_loop_step` (one kernel per step)."""
    batch, dim = x.shape
    if obstacle_set is None:
        kinds, params = np.zeros(0, dtype=np.int64), np.zeros((0, 1))
        moving = False
    else:
        kinds, params = obstacle_set.kernel_arrays
        moving = obstacle_set.is_moving
    modulate = isinstance(field, ModulationAvoider)
    aware = isinstance(controller, ObstacleAwareController)
    base = field.base if modulate else field
    compiled = isinstance(base, CompiledField)
    base_kind = base.kernel_kind if compiled else GIVEN
    base_params = base.kernel_params if compiled else np.zeros(1)
    tail = field.tail_effect if modulate else False
    empty = np.zeros((0, dim))
    no_levels = np.zeros(0)
    inverse = plant._inverse(dim)
    f_t, force_t, total = (np.empty((batch, dim)) for _ in range(3))
    x_next, v_next = np.empty_like(x), np.empty_like(v)
    # noise is drawn into buffers allocated once (same numbers as fresh arrays; a new
    # 10 000 x 2 array per step costs page faults)
    noise_m = empty if sigma_m is None else np.empty_like(x)
    noise_v = empty if sigma_v is None else np.empty_like(x)
    noise_x = empty if sigma_x is None else np.empty_like(x)
    seen = v if sigma_m is None else np.empty_like(x)
    for t in range(steps):
        if storing:
            positions[t], velocities[t] = x[keep], v[keep]
        given = empty if compiled else behaved(np.asarray(base.evaluate(x), dtype=np.float64))
        if sigma_m is None:
            seen = v
        else:
            rng.standard_normal(out=noise_m)
            np.multiply(sigma_m, noise_m, out=seen)
            seen += v
        for draw in (noise_v, noise_x):
            if draw.shape[0]:
                rng.standard_normal(out=draw)
        closed_loop_step(
            batch, x, v, seen, kinds, params, modulate, aware, moving, base_kind, base_params,
            given, tail, controller._params, kicks.get(t, empty), noise_v,
            no_levels if sigma_v is None else sigma_v[:, 0], noise_x,
            no_levels if sigma_x is None else sigma_x[:, 0], inverse, plant.dt,
            plant._scheme, f_t, force_t, total, force_norm[t], gamma[t], distance[t],
            x_next, v_next, dimension=dim,
        )  # fmt: skip
        if obstacle_set is None or not len(obstacle_set):
            gamma[t], distance[t] = np.inf, np.inf
        if storing:
            desired[t], forces[t] = f_t[keep], force_t[keep]
        x, x_next = x_next, x
        v, v_next = v_next, v
        for moving_set in moving_sets.values():
            moving_set.step(plant.dt)
        if progress is not None:
            progress(t + 1, steps)
    return x, v


def _run_general(controller, field, plant, obstacles, shared, x, v, steps, sigma_v, sigma_x,
                 sigma_m, kicks, rng, keep, storing, positions, velocities, desired, forces,
                 force_norm, gamma, distance, moving_sets, progress):  # fmt: skip
    """The loop of :func:`simulate` for any combination (separate kernels per stage)."""

    def measure(t, geometry):
        if obstacles is None or len(obstacles) == 0:
            return
        if geometry is None:
            geometry = obstacles._evaluate(x)
        gamma[t] = np.min(geometry.gamma, axis=-1)
        distance[t] = np.min(geometry.distance, axis=-1)

    for t in range(steps):
        geometry = controller.obstacles._evaluate(x) if shared else None
        measure(t, geometry)
        if storing:
            positions[t], velocities[t] = x[keep], v[keep]
        if isinstance(field, ModulationAvoider):
            f = field.evaluate(x, geometry)
        else:
            f = np.asarray(field.evaluate(x), dtype=np.float64)
        seen = v if sigma_m is None else v + sigma_m * rng.standard_normal(x.shape)
        force = controller._force(x, seen, behaved(f), geometry)
        if storing:
            desired[t], forces[t] = f[keep], force[keep]
        force_norm[t] = np.sqrt(np.einsum("ij,ij->i", force, force))
        if t in kicks:
            force = force + kicks[t]
        if sigma_v is not None:
            v = v + sigma_v * rng.standard_normal(x.shape)
        if sigma_x is not None:
            x = x + sigma_x * rng.standard_normal(x.shape)
        x, v = plant.step(x, v, force, check=False)
        for moving_set in moving_sets.values():
            moving_set.step(plant.dt)
        if progress is not None:
            progress(t + 1, steps)
    return x, v


def simulate(
    controller: DampingController,
    dynamics: Any,
    plant: PointMass,
    x0: Any,
    v0: Any = None,
    *,
    steps: int,
    obstacles: ObstacleSet | None = None,
    velocity_noise: Any = 0.0,
    position_noise: Any = 0.0,
    measurement_noise: Any = 0.0,
    impulses: Sequence[Impulse] = (),
    seed: int | None = None,
    allow_unstable: bool = False,
    store_states: bool | Sequence[int] = True,
    progress: Callable[[int, int], None] | None = None,
) -> Trajectory:
    """Simulate ``B`` agents under ``controller`` following ``dynamics`` on ``plant``.

    Args:
        controller: A damping controller.
        dynamics: The desired velocity ``f(x)`` (e.g. a :class:`ModulationAvoider`).
        plant: The point-mass plant (its ``dt`` is the control period).
        x0: Initial positions, ``(N,)`` or ``(B, N)`` [m].
        v0: Initial velocities (default zero) [m/s].
        steps: Number of time steps ``T``.
        obstacles: Obstacles to measure ``Gamma`` and distance against (default: the
            controller's, else the dynamics'). Moving obstacles are advanced in place.
        velocity_noise: Std of Gaussian noise added to the true velocity every step
            [m/s]; scalar or ``(B,)``.
        position_noise: Std of Gaussian noise added to the true position every step [m].
        measurement_noise: Std of Gaussian noise on the velocity the controller sees
            [m/s] (the true velocity is unchanged).
        impulses: One-step external forces.
        seed: Seed of the noise generator (``numpy.random.default_rng``).
        allow_unstable: Skip the discrete-time stability check (appendix lemma), e.g. to
            show divergence; otherwise gains beyond ``2 min eig(M) / dt`` raise
            :class:`~passive_avoid.exceptions.UnstableGainsError`.
        store_states: Keep positions, velocities and forces of every step (memory
            ``~ 4 T B N`` floats); ``False`` keeps only norms, Gamma and distances; a
            sequence of agent indices keeps the states of those agents only (in that
            order, axis 1 of the stored arrays).
        progress: Called as ``progress(step, steps)`` after every step.
    """
    steps = as_count(steps, "steps")
    if not isinstance(controller, DampingController):
        raise InvalidParameterError(
            f"controller: expected a DampingController, got {describe(controller)}"
        )
    if not isinstance(plant, PointMass):
        raise InvalidParameterError(f"plant: expected a PointMass, got {describe(plant)}")
    if obstacles is not None and not isinstance(obstacles, ObstacleSet):
        raise InvalidParameterError(
            f"obstacles: expected an ObstacleSet or None, got {describe(obstacles)}"
        )
    if not as_flag(allow_unstable, "allow_unstable"):
        check_discrete_stability(controller, plant.mass, plant.dt)
    if progress is not None and not callable(progress):
        raise InvalidParameterError(
            f"progress: expected a callable or None, got {describe(progress)}"
        )
    field = as_velocity_field(dynamics, "dynamics")
    dim = field.dimension
    if dim is None:
        dim = infer_dimension(x0, "x0")
    # C order: the compiled kernels see one array type whatever the caller's layout
    x = np.array(np.atleast_2d(as_points(x0, "x0", dim)), dtype=np.float64, order="C")
    if x.ndim != 2:
        raise ShapeError(f"x0: expected shape (N,) or (B, N), got {np.shape(x0)}")
    batch = x.shape[0]
    if v0 is None:
        v = np.zeros_like(x)
    else:
        v0_points = as_points(v0, "v0", dim)
        if v0_points.shape != (dim,) and v0_points.shape != x.shape:
            raise ShapeError(
                f"v0: expected shape ({dim},) or x0's {x.shape}, got {tuple(v0_points.shape)}"
            )
        v = np.array(np.broadcast_to(v0_points, x.shape), dtype=np.float64, order="C")
    _check_dimensions(dim, controller, plant, obstacles)

    if obstacles is None:
        if isinstance(controller, ObstacleAwareController):
            obstacles = controller.obstacles
        elif isinstance(field, ModulationAvoider):
            obstacles = field.obstacles
    shared = (
        isinstance(field, ModulationAvoider)
        and isinstance(controller, ObstacleAwareController)
        and field.obstacles is controller.obstacles
        and (obstacles is None or obstacles is field.obstacles)
    )
    moving_sets = {
        id(s): s
        for s in (
            obstacles,
            getattr(field, "obstacles", None),
            getattr(controller, "obstacles", None),
        )
        if isinstance(s, ObstacleSet) and s.is_moving
    }

    sigma_v = _noise_levels(velocity_noise, batch, "velocity_noise")
    sigma_x = _noise_levels(position_noise, batch, "position_noise")
    sigma_m = _noise_levels(measurement_noise, batch, "measurement_noise")
    kicks = _impulse_table(impulses, steps, batch, dim)
    if seed is not None:
        seed = as_count(seed, "seed")
    rng = np.random.default_rng(seed)

    if isinstance(store_states, bool | np.bool_):
        keep: Any = slice(None) if store_states else None
        kept = batch if store_states else 0
    else:
        keep = np.asarray(store_states).reshape(-1)
        if keep.size == 0:
            keep = keep.astype(np.int64)
        if keep.dtype.kind not in "iu":
            raise InvalidParameterError(
                "store_states: expected True, False or a sequence of agent indices, got "
                f"{describe(store_states)}"
            )
        keep = keep.astype(np.int64)
        if keep.size and (keep.min() < 0 or keep.max() >= batch):
            raise InvalidParameterError(f"store_states: agent indices must be in 0..{batch - 1}")
        kept = keep.size
    storing = keep is not None

    def new(*shape):
        return np.empty(shape) if storing else None

    try:
        positions, velocities = new(steps + 1, kept, dim), new(steps + 1, kept, dim)
        desired, forces = new(steps, kept, dim), new(steps, kept, dim)
        force_norm = np.empty((steps, batch))
        gamma = np.full((steps + 1, batch), np.inf)
        distance = np.full((steps + 1, batch), np.inf)
    except (MemoryError, ValueError) as error:
        raise InvalidParameterError(
            f"steps: the records of {steps} steps x {batch} agents do not fit in memory "
            "(store_states=False keeps only norms, Gamma and distances)"
        ) from error

    shared_set = _shared_obstacles(field, controller, obstacles)
    fused = shared_set is not False and controller.gravity_compensation is None
    state = (x, v)
    if fused:
        state = _run_fused(
            controller, field, plant, shared_set, x, v, steps, sigma_v, sigma_x, sigma_m,
            kicks, rng, keep, storing, positions, velocities, desired, forces, force_norm,
            gamma, distance, moving_sets, progress,
        )  # fmt: skip
    else:
        state = _run_general(
            controller, field, plant, obstacles, shared, x, v, steps, sigma_v, sigma_x,
            sigma_m, kicks, rng, keep, storing, positions, velocities, desired, forces,
            force_norm, gamma, distance, moving_sets, progress,
        )  # fmt: skip
    x, v = state
    if obstacles is not None and len(obstacles):
        final = obstacles._evaluate(x)
        gamma[steps] = np.min(final.gamma, axis=-1)
        distance[steps] = np.min(final.distance, axis=-1)
    if storing:
        positions[steps], velocities[steps] = x[keep], v[keep]
    return Trajectory(
        time=plant.dt * np.arange(steps + 1),
        position=positions,
        velocity=velocities,
        desired_velocity=desired,
        force=forces,
        force_norm=force_norm,
        gamma=gamma,
        distance=distance,
        final_position=x,
        final_velocity=v,
        seed=seed,
    )


__all__ = ["Impulse", "Trajectory", "simulate"]
