"""The shared reporting layer: statistics, verdicts, sensitivity labels, tables, figures,
the report writer."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from passive_avoid.experiments.reporting.plotting import pyplot, save_figure
from passive_avoid.experiments.reporting.report import Report, Section, jsonable, write_report
from passive_avoid.experiments.reporting.sensitivity import (
    Choice,
    Reading,
    choice_table,
    mark_dependence,
)
from passive_avoid.experiments.reporting.statistics import (
    Interval,
    bootstrap_ci,
    bootstrap_mean_ci,
    expanded_tail,
    mean_difference,
    std_difference,
    summarize,
    wilson_interval,
)
from passive_avoid.experiments.reporting.tables import markdown_table, table_row
from passive_avoid.experiments.reporting.verdicts import (
    BEYOND,
    PAPER,
    Claim,
    ClaimSection,
    Verdict,
    above,
    all_above,
    all_of,
    any_of,
    below,
    count_verdicts,
    negate,
    share_above,
    within,
)

H, F, I = Verdict.HOLDS, Verdict.FAILS, Verdict.INCONCLUSIVE
NAN = float("nan")


# -- statistics ------------------------------------------------------------------------


def test_wilson_interval_matches_the_closed_form():
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_bootstrap_ci_of_the_mean_agrees_with_the_normal_interval():
    assert bootstrap_mean_ci([2.0, 2.0, 2.0]) == (2.0, 2.0)
    assert bootstrap_mean_ci([3.0]) == (3.0, 3.0)
    assert all(math.isnan(v) for v in bootstrap_mean_ci([]))
    data = np.random.default_rng(3).normal(1.0, 2.0, 400)
    low, high = bootstrap_mean_ci(data, seed=1)
    half = 1.96 * data.std(ddof=1) / np.sqrt(data.size)
    assert low == pytest.approx(data.mean() - half, abs=0.1 * half)
    assert high == pytest.approx(data.mean() + half, abs=0.1 * half)
    assert bootstrap_mean_ci(data, seed=1) == (low, high)  # seeded
    summary = summarize([1.0, 2.0, 3.0, 4.0])
    assert summary.mean == 2.5 and summary.std == pytest.approx(np.std([1, 2, 3, 4], ddof=1))


def test_expanded_bootstrap_widens_small_samples_to_the_student_t_level():
    # Hesterberg's alpha': Phi(-sqrt(n / (n - 1)) t_{n-1, 0.975})
    for n in (5, 10, 30):
        t = stats.t.ppf(0.975, n - 1)
        assert expanded_tail(n) == pytest.approx(stats.norm.cdf(-np.sqrt(n / (n - 1)) * t))
    assert expanded_tail(10) < 0.01 < 0.024 < expanded_tail(1000) < 0.025
    # coverage on normal samples of 10: about 95 % (the plain percentile gives about 91 %)
    rng = np.random.default_rng(0)
    hits = 0
    for i in range(300):
        low, high = bootstrap_mean_ci(rng.normal(0.0, 1.0, 10), resamples=1000, seed=i)
        hits += low < 0.0 < high
    assert 0.92 <= hits / 300 <= 0.98


def test_paired_bootstrap_resamples_rows_together():
    rng = np.random.default_rng(1)
    shared = rng.normal(0.0, 1.0, 200)
    a, b = shared + 0.05, shared  # the same noise: the difference is exactly 0.05
    difference = mean_difference(a, b)
    assert difference.value == pytest.approx(0.05)
    assert difference.ci.low == pytest.approx(0.05) and difference.ci.high == pytest.approx(0.05)
    spread = std_difference(2.0 * shared, shared)
    assert spread.value == pytest.approx(np.std(shared, ddof=1))
    assert spread.ci.low > 0.8 * spread.value
    with pytest.raises(ValueError, match="equal lengths"):
        bootstrap_ci(lambda x, y: x.mean(-1), [1.0, 2.0], [1.0])


# -- verdicts --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "threshold", "expected_above"),
    [
        (Interval(0.1, 0.2), 0.0, H),
        (Interval(-0.2, -0.1), 0.0, F),
        (Interval(-0.1, 0.1), 0.0, I),
        (Interval(0.0, 0.1), 0.0, I),  # touching the threshold is not firm
        (0.3, 0.0, H),  # an exact value is a degenerate interval
        (0.0, 0.0, I),
        (Interval(NAN, NAN), 0.0, I),
        (0.3, NAN, I),
    ],
)
def test_above_and_below_are_mirrors(value, threshold, expected_above):
    assert above(value, threshold) is expected_above
    mirrored = Interval(-value.high, -value.low) if isinstance(value, Interval) else -float(value)
    assert below(mirrored, -threshold) is expected_above


def test_kleene_logic():
    assert all_of([H, H]) is H and all_of([H, I]) is I and all_of([I, F]) is F
    assert any_of([F, F]) is F and any_of([F, I]) is I and any_of([I, H]) is H
    assert all_of([]) is I and any_of([]) is I  # nothing measured decides nothing
    assert negate(H) is F and negate(F) is H and negate(I) is I
    assert within(Interval(0.75, 0.85), 0.7, 0.9) is H
    assert within(Interval(0.5, 0.95), 0.7, 0.9) is I
    assert within(Interval(0.1, 0.2), 0.7, 0.9) is F
    assert share_above(10, 10, 0.3) is H and share_above(0, 10, 0.3) is F
    assert share_above(0, 8, 0.3) is I  # 0 of 8: the Wilson interval reaches 32 %


def test_all_above_decides_every_interval_and_names_the_weakest():
    assert all_above([Interval(0.2, 0.4), Interval(0.1, 0.3)]) == (H, 1)
    assert all_above([Interval(0.2, 0.4), Interval(-0.1, 0.3)]) == (I, 1)
    assert all_above([Interval(-0.5, -0.1), Interval(0.1, 0.3)]) == (F, 0)
    assert all_above([Interval(0.3, 0.4), Interval(math.nan, math.nan)])[1] == 1  # NaN first
    assert all_above([Interval(1.5, 2.0)], threshold=1.0) == (H, 0)


def claim(key: str, verdict: Verdict, **fields) -> Claim:
    return Claim(key, "exp", "paper", f"quote {key}", "crit", "measured", verdict, **fields)


def test_counts_are_separate_and_records_carry_the_interval():
    claims = [claim("a", H), claim("b", F), claim("c", I), claim("d", H)]
    counts = count_verdicts(claims)
    assert counts == (2, 1, 1) and counts.total == 4
    assert str(counts) == "2 hold, 1 fail, 1 inconclusive (of 4)"
    record = claim("e", H, estimate=0.1, ci=Interval(0.05, 0.15), threshold=0.0).record()
    assert record["verdict"] == "holds" and record["ci_low"] == 0.05 and record["ci_high"] == 0.15
    section = ClaimSection("moving", "Moving obstacles", BEYOND, tuple(claims))
    assert section.record()["counts"] == {"holds": 2, "fails": 1, "inconclusive": 1}


# -- sensitivity -----------------------------------------------------------------------


def test_a_claim_depends_on_a_choice_only_when_firm_verdicts_disagree():
    main = [claim("a", H), claim("b", H), claim("c", I), claim("d", F)]
    reading = Reading(
        "other",
        "x = 1",
        (claim("a", F), claim("b", I), claim("c", H), claim("d", F)),
        "200 epochs",
    )
    other = Reading("third", "x = 2", (claim("c", F),), "200 epochs")
    choice = Choice("noise order", "Which order?", "reference", (reading, other))
    marked = {c.key: c.depends_on for c in mark_dependence(main, [choice])}
    assert marked["a"] == ("noise order (other: fails)",)
    assert marked["b"] == ()  # inconclusive under the other reading: not a flip
    assert marked["c"] == ("noise order (other: holds, third: fails)",)
    assert marked["d"] == ()
    table = choice_table(main, [choice])
    assert table[0] == "Which order?"
    assert any("quote a" in line and "fails" in line for line in table)


# -- tables, figures, report -----------------------------------------------------------


def test_markdown_tables_escape_pipes_and_check_their_shape():
    assert table_row(["|n|", "a\nb"]) == "| \\|n\\| | a b |"
    lines = markdown_table(["x", "y"], [[1, 2]], "lr")
    assert lines == ["| x | y |", "|---|---:|", "| 1 | 2 |"]
    with pytest.raises(ValueError, match="cells"):
        markdown_table(["x", "y"], [[1]])


def test_save_figure_writes_png_and_svg(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    png, svg = save_figure(fig, tmp_path / "figs", "line")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert svg.read_text().lstrip().startswith("<?xml") and svg.suffix == ".svg"
    assert not plt.get_fignums()  # closed


def test_report_keeps_beyond_the_paper_sections_apart(tmp_path):
    paper = ClaimSection(PAPER, "The paper's claims", PAPER, (claim("a", H), claim("b", F)))
    beyond = ClaimSection("moving", "Moving obstacles", BEYOND, (claim("m", I),), "A study.")
    report = Report(
        "title",
        ["line"],
        [paper, beyond],
        [],
        [],
        [Section("S", ["body"])],
        [],
        {"extra": np.float64(1.5), "nan": NAN},
    )
    path = write_report(report, tmp_path)
    text = path.read_text()
    assert "## The paper's claims" in text and "## Beyond the paper: Moving obstacles" in text
    assert "**1 hold, 1 fail, 0 inconclusive** (of 2)" in text
    assert "**0 hold, 0 fail, 1 inconclusive** (of 1)" in text
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["claim_sections"]["paper"]["counts"] == {
        "holds": 1,
        "fails": 1,
        "inconclusive": 0,
    }
    assert summary["claim_sections"]["moving"]["origin"] == BEYOND
    assert summary["extra"] == 1.5 and summary["nan"] is None
    assert jsonable({"a": np.arange(2), "v": H}) == {"a": [0, 1], "v": "holds"}
