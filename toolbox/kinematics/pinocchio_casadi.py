"""Kinematics backend on ``pinocchio.casadi`` (conda and source builds of Pinocchio only)."""
from __future__ import annotations

import casadi as ca
import pinocchio.casadi as cpin  # ImportError on pip wheels: the registry reports the backend missing

from toolbox.kinematics.backend import KinematicsBackend

__all__ = ["PinocchioCasadiBackend"]


class PinocchioCasadiBackend(KinematicsBackend):
    name = "pinocchio-casadi"

    def __init__(self, model):
        super().__init__(model)
        self.cmodel = cpin.Model(model)

    def joint_placements(self, q):
        cdata = self.cmodel.createData()
        cpin.forwardKinematics(self.cmodel, cdata, q)
        return [(ca.SX(cdata.oMi[i].rotation), ca.SX(cdata.oMi[i].translation)) for i in range(self.model.njoints)]

    def retract(self, q, v):
        return cpin.integrate(self.cmodel, q, v)
