"""How far a grasp can be off and still hold: the stability radius bracketed (a certified lower
bound and an attained counterexample), the same question for a box of perturbations in the
user's units, and the planners' Monte-Carlo robust quality with error bars."""

from __future__ import annotations

from .expected import (
    ExpectedQuality,
    expected_pose_quality,
    expected_quality,
    perturb_grasps,
    perturb_poses,
    t_interval,
    wilson_interval,
)
from .stability import Box, Robustness, robustness

__all__ = [
    "Box",
    "Robustness",
    "robustness",
    "ExpectedQuality",
    "expected_quality",
    "expected_pose_quality",
    "perturb_grasps",
    "perturb_poses",
    "wilson_interval",
    "t_interval",
]
