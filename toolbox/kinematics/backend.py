"""Kinematics backend base class and registry.

A backend turns a :class:`pinocchio.Model` into CasADi SX expressions of the configuration q
(Pinocchio's layout): the world placement (R, p) of every joint, and a first-order retraction
q (+) v used to map derivatives from q to the tangent space (v in Pinocchio's convention).
Everything else (frames, CoM, Jacobians, gravity) is built on these two by
:class:`~toolbox.kinematics.symbolic.SymbolicKinematics`, the same for every backend.
"""
from __future__ import annotations

from typing import Callable, Dict

from toolbox.errors import BackendNotFoundError

__all__ = ["KinematicsBackend", "register_backend", "get_backend", "available_backends"]


class KinematicsBackend:
    """Interface. ``joint_placements(q)`` -> list (index = Pinocchio joint id) of (R 3x3, p 3x1)
    world placements; ``retract(q, v)`` -> q' with the same first-order behaviour as
    ``pinocchio.integrate(model, q, v)`` at v = 0."""

    name = "base"

    def __init__(self, model):
        self.model = model

    def joint_placements(self, q):  # pragma: no cover - interface
        raise NotImplementedError

    def retract(self, q, v):  # pragma: no cover - interface
        raise NotImplementedError


_REGISTRY: Dict[str, Callable[[], type]] = {}


def register_backend(name: str, loader: Callable[[], type]) -> None:
    """Register a backend class under ``name``; ``loader`` imports and returns it lazily and may
    raise ImportError when the backend's dependency is missing."""
    _REGISTRY[name] = loader


def available_backends() -> list[str]:
    """Names of the registered backends whose dependencies import here."""
    names = []
    for name, loader in _REGISTRY.items():
        try:
            loader()
        except ImportError:
            continue
        names.append(name)
    return names


def get_backend(name: str) -> type:
    if name not in _REGISTRY:
        raise BackendNotFoundError(name, list(_REGISTRY), "the kinematics backends")
    try:
        return _REGISTRY[name]()
    except ImportError as exc:
        raise BackendNotFoundError(
            name, available_backends(), f"this installation ({name} needs: {exc})"
        ) from None
