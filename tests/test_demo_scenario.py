"""Issue 31, items 3 and 4: contact heights (marker offsets) inferred from the rests, obstacles
inferred from where feet, knees and hands rest above the floor, and `climb demo scenario` writing
a side file and a scenario that `climb validate` accepts, with nothing written by hand. On the
CMU ladder excerpt (against the ladder its hand-made side file states) and on the synthetic
table climb (against the table it was generated with)."""
from __future__ import annotations

import re
import shutil
import warnings

import numpy as np
import pytest
import yaml

from toolbox.cli import main
from toolbox.demo.model import DemoBox
from toolbox.demo.tagging import compare_events, read_events_yaml

from conftest import REPO

DEMOS = REPO / "scenarios" / "demos"
LADDER = DEMOS / "step_ladder_cmu.bvh"
#: the keys of the ladder's side file that describe the recording (not the ladder, offsets, tags)
RECORDING_KEYS = ("source", "attribution", "license", "markers", "units", "up_axis", "forward_axis", "subject_height",
                  "leg_length", "tagging")


def _boxes(items) -> dict[str, DemoBox]:
    return {b["name"]: DemoBox(b["name"], np.array(b["center"], float), np.array(b["size"], float)) for b in items}


def _lo_hi(b: DemoBox) -> tuple[np.ndarray, np.ndarray]:
    return b.offset - b.size / 2, b.offset + b.size / 2


@pytest.fixture(scope="module")
def ladder_side() -> dict:
    if not LADDER.is_file():
        pytest.skip(f"{LADDER} not found")
    return yaml.safe_load((DEMOS / "step_ladder_cmu.demo.yaml").read_text())


@pytest.fixture(scope="module")
def ladder_scenario(ladder_side, tmp_path_factory):
    """`climb demo scenario` on the excerpt beside a side file that only describes the recording
    (mapping, units, axes, subject, tagging options): no ladder, no offsets, no tags."""
    tmp = tmp_path_factory.mktemp("ladder")
    shutil.copy(LADDER, tmp / "ladder.bvh")
    (tmp / "ladder.demo.yaml").write_text(yaml.safe_dump({k: ladder_side[k] for k in RECORDING_KEYS}))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["demo", "scenario", str(tmp / "ladder.bvh"), "--out", str(tmp / "out" / "ladder.yaml")]) == 0
    side = yaml.safe_load((tmp / "out" / "ladder.demo.yaml").read_text())
    return tmp, side, [str(w.message) for w in caught]


def test_cmu_ladder_boxes_within_3cm_of_the_side_file(ladder_side, ladder_scenario):
    _, side, _ = ladder_scenario
    stated, inferred = _boxes(ladder_side["obstacles"]), _boxes(side["obstacles"])
    assert set(inferred) == set(stated) == {"step1", "step2", "step3", "r_hold1", "r_hold2", "l_hold1", "l_hold2"}
    for name, s in stated.items():
        b = inferred[name]
        assert abs(b.top_z - s.top_z) <= 0.03, (name, b.top_z, s.top_z)
        for got, want in zip(_lo_hi(b), _lo_hi(s)):  # x, y, z extents: lower and upper faces
            assert np.all(np.abs(got - want) <= 0.03), (name, got, want)
    # the inferred order keeps the steps first: the first box is where the scenario places front_x
    assert [b["name"] for b in side["obstacles"]][:3] == ["step1", "step2", "step3"]


def test_cmu_ladder_offsets_inferred_from_the_floor_rest(ladder_side, ladder_scenario):
    _, side, msgs = ladder_scenario
    off = side["marker_offsets"]
    assert set(off) == set(ladder_side["tagging"]["parts"])
    # the toe joint's lowest rest on the floor: the side file's 0.058 m measured with a stricter rest speed
    assert abs(off["l_ankle"] - ladder_side["marker_offsets"]["l_ankle"]) <= 0.01
    assert off["r_ankle"] == off["l_ankle"]  # the right foot never rests on the floor in the excerpt: its mirror's
    assert off["l_wrist"] == off["r_wrist"] == 0.04  # hands never rest on the floor: assumed, and said so
    warning = next(m for m in msgs if "no marker_offsets" in m)
    for phrase in ("l_ankle 0.063 m (its lowest rest on the floor", "r_ankle 0.063 m (l_ankle's: no rest on the floor)",
                   "l_wrist 0.040 m (assumed", "Set marker_offsets in the side file"):
        assert phrase in warning, (phrase, warning)


def test_cmu_ladder_tags_are_the_hand_made_ones(ladder_scenario):
    _, side, _ = ladder_scenario
    committed = read_events_yaml(DEMOS / "step_ladder_cmu.tags.yaml")
    r = compare_events(committed, read_events_yaml_from(side))
    assert len(r["matched"]) == len(committed) == 14 and not r["missing"] and not r["extra"]
    assert all(m["surface_ok"] for m in r["matched"])
    assert r["max_abs_error_s"] <= 1 / 60  # the same frames (60 Hz)


def read_events_yaml_from(side: dict):
    from toolbox.demo.tagging import events_from_list

    return events_from_list(side["events"], "side")


def test_cmu_written_scenario_validates_with_the_hand_written_stages(ladder_scenario, capsys):
    tmp, _, _ = ladder_scenario
    scenario = tmp / "out" / "ladder.yaml"
    cfg = yaml.safe_load(scenario.read_text())
    assert cfg["environment"]["boxes"]["scaled"]["min_depth"] == {"step1": 0.26, "step2": 0.26, "step3": 0.26}
    assert cfg["demonstration"] == {"file": "../ladder.bvh", "meta": "ladder.demo.yaml"}
    # the hand holds (only wrists rest there) are grasped, as in the hand-written scenario
    assert sorted(cfg["environment"]["grasp"]) == ["l_hold1", "l_hold2", "r_hold1", "r_hold2"]
    hand_cfg = yaml.safe_load((REPO / "scenarios" / "step_ladder_cmu.yaml").read_text())
    assert sorted(cfg["environment"]["grasp"]) == sorted(hand_cfg["environment"]["grasp"])
    header = " ".join(ln[2:] for ln in scenario.read_text().splitlines() if ln.startswith("# "))
    assert "friction" not in cfg["environment"] and "Friction: the environment's default" in header
    capsys.readouterr()
    assert main(["validate", str(scenario)]) == 0
    written = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("  stage")]
    assert main(["validate", str(REPO / "scenarios" / "step_ladder_cmu.yaml")]) == 0
    hand = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("  stage")]
    assert len(written) == 8 and written == hand


def test_the_written_scenario_takes_the_surfaces_friction(ladder_side, tmp_path, capsys):
    """A recording cannot tell the friction: the written scenario leaves environment.friction out
    (the default) and says so, or writes the one --friction gives; with the ladder's 0.8 its
    environment is the hand-written scenario's. A friction that is no coefficient is refused."""
    shutil.copy(LADDER, tmp_path / "ladder.bvh")
    (tmp_path / "ladder.demo.yaml").write_text(yaml.safe_dump({k: ladder_side[k] for k in RECORDING_KEYS}))
    out = tmp_path / "out" / "ladder.yaml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["demo", "scenario", str(tmp_path / "ladder.bvh"), "--out", str(out), "--friction", "0.8"]) == 0
        cfg = yaml.safe_load(out.read_text())
        hand_cfg = yaml.safe_load((REPO / "scenarios" / "step_ladder_cmu.yaml").read_text())
        assert cfg["environment"]["friction"] == hand_cfg["environment"]["friction"] == 0.8
        assert "Friction 0.8, given (--friction)" in " ".join(ln[2:] for ln in out.read_text().splitlines()
                                                            if ln.startswith("# "))
        capsys.readouterr()
        for bad in ("0", "-0.3", "nan"):
            assert main(["demo", "scenario", str(tmp_path / "ladder.bvh"), "--out", str(tmp_path / "bad.yaml"),
                         "--friction", bad]) == 2
            err = capsys.readouterr().err
            assert "bad.yaml: --friction: expected a positive friction coefficient" in err, err
            assert not (tmp_path / "bad.yaml").exists()


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """The synthetic climb's markers alone, as a C3D with no side file: nothing stated."""
    from toolbox.demo.c3d_io import write_c3d
    from toolbox.demo.synth import synthesize

    tmp = tmp_path_factory.mktemp("synth")
    demo = synthesize()
    write_c3d(demo.markers, tmp / "climb.c3d")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["demo", "scenario", str(tmp / "climb.c3d"), "--out", str(tmp / "climb.yaml")]) == 0
    return tmp, demo, yaml.safe_load((tmp / "climb.demo.yaml").read_text())


def test_synthetic_table_recovered(synthetic):
    _, truth, side = synthetic
    (table,) = _boxes(side["obstacles"]).values()
    true = truth.obstacle.boxes[0]
    origin = np.nanmedian(truth.markers.positions["table"], axis=0)  # the true table's frame: its marker
    t_lo, t_hi = _lo_hi(DemoBox("t", true.offset + origin, true.size))
    assert table.name == "table"
    assert abs(table.top_z - t_hi[2]) <= 0.03  # 0.65 m
    lo, hi = _lo_hi(table)
    assert np.all(lo[:2] >= t_lo[:2] - 1e-9) and np.all(hi[:2] <= t_hi[:2] + 1e-9)  # on the table, not beyond
    assert lo[2] == pytest.approx(0.0, abs=1e-6)  # a block standing on the floor
    # every true contact on the table lies on the inferred box (the contacts' markers over their stages)
    from toolbox.demo.stages import extract_stages

    for st in extract_stages(truth):
        for part, surface in st.surfaces.items():
            if surface == "table":
                ref = st.references[part] + origin
                assert np.all(ref[:2] >= lo[:2]) and np.all(ref[:2] <= hi[:2]), (st.index, part, ref)


def test_synthetic_offsets_and_tags_without_a_side_file(synthetic):
    from toolbox.demo.synth import MARKER_OFFSETS, TRUE_STAGES

    tmp, truth, side = synthetic
    off = side["marker_offsets"]
    assert off["l_ankle"] == pytest.approx(MARKER_OFFSETS["l_ankle"], abs=0.005)  # measured on the floor
    assert off["r_ankle"] == pytest.approx(MARKER_OFFSETS["r_ankle"], abs=0.005)
    r = compare_events(truth.events, read_events_yaml_from(side))
    assert len(r["matched"]) == 16 and not r["missing"] and not r["extra"]
    assert all(m["surface_ok"] for m in r["matched"]) and r["max_abs_error_s"] <= 0.0834
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.stages import extract_stages

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        demo = load_demonstration(tmp / "climb.c3d", meta=tmp / "climb.demo.yaml")
    assert [set(st.contacts) for st in extract_stages(demo)] == TRUE_STAGES


def test_synthetic_written_scenario_validates(synthetic, capsys):
    tmp, _, _ = synthetic
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["validate", str(tmp / "climb.yaml")]) == 0
    out = capsys.readouterr().out
    assert "valid; robot coman, 7 stages, table" in out
    assert "stage6: l_knee@table, l_hand@table, r_knee@table, r_hand@table" in out


def test_rests_left_out_and_why():
    """The limb rules on the synthetic climb: the hands hanging still at the start, the ankles of
    the kneeling legs, the standing knees and the raised elbows bear no contact."""
    from toolbox.demo.autoscenario import infer_demonstration

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        inf = infer_demonstration(DEMOS / "table_climb.mcap")
    why = {(r.part, round(r.t0, 1)): reason for r, reason in inf.left_out}
    assert "the body is still around it" in why[("l_wrist", 0.0)]
    assert "its shank lies flat" in why[("l_ankle", 6.6)]
    hang = re.search(r"the l_ankle hangs ([0-9.]+) m below", why[("l_knee", 0.0)])
    assert hang is not None and 0.35 <= float(hang.group(1)) <= 0.5  # standing: the shank (0.43 m) below the knee
    assert "the r_wrist hangs" in why[("r_elbow", 2.2)]  # the hands on the table, the elbows up
    # the log states the offsets: used as given (overriding the inferred ones)
    assert inf.offsets.how["l_wrist"] == "stated" and inf.offsets.offsets["l_elbow"] == 0.02
    assert [b.box.name for b in inf.boxes] == ["table"] and inf.boxes[0].box.top_z == pytest.approx(0.65, abs=0.003)


def test_mcap_scenario_validates_and_compares(tmp_path, capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["demo", "scenario", str(DEMOS / "table_climb.mcap"), "--out", str(tmp_path / "t.yaml")]) == 0
        out = capsys.readouterr().out
        assert "against the boxes the recording's side file states" in out
        top = re.search(r"table +~ table +top +([-+][0-9.]+)", out)
        assert top is not None and abs(float(top.group(1))) <= 0.3, out  # [cm]: the log's offsets are used
        assert main(["validate", str(tmp_path / "t.yaml")]) == 0
    assert "7 stages" in capsys.readouterr().out
    # the side file given for an MCAP log replaces the log's obstacle and tags
    from toolbox.demo.io import load_demonstration

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = load_demonstration(DEMOS / "table_climb.mcap", meta=tmp_path / "t.demo.yaml")
    assert d.obstacle.marker is None and d.obstacle.boxes[0].size[0] == pytest.approx(0.53, abs=0.005)


def test_tag_without_marker_offsets(ladder_side, tmp_path, capsys):
    """`climb demo tag` used to stop with "give marker_offsets in the side file"."""
    shutil.copy(LADDER, tmp_path / "l.bvh")
    side = {k: v for k, v in ladder_side.items() if k not in ("marker_offsets", "events")}
    (tmp_path / "l.demo.yaml").write_text(yaml.safe_dump(side))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["demo", "tag", str(tmp_path / "l.bvh"), "--out", str(tmp_path / "tags.yaml")]) == 0
    assert any("no marker_offsets for l_ankle, r_ankle, l_wrist, r_wrist; inferred" in str(w.message) for w in caught)
    r = compare_events(read_events_yaml(DEMOS / "step_ladder_cmu.tags.yaml"), read_events_yaml(tmp_path / "tags.yaml"))
    assert len(r["matched"]) == 14 and not r["missing"] and not r["extra"]
    # a stated offset overrides: the mirror takes it, the warning names only what was inferred
    side["marker_offsets"] = {"l_ankle": 0.058}
    (tmp_path / "l.demo.yaml").write_text(yaml.safe_dump(side))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["demo", "tag", str(tmp_path / "l.bvh")]) == 0
    msg = next(str(w.message) for w in caught if "no marker_offsets" in str(w.message))
    assert "no marker_offsets for r_ankle, l_wrist, r_wrist;" in msg and "r_ankle 0.058 m (l_ankle's" in msg


def test_bad_input_is_one_line(synthetic, tmp_path, capsys):
    from toolbox.demo.c3d_io import write_c3d
    from toolbox.demo.model import MarkerData

    t = np.arange(60) / 60.0
    write_c3d(MarkerData(t, {f"m{i}": np.tile([0.0, i, 0.1], (60, 1)) for i in range(3)}, 60.0), tmp_path / "x.c3d")
    cases = [
        (["demo", "scenario", str(tmp_path / "x.c3d"), "--out", str(tmp_path / "x.yaml")],
         "markers: no body parts: the labels match no known convention"),
        (["demo", "scenario", str(tmp_path / "x.c3d"), "--out", str(tmp_path / "x.txt")],
         "x.txt: --out: expected a scenario file name ending in .yaml"),
        (["demo", "tag", str(tmp_path / "x.c3d")], "markers: no body parts to tag: the recording has none of l_ankle"),
    ]
    (tmp_path / "y.yaml").write_text("")
    cases.append((["demo", "scenario", str(DEMOS / "table_climb.mcap"), "--out", str(tmp_path / "y.yaml")],
                  "y.yaml: file: exists; use --force to overwrite"))
    (tmp_path / "z.demo.yaml").write_text("tagging: {parts: [l_ankle, l_toe]}\n")
    shutil.copy(synthetic[0] / "climb.c3d", tmp_path / "z.c3d")
    cases.append((["demo", "scenario", str(tmp_path / "z.c3d"), "--out", str(tmp_path / "z2.yaml")],
                  "tagging.parts: no marker for l_toe"))
    for argv, msg in cases:
        capsys.readouterr()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert msg in err and "\n" not in err, (argv, err)


def _ladder_rows(side: dict, stated_side: dict) -> list[str]:
    """docs/demonstrations.md's table of the inferred ladder against the side file's."""
    stated, inferred = _boxes(stated_side["obstacles"]), _boxes(side["obstacles"])
    rows = []
    for name, s in stated.items():
        b = inferred[name]
        (blo, bhi), (slo, shi) = _lo_hi(b), _lo_hi(s)
        worst = max(abs(b.top_z - s.top_z), *np.abs(blo[:2] - slo[:2]), *np.abs(bhi[:2] - shi[:2]))
        rows.append(f"| `{name}` | {b.top_z:.3f} | {blo[0]:.3f} .. {bhi[0]:.3f} | {blo[1]:.3f} .. {bhi[1]:.3f} | "
                    f"{s.top_z:.3f} | {slo[0]:.3f} .. {shi[0]:.3f} | {slo[1]:.3f} .. {shi[1]:.3f} | "
                    f"{100 * worst:.1f} |")
    return rows


def test_docs_ladder_table_is_current(ladder_side, ladder_scenario):
    """The numbers docs/demonstrations.md gives for the inferred ladder are what the command infers."""
    _, side, _ = ladder_scenario
    text = (REPO / "docs" / "demonstrations.md").read_text()
    for row in _ladder_rows(side, ladder_side):
        assert row in text, row
    off = side["marker_offsets"]
    assert f"`l_ankle` {off['l_ankle']:.3f} m" in text
