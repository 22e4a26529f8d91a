"""Execute plan.json's motion in PyBullet and judge whether it was executed.

The robot starts at the first sample (base pose and joints, at rest) on the plan's floor and
boxes (:class:`toolbox.sim.world.World`); nothing pins the base or a contact. At every step of
``time_step`` [s] the joint-space controller (:mod:`toolbox.sim.controller`)

    tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff,  clipped to the torque limits,

tracks the references interpolated linearly between the samples (qd_ref: the finite difference
of the two samples around t, i.e. the derivative of that interpolation; tau_ff interpolated
linearly); after the last sample the final reference is held ``hold_s`` with qd_ref = 0.

Judged (``executed``): the worst base deviation from the planned base position (whole run) <=
``max_base_deviation_m``, the final base error <= ``max_final_base_error_m``, every contact of the
last segment touching at the end (a grasped one: its grip closed and its site within
``grasp_distance_m`` of its box, since the grip constraint holds a hand whether its contact
points touch or not), and not fallen. Reported, not judged: per segment realised vs
planned normal force, torque saturation (demanded before clipping), contacts lost or unplanned.
"""
from __future__ import annotations

import time as _time
from dataclasses import asdict, dataclass
from typing import Callable, Optional

import numpy as np

from toolbox.errors import ToolboxError
from toolbox.scene.contacts import is_grasp
from toolbox.sim.controller import effective_torque_limits, pd_torque
from toolbox.sim.world import World, collision_link, surface_body

__all__ = ["ExecuteSettings", "execute_motion", "JUDGED", "REPORTED_NOT_JUDGED", "PERTURBATIONS", "SIMULATORS"]

#: the simulators an execution may run in
SIMULATORS = ("pybullet", "mujoco")

#: the settings that perturb the execution (toolbox.sim.robustness)
PERTURBATIONS = ("latency_s", "position_noise_rad", "noise_seed", "gain_scale", "friction_scale", "mass_scale",
                 "push_N_s", "push_direction", "push_at_s", "push_duration_s",
                 "stabiliser_kp", "stabiliser_kd", "stabiliser_points_kp", "stabiliser_points_kd", "stabiliser_force_gain",
                 "stabiliser_rate_hz", "stabiliser_latency_s", "gain_blend_s")

JUDGED = ("max_base_deviation_m", "final_base_error_m", "final_contacts_touching", "fallen")
REPORTED_NOT_JUDGED = ("segments[].contacts (realised vs planned normal force, their RMS difference, touching fraction)",
                       "rms_normal_error_N (every held contact, every step)", "segments[].lost_contacts", "segments[].unplanned_contacts", "segments[].max_torque_ratio",
                       "segments[].saturated_fraction", "segments[].saturated_joints",
                       "segments[].max_base_deviation_m (judged through the overall worst)", "trace",
                       "grasps (when and where each hand closed around a box, and its largest constraint force)",
                       "executed_through (how far the execution tracked the plan)")


@dataclass
class ExecuteSettings:
    """Settings of :func:`execute_motion` (times [s], lengths [m])."""

    time_step: float = 1e-3              # <= 1 ms; the default gains are designed for 1 ms
    hold_s: float = 2.0                  # final reference held after the last sample
    solver_iterations: int = 100
    max_base_deviation_m: float = 0.05   # judged: worst |base - planned base| over the run
    max_final_base_error_m: float = 0.03  # judged: |base - final planned base| at the end
    final_window_s: float = 0.1          # the last contacts must touch in >= half of this window
    grasp_distance_m: float = 0.01       # a grasped last contact: its grip closed and its site this near its box
    lost_fraction: float = 0.9           # reported: a planned contact touching in fewer of its steps is "lost"
    unplanned_min_s: float = 0.02        # reported: unplanned touching shorter than this is ignored
    fallen_height_ratio: float = 0.5     # fallen: base below this fraction of its planned height, or its z-axis
                                         # more than 90 degrees from the planned one
    trace_rate_hz: float = 50.0          # rate of the executed trace in the result (for plots)
    simulator: str = "pybullet"          # pybullet | mujoco (toolbox.sim.mujoco_world)
    # what a robot would see (toolbox.sim.robustness runs one perturbation at a time):
    latency_s: float = 0.0               # the controller acts on the joint state measured this long ago
    position_noise_rad: float = 0.0      # white noise (standard deviation) on every measured joint angle
    noise_seed: int = 0
    gain_scale: float = 1.0              # kp and kd of every joint times this
    friction_scale: float = 1.0          # the floor's and every box's friction times this
    mass_scale: float = 1.0              # every link's mass and inertia times this (the plan keeps its own)
    push_N_s: float = 0.0                # an impulse on the base (the root link's origin), world frame ...
    push_direction: tuple = (1.0, 0.0, 0.0)  # ... along this direction (normalised) ...
    push_at_s: float = -1.0              # ... starting at this time (< 0: half the motion's duration) ...
    push_duration_s: float = 0.1         # ... spread over this long (force = impulse / duration)
    # balance feedback on top of the joint loop (toolbox.sim.stabiliser), on by default (with it the
    # default climb executes every required robustness case in MuJoCo too; docs/verification.md):
    stabiliser: bool = True
    stabiliser_kp: float = 500.0         # [N/m] on the CoM's horizontal error, through the soles held
    stabiliser_kd: float = 200.0         # [N s/m] on its rate
    stabiliser_points_kp: float = 5000.0  # [N/m] the same with no sole held, through the held points
    stabiliser_points_kd: float = 800.0   # [N s/m] (knees, elbows, palms; toolbox.sim.stabiliser)
    # the held soles' measured wrenches pulled to the plan's (toolbox.sim.stabiliser.WrenchFeedback;
    # with the stabiliser): the share of the error the joint torques correct at rest, 0: off. 0.5 and
    # 1.0 made the scaled climb with 10 % more mass fall in PyBullet in its right-knee swing (17.5 s,
    # 17.1 s; it executes with 0 and 0.25), hence 0.25 (docs/verification.md)
    stabiliser_force_gain: float = 0.25
    stabiliser_rate_hz: float = 1000.0   # the stabiliser's update rate (its torque held in between; <= 1 / time_step)
    stabiliser_latency_s: float = -1.0   # what it measures (base pose, joints, contacts) this late; < 0: latency_s
    # the joint loop goes from one segment's scheduled gains to the next linearly over the first
    # gain_blend_s of the segment (at most its duration; 0: a step): a step back to a stance ankle's
    # stiffness after a lightly loaded sole's soft gains throws the foot (docs/verification.md)
    gain_blend_s: float = 0.2             # [s]

    def __post_init__(self):
        from toolbox.errors import ToolboxError

        def need(ok, key, what):
            if not ok:
                raise ToolboxError(f"execution.{key}: expected {what}, got {getattr(self, key)!r}")
        need(0 < self.time_step <= 1e-3 + 1e-12, "time_step", "0 < dt <= 0.001 s")
        need(self.simulator in SIMULATORS, "simulator", " or ".join(SIMULATORS))
        need(isinstance(self.stabiliser, bool), "stabiliser", "true or false")
        for key in ("latency_s", "position_noise_rad", "push_N_s", "stabiliser_kp", "stabiliser_kd",
                    "stabiliser_points_kp", "stabiliser_points_kd", "stabiliser_force_gain", "gain_blend_s"):
            need(isinstance(getattr(self, key), (int, float)) and getattr(self, key) >= 0, key, "a number >= 0")
        for key in ("latency_s", "stabiliser_latency_s"):
            value = getattr(self, key)
            need(isinstance(value, (int, float)) and value <= 0.1, key, "at most 0.1 s")
            steps = value / self.time_step
            need(value < 0 and key == "stabiliser_latency_s" or abs(steps - round(steps)) < 1e-6, key,
                 f"a whole number of time steps ({self.time_step} s)" + (", or < 0 (latency_s)" if key != "latency_s"
                                                                          else ""))
        need(isinstance(self.stabiliser_rate_hz, (int, float)) and 0 < self.stabiliser_rate_hz * self.time_step <= 1
             + 1e-9, "stabiliser_rate_hz", f"0 < rate <= 1 / time_step ({1 / self.time_step:g} Hz)")
        for key in ("gain_scale", "friction_scale", "mass_scale", "push_duration_s"):
            need(isinstance(getattr(self, key), (int, float)) and getattr(self, key) > 0, key, "a number > 0")
        d = np.asarray(self.push_direction, float)
        need(d.shape == (3,) and np.linalg.norm(d) > 0, "push_direction", "a non-zero 3-vector")

    @property
    def perturbed(self) -> dict:
        """The perturbation fields that differ from the nominal execution."""
        nominal = ExecuteSettings()
        return {k: getattr(self, k) for k in PERTURBATIONS if getattr(self, k) != getattr(nominal, k)}



def _z_axis(quat) -> np.ndarray:
    """The z-axis of the rotation of a quaternion (x, y, z, w), normalised."""
    x, y, z, w = np.asarray(quat, float) / np.linalg.norm(quat)
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])

def _site_links(robot) -> dict[str, str]:
    return {name: collision_link(robot, site.frame) for name, site in robot.contact_sites.items()}


def _segment_surfaces(plan: dict, seg: dict, body: bool = True) -> dict[str, str]:
    """{site: body} (``body`` false: {site: surface}) from the postures a segment goes from / to
    (when they are in the plan): a held contact's surface in the "from" posture, the placed site's
    in the "to" posture (a sole placed from the floor onto the table)."""
    by_name = {p["name"]: p for p in plan.get("postures", [])}
    out: dict[str, str] = {}
    for key in ("to", "from") if seg.get("kind") != "place" else ("from", "to"):
        for c in by_name.get(seg.get(key), {}).get("contacts", []):
            out[c["site"]] = surface_body(c["surface"]) if body else c["surface"]
    return out


def executed_through(segments: list[dict], max_deviation: float) -> str | None:
    """The last posture the execution reached while tracking the plan: the one a motion segment
    ("<from>-><to>/...") ends in, when it and every segment before it were reached with a base
    deviation within ``max_deviation`` [m] and the next segment starts from that posture (a
    stance's last segment, not one inside a transition); None when the first segment already
    deviates."""
    last = None
    moving = [s for s in segments if s["kind"] != "hold"]
    for i, seg in enumerate(moving):
        if not seg["reached"] or seg["max_base_deviation_m"] > max_deviation:
            break
        head = seg["name"].split("/")[0]
        nxt = moving[i + 1]["name"].split("/")[0] if i + 1 < len(moving) else None
        if "->" in head and nxt != head:
            last = head.split("->")[1]
    return last


class _Grips:
    """The grasps of an execution: a site with a ``grip_force`` held on a box the plan's environment
    marks ``grasp`` is closed around it (:meth:`World.grip`) from the first step of a segment that
    holds it to the last, and opened when a segment lets it go (a swing of that hand)."""

    def __init__(self, robot, plan: dict, segments: list[dict], links: dict[str, str]):
        from toolbox.check.statics import environment_from_plan

        env = environment_from_plan(plan)
        self.robot, self.links, self.boxes = robot, links, {b.name: b for b in env.boxes}
        self.wanted = []  # per segment: {site: box}, a grasp's surface being its box's top (named as the box)
        for seg in segments:
            surfaces = _segment_surfaces(plan, seg, body=False)
            self.wanted.append({s: surfaces[s] for s in seg["contacts"]
                                if s in surfaces and is_grasp(robot, env, s, surfaces[s])})
        self.any = any(self.wanted)
        self.active: dict[str, tuple[str, int, dict]] = {}
        self.log: list[dict] = []

    def update(self, world, segment: int, s: float) -> None:
        wanted = self.wanted[segment]
        for site, (box, c, rec) in list(self.active.items()):
            if wanted.get(site) != box:
                world.release(c)
                rec["to_s"] = s
                del self.active[site]
        for site, box in wanted.items():
            if site not in self.active:
                rec = {"site": site, "box": box, "from_s": s, "to_s": None, "max_force_N": 0.0,
                       "grip_force_N": self.robot.contact_site(site).grip_force}
                self.log.append(rec)
                self.active[site] = (box, world.grip(self.links[site], box, rec["grip_force_N"]), rec)

    def distances(self, q) -> dict[str, float]:
        """Each closed grasp's site distance [m] from its box's surface at configuration q (the
        site's frame, Pinocchio): where the hand is held, which a grasp's contact points do not say
        (the grip constraint holds the hand, touching or not)."""
        import pinocchio as pin

        model = self.robot.model
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        out = {}
        for site, (box, _, _) in self.active.items():
            x = data.oMf[model.getFrameId(self.robot.contact_site(site).frame)].translation
            out[site] = abs(float(self.boxes[box].signed_distance(x)))
        return out

    def measure(self, world) -> None:
        """The largest force each closed grasp's constraint carried so far (PyBullet's reaction)."""
        for _, c, rec in self.active.values():
            rec["max_force_N"] = max(rec["max_force_N"], world.grip_force(c))


class _SegmentStats:
    def __init__(self, seg: dict, sites_planned: dict[str, int], links: dict[str, str], surfaces: dict[str, str],
                 joint_names: list[str]):
        self.seg = seg
        self.contacts = list(seg["contacts"])
        self.links = {s: links[s] for s in self.contacts}
        self.bodies = {s: surfaces.get(s) for s in self.contacts}
        self.columns = {s: sites_planned.get(s) for s in self.contacts}
        self.allowed = set(self.links.values())
        self.joint_names = joint_names
        self.steps = 0
        self.max_dev = 0.0
        self.max_ratio = 0.0
        self.saturated_steps = 0
        self.saturated = set()
        self.touch = {s: 0 for s in self.contacts}
        self.f_real = {s: 0.0 for s in self.contacts}
        self.f_plan = {s: 0.0 for s in self.contacts}
        self.f_sq_error = {s: 0.0 for s in self.contacts}
        self.unplanned: dict[str, int] = {}

    def add(self, dev: float, ratio: np.ndarray, contacts: dict, planned_normal: np.ndarray | None) -> None:
        self.steps += 1
        self.max_dev = max(self.max_dev, dev)
        r = float(ratio.max())
        self.max_ratio = max(self.max_ratio, r)
        if r > 1.0:
            self.saturated_steps += 1
            self.saturated.update(self.joint_names[j] for j in np.flatnonzero(ratio > 1.0))
        for s in self.contacts:
            link, body = self.links[s], self.bodies[s]
            f = [v for (lk, b), v in contacts.items() if lk == link and (body is None or b == body)]
            if f:
                self.touch[s] += 1
                self.f_real[s] += sum(f)
            col = self.columns[s]
            if planned_normal is not None and col is not None:
                self.f_plan[s] += float(planned_normal[col])
                self.f_sq_error[s] += (sum(f) - float(planned_normal[col])) ** 2
        for (lk, b) in contacts:
            if lk not in self.allowed:
                key = f"{lk}@{b}"
                self.unplanned[key] = self.unplanned.get(key, 0) + 1

    def result(self, settings: ExecuteSettings) -> dict:
        n = max(self.steps, 1)
        min_steps = settings.unplanned_min_s / settings.time_step
        contacts = {s: {"planned_normal_N": self.f_plan[s] / n, "realised_normal_N": self.f_real[s] / n,
                        "rms_normal_error_N": float(np.sqrt(self.f_sq_error[s] / n)),
                        "touching_fraction": self.touch[s] / n} for s in self.contacts}
        return {"name": self.seg["name"], "kind": self.seg["kind"], "t0": self.seg["t0"], "t1": self.seg["t1"],
                "reached": self.steps > 0, "max_base_deviation_m": self.max_dev, "contacts": contacts,
                "lost_contacts": sorted(s for s, c in contacts.items()
                                        if c["touching_fraction"] < settings.lost_fraction),
                "unplanned_contacts": sorted(k for k, v in self.unplanned.items() if v >= min_steps),
                "max_torque_ratio": self.max_ratio, "saturated_fraction": self.saturated_steps / n,
                "saturated_joints": sorted(self.saturated)}



class _Reference:
    """The controller's references at time s [s]: q_ref (linear between samples), qd_ref (their
    finite difference), tau_ff (linear) and the planned normal forces; the final sample held after
    the motion's end with qd_ref = 0."""

    def __init__(self, m):
        self.m = m
        self.dq = np.diff(m.q[:, 7:], axis=0) / np.diff(m.t)[:, None]

    def _between(self, s: float) -> tuple[int, float]:
        """(k, a): time s [s] lies a share a of the way from sample k to sample k + 1."""
        m = self.m
        k = min(int(np.searchsorted(m.t, s, side="right")) - 1, len(m.t) - 2)
        return k, (s - m.t[k]) / (m.t[k + 1] - m.t[k])

    def at(self, s: float):
        m = self.m
        if s < m.duration:
            k, a = self._between(s)
            fn = (1 - a) * m.normal[k] + a * m.normal[k + 1] if m.normal.size else None
            return (1 - a) * m.q[k] + a * m.q[k + 1], self.dq[k], (1 - a) * m.tau_ff[k] + a * m.tau_ff[k + 1], fn
        return m.q[-1], np.zeros(m.q.shape[1] - 7), m.tau_ff[-1], (m.normal[-1] if m.normal.size else None)

    def vectors_at(self, s: float) -> np.ndarray | None:
        """The planned world forces at the force points [N] at time s [s] (linear; the last sample's
        after the motion), None when the plan has none."""
        m = self.m
        if m.vectors is None:
            return None
        if s >= m.duration:
            return m.vectors[-1]
        k, a = self._between(s)
        return (1 - a) * m.vectors[k] + a * m.vectors[k + 1]


class _Delay:
    """A value as it was ``steps`` calls of :meth:`push` ago (the first one until then)."""

    def __init__(self, steps: int):
        self.steps, self.buffer = int(steps), []

    def push(self, value):
        self.buffer.append(value)
        if len(self.buffer) > self.steps + 1:
            self.buffer.pop(0)
        return self.buffer[0]


class _Sensor:
    """What the controller sees of the joint state: delayed by ``latency_s`` (whole time steps) and
    the angles with white noise of ``position_noise_rad``."""

    def __init__(self, settings: "ExecuteSettings"):
        self.delay = int(round(settings.latency_s / settings.time_step))
        self.noise = float(settings.position_noise_rad)
        self.rng = np.random.default_rng(settings.noise_seed)
        self.late = _Delay(self.delay)

    def measure(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.noise > 0:
            q = q + self.rng.normal(0.0, self.noise, q.shape)
        return self.late.push((q, v))  # ``delay`` steps ago (the first one until then)


class _Balance:
    """The stabiliser on top of the joint loop (``ExecuteSettings.stabiliser``): the CoM feedback and
    the soles' wrench feedback of :mod:`toolbox.sim.stabiliser`, updated every 1 / ``stabiliser_rate_hz``
    (their torque held in between) on what they see ``stabiliser_latency_s`` late (< 0: the joint
    loop's latency): the base pose, the joint angles (with the joint loop's noise) and the contact points."""

    def __init__(self, robot, m, settings: "ExecuteSettings", links: dict, ref: "_Reference", grasped=None):
        from dataclasses import replace

        from toolbox.sim.stabiliser import CoMStabiliser, WrenchFeedback

        dt = settings.time_step
        self.m, self.ref = m, ref
        self.grasped = grasped or [{} for _ in m.segments]  # per segment: {site: box} closed around a box
        self.every = max(1, int(round(1.0 / (settings.stabiliser_rate_hz * dt))))  # control steps per update
        self.com = CoMStabiliser(robot, m, settings.stabiliser_kp, settings.stabiliser_kd, self.every * dt,
                                 (settings.stabiliser_points_kp, settings.stabiliser_points_kd))
        seen = settings.stabiliser_latency_s if settings.stabiliser_latency_s >= 0 else settings.latency_s
        self.joints = _Sensor(replace(settings, latency_s=seen))
        self.pose = _Sensor(replace(settings, latency_s=seen, position_noise_rad=0.0))
        self.wrench = self.touch = None
        if settings.stabiliser_force_gain > 0:
            self.wrench = WrenchFeedback(robot, m, settings.stabiliser_force_gain, self.every * dt, links)
            self.touch = _Delay(self.pose.delay)
        self.tau = np.zeros(len(robot.joint_names))

    def torque(self, step: int, s: float, base, joints, points, q_ref) -> np.ndarray:
        """The stabiliser's joint torques [N m] at control step ``step`` (time s [s]) from the world's
        state now: ``base`` (position, quaternion), ``joints`` (angles, velocities), contact ``points``."""
        pose, _ = self.pose.measure(np.concatenate(base), np.zeros(0))
        q_seen = np.concatenate([pose, self.joints.measure(*joints)[0]])
        touched = self.touch.push(points) if self.touch is not None else None
        if step % self.every == 0:
            m = self.m
            seg = m.segment_at(s)
            contacts = m.segments[seg]["contacts"]
            self.tau = self.com.torque(s, q_seen, q_ref, contacts, self.grasped[seg])
            if self.wrench is not None:
                self.tau = self.tau + self.wrench.torque(q_seen, self.ref.vectors_at(s), contacts, m.rolling_at(s),
                                                         touched)
        return self.tau


def _push_force(settings: "ExecuteSettings", duration: float, step: int) -> np.ndarray | None:
    """The push's force [N] at control step ``step``, None outside it: whole steps from
    round(t0 / dt), round(push_duration_s / dt) of them (at least one), the force the impulse over
    that many steps, so the impulse is exactly ``push_N_s`` whatever the motion's duration."""
    if settings.push_N_s <= 0:
        return None
    dt = settings.time_step
    t0 = settings.push_at_s if settings.push_at_s >= 0 else 0.5 * duration
    k0, n = int(round(t0 / dt)), max(1, int(round(settings.push_duration_s / dt)))
    if not k0 <= step < k0 + n:
        return None
    d = np.asarray(settings.push_direction, float)
    return d / np.linalg.norm(d) * settings.push_N_s / (n * dt)


def _world_class(simulator: str):
    """PyBullet's World or MuJoCo's (an error naming the missing package when it is not installed)."""
    if simulator == "mujoco":
        from toolbox.sim.mujoco_world import MujocoWorld, mujoco_available

        if not mujoco_available():
            from toolbox.errors import ToolboxError

            raise ToolboxError("execution.simulator: mujoco is not installed (pip install mujoco)")
        return MujocoWorld
    return World


def _perturbed_environment(environment: dict, scale: float) -> dict:
    """The plan's environment with the floor's and every box's friction times ``scale``."""
    if scale == 1.0:
        return environment
    env = dict(environment)
    fr = float(env.get("friction", 0.5))
    env["friction"] = fr * scale
    env["boxes"] = [{**b, "friction": float(b.get("friction", fr)) * scale} for b in env.get("boxes", [])]
    return env

class _Trace:
    """The executed trace at ``trace_rate_hz``: base position, planned base, realised normal force
    and touching share per contact site (means over each trace interval)."""

    def __init__(self, links: dict, settings: "ExecuteSettings"):
        self.links = links
        self.every = max(1, int(round(1.0 / (settings.trace_rate_hz * settings.time_step))))
        self.data = {"t": [], "base_position": [], "planned_base_position": [], "sites": list(links), "normal": [],
                     "touching": []}
        self.acc, self.touch, self.n = np.zeros(len(links)), np.zeros(len(links)), 0

    def add(self, step: int, s: float, base, q_ref, contacts: dict) -> None:
        for i, site in enumerate(self.links):
            self.acc[i] += sum(v for (lk, _), v in contacts.items() if lk == self.links[site])
            self.touch[i] += any(lk == self.links[site] for lk, _ in contacts)
        self.n += 1
        if step % self.every == 0:
            d = self.data
            d["t"].append(s)
            d["base_position"].append([float(x) for x in base])
            d["planned_base_position"].append([float(x) for x in q_ref[:3]])
            d["normal"].append([float(x) for x in self.acc / self.n])
            d["touching"].append([float(x) for x in self.touch / self.n])
            self.acc[:] = 0.0
            self.touch[:] = 0.0
            self.n = 0



def execute_motion(plan: dict, robot, settings: ExecuteSettings | None = None,
                   on_frame: Optional[Callable[[World, float], None]] = None, frame_rate: float = 25.0,
                   motion=None) -> dict:
    """Execute ``plan["motion"]`` in PyBullet; the ``execution`` block of check.json.

    ``on_frame(world, t)`` is called every 1 / ``frame_rate`` s of simulated time (for a video).
    ``motion``: a :class:`toolbox.io.motion_block.Motion` to execute instead of reading the plan's block.
    Raises ToolboxError when the motion block is missing or malformed."""
    from toolbox.io.motion_block import read_motion

    settings = settings or ExecuteSettings()
    m = motion if motion is not None else read_motion(plan, robot)
    limits = effective_torque_limits(robot, plan)
    links = _site_links(robot)
    columns = {s: i for i, s in enumerate(m.sites)}
    stats = [_SegmentStats(seg, columns, links, _segment_surfaces(plan, seg), robot.joint_names) for seg in m.segments]
    last = m.segments[-1]
    hold_seg = {"name": "final hold", "kind": "hold", "from": last["to"], "to": last["to"], "t0": m.duration,
                "t1": m.duration + settings.hold_s, "contacts": list(last["contacts"]), "moving": None}
    hold = _SegmentStats(hold_seg, columns, links, _segment_surfaces(plan, last), robot.joint_names)
    dt = settings.time_step
    n_motion = int(np.floor(m.duration / dt + 1e-9))
    n_total = n_motion + int(round(settings.hold_s / dt))
    ref, sensor = _Reference(m), _Sensor(settings)
    grips = _Grips(robot, plan, m.segments + [hold_seg], links)
    balance = _Balance(robot, m, settings, links, ref, grips.wanted) if settings.stabiliser else None
    frame_every = max(1, int(round(1.0 / (frame_rate * dt))))
    trace = _Trace(links, settings)
    final_window = max(1, int(round(settings.final_window_s / dt)))
    final_touch = {s: 0 for s in last["contacts"]}
    fallen, fell_at, max_dev = False, None, 0.0
    if grips.any and settings.simulator != "pybullet":  # before anything runs, not at the first grasp
        held = sorted({f"{site} on {box}" for w in grips.wanted for site, box in w.items()})
        raise ToolboxError(f"the {settings.simulator} execution has no grasp model, and this plan grasps "
                           f"({', '.join(held)}; environment.grasp): execute it with the pybullet simulator")
    wall = _time.perf_counter()
    with _world_class(settings.simulator)(robot, _perturbed_environment(plan["environment"], settings.friction_scale),
                                          dt, settings.solver_iterations) as world:
        world.scale_masses(settings.mass_scale)
        world.set_state(m.q[0], np.concatenate([np.zeros(6), ref.dq[0]]))
        world.torque_control()
        step = 0
        for step in range(n_total + 1):
            s = step * dt
            q_ref, qd_ref, ff, fn = ref.at(s)
            if on_frame is not None and step % frame_every == 0:
                on_frame(world, s)
            if step == n_total:
                break
            if grips.any:
                grips.update(world, m.segment_at(s) if s < m.duration else len(m.segments), s)
            joints_now = world.joint_state()
            qj, vj = sensor.measure(*joints_now)
            kp, kd = (settings.gain_scale * g for g in m.gains(s, settings.gain_blend_s))
            tau = pd_torque(kp, kd, q_ref[7:], qd_ref, qj, vj, ff)
            points = world.contact_points()
            base, quat = world.base()
            if balance is not None:
                tau = tau + balance.torque(step, s, (base, quat), joints_now, points, q_ref)
            ratio = np.abs(tau) / limits
            dev = float(np.linalg.norm(base - q_ref[:3]))
            max_dev = max(max_dev, dev)
            contacts = world.contacts(points=points)
            in_motion = s < m.duration
            for st in stats if in_motion else [hold]:
                if st.seg["t0"] <= s < st.seg["t1"] or not in_motion:
                    st.add(dev, ratio, contacts, fn)
            if step >= n_total - final_window:
                for site in final_touch:
                    if any(lk == links[site] for lk, _ in contacts):
                        final_touch[site] += 1
            trace.add(step, s, base, q_ref, contacts)
            # tilted more than 90 degrees away from the plan (the base itself may pitch past the
            # horizontal on purpose: the waist bent over the table)
            if base[2] < settings.fallen_height_ratio * q_ref[2] or _z_axis(quat) @ _z_axis(q_ref[3:7]) < 0.0:
                fallen, fell_at = True, s
                break
            world.apply_torques(np.clip(tau, -limits, limits))
            push = _push_force(settings, m.duration, step)
            if push is not None:
                world.push_base(push)
            world.step()
            if grips.active:
                grips.measure(world)
        base_end = world.base()[0]
        held = grips.distances(world.q()) if grips.active else {}
    final_error = float(np.linalg.norm(base_end - m.q[-1, :3]))
    final_contacts = {s: (c / final_window >= 0.5 or held.get(s, np.inf) <= settings.grasp_distance_m) and not fallen
                      for s, c in final_touch.items()}
    for rec in grips.log:
        if rec["to_s"] is None and rec["site"] in held:
            rec["final_distance_m"] = held[rec["site"]]
    reasons = []
    if fallen:
        reasons.append(f"fell at t = {fell_at:.2f} s")
    if max_dev > settings.max_base_deviation_m:
        reasons.append(f"base deviation {max_dev:.3f} m > {settings.max_base_deviation_m} m")
    if final_error > settings.max_final_base_error_m:
        reasons.append(f"final base error {final_error:.3f} m > {settings.max_final_base_error_m} m")
    off = [s for s, ok in final_contacts.items() if not ok]
    if off:
        reasons.append("final contacts not touching: " + ", ".join(off))
    segments = [st.result(settings) for st in stats] + [hold.result(settings)]
    through = executed_through(segments, settings.max_base_deviation_m)
    # every held contact's realised vs planned normal force, over every step it is held
    sq = sum(sum(st.f_sq_error.values()) for st in stats + [hold])
    n_held = sum(st.steps * len(st.contacts) for st in stats + [hold])
    return {"executed": not reasons, "reasons": reasons, "max_base_deviation_m": max_dev,
            "final_base_error_m": final_error, "final_base_position": [float(x) for x in base_end],
            "final_contacts_touching": final_contacts, "fallen": fallen, "fell_at_s": fell_at,
            "rms_normal_error_N": float(np.sqrt(sq / n_held)) if n_held else 0.0,
            "duration_s": m.duration, "simulated_s": step * dt, "wall_s": _time.perf_counter() - wall,
            "segments": segments, "judged": list(JUDGED), "reported_not_judged": list(REPORTED_NOT_JUDGED),
            "settings": asdict(settings), "perturbed": settings.perturbed,
            "trace": trace.data, "grasps": grips.log, "executed_through": through}
