"""Humanoid multi-contact obstacle-climbing toolbox.

Import the pieces from their modules (``toolbox.robot``, ``toolbox.kinematics``, ...); this
package file imports nothing heavy.
"""
__version__ = "0.1.0"

__all__ = ["__version__"]
