"""The verification report: built whole on the tiny profile;
its numbers come from the measurements."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from graspq_verify import InvalidArgumentError
from graspq_verify.cli import main
from graspq_verify.report import PROFILES, build_report
from graspq_verify.report.build import document
from graspq_verify.report.claims import all_claims
from graspq_verify.report.render import markdown

CLAIMS = [
    "Lemma 3.1",
    "Lemma 3.2",
    "Theorem 3.3",
    "Lemma 3.4",
    "Lemma 3.5",
    "Theorem 3.6",
    "Lemma 3.7",
]
FIGURES = [
    "fig1.png",
    "fig2a.png",
    "fig2b.png",
    "fig3.png",
    "fig5.png",
    "fig6.png",
    "fig7.png",
    "fig8.png",
    "fig9.png",
    "fig10.png",
]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return out, build_report("tiny", out, seed=0, progress=False)


def test_tiny_report_writes_every_document_and_figure(tiny) -> None:
    out, result = tiny
    for name in ["index.html", "report.md", "data.json"] + FIGURES:
        assert (out / name).stat().st_size > 0, name
    html = (out / "index.html").read_text()
    assert sorted(re.findall(r'<img src="([^"]+)"', html)) == sorted(FIGURES)
    data = json.loads((out / "data.json").read_text())
    assert [c["claim"] for c in data["claims"]] == CLAIMS
    md = (out / "report.md").read_text()
    for claim in CLAIMS:
        assert f"### {claim} — " in md
    assert (
        "## Environment" in md
        and "## Cross-check" in md
        and "## What the mu = 1 stable fraction" in md
    )


def test_every_claim_passes_on_the_tiny_profile_with_checked_slack(tiny) -> None:
    """Each claim has at least two checks, each with a finite worst slack >= -tolerance, on > 0
    grasps."""
    _, result = tiny
    for claim in result["claims"]:
        assert len(claim["checks"]) >= 2, claim["claim"]
        for c in claim["checks"]:
            assert c["n"] > 0, c["inequality"]
            assert np.isfinite(c["worst_slack"]) and c["worst_slack"] >= -c["tolerance"], c
        assert claim["passed"]
    assert all(row["violations"] == 0 for row in result["cross_check"])


def test_report_numbers_are_the_measurements(tiny) -> None:
    """The compared fractions are the surveys' counts; the report text shows them as measured."""
    out, result = tiny
    data = result["data"]
    row = next(r for r in result["comparisons"] if r["quantity"] == "stable under Q_20^-, mu = 1")
    survey = data["survey"]["1"]
    assert row["ours"] == survey["stable"] / survey["n"] and row["n"] == PROFILES["tiny"].survey
    assert f"{100 * row['ours']:.2f}%" in (out / "report.md").read_text()
    rej = next(
        r for r in result["comparisons"] if r["quantity"].startswith("U' rejected by Algorithm 1")
    )
    n400 = next(
        r for r in data["rejection"]["curves"]["paper"] if f"N = {r['N']})" in rej["quantity"]
    )
    assert rej["ours"] == n400["rejected"] / data["rejection"]["n"]


def test_a_violated_inequality_shows_as_failed(tiny) -> None:
    """Push one Q_3^- above the certified upper bound: Lemma 3.1 fails and the document says
    FAILED."""
    _, result = tiny
    data = copy.deepcopy(result["data"])
    ex = data["exact"]
    k = int(np.argmax(ex["upper"]))
    row = data["timing"]["per_edges"]["3"]
    row["naive_values"][k] = max(ex["upper"][k], 0.0) + 1e-3
    claims = {c["claim"]: c for c in all_claims(data)}
    assert not claims["Lemma 3.1"]["passed"]
    assert claims["Lemma 3.5"]["passed"]
    tampered = dict(result, claims=list(claims.values()))
    text = markdown(document(tampered))
    assert "### Lemma 3.1 — FAILED" in text and "| Lemma 3.1 |" in text and "FAIL |" in text


def test_resume_reuses_parts_and_refuses_another_run(tiny) -> None:
    out, result = tiny
    again = build_report("tiny", out, seed=0, progress=False)
    assert again["environment"]["reused_pieces"] > 0
    assert again["claims"] == result["claims"]
    assert again["comparisons"] == result["comparisons"]
    with pytest.raises(InvalidArgumentError) as err:
        build_report("tiny", out, seed=1, progress=False)
    assert err.value.field == "out"


def test_another_seed_gives_other_measurements(tmp_path, tiny) -> None:
    _, result = tiny
    other = build_report("tiny", tmp_path, seed=1, progress=False)
    assert other["data"]["exact"]["lower"] != result["data"]["exact"]["lower"]
    assert all(c["passed"] for c in other["claims"])


def test_cli_report_and_bad_profile(tiny, capsys) -> None:
    out, _ = tiny
    assert main(["report", "--profile", "tiny", "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "Lemma 3.7" in printed and "index.html" in printed
    with pytest.raises(SystemExit) as exit_:
        main(["report", "--profile", "huge"])
    assert exit_.value.code == 2
    assert (
        main(["report", "--profile", "tiny", "--out", str(out), "--seed", "-1", "--no-progress"])
        == 2
    )


def test_both_friction_coefficients_see_the_same_grasps() -> None:
    """As in the paper's Fig. 8: the mu = 0.2 survey reuses the contacts and normals of the mu = 1
    one."""
    from graspq_verify.report.experiments import survey_batch

    a, b = survey_batch(PROFILES["tiny"], 0, 1.0), survey_batch(PROFILES["tiny"], 0, 0.2)
    assert np.array_equal(a.contacts, b.contacts) and np.array_equal(a.normals, b.normals)
    assert np.all(a.mu == 1.0) and np.all(b.mu == 0.2)
