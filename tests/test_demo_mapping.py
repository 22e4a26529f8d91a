"""Marker mapping, side-file keys, obstacles in the side file, `climb demo map`, short recordings."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from toolbox.demo.c3d_io import write_c3d
from toolbox.demo.io import load_demonstration
from toolbox.demo.mapping import TOOLBOX_MARKERS, apply_mapping, side_file_skeleton, suggest_mapping
from toolbox.demo.model import ContactEvent, Demonstration, MarkerData, Obstacle
from toolbox.demo.stages import extract_stages
from toolbox.demo.synth import TRUE_STAGES, synthesize
from toolbox.demo.tagging import suggest_events
from toolbox.errors import DemonstrationError

MOCAP = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "mocap"

PIG = {"l_ankle": "LANK", "r_ankle": "RANK", "l_knee": "LKNE", "r_knee": "RKNE", "l_hip": "LASI", "r_hip": "RASI",
       "l_wrist": "LWRA", "r_wrist": "RWRA", "l_elbow": "LELB", "r_elbow": "RELB", "l_shoulder": "LSHO",
       "r_shoulder": "RSHO", "head": "LFHD"}


@pytest.fixture(scope="module")
def demo():
    return synthesize()


def test_suggest_common_conventions():
    m, conv = suggest_mapping([f"Sub01:{v}" for v in PIG.values()] + ["LWRB", "T10", "CLAV"])
    assert conv == "Plug-in Gait (Vicon)" and m == {k: f"Sub01:{v}" for k, v in PIG.items()}
    opti = ["Skel:LKneeOut", "Skel:RKneeOut", "Skel:LAnkleOut", "Skel:RAnkleOut", "Skel:LWristOut", "Skel:HeadTop",
            "Skel:WaistLFront"]
    m, conv = suggest_mapping(opti)
    assert conv == "OptiTrack Motive skeleton"
    assert m["l_knee"] == "Skel:LKneeOut" and m["head"] == "Skel:HeadTop" and m["l_hip"] == "Skel:WaistLFront"
    assert "r_wrist" not in m
    assert suggest_mapping(["foo", "bar"]) == ({}, "none")


def test_suggest_on_real_files():
    bvh = MOCAP / "cmu_01_03_climb_step_ladder.bvh"
    qtm = MOCAP / "c3d" / "ezc3d_qualisys.c3d"
    if not bvh.is_file() or not qtm.is_file():
        pytest.skip("../shared/data/mocap absent")
    text, m, conv = side_file_skeleton(bvh)
    assert conv == "CMU / BVH joints" and len(m) == len(TOOLBOX_MARKERS)
    assert m["l_knee"] == "LeftLeg" and m["r_wrist"] == "RightHand" and m["l_elbow"] == "LeftForeArm"
    side = yaml.safe_load(text)
    assert side["markers"] == m and side["up_axis"] == "y"
    assert side["units"] == pytest.approx(0.0254 / 0.45)  # the CMU skeleton's joint names
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, m, conv = side_file_skeleton(qtm)
    assert conv == "ISB anatomical (Qualisys)" and m["l_knee"] == "L_FLE" and m["r_ankle"] == "R_FAL"


def test_apply_mapping_and_errors():
    t = np.arange(3.0)
    m = MarkerData(t, {"LKNE": np.zeros((3, 3)), "RKNE": np.ones((3, 3)), "l_knee": np.full((3, 3), 2.0)}, 1.0, "r.c3d")
    with pytest.warns(UserWarning, match="r.c3d: marker 'l_knee' replaced by 'LKNE'"):
        out = apply_mapping(m, {"l_knee": "LKNE"}, "r.demo.yaml")
    assert out.names == ["l_knee", "RKNE"] and np.all(out.positions["l_knee"] == 0.0)
    with pytest.raises(DemonstrationError, match=r"r.demo.yaml: markers.l_knees: unknown body part \(did you mean 'l_knee'"):
        apply_mapping(m, {"l_knees": "LKNE"}, "r.demo.yaml")
    with pytest.raises(DemonstrationError, match=r"markers.l_knee: label 'LKNEE' is not in r.c3d \(did you mean 'LKNE'"):
        apply_mapping(m, {"l_knee": "LKNEE"}, "r.demo.yaml")
    with pytest.raises(DemonstrationError, match=r"markers.r_knee: label 'LKNE' is already mapped to 'l_knee'"):
        apply_mapping(m, {"l_knee": "LKNE", "r_knee": "LKNE"}, "r.demo.yaml")


def _renamed(demo: Demonstration) -> MarkerData:
    m = demo.markers
    return MarkerData(m.times, {PIG.get(n, n): p for n, p in m.positions.items()}, m.rate_hz)


def test_plug_in_gait_c3d_with_side_file_gives_the_true_stages(demo, tmp_path, capsys):
    """The synthetic climb under Plug-in Gait labels: `climb demo map` writes the mapping, the
    side file adds the obstacle and tags, and the stages come out as with the toolbox's names."""
    from toolbox.cli import main

    path = write_c3d(_renamed(demo), tmp_path / "pig.c3d")
    side = tmp_path / "pig.demo.yaml"
    assert main(["demo", "map", str(path), "--out", str(side)]) == 0
    assert "Plug-in Gait (Vicon) convention, 13 of 13 body parts found" in capsys.readouterr().out
    assert main(["demo", "map", str(path), "--out", str(side)]) == 2  # no overwrite without --force
    cfg = yaml.safe_load(side.read_text())
    assert cfg["markers"] == PIG
    cfg.update(obstacle=demo.obstacle.to_dict(), marker_offsets=demo.marker_offsets, obstacles=None,
               events=[{"time": e.time, "part": e.part, "kind": e.kind, "surface": e.surface} for e in demo.events])
    del cfg["obstacles"], cfg["floor_z"]
    side.write_text(yaml.safe_dump(cfg))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        loaded = load_demonstration(path)
    assert set(PIG) <= set(loaded.markers.names) and "LKNE" not in loaded.markers.names
    assert [set(s.contacts) for s in extract_stages(loaded)] == TRUE_STAGES
    # the snapshot skeleton is drawn from the mapped names
    assert main(["demo", "show", str(path), "--out", str(tmp_path / "f"), "--formats", "png"]) == 0
    assert (tmp_path / "f" / "demo_stages.png").stat().st_size > 5000


def test_side_file_keys_and_overrides(demo, tmp_path):
    path = write_c3d(_renamed(demo), tmp_path / "k.c3d")
    side = tmp_path / "k.demo.yaml"
    side.write_text("marker: {l_knee: LKNE}\n")
    with pytest.raises(DemonstrationError, match=r"k.demo.yaml: marker: unknown key \(did you mean 'markers'"):
        load_demonstration(path)
    side.write_text("tagging: {rest_sped: 0.1}\n")
    with pytest.raises(DemonstrationError, match=r"tagging.rest_sped: unknown option \(did you mean 'rest_speed'"):
        load_demonstration(path)
    side.write_text("up_axis: w\n")
    with pytest.raises(DemonstrationError, match=r"k.c3d: up_axis: expected an axis x, y or z"):
        load_demonstration(path)
    side.write_text("units: parsecs\n")
    with pytest.raises(DemonstrationError, match=r"units: unknown units 'parsecs'"):
        load_demonstration(path)
    side.write_text("marker_offsets: {l_knee: 0.03}\n")
    with pytest.raises(DemonstrationError, match=r"marker_offsets.l_knee: no marker 'l_knee' in the recording; "
                                                 r"map it with 'markers' or remove it"):
        load_demonstration(path)
    # the scenario's overrides replace side-file keys
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = load_demonstration(path, overrides={"markers": {"l_knee": "LKNE"}, "marker_offsets": {"l_knee": 0.03}})
    assert "l_knee" in d.markers.names
    with pytest.raises(DemonstrationError, match=r"overrides: markrs: unknown key \(did you mean 'markers'"):
        load_demonstration(path, overrides={"markrs": {}})


def test_obstacles_in_side_file(demo, tmp_path):
    path = write_c3d(demo.markers, tmp_path / "o.c3d")
    side = tmp_path / "o.demo.yaml"
    # the synthetic table in the world frame (its marker at x = 0, top at 0.65) plus a second box
    side.write_text(yaml.safe_dump({
        "floor_z": 0.0, "marker_offsets": demo.marker_offsets,
        "obstacles": [{"name": "table", "center": [0.4, 0.0, 0.325], "size": [0.8, 1.0, 0.65]},
                      {"name": "stool", "center": [-0.6, 0.8, 0.2], "size": [0.3, 0.3, 0.4]}],
        "events": [{"time": e.time, "part": e.part, "kind": e.kind, "surface": e.surface} for e in demo.events]}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = load_demonstration(path)
    assert d.obstacle.marker is None and [b.name for b in d.obstacle.boxes] == ["table", "stool"]
    assert set(d.obstacle.surfaces()) == {"table", "stool", "floor"}
    assert d.obstacle.surfaces()["stool"][0] == pytest.approx(0.4)
    ref_stages = extract_stages(demo)
    got = extract_stages(d)
    assert [s.contacts for s in got] == [s.contacts for s in ref_stages]
    origin = np.nanmedian(demo.obstacle_origin(), axis=0)  # the table marker, world frame
    for a, b in zip(got, ref_stages):
        for part in a.contacts:
            # same medians up to the gap filling (the synthetic demo is not gap-filled) [m]
            assert np.allclose(a.references[part] - origin, b.references[part], atol=1e-3), part
    r = suggest_events(d)
    assert {e.surface for e in r} <= {"table", "floor"}
    for bad, msg in [([{"name": "floor", "center": [0, 0, 0], "size": [1, 1, 1]}], r"obstacles\[0\].name: 'floor' is taken"),
                     ([{"name": "a", "center": [0, 0], "size": [1, 1, 1]}], r"obstacles\[0\].center: expected three numbers"),
                     ([{"name": "a", "center": [0, 0, 0], "size": [1, 0, 1]}], r"obstacles\[0\].size: expected positive"),
                     ({"name": "a"}, r"obstacles: expected a list")]:
        side.write_text(yaml.safe_dump({"obstacles": bad}))
        with pytest.raises(DemonstrationError, match=msg):
            load_demonstration(path)


@pytest.mark.parametrize("frames", [2, 3, 12, 23])
def test_tagging_short_recordings(frames):
    """Shorter than the 0.2 s velocity window (24 frames at 120 Hz): no crash, a resting marker
    on the floor is still tagged when the recording is long enough to hold min_rest_s."""
    t = np.arange(frames) / 120.0
    p = np.tile([0.0, 0.0, 0.068], (frames, 1))
    d = Demonstration(MarkerData(t, {"l_ankle": p}, 120.0, "short"), Obstacle(None), [], {"l_ankle": 0.068})
    events = suggest_events(d, min_rest_s=0.0)
    assert events == [ContactEvent(0.0, "l_ankle", "make", "floor")]
    with pytest.raises(DemonstrationError, match="short: marker_offsets: no body parts to tag"):
        suggest_events(Demonstration(d.markers, Obstacle(None), [], {}))
