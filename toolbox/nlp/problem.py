"""StageProblem: an NLP assembled from named cost and constraint terms, with named parameters.

Building needs no solver: ``nlp_dict()`` gives the casadi ``{"x", "p", "f", "g"}`` dict, and
``lbx/ubx/lbg/ubg`` the bounds, so a problem can be tested, exported and embedded on its own;
:mod:`toolbox.solve.registry` solves it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from toolbox.errors import ToolboxError, UnknownNameError

__all__ = ["StageProblem", "Variable", "Parameter", "Cost", "Constraint", "UnboundParameterError"]


class UnboundParameterError(ToolboxError):
    """A required parameter got no value."""

    def __init__(self, problem: str, names: list[str]):
        self.problem, self.names = problem, list(names)
        super().__init__(f"stage problem '{problem}': required parameter(s) not bound: {', '.join(names)}")


@dataclass
class Cost:
    """``weight * expr`` in the objective; ``expr`` a scalar SX of (x, p)."""

    name: str
    expr: ca.SX
    weight: ca.SX | float = 1.0
    doc: str = ""


@dataclass
class Constraint:
    """``lower <= g <= upper`` elementwise; ``g`` an SX column of (x, p). Equalities have
    lower == upper; ``labels`` name the rows (e.g. the collision sphere) for reports."""

    name: str
    g: ca.SX
    lower: np.ndarray
    upper: np.ndarray
    doc: str = ""
    labels: list | None = None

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
    required: bool = False


class StageProblem:
    """Collects variables, parameters, costs and constraints by name."""

    def __init__(self, name: str = "stage"):
        self.name = name
        self.variables: dict[str, Variable] = {}
        self.parameters: dict[str, Parameter] = {}
        self.costs: dict[str, Cost] = {}
        self.constraints: dict[str, Constraint] = {}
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

    def parameter(self, name: str, n: int, default=None, required: bool | None = None) -> ca.SX:
        """A named parameter of size ``n``; declaring a name again returns the same symbol (terms
        share parameters such as a contact's surface). ``required`` (default: no ``default``
        given): packing parameters without a value for it raises :class:`UnboundParameterError`."""
        if name in self.parameters:
            par = self.parameters[name]
            if par.sym.numel() != n:
                raise ToolboxError(f"stage problem '{self.name}': parameter '{name}' declared with size "
                                   f"{par.sym.numel()} and again with size {n}")
            return par.sym
        sym = ca.SX.sym(name, n)
        d = np.zeros(n) if default is None else np.broadcast_to(np.asarray(default, float), (n,)).copy()
        self.parameters[name] = Parameter(name, sym, self._np, d, default is None if required is None else required)
        self._np += n
        return sym

    def add_cost(self, name: str, expr, weight=1.0, doc: str = "") -> None:
        if name in self.costs:
            raise ToolboxError(f"stage problem '{self.name}': cost '{name}' added twice")
        self.costs[name] = Cost(name, expr, weight, doc)

    def add_constraint(self, name: str, g, lower, upper, doc: str = "", labels=None) -> None:
        if name in self.constraints:
            raise ToolboxError(f"stage problem '{self.name}': constraint '{name}' added twice")
        term = Constraint(name, g, lower, upper, doc, labels)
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
        """Parameter vector from {name: value}. A required parameter without a value raises
        :class:`UnboundParameterError` naming it; an optional one takes its default."""
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise UnknownNameError(sorted(unknown)[0], list(self.parameters), f"parameters of '{self.name}'")
        missing = [n for n, par in self.parameters.items() if par.required and n not in values]
        if missing:
            raise UnboundParameterError(self.name, missing)
        out = np.zeros(self._np)
        for name, par in self.parameters.items():
            n = par.sym.numel()
            v = values.get(name, par.default)
            v = np.asarray(v, float).ravel()
            if v.size != n:
                raise ToolboxError(f"stage problem '{self.name}': parameter '{name}' needs {n} values, got {v.size}")
            out[par.offset:par.offset + n] = v
        return out

    def parameter_values(self, p: np.ndarray) -> dict[str, list[float]]:
        """{name: values} of a parameter vector (the inverse of :meth:`pack_parameters`)."""
        p = np.asarray(p, float).ravel()
        return {n: [float(v) for v in p[par.offset:par.offset + par.sym.numel()]] for n, par in self.parameters.items()}

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        x = np.asarray(x, float).ravel()
        return {n: x[v.offset:v.offset + v.sym.numel()] for n, v in self.variables.items()}

    def pack(self, values: dict) -> np.ndarray:
        out = np.zeros(self._nx)
        for n, v in self.variables.items():
            if n in values:
                out[v.offset:v.offset + v.sym.numel()] = np.asarray(values[n], float).ravel()
        return out

    def row_label(self, i: int) -> str:
        """The label of row ``i`` of g (constraint name and row, e.g. ``collision.table[LLowLeg#2]``)."""
        k = i
        for c in self.constraints.values():
            if k < c.size:
                return c.row_label(k)
            k -= c.size
        raise IndexError(f"{self.name}: g has no row {i} (it has {len(self.lbg)})")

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
