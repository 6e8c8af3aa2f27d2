"""The brackets issue 29 names as stalling: each closes to 1e-6 within the round limit (soft
fingers and Linf have no stall rule: their gaps shrink slowly for 40-60 rounds, then collapse),
and every one contains what is independently known about ``q``.

Not a timed test.  The examples: the bundled three-finger grasp with soft fingers (torsion 0.2)
under Linf, the bundled antipodal pinch with soft fingers (torsion 0.1: a parallel jaw, force
closure), and the symmetric three-finger grasp under Linf.  The inscribed ``Q_8^-`` (Qhull, or
the cutting-plane search and the closed form of two soft fingers) is a lower bound on ``q``
(Lemma 3.1), so ``Q_8^- <= upper`` must hold; ``lower <= upper`` and the stated width is
``upper - lower``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspq_verify import Grasp, exact_bracket, quality_lower
from graspq_verify.bracket import MAX_ROUNDS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CASES = [
    ("three_finger_stable.json", 0.2, "Linf"),  # 76 rounds
    ("pinch_marginal.json", 0.1, "L1"),  # 76 rounds (two soft fingers: C.2 each round)
    ("three_finger_symmetric.json", 0.0, "Linf"),  # 40 rounds
]


@pytest.mark.parametrize("name, torsion, metric", CASES)
def test_named_brackets_close(name: str, torsion: float, metric: str) -> None:
    """``lower <= upper``, closed to 1e-6 within ``MAX_ROUNDS``, and ``Q_8^- <= upper``."""
    g = Grasp.load(EXAMPLES / name)
    g = Grasp(g.contacts, g.normals, g.mu, g.center_of_mass, torsion)
    b = exact_bracket(g, metric=metric)
    assert np.isfinite(b.lower) and np.isfinite(b.upper) and b.lower <= b.upper
    assert b.width == pytest.approx(b.upper - b.lower, rel=1e-12, abs=1e-15)
    assert b.converged and b.width <= 1e-6, b.reason
    assert b.rounds <= MAX_ROUNDS
    q8 = quality_lower(g, 8, metric=metric)
    assert q8 <= b.upper + 1e-12 * (1.0 + abs(b.upper))
    assert q8 > 0  # every example is force closure under its model
