"""Closed-loop simulation of many agents at once (paper sec. V).

Per step ``t`` (the authors' loop): ``f = ds(x)``, ``F = ctrl.force(x, xdot_measured, f)``,
then the disturbances (impulse forces, velocity noise and position noise, all persistent:
they change the true state), then ``plant.step``. Every agent of the batch is simulated in
the same array operations; noise levels may differ per agent.

When the velocity field, the controller and the plant all offer a compiled form
(``.compiled``) and share one obstacle set, each step is a single compiled kernel;
otherwise the same loop runs through their public calls. Both give the same numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, NamedTuple

import numpy as np

from ._core import closed_loop_step
from ._validation import (
    as_count,
    as_flag,
    as_float_array,
    as_points,
    as_scalar,
    behaved,
    check_finite,
    describe,
    infer_dimension,
)
from .analysis.discrete import check_discrete_stability
from .avoidance import VelocityField, as_velocity_field
from .exceptions import InvalidParameterError, ShapeError
from .obstacles import CompiledObstacles, ObstacleSet
from .plants import Plant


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


class _Run(NamedTuple):
    """What a loop of :func:`simulate` reads and writes (one record row per step)."""

    field: VelocityField
    controller: Any
    plant: Any
    obstacles: ObstacleSet | None
    steps: int
    sigma_v: np.ndarray | None
    sigma_x: np.ndarray | None
    sigma_m: np.ndarray | None
    kicks: dict[int, np.ndarray]
    rng: np.random.Generator
    keep: Any
    records: dict[str, Any]
    moving: list[ObstacleSet]
    progress: Callable[[int, int], None] | None


def _obstacle_sets(*parts: Any) -> list[ObstacleSet]:
    """The distinct obstacle sets of the parts (a part's public ``obstacles``, or itself)."""
    found: list[ObstacleSet] = []
    for part in parts:
        candidate = part if isinstance(part, ObstacleSet) else getattr(part, "obstacles", None)
        if isinstance(candidate, ObstacleSet) and all(candidate is not s for s in found):
            found.append(candidate)
    return found


def _fused_forms(run: _Run):
    """The compiled forms of field, controller and plant if the loop can be fused: each
    has one, and every obstacle set involved is the same one."""
    field = run.field.compiled
    control = getattr(run.controller, "compiled", None)
    plant = getattr(run.plant, "compiled", None)
    if field is None or control is None or plant is None:
        return None
    if run.obstacles is not None and run.obstacles.compiled is None:
        return None  # recorded obstacles without a compiled form (a point cloud)
    forms = [o for o in (field.obstacles, control.obstacles) if o is not None]
    if run.obstacles is not None:
        forms.append(run.obstacles.compiled)
    if any(f is not forms[0] for f in forms[1:]):
        return None
    return field, control, plant, forms[0] if forms else None


def _store(run: _Run, t: int, x: np.ndarray, v: np.ndarray) -> None:
    if run.keep is not None:
        run.records["position"][t], run.records["velocity"][t] = x[run.keep], v[run.keep]


def _after_step(run: _Run, t: int) -> None:
    for moving_set in run.moving:
        moving_set.step(run.plant.dt)
    if run.progress is not None:
        run.progress(t + 1, run.steps)


def _fused_loop(run: _Run, forms, x: np.ndarray, v: np.ndarray):
    """The loop on :func:`closed_loop_step` (one compiled kernel per step)."""
    field, control, plant, shared = forms
    batch, dim = x.shape
    if shared is None:
        shared = CompiledObstacles(np.zeros(0, dtype=np.int64), np.zeros((0, 1)), False, dim)
    empty = np.zeros((0, dim))
    no_levels = np.zeros(0)
    inverse = plant.inverse_matrix(dim)
    f_t, force_t, total = (np.empty((batch, dim)) for _ in range(3))
    x_next, v_next = np.empty_like(x), np.empty_like(v)
    # noise is drawn into buffers allocated once (same numbers as fresh arrays; a new
    # 10 000 x 2 array per step costs page faults)
    noise_m = empty if run.sigma_m is None else np.empty_like(x)
    noise_v = empty if run.sigma_v is None else np.empty_like(x)
    noise_x = empty if run.sigma_x is None else np.empty_like(x)
    seen = v if run.sigma_m is None else np.empty_like(x)
    records = run.records
    for t in range(run.steps):
        _store(run, t, x, v)
        if run.sigma_m is None:
            seen = v
        else:
            run.rng.standard_normal(out=noise_m)
            np.multiply(run.sigma_m, noise_m, out=seen)
            seen += v
        for draw in (noise_v, noise_x):
            if draw.shape[0]:
                run.rng.standard_normal(out=draw)
        closed_loop_step(
            batch, x, v, seen, shared.kinds, shared.parameters, field.obstacles is not None,
            control.obstacles is not None, shared.moving, field.kind, field.parameters, empty,
            field.tail_effect, control.parameters, run.kicks.get(t, empty), noise_v,
            no_levels if run.sigma_v is None else run.sigma_v[:, 0], noise_x,
            no_levels if run.sigma_x is None else run.sigma_x[:, 0], inverse, plant.dt,
            plant.scheme, f_t, force_t, total, records["force_norm"][t], records["gamma"][t],
            records["distance"][t], x_next, v_next, dimension=dim,
        )  # fmt: skip
        if run.obstacles is None or not len(run.obstacles):
            records["gamma"][t], records["distance"][t] = np.inf, np.inf
        if run.keep is not None:
            records["desired_velocity"][t], records["force"][t] = f_t[run.keep], force_t[run.keep]
        x, x_next = x_next, x
        v, v_next = v_next, v
        _after_step(run, t)
    return x, v


def _general_loop(run: _Run, x: np.ndarray, v: np.ndarray):
    """The loop through the public calls: ``ds(x)``, ``ctrl.force``, ``plant.step``."""
    records = run.records
    for t in range(run.steps):
        if run.obstacles is not None and len(run.obstacles):
            geometry = run.obstacles.evaluate(x)
            records["gamma"][t] = np.min(geometry.gamma, axis=-1)
            records["distance"][t] = np.min(geometry.distance, axis=-1)
        _store(run, t, x, v)
        f = _batch(run.field(x), x.shape, "dynamics(x)")
        seen = v if run.sigma_m is None else v + run.sigma_m * run.rng.standard_normal(x.shape)
        force = _batch(run.controller.force(x, seen, f), x.shape, "controller.force(x, xdot, f)")
        if run.keep is not None:
            records["desired_velocity"][t], records["force"][t] = f[run.keep], force[run.keep]
        records["force_norm"][t] = np.sqrt(np.einsum("ij,ij->i", force, force))
        if t in run.kicks:
            force = force + run.kicks[t]
        if run.sigma_v is not None:
            v = v + run.sigma_v * run.rng.standard_normal(x.shape)
        if run.sigma_x is not None:
            x = x + run.sigma_x * run.rng.standard_normal(x.shape)
        state = run.plant.step(x, v, force)
        x = _batch(state[0], x.shape, "plant.step(...) position")
        v = _batch(state[1], x.shape, "plant.step(...) velocity")
        _after_step(run, t)
    return x, v


def _batch(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    """A component's output as a behaved float64 ``(B, N)`` array of the states' shape."""
    array = behaved(as_float_array(value, name))
    if array.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {tuple(array.shape)}")
    return array


def _check_plant(plant: Any) -> float:
    """``plant.dt``, or :class:`InvalidParameterError` if ``plant`` is not a :class:`Plant`."""
    if not isinstance(plant, Plant) or not callable(getattr(plant, "step", None)):
        raise InvalidParameterError(
            "plant: expected a Plant (attributes dt and dimension, a method "
            f"step(x, xdot, force) -> (x, xdot)), got {describe(plant)}"
        )
    return as_scalar(plant.dt, "plant.dt", positive=True)


def _initial_state(x0: Any, v0: Any, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """``x0``, ``v0`` as C-ordered ``(B, N)`` arrays (the kernels see one array type)."""
    x = np.array(np.atleast_2d(as_points(x0, "x0", dim)), dtype=np.float64, order="C")
    if x.ndim != 2:
        raise ShapeError(f"x0: expected shape (N,) or (B, N), got {np.shape(x0)}")
    if v0 is None:
        return x, np.zeros_like(x)
    v0_points = as_points(v0, "v0", dim)
    if v0_points.shape != (dim,) and v0_points.shape != x.shape:
        raise ShapeError(
            f"v0: expected shape ({dim},) or x0's {x.shape}, got {tuple(v0_points.shape)}"
        )
    return x, np.array(np.broadcast_to(v0_points, x.shape), dtype=np.float64, order="C")


def _check_dimensions(dim: int, obstacles, controller, field, plant) -> list[ObstacleSet]:
    """Every obstacle set involved, each checked to live in the states' dimension."""
    parts = (("obstacles", obstacles), ("controller.obstacles", controller),
             ("dynamics.obstacles", field))  # fmt: skip
    for name, part in parts:
        for candidate in _obstacle_sets(part):
            if candidate.dimension != dim:
                raise ShapeError(
                    f"{name}: dimension {candidate.dimension} does not match the states' "
                    f"dimension {dim}"
                )
    if plant.dimension is not None and plant.dimension != dim:
        raise ShapeError(f"plant: dimension {plant.dimension} does not match the states' {dim}")
    return _obstacle_sets(obstacles, controller, field)


def _records(store_states: Any, steps: int, batch: int, dim: int) -> tuple[Any, dict[str, Any]]:
    """Which agents' states to keep (an index, or ``None``), and the record arrays."""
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
    try:
        return keep, {
            "position": np.empty((steps + 1, kept, dim)) if storing else None,
            "velocity": np.empty((steps + 1, kept, dim)) if storing else None,
            "desired_velocity": np.empty((steps, kept, dim)) if storing else None,
            "force": np.empty((steps, kept, dim)) if storing else None,
            "force_norm": np.empty((steps, batch)),
            "gamma": np.full((steps + 1, batch), np.inf),
            "distance": np.full((steps + 1, batch), np.inf),
        }
    except (MemoryError, ValueError) as error:
        raise InvalidParameterError(
            f"steps: the records of {steps} steps x {batch} agents do not fit in memory "
            "(store_states=False keeps only norms, Gamma and distances)"
        ) from error


def simulate(
    controller: Any,
    dynamics: Any,
    plant: Any,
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

    Per step: ``f = dynamics(x)``; ``F = controller.force(x, xdot_seen, f)``; the impulse
    of the step is added to ``F``; velocity noise, then position noise change the true
    state; ``x, xdot = plant.step(x, xdot, F)``; moving obstacles advance by ``plant.dt``.
    The generator ``numpy.random.default_rng(seed)`` draws, per step and in this order,
    ``standard_normal((B, N))`` for the measurement, velocity and position noise whose
    level is non-zero.

    Args:
        controller: Any object with ``force(x, xdot, f) -> (B, N)`` [N], e.g. a
            :class:`~passive_avoid.control.DampingController`.
        dynamics: The desired velocity ``f(x)``: a :class:`VelocityField` (e.g. a
            :class:`~passive_avoid.avoidance.ModulationAvoider`) or any callable
            ``(B, N) -> (B, N)`` [m/s].
        plant: A :class:`~passive_avoid.plants.Plant` (``dt`` is the control period), e.g.
            :class:`~passive_avoid.plants.PointMass`.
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
            :class:`~passive_avoid.exceptions.UnstableGainsError` (checked for controllers
            with ``damping_values`` on plants with a ``mass``).
        store_states: Keep positions, velocities and forces of every step (memory
            ``~ 4 T B N`` floats); ``False`` keeps only norms, Gamma and distances; a
            sequence of agent indices keeps the states of those agents only (in that
            order, axis 1 of the stored arrays).
        progress: Called as ``progress(step, steps)`` after every step.
    """
    steps = as_count(steps, "steps")
    if not callable(getattr(controller, "force", None)):
        raise InvalidParameterError(
            f"controller: expected an object with force(x, xdot, f), got {describe(controller)}"
        )
    dt = _check_plant(plant)
    if obstacles is not None and not isinstance(obstacles, ObstacleSet):
        raise InvalidParameterError(
            f"obstacles: expected an ObstacleSet or None, got {describe(obstacles)}"
        )
    if progress is not None and not callable(progress):
        raise InvalidParameterError(
            f"progress: expected a callable or None, got {describe(progress)}"
        )
    field = as_velocity_field(dynamics, "dynamics")
    gains = getattr(controller, "damping_values", None)
    if not as_flag(allow_unstable, "allow_unstable") and gains is not None:
        mass = getattr(plant, "mass", None)
        if mass is not None:
            check_discrete_stability(controller, mass, dt)
    dim = field.dimension if field.dimension is not None else plant.dimension
    if dim is None:
        dim = infer_dimension(x0, "x0")
    x, v = _initial_state(x0, v0, dim)
    batch = x.shape[0]
    sets = _check_dimensions(dim, obstacles, controller, field, plant)
    if obstacles is None:
        recorded = _obstacle_sets(controller) or _obstacle_sets(field)
        obstacles = recorded[0] if recorded else None

    sigma_v = _noise_levels(velocity_noise, batch, "velocity_noise")
    sigma_x = _noise_levels(position_noise, batch, "position_noise")
    sigma_m = _noise_levels(measurement_noise, batch, "measurement_noise")
    kicks = _impulse_table(impulses, steps, batch, dim)
    if seed is not None:
        seed = as_count(seed, "seed")
    rng = np.random.default_rng(seed)

    keep, records = _records(store_states, steps, batch, dim)

    moving = [s for s in sets if s.is_moving]
    run = _Run(field, controller, plant, obstacles, steps, sigma_v, sigma_x, sigma_m, kicks,
               rng, keep, records, moving, progress)  # fmt: skip
    forms = _fused_forms(run)
    x, v = _general_loop(run, x, v) if forms is None else _fused_loop(run, forms, x, v)
    if obstacles is not None and len(obstacles):
        final = obstacles.evaluate(x)
        records["gamma"][steps] = np.min(final.gamma, axis=-1)
        records["distance"][steps] = np.min(final.distance, axis=-1)
    _store(run, steps, x, v)
    return Trajectory(
        time=dt * np.arange(steps + 1),
        final_position=x,
        final_velocity=v,
        seed=seed,
        **records,
    )


__all__ = ["Impulse", "Trajectory", "simulate"]
