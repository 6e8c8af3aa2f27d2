"""Test configuration: Hypothesis profiles and seeded global RNGs.

Under ``CI=true`` Hypothesis loads its built-in ``ci`` profile (derandomised).  Locally the
``dev`` profile is used (60 examples a test, fresh draws each run); ``HYPOTHESIS_PROFILE=thorough``
runs 1000.  Tests that set their own count (slow ones) take it from ``strategies.examples(n)``,
which scales it by the same ratio under ``thorough``.
"""

from __future__ import annotations

import os
import random

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

from .strategies import DEV_EXAMPLES, THOROUGH_EXAMPLES

settings.register_profile(
    "dev", deadline=None, max_examples=DEV_EXAMPLES, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "thorough",
    deadline=None,
    max_examples=THOROUGH_EXAMPLES,
    suppress_health_check=[HealthCheck.too_slow],
)
if os.environ.get("HYPOTHESIS_PROFILE"):
    settings.load_profile(os.environ["HYPOTHESIS_PROFILE"])
elif settings._current_profile != "ci":  # the built-in ci profile is already active under CI=true
    settings.load_profile("dev")


@pytest.fixture(autouse=True)
def _seed_global_rngs() -> None:
    """Seed the global RNGs so that any code path that uses them reproduces."""
    random.seed(0)
    np.random.seed(0)  # noqa: NPY002 -- seeding the legacy global RNG is the point here


#: Test modules in the package's dependency order (data, then the closed forms, the three
#: independent methods, the certified layer, then the integration tests): a bug in a lower layer
#: fails its own module's tests first, within seconds under ``-x``, instead of surfacing late in
#: an integration test.  Modules not listed run last, in pytest's order.
MODULE_ORDER = (
    "test_atomic", "test_grasp", "test_sampling", "test_cones", "test_wrench", "test_bounds",
    "test_hull", "test_subgradient", "test_whitening", "test_socp", "test_bracket", "test_certify",
    "test_pipeline", "test_lemmas", "test_models", "test_model_layers",
    "test_model_evidence", "test_friction", "test_objects", "test_audit", "test_distributed",
    "test_fuzz", "test_hostile", "test_errors", "test_cli", "test_readme", "test_report",
)  # fmt: skip


#: Tests marked ``slow`` run only when asked: ``GRASPQ_SLOW=1``, or the thorough profile.
RUN_SLOW = (
    os.environ.get("GRASPQ_SLOW") == "1" or os.environ.get("HYPOTHESIS_PROFILE") == "thorough"
)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: k for k, name in enumerate(MODULE_ORDER)}
    items.sort(key=lambda item: rank.get(item.path.stem, len(rank)))  # stable within a module
    if not RUN_SLOW:
        skip = pytest.mark.skip(reason="slow: set GRASPQ_SLOW=1 (or HYPOTHESIS_PROFILE=thorough)")
        for item in items:
            if "slow" in item.keywords:
                item.add_marker(skip)
