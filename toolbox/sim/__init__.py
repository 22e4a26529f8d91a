"""Verification in simulation (PyBullet, imported inside the functions that need it)."""
__all__ = ["pybullet_check"]
