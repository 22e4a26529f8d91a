"""Skeleton conventions and inferred units and axes, on small BVH files generated here with the
hierarchy, joint names, units and up axis each exporter writes (Character Creator / iClone,
Mixamo, SMPL / AMASS, Xsens MVN, Unreal mannequin, Rokoko), a C3D in mm with Z up and no
POINT:UNITS / Y_SCREEN, and the CMU excerpt. No side file: `climb demo map` must find >= 11 of the
13 body parts and import must give a human-scale skeleton in the toolbox's frame."""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from toolbox.demo.axes import axes_matrix
from toolbox.demo.conventions import TOOLBOX_MARKERS, suggest_mapping
from toolbox.demo.io import load_demonstration

REPO = Path(__file__).resolve().parents[1]
HEIGHT = 1.75  # the generated subject's standing height [m]: head end site above the toe end site


@dataclass
class Rig:
    """One exporter's skeleton: joint names ({S} L/R, {s} l/r, {Side} Left/Right, {side}
    left/right), the file's units [m per unit] and axes, and the expected mapping's joints."""

    convention: str
    root: str
    spine: list
    neck: list
    head: str
    side: dict  # clavicle (or None), shoulder, elbow, wrist, hand (joint or None), hip, knee, ankle, toe, toe_end
    units: float
    unit_name: str
    up: str
    forward: str
    pre_root: str | None = None  # a joint at the floor above the hips (CC_Base_BoneRoot, Unreal's root)
    pelvis: str | None = None  # the legs' parent below the hips (CC_Base_Pelvis)
    head_end: str | None = None  # a head-top joint (Mixamo's HeadTop_End)


RIGS = {
    "cc": Rig("Character Creator / iClone", "CC_Base_Hip", ["CC_Base_Waist", "CC_Base_Spine01", "CC_Base_Spine02"],
              ["CC_Base_NeckTwist01", "CC_Base_NeckTwist02"], "CC_Base_Head",
              dict(clavicle="CC_Base_{S}_Clavicle", shoulder="CC_Base_{S}_Upperarm", elbow="CC_Base_{S}_Forearm",
                   wrist="CC_Base_{S}_Hand", hand=None, hip="CC_Base_{S}_Thigh", knee="CC_Base_{S}_Calf",
                   ankle="CC_Base_{S}_Foot", toe="CC_Base_{S}_ToeBase", toe_end=None),
              0.01, "cm", "y", "z", pre_root="CC_Base_BoneRoot", pelvis="CC_Base_Pelvis"),
    "mixamo": Rig("Mixamo", "mixamorig:Hips", ["mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2"],
                  ["mixamorig:Neck"], "mixamorig:Head",
                  dict(clavicle="mixamorig:{Side}Shoulder", shoulder="mixamorig:{Side}Arm",
                       elbow="mixamorig:{Side}ForeArm", wrist="mixamorig:{Side}Hand", hand=None,
                       hip="mixamorig:{Side}UpLeg", knee="mixamorig:{Side}Leg", ankle="mixamorig:{Side}Foot",
                       toe="mixamorig:{Side}ToeBase", toe_end="mixamorig:{Side}Toe_End"),
                  0.01, "cm", "y", "z", head_end="mixamorig:HeadTop_End"),
    "smpl": Rig("SMPL / AMASS", "pelvis", ["spine1", "spine2", "spine3"], ["neck"], "head",
                dict(clavicle="{side}_collar", shoulder="{side}_shoulder", elbow="{side}_elbow", wrist="{side}_wrist",
                     hand="{side}_hand", hip="{side}_hip", knee="{side}_knee", ankle="{side}_ankle", toe="{side}_foot",
                     toe_end=None),
                1.0, "m", "z", "-y"),
    "xsens": Rig("Xsens MVN", "Pelvis", ["L5", "L3", "T12", "T8"], ["Neck"], "Head",
                 dict(clavicle="{Side}Shoulder", shoulder="{Side}UpperArm", elbow="{Side}ForeArm", wrist="{Side}Hand",
                      hand=None, hip="{Side}UpperLeg", knee="{Side}LowerLeg", ankle="{Side}Foot", toe="{Side}Toe",
                      toe_end=None),
                 0.01, "cm", "y", "x"),
    "unreal": Rig("Unreal mannequin", "pelvis", ["spine_01", "spine_02", "spine_03"], ["neck_01"], "head",
                  dict(clavicle="clavicle_{s}", shoulder="upperarm_{s}", elbow="lowerarm_{s}", wrist="hand_{s}",
                       hand=None, hip="thigh_{s}", knee="calf_{s}", ankle="foot_{s}", toe="ball_{s}", toe_end=None),
                  0.01, "cm", "z", "y", pre_root="root"),
    "rokoko": Rig("Rokoko", "Hips", ["Spine1", "Spine2", "Spine3", "Spine4"], ["Neck"], "Head",
                  dict(clavicle="{Side}Shoulder", shoulder="{Side}Arm", elbow="{Side}ForeArm", wrist="{Side}Hand",
                       hand=None, hip="{Side}Thigh", knee="{Side}Shin", ankle="{Side}Foot", toe="{Side}Toe",
                       toe_end=None),
                  0.01, "cm", "y", "-z"),
}


def _name(pattern: str, side: str) -> str:
    S = "L" if side == "l" else "R"
    Side = "Left" if side == "l" else "Right"
    return pattern.format(S=S, s=side, Side=Side, side=Side.lower())


def _joints(rig: Rig) -> list[tuple[str, str | None, np.ndarray, bool]]:
    """(name, parent, offset in the toolbox's frame [m], end site) in hierarchy order: hips at
    0.95 m, chest top 1.40, neck 1.50, head 1.58, head top 1.75; shoulders 1.45 m at 0.18 m to
    each side, elbows 1.16, wrists 0.91; hips 0.92 m at 0.09 m, knees 0.49, ankles 0.06, toes
    0.01 m and their end 0 (the floor)."""
    v = lambda x, y, z: np.array([x, y, z], float)  # noqa: E731
    out = []
    if rig.pre_root:
        out.append((rig.pre_root, None, v(0, 0, 0), False))
        out.append((rig.root, rig.pre_root, v(0, 0, 0.95), False))
    else:
        out.append((rig.root, None, v(0, 0, 0), False))
    legs_parent = rig.root
    if rig.pelvis:
        out.append((rig.pelvis, rig.root, v(0, 0, 0), False))
        legs_parent = rig.pelvis
    parent = rig.root
    for name in rig.spine:
        out.append((name, parent, v(0, 0, 0.45 / len(rig.spine)), False))
        parent = name
    chest = parent
    for name in rig.neck:
        out.append((name, parent, v(0, 0, 0.10 / len(rig.neck)), False))
        parent = name
    out.append((rig.head, parent, v(0, 0, 0.08), False))
    if rig.head_end:
        out += [(rig.head_end, rig.head, v(0, 0, 0.17), False), (rig.head_end + "_End", rig.head_end, v(0, 0, 0), True)]
    else:
        out.append((rig.head + "_End", rig.head, v(0, 0, 0.17), True))
    for s, sign in (("l", 1.0), ("r", -1.0)):
        n = {k: (_name(p, s) if p else None) for k, p in rig.side.items()}
        parent = chest
        if n["clavicle"]:
            out.append((n["clavicle"], chest, v(0, sign * 0.03, 0.05), False))
            out.append((n["shoulder"], n["clavicle"], v(0, sign * 0.15, 0), False))
        else:
            out.append((n["shoulder"], chest, v(0, sign * 0.18, 0.05), False))
        out += [(n["elbow"], n["shoulder"], v(0, 0, -0.29), False), (n["wrist"], n["elbow"], v(0, 0, -0.25), False)]
        last = n["wrist"]
        if n["hand"]:
            out.append((n["hand"], n["wrist"], v(0, 0, -0.08), False))
            last = n["hand"]
        out.append((last + "_End", last, v(0, 0, -0.04), True))
        out += [(n["hip"], legs_parent, v(0, sign * 0.09, -0.03), False), (n["knee"], n["hip"], v(0, 0, -0.43), False),
                (n["ankle"], n["knee"], v(0, 0, -0.43), False), (n["toe"], n["ankle"], v(0.12, 0, -0.05), False)]
        last = n["toe"]
        if n["toe_end"]:
            out.append((n["toe_end"], n["toe"], v(0.04, 0, -0.01), False))
            last = n["toe_end"]
        out.append((last + "_End", last, v(0.01, 0, 0.0) if n["toe_end"] else v(0.05, 0, -0.01), True))
    return out


def _bvh_text(rig: Rig, travel: float = 1.2, frames: int = 60) -> str:
    """The rig in the file's units and axes: every joint ZXY rotation channels (zero), the
    first joint also position channels: it walks ``travel`` [m] forward with a 2 cm bob."""
    R = axes_matrix(rig.up, rig.forward)  # toolbox = R @ file, so file = R.T @ toolbox
    joints = _joints(rig)
    children: dict = {}
    for name, parent, _, _ in joints:
        children.setdefault(parent, []).append(name)
    info = {name: (off, end) for name, _, off, end in joints}
    lines = ["HIERARCHY"]

    def emit(name: str, depth: int, root: bool):
        off, end = info[name]
        pad = "\t" * depth
        f = R.T @ off / rig.units
        if end:
            lines.extend([f"{pad}End Site", f"{pad}{{", f"{pad}\tOFFSET {f[0]:.6f} {f[1]:.6f} {f[2]:.6f}", f"{pad}}}"])
            return
        lines.extend([f"{pad}{'ROOT' if root else 'JOINT'} {name}", f"{pad}{{",
                      f"{pad}\tOFFSET {f[0]:.6f} {f[1]:.6f} {f[2]:.6f}",
                      f"{pad}\tCHANNELS {6 if root else 3} " + ("Xposition Yposition Zposition " if root else "")
                      + "Zrotation Xrotation Yrotation"])
        for child in children.get(name, []):
            emit(child, depth + 1, False)
        lines.append(f"{pad}}}")

    emit(joints[0][0], 0, True)
    n_rot = 3 * sum(1 for _, _, _, end in joints if not end)
    lines += ["MOTION", f"Frames: {frames}", "Frame Time: 0.0333333"]
    rest_z = 0.0 if rig.pre_root else 0.95
    for k in range(frames):
        p = R.T @ np.array([travel * k / (frames - 1), 0.0, rest_z + 0.02 * np.sin(k / 5.0)]) / rig.units
        lines.append(" ".join(f"{x:.6f}" for x in p) + " " + " ".join(["0"] * n_rot))
    return "\n".join(lines) + "\n"


def _load(path):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        demo = load_demonstration(path)
    return demo, [str(x.message) for x in w]


@pytest.mark.parametrize("key", sorted(RIGS))
def test_convention_maps_and_imports_human_scale(key, tmp_path, capsys):
    from toolbox.cli import main

    rig = RIGS[key]
    path = tmp_path / f"{key}.bvh"
    path.write_text(_bvh_text(rig))
    assert not (tmp_path / f"{key}.demo.yaml").exists()
    # climb demo map: the convention and all 13 body parts (>= 11 required), the right joints
    assert main(["demo", "map", str(path), "--out", str(tmp_path / "side.yaml")]) == 0
    assert f"{rig.convention} convention, 13 of 13 body parts found" in capsys.readouterr().out
    demo, msgs = _load(path)
    mapping, conv = suggest_mapping(demo.markers.names)
    assert conv == rig.convention and len(mapping) >= 11 and set(mapping) == set(TOOLBOX_MARKERS)
    for part, role in (("l_ankle", "ankle"), ("r_knee", "knee"), ("l_hip", "hip"), ("r_wrist", "wrist"),
                       ("l_elbow", "elbow"), ("r_shoulder", "shoulder")):
        assert mapping[part] == _name(rig.side[role], part[0]), part
    assert mapping["head"] == rig.head
    # import without a side file: units and axes inferred, said in one warning with the keys
    inferred = [s for s in msgs if "inferred" in s]
    assert len(inferred) == 1, msgs
    up, fwd = (a if a[0] in "+-" else "+" + a for a in (rig.up, rig.forward))
    for phrase in (f"units {rig.unit_name} (the skeleton is then 1.75 m tall", f"up axis {up}", f"forward axis {fwd}",
                   "the direction of travel", "Set units, up_axis, forward_axis in the side file"):
        assert phrase in inferred[0], (phrase, inferred[0])
    # a human-scale skeleton in the toolbox's frame (x forward, y left, z up, metres)
    pos = demo.markers.positions
    lab = lambda part: mapping[part]  # noqa: E731
    tops = [p[:, 2] for n, p in pos.items() if "head" in n.lower()]
    lows = np.min([p[:, 2] for p in pos.values()], axis=0)
    height = np.max(tops, axis=0) - lows
    assert 1.4 <= np.median(height) <= 2.1 and np.allclose(height, HEIGHT, atol=1e-4)
    assert pos[lab("l_ankle")][0] == pytest.approx([0.0, 0.09, 0.06], abs=1e-4)  # left is +y
    assert pos[lab("r_wrist")][0] == pytest.approx([0.0, -0.18, 0.91], abs=1e-4)
    assert pos[lab("head")][-1, 0] - pos[lab("head")][0, 0] == pytest.approx(1.2, abs=1e-4)  # walked forward
    # the side file `climb demo map` wrote states what import inferred, and loads silently
    import yaml

    side = yaml.safe_load((tmp_path / "side.yaml").read_text())
    assert side["units"] == pytest.approx(rig.units) and side["up_axis"] == rig.up
    assert side["forward_axis"] == rig.forward


def test_facing_gives_forward_without_travel(tmp_path):
    """Standing still (no travel): the forward axis is the direction the subject faces."""
    rig = RIGS["xsens"]
    path = tmp_path / "still.bvh"
    path.write_text(_bvh_text(rig, travel=0.0))
    demo, msgs = _load(path)
    inferred = next(s for s in msgs if "inferred" in s)
    assert "forward axis +x (the direction the subject faces; little travel)" in inferred
    assert demo.markers.positions["LeftFoot"][0] == pytest.approx([0.0, 0.09, 0.06], abs=1e-4)


def test_side_file_keys_override_inference(tmp_path):
    rig = RIGS["cc"]
    path = tmp_path / "cc.bvh"
    path.write_text(_bvh_text(rig))
    (tmp_path / "cc.demo.yaml").write_text("units: cm\nup_axis: y\nforward_axis: z\n")
    demo, msgs = _load(path)
    assert not [s for s in msgs if "inferred" in s or "assuming" in s], msgs
    assert demo.markers.positions["CC_Base_L_Foot"][0] == pytest.approx([0.0, 0.09, 0.06], abs=1e-4)
    # a wrong override is used as given (here: metres make a 175 m skeleton) and not re-inferred
    (tmp_path / "cc.demo.yaml").write_text("units: m\n")
    demo, msgs = _load(path)
    assert demo.markers.positions["CC_Base_Head_End"][0, 2] == pytest.approx(175.0, abs=0.01)
    assert any("inferred up axis +y" in s and "forward axis +z" in s and "units" not in s.split(";")[0]
               for s in msgs), msgs


def test_cc_in_centimetres_was_metres_before(tmp_path, capsys):
    """The issue's case: a CC BVH in cm, Y up, used to be read as a 175 m skeleton."""
    from toolbox.cli import main
    from toolbox.demo.mcap_log import read_demo_mcap

    path = tmp_path / "cc.bvh"
    path.write_text(_bvh_text(RIGS["cc"]))
    demo, msgs = _load(path)
    assert not any("assuming metres" in s for s in msgs)
    assert demo.markers.positions["CC_Base_Head_End"][0, 2] == pytest.approx(HEIGHT, abs=1e-4)
    with pytest.warns(UserWarning, match=r"cc.bvh: the recording does not state units.*units cm"):
        assert main(["demo", "import", str(path), "--out", str(tmp_path / "cc.mcap")]) == 0
    back = read_demo_mcap(tmp_path / "cc.mcap").markers
    assert np.nanmax(back.positions["CC_Base_Head_End"][:, 2]) == pytest.approx(HEIGHT + 0.02, abs=1e-3)


def test_smpl_short_names_and_other_conventions():
    """The short SMPL names of BVH converters (L_Hip, ...), and signature labels breaking ties
    between conventions that map as many parts (Xsens' and Rokoko's names are also in the CMU list)."""
    smpl = ["Pelvis", "L_Hip", "R_Hip", "Spine1", "L_Knee", "R_Knee", "Spine2", "L_Ankle", "R_Ankle", "Spine3",
            "L_Foot", "R_Foot", "Neck", "L_Collar", "R_Collar", "Head", "L_Shoulder", "R_Shoulder", "L_Elbow",
            "R_Elbow", "L_Wrist", "R_Wrist", "L_Hand", "R_Hand"]
    m, conv = suggest_mapping(smpl)
    assert conv == "SMPL / AMASS" and len(m) == 13 and m["l_ankle"] == "L_Ankle" and m["r_shoulder"] == "R_Shoulder"
    m, conv = suggest_mapping([n.replace("mixamorig:", "mixamorig1:") for n in
                               ["mixamorig:Hips", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot",
                                "mixamorig:Head", "mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:LeftHand"]])
    assert conv == "Mixamo" and m["l_knee"] == "mixamorig1:LeftLeg" and len(m) == 7
    # the toolbox's own names stay the toolbox convention (SMPL's short form matches them too)
    m, conv = suggest_mapping(list(TOOLBOX_MARKERS))
    assert conv == "toolbox" and len(m) == 13


def _synth_c3d(tmp_path, with_units: bool) -> tuple[Path, object]:
    """The synthetic climb written with ezc3d in mm, the file's Z up and its +Y forward, with no
    POINT:UNITS / Y_SCREEN / X_SCREEN (file (X, Y, Z) = toolbox (-y, x, z))."""
    import ezc3d

    from toolbox.demo.synth import synthesize

    demo = synthesize()
    m = demo.markers
    names = [n for n in m.names if n != "table"]
    pts = np.ones((4, len(names), m.times.size))
    for i, n in enumerate(names):
        p = m.positions[n]
        pts[:3, i, :] = np.column_stack([-p[:, 1], p[:, 0], p[:, 2]]).T * 1000.0
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [m.rate_hz]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c["data"]["points"] = pts
    if with_units:
        c.add_parameter("POINT", "UNITS", ["mm"])
    path = tmp_path / "synth_mm.c3d"
    c.write(str(path))
    return path, m


def test_c3d_in_mm_z_up_without_units_or_axes(tmp_path):
    from toolbox.demo.c3d_io import read_c3d

    path, truth = _synth_c3d(tmp_path, with_units=False)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        m = read_c3d(path)
    msgs = [str(x.message) for x in w]
    inferred = [s for s in msgs if "inferred" in s]
    assert len(inferred) == 1 and not any("assuming" in s for s in msgs), msgs
    for phrase in ("units mm (the skeleton is then", "up axis +z", "forward axis +y (",
                   "Set units, up_axis, forward_axis in the side file"):
        assert phrase in inferred[0], (phrase, inferred[0])
    h = float(inferred[0].split("the skeleton is then ")[1].split(" m tall")[0])
    assert 1.4 <= h <= 2.1  # the synthetic subject is 1.75 m tall
    for name in ("l_ankle", "r_wrist", "head"):
        ok = ~np.isnan(truth.positions[name]).any(axis=1)
        assert np.allclose(m.positions[name][ok], truth.positions[name][ok], atol=1e-5), name
    # POINT:UNITS present: only the axes are inferred
    path, _ = _synth_c3d(tmp_path, with_units=True)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        read_c3d(path)
    inferred = [str(x.message) for x in w if "inferred" in str(x.message)]
    assert len(inferred) == 1 and "does not state up_axis, forward_axis;" in inferred[0]
    assert "units mm" not in inferred[0]


def test_cmu_excerpt_inferred_as_its_side_file_states(tmp_path):
    """scenarios/demos/step_ladder_cmu.bvh without its side file: CMU units, Y up, forward +X
    (the climbing direction), the same positions as with the side file."""
    import shutil

    from toolbox.demo.bvh import read_bvh

    src = REPO / "scenarios" / "demos" / "step_ladder_cmu.bvh"
    if not src.is_file():
        pytest.skip(f"{src} not found")
    shutil.copy(src, tmp_path / "ladder.bvh")
    demo, msgs = _load(tmp_path / "ladder.bvh")
    inferred = next(s for s in msgs if "inferred" in s)
    assert "units CMU's 0.0254 / 0.45 m" in inferred and "up axis +y" in inferred and "forward axis +x" in inferred
    h = float(inferred.split("the skeleton is then ")[1].split(" m tall")[0])
    assert 1.4 <= h <= 2.1
    ref = read_bvh(src, units=0.0254 / 0.45, up_axis="y", forward_axis="x")
    for name in ("Hips", "LeftToeBase", "RightHand", "Head_End"):
        assert np.allclose(demo.markers.positions[name], ref.positions[name], atol=1e-9), name


def test_docs_list_every_convention():
    """docs/demonstrations.md's convention table has a row per convention, naming its labels."""
    from toolbox.demo.conventions import CONVENTIONS

    text = (REPO / "docs" / "demonstrations.md").read_text()
    rows = {ln.split("|")[1].strip(): ln for ln in text.splitlines() if ln.startswith("| ") and ln.count("|") == 5}
    for conv, parts in CONVENTIONS.items():
        name = conv.replace(" (Vicon)", "").replace("Vicon Plug-in Gait", "Plug-in Gait")
        row = next((r for k, r in rows.items() if k.replace("Vicon ", "") == name), None)
        assert row is not None, conv
        assert parts["l_knee"][0].split(":")[-1] in row, (conv, parts["l_knee"][0])
