"""Read and validate a URDF (with yourdfpy) before Pinocchio sees it.

Pinocchio's URDF parser reports malformed files with terse C++ messages (or aborts); this
module checks the file first and raises :class:`~toolbox.errors.ModelFileError` naming the file
and the offending link or joint.
"""
from __future__ import annotations

from pathlib import Path

from toolbox.errors import ModelFileError

__all__ = ["read_urdf", "pinocchio_model"]


def read_urdf(path: Path | str):
    """Parse and check a URDF; returns the :class:`yourdfpy.URDF` (no meshes loaded)."""
    import yourdfpy

    path = Path(path)
    if not path.is_file():
        raise ModelFileError(path, "URDF file not found")
    from lxml import etree

    try:  # strict first: yourdfpy silently recovers from broken XML
        root = etree.parse(str(path)).getroot()
    except etree.XMLSyntaxError as exc:
        raise ModelFileError(path, f"URDF is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise ModelFileError(path, f"expected a <robot> root element, got <{root.tag}>")
    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                  load_collision_meshes=False)
    except Exception as exc:  # lxml / yourdfpy raise many types on malformed XML
        raise ModelFileError(path, f"URDF does not parse: {exc}") from None
    robot = urdf.robot
    links = [link.name for link in robot.links]
    if not links:
        raise ModelFileError(path, "URDF has no <link>")
    if len(set(links)) != len(links):
        dup = sorted({n for n in links if links.count(n) > 1})
        raise ModelFileError(path, f"duplicate link names: {', '.join(dup)}")
    known = set(links)
    children: dict[str, str] = {}
    for joint in robot.joints:
        for role in ("parent", "child"):
            name = getattr(joint, role)
            if name not in known:
                raise ModelFileError(path, f"joint '{joint.name}' names {role} link '{name}', which is not a <link>")
        if joint.child in children:
            raise ModelFileError(path, f"link '{joint.child}' is the child of two joints: "
                                       f"'{children[joint.child]}' and '{joint.name}'")
        children[joint.child] = joint.name
        if joint.type in ("revolute", "prismatic") and joint.limit is None:
            raise ModelFileError(path, f"joint '{joint.name}' ({joint.type}) has no <limit>")
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise ModelFileError(path, f"expected one root link, found {len(roots)}: {', '.join(roots) or 'none (a loop)'}")
    return urdf


def pinocchio_model(path: Path | str, floating: bool = True):
    """The :class:`pinocchio.Model` of a URDF, with a free-flyer root when ``floating``."""
    import pinocchio as pin

    path = Path(path)
    read_urdf(path)
    try:
        if floating:
            return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        return pin.buildModelFromUrdf(str(path))
    except Exception as exc:
        raise ModelFileError(path, f"Pinocchio could not build the model: {exc}") from None
