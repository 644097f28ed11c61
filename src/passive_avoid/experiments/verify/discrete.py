"""The discrete-time bound on sampled states (the paper's appendix lemma)."""

from __future__ import annotations

import numpy as np

from ...analysis import discrete_stability_bound, velocity_error_eigenvalues
from .result import CheckResult


def check_discrete(subject: str, controller, plant, states) -> CheckResult:
    """Eigenvalues of ``I - dt M^{-1} D`` (eq:discrete_time_proof) over sampled states."""
    x, xdot, f = states
    damping = controller.damping(x, xdot, f)
    eigenvalues = velocity_error_eigenvalues(damping, plant.mass, plant.dt).real
    radius = float(np.max(np.abs(eigenvalues)))
    bound = discrete_stability_bound(plant.mass, plant.dt)
    largest = max(controller.damping_values)
    inside = largest <= bound * (1 + 1e-12)
    return CheckResult(
        "discrete bound",
        subject,
        "appendix lemma: s <= 2 min eig(M) / dt keeps every eigenvalue of I - dt M^-1 D in "
        "[-1, 1]",
        "holds" if inside else "fails",
        "holds" if radius <= 1 + 1e-12 else "fails",
        f"largest |eigenvalue| {radius:.4f} over {len(x)} states (damping values up to "
        f"{largest:g}, bound {bound:g} N s/m)",
        {
            "spectral_radius": radius,
            "min_eigenvalue": float(eigenvalues.min()),
            "bound": bound,
            "largest_damping": largest,
            "states": len(x),
        },
    )
