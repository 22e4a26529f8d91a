"""Symbolic CasADi kinematics of Pinocchio models, with a registry of backends.

Backends: "transcribed" (default; the model tree rebuilt in CasADi SX) and "pinocchio-casadi"
(``pinocchio.casadi``, where it can be imported).
"""
from toolbox.kinematics.backend import KinematicsBackend, available_backends, get_backend, register_backend


def _transcribed():
    from toolbox.kinematics.transcribed import TranscribedBackend

    return TranscribedBackend


def _pinocchio_casadi():
    from toolbox.kinematics.pinocchio_casadi import PinocchioCasadiBackend

    return PinocchioCasadiBackend


register_backend("transcribed", _transcribed)
register_backend("pinocchio-casadi", _pinocchio_casadi)


def __getattr__(name):
    if name == "SymbolicKinematics":
        from toolbox.kinematics.symbolic import SymbolicKinematics

        return SymbolicKinematics
    raise AttributeError(name)


__all__ = ["SymbolicKinematics", "KinematicsBackend", "available_backends", "get_backend", "register_backend"]
