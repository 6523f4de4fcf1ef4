"""Campion, Bastin & d'Andrea-Novel's (1996) mobility indices of a wheel layout (pure numpy)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.robot import Robot
from .jacobian import RANK_TOL, system


@dataclass(frozen=True)
class Mobility:
    """Campion, Bastin & d'Andrea-Novel (1996) indices of a wheel layout.

    Attributes:
        mobility: degree of mobility delta_m = 3 - rank of the sliding rows of fixed and
            steered wheels (how many twist directions the body can move in right now).
        steerability: delta_s = rank of the steered wheels' sliding rows.
        maneuverability: delta_M = delta_m + delta_s.
    """

    mobility: int
    steerability: int

    @property
    def maneuverability(self) -> int:
        return self.mobility + self.steerability

    @property
    def label(self) -> str:
        """The class (delta_m, delta_s) with its usual name."""
        names = {(3, 0): "omnidirectional", (2, 0): "differential", (2, 1): "steered differential",
                 (1, 1): "car-like", (1, 2): "two-steer"}
        name = names.get((self.mobility, self.steerability),
                         "over-constrained: it can only turn by skidding" if self.mobility < 2 and not self.steerability
                         else "unusual")
        return f"({self.mobility},{self.steerability}) {name}"


def mobility(robot: Robot) -> Mobility:
    """The mobility indices at the robot's mounting (and zero-steering) angles."""
    w = robot.arrays()
    _, S = system(w)
    S_steered = S[w.steered[w.sliding]]

    def rank(A: np.ndarray) -> int:
        return int(np.linalg.matrix_rank(A, tol=RANK_TOL * max(1.0, float(np.abs(A).max())))) if A.size else 0

    return Mobility(3 - rank(S), rank(S_steered))
