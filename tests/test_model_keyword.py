"""``model=``: every public function that takes ``metric=`` / ``torque_scale=`` also takes the
``Model`` itself, turned into one once at the boundary (``model.model_from``).

The two spellings give the same numbers bit for bit; both at once are refused naming ``model``
(the call would state two models), as is a ``model=`` that is not a ``Model``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspq_verify as gv
from graspq_verify import Grasp, InvalidArgumentError, Model, socp
from graspq_verify.model import model_from
from graspq_verify.pinch import pinch_support
from graspq_verify.rejection import reject_polytope, witness_threshold

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
G = Grasp.load(EXAMPLES / "three_finger_stable.json")
BATCH = gv.sample_grasps(6, seed=3)
U = np.array([0.3, -0.2, 0.9, 0.1, 0.0, -0.2])
MODEL = Model("Linf", 2.0)
KEYWORDS = {"metric": "Linf", "torque_scale": 2.0}

#: name -> a call taking the model's keywords
CALLS: dict[str, Callable[..., Any]] = {
    "quality_lower": lambda **kw: gv.quality_lower(BATCH, 4, signed=True, **kw),
    "quality_outer": lambda **kw: gv.quality_outer(BATCH, 4, signed=True, **kw),
    "hull_quality": lambda **kw: gv.hull_quality(BATCH, 4, **kw).value,
    "support_function": lambda **kw: gv.support_function(G, U, **kw),
    "reject_unstable": lambda **kw: gv.reject_unstable(BATCH, **kw).q_upper,
    "reject_polytope": lambda **kw: reject_polytope(BATCH, 4, **kw).q_upper,
    "witness_threshold": lambda **kw: witness_threshold(BATCH, **kw),
    "upper_bound": lambda **kw: gv.upper_bound(BATCH, restarts=2, iters=50, **kw).q_upper,
    "pinch_support": lambda **kw: pinch_support(BATCH, **kw).h,
    "exact_bracket": lambda **kw: (lambda b: (b.lower, b.upper))(gv.exact_bracket(G, **kw)),
    "certify": lambda **kw: json.loads(gv.certify(G, classical=False, **kw).to_json())["q_lower"],
    "evaluate": lambda **kw: gv.evaluate(BATCH, 4, workers=1, **kw).values,
    "socp.support_function": lambda **kw: socp.support_function(G, U, **kw).value,
    "socp.distance_to_wrench_set": lambda **kw: socp.distance_to_wrench_set(G, **kw).value,
    "socp.ray_length": lambda **kw: socp.ray_length(G, U, **kw).value,
    "socp.force_closure_margin": lambda **kw: socp.force_closure_margin(G, **kw).value,
    "socp.grasp_matrix_rank": lambda **kw: socp.grasp_matrix_rank(G, **kw),
    "socp.circle_wrenches": lambda **kw: socp.circle_wrenches(G, [0, 1], [0.0, 1.0], **kw),
}


def _same(a: Any, b: Any) -> bool:
    return bool(
        np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)
    )


def _fresh(call: Callable[..., Any], **kw: Any) -> Any:
    """The call from fresh SOCP solvers (a reused one's answer moves in the last digits)."""
    socp.reset_solvers()
    return call(**kw)


@pytest.mark.parametrize("name", sorted(CALLS))
def test_model_equals_its_keywords_and_both_are_refused(name: str) -> None:
    call = CALLS[name]
    assert _same(_fresh(call, model=MODEL), _fresh(call, **KEYWORDS)), name
    assert _same(_fresh(call, model=Model()), _fresh(call)), name
    with pytest.raises(InvalidArgumentError) as both:
        call(model=MODEL, metric="Linf")
    assert both.value.field == "model"
    with pytest.raises(InvalidArgumentError) as wrong:
        call(model="Linf")
    assert wrong.value.field == "model"


def test_model_from_names_what_it_refuses() -> None:
    assert model_from(None, "Linf", 2.0) == MODEL
    assert model_from(MODEL, "L1", 1.0) is MODEL
    with pytest.raises(InvalidArgumentError, match="torque_scale=0.5"):
        model_from(MODEL, "L1", 0.5)


def test_evaluate_dataset_takes_the_model_once_too() -> None:
    """The distributed layer's boundary: both spellings at once are refused before any task."""
    with pytest.raises(InvalidArgumentError) as both:
        gv.evaluate_dataset(BATCH, 4, model=MODEL, torque_scale=3.0)
    assert both.value.field == "model"
