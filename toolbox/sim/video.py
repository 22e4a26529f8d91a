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
                     motion=None, still=None) -> tuple[dict, Path]:
    """Execute the plan's motion (:func:`toolbox.sim.execute.execute_motion`) filming it to
    ``path`` (mp4) at ``fps`` frames per simulated second; ``still``: also save the middle frame
    as this PNG. Width and height are rounded down to multiples of 8. Returns (execution block, path)."""
    import imageio.v2 as imageio

    from toolbox.io.motion_block import read_motion
    from toolbox.sim.execute import execute_motion

    motion = motion if motion is not None else read_motion(plan, robot)
    width, height = width - width % 8, height - height % 8  # H.264 macro blocks: no resizing by imageio
    camera = Camera.for_plan(plan, motion.q[0], width=width, height=height)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = []
    robot_rgba = [0.35, 0.5, 0.8, 1.0]
    writer = imageio.get_writer(str(path), fps=fps, codec="libx264", quality=7, macro_block_size=8,
                                ffmpeg_log_level="error")
    try:
        def on_frame(world, t):
            if hasattr(world, "render"):  # MuJoCo's renderer
                img = world.render(camera)
            else:
                if not frames:  # the URDF's grey primitives, coloured for contrast with the floor
                    for link in world.link_names:
                        world.pb.changeVisualShape(world.body, link, rgbaColor=robot_rgba, physicsClientId=world.cid)
                img = render_frame(world, camera)
            writer.append_data(img)
            frames.append(t)
            if still is not None and abs(t - 0.5 * motion.duration) < 0.5 / fps:
                imageio.imwrite(str(still), img)

        execution = execute_motion(plan, robot, settings, on_frame=on_frame, frame_rate=fps, motion=motion)
    finally:
        writer.close()
    execution["video"] = {"path": path.name, "fps": fps, "frames": len(frames), "size": [width, height]}
    return execution, path
