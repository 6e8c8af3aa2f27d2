"""Hostile input: every public function and CLI command fails with a clear InvalidArgumentError
(exit 2) naming the field — never a traceback from numpy, Qhull or the solver, never a number or a
certificate.

Valid but awkward input (one or two contacts, duplicate or coincident contacts, extreme scales)
gets a correct answer with its reason instead.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import graspq_verify as gv
from graspq_verify import Certificate, Grasp, GraspBatch, InvalidArgumentError, socp
from graspq_verify.cli import main
from graspq_verify.errors import HullError
from graspq_verify.pipeline import evaluate

from .strategies import examples

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NAN, INF = float("nan"), float("inf")
G3 = Grasp.load(EXAMPLES / "three_finger_stable.json")
BATCH = gv.sample_grasps(4, seed=3)
ONE = ([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])

HOSTILE = [
    # (call, field the error must name)
    (lambda: gv.quality_lower(G3, 2), "edges"),
    (lambda: gv.quality_lower(G3, 2.5), "edges"),
    (lambda: gv.quality_lower(G3, NAN), "edges"),
    (lambda: gv.quality_lower(G3, "8"), "edges"),
    (lambda: gv.quality_lower(G3, True), "edges"),
    (lambda: gv.quality_lower(G3, 10**6), "edges"),
    (lambda: gv.quality_lower(G3, 8, signed="yes"), "signed"),
    (lambda: gv.quality_lower(BATCH, 8, workers=0), "workers"),
    (lambda: gv.quality_lower(BATCH, 8, workers=NAN), "workers"),
    (lambda: gv.quality_lower(None), "grasp"),
    (lambda: gv.quality_lower(np.zeros((3, 3))), "grasp"),
    (lambda: gv.quality_outer(G3, 0), "edges"),
    (lambda: gv.reject_unstable(BATCH, 0), "max_iter"),
    (lambda: gv.reject_unstable(BATCH, NAN), "max_iter"),
    (lambda: gv.reject_unstable(BATCH, method="fast"), "method"),
    (lambda: gv.upper_bound(BATCH, 0), "restarts"),
    (lambda: gv.upper_bound(BATCH, 5, NAN), "iters"),
    (lambda: gv.upper_bound(BATCH, seed=-1), "seed"),
    (lambda: gv.upper_bound(BATCH, seed="a"), "seed"),
    (lambda: gv.support_function(G3, [NAN] * 6), "u"),
    (lambda: gv.support_function(G3, [1.0] * 5), "u"),
    (lambda: gv.support_function(G3, "abc"), "u"),
    (lambda: gv.support_subgradient(G3, [INF] * 6), "u"),
    (lambda: gv.error_bound(NAN, 8, 1.0), "r"),
    (lambda: gv.error_bound(2.0, 8, -1.0), "mu"),
    (lambda: gv.error_bound(-1.0, 8, 1.0), "r"),
    (lambda: gv.error_bound("a", 8, 1.0), "r"),
    (lambda: gv.lipschitz_constant(2.0, 0.0), "mu"),
    (lambda: gv.lipschitz_constant(INF, 1.0), "r"),
    (lambda: gv.grasp_distance(G3, Grasp(*ONE, 1.0)), "contacts"),
    (lambda: gv.exact_bracket(G3, 0.0), "tol"),
    (lambda: gv.exact_bracket(G3, NAN), "tol"),
    (lambda: gv.exact_bracket(G3, max_rounds=0), "max_rounds"),
    (lambda: gv.exact_bracket(BATCH), "grasp"),
    (lambda: gv.certify(G3, -1.0), "tol"),
    (lambda: gv.certify(G3, INF), "tol"),
    (lambda: gv.certify(BATCH), "grasp"),
    (lambda: socp.force_closure_margin(BATCH), "grasp"),
    (lambda: socp.ray_length(G3, [0.0] * 6), "u"),
    (lambda: socp.contains_wrench(G3, [NAN] * 6), "w"),
    (lambda: socp.support_function(G3, [1.0] * 6, path="x"), "path"),
    (lambda: socp.contains_ball(G3, 0.1, [[NAN] * 6] * 7), "points"),
    (lambda: socp.contains_ball(G3, NAN, np.ones((7, 6))), "r"),
    (lambda: socp.contains_ball(G3, "0.1", np.ones((7, 6))), "r"),
    (lambda: socp.contains_ball(G3, [0.1, 0.2], np.ones((7, 6))), "r"),
    (
        lambda: socp.contains_ball(G3, 0.1, np.ones((7, 6)), contact=[9] * 7, angle=[0.0] * 7),
        "contact",
    ),
    (lambda: socp.circle_wrenches(G3, [0, 1], [0.0]), "angle"),
    (lambda: evaluate(BATCH, 2), "edges"),
    (lambda: evaluate(BATCH, method="x"), "method"),
    (lambda: evaluate(BATCH, workers=0), "workers"),
    (lambda: evaluate(BATCH, max_iter=0), "max_iter"),
    (lambda: gv.friction_edges(np.zeros((1, 1, 3)), np.array([1.0]), 8), "normals"),
    (lambda: gv.friction_edges(np.array([[[0, 0, 1.0]]]), np.array([NAN]), 8), "mu"),
    (lambda: gv.rotation_to_normal(np.array([0.0, 0.0, 0.0])), "normals"),
    (lambda: gv.rotation_to_normal(np.array([1.0, 2.0])), "normals"),
    (lambda: gv.sample_grasps(0), "n"),
    (lambda: gv.sample_grasps(NAN), "n"),
    (lambda: gv.sample_grasps(5, 0), "m"),
    (lambda: gv.sample_grasps(5, 3, NAN), "r"),
    (lambda: gv.sample_grasps(5, mu=0.0), "mu"),
    (lambda: gv.sample_grasps(5, seed=-1), "seed"),
    (lambda: Grasp(*ONE, 1.0, [NAN, 0, 0]), "center_of_mass"),
    (lambda: Grasp(*ONE, [1.0, 2.0]), "mu"),
    (lambda: Grasp(np.zeros((0, 3)), np.zeros((0, 3)), 1.0), "contacts"),
    (lambda: Grasp([[0, 0, 0]], [[0, 0, 0]], 1.0), "normals"),
    (lambda: Grasp([[0, 0, 0]], [[0, 0, 2]], 1.0), "normals"),
    (lambda: Grasp(*ONE, 0.0), "mu"),
    (lambda: Grasp(*ONE, NAN), "mu"),
    (lambda: Grasp(*ONE, True), "mu"),
    (lambda: Grasp([[1e101, 0, 0]], ONE[1], 1.0), "contacts"),
    (lambda: Grasp(*ONE, 1.0, [0, 0]), "center_of_mass"),
    (lambda: GraspBatch(np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), 1.0), "contacts"),
    (lambda: GraspBatch(np.zeros((2, 3, 3)), np.zeros((2, 3, 3)), [1.0, 2.0, 3.0]), "mu"),
    (lambda: GraspBatch(np.zeros((2, 3, 3)), np.zeros((2, 3, 3)), 1.0), "normals"),
    (lambda: Grasp.from_dict({"contacts": [[0, 0, 0]], "normals": [[0, 0, 1]]}), "mu"),
    (lambda: Grasp.from_dict([]), "file"),
    (lambda: Grasp.from_dict(None), "file"),
    (lambda: Certificate.from_json(None), "certificate"),
    (lambda: Certificate.from_json("{"), "certificate"),
    (lambda: Certificate.from_json("[]"), "certificate"),
    (lambda: Certificate.from_json("{}"), "certificate"),
]


@pytest.mark.parametrize(
    "call, field", HOSTILE, ids=[f"{i}-{f}" for i, (_, f) in enumerate(HOSTILE)]
)
def test_hostile_arguments_raise_invalid_grasp_error_naming_the_field(call, field) -> None:
    with pytest.raises(InvalidArgumentError) as err:
        call()
    assert err.value.field == field and str(err.value).startswith(field + ":")


def test_one_and_two_contacts_answer_zero_with_the_reason() -> None:
    for g in (
        Grasp([[0, 0, 1.0]], [[0, 0, -1.0]], 1.0),
        Grasp([[0, 0, 1.0], [0, 0, -1.0]], [[0, 0, -1.0], [0, 0, 1.0]], 1.0),
        Grasp([[0, 0, 1.0], [0.3, 0, 0]], [[0, 0, -1.0], [0, 1.0, 0]], 0.5),
    ):
        cert = gv.certify(g)
        assert cert.Q_lower == 0.0 and cert.Q_upper <= cert.tolerance
        assert cert.verdict in ("unstable", "marginal") and "no interior and Q = 0" in cert.reason
        assert gv.verify_certificate(g, cert)
        assert gv.quality_lower(g, 8) == 0.0 and gv.hull_quality(g, 8).rank[0] < 6


def test_duplicate_contacts_change_nothing() -> None:
    """Listing a contact twice leaves S (and so q, Q_l^- and the verdict) unchanged."""
    for base in (G3, Grasp.load(EXAMPLES / "unstable_top.json")):
        twice = Grasp(
            np.vstack([base.contacts, base.contacts[:1]]),
            np.vstack([base.normals, base.normals[:1]]),
            base.mu,
        )
        assert gv.quality_lower(twice, 8) == pytest.approx(gv.quality_lower(base, 8), abs=1e-12)
        a, b = gv.certify(base), gv.certify(twice)
        assert a.verdict == b.verdict and gv.verify_certificate(twice, b)
        assert (
            b.q_lower <= a.q_upper + 1e-12 and a.q_lower <= b.q_upper + 1e-12
        )  # the brackets overlap


def test_coincident_contacts_with_different_normals_are_valid() -> None:
    """Two normals at one point (an edge contact): a valid grasp; the methods agree and certify
    re-checks."""
    c = np.array([[0, 0, 1.0], [0, 0, 1.0], [0, 0, -1.0], [0.8, 0.0, 0.0]])
    n = np.array([[0.6, 0, -0.8], [-0.6, 0, -0.8], [0, 0, 1.0], [-1.0, 0, 0]])
    g = Grasp(c, n, 0.5)
    cert = gv.certify(g)
    assert gv.verify_certificate(g, cert)
    q8 = gv.quality_lower(g, 8)
    assert q8 <= cert.Q_upper + 1e-9
    sign = socp.force_closure_margin(g).extra["sign"]
    assert (cert.verdict == "stable") <= (sign == "positive")


GARBAGE = [None, "x", [], {}, [1, 2], -1, 0, 1e308, True, [[None] * 6]]
CORE = (
    "verdict",
    "q_lower",
    "q_upper",
    "Q_upper",
    "certified_radius",
    "lipschitz_constant",
    "contact_radius",
    "quality_lower",
    "error_bound",
    "grasp",
    "evidence",
)


@pytest.mark.parametrize(
    "example", ["three_finger_stable.json", "unstable_top.json", "pinch_marginal.json"]
)
def test_tampered_certificates_never_raise_anything_else_and_never_verify(example: str) -> None:
    """Every field of a real certificate replaced by garbage: ``from_json`` raises
    InvalidArgumentError or ``verify_certificate`` answers; where a field that carries the verdict
    changed, the answer is False."""
    g = Grasp.load(EXAMPLES / example)
    base = json.loads(gv.certify(g).to_json())
    original = Certificate.from_json(json.dumps(base))
    for key in list(base) + [f"evidence.{k}" for k in base["evidence"]]:
        for value in GARBAGE:
            data = copy.deepcopy(base)
            if key.startswith("evidence."):
                data["evidence"][key[len("evidence.") :]] = value
            else:
                data[key] = value
            try:
                cert = Certificate.from_json(json.dumps(data))
            except InvalidArgumentError:
                continue
            ok = gv.verify_certificate(g, cert)
            assert ok in (True, False)
            if key in CORE and getattr(cert, key) != getattr(original, key):
                assert not ok, (key, value)


def _write(path: Path, data) -> str:
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return str(path)


GOOD = {"contacts": [[0, 0, 1.0], [0, 1.0, 0]], "normals": [[0, 0, -1.0], [0, -1.0, 0]], "mu": 1.0}
BAD_FILES = {
    "malformed": "{contacts: ",
    "not-object": "[1, 2]",
    "missing-mu": {k: v for k, v in GOOD.items() if k != "mu"},
    "nan": '{"contacts": [[NaN, 0, 1]], "normals": [[0, 0, -1]], "mu": 1}',
    "zero-normal": {**GOOD, "normals": [[0, 0, 0], [0, -1, 0]]},
    "mu-zero": {**GOOD, "mu": 0},
    "mu-nan": '{"contacts": [[0, 0, 1]], "normals": [[0, 0, -1]], "mu": NaN}',
    "shapes": {**GOOD, "normals": [[0, 0, -1.0]]},
    "no-contacts": {"contacts": [], "normals": [], "mu": 1.0},
    "huge": {**GOOD, "contacts": [[0, 0, 1e200], [0, 1, 0]]},
}


@pytest.mark.parametrize("command", ["quality", "certify", "evaluate"])
@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_cli_bad_files_exit_2_with_one_line_naming_the_field(
    tmp_path, capsys, command: str, case: str
) -> None:
    path = _write(tmp_path / "g.json", BAD_FILES[case])
    assert main([command, path]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert (
        len(err.splitlines()) == 1
        and "Traceback" not in err
        and err.startswith("graspq-verify: invalid input: ")
    )
    assert captured.out == ""  # no certificate, no number


@pytest.mark.parametrize(
    "args",
    [
        ["certify", "EX", "--tol", "0"],
        ["certify", "EX", "--tol", "nan"],
        ["quality", "EX", "--edges", "300"],
        ["evaluate", "EX", "--mu", "nan"],
        ["evaluate", "EX", "--out", "r.txt"],
        ["evaluate", "EX", "--out", "/nonexistent-dir/r.npz"],
        ["bench", "--seed", "-1", "--quick"],
        ["report", "--profile", "tiny", "--seed", "-2"],
        ["report", "--profile", "tiny", "--out", "EX"],
    ],
)
def test_cli_bad_options_exit_2(capsys, args) -> None:
    args = [str(EXAMPLES / "three_finger_stable.json") if a == "EX" else a for a in args]
    try:
        code = main(args)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err


def test_cli_empty_batch_file(tmp_path, capsys) -> None:
    path = tmp_path / "empty.npz"
    np.savez(
        path,
        contacts=np.zeros((0, 3, 3)),
        normals=np.zeros((0, 3, 3)),
        mu=1.0,
        center_of_mass=np.zeros(3),
    )
    assert main(["evaluate", str(path)]) == 2
    assert "contacts: the batch is empty" in capsys.readouterr().err


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


# found by fresh draws (issue 13): a friction coefficient of 1e8, whose bracket's lower end came
# from an earlier inner polytope than the one given as evidence; contacts at 1e71 and 1e74; and
# (thorough profile, seed 13) a contact at distance 1.0000000000000001e100 from the centre of
# mass, whose coordinates pass the 1e100 limit but whose contact radius made the rejection's own
# call of lipschitz_constant raise "r: has a value beyond 1e+100"
@example(data=([[0.0, 7.071067811865476e99, 7.071067811865476e99]], [[0.0, 0.0, 1.0]], 1.0))
@example(data=([[0, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 0, 1], [0, 0, 1], [0, 1, 0]], 111477310.0))
@example(
    data=([[0, 0, 0], [0, 0, 1.66e71], [0, 4.0e74, 0]], [[0, 0, 1], [0, 0, 1], [0, 1, 0]], 3591.0)
)
@settings(max_examples=examples(60))
@given(
    st.integers(1, 5).flatmap(
        lambda m: st.tuples(
            st.lists(st.lists(finite_or_not, min_size=3, max_size=3), min_size=m, max_size=m),
            st.lists(st.lists(finite_or_not, min_size=3, max_size=3), min_size=m, max_size=m),
            finite_or_not,
        )
    )
)
def test_arbitrary_floats_either_fail_cleanly_or_give_consistent_answers(data) -> None:
    """Any floats at all: construction fails with InvalidArgumentError, or (after normalising the
    normals) the classical value, the rejection and the certificate agree and the certificate
    re-checks."""
    contacts, normals, mu = data
    try:
        arr = np.asarray(normals, dtype=float)
        with np.errstate(all="ignore"):
            norms = np.linalg.norm(arr, axis=1, keepdims=True)
            unit = arr / norms
        g = Grasp(contacts, unit if np.all(np.isfinite(unit)) else arr, mu)
    except InvalidArgumentError:
        return
    q8 = gv.quality_lower(g, 8)
    assert np.isfinite(q8) and q8 >= 0
    rejected = gv.reject_unstable(g).unstable[0]
    assert not (rejected and q8 > 0)
    if g.m <= 4:
        cert = gv.certify(g)
        assert gv.verify_certificate(g, cert)
        assert not (cert.verdict == "stable" and rejected)
        assert not (cert.verdict == "unstable" and q8 > 0)


def _break_qhull(monkeypatch, exact: bool) -> None:
    """Qhull failing under every option (injected) for one kind of caller of the one wrapper:
    the classical ``Q_l^-`` (``exact=False``) or the exact inner polytopes (``exact=True``)."""
    import importlib

    qhull = importlib.import_module("graspq_verify.qhull")
    real = qhull.facets

    def broken(points, diag=None, exact=False, target=exact):
        if exact == target:
            raise HullError("Qhull failed under every option set: QH6271 (injected)")
        return real(points, diag, exact)

    monkeypatch.setattr(qhull, "facets", broken)


def test_qhull_failing_on_the_classical_values_leaves_them_unclaimed(monkeypatch) -> None:
    """Qhull failing under every option (injected) on ``Q_l^-`` only: the values are NaN (no
    claim) and the reason says so; the verdict still follows from the bracket, whose inner
    polytope and forces do not need them, and the certificate re-checks (with Qhull restored)."""
    _break_qhull(monkeypatch, exact=False)
    cert = gv.certify(G3)
    assert cert.verdict == "stable" and "Qhull failed on Q_l^-" in cert.reason
    assert all(np.isnan(v) for v in cert.quality_lower.values())
    monkeypatch.undo()
    assert gv.verify_certificate(G3, cert)


def test_qhull_failing_on_the_inner_polytope_gives_undecided_never_a_verdict(monkeypatch) -> None:
    """Qhull failing under every option (injected) in the bracket's inner polytope: no lower
    bound is proven, so the certificate is ``undecided`` with the reason, never stable."""
    _break_qhull(monkeypatch, exact=True)
    cert = gv.certify(G3)
    assert cert.verdict == "undecided" and cert.certified_radius == 0.0
    assert "Qhull" in cert.reason and cert.q_lower <= 0
    assert gv.verify_certificate(G3, cert)


def test_cli_reports_qhull_failure_on_one_line(monkeypatch, capsys) -> None:
    _break_qhull(monkeypatch, exact=False)
    assert main(["quality", str(EXAMPLES / "three_finger_stable.json")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("graspq-verify: Qhull failed") and len(err.splitlines()) == 1
    assert main(["certify", str(EXAMPLES / "three_finger_stable.json")]) == 0
    assert "Qhull failed on Q_l^-" in capsys.readouterr().out


@settings(max_examples=examples(60))
@given(st.lists(finite_or_not, min_size=6, max_size=6))
def test_arbitrary_directions_fail_cleanly_or_agree(u) -> None:
    """Any six floats as a direction: InvalidArgumentError (NaN, infinity, beyond 1e100), or a
    finite ``h_S(u)`` that is positively homogeneous (``h_S(u / 2) = h_S(u) / 2``) and, for moderate
    ``|u|``, equal to the SOCP's value."""
    u = np.asarray(u)
    try:
        h = gv.support_function(G3, u)
    except InvalidArgumentError:
        assert not np.all(np.isfinite(u)) or np.max(np.abs(u)) > 1e100
        return
    scale = float(np.linalg.norm(u))
    assert np.isfinite(h)
    assert abs(gv.support_function(G3, u / 2) - h / 2) <= 1e-12 * max(1.0, abs(h))
    if 1e-6 <= scale <= 1e6:
        exact = socp.support_function(G3, u)
        assert not exact.optimal or abs(exact.value - h) <= 1e-7 * max(1.0, scale)


@pytest.mark.parametrize(
    "contacts, normals, mu",
    [
        ([[0, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 0, 1], [0, 0, 1], [0, 1, 0]], 111477310.0),
        ([[0, 0, 0], [0, 0, 1.66e71], [0, 4.0e74, 0]], [[0, 0, 1], [0, 0, 1], [0, 1, 0]], 3591.0),
    ],
)
def test_certificates_at_extreme_friction_and_reach_recheck(contacts, normals, mu) -> None:
    """Regression (issue 13): at mu = 1.1e8 the bracket's lower end came from an earlier inner
    polytope than the one stored as evidence, whose rebuilt facets were 2e-6 lower, so the
    certificate failed its own check.  Now ``q_lower`` is what the stored evidence proves, and
    the certificate re-checks whatever its verdict; ``q_lower <= q_upper``."""
    g = Grasp(contacts, normals, mu)
    cert = gv.certify(g)
    assert gv.verify_certificate(g, cert), gv.check_certificate(g, cert)
    assert cert.q_lower <= cert.q_upper
    assert gv.verify_certificate(g, Certificate.from_json(cert.to_json()))


@pytest.mark.parametrize(
    "mu",
    # 1e10 takes ~40 s (its bracket needs many rounds): slow; 1e6 and 1e20 stay on either side
    [1e3, 1e6, pytest.param(1e10, marks=pytest.mark.slow), 1e20, 1e50, 1e100],
)
def test_friction_far_beyond_physics_gives_certificates_that_recheck(mu: float) -> None:
    """Friction up to the input limit 1e100: every certificate re-checks (stored numbers are the
    ones its checks recompute, compared relative to their size) and never contradicts the classical
    value: a ``stable`` verdict needs ``Q_8^- <= Q <= q_upper``, an ``unstable`` one
    ``Q_8^- = 0``."""
    batch = gv.sample_grasps(4, mu=1.0, seed=int(np.log10(mu)))
    for k in range(len(batch)):
        g = Grasp(batch.contacts[k], batch.normals[k], mu, batch.center_of_mass[k])
        cert = gv.certify(g)
        assert gv.verify_certificate(g, cert), (k, gv.check_certificate(g, cert))
        if cert.verdict == "unstable":
            assert cert.quality_lower[8] == 0.0
        if np.isfinite(cert.q_upper):
            assert cert.quality_lower[8] <= cert.Q_upper * (1 + 1e-9) + 1e-9


def test_wrench_scales_that_would_overflow_are_refused() -> None:
    """A contact farther than 1e100 from the centre of mass is refused naming ``contacts`` (the
    bounds take ``r`` up to 1e100), and ``(1 + mu)(1 + r)`` (the Lipschitz constant, which bounds
    every wrench's length) beyond 1e150 naming ``mu``: squared wrench lengths would overflow and
    ``h_S`` come out as infinity.  Just below the bound, ``h_S`` is finite and computed without
    any floating-point overflow (warnings raised as errors), for one grasp and for a batch."""
    far = [[0.0, 7.071067811865476e99, 7.071067811865476e99]]  # coordinates below 1e100, |c| not
    with pytest.raises(gv.InvalidGraspError, match="^contacts: a contact lies 1.00000000000000"):
        Grasp(far, [[0.0, 0.0, 1.0]], 1.0)
    contacts = [[1e100, 0, 0], [0, 1, 0], [0, 0, 1]]
    with pytest.raises(gv.InvalidGraspError, match=r"^mu: \(1 \+ mu\)\(1 \+ r\)"):
        Grasp(contacts, np.eye(3), 1.01e50)
    with pytest.raises(gv.InvalidGraspError, match="^mu"):
        GraspBatch(np.array([contacts] * 2), np.array([np.eye(3)] * 2), np.array([1.0, 1e60]))
    g = Grasp(contacts, np.eye(3), 0.98e50)
    with np.errstate(over="raise", invalid="raise"):
        h = gv.support_function(g, np.ones(6) / np.sqrt(6))
        hb = gv.support_function(
            GraspBatch(g.contacts[None], g.normals[None], g.mu), np.ones((1, 6))
        )
    assert np.isfinite(h) and 1e148 < h <= gv.lipschitz_constant(gv.contact_radius(g), g.mu)
    assert np.isfinite(hb).all()
