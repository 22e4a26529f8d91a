"""C3D through ezc3d: the real sample files against the README's measured numbers and ezc3d's own
arrays; files written with ezc3d for what the samples do not exercise (duplicate labels, model
outputs, X up, never-visible markers); broken files."""
from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from toolbox.demo.c3d_io import _unit_scales, read_c3d, write_c3d
from toolbox.demo.io import load_demonstration
from toolbox.demo.model import MarkerData
from toolbox.errors import DemonstrationError

MOCAP = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "mocap"
C3D = MOCAP / "c3d"

# ../shared/data/mocap/README.md (measured with ezc3d 1.7.2): points, frames, rate, first frame
README = {
    "ezc3d_vicon.c3d": (51, 580, 100.0, 0),
    "ezc3d_qualisys.c3d": (55, 340, 200.0, 704),
    "ezc3d_optotrak.c3d": (54, 29, 30.0, 0),
    "c3dorg_sample01_eb015pi.c3d": (26, 450, 50.0, 0),
}


def _need(path: Path) -> Path:
    if not path.is_file():
        pytest.skip(f"{path} not found (../shared/data/mocap absent)")
    return path


def _quiet(fn, *a, **k):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = fn(*a, **k)
    return out, [str(x.message) for x in w]


@pytest.mark.parametrize("name", sorted(README))
def test_real_files_match_readme_and_ezc3d(name):
    import ezc3d

    path = _need(C3D / name)
    n_points, n_frames, rate, first = README[name]
    m, msgs = _quiet(read_c3d, path)
    c = ezc3d.c3d(str(path))
    pts = c["data"]["points"]
    assert pts.shape[1:] == (n_points, n_frames)  # ezc3d agrees with the README
    assert m.times.size == n_frames and m.rate_hz == rate
    assert m.times[0] == pytest.approx(first / rate) and np.allclose(np.diff(m.times), 1 / rate)
    labels = c["parameters"]["POINT"]["LABELS"]["value"][:n_points]
    never = [lab for i, lab in enumerate(labels) if np.all(np.isnan(pts[0, i]))]
    assert m.names == [lab for lab in labels if lab not in never]
    for lab in never:
        assert any(f"marker '{lab}' is never visible" in s for s in msgs)
    # values: ezc3d's millimetres (residual < 0 -> NaN) in metres, axes per POINT:Y_SCREEN
    resid = c["data"]["meta_points"]["residuals"][0]
    for i, lab in enumerate(labels):
        if lab in never:
            continue
        raw = pts[:3, i].T / 1000.0
        raw[resid[i] < 0] = np.nan
        got = m.positions[lab]
        assert np.array_equal(np.isnan(got).any(axis=1), np.isnan(raw).any(axis=1)), lab
        # the up axis is the file's z in all four (Y_SCREEN +Z / -Z, or Z assumed)
        assert np.allclose(got[:, 2], raw[:, 2], equal_nan=True), lab
        assert np.allclose(np.sort(np.abs(got[~np.isnan(got[:, 0])]), axis=1),
                           np.sort(np.abs(raw[~np.isnan(raw[:, 0])]), axis=1)), lab


def test_sample01_labels_beyond_used_are_not_points():
    m, _ = _quiet(read_c3d, _need(C3D / "c3dorg_sample01_eb015pi.c3d"))
    assert len(m.names) == 26 and m.names[-1] == "pv4"
    assert not {"RA", "LA", "RK", "LK", "RS", "LS"} & set(m.names)  # declared beyond POINT:USED
    # X_SCREEN +Y: the walk along the file's y is the toolbox's forward x
    assert np.nanmax(m.positions["RFT1"][:, 0]) - np.nanmin(m.positions["RFT1"][:, 0]) > 1.5


def test_optotrak_per_point_units_and_missing_up_axis():
    m, msgs = _quiet(read_c3d, _need(C3D / "ezc3d_optotrak.c3d"))
    assert len(m.names) == 52  # 54 points, Marker_52 and Marker_53 never visible
    assert any("no POINT:Y_SCREEN); assuming +Z" in s for s in msgs)
    assert 0.05 < np.nanmax(np.abs(m.positions["Marker_1"])) < 2.0  # millimetres became metres
    # its origin is not on the floor: without a side file the floor is estimated, with a warning
    demo, msgs = _quiet(load_demonstration, C3D / "ezc3d_optotrak.c3d")
    low = np.nanpercentile(np.concatenate([p[:, 2] for p in m.positions.values()]), 1)
    assert demo.obstacle.floor_z == pytest.approx(low) and low < -0.5
    assert any(f"the floor is taken at z = {low:.3f} m" in s for s in msgs)


def test_unit_strings():
    assert _unit_scales({"UNITS": {"value": ["mm\x00\x00"]}}, 3, "f") == pytest.approx([0.001] * 3)
    assert _unit_scales({"UNITS": {"value": ["mm  mm  mm  "]}}, 3, "f") == pytest.approx([0.001] * 3)
    assert _unit_scales({"UNITS": {"value": ["mm", "m", "cm"]}}, 3, "f") == pytest.approx([0.001, 1.0, 0.01])
    with pytest.raises(DemonstrationError, match=r"f: POINT:UNITS: unknown units 'furlong'"):
        _unit_scales({"UNITS": {"value": ["furlong"]}}, 2, "f")
    with pytest.raises(DemonstrationError, match="has 2 different unit strings for 3 points"):
        _unit_scales({"UNITS": {"value": ["mm", "m"]}}, 3, "f")


def _write(path, labels, pts, **params):
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["data"]["points"] = pts
    for k, v in params.items():
        c.add_parameter("POINT", k, v)
    c.write(str(path))
    return path


def test_duplicates_model_outputs_x_up_never_visible(tmp_path):
    T = 20
    pts = np.ones((4, 5, T))
    pts[:3] = np.arange(3 * 5 * T, dtype=float).reshape(3, 5, T)
    pts[:3, 3] = np.nan  # never visible
    path = _write(tmp_path / "x.c3d", ["LKNE", "LKNE", "LHipAngles", "GONE", "RKNE"], pts,
                  UNITS=["cm"], ANGLES=["LHipAngles"], Y_SCREEN=["+X"], X_SCREEN=["+Y"])
    m, msgs = _quiet(read_c3d, path)
    assert m.names == ["LKNE", "LKNE_2", "RKNE"]
    assert any("point 1: duplicate label 'LKNE' kept as 'LKNE_2'" in s for s in msgs)
    assert any("marker 'GONE' is never visible (all 20 samples missing); dropped" in s for s in msgs)
    assert list(m.other) == ["LHipAngles"] and m.other_kinds == {"LHipAngles": "angles"}
    assert np.allclose(m.other["LHipAngles"], pts[:3, 2].T, atol=1e-3)  # kept in the file's units
    # X up (Y_SCREEN +X), forward +Y: toolbox (x, y, z) = (Y, -Z... ) with z = file X, in cm -> m
    assert np.allclose(m.positions["RKNE"][:, 2], pts[0, 4] * 0.01, rtol=1e-6)
    assert np.allclose(m.positions["RKNE"][:, 0], pts[1, 4] * 0.01, rtol=1e-6)
    assert np.allclose(m.positions["RKNE"][:, 1], pts[2, 4] * 0.01, rtol=1e-6)  # z_up x forward = left
    # the side file's axes override the file's
    m2, _ = _quiet(read_c3d, path, up_axis="z", forward_axis="x")
    assert np.allclose(m2.positions["RKNE"][:, 2], pts[2, 4] * 0.01, rtol=1e-6)
    with pytest.raises(DemonstrationError, match="marker 'GONE': is never visible .* the marker mapping needs it"):
        _quiet(read_c3d, path, keep=["GONE"])


def test_round_trip_with_gaps(tmp_path):
    t = np.arange(50) / 120.0
    a = np.column_stack([np.sin(t), np.cos(t), 0.5 + t])
    a[10:13] = np.nan
    m = MarkerData(t, {"a": a, "b": a[::-1] + 1.0}, 120.0)
    back, msgs = _quiet(read_c3d, write_c3d(m, tmp_path / "r.c3d"))
    assert not msgs  # the written file states its up axis
    assert back.names == ["a", "b"] and back.rate_hz == 120.0
    assert np.array_equal(np.isnan(back.positions["a"]), np.isnan(a))
    assert np.nanmax(np.abs(back.positions["a"] - a)) < 1e-6  # float32 millimetres


def test_broken_files_exit_2(tmp_path, capsys):
    from toolbox.cli import main

    src = _need(C3D / "ezc3d_vicon.c3d").read_bytes()
    cases = {"empty.c3d": b"", "short.c3d": src[:100], "header.c3d": src[:600],
             "cut.c3d": src[:200000], "tail.c3d": src[:-1000], "magic.c3d": b"hello world " * 100}
    expected = {"empty.c3d": "0 bytes, shorter than a C3D header", "short.c3d": "shorter than a C3D header",
                "header.c3d": "cannot be read", "cut.c3d": "truncated", "tail.c3d": "truncated",
                "magic.c3d": "not a C3D file"}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        assert main(["demo", "import", str(tmp_path / name), "--out", str(tmp_path / "o.mcap")]) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"climb: error: {tmp_path / name}: C3D: "), err
        assert expected[name] in err[0], err


@pytest.mark.parametrize("name", sorted(README))
def test_cli_import_and_show_without_side_file(name, tmp_path, capsys):
    from toolbox.cli import main

    path = _need(C3D / name)
    n_points, n_frames, rate, first = README[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["demo", "import", str(path), "--out", str(tmp_path / "o.mcap")]) == 0
        out = capsys.readouterr().out
        assert f"{n_frames} frames at {rate:g} Hz from {first / rate:.3f} s" in out
        assert main(["demo", "show", str(path), "--out", str(tmp_path), "--formats", "png"]) == 0
    assert (tmp_path / "demo_marker_heights.png").stat().st_size > 5000
    from toolbox.demo.mcap_log import read_demo_mcap

    back = read_demo_mcap(tmp_path / "o.mcap")
    assert back.markers.times[0] == pytest.approx(first / rate, abs=1e-6) and back.markers.times.size == n_frames


def test_import_speed_40s_120hz(tmp_path):
    T, n = 40 * 120, 40
    t = np.arange(T) / 120.0
    rng = np.random.default_rng(0)
    pos = {f"m{i}": np.column_stack([np.sin(t + i), np.cos(t), 1 + 0.1 * rng.standard_normal(T)]) for i in range(n)}
    path = write_c3d(MarkerData(t, pos, 120.0), tmp_path / "long.c3d")
    (tmp_path / "long.demo.yaml").write_text("marker_offsets: {}\n")
    t0 = time.perf_counter()
    demo = load_demonstration(path)
    elapsed = time.perf_counter() - t0
    assert demo.markers.times.size == T and len(demo.markers.names) == n
    assert elapsed < 2.0, f"import took {elapsed:.2f} s"


def test_docs_table_is_current():
    """docs/demonstrations.md's table of the shared files has the numbers these tests measure."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "demonstrations.md").read_text()
    for name, (n_points, n_frames, rate, first) in README.items():
        row = next((ln for ln in text.splitlines() if ln.startswith(f"| `{name}` |")), None)
        assert row is not None, name
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[1].split()[0] == str(n_points) and cells[3] == str(n_frames), row
        assert cells[4] == f"{rate:g} Hz" and cells[5] == f"{first / rate:g} s", row
