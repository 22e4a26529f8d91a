"""DIR/figures/climb.mp4: the executed motion filmed in PyBullet's headless TinyRenderer (or, executed in
MuJoCo, MuJoCo's offscreen renderer: DIR/figures/climb_mujoco.mp4).

A side view (camera on the -y side looking along +y, the robot climbing along +x) framing the
robot's start and the boxes, in real time: one frame every 1 / fps s of simulated time, written
with imageio + imageio-ffmpeg (H.264).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["Camera", "record_execution", "render_frame"]


class Camera:
    """View and projection matrices of a side view [m]: ``target`` the point looked at,
    ``distance`` from it along -y, ``elevation`` of the eye above the target."""

    def __init__(self, target, distance: float = 2.0, elevation: float = 0.12, width: int = 640, height: int = 360,
                 fov_deg: float = 40.0):
        import pybullet as pb

        self.width, self.height = int(width), int(height)
        target = [float(x) for x in target]
        self.target, self.distance, self.elevation = target, float(distance), float(elevation)
        eye = [target[0], target[1] - distance, target[2] + elevation]
        self.view = pb.computeViewMatrix(eye, target, [0, 0, 1])
        self.projection = pb.computeProjectionMatrixFOV(fov_deg, self.width / self.height, 0.05, 20.0)

    @classmethod
    def for_plan(cls, plan: dict, q0, **kw) -> "Camera":
        """Framing the robot's first base position and every box."""
        xs = [float(q0[0])] + [b["center"][0] for b in plan["environment"].get("boxes", [])]
        zs = [0.45] + [0.5 * b["center"][2] + 0.3 for b in plan["environment"].get("boxes", [])]
        span = max(xs) - min(xs)
        return cls([0.5 * (min(xs) + max(xs)), float(q0[1]), max(zs)], distance=max(1.5, 1.3 + 1.5 * span), **kw)


def render_frame(world, camera: Camera) -> np.ndarray:
    """(height, width, 3) uint8 RGB image of the world (TinyRenderer, no GPU)."""
    pb = world.pb
    _, _, rgba, _, _ = pb.getCameraImage(camera.width, camera.height, camera.view, camera.projection,
                                         renderer=pb.ER_TINY_RENDERER, shadow=0, lightDirection=[0.4, -1.0, 2.0],
                                         physicsClientId=world.cid)
    return np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)[:, :, :3]


def record_execution(plan: dict, robot, path, settings=None, fps: int = 25, width: int = 640, height: int = 360,
                     motion=None, still=None, parallel: bool | None = None) -> tuple[dict, Path]:
    """Execute the plan's motion (:func:`toolbox.sim.execute.execute_motion`) filming it to
    ``path`` (mp4) at ``fps`` frames per simulated second; ``still``: also save the middle frame
    as this PNG. Width and height are rounded down to multiples of 8. Returns (execution block, path).

    A PyBullet execution is filmed by a second process (``parallel``; None: when this process may
    have children, i.e. not inside a sweep worker): the execution sends the robot's configuration
    at each frame time, and the renderer places the same robot in its own PyBullet world of the
    plan's environment at that configuration and renders it, on the other core, while the
    execution goes on (the render is as long as the execution on 2 cores; in one process they
    add up). The picture is the same: a rendered frame depends only on the configuration and the
    boxes. MuJoCo renders in the executing process (its renderer reads its own world)."""
    from toolbox.io.motion_block import read_motion
    from toolbox.sim.execute import ExecuteSettings, execute_motion

    settings = settings or ExecuteSettings()
    motion = motion if motion is not None else read_motion(plan, robot)
    width, height = width - width % 8, height - height % 8  # H.264 macro blocks: no resizing by imageio
    camera = Camera.for_plan(plan, motion.q[0], width=width, height=height)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    still_at = 0.5 * motion.duration
    if parallel is None:
        from toolbox.sim.forked import may_fork

        parallel = may_fork()
    if parallel and settings.simulator == "pybullet":
        with _RenderProcess(robot, plan["environment"], camera, path, fps, still, still_at) as film:
            execution = execute_motion(plan, robot, settings, on_frame=lambda world, t: film.send(t, world.q()),
                                       frame_rate=fps, motion=motion)
        frames = film.frames
    else:
        with _Film(camera, path, fps, still, still_at) as film:
            execution = execute_motion(plan, robot, settings, on_frame=film.add, frame_rate=fps, motion=motion)
        frames = film.frames
    execution["video"] = {"path": path.name, "fps": fps, "frames": frames, "size": [width, height]}
    return execution, path


#: the robot's colour in the films (the URDF's grey primitives, coloured for contrast with the floor)
ROBOT_RGBA = (0.35, 0.5, 0.8, 1.0)


class _Film:
    """An mp4 writer fed with worlds (PyBullet's or MuJoCo's) at frame times."""

    def __init__(self, camera: Camera, path: Path, fps: int, still=None, still_at: float = 0.0):
        self.camera, self.path, self.fps, self.still, self.still_at = camera, Path(path), fps, still, still_at
        self.frames = 0
        self.writer = None

    def __enter__(self) -> "_Film":
        import imageio.v2 as imageio

        self.writer = imageio.get_writer(str(self.path), fps=self.fps, codec="libx264", quality=7, macro_block_size=8,
                                         ffmpeg_log_level="error")
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    def add(self, world, t: float) -> None:
        if hasattr(world, "render"):  # MuJoCo's renderer
            img = world.render(self.camera)
        else:
            if not self.frames:
                for link in world.link_names:
                    world.pb.changeVisualShape(world.body, link, rgbaColor=list(ROBOT_RGBA), physicsClientId=world.cid)
            img = render_frame(world, self.camera)
        self.writer.append_data(img)
        self.frames += 1
        if self.still is not None and abs(t - self.still_at) < 0.5 / self.fps:
            import imageio.v2 as imageio

            imageio.imwrite(str(self.still), img)


class _RenderProcess:
    """A child process (:class:`toolbox.sim.forked.Forked`: it has the robot already) rendering
    frames sent to it: each ``send(t, q)`` places the robot at Pinocchio configuration ``q`` in the
    child's PyBullet world of ``environment`` and appends its picture to the mp4. On leaving, the
    parent waits for the last frame; an error in the child is raised in the parent as a ToolboxError."""

    def __init__(self, robot, environment: dict, camera: Camera, path: Path, fps: int, still=None,
                 still_at: float = 0.0):
        self.frames = 0
        self._args = (robot, environment, camera, Path(path), fps, still, still_at)

    def __enter__(self) -> "_RenderProcess":
        import multiprocessing

        from toolbox.sim.forked import Forked

        frames_in, self._conn = multiprocessing.Pipe(duplex=False)
        self._child = Forked("filming the execution", _render_frames, frames_in, *self._args)
        frames_in.close()  # the child's end: a renderer that dies is then a BrokenPipeError here, not a hang
        return self

    def send(self, t: float, q) -> None:
        self._conn.send((float(t), np.asarray(q, float)))
        self.frames += 1

    def __exit__(self, exc_type, *exc) -> None:
        from toolbox.errors import ToolboxError

        try:
            self._conn.send(None)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the child ended: result() says how
        self._conn.close()
        try:
            written = self._child.result()
        except ToolboxError:
            if exc_type is None:
                raise
            return  # the execution's own error goes on
        if exc_type is None and written != self.frames:
            raise ToolboxError(f"filming the execution: {written} of {self.frames} frames written")


def _render_frames(conn, robot, environment, camera, path, fps, still, still_at) -> int:
    """The renderer process of :class:`_RenderProcess`: the number of frames written. After an
    error it goes on reading (and dropping) frames until the end, so that the executing parent
    never blocks on a full pipe, and raises the error then."""
    from contextlib import ExitStack

    from toolbox.sim.world import World

    error = None
    with ExitStack() as stack:
        try:
            world = stack.enter_context(World(robot, environment, 1e-3))
            film = stack.enter_context(_Film(camera, path, fps, still, still_at))
        except Exception as e:  # noqa: BLE001 - raised after the last frame
            error = e
        while (msg := conn.recv()) is not None:
            if error is None:
                try:
                    world.set_state(msg[1])
                    film.add(world, msg[0])
                except Exception as e:  # noqa: BLE001
                    error = e
    conn.close()
    if error is not None:
        raise error
    return film.frames
