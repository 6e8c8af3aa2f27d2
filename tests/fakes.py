"""A stand-in for Clarabel's solver that always ends with a given status (fault injection)."""

from __future__ import annotations

import numpy as np


class FakeSolution:
    def __init__(self, status: str, n: int, m: int) -> None:
        import clarabel

        self.status = getattr(clarabel.SolverStatus, status)
        self.x, self.z, self.s = np.zeros(n), np.zeros(m), np.zeros(m)


def failing_solver(status: str) -> type:
    """A ``clarabel.DefaultSolver`` replacement whose every solve ends with ``status``."""

    class Failing:
        def __init__(self, P, q, A, b, cones, settings) -> None:
            self.shape = (A.shape[1], A.shape[0])

        def update(self, **data) -> None:
            pass

        def solve(self) -> FakeSolution:
            return FakeSolution(status, *self.shape)

    return Failing
