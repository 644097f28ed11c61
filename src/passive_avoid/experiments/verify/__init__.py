"""The paper's guarantees as executable checks (``passive-avoid verify``).

For each controller of a scene: passivity outside the non-passive region
(eq:passivity_condition), the discrete energy balance and BIBO behaviour under bounded
disturbances (theorem:passivity), the eigenvalues of ``I - dt M^-1 D`` (appendix lemma),
the flat-wall collision bound (lemma:damping_collision_avoidance) and continuity of the
force across every switching surface; for a Panda scene with a whole-arm condition (needs
``[sim]``), whole-arm passivity on sampled arm states and the per-trial energy balance
(:mod:`.whole_arm`). Checks whose assumptions are violated on purpose
(gains above the bound, the marginal gain on the bound) are expected to fail, and the
report says so.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ... import __version__
from ...control import ObstacleAwareController
from ..reporting.report import jsonable, now, provenance
from ..reporting.tables import markdown_table
from ..scenes import PandaScene, Scene, load_scene
from .collision import check_collision
from .continuity import check_continuity
from .discrete import check_discrete
from .energy import check_energy
from .passivity import check_passivity
from .result import CheckResult
from .sampling import sample_states
from .tank import check_tank

#: Built-in scenes with controllers, checked by default.
DEFAULT_SCENES = ("qualitative", "velocity_noise", "position_noise")


class Verification(NamedTuple):
    """All checks of one run of :func:`verify`."""

    results: list[CheckResult]
    scenes: list[str]
    samples: int
    seed: int

    @property
    def unexpected(self) -> list[CheckResult]:
        return [r for r in self.results if not r.as_expected]


def verify_scene(
    scene: Scene | PandaScene, samples: int = 2000, seed: int = 0
) -> list[CheckResult]:
    """Every check for every controller of ``scene`` (a Panda scene: the whole-arm checks)."""
    if isinstance(scene, PandaScene):
        from .whole_arm import verify_panda

        return verify_panda(scene, samples, seed)
    rng = np.random.default_rng(seed)
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    plant = scene.build_plant()
    states = sample_states(scene, field, samples, rng)
    starts = np.array(scene.start.positions)
    results: list[CheckResult] = []
    for spec in scene.controllers:
        controller = spec.build(obstacles)
        subject = f"{scene.name} / {spec.name}"
        results += check_passivity(subject, controller, states)
        results.append(check_discrete(subject, controller, plant, states))
        results += check_energy(subject, controller, field, plant, starts, rng)
        results += check_continuity(subject, controller, rng)
        attractor = (
            None if scene.dynamics.attractor is None else np.array(scene.dynamics.attractor)
        )
        results += check_tank(subject, controller, field, plant, starts, attractor, rng)
        if isinstance(controller, ObstacleAwareController):
            scale = 1.1 * 2.0 * plant.smallest_mass / plant.dt / max(controller.damping_values)
            above = ObstacleAwareController(
                obstacles,
                controller.s_obstacle * scale,
                controller.s_follow * scale,
                controller.s_compliant * scale,
                controller.gamma_critical,
            )
            results.append(
                check_discrete(f"{subject} x{scale:.3g} (above the bound)", above, plant, states)
            )
            results += check_collision(
                controller.s_obstacle,
                controller.s_follow,
                controller.s_compliant,
                controller.gamma_critical,
                plant.smallest_mass,
            )
    return results


def verify(
    scenes=DEFAULT_SCENES, samples: int = 2000, seed: int = 0, progress=None
) -> Verification:
    """Run :func:`verify_scene` on built-in scene names or scene files."""
    results, names = [], []
    for reference in scenes:
        scene = load_scene(reference)
        if progress is not None:
            progress(scene.name)
        results += verify_scene(scene, samples, seed)
        names.append(scene.name)
    return Verification(results, names, samples, seed)


def write_report(verification: Verification, out: Path, command: str = "") -> Path:
    """``out/verification.md`` and ``out/verification.json``; returns the Markdown path."""
    out.mkdir(parents=True, exist_ok=True)
    results = verification.results
    expected_failures = [r for r in results if r.expected == "fails"]
    assumed = [r for r in results if r.expected == "holds"]
    lines = [
        "# passive-avoid: verification of the paper's guarantees",
        "",
        *(f"- {line}" for line in provenance(command, now())),
        f"- scenes: {', '.join(verification.scenes)}; {verification.samples} sampled states "
        f"per scene; seed {verification.seed}",
        "",
        "## Summary",
        "",
        f"- {len(results)} checks; {sum(r.as_expected for r in results)} as expected, "
        f"**{len(verification.unexpected)} unexpected**.",
        f"- Where the paper's assumptions hold: "
        f"{sum(r.outcome == 'holds' for r in assumed)} of {len(assumed)} hold, "
        f"{sum(r.outcome == 'fails' for r in assumed)} fail.",
        f"- Where they are violated on purpose (gains above or on the discrete bound): "
        f"{sum(r.outcome == 'fails' for r in expected_failures)} of "
        f"{len(expected_failures)} fail, as expected.",
        "",
        "## Checks",
        "",
        *markdown_table(
            ["check", "subject", "claim", "expected", "measured", "outcome"],
            [
                [
                    r.check,
                    r.subject,
                    r.claim,
                    r.expected,
                    r.measured,
                    r.outcome if r.as_expected else f"**{r.outcome} (unexpected)**",
                ]
                for r in results
            ],
        ),
    ]
    path = out / "verification.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    record = {
        "version": __version__,
        "command": command,
        "scenes": verification.scenes,
        "samples": verification.samples,
        "seed": verification.seed,
        "unexpected": len(verification.unexpected),
        "results": [r._asdict() for r in results],
    }
    (out / "verification.json").write_text(
        json.dumps(jsonable(record), indent=2, default=float) + "\n", encoding="utf-8"
    )
    return path


__all__ = [
    "DEFAULT_SCENES",
    "CheckResult",
    "Verification",
    "verify",
    "verify_scene",
    "write_report",
]
