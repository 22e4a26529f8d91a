"""Human -> robot contact references.

Scaling (documented in docs/demonstrations.md): sagittal coordinates (x forward, z up) scale by
``s = robot leg length / demonstrator leg length`` (hip joint to sole at the robot's neutral
posture; hip to floor for the demonstrator), the lateral coordinate y by the ratio of hip
half-widths (so that feet and hands keep the robot's own stance width). Each reference is taken
relative to the surface it touches (table top or floor), scaled, and placed on the robot's
surface of the same name, measured from that box's top front edge centre (the first box's for
the floor) in both worlds, so a scenario may place several boxes (the steps of a ladder) with
names matching the demonstration's obstacles.

Markers map to contact sites through robot.yaml's ``demonstration_markers``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toolbox.scene.contacts import ContactSpec, StageSpec
from toolbox.errors import DemonstrationError, RobotConfigError
from toolbox.demo.model import ContactStage, Demonstration

__all__ = ["RetargetScale", "robot_scale", "retarget", "scaled_table", "scaled_boxes"]


@dataclass(frozen=True)
class RetargetScale:
    sagittal: float
    lateral: float

    def apply(self, d) -> np.ndarray:
        d = np.asarray(d, float)
        return np.array([d[0] * self.sagittal, d[1] * self.lateral, d[2] * self.sagittal])


def robot_scale(demo: Demonstration, robot) -> RetargetScale:
    import pinocchio as pin

    data = robot.model.createData()
    q = pin.neutral(robot.model)
    pin.framesForwardKinematics(robot.model, data, q)
    site = robot.contact_sites[next(s for s in robot.contact_sites if robot.contact_sites[s].kind == "surface"
                                    and robot.group_of_site(s) == "leg")]
    hip = data.oMf[robot.frame_id(site.support_mass)].translation
    sole = data.oMf[robot.frame_id(site.frame)].translation
    robot_leg = float(hip[2] - sole[2])
    robot_half = abs(float(hip[1]))
    human_leg = demo.leg_length or 0.53 * demo.subject_height
    m = demo.markers.positions
    human_half = 0.5 * float(np.nanmedian(np.abs(m["l_hip"][:, 1] - m["r_hip"][:, 1]))) if {"l_hip", "r_hip"} <= set(m) else 0.09
    return RetargetScale(robot_leg / human_leg, robot_half / human_half)


def scaled_table(demo: Demonstration, scale: RetargetScale, front_x: float, name: str = "table", friction: float = 0.5):
    """The demonstration's (first) obstacle box scaled to the robot, its front face at
    x = ``front_x`` [m], on a floor at z = 0."""
    return _scaled(demo, scale, front_x, friction, only_first=True, first_name=name)[0]


def scaled_boxes(demo: Demonstration, scale: RetargetScale, front_x: float, friction: float = 0.5,
                 floor_z: float = 0.0, min_depth: dict[str, float] | None = None) -> list:
    """Every box of the demonstration scaled to the robot (names kept): the first box's front
    face at x = ``front_x`` [m] and centred on y = 0, the others placed relative to it by the
    same scaling, all standing on a floor at ``floor_z`` [m] as they stand on the demonstration's.

    ``min_depth`` {box name: depth [m]} deepens those boxes (treads a robot's sole must fit on:
    a human's ladder steps scale to treads shorter than COMAN's 0.2 m sole) to at least that
    depth, keeping their front faces where the layout puts them; the layout is stretched along
    x so that they do not overlap: the fronts of the deepened boxes move forward by the
    deepening of the boxes before them, any other box by the same stretch interpolated
    linearly between those fronts (beyond the last one: that front's shift)."""
    boxes = _scaled(demo, scale, front_x, friction, floor_z=floor_z)
    if not min_depth:
        return boxes
    from toolbox.scene.environment import Box

    names = [b.name for b in boxes]
    for name, depth in min_depth.items():
        if name not in names:
            raise DemonstrationError(demo.markers.source, f"min_depth.{name}",
                                     f"no box named '{name}'; boxes: {', '.join(names)}")
        if not float(depth) > 0:
            raise DemonstrationError(demo.markers.source, f"min_depth.{name}", f"expected a depth [m] > 0, got {depth!r}")
    treads = sorted((b for b in boxes if b.name in min_depth), key=lambda b: b.lower[0])
    knots_s, knots_r, grow = [], [], 0.0
    for b in treads:
        knots_s.append(float(b.lower[0]))
        knots_r.append(float(b.lower[0]) + grow)
        grow += max(0.0, float(min_depth[b.name]) - float(b.size[0]))

    def stretch(x: float) -> float:
        if x <= knots_s[0]:
            return x
        if x >= knots_s[-1]:
            return x + knots_r[-1] - knots_s[-1]
        return float(np.interp(x, knots_s, knots_r))

    out = []
    for b in boxes:
        if b.name in min_depth:
            depth = max(float(b.size[0]), float(min_depth[b.name]))
            front = knots_r[knots_s.index(float(b.lower[0]))]
            out.append(Box(b.name, [front + depth / 2, b.center[1], b.center[2]], [depth, b.size[1], b.size[2]],
                           b.friction))
        else:
            out.append(Box(b.name, [stretch(float(b.center[0])), b.center[1], b.center[2]], b.size, b.friction))
    return out


def _scaled(demo, scale, front_x, friction, floor_z=0.0, only_first=False, first_name=None):
    from toolbox.scene.environment import Box

    boxes = demo.obstacle.boxes
    if not boxes:
        raise DemonstrationError(demo.markers.source, "obstacles",
                                 "the demonstration has no obstacle box to scale: give 'obstacles' (or 'obstacle') "
                                 "in its side file")
    anchor = boxes[0].front_top.copy()
    anchor[2] = demo.obstacle.floor_z
    out = []
    for i, b in enumerate(boxes[:1] if only_first else boxes):
        size = scale.apply(b.size)
        d = scale.apply(b.offset - anchor)
        out.append(Box(first_name if (i == 0 and first_name) else b.name,
                       np.array([front_x + d[0], d[1], floor_z + d[2]]), size, friction))
    return out


def retarget(demo: Demonstration, stages: list[ContactStage], robot, environment,
             scale: RetargetScale | None = None, marker_sites: dict | None = None) -> list[StageSpec]:
    """Robot stages with world references [m] for every contact of every demonstration stage."""
    scale = scale or robot_scale(demo, robot)
    config = marker_sites if marker_sites is not None else getattr(robot, "demonstration_markers", {})
    if not config:
        raise RobotConfigError(robot.config_path, "demonstration_markers",
                               "missing: map each demonstration marker to a contact site")
    surfaces = demo.obstacle.surfaces()
    out = []
    for st in stages:
        contacts = []
        for part in st.contacts:
            if part not in config:
                raise RobotConfigError(robot.config_path, "demonstration_markers",
                                       f"no contact site for marker '{part}' (stage {st.index}); "
                                       f"mapped: {', '.join(sorted(config))}")
            site = config[part]
            surface = st.surfaces.get(part) or _nearest_surface(st.references[part], surfaces)
            if surface not in surfaces:
                raise DemonstrationError(demo.markers.source, f"stage {st.index} contact '{part}'",
                                         f"surface '{surface}' is not one of {', '.join(surfaces)}")
            rel = st.references[part] - _demo_anchor(demo, surface, surfaces)
            robot_surface = environment.surface(surface)
            origin = _robot_obstacle_origin(environment, surface)
            ref = origin + scale.apply(rel)
            ref[2] = robot_surface.point[2] + scale.sagittal * rel[2]
            if not np.all(np.isfinite(ref)):
                raise DemonstrationError(demo.markers.source, f"stage {st.index} contact '{part}'", "reference is not finite")
            contacts.append(ContactSpec(site, surface, ref))
        meta = {"t_start": st.t_start, "t_end": st.t_end}
        hint = _base_hint(demo, st, scale, environment)
        if hint is not None:
            meta["base_hint"] = hint
        out.append(StageSpec(st.index, tuple(contacts), tuple(config[p] for p in st.made if p in config),
                             name=f"stage{st.index}", meta=meta))
    return _fit_chain_lengths(robot, out)


def _site_distance(robot, a: str, b: str) -> float:
    """Distance [m] between two contact frames of one chain at the neutral posture."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
    pa = data.oMf[robot.frame_id(robot.contact_site(a).frame)].translation
    pb = data.oMf[robot.frame_id(robot.contact_site(b).frame)].translation
    return float(np.linalg.norm(pa - pb))


def _fit_chain_lengths(robot, stages: list[StageSpec]) -> list[StageSpec]:
    """Robot proportions: where two contacts of one chain (elbow and hand) touch a surface in the
    same stage, the lower-precedence one (the hand) is moved along the demonstrated direction to
    the robot's own distance from the other, in that stage and in every stage where it holds the
    same place (within 2 cm). Human and robot forearms differ in proportion; without this the
    held hand makes the later elbow contact unreachable."""
    moves: dict[tuple[str, tuple], np.ndarray] = {}
    for st in stages:
        by_chain: dict[str, list] = {}
        for c in st.contacts:
            if c.reference is not None:
                by_chain.setdefault(robot.contact_site(c.site).chain, []).append(c)
        for members in by_chain.values():
            if len(members) != 2 or members[0].surface != members[1].surface:
                continue
            hi, lo = sorted(members, key=lambda c: -robot.contact_site(c.site).precedence)
            d = lo.reference - hi.reference
            d[2] = 0.0
            if np.linalg.norm(d) < 1e-6:
                continue
            new = hi.reference + _site_distance(robot, hi.site, lo.site) * d / np.linalg.norm(d)
            new[2] = lo.reference[2]
            moves[(lo.site, tuple(np.round(lo.reference, 2)))] = new
    if not moves:
        return stages
    out = []
    for st in stages:
        contacts = []
        for c in st.contacts:
            new = None
            for (site, ref), target in moves.items():
                if site == c.site and c.reference is not None and np.linalg.norm(c.reference - np.array(ref)) < 0.02:
                    new = target
            contacts.append(ContactSpec(c.site, c.surface, new) if new is not None else c)
        out.append(StageSpec(st.index, tuple(contacts), st.made, st.name, st.phase, st.meta))
    return out


def _base_hint(demo: Demonstration, st: ContactStage, scale: RetargetScale, environment):
    """The demonstrator's pelvis position and trunk pitch at the start of a stage, scaled into the
    robot's world: an initial guess for the robot's floating base (None without hip and shoulder
    markers). Pitch [rad] about y, positive leaning forward."""
    m = demo.markers.positions
    if not {"l_hip", "r_hip", "l_shoulder", "r_shoulder"} <= set(m) or not environment.boxes:
        return None
    t = demo.markers.times
    mask = (t >= st.t_start) & (t <= min(st.t_start + 0.5, st.t_end))
    origin = np.nanmedian(demo.obstacle_origin(), axis=0)
    hip = 0.5 * (np.nanmedian(m["l_hip"][mask], 0) + np.nanmedian(m["r_hip"][mask], 0)) - origin
    shoulder = 0.5 * (np.nanmedian(m["l_shoulder"][mask], 0) + np.nanmedian(m["r_shoulder"][mask], 0)) - origin
    trunk = shoulder - hip
    pitch = float(np.arctan2(trunk[0], trunk[2]))
    box = environment.boxes[0]
    top = np.array([box.lower[0], box.center[1], box.upper[2]])
    demo_boxes = demo.obstacle.boxes
    anchor = demo_boxes[0].front_top if demo_boxes else np.zeros(3)  # the table's: the obstacle frame origin
    position = top + scale.apply(hip - anchor)
    if not np.all(np.isfinite(position)):
        return None
    return {"position": position.tolist(), "pitch": pitch}


def _demo_anchor(demo: Demonstration, surface: str, surfaces) -> np.ndarray:
    """Where a reference on ``surface`` is measured from, demonstration's obstacle frame: the
    top front edge centre (x, y) of that box (of the first box for the floor; the frame's
    origin without boxes) at the surface's height. Its counterpart in the robot's world is
    :func:`_robot_obstacle_origin`."""
    boxes = {b.name: b for b in demo.obstacle.boxes}
    box = boxes.get(surface) or (demo.obstacle.boxes[0] if demo.obstacle.boxes else None)
    xy = box.front_top[:2] if box is not None else np.zeros(2)
    return np.array([xy[0], xy[1], surfaces[surface][0]])


def _nearest_surface(ref, surfaces) -> str:
    return min(surfaces, key=lambda n: abs(ref[2] - surfaces[n][0]))


def _robot_obstacle_origin(environment, surface: str) -> np.ndarray:
    """Top front edge centre of the box ``surface`` in the robot's world (the floor uses the
    first box's x, y; the world origin without boxes)."""
    if surface == "floor" and not environment.boxes:
        return np.array([0.0, 0.0, environment.floor_z])
    box = environment.box(surface if surface != "floor" else environment.boxes[0].name)
    return np.array([box.lower[0], box.center[1], box.upper[2]])
