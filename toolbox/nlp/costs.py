"""Cost terms of the stage NLP: each an expression and a weight (both may use parameters)."""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.nlp.term import CostTerm, ParameterSpec, StageInputs

__all__ = ["Stability", "Tracking", "Posture", "ForceRegularisation"]


class Stability(CostTerm):
    """The paper's stability cost: || sum_j (s_j - c_j)_xy ||^2 [m^2], s_j the support-mass frame
    above contact j (hip over foot/knee, shoulder over hand/elbow), c_j the contact frame. The
    square of the paper's norm (same minimisers, smooth); reported as the norm. Weight
    ``w_stability``."""

    name = "stability"

    def __init__(self, sites):
        self.sites = list(sites)  # ContactSites
        self.w = ParameterSpec("w_stability", 1, doc="weight of the stability cost")

    def parameters(self):
        return [self.w]

    def bind(self, inputs: StageInputs):
        return {"w_stability": inputs.weights["stability"]}

    def expression(self, knot):
        stab = ca.SX.zeros(2)
        for s in self.sites:
            stab += (knot.position(s.support_mass) - knot.position(s.frame))[:2]
        return ca.sumsqr(stab)

    def weight(self, knot):
        return knot.param(self.w)


class Tracking(CostTerm):
    """sum_j w_j || c_j - r_j ||^2 [m^2] over one group's (legs' or arms') contacts not held: r_j
    the demonstrated reference, w_j = 1 / 0.1 by precedence within a chain (0 without a
    reference). Weight ``w_tracking * w_tracking_<group>`` (the group's phase priority)."""

    def __init__(self, group: str, sites):
        self.group, self.sites = group, list(sites)
        self.name = f"tracking_{group}"
        self.w = ParameterSpec("w_tracking", 1, doc="weight of reference tracking")
        self.w_group = ParameterSpec(f"w_tracking_{group}", 1, doc=f"phase priority weight of the {group}")
        self.ref = {s.name: ParameterSpec(f"contact.{s.name}.reference", 3, doc="demonstrated position [m]")
                    for s in self.sites}
        self.site_w = {s.name: ParameterSpec(f"contact.{s.name}.weight", 1, doc="soft weight within the chain")
                       for s in self.sites}

    def parameters(self):
        return [self.w, self.w_group] + list(self.ref.values()) + list(self.site_w.values())

    def bind(self, inputs: StageInputs):
        out = {"w_tracking": inputs.weights["tracking"], self.w_group.name: inputs.group_weights[self.group]}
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


class Posture(CostTerm):
    """|| q_joints - q_ref_joints ||^2 [rad^2]; ``q_ref`` per knot. Weight ``w_posture``."""

    name = "posture"

    def __init__(self, nq: int):
        self.q_ref = ParameterSpec("q_ref", nq, doc="posture reference (Pinocchio q)", per_knot=True)
        self.w = ParameterSpec("w_posture", 1, doc="weight of posture regularisation")

    def parameters(self):
        return [self.q_ref, self.w]

    def bind(self, inputs: StageInputs):
        return {"q_ref": inputs.q_ref, "w_posture": inputs.weights["posture"]}

    def expression(self, knot):
        return ca.sumsqr(knot.q[7:] - knot.param(self.q_ref)[7:])

    def weight(self, knot):
        return knot.param(self.w)


class ForceRegularisation(CostTerm):
    """|| f~ ||^2 of the force variables scaled by the robot's weight (dimensionless). Weight
    ``w_force``."""

    name = "force"

    def __init__(self):
        self.w = ParameterSpec("w_force", 1, doc="weight of force regularisation")

    def parameters(self):
        return [self.w]

    def bind(self, inputs: StageInputs):
        return {"w_force": inputs.weights["force"]}

    def expression(self, knot):
        return ca.sumsqr(knot.f)

    def weight(self, knot):
        return knot.param(self.w)
