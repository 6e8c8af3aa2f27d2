"""How far a grasp can be off and still hold: the stability radius bracketed (a certified lower
bound and an attained counterexample), the same question for a box of perturbations in the
user's units, and the planners' Monte-Carlo robust quality with error bars."""

from __future__ import annotations

from .stability import Box, Robustness, robustness

__all__ = ["Box", "Robustness", "robustness"]
