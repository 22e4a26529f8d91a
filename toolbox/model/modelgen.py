"""Build a URDF from a compact robot parameter table (``robots/<name>/model.yaml``).

The table lists links (mass [kg], centre of mass [m], inertia about the CoM [kg m^2]), joints
(origin [m, rad], axis, limits [rad, N m, rad/s]), extra fixed frames and collision primitives.
:func:`build_urdf` turns it into a :class:`yourdfpy.URDF`, :func:`urdf_xml` into the text that is
committed as ``robots/<name>/<name>.urdf``.

Every link without an inertial in the table gets an explicit zero inertial: PyBullet gives a link
without ``<inertial>`` a mass of 1 kg, which would double COMAN's weight.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np
from toolbox.errors import RobotConfigError

__all__ = ["load_table", "build_urdf", "urdf_xml", "write_urdf", "rpy_matrix", "homogeneous"]

_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


def rpy_matrix(rpy) -> np.ndarray:
    """Rotation matrix of URDF roll-pitch-yaw angles [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def homogeneous(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def load_table(path: Path | str) -> dict:
    from toolbox.io.yaml_io import read_mapping

    path = Path(path)
    table = read_mapping(path, "model table not found")
    table["_path"] = str(path)
    return table


def _vec(table, key: str, value, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise RobotConfigError(table.get("_path", "<table>"), key, f"expected {n} finite numbers, got {value!r}")
    return arr


def _require(table, mapping: Mapping, key: str, where: str) -> Any:
    if key not in mapping:
        raise RobotConfigError(table.get("_path", "<table>"), f"{where}.{key}", "missing")
    return mapping[key]


def build_urdf(table: dict):
    """The :class:`yourdfpy.URDF` described by a parameter table (see module doc)."""
    import yourdfpy as yd

    path = table.get("_path", "<table>")
    links_in = table.get("links") or {}
    joints_in = table.get("joints") or []
    frames_in = table.get("frames") or []
    collision_in = table.get("collision") or {}

    names: list[str] = [table.get("root") or ""]
    for i, j in enumerate(joints_in):
        names.append(_require(table, j, "child", f"joints[{i}]"))
    for i, f in enumerate(frames_in):
        names.append(_require(table, f, "name", f"frames[{i}]"))
    if not names[0]:
        raise RobotConfigError(path, "root", "missing: name the root link")
    known = set(names)
    for key in list(links_in) + list(collision_in):
        if key not in known:
            raise RobotConfigError(path, f"links/collision.{key}", "names a link that no joint or frame creates")

    links = []
    for name in names:
        spec = links_in.get(name)
        if spec is None:
            inertial = yd.Inertial(origin=np.eye(4), mass=0.0, inertia=np.zeros((3, 3)))
        else:
            m = float(_require(table, spec, "mass", f"links.{name}"))
            c = _vec(table, f"links.{name}.com", _require(table, spec, "com", f"links.{name}"), 3)
            ixx, ixy, ixz, iyy, iyz, izz = _vec(
                table, f"links.{name}.inertia", _require(table, spec, "inertia", f"links.{name}"), 6
            )
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            inertial = yd.Inertial(origin=homogeneous(c), mass=m, inertia=inertia)
        collisions = []
        for k, prim in enumerate(collision_in.get(name) or []):
            key = f"collision.{name}[{k}]"
            origin = homogeneous(_vec(table, key + ".xyz", prim.get("xyz", (0, 0, 0)), 3), prim.get("rpy", (0, 0, 0)))
            if "sphere" in prim:
                geom = yd.Geometry(sphere=yd.Sphere(radius=float(prim["sphere"])))
            elif "box" in prim:
                geom = yd.Geometry(box=yd.Box(size=_vec(table, key + ".box", prim["box"], 3)))
            elif "cylinder" in prim:
                r, length = _vec(table, key + ".cylinder", prim["cylinder"], 2)
                geom = yd.Geometry(cylinder=yd.Cylinder(radius=float(r), length=float(length)))
            else:
                raise RobotConfigError(path, key, f"expected one of sphere, box, cylinder; got {sorted(prim)}")
            collisions.append(yd.Collision(name=f"{name}_collision_{k}", origin=origin, geometry=geom))
        visuals = [yd.Visual(name=c.name.replace("collision", "visual"), origin=c.origin, geometry=c.geometry)
                   for c in collisions]
        links.append(yd.Link(name=name, inertial=inertial, visuals=visuals, collisions=collisions))

    joints = []
    for i, j in enumerate(joints_in):
        where = f"joints[{i}]"
        jtype = _require(table, j, "type", where)
        if jtype not in _JOINT_TYPES:
            raise RobotConfigError(path, f"{where}.type", f"expected one of {', '.join(_JOINT_TYPES)}, got {jtype!r}")
        origin = homogeneous(_vec(table, where + ".xyz", j.get("xyz", (0, 0, 0)), 3),
                             _vec(table, where + ".rpy", j.get("rpy", (0, 0, 0)), 3))
        axis = limit = None
        if jtype != "fixed":
            axis = _vec(table, where + ".axis", _require(table, j, "axis", where), 3)
            if jtype != "continuous":
                lo, hi, effort, vel = _vec(table, where + ".limit", _require(table, j, "limit", where), 4)
                if lo > hi:
                    raise RobotConfigError(path, where + ".limit", f"lower {lo} > upper {hi}")
                limit = yd.Limit(effort=effort, velocity=vel, lower=lo, upper=hi)
        joints.append(yd.Joint(name=_require(table, j, "name", where), type=jtype,
                               parent=_require(table, j, "parent", where), child=j["child"],
                               origin=origin, axis=axis, limit=limit))
    for i, f in enumerate(frames_in):
        where = f"frames[{i}]"
        origin = homogeneous(_vec(table, where + ".xyz", f.get("xyz", (0, 0, 0)), 3),
                             _vec(table, where + ".rpy", f.get("rpy", (0, 0, 0)), 3))
        joints.append(yd.Joint(name=f"{f['name']}_joint", type="fixed",
                               parent=_require(table, f, "parent", where), child=f["name"], origin=origin))
    robot = yd.Robot(name=str(table.get("name", "robot")), links=links, joints=joints)
    return yd.URDF(robot=robot, build_scene_graph=False, load_meshes=False)


def urdf_xml(table: dict) -> str:
    """The URDF text of a parameter table, with a header saying where it comes from."""
    from lxml import etree  # yourdfpy's own XML backend

    # yourdfpy's write_xml_string drops keyword arguments, so pretty-print here.
    tree = build_urdf(table).write_xml()
    text = etree.tostring(tree, xml_declaration=True, encoding="utf-8", pretty_print=True).decode()
    source = Path(table.get("_path", "model.yaml")).name
    header = f"<!-- Generated from {source} by `climb urdf`; do not edit by hand. -->\n"
    if text.startswith("<?xml"):
        first, _, rest = text.partition("\n")
        return first + "\n" + header + rest
    return header + text


def write_urdf(table_path: Path | str, out: Path | str) -> Path:
    out = Path(out)
    out.write_text(urdf_xml(load_table(table_path)))
    return out
