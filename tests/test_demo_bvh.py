"""BVH: hierarchy + motion -> joint positions; a hand-made file with known answers, the CMU step
ladder against the README's numbers and an independent forward kinematics (scipy), bad files."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from toolbox.demo.bvh import bvh_positions, parse_bvh, read_bvh, write_bvh
from toolbox.errors import DemonstrationError

MOCAP = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "mocap"
CMU = MOCAP / "cmu_01_03_climb_step_ladder.bvh"
CMU_UNIT = 0.0254 / 0.45  # metres per CMU unit (README)

TINY = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Knee
  {
    OFFSET 0 -10 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 -10 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.01
0 100 0 0 0 0 0 0 0
5 100 0 90 0 0 0 0 0
0 100 0 0 0 0 90 0 0
"""


def _tiny(tmp_path, text=TINY) -> Path:
    p = tmp_path / "tiny.bvh"
    p.write_text(text)
    return p


def test_tiny_known_positions(tmp_path):
    mo = parse_bvh(_tiny(tmp_path))
    assert mo.names == ["Hips", "Knee", "Knee_End"] and mo.rate_hz == 100.0 and mo.values.shape == (3, 9)
    p = bvh_positions(mo)
    # frame 0: straight down
    assert p["Knee"][0] == pytest.approx([0, 90, 0]) and p["Knee_End"][0] == pytest.approx([0, 80, 0])
    # frame 1: root at x = 5 rotated 90 deg about Z: -y maps to +x
    assert p["Knee"][1] == pytest.approx([15, 100, 0]) and p["Knee_End"][1] == pytest.approx([25, 100, 0])
    # frame 2: knee rotated 90 deg about X: the shank (-y) points to -z
    assert p["Knee"][2] == pytest.approx([0, 90, 0]) and p["Knee_End"][2] == pytest.approx([0, 90, -10])
    # Y up, forward Z (cyclic): toolbox (x, y, z) = (Z, X, Y); 1 unit = 1 cm
    m = read_bvh(_tiny(tmp_path), units="cm")
    assert m.positions["Knee_End"][2] == pytest.approx([-0.1, 0.0, 0.9])
    assert m.times == pytest.approx([0, 0.01, 0.02])


def test_rotation_order_as_declared(tmp_path):
    """Zrotation then Xrotation (root) differs from Xrotation then Zrotation: the order is read."""
    text = TINY.replace("5 100 0 90 0 0 0 0 0", "0 100 0 90 90 0 0 0 0")
    swapped = text.replace("Zrotation Xrotation Yrotation", "Xrotation Zrotation Yrotation")
    a = bvh_positions(parse_bvh(_tiny(tmp_path, text)))["Knee"][1]
    b = bvh_positions(parse_bvh(_tiny(tmp_path, swapped)))["Knee"][1]
    # Rz(90) Rx(90) (0,-10,0) = Rz(90) (0,0,-10) = (0,0,-10); Rx(90) Rz(90) (0,-10,0) = Rx(90) (10,0,0) = (10,0,0)
    assert a == pytest.approx([0, 100, -10]) and b == pytest.approx([10, 100, 0])


def test_bad_files(tmp_path):
    cases = {
        "not HIERARCHY": ("hello\n", r"line 1: not a BVH file"),
        "no motion": (TINY.split("MOTION")[0], r"MOTION: missing"),
        "short": (TINY.replace("Frames: 3", "Frames: 5"), r"MOTION: declares 5 frames but has 3 \(truncated file\?\)"),
        "values": (TINY.replace("5 100 0 90 0 0 0 0 0", "5 100 0 90 0 0 0 0"), r"line 20: frame 1 has 8 values, expected 9"),
        "channel": (TINY.replace("Xrotation Yrotation Zrotation", "Xrotation Yrotation Wrotation"),
                    r"joint 'Knee': unknown channel 'Wrotation'"),
        "brace": (TINY.replace("    }\n  }\n}", "    }\n  }\n"), r"HIERARCHY: joint 'Hips' has no closing '}'"),
        "number": (TINY.replace("OFFSET 0 -10 0\n    CHANNELS", "OFFSET 0 -ten 0\n    CHANNELS"),
                   r"line 8: expected a number, got '-ten'"),
        "frame time": (TINY.replace("Frame Time: 0.01", "Frame Time: 0"), r"Frame Time: expected a positive"),
        "nan text": (TINY.replace("0 100 0 0 0 0 90 0 0", "0 100 0 0 0 0 x 0 0"), r"line 21: not a number"),
    }
    for what, (text, msg) in cases.items():
        with pytest.raises(DemonstrationError, match=msg):
            parse_bvh(_tiny(tmp_path, text))
    with pytest.raises(DemonstrationError, match="nothere.bvh: file: not found"):
        parse_bvh(tmp_path / "nothere.bvh")


def _cmu():
    if not CMU.is_file():
        pytest.skip(f"{CMU} not found (../shared/data/mocap absent)")
    return CMU


def test_cmu_against_readme():
    mo = parse_bvh(_cmu())
    joints = [j.name for j in mo.joints if not j.end]
    assert len(joints) == 31 and mo.values.shape[0] == 4511 and mo.rate_hz == 120.0
    assert {"Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftArm", "LeftForeArm", "LeftHand",
            "RightFoot", "RightHand"} <= set(joints)
    m = read_bvh(CMU, units=CMU_UNIT, up_axis="y", forward_axis="x")
    # the first frame's root height straight from the file's numbers: Yposition channel x unit
    assert m.positions["Hips"][0, 2] == pytest.approx(mo.values[0, 1] * CMU_UNIT) == pytest.approx(1.005, abs=0.002)
    # feet (toe base) rest at 0.06 m on the floor, 0.33, 0.58, 0.82 m on the steps (README)
    toes = np.concatenate([m.positions["LeftToeBase"][:, 2], m.positions["RightToeBase"][:, 2]])
    hist, edges = np.histogram(toes, bins=np.arange(0.0, 1.0, 0.02))
    peaks = [0.5 * (edges[k] + edges[k + 1]) for k in range(len(hist)) if hist[k] >= 200 and
             hist[k] == hist[max(0, k - 2):k + 3].max()]
    for level in (0.06, 0.33, 0.58, 0.82):
        assert any(abs(p - level) <= 0.03 for p in peaks), (level, peaks)


def test_cmu_against_independent_kinematics():
    """Each joint against scipy's intrinsic Euler rotations composed along the chain."""
    from scipy.spatial.transform import Rotation

    mo = parse_bvh(_cmu())
    pos = bvh_positions(mo)
    rng = np.random.default_rng(3)
    for k in rng.integers(0, mo.values.shape[0], 5):
        R = {}
        p = {}
        for idx, j in enumerate(mo.joints):
            vals = mo.values[k, j.first_channel:j.first_channel + len(j.channels)]
            rot = [(c[0], v) for c, v in zip(j.channels, vals) if c.endswith("rotation")]
            local = Rotation.from_euler("".join(a for a, _ in rot), [v for _, v in rot], degrees=True) if rot \
                else Rotation.identity()
            t = j.offset + np.array([dict((c[0], v) for c, v in zip(j.channels, vals) if c.endswith("position"))
                                     .get(a, 0.0) for a in "XYZ"])
            if j.parent < 0:
                R[idx], p[idx] = local, t
            else:
                R[idx], p[idx] = R[j.parent] * local, p[j.parent] + R[j.parent].apply(t)
            assert pos[j.name][k] == pytest.approx(p[idx], abs=1e-9), (k, j.name)


def test_excerpt_writer_round_trip(tmp_path):
    mo = parse_bvh(_cmu())
    path = write_bvh(mo, tmp_path / "cut.bvh", slice(300, 420, 2))
    cut = parse_bvh(path)
    assert cut.values.shape == (60, mo.values.shape[1]) and cut.rate_hz == 60.0
    assert cut.names == mo.names
    assert np.abs(cut.values - mo.values[300:420:2]).max() <= 5e-5  # 4 decimals written


def test_units_warning_without_side_file(tmp_path):
    from toolbox.demo.io import load_demonstration

    # 19 units tall (the 95th percentile over frames): no candidate unit gives 1.4-2.1 m (CMU's: 1.07 m)
    with pytest.warns(UserWarning, match=r"tiny.bvh: BVH files do not state their units .* no unit makes the skeleton "
                                         r"1.4-2.1 m tall \(.*CMU's 0.0254 / 0.45 m: 1.07 m\); assuming metres "
                                         r"\(the skeleton is then 19 m tall\)"):
        demo = load_demonstration(_tiny(tmp_path))
    assert demo.markers.names == ["Hips", "Knee", "Knee_End"] and demo.obstacle.boxes == []
    # no head or feet among its joints: the up axis is not inferred, +y is assumed and said so
    with pytest.warns(UserWarning, match=r"tiny.bvh: BVH files do not state their up axis and it could not be "
                                         r"inferred .*assuming \+y"):
        demo = load_demonstration(_tiny(tmp_path))
    assert demo.markers.positions["Knee_End"][0] == pytest.approx([0.0, 0.0, 80.0])  # metres, file Y up


def test_cmu_units_inferred_without_side_file(tmp_path):
    cmu = _cmu()
    shutil.copy(cmu, tmp_path / "cmu.bvh")  # no side file beside the copy
    from toolbox.demo.io import load_demonstration

    with pytest.warns(UserWarning, match=r"cmu.bvh: the recording does not state units, up_axis, forward_axis; "
                                         r"inferred up axis \+y .*units CMU's 0.0254 / 0.45 m \(the skeleton is then "
                                         r"1.50 m tall.*forward axis \+x .*Set units, up_axis, forward_axis in the side "
                                         r"file .*the joint names are the CMU skeleton's"):
        demo = load_demonstration(tmp_path / "cmu.bvh")
    assert demo.markers.positions["Hips"][0, 2] == pytest.approx(1.005, abs=0.002)  # metres, Y up
    # the inferred frame is the side file's (scenarios/demos: up y, forward +x, CMU units)
    side = read_bvh(cmu, units=CMU_UNIT, up_axis="y", forward_axis="x")
    for name in ("Hips", "LeftToeBase", "RightHand", "Head_End"):
        assert np.allclose(demo.markers.positions[name], side.positions[name], atol=1e-9), name
