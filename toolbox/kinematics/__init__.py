"""Symbolic CasADi kinematics of Pinocchio models, with a registry of backends.

Backends: "transcribed" (default; the model tree rebuilt in CasADi SX) and "pinocchio-casadi"
(``pinocchio.casadi``, where it can be imported).
"""
from .backend import KinematicsBackend, available_backends, get_backend, register_backend


def _transcribed():
    from .transcribed import TranscribedBackend

    return TranscribedBackend


def _pinocchio_casadi():
    from .pinocchio_casadi import PinocchioCasadiBackend

    return PinocchioCasadiBackend


register_backend("transcribed", _transcribed)
register_backend("pinocchio-casadi", _pinocchio_casadi)


def __getattr__(name):
    if name == "SymbolicKinematics":
        from .symbolic import SymbolicKinematics

        return SymbolicKinematics
    raise AttributeError(name)


__all__ = ["SymbolicKinematics", "KinematicsBackend", "available_backends", "get_backend", "register_backend"]
