"""Sensitivity of verdicts to the choices a reproduction has to make.

A :class:`Choice` is a reading the paper leaves open (the order of noise and control, a
distance formula, an integrator, the size of a push); the main run uses one reading, the
*reference*, and each :class:`Reading` re-evaluates the claims under another one. A claim
*depends on* a choice when, among the firm verdicts under the reference and the readings,
it both holds and fails (:func:`mark_dependence`); an inconclusive reading (e.g. one run
with fewer epochs) shows in the table but does not label the claim.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple

from .tables import markdown_table
from .verdicts import Claim, Verdict


class Reading(NamedTuple):
    """The claims evaluated under one alternative reading of a choice.

    Attributes:
        label: Short name of the reading (a column of the table).
        setting: How it is set (``experiment.noise = "measurement"``).
        claims: The claims under this reading (matched to the main ones by key).
        size: Epochs or trials of the re-run (``"200 epochs"``; ``"same runs"`` when it
            is evaluated on the main run's data).
    """

    label: str
    setting: str
    claims: tuple[Claim, ...]
    size: str


class Choice(NamedTuple):
    """A choice that may decide verdicts, and its readings.

    Attributes:
        name: As printed in "depends on <name>".
        question: What the choice is, in one sentence.
        reference: Label of the main run's reading.
        readings: The alternatives.
        experiment: The experiment the readings were run on.
    """

    name: str
    question: str
    reference: str
    readings: tuple[Reading, ...]
    experiment: str = ""


def _by_key(claims: Iterable[Claim]) -> dict[str, Claim]:
    return {c.key: c for c in claims}


def flips(claim: Claim, choice: Choice) -> list[tuple[str, Verdict]]:
    """The readings of ``choice`` whose firm verdict differs from the main one, if the
    claim depends on the choice (holds under one reading and fails under another,
    the main reading included); [] otherwise."""
    readings = []
    for reading in choice.readings:
        other = _by_key(reading.claims).get(claim.key)
        if other is not None:
            readings.append((reading.label, other.verdict))
    firm = {v for v in (claim.verdict, *(v for _, v in readings)) if v.firm}
    if not {Verdict.HOLDS, Verdict.FAILS} <= firm:
        return []
    return [(label, v) for label, v in readings if v.firm and v is not claim.verdict]


def mark_dependence(claims: Sequence[Claim], choices: Sequence[Choice]) -> list[Claim]:
    """``claims`` with ``depends_on`` filled in: ``"noise order (measurement noise:
    fails)"`` for each choice under which a firm verdict flips."""
    marked = []
    for claim in claims:
        labels = list(claim.depends_on)
        for choice in choices:
            changed = flips(claim, choice)
            if changed:
                detail = ", ".join(f"{label}: {verdict}" for label, verdict in changed)
                text = f"{choice.name} ({detail})"
                if text not in labels:
                    labels.append(text)
        marked.append(claim._replace(depends_on=tuple(labels)))
    return marked


def _cell(claim: Claim | None) -> str:
    if claim is None:
        return "-"
    low, high = claim.ci
    if math.isfinite(claim.estimate) and math.isfinite(low) and math.isfinite(high):
        if low == high:
            return f"{claim.verdict} ({claim.estimate:+.3g})"
        return f"{claim.verdict} ({claim.estimate:+.3g} [{low:+.3g}, {high:+.3g}])"
    return str(claim.verdict)


def choice_table(claims: Sequence[Claim], choices: Sequence[Choice]) -> list[str]:
    """One Markdown table for choices of the same name (possibly on several experiments):
    a row per claim, a column per reading (verdict, estimate and interval)."""
    labels = [choices[0].reference]
    for choice in choices:
        for reading in choice.readings:
            if reading.label not in labels:
                labels.append(reading.label)
    main = _by_key(claims)
    rows = []
    for choice in choices:
        keys = [k for r in choice.readings for k in _by_key(r.claims) if k in main]
        for key in dict.fromkeys(keys):
            cells = {choice.reference: _cell(main[key])}
            for reading in choice.readings:
                cells[reading.label] = _cell(_by_key(reading.claims).get(key))
            claim = main[key]
            rows.append(
                [claim.experiment, claim.quote, *(cells.get(label, "-") for label in labels)]
            )
    header = ["experiment", "claim", *(f"{label}" for label in labels)]
    sizes = "; ".join(
        f"{choice.experiment or 'all'}: "
        + ", ".join(f"{r.label} = `{r.setting}` ({r.size})" for r in choice.readings)
        for choice in choices
    )
    return [
        choices[0].question,
        "",
        *markdown_table(header, rows),
        "",
        f"Readings: {sizes}. First column: the main run.",
    ]


def sensitivity_lines(claims: Sequence[Claim], choices: Sequence[Choice]) -> list[str]:
    """Markdown: one sub-section per choice name, in the order they first appear."""
    names = list(dict.fromkeys(c.name for c in choices))
    lines: list[str] = []
    for name in names:
        group = [c for c in choices if c.name == name]
        lines += [f"### {name[:1].upper() + name[1:]}", "", *choice_table(claims, group), ""]
    return lines


def choices_record(choices: Sequence[Choice]) -> list[dict[str, Any]]:
    """JSON-ready records of the readings and their verdicts."""
    return [
        {
            "name": choice.name,
            "experiment": choice.experiment,
            "question": choice.question,
            "reference": choice.reference,
            "readings": [
                {
                    "label": r.label,
                    "setting": r.setting,
                    "size": r.size,
                    "claims": [c.record() for c in r.claims],
                }
                for r in choice.readings
            ],
        }
        for choice in choices
    ]
