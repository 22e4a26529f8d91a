"""Cut the first climb of CMU subject 01, trial 03 ("climb step ladder, hang on bar") from the
shared recording and write the committed excerpt, its side file and its tags:

    scenarios/demos/step_ladder_cmu.bvh        frames 270-929 of the original, every second (60 Hz)
    scenarios/demos/step_ladder_cmu.demo.yaml  mapping, axes, units, the ladder as boxes, offsets
    scenarios/demos/step_ladder_cmu.tags.yaml  contact tags suggested from the excerpt

Run from anywhere: ``python scenarios/demos/make_step_ladder_cmu.py``; it reads
``../shared/data/mocap/cmu_01_03_climb_step_ladder.bvh`` (relative to the repository) and
overwrites the three files. tests/test_step_ladder.py checks the committed files are what this
script writes.

The ladder was not recorded: its steps and the hand holds are measured from where the
demonstrator's feet and hands rest (:func:`measure_ladder`), so they are as good as the
recording's rests. Source: CMU Graphics Lab Motion Capture Database, mocap.cs.cmu.edu
("The data used in this project was obtained from mocap.cs.cmu.edu. The database was created
with funding from NSF EIA-0196217."), BVH conversion as shipped in the assimp repository
(test/models/BVH/01_03.bvh). CMU: free for use in research and commercial projects.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SOURCE = REPO.parent / "shared" / "data" / "mocap" / "cmu_01_03_climb_step_ladder.bvh"
NAME = "step_ladder_cmu"
FRAMES = slice(270, 930, 2)  # 2.25 s to 7.75 s of the original: walk-in to standing on the top step
UNITS = 0.0254 / 0.45  # metres per CMU unit (0.45 CMU units per inch)
MARKERS = {
    # the ball of the foot stands on the ladder's steps: the toe-base joint is the foot's contact point
    "l_ankle": "LeftToeBase", "r_ankle": "RightToeBase",
    "l_knee": "LeftLeg", "r_knee": "RightLeg", "l_hip": "LeftUpLeg", "r_hip": "RightUpLeg",
    "l_wrist": "LeftHand", "r_wrist": "RightHand", "l_elbow": "LeftForeArm", "r_elbow": "RightForeArm",
    "l_shoulder": "LeftArm", "r_shoulder": "RightArm", "head": "Head",
}
TAGGING = {"rest_speed": 0.25, "height_tol": 0.04, "min_rest_s": 0.25, "window_s": 0.2, "bridge_s": 0.2,
           "parts": ["l_ankle", "r_ankle", "l_wrist", "r_wrist"]}
HAND_OFFSET = 0.04  # wrist joint above the top of the rail it grips [m] (assumed)
# [m]: a step ladder's treads are about 0.14 m deep; a hold is sized so that COMAN's palm
# (0.08 x 0.06 m) fits on it once scaled (x 0.59), with the planner's 0.01 m margin
STEP_DEPTH, STEP_THICKNESS, HOLD_SIZE = 0.14, 0.03, 0.2
ATTRIBUTION = ("CMU Graphics Lab Motion Capture Database, subject 01, trial 03 'climb step ladder, hang on bar' "
               "(mocap.cs.cmu.edu; the database was created with funding from NSF EIA-0196217); BVH conversion "
               "from the assimp repository, test/models/BVH/01_03.bvh. Excerpt: the first climb.")


def _rests(p: np.ndarray, t: np.ndarray, speed: float, min_s: float, half: int = 6) -> list[tuple[int, int]]:
    v = np.full(len(t), np.inf)
    v[half:-half] = np.linalg.norm(p[2 * half:] - p[:-2 * half], axis=1) / (t[2 * half:] - t[:-2 * half])
    idx = np.flatnonzero(v < speed)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if idx.size else []
    return [(int(r[0]), int(r[-1])) for r in runs if r.size and t[r[-1]] - t[r[0]] >= min_s]


def measure_ladder(markers) -> tuple[float, list[dict], list[dict]]:
    """(toe height above the floor [m], step boxes, hold boxes) from the rests of feet and hands:
    a foot resting above the floor level stands on a step (one per height level, 0.1 m apart;
    every step spans the feet's lateral range on all steps, plus 0.15 m each side);
    a hand resting grips a hold (one per hand and height level, at the median of its rests)."""
    t = markers.times
    feet = []
    for part in ("l_ankle", "r_ankle"):
        p = markers.positions[part]
        feet += [np.median(p[a:b + 1], axis=0) for a, b in _rests(p, t, 0.1, 0.25)]
    feet = np.array(feet)
    toe = float(np.min(feet[:, 2]))  # the floor rest (floor at z = 0)
    levels: list[list[np.ndarray]] = []
    for f in sorted(feet, key=lambda f: f[2]):
        if f[2] - toe < 0.1:
            continue
        if levels and f[2] - levels[-1][0][2] < 0.1:
            levels[-1].append(f)
        else:
            levels.append([f])
    steps = []
    on_steps = np.array([f for lv in levels for f in lv])
    y0, y1 = float(on_steps[:, 1].min()) - 0.15, float(on_steps[:, 1].max()) + 0.15  # every step: the feet's span
    for k, lv in enumerate(levels, 1):
        lv = np.array(lv)
        top = float(np.median(lv[:, 2])) - toe
        steps.append({"name": f"step{k}", "center": [round(float(np.median(lv[:, 0])), 3), round(0.5 * (y0 + y1), 3),
                                                      round(top - STEP_THICKNESS / 2, 3)],
                      "size": [STEP_DEPTH, round(y1 - y0, 3), STEP_THICKNESS]})
    holds = []
    for part, side in (("r_wrist", "r"), ("l_wrist", "l")):
        p = markers.positions[part]
        clusters: list[list[np.ndarray]] = []
        for a, b in _rests(p, t, TAGGING["rest_speed"], 0.25):
            h = np.median(p[a:b + 1], axis=0)
            near = [c for c in clusters if abs(h[2] - np.median([g[2] for g in c])) < 0.08]
            if near:
                near[0].append(h)
            else:
                clusters.append([h])
        found = [np.median(np.array(c), axis=0) for c in clusters]
        for k, h in enumerate(sorted(found, key=lambda h: h[2]), 1):
            holds.append({"name": f"{side}_hold{k}", "center": [round(float(h[0]), 3), round(float(h[1]), 3),
                                                                round(float(h[2]) - HAND_OFFSET - STEP_THICKNESS / 2, 3)],
                          "size": [HOLD_SIZE, HOLD_SIZE, STEP_THICKNESS]})
    return toe, steps, holds


def main() -> int:
    sys.path.insert(0, str(REPO))
    from toolbox.demo.bvh import parse_bvh, write_bvh
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.tagging import suggest_events, write_events_yaml

    if not SOURCE.is_file():
        print(f"{SOURCE} not found: the excerpt is cut from the shared CMU recording", file=sys.stderr)
        return 2
    motion = parse_bvh(SOURCE)
    bvh = write_bvh(motion, HERE / f"{NAME}.bvh", FRAMES)
    side_path = HERE / f"{NAME}.demo.yaml"
    base = {"source": f"{SOURCE.name}, frames {FRAMES.start}-{FRAMES.stop - 1} every {FRAMES.step}",
            "attribution": ATTRIBUTION, "license": "CMU: free for use in research and commercial projects",
            "markers": MARKERS, "units": round(UNITS, 9), "up_axis": "y", "forward_axis": "x"}
    side_path.write_text(yaml.safe_dump(base, sort_keys=False))
    demo = load_demonstration(bvh)
    toe, steps, holds = measure_ladder(demo.markers)
    hips = 0.5 * (demo.markers.positions["l_hip"][:, 2] + demo.markers.positions["r_hip"][:, 2])
    side = dict(base, floor_z=0.0, obstacles=steps + holds,
                marker_offsets={"l_ankle": round(toe, 3), "r_ankle": round(toe, 3),
                                "l_wrist": HAND_OFFSET, "r_wrist": HAND_OFFSET},
                subject_height=round(float(np.median(demo.markers.positions["Head_End"][:12, 2])) + 0.03, 2),
                leg_length=round(float(np.median(hips[:12])), 3), tagging=TAGGING, events=f"{NAME}.tags.yaml")
    header = ("# Written by make_step_ladder_cmu.py (do not edit by hand; edit the script and re-run).\n"
              "# The ladder (steps, hand holds) is measured from where the feet and hands rest.\n")
    side_path.write_text(header + yaml.safe_dump({k: v for k, v in side.items() if k != "events"}, sort_keys=False))
    demo = load_demonstration(bvh)
    events = suggest_events(demo, **TAGGING)
    write_events_yaml(events, HERE / f"{NAME}.tags.yaml")
    side_path.write_text(header + yaml.safe_dump(side, sort_keys=False))
    for p in (bvh, side_path, HERE / f"{NAME}.tags.yaml"):
        print(f"wrote {p} ({p.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
