"""Check a plan in PyBullet (DIRECT mode, headless, deterministic).

For each posture: load the project's URDF (same total mass as Pinocchio), the floor and the
boxes with the plan's friction; set the base pose and the joints; hold the joints with position
control whose forces are capped at the torque limits, gravity on, for ``duration_s``; then
measure the base drift, the slip of every planned contact point, which links touch what
(``getContactPoints``) against the plan, and the joint torques against their limits.
Then replay the postures in order quasi-statically (joint targets interpolated slowly from one
posture to the next, the base free) and report whether the robot stays up and where it ends.

Bullet combines the friction of two touching bodies by multiplying them: the robot's links get
friction 1 and each surface the plan's coefficient, so contacts see the planned one.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..kinematics.floating_base import to_pybullet_base
from ..plan_io import posture_q

__all__ = ["CheckSettings", "check_plan"]


@dataclass
class CheckSettings:
    duration_s: float = 3.0
    time_step: float = 1.0 / 240.0
    max_slip_m: float = 0.01
    max_base_drift_m: float = 0.02
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    replay: bool = True
    replay_seconds_per_transition: float = 2.0
    fallen_height_ratio: float = 0.5   # replay: fallen if the base drops below this fraction of its planned height
    solver_iterations: int = 100


class _World:
    def __init__(self, robot, plan: dict, settings: CheckSettings):
        import pybullet

        self.pb = pybullet
        self.robot, self.settings = robot, settings
        self.cid = pybullet.connect(pybullet.DIRECT)
        self.plan = plan
        self.names = {}

    def close(self):
        self.pb.disconnect(self.cid)

    def reset(self):
        pb, cid, env = self.pb, self.cid, self.plan["environment"]
        pb.resetSimulation(physicsClientId=cid)
        pb.setGravity(0, 0, -9.81, physicsClientId=cid)
        pb.setTimeStep(self.settings.time_step, physicsClientId=cid)
        pb.setPhysicsEngineParameter(numSolverIterations=self.settings.solver_iterations, deterministicOverlappingPairs=1,
                                     physicsClientId=cid)
        fr = float(env.get("friction", 0.5))
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.floor = pb.createMultiBody(0, plane, basePosition=[0, 0, float(env.get("floor_z", 0.0))], physicsClientId=cid)
        pb.changeDynamics(self.floor, -1, lateralFriction=fr, physicsClientId=cid)
        self.names = {self.floor: "floor"}
        for b in env.get("boxes", []):
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[s / 2 for s in b["size"]], physicsClientId=cid)
            body = pb.createMultiBody(0, shape, basePosition=b["center"], physicsClientId=cid)
            pb.changeDynamics(body, -1, lateralFriction=float(b.get("friction", fr)), physicsClientId=cid)
            self.names[body] = b["name"]
        self.body = pb.loadURDF(str(self.robot.urdf_path), physicsClientId=cid)
        n = pb.getNumJoints(self.body, physicsClientId=cid)
        self.link_names = {-1: pb.getBodyInfo(self.body, physicsClientId=cid)[0].decode()}
        self.joints = {}
        for i in range(n):
            info = pb.getJointInfo(self.body, i, physicsClientId=cid)
            self.link_names[i] = info[12].decode()
            if info[2] != pb.JOINT_FIXED:
                self.joints[info[1].decode()] = i
            pb.changeDynamics(self.body, i, lateralFriction=1.0, physicsClientId=cid)
        pb.changeDynamics(self.body, -1, lateralFriction=1.0, physicsClientId=cid)
        self.link_index = {v: k for k, v in self.link_names.items()}
        self.inertial = pb.getDynamicsInfo(self.body, -1, physicsClientId=cid)[3:5]

    def set_posture(self, q):
        pb, cid = self.pb, self.cid
        pos, quat = to_pybullet_base(q, *self.inertial)
        pb.resetBasePositionAndOrientation(self.body, pos, quat, physicsClientId=cid)
        pb.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        model = self.robot.model
        for name, idx in self.joints.items():
            pb.resetJointState(self.body, idx, float(q[model.joints[model.getJointId(name)].idx_q]), 0.0, physicsClientId=cid)

    def hold(self, q, limits):
        pb, cid, s = self.pb, self.cid, self.settings
        model = self.robot.model
        names = list(self.joints)
        pb.setJointMotorControlArray(
            self.body, [self.joints[n] for n in names], pb.POSITION_CONTROL,
            targetPositions=[float(q[model.joints[model.getJointId(n)].idx_q]) for n in names],
            forces=[float(limits[n]) for n in names], positionGains=[s.position_gain] * len(names),
            velocityGains=[s.velocity_gain] * len(names), physicsClientId=cid)

    def step(self):
        self.pb.stepSimulation(physicsClientId=self.cid)

    def base(self):
        pos, quat = self.pb.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        from ..kinematics.floating_base import from_pybullet_base

        return from_pybullet_base(pos, quat, *self.inertial)

    def link_position(self, name):
        idx = self.link_index[name]
        if idx == -1:
            return np.array(self.base()[0])
        return np.array(self.pb.getLinkState(self.body, idx, computeForwardKinematics=True, physicsClientId=self.cid)[4])

    def touching(self) -> set:
        out = set()
        for c in self.pb.getContactPoints(bodyA=self.body, physicsClientId=self.cid):
            if c[2] in self.names and c[8] < 1e-3:
                out.add((self.link_names[c[3]], self.names[c[2]]))
        return out

    def torque_ratio(self, limits):
        states = self.pb.getJointStates(self.body, list(self.joints.values()), physicsClientId=self.cid)
        return max(abs(st[3]) / limits[n] for n, st in zip(self.joints, states))


def _collision_link(robot, frame: str) -> str:
    """The link whose collision geometry touches for a contact frame (up through fixed joints)."""
    from ..collision import collision_model

    spheres, boxes = collision_model(robot)
    with_geometry = {s.link for s in spheres} | {b.link for b in boxes}
    node = robot._frame_link(frame)
    while node not in with_geometry and node in robot._parent_of and robot._parent_of[node][2] == "fixed":
        node = robot._parent_of[node][0]
    return node


def _surface_body(surface: str) -> str:
    return surface.split(".")[0]


def check_plan(plan: dict, robot, settings: CheckSettings | None = None, progress=None) -> dict:
    """The check.json content: per posture passed, base_drift_m, max_contact_slip_m,
    missing_contacts, unexpected_contacts, max_torque_ratio; then the replay result."""
    settings = settings or CheckSettings()
    world = _World(robot, plan, settings)
    limits = dict(robot.torque_limits)
    steps = int(round(settings.duration_s / settings.time_step))
    results = []
    try:
        for post in plan["postures"]:
            q = posture_q(robot.model, post)
            world.reset()
            world.set_posture(q)
            world.hold(q, limits)
            p0 = world.base()[0]
            points = [(p["frame"], np.array(p["position"])) for c in post["contacts"] for p in c["points"]]
            start = {f: world.link_position(f) for f, _ in points}
            ratio = 0.0
            for k in range(steps):
                world.step()
                if k >= steps - int(0.5 / settings.time_step):
                    ratio = max(ratio, world.torque_ratio(limits))
            drift = float(np.linalg.norm(world.base()[0] - p0))
            slip = max((float(np.linalg.norm(world.link_position(f) - start[f])) for f, _ in points), default=0.0)
            planned = {(_collision_link(robot, c["frame"]), _surface_body(c["surface"])) for c in post["contacts"]}
            touching = world.touching()
            r = {"name": post["name"], "kind": post["kind"], "stage": post["stage"],
                 "base_drift_m": drift, "max_contact_slip_m": slip,
                 "missing_contacts": sorted(f"{a}@{b}" for a, b in planned - touching),
                 "unexpected_contacts": sorted(f"{a}@{b}" for a, b in touching - planned),
                 "max_torque_ratio": float(ratio)}
            r["passed"] = bool(drift < settings.max_base_drift_m and slip < settings.max_slip_m)
            results.append(r)
            if progress:
                progress(r)
        replay = _replay(world, robot, plan, settings, limits) if settings.replay and plan["postures"] else None
    finally:
        world.close()
    return {"settings": asdict(settings), "passed": all(r["passed"] for r in results),
            "postures": results, "replay": replay}


def _replay(world, robot, plan, settings, limits) -> dict:
    qs = [posture_q(robot.model, p) for p in plan["postures"]]
    world.reset()
    world.set_posture(qs[0])
    world.hold(qs[0], limits)
    for _ in range(int(1.0 / settings.time_step)):
        world.step()
    steps = int(round(settings.replay_seconds_per_transition / settings.time_step))
    reached = 0
    fallen_at = None
    for i in range(1, len(qs)):
        a, b = qs[i - 1], qs[i]
        for k in range(steps):
            s = (k + 1) / steps
            q = a.copy()
            q[7:] = (1 - s) * a[7:] + s * b[7:]
            world.hold(q, limits)
            world.step()
        for _ in range(int(0.5 / settings.time_step)):
            world.step()
        pos, quat = world.base()
        up = 2 * (quat[0] * quat[2] + quat[3] * quat[1]), 1 - 2 * (quat[0] ** 2 + quat[1] ** 2)
        if pos[2] < settings.fallen_height_ratio * qs[i][2] or up[1] < 0.0:
            fallen_at = plan["postures"][i]["name"]
            break
        reached = i
    pos, _ = world.base()
    return {"stayed_up": fallen_at is None, "fell_during": fallen_at,
            "last_posture_reached": plan["postures"][reached]["name"],
            "final_base_position": [float(x) for x in pos],
            "final_base_error_m": float(np.linalg.norm(pos - qs[reached][:3]))}
