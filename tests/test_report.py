"""The verification report: built whole on the tiny profile;
its numbers come from the measurements."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from graspq_verify import InvalidArgumentError
from graspq_verify import model as contact_model
from graspq_verify.cli import main
from graspq_verify.report import PROFILES, build_report
from graspq_verify.report.build import document
from graspq_verify.report.claims import (
    MODEL_CLAIMS,
    MODEL_PART,
    all_claims,
    error_shares,
    lipschitz_shares,
    model_claims,
)
from graspq_verify.report.render import markdown

CLAIMS = [
    "Lemma 3.1",
    "Lemma 3.2",
    "Theorem 3.3",
    "Lemma 3.4",
    "Lemma 3.5",
    "Theorem 3.6",
    "Lemma 3.7",
    *MODEL_CLAIMS,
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


def test_model_claims_follow_the_papers_and_are_checked_alike(tiny) -> None:
    """The contact-model part: its three claims after the paper's, in the summary table, the
    pass/fail count and data.json, with its grasps, and the timing table of three models."""
    out, result = tiny
    names = [c["claim"] for c in result["claims"]]
    assert names[-3:] == list(MODEL_CLAIMS) and all(c["passed"] for c in result["claims"][-3:])
    md = (out / "report.md").read_text()
    part = md.index(f"## {MODEL_PART}")
    assert md.index("### Lemma 3.7 — passed") < part < md.index("## Published figures")
    for name in MODEL_CLAIMS:
        assert f"| {name} |" in md.split("## Claims")[1].split("###")[0]  # the summary table
        assert md.index(f"### {name} — passed") > part
    assert f"{len(CLAIMS)} of {len(CLAIMS)} claims pass" in md and "3 of 3 on the other" in md
    data = json.loads((out / "data.json").read_text())
    models = data["data"]["models"]
    assert models["n"] == PROFILES["tiny"].models == len(models["contacts"])
    assert set(models["cases"]) == set(models["spec"]) and len(models["spec"]) == 5
    errors = next(c for c in data["claims"] if c["claim"] == MODEL_CLAIMS[0])
    assert [c["inequality"].split(":")[0] for c in errors["checks"][:5]] == list(models["spec"])
    rows = data["model_timing"]
    assert [r["model"] for r in rows] == ["L1 hard", "L1 soft gamma = 0.3", "Linf hard"]
    assert all(r["evaluate s/grasp"] > 0 and r["exact_bracket s/grasp"] > 0 for r in rows)
    assert "### Time per grasp under each model" in md and "| Linf hard | 6 |" in md


def test_a_planted_error_bound_below_the_measured_gap_fails(tiny, monkeypatch) -> None:
    """``model.error_bounds`` scaled below what the measurements use makes the claim fail, at
    that model's row; 0.9x is caught exactly when the worst case uses more than 90% of Err (on
    D(2) it uses far less: a bound 10% too tight would pass, as the report's method says)."""
    _, result = tiny
    data = result["data"]
    shares = error_shares(data)
    worst = max(shares, key=lambda k: shares[k])
    assert shares[worst] > 0.01  # a force-closure grasp with a real gap Q - Q_l^-
    real = contact_model.error_bounds

    def claim_with(factor: float) -> dict:
        monkeypatch.setattr(contact_model, "error_bounds", lambda b, m, l: factor * real(b, m, l))
        return model_claims(data)[0]

    planted = claim_with(0.9 * shares[worst])
    assert not planted["passed"]
    failed = [c["inequality"] for c in planted["checks"] if not c["passed"]]
    assert any(f.startswith(worst + ":") for f in failed)
    assert claim_with(0.9)["passed"] == (shares[worst] <= 0.9)
    monkeypatch.setattr(contact_model, "error_bounds", real)
    assert model_claims(data)[0]["passed"]


def test_a_planted_lipschitz_constant_below_the_measured_gap_fails(tiny, monkeypatch) -> None:
    _, result = tiny
    data = result["data"]
    shares = lipschitz_shares(data)
    worst = max(shares, key=lambda k: shares[k])
    assert shares[worst] > 0
    real = contact_model.lipschitz_constants
    monkeypatch.setattr(
        contact_model, "lipschitz_constants", lambda b, m: 0.9 * shares[worst] * real(b, m)
    )
    claim = model_claims(data)[1]
    assert not claim["passed"]
    assert any(c["inequality"].startswith(worst + ":") for c in claim["checks"] if not c["passed"])


@pytest.mark.parametrize(
    "tamper, failing",
    [
        ("linf_below_l1", "Q_1 <= Q_inf"),
        ("linf_above_m_l1", "Q_inf <= m Q_1"),
        ("soft_below_hard", "soft fingers hold more"),
        ("sign_flip", "force closure does not depend"),
        ("identity", "torque scale lambda"),
    ],
)
def test_relations_fail_when_the_measurements_contradict_them(tiny, tamper, failing) -> None:
    """Each relation between models is live: brackets (or Qhull values) planted against it fail
    its check, and only that one."""
    _, result = tiny
    data = copy.deepcopy(result["data"])
    cases = data["models"]["cases"]
    l1, linf, soft = cases["L1 hard"], cases["Linf hard"], cases["L1 soft gamma = 0.3"]
    k = int(np.argmax(l1["lower"]))
    assert l1["lower"][k] > 1e-3  # a force-closure grasp
    if tamper == "linf_below_l1":
        linf["upper"][k] = l1["lower"][k] - 1e-4
    elif tamper == "linf_above_m_l1":
        linf["lower"][k] = 3 * l1["upper"][k] + 1e-4
    elif tamper == "soft_below_hard":
        soft["upper"][k] = l1["lower"][k] - 1e-4
    elif tamper == "sign_flip":
        cases["L1 hard lambda = 0.3"]["upper"][k] = -0.1
    else:
        row = next(iter(data["models"]["identity"].values()))
        row["moved"][0] += 1e-9
    claim = model_claims(data)[2]
    assert [c["inequality"] for c in claim["checks"] if not c["passed"]] == [
        c["inequality"] for c in claim["checks"] if c["inequality"].startswith(failing)
    ]
    assert not claim["passed"]
