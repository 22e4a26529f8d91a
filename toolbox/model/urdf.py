"""Read and validate a URDF (with yourdfpy) before Pinocchio sees it.

Pinocchio's URDF parser reports malformed files with terse C++ messages (or aborts); this
module checks the file first and raises :class:`~toolbox.errors.ModelFileError` naming the file
and the offending link or joint.
"""
from __future__ import annotations

from pathlib import Path

from toolbox.errors import ModelFileError

__all__ = ["read_urdf", "pinocchio_model", "prepared_urdf", "package_share", "write_once"]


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


def write_once(text: str, stem: str, folder: str) -> Path:
    """``text`` written to ``<tmp>/<folder>-<user>/<stem>-<hash of text>.urdf`` unless that file
    already holds it (atomically, through a uniquely named temporary file: a file another process
    or thread is writing is never read half-written); its path."""
    import hashlib
    import os
    import tempfile

    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    user = os.getuid() if hasattr(os, "getuid") else os.getlogin()
    out = Path(tempfile.gettempdir()) / f"{folder}-{user}" / f"{stem}-{digest}.urdf"
    if out.is_file() and out.read_text() == text:
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".tmp")  # a name no other writer has
    with os.fdopen(fd, "w") as f:
        f.write(text)
    Path(tmp).replace(out)
    return out


def package_share(package: str, near: Path | None = None) -> Path | None:
    """The folder a ``package://<package>/`` URI names (ROS's convention: the package's share
    folder): a folder named ``package`` among ``near``'s ancestors, else the ``share/<package>``
    folder an installed Python distribution of that name carries (the cmeel wheels, e.g.
    example-robot-data, install under ``site-packages/cmeel.prefix/share``); None if neither."""
    from importlib import metadata

    if near is not None:
        for parent in Path(near).resolve().parents:
            if parent.name == package:
                return parent
    try:
        dist = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        return None
    marker = f"share/{package}/"
    for f in dist.files or ():
        s = f.as_posix()
        if marker in s:
            return Path(dist.locate_file(s[:s.index(marker) + len(marker) - 1]))
    return None


def prepared_urdf(source: Path, frames: dict | None = None) -> Path:
    """The URDF the toolbox loads for ``source``: ``source`` itself when it has no ``package://``
    mesh and ``frames`` is empty; else a copy (:func:`write_once`) with every ``package://`` mesh
    resolved to an absolute path (:func:`package_share`) and each of ``frames`` added as a
    massless link on a fixed joint: ``{name: {parent: <link>, xyz: [x, y, z], rpy: [r, p, y]}}``
    (metres, radians, in the parent link's frame; :meth:`toolbox.model.robot.Robot.load` checks
    them). Raises ModelFileError naming a ``package://`` mesh whose package is not found."""
    import xml.etree.ElementTree as ET

    source = Path(source)
    read_urdf(source)
    text = source.read_text()
    frames = frames or {}
    if "package://" not in text and not frames:
        return source
    root = ET.fromstring(text)
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            package, _, rest = name[len("package://"):].partition("/")
            share = package_share(package, source)
            if share is None:
                raise ModelFileError(source, f"mesh '{name}': package '{package}' is neither a folder above "
                                             f"the URDF nor an installed Python distribution")
            mesh.set("filename", str(share / rest))
        elif name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((source.parent / name).resolve()))
    for name, spec in frames.items():  # validated by Robot.load
        xyz, rpy = spec.get("xyz", [0.0, 0.0, 0.0]), spec.get("rpy", [0.0, 0.0, 0.0])
        ET.SubElement(root, "link", name=name)
        joint = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(joint, "origin", xyz=" ".join(f"{x:.9g}" for x in xyz), rpy=" ".join(f"{x:.9g}" for x in rpy))
        ET.SubElement(joint, "parent", link=spec["parent"])
        ET.SubElement(joint, "child", link=name)
    return write_once(ET.tostring(root, encoding="unicode"), source.stem, "toolbox-robots")
