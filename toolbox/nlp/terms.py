"""Named NLP terms: a cost gives an expression and a weight, a constraint gives (lower, g, upper)."""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["CostTerm", "ConstraintTerm"]


@dataclass
class CostTerm:
    """``weight * expr`` enters the objective; ``expr`` is a scalar SX of (x, p)."""

    name: str
    expr: ca.SX
    weight: ca.SX | float = 1.0
    doc: str = ""


@dataclass
class ConstraintTerm:
    """``lower <= g <= upper`` elementwise; ``g`` an SX column of (x, p). Equalities have
    lower == upper."""

    name: str
    g: ca.SX
    lower: np.ndarray
    upper: np.ndarray
    doc: str = ""
    labels: list | None = None  # one label per row (e.g. the collision sphere), for reports

    def __post_init__(self):
        self.g = ca.vec(self.g)
        n = self.g.numel()
        self.lower = np.broadcast_to(np.asarray(self.lower, float), (n,)).copy()
        self.upper = np.broadcast_to(np.asarray(self.upper, float), (n,)).copy()

    @property
    def size(self) -> int:
        return int(self.g.numel())

    def row_label(self, i: int) -> str:
        if self.labels and i < len(self.labels):
            return f"{self.name}[{self.labels[i]}]"
        return f"{self.name}[{i}]"

    def violation(self, values: np.ndarray) -> np.ndarray:
        """Elementwise violation [same units as g] of numeric values of g."""
        v = np.asarray(values, float).ravel()
        return np.maximum(np.maximum(self.lower - v, v - self.upper), 0.0)
