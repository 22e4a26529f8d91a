"""The same world in MuJoCo (``mujoco`` from PyPI), with :class:`toolbox.sim.world.World`'s interface,
so the motion execution runs unchanged in a second simulator (``ExecuteSettings.simulator``).

The robot is MuJoCo's compilation of the simulation URDF (the same file PyBullet loads: collision
spheres and boxes, masses, inertias, joint limits), with a free joint added on the root link (MuJoCo's
URDF import fixes the root link to the world). The floor is a plane, the boxes are boxes, at the
plan's positions; friction as in PyBullet: the floor's / box's coefficient (the robot's geoms carry
none, and MuJoCo takes the larger of the two), sliding friction only (``condim`` 3: no torsional or
rolling friction, as PyBullet's defaults) in MuJoCo's elliptic cone (the exact Coulomb cone that the
statics check judges; MuJoCo's default pyramid approximates it) with friction ``IMPRATIO`` = 10 times
stiffer than the normal direction (MuJoCo's soft friction otherwise lets a loaded sole creep below
its friction limit; the Menagerie's legged robots set impratio for the same reason). Measured on
the default climb (docs/verification.md): with the default pyramid and impratio 1 a stance foot
crept 40 mm during the first arm swing with halved gains, and 2 ms of latency and 0.2 deg of
sensor noise fell; with the elliptic cone alone both executed. No self-collision (PyBullet loads
the URDF without it). Joint torques are applied as generalised forces on the joints' degrees of
freedom, the push on the root link's origin (as in PyBullet). Contacts are MuJoCo's soft ones (its
default solref / solimp), which makes the verdict an independent check of Bullet's.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from toolbox.errors import ToolboxError

IMPRATIO = 10.0  # MuJoCo's frictional-to-normal impedance ratio (module docstring)

__all__ = ["MujocoWorld", "mujoco_available"]


def _gl() -> None:
    """MuJoCo's offscreen renderer headless: EGL (OSMesa does not work on these machines), unless
    the user chose another backend (MUJOCO_GL); must happen before mujoco is first imported."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")


def mujoco_available() -> bool:
    _gl()
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


def _model(robot, environment: dict, time_step: float):
    _gl()
    import mujoco

    from toolbox.sim.world import simulation_urdf

    root = ET.parse(simulation_urdf(robot)).getroot()
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", discardvisual="true", fusestatic="false", balanceinertia="true")
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    base = spec.worldbody.first_body()
    base.add_freejoint()
    spec.option.timestep = float(time_step)
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC  # the Coulomb cone itself (module docstring)
    spec.option.impratio = IMPRATIO
    for g in spec.geoms:  # the robot's: no friction of their own, no self-collision (as PyBullet's URDF load)
        g.friction = [0.0, 0.0, 0.0]
        g.condim, g.contype, g.conaffinity = 3, 1, 0
        g.rgba = [0.35, 0.5, 0.8, 1.0]  # as PyBullet's film colours it
    fr = float(environment.get("friction", 0.5))
    floor = spec.worldbody.add_geom()
    floor.name, floor.type = "floor", mujoco.mjtGeom.mjGEOM_PLANE
    floor.size, floor.pos = [20.0, 20.0, 0.1], [0.0, 0.0, float(environment.get("floor_z", 0.0))]
    floor.friction, floor.condim, floor.contype, floor.conaffinity = [fr, 0.0, 0.0], 3, 0, 1
    floor.rgba = [0.85, 0.85, 0.82, 1.0]
    light = spec.worldbody.add_light()
    light.pos, light.dir, light.diffuse = [0.0, -2.0, 4.0], [0.1, 0.4, -1.0], [0.8, 0.8, 0.8]
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    for b in environment.get("boxes", []):
        g = spec.worldbody.add_geom()
        g.name, g.type = b["name"], mujoco.mjtGeom.mjGEOM_BOX
        g.size, g.pos = [s / 2 for s in b["size"]], list(b["center"])
        g.friction, g.condim, g.contype, g.conaffinity = [float(b.get("friction", fr)), 0.0, 0.0], 3, 0, 1
        g.rgba = [0.75, 0.55, 0.35, 1.0]
    return spec.compile(), base.name


class MujocoWorld:
    """A MuJoCo model and data holding the plan's environment and the robot (see the module
    docstring); the methods of :class:`toolbox.sim.world.World` that the execution uses."""

    def __init__(self, robot, environment: dict, time_step: float, solver_iterations: int = 100):
        _gl()
        import mujoco

        self.mj, self.robot, self.environment = mujoco, robot, environment
        self.time_step = float(time_step)
        self.model, self.base_name = _model(robot, environment, time_step)
        self.model.opt.iterations = max(int(solver_iterations), 1)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.joint_names = list(robot.joint_names)
        try:
            ids = [m.joint(n).id for n in self.joint_names]
        except KeyError as exc:
            raise ToolboxError(f"MuJoCo's model of {robot.urdf_path} has no joint {exc}") from None
        self.qadr = np.array([m.jnt_qposadr[i] for i in ids])
        self.vadr = np.array([m.jnt_dofadr[i] for i in ids])
        self.base_id = m.body(self.base_name).id
        self.geom_body = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b)) for b in m.geom_bodyid]
        self.env_geoms = {m.geom("floor").id: "floor"}
        self.env_geoms.update({m.geom(b["name"]).id: b["name"] for b in environment.get("boxes", [])})
        self._force = np.zeros(6)

    def __enter__(self) -> "MujocoWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ setup
    def set_state(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Pinocchio configuration ``q`` (base xyz, quaternion xyzw, joints), joint velocities ``v[6:]``."""
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qpos[0:3] = q[0:3]
        x, y, z, w = q[3:7]
        d.qpos[3:7] = [w, x, y, z]
        d.qpos[self.qadr] = q[7:]
        if v is not None:
            d.qvel[self.vadr] = v[6:]
        self.mj.mj_forward(self.model, d)

    def torque_control(self) -> None:
        """Nothing to switch: MuJoCo applies the joint torques given, no motors of its own."""

    def apply_torques(self, tau: np.ndarray) -> None:
        self.data.qfrc_applied[:] = 0.0
        self.data.qfrc_applied[self.vadr] = tau

    def push_base(self, force) -> None:
        """An external force [N] (world frame) on the root link's origin (as PyBullet's), for the next
        step: MuJoCo applies a body's force at its centre of mass, so with the moment of the offset."""
        force = np.asarray(force, float)
        offset = self.data.xpos[self.base_id] - self.data.xipos[self.base_id]  # origin - centre of mass
        self._force[:3] = force
        self._force[3:] = np.cross(offset, force)

    def step(self) -> None:
        self.data.xfrc_applied[self.base_id] = self._force
        self.mj.mj_step(self.model, self.data)
        self._force[:] = 0.0

    def grip(self, link: str, box: str, max_force: float) -> int:
        """Not modelled in MuJoCo yet: a plan whose hands grasp (``environment.grasp``) executes in
        PyBullet only; this says so instead of letting the hand slide off."""
        raise ToolboxError(f"the MuJoCo execution has no grasp model: the plan closes '{link}' around box '{box}' "
                           f"(environment.grasp); execute it with the pybullet simulator")

    def scale_masses(self, scale: float) -> None:
        if scale != 1.0:
            self.model.body_mass[1:] *= scale
            self.model.body_inertia[1:] *= scale

    def total_mass(self) -> float:
        return float(self.model.body_mass[1:].sum())

    # ------------------------------------------------------------------ state
    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[self.qadr].copy(), self.data.qvel[self.vadr].copy()

    def base(self) -> tuple[np.ndarray, np.ndarray]:
        """(position [m], quaternion xyzw) of the root link's frame."""
        w, x, y, z = self.data.qpos[3:7]
        return self.data.qpos[0:3].copy(), np.array([x, y, z, w])

    def q(self) -> np.ndarray:
        pos, quat = self.base()
        return np.concatenate([pos, quat, self.joint_state()[0]])

    def contact_points(self, max_distance: float = 1e-3) -> list[tuple[str, str, np.ndarray, np.ndarray, float]]:
        """The robot's contacts with the floor and the boxes closer than ``max_distance`` [m]: (robot
        link, body name, world position [m], contact normal pointing into the robot, normal force
        [N]) each, as :meth:`toolbox.sim.world.World.contact_points`."""
        out = []
        f = np.zeros(6)
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            if c.dist >= max_distance:
                continue
            for env_geom, robot_geom, sign in ((c.geom1, c.geom2, 1.0), (c.geom2, c.geom1, -1.0)):
                if env_geom in self.env_geoms and robot_geom not in self.env_geoms:
                    self.mj.mj_contactForce(self.model, self.data, i, f)
                    # the frame's first axis points from geom1 to geom2
                    out.append((self.geom_body[robot_geom], self.env_geoms[env_geom], np.array(c.pos),
                                sign * np.array(c.frame[:3]), float(abs(f[0]))))
        return out

    def contacts(self, max_distance: float = 1e-3, points=None) -> dict[tuple[str, str], float]:
        """{(robot link, body name): total normal force [N]} over :meth:`contact_points` (or the
        ``points`` it returned)."""
        from toolbox.sim.world import contact_totals

        return contact_totals(self.contact_points(max_distance) if points is None else points)

    def touching(self) -> set[tuple[str, str]]:
        return set(self.contacts())

    # ------------------------------------------------------------------ pictures
    def render(self, camera) -> np.ndarray:
        """(height, width, 3) uint8 RGB image from MuJoCo's offscreen renderer (EGL): the side view
        of ``camera`` (a :class:`toolbox.sim.video.Camera`: its target, distance and elevation)."""
        mj = self.mj
        if getattr(self, "_renderer", None) is None:
            self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, camera.width)
            self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, camera.height)
            try:
                self._renderer = mj.Renderer(self.model, camera.height, camera.width)
            except Exception as exc:  # no EGL (or the MUJOCO_GL backend chosen does not work here)
                import os

                raise ToolboxError(f"MuJoCo cannot render with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} "
                                   f"({type(exc).__name__}: {exc}); set MUJOCO_GL=egl, or skip the video "
                                   "(--no-figures / without --video)") from None
            self._camera = mj.MjvCamera()
            self._camera.type = mj.mjtCamera.mjCAMERA_FREE
        cam = self._camera
        cam.lookat[:] = camera.target
        cam.distance = float(np.hypot(camera.distance, camera.elevation))
        cam.azimuth = 90.0  # looking along +y from the -y side
        cam.elevation = -float(np.degrees(np.arctan2(camera.elevation, camera.distance)))
        self._renderer.update_scene(self.data, cam)
        return self._renderer.render().copy()

    def close(self) -> None:
        renderer = getattr(self, "_renderer", None)
        if renderer is not None:
            renderer.close()
            self._renderer = None
