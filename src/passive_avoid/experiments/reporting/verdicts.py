"""Three-valued verdicts of claims: holds, fails, or inconclusive.

A claim is a sentence (of the paper, of the authors' scripts, or of a study beyond the
paper) with a stated criterion: a quantity compared with a threshold. Its verdict is
*firm* only when the quantity's 95 % interval lies on one side of the threshold; a
deterministic quantity is a degenerate interval ``[v, v]``. Compound criteria combine
verdicts with Kleene's three-valued logic (:func:`all_of`, :func:`any_of`).

Claims are grouped in :class:`ClaimSection` s, each with its origin: the paper's claims
are one section, and every study beyond the paper adds its own section with its own
claims and its own counts, never mixed into the paper's.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from enum import StrEnum
from typing import Any, NamedTuple

from .statistics import NAN_INTERVAL, Interval, wilson_interval


class Verdict(StrEnum):
    """The verdict of one claim."""

    HOLDS = "holds"
    FAILS = "fails"
    INCONCLUSIVE = "inconclusive"

    @property
    def firm(self) -> bool:
        """Whether the verdict is holds or fails."""
        return self is not Verdict.INCONCLUSIVE


def _interval(value: Interval | float) -> Interval:
    if isinstance(value, Interval):
        return value
    if isinstance(value, tuple) and len(value) == 2:
        return Interval(float(value[0]), float(value[1]))
    return Interval(float(value), float(value))


def above(value: Interval | float, threshold: float) -> Verdict:
    """Whether a quantity exceeds ``threshold``: holds if its interval (or its exact
    value) lies above, fails if it lies below, inconclusive if it touches or straddles
    the threshold or is NaN."""
    low, high = _interval(value)
    if math.isnan(low) or math.isnan(high) or math.isnan(threshold):
        return Verdict.INCONCLUSIVE
    if low > threshold:
        return Verdict.HOLDS
    if high < threshold:
        return Verdict.FAILS
    return Verdict.INCONCLUSIVE


def below(value: Interval | float, threshold: float) -> Verdict:
    """Whether a quantity is below ``threshold`` (the mirror of :func:`above`)."""
    low, high = _interval(value)
    if math.isnan(low) or math.isnan(high) or math.isnan(threshold):
        return Verdict.INCONCLUSIVE
    if high < threshold:
        return Verdict.HOLDS
    if low > threshold:
        return Verdict.FAILS
    return Verdict.INCONCLUSIVE


def within(value: Interval | float, low: float, high: float) -> Verdict:
    """Whether a quantity lies inside ``[low, high]`` (an equivalence claim): holds if
    its interval lies inside, fails if it lies wholly outside, else inconclusive."""
    return all_of([above(value, low), below(value, high)])


def negate(verdict: Verdict) -> Verdict:
    """Holds <-> fails; inconclusive stays inconclusive."""
    return {
        Verdict.HOLDS: Verdict.FAILS,
        Verdict.FAILS: Verdict.HOLDS,
        Verdict.INCONCLUSIVE: Verdict.INCONCLUSIVE,
    }[verdict]


def all_of(verdicts: Iterable[Verdict]) -> Verdict:
    """Kleene conjunction: fails if any fails, holds if all hold; inconclusive for an
    empty list (nothing was measured)."""
    verdicts = list(verdicts)
    if not verdicts:
        return Verdict.INCONCLUSIVE
    if Verdict.FAILS in verdicts:
        return Verdict.FAILS
    if all(v is Verdict.HOLDS for v in verdicts):
        return Verdict.HOLDS
    return Verdict.INCONCLUSIVE


def all_above(intervals: Sequence[Interval], threshold: float = 0.0) -> tuple[Verdict, int]:
    """Whether every interval lies above ``threshold`` (:func:`all_of` of :func:`above`), and
    the index of the weakest one: the lowest bound, an undefined (NaN) one first."""
    verdict = all_of(above(ci, threshold) for ci in intervals)
    weakest = min(
        range(len(intervals)),
        key=lambda i: -math.inf if math.isnan(intervals[i].low) else intervals[i].low,
    )
    return verdict, weakest


def any_of(verdicts: Iterable[Verdict]) -> Verdict:
    """Kleene disjunction: holds if any holds, fails if all fail; inconclusive for an
    empty list."""
    verdicts = list(verdicts)
    if not verdicts:
        return Verdict.INCONCLUSIVE
    return negate(all_of(negate(v) for v in verdicts))


def share_above(successes: int, trials: int, share: float) -> Verdict:
    """Whether a proportion exceeds ``share``, by its Wilson 95 % interval."""
    return above(wilson_interval(successes, trials), share)


def share_below(successes: int, trials: int, share: float) -> Verdict:
    """Whether a proportion is below ``share``, by its Wilson 95 % interval."""
    return below(wilson_interval(successes, trials), share)


class Claim(NamedTuple):
    """One claim with its criterion, measurement and verdict.

    Attributes:
        key: Stable identifier (``scene.claim``), used to match the same claim across the
            readings of a sensitivity table.
        experiment: The experiment it belongs to, as printed.
        source: Where the sentence comes from (``paper, fig:velocity_noise``).
        quote: The sentence, quoted.
        criterion: How we read it: the quantity, the threshold, when it is firm.
        measured: What we measured, in words and numbers.
        verdict: Holds, fails or inconclusive.
        estimate: The deciding quantity (NaN for compound criteria).
        ci: Its 95 % interval; for a deterministic run the exact value (a degenerate
            interval) or the range of values the criterion reads (e.g. the distance to
            the attractor over the end of the run).
        threshold: The threshold it is compared with (NaN if none).
        note: Anything a reader must know (vague wording, artefacts).
        depends_on: Choices under which the verdict changes (filled in from the
            sensitivity runs by :func:`~.sensitivity.mark_dependence`).
    """

    key: str
    experiment: str
    source: str
    quote: str
    criterion: str
    measured: str
    verdict: Verdict
    estimate: float = float("nan")
    ci: Interval = NAN_INTERVAL
    threshold: float = float("nan")
    note: str = ""
    depends_on: tuple[str, ...] = ()

    def record(self) -> dict[str, Any]:
        """JSON-ready record (``verdict`` as a string, the interval as two numbers)."""
        data = self._asdict()
        data["verdict"] = str(self.verdict)
        data["ci_low"], data["ci_high"] = self.ci
        del data["ci"]
        data["depends_on"] = list(self.depends_on)
        return data


def not_evaluated(key: str, experiment: str, what: str) -> Claim:
    """The row of a claim that cannot be evaluated on this scene (counted inconclusive)."""
    return Claim(
        key,
        experiment,
        "-",
        "(the paper's claims of this scene)",
        "-",
        f"not evaluated: the scene lacks {what}",
        Verdict.INCONCLUSIVE,
    )


class VerdictCounts(NamedTuple):
    """How many claims hold, fail and are inconclusive."""

    holds: int
    fails: int
    inconclusive: int

    @property
    def total(self) -> int:
        return self.holds + self.fails + self.inconclusive

    def __str__(self) -> str:
        return (
            f"{self.holds} hold, {self.fails} fail, {self.inconclusive} inconclusive "
            f"(of {self.total})"
        )


def count_verdicts(claims: Iterable[Claim]) -> VerdictCounts:
    """Counts of each verdict, separately."""
    verdicts = [c.verdict for c in claims]
    return VerdictCounts(
        verdicts.count(Verdict.HOLDS),
        verdicts.count(Verdict.FAILS),
        verdicts.count(Verdict.INCONCLUSIVE),
    )


#: Origin of the paper's claims (and of the authors' scripts' numbers about the paper's
#: experiments).
PAPER = "paper"
#: Origin of the claims of a study beyond the paper.
BEYOND = "beyond the paper"


class ClaimSection(NamedTuple):
    """A group of claims that the report counts on its own.

    Attributes:
        key: Identifier in ``summary.json`` (``paper``, ``moving_obstacles``, ...).
        title: Heading in the report.
        origin: :data:`PAPER` or :data:`BEYOND`.
        claims: The claims, in the order of the report.
        intro: A paragraph printed under the heading.
    """

    key: str
    title: str
    origin: str
    claims: tuple[Claim, ...]
    intro: str = ""

    @property
    def counts(self) -> VerdictCounts:
        return count_verdicts(self.claims)

    def record(self) -> dict[str, Any]:
        return {
            "title": self.title,
            "origin": self.origin,
            "counts": self.counts._asdict(),
            "claims": [c.record() for c in self.claims],
        }
