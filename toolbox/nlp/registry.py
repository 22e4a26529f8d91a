"""The costs of the NLPs by name: each cost's class, its default weight per options section, the
problems it enters and its on/off switch, one line each (the crocoddyl ``addCost(name, cost,
weight, active)`` idea). Everything else is generated from :data:`COSTS`:

- the option fields ``w_<name>`` (scenario keys ``planner.weights.<name>``, ``motion.weights.<name>``)
  of PlannerOptions and MotionSettings (:func:`weight_options`),
- the weights a problem's terms bind (:func:`weights_from`),
- the cost terms of a stance, its look-ahead knot and a motion knot (:func:`cost_terms`),
- the term list of docs/method.md (:func:`terms_markdown`; a test keeps it current).

Scopes: ``stance`` (a posture's NLP, toolbox.nlp.stage.stage_terms), ``unload`` (its look-ahead
knot), ``knot`` (every knot of a motion segment). The motion's coupling costs between knots are
:data:`toolbox.motion.terms.COUPLING`.

To add a cost: its class (a :class:`~toolbox.nlp.term.CostTerm` in costs.py or a file of its own)
and one ``add_cost`` line below.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass, field

from toolbox.errors import ToolboxError
from toolbox.nlp import constraints as C
from toolbox.nlp import costs
from toolbox.nlp.term import ConstraintTerm, CostTerm

__all__ = ["CostEntry", "COSTS", "add_cost", "TermContext", "cost_terms", "weight_options", "weights_from",
           "constraint_classes", "terms_markdown", "SCOPES"]

SCOPES = ("stance", "unload", "knot")


@dataclass(frozen=True)
class CostEntry:
    """One cost: ``name`` (its weight's key), ``cls``, ``weights`` {options section: default
    weight} (``planner``: the postures' NLPs, ``motion``: the segments'), ``scopes`` (where it
    enters), ``active`` (False: never built)."""

    name: str
    cls: type
    weights: dict = field(default_factory=dict)
    scopes: tuple = ()
    active: bool = True

    @property
    def doc(self) -> str:
        return _first_paragraph(self.cls)


#: name -> CostEntry, in the order the costs enter a problem
COSTS: dict[str, CostEntry] = {}


def add_cost(name: str, cls: type, weights: dict, scopes: tuple, active: bool = True) -> CostEntry:
    """Register a cost (see the module docstring)."""
    if not (isinstance(cls, type) and issubclass(cls, CostTerm)):
        raise ToolboxError(f"cost '{name}': {cls!r} is not a CostTerm subclass")
    if cls.weight_name != name:
        raise ToolboxError(f"cost '{name}': {cls.__name__}.weight_name is {cls.weight_name!r}, expected {name!r}")
    unknown = sorted(set(scopes) - set(SCOPES))
    if unknown:
        raise ToolboxError(f"cost '{name}': unknown scope {unknown[0]!r}; allowed: {', '.join(SCOPES)}")
    COSTS[name] = CostEntry(name, cls, dict(weights), tuple(scopes), bool(active))
    return COSTS[name]


add_cost("stability", costs.Stability, {"planner": 1.0}, ("stance",))
add_cost("tracking", costs.Tracking, {"planner": 10.0}, ("stance",))
add_cost("posture", costs.Posture, {"planner": 0.01, "motion": 0.01}, ("stance", "unload", "knot"))
add_cost("force", costs.ForceRegularisation, {"planner": 0.01, "motion": 0.001}, ("stance", "unload", "knot"))


@dataclass(frozen=True)
class TermContext:
    """What a cost's ``terms(ctx)`` may use: the robot, the contact sites of the problem
    (``sites``) and those not held from before (``free``)."""

    robot: object
    sites: tuple = ()
    free: tuple = ()


def cost_terms(scope: str, ctx: TermContext) -> list[CostTerm]:
    """The active costs of ``scope``, in registry order."""
    return [t for e in COSTS.values() if e.active and scope in e.scopes for t in e.cls.terms(ctx)]


def weight_options(section: str, extra: dict | None = None) -> list[tuple[str, float, str]]:
    """(cost name, default weight, doc) of every cost weighted in options ``section``, registry
    order, then ``extra`` {name: (default, doc)}: the option fields ``w_<name>``."""
    out = [(e.name, float(e.weights[section]), f"weight of {e.cls.about or e.name}")
           for e in COSTS.values() if section in e.weights]
    return out + [(name, float(d), doc) for name, (d, doc) in (extra or {}).items()]


def weights_from(options, section: str, **overrides) -> dict[str, float]:
    """{cost name: weight} for StageInputs from an options object's ``w_<name>`` fields; costs not
    weighted in ``section`` get 0; ``overrides`` by name."""
    out = {name: float(getattr(options, f"w_{name}")) if section in e.weights else 0.0 for name, e in COSTS.items()}
    out.update(overrides)
    return out


def constraint_classes() -> list[type]:
    """Every constraint term class of toolbox.nlp.constraints, in source order."""
    found = [c for c in vars(C).values() if isinstance(c, type) and issubclass(c, ConstraintTerm)
             and c.__module__ == C.__name__ and not c.__name__.startswith("_")]
    return sorted(found, key=lambda c: inspect.getsourcelines(c)[1])


def _first_paragraph(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    return " ".join(doc.split("\n\n")[0].split())


def terms_markdown(coupling: list | None = None) -> str:
    """The term list of docs/method.md: the costs of :data:`COSTS` (weights, scopes), the
    constraint classes, and ``coupling`` (the motion's coupling terms: (name, class, default weight
    or None))."""
    L = ["| cost | class | default weight | enters | what |", "| --- | --- | --- | --- | --- |"]
    for e in COSTS.values():
        w = ", ".join(f"{sec}.weights.{e.name} = {v:g}" for sec, v in e.weights.items())
        on = ", ".join(e.scopes) + ("" if e.active else " (off)")
        L.append(f"| `{e.name}` | `{e.cls.__name__}` | {w} | {on} | {e.doc} |")
    for name, cls, w in coupling or []:
        weight = f"motion.weights.{name} = {w:g}" if w is not None else "(bounds)"
        L.append(f"| `{name}` | `{cls.__name__}` | {weight} | segment (between knots) | {_first_paragraph(cls)} |")
    L += ["", "| constraint | class | what |", "| --- | --- | --- |"]
    for c in constraint_classes():
        name = getattr(c, "label", "") or getattr(c, "name", "") or (f"contact.<site>.{c.suffix}" if getattr(c, "suffix", "") else c.__name__)
        L.append(f"| `{name}` | `{c.__name__}` | {_first_paragraph(c)} |")
    return "\n".join(L) + "\n"
