"""Demonstrations: formats round trip, stages, tagging, retargeting, plots and bad input."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from toolbox.demo.c3d_io import read_c3d, write_c3d
from toolbox.demo.io import load_demonstration, write_all_formats
from toolbox.demo.mcap_log import read_demo_mcap, write_demo_mcap
from toolbox.demo.model import ContactEvent, MarkerData, fill_gaps
from toolbox.demo.motive_csv import read_motive_csv, write_motive_csv
from toolbox.demo.stages import extract_stages
from toolbox.demo.synth import TRUE_STAGES, synthesize
from toolbox.demo.tagging import compare_events, read_events_yaml, suggest_events
from toolbox.errors import DemonstrationError

from conftest import REPO

DEFAULT = REPO / "scenarios" / "demos" / "table_climb.mcap"


@pytest.fixture(scope="module")
def demo():
    return synthesize()


def _same_markers(a: MarkerData, b: MarkerData, tol: float):
    assert a.names == b.names
    assert np.abs(a.times - b.times).max() <= 1e-6
    for n in a.names:
        assert np.array_equal(np.isnan(a.positions[n]), np.isnan(b.positions[n])), n
        assert np.nanmax(np.abs(a.positions[n] - b.positions[n])) <= tol, n


def test_synthetic_capture_properties(demo):
    m = demo.markers
    assert m.rate_hz == 120.0 and np.allclose(np.diff(m.times), 1 / 120)
    assert len(TRUE_STAGES) >= 7
    assert {"l_knee", "r_knee", "l_wrist", "r_wrist", "l_elbow", "r_elbow", "table"} <= set(m.names)
    nan_frames = sum(int(np.isnan(p).any(axis=1).sum()) for p in m.positions.values())
    assert 0 < nan_frames < 100  # a few short dropouts
    # noise ~1 mm: the obstacle marker is static
    assert 0.0007 < np.nanstd(m.positions["table"][:, 0]) < 0.0013
    # the figure is human sized: head about 1.6 m above the floor when standing
    assert 1.55 < np.nanmax(m.positions["head"][:100, 2]) < 1.75


def test_default_demo_regenerates_from_seed(demo):
    committed = read_demo_mcap(DEFAULT)
    _same_markers(committed.markers, demo.markers, 0.0)
    assert committed.events == demo.events
    assert committed.obstacle.to_dict() == demo.obstacle.to_dict()


def test_round_trips(demo, tmp_path):
    write_motive_csv(demo.markers, tmp_path / "d.csv")
    from_csv = read_motive_csv(tmp_path / "d.csv")
    _same_markers(from_csv, demo.markers, 1e-9)
    demo_csv = type(demo)(from_csv, demo.obstacle, demo.events, demo.marker_offsets, demo.subject_height, demo.leg_length)
    write_demo_mcap(demo_csv, tmp_path / "d.mcap")
    back = read_demo_mcap(tmp_path / "d.mcap")
    _same_markers(back.markers, from_csv, 0.0)
    assert back.events == demo.events
    write_c3d(demo.markers, tmp_path / "d.c3d")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the reader keeps the c3d package's noise to itself
        _same_markers(read_c3d(tmp_path / "d.c3d"), demo.markers, 1e-6)  # float32 millimetres


def test_millimetres_and_y_up(demo, tmp_path):
    write_motive_csv(demo.markers, tmp_path / "mm.csv", units="Millimeters")
    text = (tmp_path / "mm.csv").read_text().splitlines()
    assert "Length Units,Millimeters" in text[0]
    first = text[7].split(",")
    # Motive is Y up: the second coordinate of the first marker is its height, in mm
    assert float(first[3]) == pytest.approx(1000 * demo.markers.positions[demo.markers.names[0]][0, 2], abs=1e-3)
    _same_markers(read_motive_csv(tmp_path / "mm.csv"), demo.markers, 1e-6)


def test_stage_extraction_gives_the_generated_contact_sets(demo):
    stages = extract_stages(demo)
    assert [set(s.contacts) for s in stages] == TRUE_STAGES
    # references lie on their surfaces (marker offsets removed) within the noise level
    for st in stages:
        for part, ref in st.references.items():
            target = 0.0 if st.surfaces[part] == "table" else demo.obstacle.floor_z
            assert abs(ref[2] - target) < 0.003, (st.index, part)


def test_all_formats_load_with_side_file(demo, tmp_path):
    paths = write_all_formats(demo, tmp_path, "x", extract_stages(demo))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        loaded = {k: load_demonstration(p) for k, p in paths.items() if k != "side"}
    for d in loaded.values():
        assert [set(s.contacts) for s in extract_stages(d)] == TRUE_STAGES


def test_gaps_are_filled_with_a_warning(demo):
    with pytest.warns(UserWarning, match=r"marker '\w+': filled \d+ missing frame\(s\) by linear interpolation"):
        filled = fill_gaps(demo.markers)
    assert not any(np.isnan(p).any() for p in filled.positions.values())


def test_long_gap_is_kept_and_reported(demo):
    m = MarkerData(demo.markers.times.copy(), {"a": demo.markers.positions["head"].copy()}, 120.0, "x")
    m.positions["a"][100:400] = np.nan
    with pytest.warns(UserWarning, match="300 missing frame.*left as NaN"):
        out = fill_gaps(m)
    assert np.isnan(out.positions["a"][100:400]).all()


def test_automatic_tagging_agrees_with_true_tags(demo):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        demo.markers = fill_gaps(demo.markers)
    r = compare_events(demo.events, suggest_events(demo))
    assert not r["missing"] and not r["extra"]
    assert r["max_abs_error_s"] < 0.15 and all(m["surface_ok"] for m in r["matched"])


def test_retargeted_references_on_scaled_surfaces(demo, robot):
    from toolbox.demo.retarget import retarget, robot_scale, scaled_table
    from toolbox.scene.environment import Environment

    scale = robot_scale(demo, robot)
    assert scale.sagittal == pytest.approx(0.5172 / (0.53 * 1.75), rel=1e-3)
    table = scaled_table(demo, scale, front_x=0.25)
    assert table.size[2] == pytest.approx(0.65 * scale.sagittal)
    env = Environment(0.0, 0.5, [table])
    specs = retarget(demo, extract_stages(demo), robot, env)
    noise = 0.003 * scale.sagittal
    for spec in specs:
        for c in spec.contacts:
            surf = env.surface(c.surface)
            u, v, h = surf.local(c.reference)
            assert abs(h) < noise, (spec.index, c.site)
            assert abs(u) <= surf.half_extent[0] and abs(v) <= surf.half_extent[1]
    assert {c.site for c in specs[2].contacts} == {"l_foot", "r_foot", "l_hand", "r_hand", "l_elbow", "r_elbow"}


def test_plots(demo, tmp_path):
    from toolbox.plots.demo import plot_marker_heights, plot_stage_snapshots

    stages = extract_stages(demo)
    paths = plot_marker_heights(demo, stages, tmp_path / "h") + plot_stage_snapshots(demo, stages, tmp_path / "s")
    assert [p.suffix for p in paths] == [".png", ".pdf", ".png", ".pdf"]
    assert all(p.stat().st_size > 5000 for p in paths)


# ------------------------------------------------------------------ bad input
def test_unsorted_and_duplicate_timestamps():
    x = np.zeros((3, 3))
    with pytest.raises(DemonstrationError, match="duplicate timestamp 0.100000 s at frames 1 and 2"):
        MarkerData(np.array([0.0, 0.1, 0.1]), {"a": x}, 10.0, "rec.csv")
    with pytest.raises(DemonstrationError, match="rec.csv: times: timestamps not sorted: frame 2"):
        MarkerData(np.array([0.0, 0.2, 0.1]), {"a": x}, 10.0, "rec.csv")


def test_all_nan_marker():
    with pytest.raises(DemonstrationError, match="marker 'l_knee': has no valid sample"):
        MarkerData(np.arange(3.0), {"l_knee": np.full((3, 3), np.nan)}, 1.0, "rec")


def test_missing_marker_and_bad_events(demo):
    with pytest.raises(DemonstrationError, match="missing l_toe; the recording has"):
        demo.markers.require(["l_toe"])
    with pytest.raises(DemonstrationError, match="event make 'l_wrist' at 99.000 s: outside the recording"):
        extract_stages(demo, [ContactEvent(0.0, "l_ankle", "make"), ContactEvent(99.0, "l_wrist", "make")])
    with pytest.raises(DemonstrationError, match="no marker named 'l_hand'"):
        extract_stages(demo, [ContactEvent(1.0, "l_hand", "make")])
    with pytest.raises(DemonstrationError, match="event break 'r_ankle' at 2.000 s: breaks a contact that was never made"):
        extract_stages(demo, [ContactEvent(1.0, "l_ankle", "make"), ContactEvent(2.0, "r_ankle", "break"),
                              ContactEvent(2.5, "r_ankle", "make")])
    with pytest.raises(DemonstrationError, match="events: no contact events"):
        extract_stages(demo, [])


def test_unknown_units_renamed_markers_truncated(demo, tmp_path):
    path = write_motive_csv(demo.markers, tmp_path / "d.csv")
    text = path.read_text()
    (tmp_path / "u.csv").write_text(text.replace("Length Units,Meters", "Length Units,Furlongs"))
    with pytest.raises(DemonstrationError, match="u.csv: header 'Length Units': unknown units 'Furlongs'"):
        read_motive_csv(tmp_path / "u.csv")
    lines = text.splitlines()
    (tmp_path / "t.csv").write_text("\n".join(lines[:200] + [lines[200][:40]]))
    with pytest.raises(DemonstrationError, match=r"t.csv: line 201: has \d+ columns, expected 44 \(truncated file\?\)"):
        read_motive_csv(tmp_path / "t.csv")
    (tmp_path / "h.csv").write_text("\n".join(lines[:4]))
    with pytest.raises(DemonstrationError, match="header row 'Time \\(Seconds\\)': missing"):
        read_motive_csv(tmp_path / "h.csv")
    (tmp_path / "n.csv").write_text("hello,world\n")
    with pytest.raises(DemonstrationError, match="not a Motive CSV export"):
        read_motive_csv(tmp_path / "n.csv")
    trunc = tmp_path / "d.mcap"
    trunc.write_bytes(DEFAULT.read_bytes()[:5000])
    with pytest.raises(DemonstrationError, match="d.mcap: MCAP: cannot be read"):
        read_demo_mcap(trunc)
    with pytest.raises(DemonstrationError, match="format: unknown format '.txt'"):
        load_demonstration(tmp_path / "x.txt")
    (tmp_path / "nothere.csv").write_text(text)
    with pytest.raises(DemonstrationError, match="side file: .*nothere.demo.yaml not found"):
        load_demonstration(tmp_path / "nothere.csv", require_side=True)
    with pytest.raises(DemonstrationError, match="side file: .*other.demo.yaml not found"):
        load_demonstration(tmp_path / "nothere.csv", meta=tmp_path / "other.demo.yaml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gap filling
        bare = load_demonstration(tmp_path / "nothere.csv")  # import needs no side file: a bare floor, no tags
    assert bare.obstacle.boxes == [] and bare.events == [] and list(bare.obstacle.surfaces()) == ["floor"]


def test_events_yaml(tmp_path):
    p = tmp_path / "tags.yaml"
    p.write_text("events:\n  - {time: 1.0, part: l_knee, kind: make, surface: table}\n")
    assert read_events_yaml(p) == [ContactEvent(1.0, "l_knee", "make", "table")]
    p.write_text("events:\n  - {time: 1.0, part: l_knee, kind: touch}\n")
    with pytest.raises(DemonstrationError, match=r"tags.yaml: events\[0\].kind: kind must be 'make' or 'break', got 'touch'"):
        read_events_yaml(p)
    p.write_text("events:\n  - {time: soon, part: l_knee, kind: make}\n")
    with pytest.raises(DemonstrationError, match=r"events\[0\].time: not a number: 'soon'"):
        read_events_yaml(p)


def test_cli_demo(tmp_path, capsys):
    from toolbox.cli import main

    assert main(["demo", "synth", "--out", str(tmp_path), "--name", "d"]) == 0
    assert {p.name for p in tmp_path.iterdir()} == {"d.mcap", "d.csv", "d.c3d", "d.demo.yaml"}
    assert main(["demo", "import", str(tmp_path / "d.csv"), "--out", str(tmp_path / "i.mcap")]) == 0
    assert "7 stages" in capsys.readouterr().out
    assert main(["demo", "tag", str(tmp_path / "i.mcap"), "--out", str(tmp_path / "tags.yaml")]) == 0
    assert "matched 16, missing 0, extra 0" in capsys.readouterr().out
    assert main(["demo", "show", str(tmp_path / "d.mcap"), "--out", str(tmp_path / "fig"), "--formats", "png"]) == 0
    assert (tmp_path / "fig" / "demo_stages.png").is_file()
    assert main(["demo", "show", str(tmp_path / "missing.mcap")]) == 2
    assert "missing.mcap: file: not found" in capsys.readouterr().err
