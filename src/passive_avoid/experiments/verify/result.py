"""The result of one verification check."""

from __future__ import annotations

from typing import Any, NamedTuple


class CheckResult(NamedTuple):
    """One row of the verification report.

    Attributes:
        check: Short name (``passivity``, ``energy``, ...).
        subject: What was checked (scene, controller, gains).
        claim: The statement from the paper being checked, with its label.
        expected: ``"holds"`` where the paper's assumptions hold, ``"fails"`` where they
            are violated on purpose (e.g. gains above the discrete bound).
        outcome: ``"holds"`` or ``"fails"`` as measured.
        measured: The numbers behind the outcome, in words.
        details: Every number, for the JSON report.
    """

    check: str
    subject: str
    claim: str
    expected: str
    outcome: str
    measured: str
    details: dict[str, Any]

    @property
    def as_expected(self) -> bool:
        return self.expected == self.outcome
