"""The PyBullet world of a plan: floor, boxes and the robot, and a joint-torque interface.

One class is used by the posture hold (:mod:`toolbox.sim.pybullet_check`) and by the motion
execution (:mod:`toolbox.sim.execute`), so both see the same bodies, friction and time step.

- DIRECT mode (headless), deterministic overlapping pairs, gravity -9.81 m/s^2 along -z.
- Bullet combines the friction of two touching bodies by multiplying them: the robot's links get
  friction 1 and each surface the plan's coefficient, so contacts see the planned one.
- The URDF is loaded with ``URDF_USE_INERTIA_FROM_FILE`` (Bullet would otherwise recompute the
  inertia tensors from the collision shapes), so its dynamics match the Pinocchio model.
- The ~50 massless frames without geometry fixed to the links (contact points, sensors, soles) are
  pruned from the URDF PyBullet loads (:func:`simulation_urdf`): they change nothing physical and
  made a step ~3x dearer. (PyBullet's own ``URDF_MERGE_FIXED_LINKS`` is not used: it drops the
  inertial origins of merged links, which moved the CoM by 1.6 cm in a measurement.) Positions of
  pruned frames come from Pinocchio's kinematics of the simulated configuration (:meth:`World.q`).
- PyBullet places a base by its *inertial* frame; :meth:`World.set_state` and
  :meth:`World.base` convert to and from the root link's frame, the toolbox's convention.
- Joint arrays are in ``robot.joint_names`` order (Pinocchio's velocity order).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from toolbox.errors import ToolboxError
from toolbox.kinematics.floating_base import from_pybullet_base, to_pybullet_base

__all__ = ["World", "contact_totals", "collision_link", "surface_body", "simulation_urdf"]


def collision_link(robot, frame: str) -> str:
    """The link whose collision geometry touches for a contact frame (up through fixed joints)."""
    from toolbox.kinematics.collision import collision_model

    spheres, boxes = collision_model(robot)
    with_geometry = {s.link for s in spheres} | {b.link for b in boxes}
    node = robot._frame_link(frame)
    while node not in with_geometry and node in robot._parent_of and robot._parent_of[node][2] == "fixed":
        node = robot._parent_of[node][0]
    return node


def simulation_urdf(robot) -> Path:
    """The robot's URDF without the links that carry no mass, no geometry and no such descendant
    (written once per URDF content to the temporary folder; mesh file names made absolute)."""
    import xml.etree.ElementTree as ET

    from toolbox.model.urdf import write_once

    text = Path(robot.urdf_path).read_text()
    root = ET.fromstring(text)
    children: dict[str, list[str]] = {}
    for j in root.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
    links = {link.get("name"): link for link in root.findall("link")}

    def empty(name: str) -> bool:
        link = links[name]
        mass = link.find("inertial/mass")
        own = (mass is not None and float(mass.get("value", 0)) > 0) or link.find("collision") is not None \
            or link.find("visual") is not None
        return not own and all(empty(c) for c in children.get(name, []))

    parents = {c for cs in children.values() for c in cs}
    drop = {n for n in links if n in parents and empty(n)}
    for j in root.findall("joint"):
        if j.find("child").get("link") in drop:
            root.remove(j)
    for n in drop:
        root.remove(links[n])
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((Path(robot.urdf_path).parent / name).resolve()))
    return write_once(ET.tostring(root, encoding="unicode"), Path(robot.urdf_path).stem, "toolbox-sim")


def surface_body(surface: str) -> str:
    """The body name of a surface name ("table.top" -> "table", "floor" -> "floor")."""
    return surface.split(".")[0]


def contact_totals(points) -> dict[tuple[str, str], float]:
    """{(robot link, body name): total normal force [N]} of a world's ``contact_points()``."""
    out: dict[tuple[str, str], float] = {}
    for link, body, _, _, f in points:
        out[(link, body)] = out.get((link, body), 0.0) + f
    return out


class World:
    """A PyBullet client holding the plan's environment and the robot.

    ``time_step`` [s], ``solver_iterations``: Bullet's constraint solver iterations per step.
    Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, robot, environment: dict, time_step: float, solver_iterations: int = 100):
        import pybullet

        self.pb = pybullet
        self.robot = robot
        self.environment = environment
        self.time_step = float(time_step)
        self.solver_iterations = int(solver_iterations)
        self.cid = pybullet.connect(pybullet.DIRECT)
        self.body_names: dict[int, str] = {}
        self.reset()

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.cid is not None:
            self.pb.disconnect(self.cid)
            self.cid = None

    # ------------------------------------------------------------------ setup
    def reset(self) -> None:
        """Rebuild the world: floor, boxes, robot (joints at 0, default motors)."""
        pb, cid, env = self.pb, self.cid, self.environment
        pb.resetSimulation(physicsClientId=cid)
        pb.setGravity(0, 0, -9.81, physicsClientId=cid)
        pb.setTimeStep(self.time_step, physicsClientId=cid)
        pb.setPhysicsEngineParameter(numSolverIterations=self.solver_iterations, deterministicOverlappingPairs=1,
                                     physicsClientId=cid)
        fr = float(env.get("friction", 0.5))
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        floor_look = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[4, 4, 0.005], visualFramePosition=[0, 0, -0.005],
                                          rgbaColor=[0.85, 0.85, 0.82, 1], physicsClientId=cid)
        self.floor = pb.createMultiBody(0, plane, floor_look, basePosition=[0, 0, float(env.get("floor_z", 0.0))],
                                        physicsClientId=cid)
        pb.changeDynamics(self.floor, -1, lateralFriction=fr, physicsClientId=cid)
        self.body_names = {self.floor: "floor"}
        self.boxes = {}
        for b in env.get("boxes", []):
            half = [s / 2 for s in b["size"]]
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
            visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.75, 0.55, 0.35, 1],
                                          physicsClientId=cid)
            body = pb.createMultiBody(0, shape, visual, basePosition=b["center"], physicsClientId=cid)
            pb.changeDynamics(body, -1, lateralFriction=float(b.get("friction", fr)), physicsClientId=cid)
            self.body_names[body] = b["name"]
            self.boxes[b["name"]] = body
        self.body = pb.loadURDF(str(simulation_urdf(self.robot)), flags=pb.URDF_USE_INERTIA_FROM_FILE,
                                physicsClientId=cid)
        self.link_names = {-1: pb.getBodyInfo(self.body, physicsClientId=cid)[0].decode()}
        joints = {}
        for i in range(pb.getNumJoints(self.body, physicsClientId=cid)):
            info = pb.getJointInfo(self.body, i, physicsClientId=cid)
            self.link_names[i] = info[12].decode()
            if info[2] != pb.JOINT_FIXED:
                joints[info[1].decode()] = i
            pb.changeDynamics(self.body, i, lateralFriction=1.0, physicsClientId=cid)
        pb.changeDynamics(self.body, -1, lateralFriction=1.0, physicsClientId=cid)
        self.link_index = {v: k for k, v in self.link_names.items()}
        self.joint_names = list(self.robot.joint_names)
        self.joint_indices = [joints[n] for n in self.joint_names]
        self.inertial = pb.getDynamicsInfo(self.body, -1, physicsClientId=cid)[3:5]
        self.torque_mode = False

    def set_state(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Place the robot at Pinocchio configuration ``q`` with joint velocities ``v[6:]`` [rad/s]
        (base at rest)."""
        pb, cid = self.pb, self.cid
        pos, quat = to_pybullet_base(q, *self.inertial)
        pb.resetBasePositionAndOrientation(self.body, pos, quat, physicsClientId=cid)
        pb.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        qj = np.asarray(q[7:], float)
        vj = np.zeros_like(qj) if v is None else np.asarray(v[6:], float)
        for idx, a, w in zip(self.joint_indices, qj, vj):
            pb.resetJointState(self.body, idx, float(a), float(w), physicsClientId=cid)

    def torque_control(self) -> None:
        """Switch every joint to torque control: PyBullet's default velocity motors are disabled
        (VELOCITY_CONTROL with force 0), then :meth:`apply_torques` sets the joint torques."""
        self.pb.setJointMotorControlArray(self.body, self.joint_indices, self.pb.VELOCITY_CONTROL,
                                          forces=[0.0] * len(self.joint_indices), physicsClientId=self.cid)
        self.torque_mode = True

    def apply_torques(self, tau: np.ndarray) -> None:
        """Joint torques [N m] for the next step, ``robot.joint_names`` order."""
        self.pb.setJointMotorControlArray(self.body, self.joint_indices, self.pb.TORQUE_CONTROL,
                                          forces=[float(x) for x in tau], physicsClientId=self.cid)

    def step(self) -> None:
        self.pb.stepSimulation(physicsClientId=self.cid)

    def scale_masses(self, scale: float) -> None:
        """Every link's mass and rotational inertia times ``scale`` (model error; 1: unchanged)."""
        if scale == 1.0:
            return
        pb, cid = self.pb, self.cid
        for i in [-1] + list(range(pb.getNumJoints(self.body, physicsClientId=cid))):
            info = pb.getDynamicsInfo(self.body, i, physicsClientId=cid)
            pb.changeDynamics(self.body, i, mass=info[0] * scale,
                              localInertiaDiagonal=[x * scale for x in info[2]], physicsClientId=cid)

    def push_base(self, force) -> None:
        """An external force [N] (world frame) on the root link's origin for the next step."""
        pos = self.base()[0]
        self.pb.applyExternalForce(self.body, -1, [float(x) for x in force], [float(x) for x in pos],
                                   self.pb.WORLD_FRAME, physicsClientId=self.cid)

    def grip(self, link: str, box: str, max_force: float) -> int:
        """Close a hand around a box (a grasp): a fixed constraint from robot link ``link`` to box
        ``box`` at their placement now (no jump), Bullet's ``maxForce`` = ``max_force``; returns its
        id for :meth:`release`. Bullet caps each of the constraint's six rows: the force along each
        world axis at ``max_force`` [N] (so at most sqrt(3) max_force diagonally: the simulated grip
        can carry whatever the planned one may, |f| <= grip_force), the moment about each axis at
        ``max_force`` [N m] (in effect unbounded: what the hand can twist is bounded by the wrist's
        torque limits, which the controller clips to)."""
        pb, cid = self.pb, self.cid
        if box not in self.boxes:
            raise ToolboxError(f"grip: no box '{box}' in the simulated environment; boxes: {', '.join(self.boxes)}")
        idx = self.link_index[link]
        if idx == -1:
            pos, orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=cid)
        else:
            pos, orn = pb.getLinkState(self.body, idx, computeForwardKinematics=True, physicsClientId=cid)[:2]
        bpos, born = pb.getBasePositionAndOrientation(self.boxes[box], physicsClientId=cid)
        rel_pos, rel_orn = pb.multiplyTransforms(*pb.invertTransform(bpos, born), pos, orn)
        c = pb.createConstraint(self.body, idx, self.boxes[box], -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0], rel_pos,
                                childFrameOrientation=rel_orn, physicsClientId=cid)
        pb.changeConstraint(c, maxForce=float(max_force), physicsClientId=cid)
        return c

    def grip_force(self, constraint: int) -> float:
        """The force [N] a grasp's constraint applied in the last step."""
        return float(np.linalg.norm(self.pb.getConstraintState(constraint, physicsClientId=self.cid)[:3]))

    def release(self, constraint: int) -> None:
        """Open a grasp made by :meth:`grip`."""
        self.pb.removeConstraint(constraint, physicsClientId=self.cid)

    def total_mass(self) -> float:
        pb, cid = self.pb, self.cid
        return float(sum(pb.getDynamicsInfo(self.body, i, physicsClientId=cid)[0]
                         for i in [-1] + list(range(pb.getNumJoints(self.body, physicsClientId=cid)))))

    # ------------------------------------------------------------------ state
    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(joint angles [rad], joint velocities [rad/s]), ``robot.joint_names`` order."""
        states = self.pb.getJointStates(self.body, self.joint_indices, physicsClientId=self.cid)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def base(self) -> tuple[np.ndarray, np.ndarray]:
        """(position [m], quaternion xyzw) of the root link (not PyBullet's inertial frame)."""
        pos, quat = self.pb.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        return from_pybullet_base(pos, quat, *self.inertial)

    def q(self) -> np.ndarray:
        """Pinocchio configuration of the simulated robot."""
        pos, quat = self.base()
        return np.concatenate([pos, quat, self.joint_state()[0]])

    def link_position(self, name: str) -> np.ndarray:
        """World position [m] of a moving link's frame (the root link: its frame, not the inertial one)."""
        idx = self.link_index[name]
        if idx == -1:
            return np.array(self.base()[0])
        return np.array(self.pb.getLinkState(self.body, idx, computeForwardKinematics=True,
                                             physicsClientId=self.cid)[4])

    def contact_points(self, max_distance: float = 1e-3) -> list[tuple[str, str, np.ndarray, np.ndarray, float]]:
        """The robot's contact points with the floor and the boxes closer than ``max_distance`` [m]
        (penetration is negative): (robot link, body name, world position on the robot [m], contact
        normal pointing into the robot, normal force [N]) each."""
        return [(self.link_names[c[3]], self.body_names[c[2]], np.asarray(c[5], float), np.asarray(c[7], float),
                 float(c[9]))
                for c in self.pb.getContactPoints(bodyA=self.body, physicsClientId=self.cid)
                if c[2] in self.body_names and c[8] < max_distance]

    def contacts(self, max_distance: float = 1e-3, points=None) -> dict[tuple[str, str], float]:
        """{(robot link, body name): total normal force [N]} over :meth:`contact_points` (or the
        ``points`` it returned)."""
        return contact_totals(self.contact_points(max_distance) if points is None else points)

    def touching(self) -> set[tuple[str, str]]:
        """(robot link, body name) pairs in contact now."""
        return set(self.contacts())
