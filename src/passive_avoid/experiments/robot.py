"""The robot-arm experiment inside ``passive-avoid reproduce`` (needs ``[sim]``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from .claims import Claim


def robot_claims(results: Any) -> list[Claim]:
    """The paper's tab:evaluation_on_robot_arm claims against the simulated trials."""
    by_name = {s.condition: s for s in results.summaries}
    ours, base = by_name["obstacle-aware"], by_name["velocity-preserving"]
    still = by_name["undisturbed"]

    def mm(summary):
        return (
            f"{1e3 * summary.closest_distance_mean:.0f} +- "
            f"{1e3 * summary.closest_distance_std:.0f} mm"
        )

    return [
        Claim(
            "robot arm",
            "Pushed toward the box, the obstacle-aware controller keeps a larger "
            "closest distance than the velocity-preserving one (105 +- 21 vs 18 +- 21 mm).",
            f"{mm(ours)} vs {mm(base)} ({ours.trials} trials; undisturbed {mm(still)})",
            ours.closest_distance_mean > base.closest_distance_mean,
        ),
        Claim(
            "robot arm",
            "Numerous velocity-preserving trials collide with the box; the "
            "obstacle-aware ones do not.",
            f"collisions: {base.collisions}/{base.trials} velocity-preserving, "
            f"{ours.collisions}/{ours.trials} obstacle-aware",
            base.collisions > 0 and ours.collisions == 0,
        ),
        Claim(
            "robot arm",
            "The obstacle-aware controller uses momentarily higher forces (4.12 vs 3.58 N).",
            f"{ours.max_force_mean:.2f} +- {ours.max_force_std:.2f} N vs "
            f"{base.max_force_mean:.2f} +- {base.max_force_std:.2f} N",
            ours.max_force_mean > base.max_force_mean,
            "absolute forces differ from the lab (a short simulated push; see docs/panda.md)",
        ),
    ]


def run_robot(
    scene: Any, out: Path, seed: int, progress: Callable[[str], None] | None = None
) -> tuple[str, dict[str, Any], list[Claim]]:
    """Run the Panda experiment of ``scene`` (a :class:`PandaScene`, or its name when MuJoCo
    is not installed: then the section says how to install it); section, summary, claims."""
    from ..robots.panda import simulation_available

    if not simulation_available():
        text = (
            "## Franka Panda (MuJoCo)\n\nSkipped: the simulator is not installed. "
            'Install it with `pip install "passive-avoid[sim]"` and run again (or run '
            "`passive-avoid panda`).\n"
        )
        return text, {"panda": "skipped: passive-avoid[sim] not installed"}, []
    from .panda.experiment import run_experiment
    from .panda.report import is_paper_scene, markdown_table, results_record
    from .panda.whole_arm import whole_arm_claims

    folder = scene.name
    results = run_experiment(seed=seed, out_dir=out / folder, progress=progress, scene=scene)
    figures = [p for p in results.files.values() if Path(p).suffix == ".png"]
    paper = is_paper_scene(results)
    heading = (
        "## Franka Panda in MuJoCo (tab:evaluation_on_robot_arm)"
        if paper
        else f"## Franka Panda in MuJoCo: {scene.title} (beyond the paper)"
    )
    intro = (
        "The paper's robot experiment, simulated (see docs/panda.md for how the "
        f"simulation differs from the lab). Outputs in `{folder}/`."
        if paper
        else "Whole-arm avoidance: a link, not the TCP, at risk (see docs/panda.md, "
        f'"Whole-arm avoidance"). Outputs in `{folder}/`.'
    )
    text = "\n".join(
        [heading, "", intro, "", markdown_table(results)]
        + [f"![{Path(p).stem}]({folder}/{Path(p).name})" for p in figures]
    )
    claims = robot_claims(results) if paper else whole_arm_claims(results)
    return text, {folder: results_record(results)}, claims
