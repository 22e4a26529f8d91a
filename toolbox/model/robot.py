"""Robot: a URDF plus robot.yaml (chains, contact sites, precedence, support masses, limits).

``Robot.load("robots/coman")`` (a folder holding robot.yaml, or the robot.yaml itself) validates
everything at construction: every frame robot.yaml names must be a frame of the URDF, every chain
must be a chain, every contact site must lie on its chain.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np
from toolbox.errors import ChainError, FrameNotFoundError, RobotConfigError, UnknownNameError
from toolbox.model.urdf import package_share, pinocchio_model, prepared_urdf, read_urdf
from toolbox.io.yaml_io import read_mapping

__all__ = ["Robot", "Chain", "ContactSite", "ParentJoint", "CHAIN_GROUPS", "default_robot_dir", "plan_with_robot",
           "robot_config_of_plan"]

def default_robot_dir(name: str = "coman") -> Path:
    """A robot folder shipped with the toolbox (``robots/<name>``)."""
    from toolbox.model.data import robots_dir

    return robots_dir() / name


@dataclass(frozen=True)
class Chain:
    """A serial chain from ``root`` link to ``tip`` link; ``links`` and movable ``joints`` root to tip."""

    name: str
    root: str
    tip: str
    links: tuple[str, ...]
    joints: tuple[str, ...]
    group: str = "torso"  # "leg" | "arm" | "torso": which task group its contacts belong to


CHAIN_GROUPS = ("leg", "arm", "torso")


@dataclass(frozen=True)
class ParentJoint:
    """The joint above a link: its parent link, the joint's name and URDF type."""

    link: str
    joint: str
    type: str


@dataclass(frozen=True)
class ContactSite:
    """A place on the robot that may touch the environment.

    kind "surface": a flat patch (sole, palm) whose forces act at the corner ``points``;
    kind "point": one point force at ``frame`` (knee, elbow). The contact frame's z-axis is the
    inward normal: the surface normal when the site is flat on a surface. ``grip_force`` [N]: a
    surface site that can close around a rail (a hand): on a box marked ``grasp`` it may pull and
    twist, each of its force points carrying at most grip_force / len(points) in any direction
    (None: it only presses).
    """

    name: str
    chain: str
    frame: str
    kind: str
    precedence: int
    support_mass: str
    points: tuple[str, ...] = field(default_factory=tuple)
    grip_force: float | None = None

    @property
    def force_frames(self) -> tuple[str, ...]:
        """Frames at which contact forces act."""
        return self.points if self.kind == "surface" else (self.frame,)


class Robot:
    """A validated robot description. Attributes: ``model`` (pinocchio.Model with a free-flyer
    root), ``chains``, ``contact_sites``, ``torque_limits`` [N m] per actuated joint, ``q_home``."""

    def __init__(self, config_path: Path, config: dict, urdf_path: Path, source_urdf_path: Path | None = None):
        import pinocchio as pin

        self.config_path = config_path
        self.urdf_path = urdf_path                                # the file loaded (:func:`prepared_urdf`'s)
        self.source_urdf_path = source_urdf_path or urdf_path     # the file robot.yaml names
        self.name: str = str(config.get("name", self.source_urdf_path.stem))
        self.urdf = read_urdf(urdf_path)
        self.model = pinocchio_model(urdf_path, floating=True)
        self.frame_names: list[str] = [f.name for f in self.model.frames]
        self.joint_names: list[str] = [self.model.names[i] for i in range(2, self.model.njoints)]
        self.base_frame = self._frame_key(config.get("base_frame", self.model.frames[1].name), "base_frame")
        parent_of = {j.child: (j.parent, j.name, j.type) for j in self.urdf.robot.joints}
        self._parent_of = parent_of
        self._links = {link.name for link in self.urdf.robot.links}
        self.chains = {n: self._chain(n, c) for n, c in self._mapping(config, "chains").items()}
        self.contact_sites = {n: self._site(n, s) for n, s in self._mapping(config, "contact_sites").items()}
        self._pads = None
        self.torque_limits = self._torque_limits(config.get("torque_limits") or {})
        self.q_home = self._home(config.get("home") or {})
        self.demonstration_markers = self._markers(config.get("demonstration_markers") or {})
        self.collision_spheres = self._collision_spheres(config.get("collision_spheres"))
        self.total_mass = float(pin.computeTotalMass(self.model))
        self.weight = self.total_mass * float(np.linalg.norm(self.model.gravity.linear))  # [N]

    # ---------------------------------------------------------------- construction
    @classmethod
    def load(cls, path: Path | str | None = None) -> "Robot":
        """A robot from its folder, its robot.yaml, or the name of a packaged robot (``robots/<name>``,
        e.g. ``"coman"``). robot.yaml's ``urdf`` is a path relative to it, or ``{package: <Python
        distribution>, path: <file under its share folder>, extra: <this project's pip extra that
        installs it>}``; its optional ``frames`` adds frames the URDF lacks (:func:`prepared_urdf`)."""
        path = Path(path) if path is not None else default_robot_dir()
        if not path.exists() and len(path.parts) == 1 and default_robot_dir(path.name).is_dir():
            path = default_robot_dir(path.name)
        config_path = path / "robot.yaml" if path.is_dir() else path
        config = read_mapping(config_path, "robot.yaml not found")
        urdf_path = cls._urdf_source(config_path, config)
        frames = cls._extra_frames(config_path, config.get("frames"), urdf_path)
        return cls(config_path, config, prepared_urdf(urdf_path, frames), urdf_path)

    @staticmethod
    def _urdf_source(config_path: Path, config: dict) -> Path:
        """The URDF robot.yaml's ``urdf`` names (module docstring of :meth:`load`)."""
        spec = config.get("urdf")
        if spec is None:
            raise RobotConfigError(config_path, "urdf", "missing: give the URDF path (relative to robot.yaml) "
                                                        "or {package, path}")
        if isinstance(spec, dict):
            if not isinstance(spec.get("package"), str) or not isinstance(spec.get("path"), str):
                raise RobotConfigError(config_path, "urdf", f"expected {{package: <name>, path: <file>}}, got {spec!r}")
            share = package_share(spec["package"])
            if share is None:
                how = f'pip install -e ".[{spec["extra"]}]"' if spec.get("extra") else f"pip install {spec['package']}"
                raise RobotConfigError(config_path, "urdf.package",
                                       f"the Python package '{spec['package']}' that holds this robot's URDF is not "
                                       f"installed: {how}")
            urdf_path = share / spec["path"]
        else:
            urdf_path = (config_path.parent / str(spec)).resolve()
        if not urdf_path.is_file():
            raise RobotConfigError(config_path, "urdf", f"file {urdf_path} not found")
        return urdf_path

    @staticmethod
    def _extra_frames(config_path: Path, spec, urdf_path: Path) -> dict:
        """robot.yaml's ``frames``: {name: {parent: <link of the URDF>, xyz: [3 m], rpy: [3 rad]}}, checked."""
        if spec is None:
            return {}
        if not isinstance(spec, dict):
            raise RobotConfigError(config_path, "frames", f"expected {{name: {{parent, xyz, rpy}}}}, got {type(spec).__name__}")
        links = {link.name for link in read_urdf(urdf_path).robot.links}
        for name, f in spec.items():
            key = f"frames.{name}"
            if name in links:
                raise RobotConfigError(config_path, key, f"the URDF already has a link '{name}'")
            if not isinstance(f, dict) or set(f) - {"parent", "xyz", "rpy"}:
                raise RobotConfigError(config_path, key, f"expected {{parent: <link>, xyz: [x, y, z], rpy: [r, p, y]}}, "
                                                         f"got {f!r}")
            if f.get("parent") not in links:
                raise RobotConfigError(config_path, f"{key}.parent",
                                       str(UnknownNameError(str(f.get("parent")), sorted(links), f"the links of {urdf_path.name}")))
            for k in ("xyz", "rpy"):
                v = f.get(k, [0.0, 0.0, 0.0])
                if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) and np.isfinite(x) for x in v)):
                    raise RobotConfigError(config_path, f"{key}.{k}", f"expected 3 finite numbers, got {v!r}")
        return spec

    def _mapping(self, config: dict, key: str) -> dict:
        value = config.get(key) or {}
        if not isinstance(value, dict):
            raise RobotConfigError(self.config_path, key, f"expected a mapping, got {type(value).__name__}")
        return value

    def _frame_key(self, name, key: str) -> str:
        if name not in self.frame_names:
            raise RobotConfigError(self.config_path, key,
                                   str(FrameNotFoundError(str(name), self.frame_names, str(self.urdf_path))))
        return str(name)

    def _chain(self, name: str, spec: dict) -> Chain:
        key = f"chains.{name}"
        if not isinstance(spec, dict) or "root" not in spec or "tip" not in spec or "group" not in spec:
            raise RobotConfigError(self.config_path, key, "expected {root: <link>, tip: <link>, group: leg | arm | torso}")
        if spec["group"] not in CHAIN_GROUPS:
            raise RobotConfigError(self.config_path, f"{key}.group",
                                   f"expected one of {', '.join(CHAIN_GROUPS)}, got {spec['group']!r}")
        links = {link.name for link in self.urdf.robot.links}
        for role in ("root", "tip"):
            if spec[role] not in links:
                raise RobotConfigError(self.config_path, f"{key}.{role}",
                                       f"'{spec[role]}' is not a link of {self.urdf_path.name}; "
                                       f"links: {', '.join(sorted(links))}")
        path, joints, node = [spec["tip"]], [], spec["tip"]
        while node != spec["root"]:
            if node not in self._parent_of:
                raise ChainError(self.config_path, name, spec["root"], spec["tip"],
                                 f"'{spec['root']}' is not an ancestor of '{spec['tip']}'")
            parent, jname, jtype = self._parent_of[node]
            if jtype != "fixed":
                joints.append(jname)
            node = parent
            path.append(node)
        if not joints:
            raise ChainError(self.config_path, name, spec["root"], spec["tip"], "it has no movable joint")
        return Chain(name, spec["root"], spec["tip"], tuple(reversed(path)), tuple(reversed(joints)), str(spec["group"]))

    # ---------------------------------------------------------------- contact points
    @property
    def pads(self) -> dict:
        """Point contact frame -> the collision sphere it sits on (:func:`toolbox.kinematics.collision.pad_sphere`):
        such a site touches a surface with that sphere, at the sphere's lowest point (the knees)."""
        if self._pads is None:
            from toolbox.kinematics.collision import collision_model, pad_sphere

            spheres, _ = collision_model(self)
            self._pads = {site.frame: pad for site in self.contact_sites.values()
                          if (pad := pad_sphere(self, spheres, site)) is not None}
        return self._pads

    def without_pads(self) -> "Robot":
        """The same robot with every point contact at its frame (``planner.pads: false``); the
        robot itself when it has no pads (so applying it twice copies once)."""
        import copy

        if self._pads == {}:
            return self

        other = copy.copy(self)
        other._pads = {}
        return other

    def contact_position(self, data, frame: str) -> np.ndarray:
        """World position [m] of the point where a contact frame's force acts, from Pinocchio
        ``data`` after ``framesForwardKinematics``: the frame itself, or for a frame on a pad
        sphere that sphere's lowest point (centre - r z_world)."""
        pad = self.pads.get(frame)
        if pad is None:
            return data.oMf[self.frame_id(frame)].translation.copy()
        M = data.oMf[self.frame_id(pad.link)]
        return pad.lowest_point(M.translation, M.rotation)

    def contact_point(self, data, frame: str) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`contact_position` and the translational Jacobian (3 x nv, LOCAL_WORLD_ALIGNED) of
        the body point there (``data`` after ``computeJointJacobians`` too): for a pad, the point of
        the sphere's link now lowest."""
        import pinocchio as pin

        x = self.contact_position(data, frame)
        pad = self.pads.get(frame)
        fid = self.frame_id(frame if pad is None else pad.link)
        J = pin.getFrameJacobian(self.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        if pad is None:
            return x, J[:3]
        d = x - data.oMf[fid].translation
        skew = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
        return x, J[:3] - skew @ J[3:]

    # ---------------------------------------------------------------- tree queries
    def parent(self, link: str) -> ParentJoint | None:
        """The joint above ``link`` (None for the root link)."""
        if link not in self._links:
            raise UnknownNameError(link, sorted(self._links), f"the links of {self.urdf_path.name}")
        p = self._parent_of.get(link)
        return None if p is None else ParentJoint(*p)

    def link_of_frame(self, frame: str) -> str:
        """The URDF link a frame belongs to (a link is its own; a joint frame its child link)."""
        self.frame_id(frame)  # an unknown frame raises FrameNotFoundError
        return self._frame_link(frame)

    def fixed_ancestors(self, link: str) -> list[str]:
        """``link`` and the links it hangs from through fixed joints only, nearest first."""
        out = [link]
        p = self.parent(link)
        while p is not None and p.type == "fixed":
            out.append(p.link)
            p = self.parent(p.link)
        return out

    def rigid_group(self, link: str) -> set[str]:
        """Every link rigidly attached to ``link`` (connected to it through fixed joints, up or down)."""
        top = self.fixed_ancestors(link)[-1]
        group, todo = {top}, [top]
        while todo:
            node = todo.pop()
            for child, (parent, _, jtype) in self._parent_of.items():
                if parent == node and jtype == "fixed" and child not in group:
                    group.add(child)
                    todo.append(child)
        return group

    def chain_of_link(self, link: str) -> str | None:
        """The first chain met walking from ``link`` towards the root (None if none)."""
        node = link
        while True:
            for chain in self.chains.values():
                if node in chain.links[1:]:
                    return chain.name
            p = self.parent(node)
            if p is None:
                return None
            node = p.link

    def group_of_site(self, site: str) -> str:
        """The group (leg | arm | torso) of a contact site's chain, from robot.yaml."""
        return self.chains[self.contact_site(site).chain].group

    def _frame_link(self, frame: str) -> str:
        f = self.model.frames[self.model.getFrameId(frame)]
        import pinocchio as pin

        if f.type == pin.FrameType.BODY:
            return f.name
        for j in self.urdf.robot.joints:
            if j.name == f.name:
                return j.child
        return f.name

    def _on_chain(self, frame: str, chain: Chain) -> bool:
        """True if the frame's link is on the chain or hangs (through fixed joints) off its links."""
        node = self._frame_link(frame)
        while node not in chain.links:
            if node not in self._parent_of:
                return False
            parent, _, jtype = self._parent_of[node]
            if jtype != "fixed" and node not in chain.links:
                # a movable joint off the chain: only allowed below the tip
                return self._is_below(parent, chain.tip)
            node = parent
        return True

    def _is_below(self, link: str, ancestor: str) -> bool:
        node = link
        while True:
            if node == ancestor:
                return True
            if node not in self._parent_of:
                return False
            node = self._parent_of[node][0]

    def _site(self, name: str, spec: dict) -> ContactSite:
        key = f"contact_sites.{name}"
        if not isinstance(spec, dict):
            raise RobotConfigError(self.config_path, key, "expected a mapping")
        missing = [k for k in ("chain", "frame", "kind", "precedence", "support_mass") if k not in spec]
        if missing:
            raise RobotConfigError(self.config_path, key, f"missing keys: {', '.join(missing)}")
        if spec["chain"] not in self.chains:
            raise RobotConfigError(self.config_path, f"{key}.chain",
                                   f"unknown chain '{spec['chain']}'; chains: {', '.join(self.chains)}")
        if spec["kind"] not in ("surface", "point"):
            raise RobotConfigError(self.config_path, f"{key}.kind", f"expected 'surface' or 'point', got {spec['kind']!r}")
        frame = self._frame_key(spec["frame"], f"{key}.frame")
        points = tuple(self._frame_key(p, f"{key}.points") for p in spec.get("points") or ())
        if spec["kind"] == "surface" and len(points) < 3:
            raise RobotConfigError(self.config_path, f"{key}.points",
                                   f"a surface contact needs at least 3 corner frames, got {len(points)}")
        chain = self.chains[spec["chain"]]
        for f in (frame,) + points:
            if not self._on_chain(f, chain):
                raise RobotConfigError(self.config_path, f"{key}.frame",
                                       f"frame '{f}' is not on chain '{chain.name}' ({chain.root} -> {chain.tip})")
        grip = spec.get("grip_force")
        if grip is not None:
            if isinstance(grip, bool) or not isinstance(grip, (int, float)) or not np.isfinite(grip) or grip <= 0:
                raise RobotConfigError(self.config_path, f"{key}.grip_force", f"expected a positive force [N], got {grip!r}")
            if spec["kind"] != "surface":
                raise RobotConfigError(self.config_path, f"{key}.grip_force",
                                       "only a surface site (a palm with corner points) can grasp")
            grip = float(grip)
        return ContactSite(name, chain.name, frame, spec["kind"], int(spec["precedence"]),
                           self._frame_key(spec["support_mass"], f"{key}.support_mass"), points, grip)

    def _torque_limits(self, spec: dict) -> dict[str, float]:
        limits = {}
        for j in self.urdf.robot.joints:
            if j.type != "fixed":
                limits[j.name] = float(j.limit.effort) if j.limit is not None and j.limit.effort else np.inf
        default = spec.get("default", "urdf_effort")
        if default != "urdf_effort":
            try:
                limits = {k: float(default) for k in limits}
            except (TypeError, ValueError):
                raise RobotConfigError(self.config_path, "torque_limits.default",
                                       f"expected 'urdf_effort' or a number [N m], got {default!r}") from None
        for jname, value in (spec.get("overrides") or {}).items():
            if jname not in limits:
                raise RobotConfigError(self.config_path, f"torque_limits.overrides.{jname}",
                                       str(UnknownNameError(jname, list(limits), "the URDF's joints")))
            limits[jname] = float(value)
        return limits

    def _collision_spheres(self, name) -> dict[str, list[tuple[np.ndarray, float]]]:
        """robot.yaml's ``collision_spheres``: a YAML file beside it (written by ``climb robot spheres
        ROBOT --write FILE``) of spheres fitted to the links' meshes, {link: [{xyz: [m], radius: m}]};
        the planner's collision model adds them to the URDF's own spheres and boxes. {} without."""
        if name is None:
            return {}
        path = (self.config_path.parent / str(name)).resolve()
        data = read_mapping(path, f"collision spheres file not found (robot.yaml key collision_spheres of "
                                  f"{self.config_path})")
        out = {}
        for link, spheres in (data.get("links") or {}).items():
            if link not in self._links:
                raise RobotConfigError(path, f"links.{link}", str(UnknownNameError(str(link), sorted(self._links),
                                                                                f"the links of {self.urdf_path.name}")))
            items = []
            for i, sph in enumerate(spheres or []):
                xyz, r = (sph or {}).get("xyz"), (sph or {}).get("radius")
                if not (isinstance(xyz, list) and len(xyz) == 3 and all(isinstance(x, (int, float)) for x in xyz)
                        and isinstance(r, (int, float)) and r > 0):
                    raise RobotConfigError(path, f"links.{link}[{i}]", f"expected {{xyz: [x, y, z], radius: > 0}}, got {sph!r}")
                items.append((np.asarray(xyz, float), float(r)))
            out[str(link)] = items
        return out

    def _markers(self, spec: dict) -> dict[str, str]:
        if not isinstance(spec, dict):
            raise RobotConfigError(self.config_path, "demonstration_markers", "expected {marker: contact site}")
        for marker, site in spec.items():
            if site not in self.contact_sites:
                raise RobotConfigError(self.config_path, f"demonstration_markers.{marker}",
                                       str(UnknownNameError(str(site), list(self.contact_sites), "contact_sites")))
        return {str(k): str(v) for k, v in spec.items()}

    def _home(self, spec: dict) -> np.ndarray:
        import pinocchio as pin

        q = pin.neutral(self.model)
        base = spec.get("base") or {}
        q[:3] = np.asarray(base.get("position", [0.0, 0.0, 0.0]), dtype=float)
        quat = np.asarray(base.get("quaternion", [0.0, 0.0, 0.0, 1.0]), dtype=float)
        q[3:7] = quat / np.linalg.norm(quat)
        for jname, value in (spec.get("joints") or {}).items():
            q[self.joint_index_q(jname, where="home.joints")] = float(value)
        return q

    # ---------------------------------------------------------------- queries
    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise FrameNotFoundError(name, self.frame_names, self.urdf_path.name)
        return self.model.getFrameId(name)

    def joint_index_q(self, name: str, where: Optional[str] = None) -> int:
        """Index of a 1-dof joint in q (Pinocchio layout: base position, quaternion xyzw, joints)."""
        if name not in self.joint_names:
            err = UnknownNameError(name, self.joint_names, where or "the robot's joints")
            if where:
                raise RobotConfigError(self.config_path, where, str(err))
            raise err
        return self.model.joints[self.model.getJointId(name)].idx_q

    def contact_site(self, name: str) -> ContactSite:
        if name not in self.contact_sites:
            raise UnknownNameError(name, list(self.contact_sites), f"{self.config_path}: contact_sites")
        return self.contact_sites[name]

    @property
    def q_lower(self) -> np.ndarray:
        lo = np.array(self.model.lowerPositionLimit, dtype=float)
        lo[:3], lo[3:7] = -np.inf, -1.0
        return lo

    @property
    def q_upper(self) -> np.ndarray:
        hi = np.array(self.model.upperPositionLimit, dtype=float)
        hi[:3], hi[3:7] = np.inf, 1.0
        return hi

    def random_configuration(self, rng: np.random.Generator, base_box: float = 1.0) -> np.ndarray:
        """A configuration with joints uniform within limits and a random base pose."""
        return random_configuration(self.model, rng, base_box)

    def summary(self) -> str:
        loaded = f" (loaded as {self.urdf_path})" if self.urdf_path != self.source_urdf_path else ""
        lines = [f"robot {self.name}: {self.source_urdf_path}{loaded}",
                 f"  total mass {self.total_mass:.6f} kg, nq={self.model.nq}, nv={self.model.nv}",
                 f"  joints ({len(self.joint_names)}):"]
        for jname in self.joint_names:
            jid = self.model.getJointId(jname)
            iq = self.model.joints[jid].idx_q
            lines.append(f"    {jname:16s} [{self.model.lowerPositionLimit[iq]:+.4f}, "
                         f"{self.model.upperPositionLimit[iq]:+.4f}] rad, tau_max {self.torque_limits[jname]:g} N m")
        lines.append(f"  chains ({len(self.chains)}):")
        for c in self.chains.values():
            lines.append(f"    {c.name:10s} {c.root} -> {c.tip}: {', '.join(c.joints)}")
        lines.append(f"  contact sites ({len(self.contact_sites)}):")
        for s in self.contact_sites.values():
            pts = f", points {', '.join(s.points)}" if s.points else ""
            lines.append(f"    {s.name:8s} {s.kind:7s} frame {s.frame} on {s.chain}, precedence {s.precedence}, "
                         f"support mass {s.support_mass}{pts}")
        lines.append(f"  frames ({len(self.frame_names)}): {', '.join(self.frame_names)}")
        return "\n".join(lines)


def random_configuration(model, rng: np.random.Generator, base_box: float = 1.0) -> np.ndarray:
    """Joints uniform within the model's limits; base position uniform in a cube of half-size
    ``base_box`` [m] and a uniformly random unit quaternion, for any Pinocchio model."""
    import pinocchio as pin

    lo = np.array(model.lowerPositionLimit, dtype=float)
    hi = np.array(model.upperPositionLimit, dtype=float)
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    q = pin.randomConfiguration(model, np.maximum(lo, -1e3), np.minimum(hi, 1e3)).copy()
    for j in model.joints[1:]:
        name = j.shortname()
        if name == "JointModelFreeFlyer":
            q[j.idx_q:j.idx_q + 3] = rng.uniform(-base_box, base_box, 3)
            quat = rng.normal(size=4)
            q[j.idx_q + 3:j.idx_q + 7] = quat / np.linalg.norm(quat)
        elif j.nq == 1:
            q[j.idx_q] = rng.uniform(lo[j.idx_q], hi[j.idx_q])
    return q


def robot_config_of_plan(plan: dict, base: Path) -> Path:
    """The robot.yaml a plan.json dict was made with: its ``robot.config`` (relative to ``base``,
    the folder of plan.json), else (files written before that key) the robot.yaml beside its
    ``robot.urdf``."""
    rel = plan["robot"].get("config")
    if rel:
        return (Path(base) / rel).resolve()
    return (Path(base) / plan["robot"]["urdf"]).resolve().parent / "robot.yaml"


def plan_with_robot(plan_path) -> tuple[dict, "Robot"]:
    """(plan.json as a dict, the robot it was planned for (:func:`robot_config_of_plan`), with the
    plan's effective torque limits)."""
    from toolbox.io.plan_json import read_plan_json, robot_for_plan

    plan_path = Path(plan_path)
    plan = read_plan_json(plan_path)
    return plan, robot_for_plan(Robot.load(robot_config_of_plan(plan, plan_path.parent)), plan)
