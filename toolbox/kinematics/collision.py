"""The robot's collision primitives (from its URDF), grouped by limb, as the planner uses them:
spheres (centre in the link frame, radius) and boxes (their 8 corners in the link frame)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CollisionSphere", "CollisionBox", "collision_model", "pad_sphere", "edge_counts", "edge_grid", "box_frame", "CORNER_SIGNS"]

#: the spacing of the points sampled along a box's edges [m] (EDGE_STEP apart at most): with the
#: 5 mm collision clearance, a board of any thickness crossing an edge comes within the clearance
#: of one of them (a point at most EDGE_STEP / 2 from its mid-plane)
EDGE_STEP = 0.01

#: the 8 corners of the box [-1, 1]^3, index 4 ix + 2 iy + iz (i = 0 for the - side)
CORNER_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)


def edge_counts(size, step: float = EDGE_STEP) -> tuple[int, int, int]:
    """Points sampled inside each edge of a box of extents ``size`` [m], per axis the edge runs
    along, so that neighbours are at most ``step`` apart (the corners are the ends)."""
    return tuple(max(int(np.ceil(float(s) / step - 1e-9)) - 1, 0) for s in size)


def edge_grid(counts) -> np.ndarray:
    """(M, 3) points on the 12 edges of the box [-1, 1]^3, corners excluded: ``counts[i]`` evenly
    spaced points on each of the four edges along axis i (x edges first, then y, then z)."""
    out = []
    for axis, n in enumerate(counts):
        if n <= 0:
            continue
        t = np.linspace(-1.0, 1.0, int(n) + 2)[1:-1]
        others = [a for a in range(3) if a != axis]
        for sa in (-1.0, 1.0):
            for sb in (-1.0, 1.0):
                pts = np.zeros((len(t), 3))
                pts[:, axis], pts[:, others[0]], pts[:, others[1]] = t, sa, sb
                out.append(pts)
    return np.vstack(out) if out else np.zeros((0, 3))


def box_frame(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre, axes as columns, half-sizes) of a box from its 8 corners in the order of
    :func:`collision_model` (index 4 ix + 2 iy + iz, i = 0 for the - side)."""
    c = np.asarray(corners, float)
    centre = c.mean(axis=0)
    spans = [c[4] - c[0], c[2] - c[0], c[1] - c[0]]
    lengths = np.array([np.linalg.norm(v) for v in spans])
    axes = np.column_stack([v / n for v, n in zip(spans, lengths)])
    return centre, axes, lengths / 2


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

    def edge_points(self, step: float = EDGE_STEP) -> np.ndarray:
        """The 8 corners, then points along the 12 edges at most ``step`` apart, in the link frame
        [m]: what a thin box (a board thinner than an edge) is kept clear of (BoxCollision)."""
        centre, axes, half = box_frame(self.corners)
        grid = edge_grid(edge_counts(2 * half, step))
        return np.vstack([np.asarray(self.corners, float), centre + (grid * half) @ axes.T])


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
                boxes.append(CollisionBox(link.name, (T[:3, :3] @ (CORNER_SIGNS * h).T).T + T[:3, 3], limb))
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
