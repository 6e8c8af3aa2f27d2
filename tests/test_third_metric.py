"""A third metric is one class: the L1 metric over a weighted sum of normal forces.

The class is the Extending guide's (``docs/guide/extending.md``, the block this module runs to
obtain it): one definition, shown to users and tested here.  It is not shipped: each test
registers it (``model.register``) and removes it again.  The metric bounds
``sum_i w_i <F_i, n_i> <= 1`` (``w_i > 0``: e.g. a finger ``i`` that costs ``w_i`` per unit of
force), so its set is

    S_w = conv(W_1 / w_1 ∪ .. ∪ W_m / w_m),    h_w(u) = max_i h_i(u) / w_i,

and every operation of the library's metrics has a closed form: the support value and point
(the first maximising contact's, scaled), the Qhull input (the contacts' points, scaled), the
evidence points (atoms of ``W_i`` scaled by ``1 / w_i``) and Lemma 3.2's error,
``max_i Err_i / w_i`` (the Hausdorff distance of ``W_i / w_i`` to its samples).  The tests check,
on generated grasps, that the layers use these and only these: with equal weights ``c`` every
value is the L1 one over ``c``; with any weights the inscribed samples and the evidence lie in
``S_w`` and the support function exceeds the samples' by at most the error bound.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any, cast

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspq_verify import GraspBatch, error_bounds, quality_lower, support_function
from graspq_verify.model import (
    RULES,
    MetricRule,
    Model,
    contact_points,
    evidence_points,
    frames_of,
    register,
)

from .strategies import directions, examples, grasps


def _readme_metric() -> type[MetricRule]:
    """The Extending guide's ``WeightedL1`` (its block, run as written: it registers the
    metric, prints two values and removes it again)."""
    blocks = re.findall(r"^```python\n(.*?)^```", README.read_text(), re.S | re.M)
    found = [b for b in blocks if "class WeightedL1(MetricRule)" in b]
    assert len(found) == 1, f"{README.name}: one block defines the third metric"
    namespace: dict[str, Any] = {}
    cwd = os.getcwd()
    os.chdir(ROOT)  # its paths are the repository's
    try:
        exec(compile(found[0], str(README), "exec"), namespace)
    finally:
        os.chdir(cwd)
    assert "L1w" not in RULES
    return cast("type[MetricRule]", namespace["WeightedL1"])


ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "docs" / "guide" / "extending.md"  # the block moved there from the README
WeightedL1 = _readme_metric()


@pytest.fixture
def weighted() -> Iterator[MetricRule]:
    """Register a weighted metric for three contacts (its weights are set per test)."""
    rule = register(WeightedL1(np.ones(3)))
    try:
        yield rule
    finally:
        del RULES["L1w"]


def _unit(u: np.ndarray) -> np.ndarray:
    return u / np.linalg.norm(u)


@settings(max_examples=examples(15), deadline=None)
@given(g=grasps(m=3), u=directions(), c=st.floats(0.25, 4.0))
def test_equal_weights_divide_every_value_by_the_weight(g, u, c) -> None:
    """``w_i = c``: ``S_w = S / c``, so ``h_w = h_S / c``, ``Q_l^-`` and ``Err`` divide by ``c``
    (to 1e-12 relative for the closed forms, 1e-9 for Qhull on scaled points)."""
    rule = register(WeightedL1(np.full(3, c)))
    try:
        h_w = support_function(g, u, metric="L1w")
        assert h_w == pytest.approx(support_function(g, u) / c, rel=1e-12, abs=1e-12)
        q_w = quality_lower(g, 8, signed=True, metric="L1w")
        assert q_w == pytest.approx(quality_lower(g, 8, signed=True) / c, rel=1e-9, abs=1e-12)
        batch = g.as_batch()
        err_w = error_bounds(batch, Model("L1w"), 8)
        np.testing.assert_allclose(err_w, error_bounds(batch, Model(), 8) / c, rtol=1e-12)
    finally:
        del RULES[rule.name]


@settings(max_examples=examples(15), deadline=None)
@given(
    g=grasps(m=3),
    u=directions(),
    w=st.lists(st.floats(0.2, 5.0), min_size=3, max_size=3),
    l=st.sampled_from([4, 8, 12]),
)
def test_samples_and_evidence_lie_in_the_set_within_the_error_bound(g, u, w, l) -> None:
    """Lemma 3.1 and 3.2 for the weighted set: every scaled sample ``p`` of ``W_i / w_i`` has
    ``<p, u> <= h_w(u)`` (1e-12 of the wrench scale), and ``h_w(u) - max_p <p, u> <= Err_w(l)``
    for a unit ``u``; an evidence point of an atom is a point of ``S_w`` (the same bound)."""
    rule = register(WeightedL1(np.asarray(w)))
    try:
        model = Model("L1w")
        batch = GraspBatch.from_grasps([g])
        h_w = float(support_function(g, _unit(u), metric="L1w"))
        points = rule.polytope(contact_points(batch, model, l)[0])
        size = 1.0 + float(np.max(np.linalg.norm(points, axis=1)))
        best = float(np.max(points @ _unit(u)))
        assert best <= h_w + 1e-12 * size
        assert h_w - best <= float(error_bounds(batch, model, l)[0]) + 1e-12 * size
        frames = frames_of(batch, model)
        contact = np.arange(3).repeat(4)
        angle = np.tile(np.linspace(0.0, 2.0 * np.pi, 4, endpoint=False), 3)
        evidence = evidence_points(frames, contact, angle, None, None)
        assert np.all(evidence @ _unit(u) <= h_w + 1e-12 * size)
    finally:
        del RULES[rule.name]


def test_a_registered_metric_is_refused_once_removed(weighted: MetricRule) -> None:
    """The model accepts the registered name, and only while it is registered."""
    assert Model("L1w").rule is weighted
    del RULES["L1w"]
    with pytest.raises(Exception, match="metric"):
        Model("L1w")
    RULES["L1w"] = weighted  # the fixture removes it again
