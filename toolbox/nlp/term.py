"""The unit of a stage NLP: a term.

A term declares the parameters it needs (:class:`ParameterSpec`: name, size, default or
required), builds its expression at one :class:`~toolbox.nlp.knot.Knot` (a cost adds
``weight * expr``; a constraint adds ``lower <= g <= upper``), and binds its parameters' values
from the stage's inputs (:class:`StageInputs`). A stance is the terms at one knot; a motion
segment the same terms at N knots (names get the knot's suffix: ``friction.l_hand@k3``).

To add a cost: subclass :class:`CostTerm` (``name``, ``weight_name``, ``expression(knot)``,
``reference(nk)``; its own parameters with ``term_parameters()`` / ``bind_inputs(inputs)``) and add
one line to :data:`toolbox.nlp.registry.COSTS`: its default weights (which become the scenario
keys ``planner.weights.<name>`` / ``motion.weights.<name>``), the problems it enters, its switch.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from toolbox.nlp.knot import Knot

__all__ = ["ParameterSpec", "StageInputs", "Term", "CostTerm", "ConstraintTerm"]


@dataclass(frozen=True)
class ParameterSpec:
    """A parameter a term needs. ``default`` None means required: building a parameter vector
    without a value for it raises. ``per_knot``: one value per knot of a multi-knot problem (its
    name gets the knot suffix) instead of one value shared by all knots."""

    name: str
    size: int
    default: tuple | None = None
    doc: str = ""
    per_knot: bool = False

    @property
    def required(self) -> bool:
        return self.default is None


@dataclass
class StageInputs:
    """Everything a term may bind its parameters from, for one knot.

    ``contacts``: the ContactSpecs of the knot; ``held``: site -> (position [m], frame x-axis in the
    surface's tangent axes) of contacts kept from before; ``q_ref``: the posture reference;
    ``weights``: cost weights by name (stability, tracking, posture, force);
    ``group_weights``: tracking weight per group (legs, arms); ``site_weights``: tracking weight
    per contact site (the soft weights 1 / 0.1); ``margin`` [m]: force points kept inside surface
    bounds; ``torque_limits`` [N m] per joint (the effective ones); ``priority``: the
    lexicographic bound ``{"group", "bound"}`` or None; ``stability_margin`` [m]: centre of pressure
    of each surface contact kept this far inside its corners; ``torque_margin``: the share of
    every torque limit the planner leaves unused; ``lift_clearance`` [m]: how far a contact the
    stance before had (and this one does not) stays above its old surface; ``swing_clearance`` [m]:
    how much further than the collision rows demand a motion segment's moving limb stays from every
    surface at this knot; ``min_load`` [N]: the least normal load of every contact but those in
    ``min_load_exempt`` (a motion segment's contacts being loaded or unloaded); ``friction_margin``:
    the share of every surface's friction coefficient the planner leaves unused (forces planned
    inside the cone of (1 - friction_margin) mu)."""

    robot: Any
    environment: Any
    contacts: tuple
    q_ref: np.ndarray
    weights: dict
    torque_limits: dict
    held: dict = field(default_factory=dict)
    group_weights: dict = field(default_factory=lambda: {"legs": 1.0, "arms": 1.0})
    site_weights: dict = field(default_factory=dict)
    margin: float = 0.01
    priority: dict | None = None
    stability_margin: float = 0.0
    torque_margin: float = 0.0
    lift_clearance: float = 0.0
    swing_clearance: float = 0.0
    min_load: float = 0.0
    min_load_exempt: frozenset = frozenset()
    friction_margin: float = 0.0

    def __post_init__(self):
        self.surfaces = self.environment.surfaces()

    def contact(self, site: str):
        for c in self.contacts:
            if c.site == site:
                return c
        from toolbox.errors import ToolboxError

        raise ToolboxError(f"stage inputs: no contact '{site}'; contacts: {', '.join(c.site for c in self.contacts)}")


def declare(term, knot) -> None:
    """Every parameter a term declares exists in the problem, even if its expression turns out
    empty (a collision term with no rows selected), so binding never names an unknown one."""
    for spec in term.parameters():
        knot.param(spec)


class Term:
    """Base of every term. ``name`` is the name at a single knot (the knot adds its suffix)."""

    name: str = ""

    def parameters(self) -> list[ParameterSpec]:
        """The parameters this term declares."""
        return []

    def bind(self, inputs: StageInputs) -> dict[str, Any]:
        """Values of this term's parameters, by ``ParameterSpec.name``."""
        return {}

    def build(self, knot: "Knot") -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def reference(self, nk) -> Any:
        """The term's value (a cost unweighted, a constraint's g) computed with numpy and Pinocchio
        numerics from a :class:`toolbox.nlp.reference.NumericKnot`, independently of the CasADi
        graph; None where no closed form is independent of the expression (say so in the term)."""
        raise NotImplementedError(f"{type(self).__name__} has no numpy reference")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class CostTerm(Term):
    """``weight(knot) * expression(knot)`` enters the objective; ``expression`` is a scalar.

    The weight is the parameter ``w_<weight_name>`` (``weight_name``: the cost's name in
    :data:`toolbox.nlp.registry.COSTS`), bound from ``StageInputs.weights[weight_name]``; a subclass
    adds its own parameters with ``term_parameters()`` and their values with ``bind_inputs()``.
    ``terms(ctx)`` (a classmethod) gives the instances a problem with context ``ctx``
    (:class:`toolbox.nlp.registry.TermContext`) needs; ``reference(nk)`` the unweighted value
    computed with numpy from a :class:`toolbox.nlp.reference.NumericKnot`."""

    doc: str = ""
    weight_name: str = ""
    about: str = ""  # a few words for the weight option's doc: "weight of <about>"

    def __init__(self):
        self.w = ParameterSpec(f"w_{self.weight_name}", 1, doc=f"weight of the {self.weight_name} cost")

    @classmethod
    def terms(cls, ctx) -> list["CostTerm"]:
        return [cls()]

    def term_parameters(self) -> list[ParameterSpec]:
        return []

    def parameters(self) -> list[ParameterSpec]:
        return [self.w] + self.term_parameters()

    def bind_inputs(self, inputs: StageInputs) -> dict[str, Any]:
        return {}

    def bind(self, inputs: StageInputs) -> dict[str, Any]:
        if self.weight_name not in inputs.weights:
            from toolbox.errors import ToolboxError

            raise ToolboxError(f"stage inputs: no weight for the cost '{self.weight_name}' (weights given: "
                               f"{', '.join(sorted(inputs.weights)) or 'none'}); "
                               "toolbox.nlp.registry.weights_from(options, section) gives every registered cost's")
        return {self.w.name: inputs.weights[self.weight_name], **self.bind_inputs(inputs)}

    def expression(self, knot: "Knot"):  # pragma: no cover - overridden
        raise NotImplementedError

    def weight(self, knot: "Knot"):
        return knot.param(self.w)

    def build(self, knot: "Knot") -> None:
        declare(self, knot)
        knot.add_cost(self.name, knot.cached(self.name, lambda: self.expression(knot)), self.weight(knot), self.doc)


class ConstraintTerm(Term):
    """``lower <= g <= upper`` elementwise; ``constraint(knot)`` returns (g, lower, upper) or
    (g, lower, upper, row labels)."""

    doc: str = ""

    def constraint(self, knot: "Knot"):  # pragma: no cover - overridden
        raise NotImplementedError

    def build(self, knot: "Knot") -> None:
        declare(self, knot)
        out = self.constraint(knot)
        g, lower, upper = out[:3]
        labels = out[3] if len(out) > 3 else None
        knot.add_constraint(self.name, g, lower, upper, self.doc, labels)
