"""The evaluation pipeline: every value equals the naive Q_l^-; each stage's decisions are sound."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from graspq_verify import (
    Certificate,
    GraspBatch,
    InvalidArgumentError,
    certify,
    quality_lower,
    sample_grasps,
    verify_certificate,
)
from graspq_verify.cli import main
from graspq_verify.pipeline import evaluate
from graspq_verify.rejection import reject_polytope

from .strategies import inward_batch


@pytest.mark.parametrize("edges", [3, 8, 12])
@pytest.mark.parametrize("mu", [0.2, 1.0])
def test_pipeline_values_equal_naive(edges: int, mu: float) -> None:
    batch = sample_grasps(300, mu=mu, seed=80 + edges)
    fast, naive = evaluate(batch, edges), evaluate(batch, edges, method="naive")
    np.testing.assert_array_equal(fast.values, naive.values)
    assert set(fast.decided_by) <= {"witness", "pinch", "polytope", "qhull"}  # no pairs: m = 3
    assert fast.counts.get("witness", 0) > 100


def test_pipeline_on_stable_batches() -> None:
    batch = GraspBatch.from_grasps(list(inward_batch(150, mu=0.8, noise=0.2, seed=81)))
    fast = evaluate(batch, 8)
    np.testing.assert_array_equal(fast.values, quality_lower(batch, 8))
    assert np.all(fast.values[fast.decided_by != "qhull"] == 0.0)
    assert np.sum(fast.values > 0) > 30


def test_polytope_separation_is_sound() -> None:
    """A polytope witness has ``max_ij <u, w_ij> < 0`` (re-checked), and then naive
    ``Q_l^- = 0``."""
    from graspq_verify.classical import polytope_wrenches

    batch = sample_grasps(300, seed=82)
    result = reject_polytope(batch, 6)
    rows = np.flatnonzero(result.unstable)
    assert rows.size > 150
    vertices = polytope_wrenches(batch.subset(rows), 6)
    assert np.all(np.max(np.einsum("nkj,nj->nk", vertices, result.witness[rows]), axis=1) < 0)
    assert np.all(quality_lower(batch.subset(rows), 6) == 0.0)


def test_certified_option_gives_each_grasps_certificate() -> None:
    """``certified=True``: per grasp, the bracket and verdict of ``certify(g)``, which
    re-checks; ``Q_8^- <= max(0, q_upper)`` (the inscribed pyramids: ``Q_l^- <= Q``), a
    ``stable`` verdict has ``q_lower > 1e-6`` and ``Q_8^- > 0`` is never ``unstable``."""
    batch = sample_grasps(30, seed=83)
    result = evaluate(batch, 8, certified=True)
    assert result.verdict is not None and result.lower is not None and result.upper is not None
    assert {"stable", "unstable"} <= set(result.verdict)  # both sides are exercised
    for k, g in enumerate(batch):
        cert = certify(g)
        assert verify_certificate(g, cert, tol=1e-6)
        got = (result.lower[k], result.upper[k], result.converged[k], result.verdict[k])
        assert got == (cert.q_lower, cert.q_upper, cert.converged, cert.verdict)
    assert np.all(result.values <= np.maximum(result.upper, 0.0) + 1e-12)
    assert np.all(result.lower <= result.upper)
    stable = result.verdict == "stable"
    assert np.all(result.lower[stable] > 1e-6)
    assert not np.any((result.values > 0) & (result.verdict == "unstable"))


def test_certified_marginal_and_no_certificate(monkeypatch) -> None:
    """A pinch (two hard contacts, q = 0) is ``marginal`` with ``-1e-6 <= q_lower <= q_upper
    <= 1e-6``; a grasp for which no certificate re-checks (``certify`` raises) gets the bracket
    ``(-inf, inf)``, ``undecided`` and ``converged`` False, and the other grasps keep theirs."""
    import graspq_verify.pipeline as pipeline
    from graspq_verify import Grasp
    from graspq_verify.errors import CertificateError

    pinch = Grasp.load(Path(__file__).parent.parent / "examples" / "pinch_marginal.json")
    result = evaluate(pinch.as_batch(), 8, certified=True)
    assert result.verdict is not None and result.verdict[0] == "marginal"
    assert -1e-6 <= result.lower[0] <= result.upper[0] <= 1e-6 and result.values[0] == 0.0

    batch = sample_grasps(4, seed=86)
    real = pipeline.certify

    def fails_on_the_second(g, **kw):
        if np.array_equal(g.contacts, batch.contacts[1]):
            raise CertificateError("no certificate of this grasp re-checks (planted)")
        return real(g, **kw)

    monkeypatch.setattr(pipeline, "certify", fails_on_the_second)
    result = evaluate(batch, 8, certified=True)
    assert (result.lower[1], result.upper[1]) == (-np.inf, np.inf)
    assert result.verdict[1] == "undecided" and not result.converged[1]
    for k in (0, 2, 3):
        assert result.verdict[k] == real(batch[k]).verdict


def test_bad_method() -> None:
    with pytest.raises(InvalidArgumentError, match="^method"):
        evaluate(sample_grasps(3), method="fast")


def test_cli_evaluate(tmp_path, capsys) -> None:
    path = tmp_path / "b.npz"
    batch = sample_grasps(50, seed=84)
    batch.save(path)
    out_npz, out_csv = tmp_path / "r.npz", tmp_path / "r.csv"
    assert main(["evaluate", str(path), "--edges", "6", "--out", str(out_npz), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["grasps"] == 50
    with np.load(out_npz) as data:
        np.testing.assert_array_equal(data["Q_lower"], quality_lower(batch, 6))
    assert main(["evaluate", str(path), "--out", str(out_csv)]) == 0
    lines = out_csv.read_text().splitlines()
    assert lines[0] == "index,Q_lower,decided_by" and len(lines) == 51
    assert [int(line.split(",")[0]) for line in lines[1:]] == list(range(50))
    values = [float(line.split(",")[1]) for line in lines[1:]]
    np.testing.assert_array_equal(values, quality_lower(batch, 8))  # repr: exact
    assert main(["evaluate", str(path), "--out", str(tmp_path / "r.txt")]) == 2


def test_cli_evaluate_certified(tmp_path, capsys) -> None:
    """``evaluate --certified``: the columns ``q_lower, q_upper, converged, verdict`` hold each
    grasp's certificate, and the summary counts the verdicts."""
    path, out = tmp_path / "b.npz", tmp_path / "r.csv"
    batch = sample_grasps(16, seed=85)
    batch.save(path)
    assert main(["-q", "evaluate", str(path), "--certified", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    lines = out.read_text().splitlines()
    assert lines[0] == "index,Q_lower,decided_by,q_lower,q_upper,converged,verdict"
    verdicts = [line.split(",")[-1] for line in lines[1:]]
    certs = [certify(g) for g in batch]
    assert verdicts == [c.verdict for c in certs]
    assert [float(line.split(",")[3]) for line in lines[1:]] == [c.q_lower for c in certs]
    assert [line.split(",")[5] for line in lines[1:]] == [  # converged
        "true" if c.converged else "false" for c in certs
    ]
    assert summary["verdicts"] == {v: verdicts.count(v) for v in set(verdicts)}
    # the certificate behind a row: ``certify FILE --index K`` gives its bracket and verdict
    for k in (0, 7, 15):
        assert main(["certify", str(path), "--index", str(k), "--json"]) in (0, 1)
        cert = Certificate.from_json(capsys.readouterr().out)
        row = lines[1 + k].split(",")
        assert int(row[0]) == k
        assert (cert.q_lower, cert.q_upper, cert.verdict) == (float(row[3]), float(row[4]), row[6])
        assert verify_certificate(batch[k], cert)
    for args, message in (([], "give --index K"), (["--index", "16"], "below 16")):
        assert main(["certify", str(path), *args]) == 2
        assert message in capsys.readouterr().err


def test_pinch_support_direction_decides_the_pinches() -> None:
    """For a pinch, ``u = +-(r_i x d, d)`` is the only candidate supporting direction at 0:
    ``h_S(u) ~ 0``  =>  no force closure and every ``Q_l^- = 0``;  ``h_S(+-u) > 0``  =>  force
    closure."""
    from graspq_verify import socp
    from graspq_verify.pinch import pinch_support

    batch = sample_grasps(900, seed=85)
    pinch = pinch_support(batch)
    flat = np.flatnonzero(pinch.pinched & (pinch.h <= 1e-12))
    closed = np.flatnonzero(pinch.pinched & (pinch.h > 1e-6))
    assert flat.size >= 10 and closed.size >= 10
    assert np.all(quality_lower(batch.subset(flat), 8) == 0.0)
    for k in flat[:15]:
        assert socp.force_closure_margin(batch[int(k)]).extra["sign"] in ("zero", "undecided")
    for k in closed[:15]:
        assert socp.force_closure_margin(batch[int(k)]).extra["sign"] == "positive"


def test_benchmark_tables_on_tiny_sizes() -> None:
    from graspq_verify import benchmark

    rows = benchmark.pipeline_table(n=40, mus=(1.0,), edges=(4,))
    assert rows[0]["equal"] and rows[0]["speedup"] > 0
    errors = benchmark.error_table(n=8, edges=(4,), restarts=(2,))
    assert errors["grasps"] + errors["not_closed"] == 8
    assert all(r["worst"] <= 1e-9 for r in errors["lower"])  # Q_l^- <= Q (Lemma 3.1)
    assert all(r["worst"] >= -1e-12 for r in errors["upper"])  # Q^+ >= Q
    table = benchmark.scaling_table(sizes=(50,), contacts=(3, 4))
    assert [r["contacts"] for r in table] == [3, 4] and all(r["peak_MB"] > 0 for r in table)
    assert "speedup" in benchmark.format_rows(rows, ["speedup"])
