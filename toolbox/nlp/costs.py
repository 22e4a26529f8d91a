"""Cost terms of the stage NLP: each an expression and a weight (both may use parameters).

A cost's weight is the parameter ``w_<registry name>``, declared and bound by :class:`CostTerm`
from ``StageInputs.weights``; which problems a cost enters, its default weights and its on/off
switch are its line in :data:`toolbox.nlp.registry.COSTS`. ``terms(ctx)`` gives the instances for a
problem, ``reference(nk)`` the value with Pinocchio numerics (tests/test_terms.py).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.nlp.term import CostTerm, ParameterSpec, StageInputs

__all__ = ["Stability", "Tracking", "Posture", "ForceRegularisation"]


class Stability(CostTerm):
    """The paper's stability cost: || sum_j (s_j - c_j)_xy ||^2 [m^2], s_j the support-mass frame
    above contact j (hip over foot/knee, shoulder over hand/elbow), c_j the contact frame. The
    square of the paper's norm (same minimisers, smooth); reported as the norm."""

    name = weight_name = "stability"
    about = "the paper's stability cost"

    def __init__(self, sites):
        super().__init__()
        self.sites = list(sites)  # ContactSites

    @classmethod
    def terms(cls, ctx):
        return [cls(ctx.sites)]

    def expression(self, knot):
        stab = ca.SX.zeros(2)
        for s in self.sites:
            stab += (knot.position(s.support_mass) - knot.position(s.frame))[:2]
        return ca.sumsqr(stab)

    def reference(self, nk):
        off = sum((nk.pos(s.support_mass) - nk.pos(s.frame))[:2] for s in self.sites)
        return [off @ off]


class Tracking(CostTerm):
    """sum_j w_j || c_j - r_j ||^2 [m^2] over one group's (legs' or arms') contacts not held: r_j
    the demonstrated reference, w_j = 1 / 0.1 by precedence within a chain (0 without a
    reference). Weight ``w_tracking * w_tracking_<group>`` (the group's phase priority)."""

    weight_name = "tracking"
    about = "reference tracking"

    def __init__(self, group: str, sites):
        super().__init__()
        self.group, self.sites = group, list(sites)
        self.name = f"tracking_{group}"
        self.w_group = ParameterSpec(f"w_tracking_{group}", 1, doc=f"phase priority weight of the {group}")
        self.ref = {s.name: ParameterSpec(f"contact.{s.name}.reference", 3, doc="demonstrated position [m]")
                    for s in self.sites}
        self.site_w = {s.name: ParameterSpec(f"contact.{s.name}.weight", 1, doc="soft weight within the chain")
                       for s in self.sites}

    @classmethod
    def terms(cls, ctx):
        """One per group: the legs' free contacts, the arms' (and any other group's)."""
        robot = ctx.robot
        return [cls("legs", [s for s in ctx.free if robot.group_of_site(s.name) == "leg"]),
                cls("arms", [s for s in ctx.free if robot.group_of_site(s.name) != "leg"])]

    def term_parameters(self):
        return [self.w_group] + list(self.ref.values()) + list(self.site_w.values())

    def bind_inputs(self, inputs: StageInputs):
        out = {self.w_group.name: inputs.group_weights[self.group]}
        for s in self.sites:
            ref = inputs.contact(s.name).reference
            out[self.ref[s.name].name] = np.zeros(3) if ref is None else ref
            out[self.site_w[s.name].name] = 0.0 if ref is None else inputs.site_weights[s.name]
        return out

    def expression(self, knot):
        out = ca.SX(0)
        for s in self.sites:
            out += knot.param(self.site_w[s.name]) * ca.sumsqr(knot.position(s.frame) - knot.param(self.ref[s.name]))
        return out

    def weight(self, knot):
        return knot.param(self.w) * knot.param(self.w_group)

    def reference(self, nk):
        """Unweighted within the chain where every contact with a reference has soft weight 1."""
        inputs = nk.inputs
        return [sum(inputs.site_weights.get(s.name, 1.0) * np.sum((nk.pos(s.frame) - inputs.contact(s.name).reference) ** 2)
                    for s in self.sites if inputs.contact(s.name).reference is not None)]


class Posture(CostTerm):
    """|| q_joints - q_ref_joints ||^2 [rad^2]; ``q_ref`` per knot."""

    name = weight_name = "posture"
    about = "posture regularisation (motion: towards the straight line)"

    def __init__(self, nq: int):
        super().__init__()
        self.q_ref = ParameterSpec("q_ref", nq, doc="posture reference (Pinocchio q)", per_knot=True)

    @classmethod
    def terms(cls, ctx):
        return [cls(ctx.robot.model.nq)]

    def parameters(self):
        return [self.q_ref, self.w]

    def bind_inputs(self, inputs: StageInputs):
        return {"q_ref": inputs.q_ref}

    def expression(self, knot):
        return ca.sumsqr(knot.q[7:] - knot.param(self.q_ref)[7:])

    def reference(self, nk):
        return [np.sum((nk.q[7:] - nk.inputs.q_ref[7:]) ** 2)]


class ForceRegularisation(CostTerm):
    """|| f~ ||^2 of the force variables scaled by the robot's weight (dimensionless)."""

    name = weight_name = "force"
    about = "force regularisation"

    def expression(self, knot):
        return ca.sumsqr(knot.f)

    def reference(self, nk):
        return [np.sum((np.concatenate(list(nk.forces.values())) / nk.weight) ** 2)]
