"""Obstacle-aware damping plus a stiffness term, made passive by an energy tank.

Beyond the paper: its discussion proposes an additional proportional term
(eq:control_command_proportional) for convergence to the attractor, and notes that the
passivity proof no longer holds with it. Energy tanks (Ferraguti et al. 2013, tank-based
variable impedance; Kronander & Billard 2016, passive interaction control with dynamical
systems) are the known remedy. ``docs/comparison.md`` describes the design and its results;
in short:

* The force is split into a dissipative part and an active part,
  ``tau_c = -D xdot + beta u`` with ``u = (1 - phi) D f + phi K (x_a - x)``: ``D`` is the
  damping matrix of any :class:`~passive_avoid.control.DampingController`
  (eq:damping_summation), so far from the attractor and with ``beta = 1`` the force is
  exactly ``D (f - xdot)`` (eq:control_command). Reading of eq:control_command_proportional
  (``D (f - xdot) + K(xi) (xi - xi^a)``): the sign is taken so that the spring pulls toward
  the attractor ``x_a``, and the state-dependent stiffness ``K(x) = phi K`` with
  ``phi = (1 - (|x - x_a| / R)^2)^2`` inside ``R = stiffness_radius`` (0 outside) hands
  the active part over from velocity following to the spring near the attractor: at
  ``x_a`` the law is the spring-damper ``-D xdot + K (x_a - x)``, which converges in
  discrete time under the bounds below, and far away it is the paper's law, so that the
  spring cannot pull the agent across obstacles. Adding the spring on top of ``D f``
  instead does not remove the discrete-time limit cycle of a rotating field
  (``docs/comparison.md``).
* A tank of level ``s`` [J] in ``[lower, upper]`` pays for every joule the force puts into
  the plant and stores every joule it takes out. The energy of one step is counted exactly
  for a force held over the step (zero-order hold) on ``M xddot = tau``:
  ``E = dt xdot^T tau + dt^2 tau^T M^-1 tau / 2`` (the change of kinetic energy it causes;
  the same for all three point-mass integrators, whose velocity update is the same).
  ``s <- min(upper, s - E)``; what does not fit is dissipated (``overflow``).
* ``beta`` switches the active part off smoothly as the tank runs low:
  ``beta = sigma(s)`` (``sigma`` the C1 smoothstep from 0 at ``lower`` to 1 at
  ``switch_level``) while the active part adds energy in the step (``E(beta = 1) >
  E(beta = 0)``), ``beta = 1`` while it takes energy out (refilling the tank), and in both
  cases no more than
  the largest ``beta`` for which ``s - E >= lower`` (a quadratic in ``beta``). ``beta = 0``
  always satisfies it: under the discrete bound ``dt M^-1 D <= 2`` (appendix lemma,
  checked at construction) pure damping never adds energy.

So the net energy the controller puts into the plant never exceeds ``initial_level -
lower``: the controller is passive with storage ``s``, in discrete time, whatever ``f``
and ``K``. The tank is state: one level per agent, advanced by every :meth:`force` call
(one call per control step); :meth:`diagnostics` evaluates a step without advancing it,
:meth:`reset` refills it.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._validation import as_float_array, as_scalar, as_vector, check_finite
from ..analysis.discrete import check_discrete_stability, smallest_mass
from ..exceptions import InvalidParameterError, ShapeError
from .controller import DampingController


class TankDiagnostics(NamedTuple):
    """One control step of :class:`EnergyTankController` for a batch (shape ``(...)``).

    Attributes:
        force: Control force ``-D xdot + beta u`` [N], ``(..., N)``.
        damping_force: The dissipative part ``-D xdot`` [N], ``(..., N)``.
        active_force: The active part before the switch,
            ``u = (1 - phi) D f + phi K (x_a - x)`` [N], ``(..., N)``.
        stiffness_force: Its spring part ``phi K (x_a - x)`` [N], ``(..., N)``.
        handover: ``phi`` in ``[0, 1]`` (1 at the attractor, 0 beyond ``R``), ``(...)``.
        switch: ``beta`` in ``[0, 1]`` (1: the active part fully on), ``(...)``.
        level: Tank level before the step [J], ``(...)``.
        next_level: Tank level after the step [J], ``(...)``.
        injected: Energy the force puts into the plant during the step [J] (negative:
            taken out and stored), ``(...)``.
        overflow: Energy not stored because the tank is full [J], ``(...)``.
        lower: Lower bound of the tank [J].
        upper: Upper bound (capacity) of the tank [J].
        switch_level: Level at and above which ``beta`` is not reduced [J].
    """

    force: np.ndarray
    damping_force: np.ndarray
    active_force: np.ndarray
    stiffness_force: np.ndarray
    handover: np.ndarray
    switch: np.ndarray
    level: np.ndarray
    next_level: np.ndarray
    injected: np.ndarray
    overflow: np.ndarray
    lower: float
    upper: float
    switch_level: float


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


class EnergyTankController:
    """``tau_c = -D xdot + beta ((1 - phi) D f + phi K (x_a - x))`` with an energy tank
    (see the module docstring for the design and the guarantee).

    Args:
        damping: The damping controller whose ``D`` is used (e.g. an
            :class:`~passive_avoid.control.ObstacleAwareController`); without a force cap
            or gravity compensation (the tank accounts for the force it builds itself).
        attractor: ``x_a`` [m], shape ``(N,)``.
        stiffness: ``K`` [N/m], a scalar (``K I``) or an SPD ``(N, N)`` matrix; 0 gives
            the passive damping controller with its non-passive part paid by the tank.
        dt: Control period [s] (the tank integrates over it).
        mass: Plant mass ``M`` [kg] (scalar or SPD matrix) for the exact energy of a step.
        initial_level: Tank level at the start and after :meth:`reset` [J].
        upper: Capacity of the tank [J] (default ``initial_level``).
        lower: Level the tank never goes below [J], >= 0.
        switch_level: Below this level the active part is switched off smoothly [J]
            (default ``lower + (upper - lower) / 10``).
        stiffness_radius: ``R`` [m]: the spring takes over within ``R`` of the attractor.
    """

    def __init__(
        self,
        damping: DampingController,
        attractor: Any,
        stiffness: Any,
        *,
        dt: float,
        mass: Any = 1.0,
        initial_level: float,
        upper: float | None = None,
        lower: float = 0.0,
        switch_level: float | None = None,
        stiffness_radius: float,
    ) -> None:
        if not isinstance(damping, DampingController):
            raise InvalidParameterError(
                f"damping: expected a DampingController, got {type(damping).__name__}"
            )
        if damping.max_force is not None or damping.gravity_compensation is not None:
            raise InvalidParameterError(
                "damping: a force cap or gravity compensation is not supported (the tank "
                "builds -D xdot + beta u from D itself and must account for every joule)"
            )
        self._damping = damping
        self._attractor = as_vector(attractor, "attractor")
        n = self._attractor.shape[0]
        k = as_float_array(stiffness, "stiffness")
        check_finite(k, "stiffness")
        if k.ndim == 0:
            k = float(k) * np.eye(n)
        if k.shape != (n, n):
            raise ShapeError(f"stiffness: expected a scalar or ({n}, {n}) matrix, got {k.shape}")
        if not np.allclose(k, k.T) or np.min(np.linalg.eigvalsh(k)) < 0:
            raise InvalidParameterError("stiffness: must be symmetric positive semidefinite")
        self._stiffness = np.array(k)
        self.dt = as_scalar(dt, "dt", positive=True)
        m = as_float_array(mass, "mass")
        smallest_mass(m)  # finite, SPD
        self.mass = float(m) if m.ndim == 0 else np.array(m)
        if m.ndim and m.shape != (n, n):
            raise ShapeError(f"mass: expected a scalar or ({n}, {n}) matrix, got {m.shape}")
        self._inverse_mass = np.eye(n) / float(m) if m.ndim == 0 else np.linalg.inv(m)
        check_discrete_stability(damping, m, self.dt)
        self.lower = as_scalar(lower, "lower", nonnegative=True)
        self.initial_level = as_scalar(initial_level, "initial_level", nonnegative=True)
        self.upper = self.initial_level if upper is None else as_scalar(upper, "upper")
        if not self.lower <= self.initial_level <= self.upper:
            raise InvalidParameterError(
                f"initial_level: expected lower <= initial_level <= upper, got {self.lower} "
                f"<= {self.initial_level} <= {self.upper}"
            )
        if switch_level is None:
            switch_level = self.lower + 0.1 * (self.upper - self.lower)
        self.switch_level = as_scalar(switch_level, "switch_level")
        if not self.lower < self.switch_level:
            raise InvalidParameterError(
                f"switch_level: must be above lower = {self.lower}, got {self.switch_level}"
            )
        self.stiffness_radius = as_scalar(stiffness_radius, "stiffness_radius", positive=True)
        self._level: np.ndarray | None = None

    # -- parameters ------------------------------------------------------------------------
    @property
    def damping(self) -> DampingController:
        """The damping controller whose ``D`` is used."""
        return self._damping

    @property
    def attractor(self) -> np.ndarray:
        """``x_a`` [m]."""
        return self._attractor.copy()

    @property
    def stiffness(self) -> np.ndarray:
        """``K`` [N/m], ``(N, N)``."""
        return self._stiffness.copy()

    @property
    def damping_values(self) -> tuple[float, ...]:
        """The damping values of ``D`` (for the discrete-time check of ``simulate``)."""
        return self._damping.damping_values

    @property
    def obstacles(self) -> Any:
        """The damping controller's obstacles (``None`` for the baseline)."""
        return getattr(self._damping, "obstacles", None)

    # -- state -----------------------------------------------------------------------------
    @property
    def level(self) -> np.ndarray | None:
        """Tank level of each agent [J] (a copy), ``None`` before the first step."""
        return None if self._level is None else self._level.copy()

    def reset(self, level: Any = None) -> None:
        """Refill the tank: to ``initial_level`` for the batch of the next call (``None``),
        or to the given level(s) [J] (scalar, or one per agent)."""
        if level is None:
            self._level = None
            return
        values = np.array(as_float_array(level, "level"), dtype=np.float64)
        check_finite(values, "level")
        if np.any(values < self.lower) or np.any(values > self.upper):
            raise InvalidParameterError(
                f"level: must lie in [lower, upper] = [{self.lower}, {self.upper}]"
            )
        self._level = values

    # -- the control law -------------------------------------------------------------------
    def force(self, x: Any, xdot: Any, f: Any) -> np.ndarray:
        """The control force [N], ``(..., N)``; advances the tank by one step."""
        result = self.diagnostics(x, xdot, f)
        self._level = result.next_level
        return result.force

    def diagnostics(self, x: Any, xdot: Any, f: Any, level: Any = None) -> TankDiagnostics:
        """One step at the given states without advancing the tank.

        Args:
            x, xdot, f: Positions [m], velocities [m/s], desired velocities [m/s],
                ``(..., N)``.
            level: Tank level(s) before the step [J]; default the current state (or
                ``initial_level`` before the first step).
        """
        d = self._damping.damping(x, xdot, f)  # validates the states
        xs = np.asarray(x, dtype=np.float64)
        vs = np.asarray(xdot, dtype=np.float64)
        fs = np.asarray(f, dtype=np.float64)
        batch = d.shape[:-2]
        if level is None:
            level = self._level if self._level is not None else self.initial_level
        s = np.array(as_float_array(level, "level"), dtype=np.float64)
        check_finite(s, "level")
        if s.ndim and s.shape != batch:
            raise ShapeError(
                f"level: the tank holds {s.shape} agents, the states {batch}; call reset() "
                "before a batch of another size"
            )
        s = np.broadcast_to(s, batch).copy()
        xs, vs, fs = (np.broadcast_to(a, (*batch, d.shape[-1])) for a in (xs, vs, fs))
        damping_force = -np.einsum("...ij,...j->...i", d, vs)
        error = self._attractor - xs
        r2 = np.einsum("...i,...i->...", error, error) / self.stiffness_radius**2
        phi = np.maximum(1.0 - r2, 0.0) ** 2
        spring = phi[..., None] * np.einsum("ij,...j->...i", self._stiffness, error)
        active = (1.0 - phi)[..., None] * np.einsum("...ij,...j->...i", d, fs) + spring
        dt, mi = self.dt, self._inverse_mass

        def quad(a, b):
            return np.einsum("...i,ij,...j->...", a, mi, b)

        e0 = dt * np.einsum("...i,...i->...", vs, damping_force) + 0.5 * dt**2 * quad(
            damping_force, damping_force
        )
        e1 = dt * np.einsum("...i,...i->...", vs, active) + dt**2 * quad(damping_force, active)
        e2 = 0.5 * dt**2 * quad(active, active)
        target = np.where(
            e1 + e2 > 0.0,  # the active part adds energy in this step
            _smoothstep((s - self.lower) / (self.switch_level - self.lower)),
            1.0,
        )
        # largest beta with e0 + beta e1 + beta^2 e2 <= s - lower (beta = 0 satisfies it)
        room = np.maximum(s - self.lower - e0, 0.0)
        disc = np.sqrt(e1 * e1 + 4.0 * e2 * room)
        with np.errstate(divide="ignore", invalid="ignore"):
            positive = np.where(
                e1 + disc > 0, 2.0 * room / (e1 + disc), np.where(e2 > 0, 0.0, np.inf)
            )
            negative = np.where(e2 > 0, (disc - e1) / (2.0 * e2), np.inf)
        largest = np.where(e1 >= 0, positive, negative)
        beta = np.clip(np.minimum(target, largest), 0.0, 1.0)
        total = damping_force + beta[..., None] * active
        injected = dt * np.einsum("...i,...i->...", vs, total) + 0.5 * dt**2 * quad(total, total)
        after = s - injected
        # rounding: the quadratic bound holds exactly in real numbers
        after = np.maximum(after, self.lower)
        next_level = np.minimum(after, self.upper)
        return TankDiagnostics(
            force=total,
            damping_force=damping_force,
            active_force=active,
            stiffness_force=spring,
            handover=phi,
            switch=beta,
            level=s,
            next_level=next_level,
            injected=injected,
            overflow=after - next_level,
            lower=self.lower,
            upper=self.upper,
            switch_level=self.switch_level,
        )

    def __repr__(self) -> str:
        return (
            f"EnergyTankController({self._damping!r}, stiffness={self._stiffness.tolist()}, "
            f"tank [{self.lower}, {self.upper}] J)"
        )


__all__ = ["EnergyTankController", "TankDiagnostics"]
