"""No number moved: every public computation is bitwise what the committed fixture holds.

``tests/regression.py`` says what the fixture holds (every model, every layer) and how to
regenerate it when a change is meant to move a number.  One test per model, so a failure names
the model and the first places that differ.
"""

from __future__ import annotations

import pytest

from . import regression


@pytest.fixture(scope="module")
def stored() -> dict:
    data = regression.load()
    made_with, here = data.pop("libraries"), regression.library_versions()
    if made_with != here:
        pytest.skip(
            f"the fixture was made with {made_with}, this machine has {here}: bitwise equality "
            "holds under the same libraries only (python -m tests.regression --write on main "
            "regenerates it)"
        )
    return data


def test_the_fixture_covers_every_model(stored) -> None:
    assert sorted(stored) == sorted(regression.MODELS)


@pytest.mark.parametrize("name", sorted(regression.MODELS))
def test_outputs_are_bitwise_the_fixture(stored, name) -> None:
    """``snapshot_model(name) == stored[name]``, every float compared by its bits."""
    fresh = regression.snapshot_model(name)
    diff = regression.differences(stored[name], fresh, name)
    assert not diff, "\n".join(diff)
