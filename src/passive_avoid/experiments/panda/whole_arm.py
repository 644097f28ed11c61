"""Whole-arm avoidance on the Panda: the claims of the ``whole-arm`` experiment (beyond the
paper; see ``docs/panda.md``, "Whole-arm avoidance"); its figures are in
:mod:`.whole_arm_figures`.

* :func:`whole_arm_claims`: the goals set for the whole-arm controller, checked against
  the trials (contacts, closest distance of any geom with 95 % CIs, time to reach);
* :func:`run_whole_arm`: the experiment inside ``passive-avoid reproduce``.
"""

from __future__ import annotations

from pathlib import Path

from ..reporting.statistics import Interval, wilson_interval
from ..reporting.verdicts import Claim, Verdict, above, within
from .results import PandaResults

#: The conditions compared: whole-arm against the TCP-only controller and the baseline.
WHOLE_ARM = "whole-arm"
TCP_ONLY = "obstacle-aware"
BASELINE = "velocity-preserving"


def _mm(summary) -> str:
    return (
        f"{1e3 * summary.closest_distance_mean:.0f} mm, 95 % CI "
        f"[{1e3 * summary.closest_distance_ci_low:.0f}, "
        f"{1e3 * summary.closest_distance_ci_high:.0f}]"
    )


def whole_arm_claims(results: PandaResults) -> list[Claim]:
    """The whole-arm goals against the trials (needs the conditions ``whole-arm``,
    ``obstacle-aware``, ``velocity-preserving``, ``undisturbed`` and
    ``undisturbed-whole-arm``)."""
    by_name = {s.condition: s for s in results.summaries}
    ours, tcp, base = by_name[WHOLE_ARM], by_name[TCP_ONLY], by_name[BASELINE]
    still, still_ours = by_name["undisturbed"], by_name["undisturbed-whole-arm"]
    experiment, source = "whole arm", "whole-arm goal, docs/panda.md"
    others_high = max(tcp.closest_distance_ci_high, base.closest_distance_ci_high)
    others_low = max(tcp.closest_distance_ci_low, base.closest_distance_ci_low)
    margin = Interval(ours.closest_distance_ci_low - others_high,
                      ours.closest_distance_ci_high - others_low)  # fmt: skip
    ratio = still_ours.time_to_reach_mean / still.time_to_reach_mean
    contacts = wilson_interval(ours.collisions, ours.trials)
    return [
        Claim(
            "whole_arm.no_contacts",
            experiment,
            source,
            "Pushed toward the pole, the whole-arm controller never touches an obstacle.",
            "no robot-obstacle contact in any trial (0/N)",
            f"contacts: {ours.collisions}/{ours.trials} whole-arm (Wilson 95 % "
            f"{100 * contacts.low:.0f}-{100 * contacts.high:.0f} %), {tcp.collisions}/"
            f"{tcp.trials} TCP-only obstacle-aware, {base.collisions}/{base.trials} "
            "velocity-preserving",
            Verdict.HOLDS if ours.collisions == 0 else Verdict.FAILS,
            float(ours.collisions),
            Interval(float(ours.collisions), float(ours.collisions)),
            0.0,
        ),
        Claim(
            "whole_arm.larger_distance",
            experiment,
            source,
            "Its closest distance of any geom to the pole is larger than that of the "
            "TCP-only obstacle-aware and the velocity-preserving controllers.",
            "the 95 % CIs of the mean closest distance are apart: the whole-arm one above "
            "both others (holds), or below one of them (fails)",
            f"whole-arm {_mm(ours)}; TCP-only {_mm(tcp)}; velocity-preserving {_mm(base)}",
            above(margin, 0.0),
            ours.closest_distance_mean
            - max(tcp.closest_distance_mean, base.closest_distance_mean),
            margin,
            0.0,
        ),
        Claim(
            "whole_arm.time_to_reach",
            experiment,
            source,
            "Undisturbed, it reaches the attractor within 10 % of the TCP-only time.",
            "mean time to reach, undisturbed whole-arm / undisturbed TCP-only, in [0.9, 1.1]",
            f"{still_ours.time_to_reach_mean:.2f} s vs {still.time_to_reach_mean:.2f} s "
            f"({100 * (ratio - 1):+.1f} %); undisturbed closest distance "
            f"{1e3 * still_ours.closest_distance_mean:.0f} vs "
            f"{1e3 * still.closest_distance_mean:.0f} mm (the posture's share)",
            within(ratio, 0.9, 1.1),
            ratio,
            Interval(ratio, ratio),
            1.1,
        ),
    ]


def run_whole_arm(scene, out: Path, seed: int, progress=None, *, workers=1):
    """The whole-arm experiment inside ``passive-avoid reproduce``: its trials into
    ``out/<scene name>/``, its claims (a section beyond the paper), its report section and
    its part of ``summary.json`` (``workers``: as :func:`~.experiment.run_experiment`)."""
    from ..reporting.report import Section
    from ..reporting.verdicts import BEYOND, ClaimSection
    from .experiment import run_experiment
    from .report import markdown_table, results_record

    folder = scene.name
    results = run_experiment(
        seed=seed, out_dir=out / folder, progress=progress, scene=scene, workers=workers
    )
    figures = [Path(p) for p in results.files.values() if Path(p).suffix == ".png"]
    lines = [
        f"{scene.description} Outputs in `{folder}/`; the design, the passivity argument and "
        'the reading of this table are in docs/panda.md ("Whole-arm avoidance").',
        "",
        markdown_table(results),
        *(f"![{p.stem}]({folder}/{p.name})" for p in figures),
        "",
    ]
    claims = ClaimSection(
        "whole_arm",
        "whole-arm avoidance on the Panda",
        BEYOND,
        tuple(whole_arm_claims(results)),
        "The goals set for the whole-arm controller (not claims of the paper).",
    )
    section = Section("Franka Panda in MuJoCo: a link at risk (beyond the paper)", lines)
    return claims, section, {folder: results_record(results)}
