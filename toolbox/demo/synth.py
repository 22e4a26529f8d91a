"""A synthetic demonstration: a 1.75 m stick figure climbing onto a 0.65 m table.

No recording ships with the project, so this generates one with the properties of a real
capture: 120 Hz, 1 mm Gaussian marker noise, a few short occlusions (NaN gaps), and contact
tags at the true contact times. The figure moves in the sagittal plane (x towards the table,
z up; left side at +y); segment lengths follow standard anthropometric ratios of body height
and are exact at every key pose (two-link inverse kinematics), with minimum-jerk motion
between key poses and a lift of the limb that changes contact.

Stages (the contact set after each group of "make" tags):

==  ===========================================  =====================================
 0  both feet on the floor                       standing
 1  + both wrists on the table top               phase 1: legs support, arms reach
 2  + both elbows (wrist and elbow of each arm)  the paper's two-contacts-in-one-chain stage
 3  left foot up, left knee on the table         phase 2: arms support, legs climb
 4  right foot up, right knee on the table       both knees
 5  left hand forward (left elbow lifted)
 6  right hand forward: hands and knees          ending kneeling on the table
==  ===========================================  =====================================
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toolbox.demo.model import ContactEvent, Demonstration, MarkerData, Obstacle

__all__ = ["synthesize", "SynthSpec", "TRUE_STAGES"]

TRUE_STAGES = [
    {"l_ankle", "r_ankle"},
    {"l_ankle", "r_ankle", "l_wrist", "r_wrist"},
    {"l_ankle", "r_ankle", "l_wrist", "r_wrist", "l_elbow", "r_elbow"},
    {"r_ankle", "l_wrist", "r_wrist", "l_elbow", "r_elbow", "l_knee"},
    {"l_wrist", "r_wrist", "l_elbow", "r_elbow", "l_knee", "r_knee"},
    {"r_wrist", "r_elbow", "l_knee", "r_knee", "l_wrist"},
    {"l_wrist", "r_wrist", "l_knee", "r_knee"},
]


@dataclass(frozen=True)
class SynthSpec:
    """Parameters of the synthetic capture. Lengths [m], times [s], rate [Hz]."""

    height: float = 1.75
    table_height: float = 0.65
    table_depth: float = 0.8
    table_width: float = 1.0
    rate_hz: float = 120.0
    hold_s: float = 1.0
    move_s: float = 1.2
    noise_m: float = 0.001
    n_dropouts: int = 4
    seed: int = 7

    @property
    def segments(self) -> dict[str, float]:
        h = self.height
        return {"thigh": 0.245 * h, "shin": 0.246 * h, "ankle": 0.039 * h, "upper_arm": 0.186 * h,
                "forearm": 0.146 * h, "trunk": 0.288 * h, "head": 0.13 * h}


# marker height above the contact surface when in contact [m]
MARKER_OFFSETS = {"l_ankle": 0.068, "r_ankle": 0.068, "l_wrist": 0.03, "r_wrist": 0.03,
                  "l_elbow": 0.02, "r_elbow": 0.02, "l_knee": 0.03, "r_knee": 0.03}
_Y = {"ankle": 0.10, "knee": 0.09, "hip": 0.09, "shoulder": 0.19, "elbow": 0.21, "wrist": 0.20}


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _two_link(root, target, l1, l2, bend):
    """Middle joint of a planar two-link chain from ``root`` to ``target``, on the side of the
    root-target line that points most along ``bend``: +1 = (1, 0.2) (knees forward), -1 =
    (-0.3, 1) (elbows up, back when hanging), or an explicit (x, z) direction."""
    d = np.asarray(target, float) - np.asarray(root, float)
    r = np.linalg.norm(d)
    if not (abs(l1 - l2) <= r <= l1 + l2):
        raise ValueError(f"two-link target at {r:.3f} m out of reach [{abs(l1 - l2):.3f}, {l1 + l2:.3f}]")
    a = (l1 ** 2 - l2 ** 2 + r ** 2) / (2 * r)
    h = np.sqrt(max(l1 ** 2 - a ** 2, 0.0))
    u = d / r
    n = np.array([-u[1], u[0]])
    prefer = np.array([1.0, 0.2]) if np.isscalar(bend) and bend > 0 else (
        np.array([-0.3, 1.0]) if np.isscalar(bend) else np.asarray(bend, float))
    if n @ prefer < 0:
        n = -n
    return np.asarray(root, float) + a * u + h * n


def _circle_up(c1, r1, c2, r2):
    """Upper intersection of two circles (used to place the shoulders)."""
    return _two_link(c1, c2, r1, r2, bend=(0.0, 1.0))


def _key_poses(spec: SynthSpec) -> list[dict[str, np.ndarray]]:
    """Sagittal (x, z) of every marker at each stage's key pose, in the world (table front at x = 0)."""
    s = spec.segments
    top = spec.table_height
    leg = s["thigh"] + s["shin"] + s["ankle"]
    poses = []

    def pose(hip, shoulder, ankles, knees, elbows, wrists):
        p = {"l_hip": hip, "r_hip": hip, "l_shoulder": shoulder, "r_shoulder": shoulder,
             "head": shoulder + s["head"] * _unit(shoulder - hip)}
        for side in "lr":
            p[f"{side}_ankle"], p[f"{side}_knee"] = ankles[side], knees[side]
            p[f"{side}_elbow"], p[f"{side}_wrist"] = elbows[side], wrists[side]
        return {k: np.asarray(v, float) for k, v in p.items()}

    foot = np.array([-0.25, s["ankle"]])
    # 0: standing
    hip = np.array([-0.22, leg - 0.03])
    sh = hip + s["trunk"] * _unit([0.04, 1.0])
    w = sh + np.array([0.03, -(s["upper_arm"] + s["forearm"] - 0.03)])
    knee = _two_link(hip, foot, s["thigh"], s["shin"] + 0.0, bend=1)
    el = _two_link(sh, w, s["upper_arm"], s["forearm"], bend=-1)
    poses.append(pose(hip, sh, {"l": foot, "r": foot}, {"l": knee, "r": knee}, {"l": el, "r": el}, {"l": w, "r": w}))
    # 1: leaning, hands on the table far in (they stay there until stage 5)
    wrist_table = np.array([0.5, top + MARKER_OFFSETS["l_wrist"]])
    hip = np.array([-0.28, leg - 0.07])
    sh = hip + s["trunk"] * np.array([np.sin(np.radians(65)), np.cos(np.radians(65))])
    knee = _two_link(hip, foot, s["thigh"], s["shin"], bend=1)
    el = _two_link(sh, wrist_table, s["upper_arm"], s["forearm"], bend=-1)
    poses.append(pose(hip, sh, {"l": foot, "r": foot}, {"l": knee, "r": knee}, {"l": el, "r": el},
                      {"l": wrist_table, "r": wrist_table}))
    # 2: forearms down on the table: elbow one forearm behind the wrist
    dz = MARKER_OFFSETS["l_wrist"] - MARKER_OFFSETS["l_elbow"]
    elbow_table = wrist_table - s["forearm"] * _unit([np.sqrt(s["forearm"] ** 2 - dz ** 2), dz])
    hip = np.array([-0.18, leg - 0.15])
    sh = _circle_up(hip, s["trunk"], elbow_table, s["upper_arm"])
    knee = _two_link(hip, foot, s["thigh"], s["shin"], bend=1)
    arms = {"l": elbow_table, "r": elbow_table}
    wrists = {"l": wrist_table, "r": wrist_table}
    poses.append(pose(hip, sh, {"l": foot, "r": foot}, {"l": knee, "r": knee}, arms, wrists))
    # kneeling geometry: knee marker on the top, shin back over the edge
    knee_table = np.array([0.15, top + MARKER_OFFSETS["l_knee"]])
    ankle_air = knee_table + s["shin"] * _unit([-1.0, 0.05])

    def kneel_hip(alpha_deg):
        a = np.radians(alpha_deg)
        return knee_table + s["thigh"] * np.array([-np.sin(a), np.cos(a)])

    # 3: left knee on the table, right foot on the floor
    hip = kneel_hip(60)
    sh = _circle_up(hip, s["trunk"], elbow_table, s["upper_arm"])
    knee_r = _two_link(hip, foot, s["thigh"], s["shin"], bend=1)
    poses.append(pose(hip, sh, {"l": ankle_air, "r": foot}, {"l": knee_table, "r": knee_r}, arms, wrists))
    # 4: both knees
    hip = kneel_hip(35)
    sh = _circle_up(hip, s["trunk"], elbow_table, s["upper_arm"])
    both = {"l": knee_table, "r": knee_table}
    air = {"l": ankle_air, "r": ankle_air}
    poses.append(pose(hip, sh, air, both, arms, wrists))
    # 5: left hand forward, left elbow up
    wrist_far = np.array([0.62, top + MARKER_OFFSETS["l_wrist"]])
    hip = kneel_hip(25)
    sh = _circle_up(hip, s["trunk"], elbow_table, s["upper_arm"])
    el_l = _two_link(sh, wrist_far, s["upper_arm"], s["forearm"], bend=-1)
    poses.append(pose(hip, sh, air, both, {"l": el_l, "r": elbow_table}, {"l": wrist_far, "r": wrist_table}))
    # 6: hands and knees
    hip = kneel_hip(15)
    sh = hip + s["trunk"] * np.array([np.sin(np.radians(80)), np.cos(np.radians(80))])
    el = _two_link(sh, wrist_far, s["upper_arm"], s["forearm"], bend=-1)
    poses.append(pose(hip, sh, air, both, {"l": el, "r": el}, {"l": wrist_far, "r": wrist_far}))
    return poses


def _minjerk(tau):
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5


def synthesize(spec: SynthSpec = SynthSpec()) -> Demonstration:
    """The synthetic demonstration described in the module doc (deterministic for a seed)."""
    poses = _key_poses(spec)
    rng = np.random.default_rng(spec.seed)
    n_stage = len(poses)
    duration = n_stage * spec.hold_s + (n_stage - 1) * spec.move_s
    times = np.arange(int(round(duration * spec.rate_hz)) + 1) / spec.rate_hz
    names = list(poses[0])

    events = [ContactEvent(0.0, p, "make", "floor") for p in sorted(TRUE_STAGES[0])]
    starts = [k * (spec.hold_s + spec.move_s) for k in range(n_stage)]
    for k in range(1, n_stage):
        t_break, t_make = starts[k] - spec.move_s, starts[k]
        for part in sorted(TRUE_STAGES[k - 1] - TRUE_STAGES[k] | _moved(poses, k) & TRUE_STAGES[k - 1]):
            events.append(ContactEvent(round(t_break, 6), part, "break", _surface(part, k - 1)))
        for part in sorted(TRUE_STAGES[k] - TRUE_STAGES[k - 1] | _moved(poses, k) & TRUE_STAGES[k]):
            events.append(ContactEvent(round(t_make, 6), part, "make", _surface(part, k)))
    moving = {k: {e.part for e in events if e.kind == "make" and abs(e.time - starts[k]) < 1e-9} for k in range(1, n_stage)}

    xz = {n: np.zeros((times.size, 2)) for n in names}
    for i, t in enumerate(times):
        k = min(int(t // (spec.hold_s + spec.move_s)), n_stage - 1)
        local = t - starts[k]
        if local <= spec.hold_s or k == n_stage - 1:
            for n in names:
                xz[n][i] = poses[k][n]
            continue
        tau = min((local - spec.hold_s) / spec.move_s, 1.0)
        s = _minjerk(tau)
        for n in names:
            a, b = poses[k][n], poses[k + 1][n]
            xz[n][i] = a + s * (b - a)
            if n in moving[k + 1]:
                xz[n][i, 1] += 0.2 * np.sin(np.pi * s)

    table_xy = np.array([0.0, 0.0, spec.table_height])
    positions = {}
    for n in names:
        part = n.split("_", 1)[-1]
        y = 0.0 if n == "head" else (_Y[part] if n.startswith("l_") else -_Y[part])
        arr = np.column_stack([xz[n][:, 0], np.full(times.size, y), xz[n][:, 1]])
        positions[n] = arr + rng.normal(0.0, spec.noise_m, arr.shape)
    positions["table"] = table_xy + rng.normal(0.0, spec.noise_m, (times.size, 3))
    # quantised to 1 um, as a capture system exports (Motive writes 6 decimals in metres)
    positions = {n: np.round(p, 6) for n, p in positions.items()}
    for _ in range(spec.n_dropouts):
        name = names[rng.integers(len(names))]
        length = int(rng.integers(4, 16))
        start = int(rng.integers(10, times.size - length - 10))
        positions[name][start:start + length] = np.nan

    obstacle = Obstacle("table", np.array([spec.table_depth, spec.table_width, spec.table_height]),
                        np.array([spec.table_depth / 2, 0.0, -spec.table_height / 2]), -spec.table_height)
    s = spec.segments
    return Demonstration(
        markers=MarkerData(times, positions, spec.rate_hz, "synthetic"),
        obstacle=obstacle, events=events, marker_offsets=dict(MARKER_OFFSETS), subject_height=spec.height,
        leg_length=s["thigh"] + s["shin"] + s["ankle"],
        meta={"generator": "toolbox.demo.synth", "seed": spec.seed, "noise_m": spec.noise_m})


def _moved(poses, k) -> set[str]:
    """Contact markers whose position changes between key poses k-1 and k (break + make)."""
    return {n for n in MARKER_OFFSETS if np.linalg.norm(poses[k][n] - poses[k - 1][n]) > 1e-6}


def _surface(part: str, stage: int) -> str:
    return "floor" if part.endswith("ankle") else "table"
