"""The disturbance of the robot experiment: a push on the hand toward the cube.

The paper pushes the arm "towards the box" while it passes the box (sec. V-D, the force
peak at ~1.45 s). We apply a constant force on the ``panda_hand`` body (at its centre of
mass, MuJoCo's ``xfrc_applied``) for ``duration`` seconds centred at ``time``. Its
direction is fixed at push onset: from the TCP toward the cube centre, tilted by a small
random angle. Each trial draws its push (and start offset) once, from its seed, and every
condition of that trial gets the same draw (common random numbers).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..scenes import PandaScene


class Push(NamedTuple):
    """One push: a constant force during ``[start, end)``.

    Attributes:
        time: Centre of the push [s].
        duration: Length [s].
        magnitude: Force [N] (0: no push).
        tilt: Angle between the force and the TCP-to-cube-centre direction [rad].
        tilt_azimuth: Angle of the tilt about that direction [rad], measured from the
            component of world z orthogonal to it.
    """

    time: float
    duration: float
    magnitude: float
    tilt: float
    tilt_azimuth: float

    @property
    def start(self) -> float:
        return self.time - 0.5 * self.duration

    @property
    def end(self) -> float:
        return self.time + 0.5 * self.duration

    def direction(self, tcp: np.ndarray, cube_center: np.ndarray) -> np.ndarray:
        """Unit force direction for the TCP at ``tcp`` at push onset."""
        toward = np.asarray(cube_center, dtype=np.float64) - tcp
        toward /= np.linalg.norm(toward)
        reference = np.array([0.0, 0.0, 1.0])
        if abs(toward @ reference) > 0.9:
            reference = np.array([1.0, 0.0, 0.0])
        first = reference - (reference @ toward) * toward
        first /= np.linalg.norm(first)
        second = np.cross(toward, first)
        across = np.cos(self.tilt_azimuth) * first + np.sin(self.tilt_azimuth) * second
        return np.cos(self.tilt) * toward + np.sin(self.tilt) * across


class TrialDraw(NamedTuple):
    """The random part of one trial, shared by all conditions.

    Attributes:
        index: Trial number (0-based).
        start: Start position of the TCP [m], (3,).
        push: The push (applied in the pushed conditions only).
    """

    index: int
    start: np.ndarray
    push: Push


def nominal_push(scene: PandaScene) -> Push:
    """The scene file's push without randomisation."""
    p = scene.push
    return Push(p.time, p.duration, p.magnitude, 0.0, 0.0)


def draw_trials(scene: PandaScene, trials: int, seed: int) -> list[TrialDraw]:
    """``trials`` seeded draws of start offset, push timing, magnitude and direction.

    Trial ``i`` uses ``np.random.default_rng([seed, i])``, so a trial's draw does not
    depend on how many trials are run.
    """
    p, start_spec = scene.push, scene.start
    draws = []
    for index in range(trials):
        rng = np.random.default_rng([seed, index])
        start = np.asarray(start_spec.position) + start_spec.jitter * rng.standard_normal(3)
        push = Push(
            time=p.time + p.time_jitter * rng.uniform(-1.0, 1.0),
            duration=p.duration,
            magnitude=p.magnitude * (1.0 + p.magnitude_jitter * rng.uniform(-1.0, 1.0)),
            tilt=np.radians(p.direction_jitter) * rng.uniform(0.0, 1.0),
            tilt_azimuth=rng.uniform(0.0, 2.0 * np.pi),
        )
        draws.append(TrialDraw(index, start, push))
    return draws
