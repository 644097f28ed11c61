"""Head-to-head comparison (``passive-avoid compare``): velocity-preserving, obstacle-aware
(ours), the authors' formula, a CBF safety filter on the velocity-preserving controller
and the energy-tank controller, on the qualitative, velocity-noise and position-noise
scenes and the Panda push scene. ``docs/comparison.md`` explains the choices and reads
the results.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..scenes import PANDA_SCENE, load_scene
from .controllers import CONTROLLERS, LABELS, build
from .point_mass import SceneRuns, run_scene

#: The point-mass scenes of the comparison.
SCENES = ("qualitative", "velocity_noise", "position_noise")
#: Epochs per noise level of ``--quick``; Panda trials of the quick and the full run.
QUICK_EPOCHS = 10
QUICK_TRIALS = 1
FULL_TRIALS = 10


def run_compare(out: Path, *, epochs: int, seed: int = 0, quick: bool = False,
                command: str = "", progress=None) -> Path:  # fmt: skip
    """Run the comparison and write its outputs into ``out`` (replaced by the caller)."""
    from ...robots.panda import simulation_available
    from .report import write_report

    started = time.perf_counter()
    scenes = {name: load_scene(name) for name in SCENES}
    results: list[SceneRuns] = [run_scene(s, epochs, seed, progress=progress)
                                for s in scenes.values()]  # fmt: skip
    panda_rows, note = [], ""
    if simulation_available():
        from .panda import run_panda

        trials = QUICK_TRIALS if quick else FULL_TRIALS
        panda_rows, _ = run_panda(load_scene(PANDA_SCENE), trials, seed, progress)
    else:
        note = "skipped: MuJoCo or example-robot-data is not installed (`[sim]` extra)"
    return write_report(results, scenes, panda_rows, out, command=command, seed=seed,
                        epochs=epochs, elapsed=time.perf_counter() - started,
                        panda_note=note)  # fmt: skip


__all__ = ["CONTROLLERS", "LABELS", "SCENES", "SceneRuns", "build", "run_compare", "run_scene"]
