"""StageProblem: an NLP assembled from named cost and constraint terms, with named parameters.

Building needs no solver: ``nlp_dict()`` gives the casadi ``{"x", "p", "f", "g"}`` dict, and
``lbx/ubx/lbg/ubg`` the bounds, so a problem can be tested, exported and embedded on its own;
:mod:`toolbox.solvers` solves it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import ToolboxError, UnknownNameError
from .terms import ConstraintTerm, CostTerm

__all__ = ["StageProblem", "Variable", "Parameter"]


@dataclass
class Variable:
    name: str
    sym: ca.SX
    lower: np.ndarray
    upper: np.ndarray
    offset: int


@dataclass
class Parameter:
    name: str
    sym: ca.SX
    offset: int
    default: np.ndarray = field(default_factory=lambda: np.zeros(0))


class StageProblem:
    """Collects variables, parameters, costs and constraints by name."""

    def __init__(self, name: str = "stage"):
        self.name = name
        self.variables: dict[str, Variable] = {}
        self.parameters: dict[str, Parameter] = {}
        self.costs: dict[str, CostTerm] = {}
        self.constraints: dict[str, ConstraintTerm] = {}
        self._nx = 0
        self._np = 0
        self.meta: dict = {}

    # -------------------------------------------------------------- building
    def variable(self, name: str, n: int, lower=-np.inf, upper=np.inf) -> ca.SX:
        sym = ca.SX.sym(name, n)
        self.variables[name] = Variable(name, sym, np.broadcast_to(np.asarray(lower, float), (n,)).copy(),
                                        np.broadcast_to(np.asarray(upper, float), (n,)).copy(), self._nx)
        self._nx += n
        return sym

    def parameter(self, name: str, n: int, default=None) -> ca.SX:
        sym = ca.SX.sym(name, n)
        d = np.zeros(n) if default is None else np.broadcast_to(np.asarray(default, float), (n,)).copy()
        self.parameters[name] = Parameter(name, sym, self._np, d)
        self._np += n
        return sym

    def add_cost(self, name: str, expr, weight=1.0, doc: str = "") -> None:
        if name in self.costs:
            raise ToolboxError(f"stage problem '{self.name}': cost '{name}' added twice")
        self.costs[name] = CostTerm(name, expr, weight, doc)

    def add_constraint(self, name: str, g, lower, upper, doc: str = "", labels=None) -> None:
        if name in self.constraints:
            raise ToolboxError(f"stage problem '{self.name}': constraint '{name}' added twice")
        term = ConstraintTerm(name, g, lower, upper, doc, labels)
        if term.size:
            self.constraints[name] = term

    # -------------------------------------------------------------- assembled
    @property
    def x(self) -> ca.SX:
        return ca.vertcat(*[v.sym for v in self.variables.values()])

    @property
    def p(self) -> ca.SX:
        return ca.vertcat(*[v.sym for v in self.parameters.values()]) if self.parameters else ca.SX(0, 1)

    @property
    def f(self) -> ca.SX:
        return sum((c.weight * c.expr for c in self.costs.values()), ca.SX(0))

    @property
    def g(self) -> ca.SX:
        return ca.vertcat(*[c.g for c in self.constraints.values()])

    def nlp_dict(self) -> dict:
        return {"x": self.x, "p": self.p, "f": self.f, "g": self.g}

    @property
    def lbx(self) -> np.ndarray:
        return np.concatenate([v.lower for v in self.variables.values()])

    @property
    def ubx(self) -> np.ndarray:
        return np.concatenate([v.upper for v in self.variables.values()])

    @property
    def lbg(self) -> np.ndarray:
        return np.concatenate([c.lower for c in self.constraints.values()]) if self.constraints else np.zeros(0)

    @property
    def ubg(self) -> np.ndarray:
        return np.concatenate([c.upper for c in self.constraints.values()]) if self.constraints else np.zeros(0)

    @property
    def nx(self) -> int:
        return self._nx

    @property
    def np(self) -> int:
        return self._np

    def pack_parameters(self, values: dict) -> np.ndarray:
        """Parameter vector from {name: value}; missing names take their defaults."""
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise UnknownNameError(sorted(unknown)[0], list(self.parameters), f"parameters of '{self.name}'")
        out = np.zeros(self._np)
        for name, par in self.parameters.items():
            n = par.sym.numel()
            v = values.get(name, par.default)
            v = np.asarray(v, float).ravel()
            if v.size != n:
                raise ToolboxError(f"stage problem '{self.name}': parameter '{name}' needs {n} values, got {v.size}")
            out[par.offset:par.offset + n] = v
        return out

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        x = np.asarray(x, float).ravel()
        return {n: x[v.offset:v.offset + v.sym.numel()] for n, v in self.variables.items()}

    def pack(self, values: dict) -> np.ndarray:
        out = np.zeros(self._nx)
        for n, v in self.variables.items():
            if n in values:
                out[v.offset:v.offset + v.sym.numel()] = np.asarray(values[n], float).ravel()
        return out

    def term_function(self) -> ca.Function:
        """(x, p) -> each cost term's unweighted value and each constraint's g, by name."""
        names = [f"cost:{n}" for n in self.costs] + [f"g:{n}" for n in self.constraints]
        outs = [c.expr for c in self.costs.values()] + [c.g for c in self.constraints.values()]
        return ca.Function(f"{self.name}_terms", [self.x, self.p], outs, ["x", "p"], names)

    def evaluate(self, x, p, fn: ca.Function | None = None) -> tuple[dict, dict, dict]:
        """Per-term cost values, per-constraint worst violations, and the worst row's label of
        each violated constraint, at (x, p)."""
        fn = fn or self.term_function()
        out = fn(x=x, p=p)
        costs = {n: float(out[f"cost:{n}"]) for n in self.costs}
        viol, rows = {}, {}
        for n, c in self.constraints.items():
            v = c.violation(np.array(out[f"g:{n}"]))
            viol[n] = float(v.max(initial=0.0))
            if v.size and viol[n] > 0:
                rows[n] = c.row_label(int(np.argmax(v)))
        # variable bounds
        x = np.asarray(x, float).ravel()
        for n, v in self.variables.items():
            xv = x[v.offset:v.offset + v.sym.numel()]
            bv = np.maximum(np.maximum(v.lower - xv, xv - v.upper), 0)
            viol[f"bounds:{n}"] = float(bv.max(initial=0.0))
            if viol[f"bounds:{n}"] > 0:
                rows[f"bounds:{n}"] = f"bounds:{n}[{int(np.argmax(bv))}]"
        return costs, viol, rows
