"""The real climb: the committed excerpt of CMU 01_03 (step ladder), its side file and tags, the
stages they give, and their retargeting to COMAN on the scaled ladder."""
from __future__ import annotations

import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest
import yaml

from toolbox.demo.io import load_demonstration
from toolbox.demo.stages import extract_stages
from toolbox.demo.tagging import read_events_yaml, suggest_events

from conftest import REPO

DEMOS = REPO / "scenarios" / "demos"
EXCERPT = DEMOS / "step_ladder_cmu.bvh"
SHARED = REPO / ".." / "shared" / "data" / "mocap" / "cmu_01_03_climb_step_ladder.bvh"


@pytest.fixture(scope="module")
def ladder():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the excerpt loads without a warning: no gaps, units and axes given
        return load_demonstration(EXCERPT)


def test_excerpt_is_what_the_script_writes(tmp_path):
    """Re-run the committed script on a copy of scenarios/demos and compare byte for byte."""
    if not SHARED.is_file():
        pytest.skip(f"{SHARED} not found (../shared absent): the excerpt cannot be regenerated")
    work = tmp_path / "repo"
    (work / "scenarios" / "demos").mkdir(parents=True)
    shutil.copy(DEMOS / "make_step_ladder_cmu.py", work / "scenarios" / "demos")
    shutil.copytree(REPO / "toolbox", work / "toolbox")
    (tmp_path / "shared" / "data" / "mocap").mkdir(parents=True)
    (tmp_path / "shared" / "data" / "mocap" / SHARED.name).symlink_to(SHARED.resolve())
    r = subprocess.run([sys.executable, str(work / "scenarios" / "demos" / "make_step_ladder_cmu.py")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    for name in ("step_ladder_cmu.bvh", "step_ladder_cmu.demo.yaml", "step_ladder_cmu.tags.yaml"):
        assert (work / "scenarios" / "demos" / name).read_bytes() == (DEMOS / name).read_bytes(), name


def test_excerpt_frames_are_the_original_frames():
    if not SHARED.is_file():
        pytest.skip(f"{SHARED} not found (../shared absent)")
    from toolbox.demo.bvh import parse_bvh

    full, cut = parse_bvh(SHARED), parse_bvh(EXCERPT)
    assert cut.values.shape == (330, full.values.shape[1]) and cut.rate_hz == 60.0
    assert np.abs(cut.values - full.values[270:930:2]).max() <= 5e-5


def test_side_file_attribution_and_ladder(ladder):
    side = yaml.safe_load((DEMOS / "step_ladder_cmu.demo.yaml").read_text())
    assert "mocap.cs.cmu.edu" in side["attribution"] and "CMU" in side["license"]
    m = ladder.markers
    assert m.times.size == 330 and m.rate_hz == 60.0
    assert {"l_ankle", "r_ankle", "l_knee", "r_knee", "l_wrist", "r_wrist", "l_elbow", "r_elbow"} <= set(m.names)
    # standing hip height about 1.0 m (README: 0.0254/0.45 m per unit)
    assert np.median(m.positions["Hips"][:12, 2]) == pytest.approx(1.0, abs=0.03)
    boxes = {b.name: b for b in ladder.obstacle.boxes}
    assert sorted(boxes) == ["l_hold1", "l_hold2", "r_hold1", "r_hold2", "step1", "step2", "step3"]
    # README: the feet (toe base) rest at 0.06 m on the floor, 0.33, 0.58, 0.82 m on the steps
    toe = ladder.marker_offsets["l_ankle"]
    assert toe == pytest.approx(0.06, abs=0.01)
    for name, level in (("step1", 0.33), ("step2", 0.58), ("step3", 0.82)):
        assert boxes[name].top_z + toe == pytest.approx(level, abs=0.03), name
    # README: hands hold at about 0.96-1.50 m
    for name in ("l_hold1", "l_hold2", "r_hold1", "r_hold2"):
        assert 0.9 <= boxes[name].top_z + ladder.marker_offsets["l_wrist"] <= 1.55, name
    # the ladder rises forward (+x): each step further than the one below
    assert boxes["step1"].offset[0] < boxes["step2"].offset[0] < boxes["step3"].offset[0]


def test_tags_and_stages_climb_three_steps(ladder):
    committed = read_events_yaml(DEMOS / "step_ladder_cmu.tags.yaml")
    assert ladder.events == committed
    assert suggest_events(ladder, **ladder.meta["tagging"]) == committed  # the tags are the suggestion, unedited
    stages = extract_stages(ladder)
    assert len(stages) == 8
    feet = [tuple(sorted({st.surfaces[p] for p in st.contacts if p.endswith("ankle")})) for st in stages]
    assert feet[0] == ("floor",) and feet[-1] == ("step3",)
    reached = [max(int(s[-1]) if s.startswith("step") else 0 for s in f) for f in feet]
    assert reached == sorted(reached) and reached[-1] == 3  # the feet only go up, to the top step
    assert {p for st in stages for p in st.contacts} == {"l_ankle", "r_ankle", "l_wrist", "r_wrist"}
    assert set(stages[-1].contacts) == {"l_ankle", "r_ankle", "l_wrist", "r_wrist"}


def test_retargeted_to_coman_on_the_scaled_ladder(ladder, robot):
    from toolbox.demo.retarget import retarget, robot_scale, scaled_boxes
    from toolbox.scene.environment import Environment

    scale = robot_scale(ladder, robot)
    assert scale.sagittal == pytest.approx(0.5172 / ladder.leg_length, rel=1e-3)
    boxes = scaled_boxes(ladder, scale, front_x=0.25, friction=0.8)
    by = {b.name: b for b in boxes}
    assert by["step1"].lower[0] == pytest.approx(0.25) and by["step1"].center[1] == pytest.approx(0.0)
    assert by["step3"].upper[2] == pytest.approx(scale.sagittal * ladder.obstacle.surfaces()["step3"][0])
    env = Environment(0.0, 0.8, boxes)
    specs = retarget(ladder, extract_stages(ladder), robot, env)
    assert len(specs) == 8
    for spec in specs:
        for c in spec.contacts:
            surf = env.surface(c.surface)
            u, v, h = surf.local(c.reference)
            assert abs(h) < 0.02, (spec.index, c.site, h)
            assert abs(u) <= surf.half_extent[0] + 0.02 and abs(v) <= surf.half_extent[1] + 0.02, (spec.index, c.site)
        hint = spec.meta["base_hint"]["position"]
        assert 0.0 < hint[0] < 0.6 and 0.4 < hint[2] < 1.1, (spec.index, hint)  # the pelvis near the ladder


def test_treads_deepened_for_the_robot_sole(ladder, robot):
    """Scaled by leg length the ladder's treads are 0.083 m deep, less than COMAN's 0.2 m sole;
    min_depth deepens them and stretches the layout so that nothing overlaps that did not."""
    from toolbox.demo.retarget import retarget, robot_scale, scaled_boxes
    from toolbox.scene.environment import Environment
    from toolbox.errors import DemonstrationError

    scale = robot_scale(ladder, robot)
    plain = {b.name: b for b in scaled_boxes(ladder, scale, 0.25)}
    assert plain["step1"].size[0] == pytest.approx(0.14 * scale.sagittal) and plain["step1"].size[0] < 0.2
    deep = {b.name: b for b in scaled_boxes(ladder, scale, 0.25, min_depth={"step1": 0.26, "step2": 0.26,
                                                                             "step3": 0.26})}
    steps = [deep[f"step{k}"] for k in (1, 2, 3)]
    assert [b.size[0] for b in steps] == pytest.approx([0.26] * 3)
    assert steps[0].lower[0] == pytest.approx(0.25)
    for a, b in zip(steps, steps[1:]):  # the original gaps (or overlaps) between treads are kept
        gap = b.lower[0] - a.upper[0]
        assert gap == pytest.approx(plain[b.name].lower[0] - plain[a.name].upper[0], abs=1e-9)
    for k in (1, 2, 3):  # heights and widths unchanged
        assert deep[f"step{k}"].upper[2] == pytest.approx(plain[f"step{k}"].upper[2])
    holds = sorted(n for n in deep if "hold" in n)
    assert all(deep[n].center[0] > plain[n].center[0] for n in holds)  # moved forward with the treads
    assert all(np.allclose(deep[n].size, plain[n].size) for n in holds)
    env = Environment(0.0, 0.8, list(deep.values()))
    for spec in retarget(ladder, extract_stages(ladder), robot, env):
        for c in spec.contacts:
            u, v, h = env.surface(c.surface).local(c.reference)
            assert abs(h) < 0.02 and abs(u) <= env.surface(c.surface).half_extent[0] + 0.02, (spec.index, c.site)
    with pytest.raises(DemonstrationError, match=r"min_depth.stepp1: no box named 'stepp1'; boxes: step1"):
        scaled_boxes(ladder, scale, 0.25, min_depth={"stepp1": 0.26})


def test_mcap_keeps_the_ladder_and_the_attribution(ladder, tmp_path):
    from toolbox.demo.mcap_log import read_demo_mcap, write_demo_mcap

    write_demo_mcap(ladder, tmp_path / "l.mcap", extract_stages(ladder))
    back = read_demo_mcap(tmp_path / "l.mcap")
    assert back.obstacle.to_dict() == ladder.obstacle.to_dict() and back.obstacle.marker is None
    assert [s.contacts for s in extract_stages(back)] == [s.contacts for s in extract_stages(ladder)]
    assert "mocap.cs.cmu.edu" in back.meta["attribution"]
