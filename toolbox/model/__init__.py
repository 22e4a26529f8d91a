"""The robot description: robot.yaml + URDF (robot.py), URDF reading and the copy the toolbox loads
(urdf.py), the description's checks (robot_check.py), collision spheres fitted to meshes
(spheres.py), the project's own COMAN model generated from a parameter table (modelgen.py), the
packaged data folders (data.py).

Nothing is imported here."""
__all__ = ['robot', 'urdf', 'robot_check', 'spheres', 'modelgen', 'data']
