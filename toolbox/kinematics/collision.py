"""The robot's collision primitives (from its URDF), grouped by limb, as the planner uses them:
spheres (centre in the link frame, radius) and boxes (their 8 corners in the link frame)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CollisionSphere", "CollisionBox", "collision_model", "pad_sphere"]


@dataclass(frozen=True)
class CollisionSphere:
    link: str
    center: np.ndarray  # in the link frame [m]
    radius: float
    limb: str

    def lowest_point(self, p, R):
        """The sphere's lowest point in the world (centre - r z_world) for its link at position p,
        rotation R: numpy arrays, or CasADi expressions (the NLP's contact point on a pad)."""
        if isinstance(R, np.ndarray):
            return p + R @ np.asarray(self.center, float) - np.array([0.0, 0.0, self.radius])
        import casadi as ca

        return p + R @ ca.DM(self.center) - ca.DM([0.0, 0.0, self.radius])


@dataclass(frozen=True)
class CollisionBox:
    link: str
    corners: np.ndarray  # (8, 3) in the link frame [m]
    limb: str


def collision_model(robot) -> tuple[list[CollisionSphere], list[CollisionBox]]:
    """The URDF's sphere and box collision primitives per link (its mesh geometry is not used),
    then the spheres robot.yaml's ``collision_spheres`` file fits to the meshes."""
    spheres, boxes = [], []
    for link in robot.urdf.robot.links:
        limb = robot.chain_of_link(link.name) or "body"
        for c in link.collisions:
            T = np.eye(4) if c.origin is None else np.asarray(c.origin)
            g = c.geometry
            if g.sphere is not None:
                spheres.append(CollisionSphere(link.name, T[:3, 3].copy(), float(g.sphere.radius), limb))
            elif g.box is not None:
                h = np.asarray(g.box.size) / 2
                signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
                boxes.append(CollisionBox(link.name, (T[:3, :3] @ (signs * h).T).T + T[:3, 3], limb))
    for link, fitted in getattr(robot, "collision_spheres", {}).items():  # robot.yaml's collision_spheres file
        limb = robot.chain_of_link(link) or "body"
        spheres += [CollisionSphere(link, np.asarray(c, float).copy(), float(r), limb) for c, r in fitted]
    return spheres, boxes


def pad_sphere(robot, spheres: list[CollisionSphere], site, tol: float = 1e-3) -> CollisionSphere | None:
    """The collision sphere a point contact site sits on (its "pad"): a sphere of the site frame's
    link, or of a link it is fixed to, whose surface passes through the frame's origin (within
    ``tol`` [m]) with the centre along the frame's z-axis (the site's inward normal). In simulation
    the limb touches a surface with that sphere. None if the site has no such sphere."""
    import pinocchio as pin

    if site.kind != "point":
        return None
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    frame = data.oMf[robot.frame_id(site.frame)]
    links = robot.fixed_ancestors(robot.link_of_frame(site.frame))
    for s in spheres:
        if s.link not in links:
            continue
        link = data.oMf[robot.frame_id(s.link)]
        centre = link.translation + link.rotation @ s.center
        expected = frame.translation + s.radius * frame.rotation[:, 2]
        if np.linalg.norm(centre - expected) <= tol:
            return s
    return None
