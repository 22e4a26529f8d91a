"""The robot description: robot.yaml + URDF (robot.py), URDF reading (urdf.py), the project's own COMAN
model generated from a parameter table (modelgen.py), the packaged data folders (data.py).

Nothing is imported here."""
__all__ = ['robot', 'urdf', 'modelgen', 'data']
