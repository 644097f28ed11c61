"""Two-dimensional star (flower) obstacles."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import STAR
from .._validation import as_count, as_scalar
from ..exceptions import InvalidGeometryError, ShapeError
from .obstacle import Obstacle, check_lengths

#: Most lobes a star shape may have (keeps ``rho'(theta) ~ amplitude n_lobes`` finite).
MAX_LOBES = 10_000


class StarShape(Obstacle):
    """2-D flower ``rho(theta) = radius + amplitude cos(n_lobes theta) + margin``.

    ``theta`` is measured in the local frame. The reference point is the center (the
    shape is star-shaped around it because ``|amplitude| < radius`` is required).
    ``distance`` is the radial distance ``|x - c| - rho(theta)``.

    Args:
        center: Center [m], shape ``(2,)``.
        radius: Mean radius [m].
        amplitude: Lobe amplitude [m], ``|amplitude| < radius``.
        n_lobes: Number of lobes (positive integer).
        **kwargs: ``rotation`` (angle), ``margin``, ``distance_scaling``, velocities.
    """

    kind = STAR

    def __init__(
        self,
        center: Any,
        radius: float,
        amplitude: float,
        n_lobes: int,
        **kwargs: Any,
    ) -> None:
        if kwargs.get("reference_point") is not None:
            raise InvalidGeometryError(
                "reference_point: StarShape supports only its center as reference point"
            )
        super().__init__(center, **kwargs)
        if self.dimension != 2:
            raise ShapeError(f"center: StarShape is 2-D, got N = {self.dimension}")
        self._radius = as_scalar(radius, "radius", positive=True)
        check_lengths(self._radius, "radius")
        self._amplitude = as_scalar(amplitude, "amplitude")
        self._lobes = as_count(n_lobes, "n_lobes", minimum=1, maximum=MAX_LOBES)
        if not abs(self._amplitude) < self._radius:
            raise InvalidGeometryError(
                f"amplitude: |{self._amplitude}| must be < radius {self._radius} to stay "
                "star-shaped"
            )
        smallest = self._radius - abs(self._amplitude) + self.margin
        if smallest <= 0:
            raise InvalidGeometryError(f"margin: {self.margin} makes the star shape empty")
        check_lengths(smallest, "margin", "smallest radius, radius - |amplitude| + margin")

    @property
    def radius(self) -> float:
        """Mean radius without margin [m]."""
        return self._radius

    @property
    def amplitude(self) -> float:
        """Lobe amplitude [m]."""
        return self._amplitude

    @property
    def n_lobes(self) -> int:
        """Number of lobes."""
        return self._lobes

    @property
    def bounding_radius(self) -> float:
        return self._radius + abs(self._amplitude) + self.margin

    def _shape_parameters(self) -> np.ndarray:
        return np.array([self._radius + self.margin, self._amplitude, float(self._lobes), 0.0])
