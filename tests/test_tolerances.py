"""The project rule "every tolerance is a field of ``tol``" (``graspq_verify/tolerances.py``).

Read from the source with ``tokenize``, so docstrings and comments do not count: a number written
``1e-N`` (scientific notation with a negative exponent: ``1e-12``, ``2e-9``, ``1E-300``) anywhere
in the package but ``tolerances.py`` is a tolerance in disguise unless ``ALLOW_LIST`` says why it
is not one.  A named constant ``X = 1e-6`` still holds the literal: it is either ``tol.x`` (with
an alias ``X = tol.x`` where the old name is kept) or allow-listed with its reason.

And every field of ``tol`` says what it decides and why (a ``#:`` comment above it) and is a
positive finite number.
"""

from __future__ import annotations

import ast
import math
import re
import tokenize
from dataclasses import fields
from pathlib import Path

from graspq_verify.tolerances import Tolerances, tol

PACKAGE = Path(__file__).resolve().parents[1] / "graspq_verify"
TOLERANCES = PACKAGE / "tolerances.py"
#: A NUMBER token in scientific notation with a negative exponent.
NEGATIVE_EXPONENT = re.compile(r"[eE]-")

#: Literals that are not tolerances, per (file relative to the package, literal as written):
#: why each is not (it decides no verdict, certificate or check, or is a value asked for).
ALLOW_LIST: dict[tuple[str, str], str] = {
    # The experiments' parameters, gathered in report/profiles.py (only parameters live there).
    ("report/profiles.py", "1e-1"): "a perturbation step asked for (PERTURBATION_STEPS)",
    ("report/profiles.py", "1e-2"): "a perturbation step and an angle from -e3 asked for "
    "(PERTURBATION_STEPS, POLE_APPROACH)",
    ("report/profiles.py", "1e-3"): "a perturbation step asked for (PERTURBATION_STEPS)",
    ("report/profiles.py", "1e-4"): "the bracket width the contact-model part asks for its "
    "neighbours (NEIGHBOUR_TOL, an argument of exact_bracket) and an angle from -e3 "
    "(POLE_APPROACH)",
    ("report/profiles.py", "1e-5"): "a difference-quotient step size (QUOTIENT_STEPS)",
    ("report/profiles.py", "1e-6"): "Fig. 3's eps and an angle from -e3 (FIG3_NEAR_ZERO, "
    "POLE_APPROACH), and STRICT, the definition of 'strictly unstable' (q < -1e-6) that issue 3 "
    "set as the rejection goal: a class of grasps counted, not a slack",
    ("report/profiles.py", "1e-7"): "Fig. 3's eps and a difference-quotient step size "
    "(FIG3_NEAR_ZERO, QUOTIENT_STEPS)",
    ("report/profiles.py", "1e-8"): "Fig. 3's eps and an angle from -e3 (FIG3_NEAR_ZERO, "
    "POLE_APPROACH)",
    ("report/figures.py", "1e-12"): "LOG_FLOOR: where Fig. 2b draws an observed error of 0 on "
    "its log axis (a plotted value)",
    # Random generators' guards: they decide which inputs are drawn, never what is computed or
    # concluded for a given input, and the draws they reject have probability ~0.
    ("sampling.py", "1e-12"): "unit_vectors redraws Gaussian 3-vectors shorter than this before "
    "normalising them (probability ~1e-37): a sampler's guard against 0/0",
    ("audit/strategies.py", "1e-3"): "Hypothesis strategies: a drawn quaternion or a tilted normal "
    "this short is replaced (identity rotation, the contact's radial normal) before normalising",
    # The minimum friction's trial ladder (minimum_friction.SHRINKS): each value is re-checked
    # exactly (witness_separates), so none decides anything unchecked.
    ("minimum_friction.py", "1e-14"): "a trial step below a found lower end (SHRINKS)",
    ("minimum_friction.py", "1e-12"): "a trial step below a found lower end (SHRINKS)",
    ("minimum_friction.py", "1e-10"): "a trial step below a found lower end (SHRINKS)",
    ("minimum_friction.py", "1e-8"): "a trial step below a found lower end (SHRINKS)",
    ("minimum_friction.py", "1e-6"): "a trial step below a found lower end (SHRINKS)",
    ("audit/strategies.py", "1e-6"): "Hypothesis strategy tangent: a cross product this short is "
    "replaced by one with a coordinate axis before normalising",
}


def _sources() -> list[tuple[str, Path]]:
    """Every ``.py`` file of the package but ``tolerances.py``, named relative to it."""
    return [
        (p.relative_to(PACKAGE).as_posix(), p)
        for p in sorted(PACKAGE.rglob("*.py"))
        if p != TOLERANCES
    ]


def negative_exponent_literals(path: Path) -> list[tuple[int, str]]:
    """``(line, literal)`` of each NUMBER token written ``<mantissa>e-<N>`` in ``path``."""
    with path.open("rb") as f:
        return [
            (t.start[0], t.string)
            for t in tokenize.tokenize(f.readline)
            if t.type == tokenize.NUMBER and NEGATIVE_EXPONENT.search(t.string)
        ]


def test_no_tolerance_is_a_literal_outside_tol() -> None:
    """Each ``1e-N`` literal outside ``tolerances.py`` is allow-listed (with its reason) or a
    failure naming ``file:line``; no allow-list entry is stale."""
    found, used = [], set()
    for name, path in _sources():
        for line, literal in negative_exponent_literals(path):
            if (name, literal) in ALLOW_LIST:
                used.add((name, literal))
            else:
                found.append(f"graspq_verify/{name}:{line}: {literal}")
    assert not found, "literal tolerances (make them fields of tol, or allow-list them):\n" + (
        "\n".join(found)
    )
    assert not set(ALLOW_LIST) - used, f"allow-listed but not found: {set(ALLOW_LIST) - used}"


def test_the_allow_list_names_existing_files() -> None:
    names = {name for name, _ in _sources()}
    for name, literal in ALLOW_LIST:
        assert name in names, name
        assert NEGATIVE_EXPONENT.search(literal) and ALLOW_LIST[(name, literal)].strip()


def test_the_scan_sees_code_and_not_text(tmp_path: Path) -> None:
    """The check can fail: a literal in code is found, the same text in a docstring, a comment
    or a string is not, and ``1e3`` or ``1.5`` are not ``1e-N``."""
    sample = tmp_path / "sample.py"
    sample.write_text(
        '"""A docstring: 1e-9."""\n'
        "# a comment: 1e-9\n"
        "TEXT = 'C-1e-12'\n"
        "x = 2.5e-7 + 1E-300 * 1e3 + 1.5\n"
        "y = -1e-8\n"
    )
    assert negative_exponent_literals(sample) == [(4, "2.5e-7"), (4, "1E-300"), (5, "1e-8")]


def _field_lines() -> dict[str, int]:
    """``field name -> line`` of each annotated field of ``Tolerances`` in the source."""
    tree = ast.parse(TOLERANCES.read_text())
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Tolerances"]
    return {
        n.target.id: n.lineno
        for n in cls.body
        if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
    }


def test_every_field_says_what_it_decides() -> None:
    """A ``#:`` comment right above each field (what it decides and why that value)."""
    lines = TOLERANCES.read_text().splitlines()
    where = _field_lines()
    assert set(where) == {f.name for f in fields(Tolerances)}
    undocumented = [
        f"{name} (line {line})"
        for name, line in where.items()
        if not lines[line - 2].strip().startswith("#:")
        or len(lines[line - 2].strip()) < len("#: ") + 10
    ]
    assert not undocumented, f"fields without a #: comment: {undocumented}"


def test_every_field_is_a_positive_finite_number() -> None:
    for f in fields(Tolerances):
        value = getattr(tol, f.name)
        assert isinstance(value, float) and not isinstance(value, bool), f.name
        assert math.isfinite(value) and value > 0, (f.name, value)


def test_old_names_are_aliases_of_the_fields() -> None:
    """The module constants that were tolerances remain, as the very values of ``tol``."""
    from graspq_verify import qhull, whitening
    from graspq_verify.objects import contacts, mesh, raycast, samplers

    assert qhull.SUPPORT_SLACK == tol.support_slack == 1e-9
    assert whitening.FAR == tol.whiten_far
    assert whitening.SPREAD_RANGE == (tol.whiten_spread_min, tol.whiten_spread_max)
    assert mesh.DEGENERATE == tol.degenerate
    assert contacts.SURFACE_TOL == tol.surface
    assert raycast.BARYCENTRIC_SLACK == tol.barycentric
    assert raycast.PARALLEL == tol.parallel
    assert samplers.SELF_HIT == tol.self_hit
