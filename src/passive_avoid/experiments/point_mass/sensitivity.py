"""The choices that can flip a point-mass claim, re-run as scene variants.

For a built-in scene with claims, :func:`run_sensitivity` re-evaluates the claims under
each alternative reading that applies to it:

* **noise order** (velocity-noise sweeps): the paper adds the noise "before computing the
  control force", which also reads as noise on the velocity the controller *sees*
  (``[experiment] noise = "measurement"``); the main run adds it to the true velocity
  after the force is computed (a persistent disturbance, the authors' scripts);
* **box distance** (scenes with boxes): the paper's ray formula
  (``obstacles[i].distance = "ray"``) instead of the exact Euclidean distance;
* **integration**: the authors' trapezoid position update instead of the paper's Euler
  update (``plant.integrator``); the discrete-time scenes run both updates already, so
  their claims are re-read from the same runs.

Variants are built with :func:`~passive_avoid.experiments.scenes.with_values` and run with
the same seed (the same noise sequences as the main run at equal epochs).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..claims import PER_INTEGRATOR, check_claims, has_claims
from ..reporting.sensitivity import Choice, Reading
from ..scenes import Scene, with_values
from .runner import SceneResult, run_scene

#: Epochs of a sensitivity re-run unless the full tables are asked for (the main run
#: keeps its own epochs).
QUICK_EPOCHS = 200

NOISE_ORDER = "noise order"
BOX_DISTANCE = "box distance"
INTEGRATION = "integration"

QUESTIONS = {
    NOISE_ORDER: "The paper adds the velocity noise 'before computing the control force'. "
    "Read as a persistent disturbance of the true velocity (the main run, as in the "
    "authors' scripts) or as noise on the velocity the controller sees (measurement "
    "noise; the true velocity is not disturbed):",
    BOX_DISTANCE: "Boxes measured with the exact Euclidean distance to the inflated box "
    "(the main run, as in the authors' box scenes) or with the paper's ray formula "
    "(eq:distance_function):",
    INTEGRATION: "Positions updated with the paper's explicit Euler step "
    "(eq:discrete_time_dynamics, the main run) or with the trapezoid rule of the authors' "
    "scripts:",
}


def _other_integrator(name: str) -> str:
    return "trapezoid" if name == "euler" else "euler"


def _labels(name: str) -> str:
    return {"euler": "Euler", "trapezoid": "trapezoid"}[name]


def variants(scene: Scene) -> list[tuple[str, str, str, dict[str, Any]]]:
    """``(choice, label, setting, changes)`` of the re-runs that apply to ``scene``."""
    out = []
    experiment = scene.experiment
    if experiment.kind == "noise_sweep" and experiment.noise in ("velocity", "measurement"):
        other = "measurement" if experiment.noise == "velocity" else "velocity"
        label = "measurement noise" if other == "measurement" else "persistent disturbance"
        out.append(
            (NOISE_ORDER, label, f'experiment.noise = "{other}"', {"experiment.noise": other})
        )
    boxes = [
        i
        for i, table in enumerate(scene.to_dict().get("obstacles", []))
        if table.get("type") == "cuboid" and table.get("distance", "euclidean") == "euclidean"
    ]
    if boxes:
        changes = {f"obstacles[{i}].distance": "ray" for i in boxes}
        out.append((BOX_DISTANCE, "ray formula", 'obstacles[*].distance = "ray"', changes))
    if experiment.kind != "gain_sweep":
        other = _other_integrator(scene.plant.integrator)
        out.append(
            (
                INTEGRATION,
                _labels(other),
                f'plant.integrator = "{other}"',
                {"plant.integrator": other},
            )
        )
    return out


def _reference(choice: str, scene: Scene) -> str:
    if choice == NOISE_ORDER:
        return (
            "persistent disturbance"
            if scene.experiment.noise == "velocity"
            else "measurement noise"
        )
    if choice == BOX_DISTANCE:
        return "Euclidean"
    return _labels(scene.plant.integrator)


def run_sensitivity(
    result: SceneResult,
    epochs: int,
    seed: int,
    progress: Callable[[str], None] | None = None,
) -> list[Choice]:
    """The choices that apply to ``result``'s scene, each with its re-evaluated claims.

    ``epochs`` is the size of the re-runs of noise sweeps (disturbance and gain-sweep
    scenes are deterministic). Returns [] for scenes the paper makes no claims about.
    """
    scene = result.scene
    if not has_claims(scene.name):
        return []
    experiment = scene.name.replace("_", " ")
    choices = []
    if scene.name in PER_INTEGRATOR:
        integrators = scene.experiment.integrators or (scene.plant.integrator,)
        other = _other_integrator(scene.plant.integrator)
        if other in integrators:
            reading = Reading(
                _labels(other),
                f"{other} runs of the sweep",
                tuple(check_claims(result, other)),
                "same runs",
            )
            choices.append(
                Choice(
                    INTEGRATION,
                    QUESTIONS[INTEGRATION],
                    _labels(scene.plant.integrator),
                    (reading,),
                    experiment,
                )
            )
    for choice, label, setting, changes in variants(scene):
        variant = with_values(scene, changes)
        if progress is not None:
            progress(f"{scene.name}: {setting}")
        rerun = run_scene(variant, epochs=epochs, seed=seed)
        size = f"{epochs} epochs" if scene.experiment.kind == "noise_sweep" else "one run"
        reading = Reading(label, setting, tuple(check_claims(rerun)), size)
        choices.append(
            Choice(choice, QUESTIONS[choice], _reference(choice, scene), (reading,), experiment)
        )
    return choices
