"""C3D files whose size does not match the frames the header declares: bytes after the declared
last frame (padding beyond the last 512-byte block, extra frames) are read past with a warning;
a file cut inside a frame is refused with one line naming it. Files written with ezc3d's writer
in the test, then extended or cut."""
from __future__ import annotations

import struct
import warnings

import numpy as np
import pytest

from toolbox.demo.c3d_io import read_c3d, write_c3d
from toolbox.demo.model import MarkerData
from toolbox.errors import DemonstrationError

T, N, RATE = 37, 3, 100.0


def _markers() -> MarkerData:
    t = np.arange(T) / RATE
    pos = {f"m{i}": np.column_stack([np.sin(t + i), np.cos(t) + i, 0.5 + 0.1 * i + t]) for i in range(N)}
    return MarkerData(t, pos, RATE)


def _layout(path):
    """(data start byte, bytes per frame) from the header written by ezc3d: float points, no analogs."""
    head = path.read_bytes()[:512]
    n_points, n_analog = struct.unpack("<HH", head[2:6])
    start = (struct.unpack("<H", head[16:18])[0] - 1) * 512
    return start, 4 * (4 * n_points + n_analog)


def _read(path):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        m = read_c3d(path)
    return m, [str(x.message) for x in w]


@pytest.fixture
def written(tmp_path):
    m = _markers()
    path = write_c3d(m, tmp_path / "base.c3d")
    return m, path, path.read_bytes()


def test_written_file_is_block_padded_and_reads_without_warning(written):
    m, path, data = written
    start, frame = _layout(path)
    assert frame == 48 and len(data) % 512 == 0 and len(data) >= start + T * frame
    back, msgs = _read(path)
    assert back.times.size == T and not msgs


@pytest.mark.parametrize("extra, what", [(700, "zeros"), (5 * 48, "frames")])
def test_trailing_bytes_are_read_past_with_a_warning(written, tmp_path, extra, what):
    m, path, data = written
    start, frame = _layout(path)
    if what == "zeros":
        tail = b"\x00" * extra
    else:  # five more whole frames of float points (x, y, z, residual)
        tail = np.full((5, N, 4), 123.0, dtype="<f4").tobytes()
    cut = tmp_path / f"tail_{what}.c3d"
    cut.write_bytes(data + tail)
    back, msgs = _read(cut)
    assert back.times.size == T  # the declared frames, not the extra ones
    for name in m.names:
        assert np.allclose(back.positions[name], m.positions[name], atol=1e-6)
    ignored = len(data) + len(tail) - (start + T * frame)
    hit = [s for s in msgs if "after the declared last frame" in s]
    assert len(hit) == 1 and hit[0].startswith(f"{cut}: {ignored} bytes after the declared last frame"), msgs
    assert f"room for {ignored // frame} more frames" in hit[0] and f"read the {T} declared frames" in hit[0]


def test_analog_channels_counted_in_the_frame_size(tmp_path):
    """Points plus analog channels sampled 4 times per frame: the layout comes from the header's
    analog word; a complete file reads silently, one with 3 extra frames and 600 bytes warns."""
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("a", "b")
    pts = np.ones((4, 2, T))
    pts[:3] = np.arange(3 * 2 * T, dtype=float).reshape(3, 2, T)
    c["data"]["points"] = pts
    c["parameters"]["ANALOG"]["RATE"]["value"] = [4 * RATE]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = ("f1", "f2", "f3")
    c["data"]["analogs"] = np.zeros((1, 3, 4 * T))
    c.add_parameter("POINT", "UNITS", ["mm"])
    c.add_parameter("POINT", "Y_SCREEN", ["+Z"])
    c.add_parameter("POINT", "X_SCREEN", ["+X"])
    path = tmp_path / "analog.c3d"
    c.write(str(path))
    head = path.read_bytes()[:18]
    assert struct.unpack("<H", head[4:6])[0] == 12  # 3 channels x 4 samples per frame
    m, msgs = _read(path)
    assert m.times.size == T and not msgs
    frame = 4 * (4 * 2 + 12)
    longer = tmp_path / "analog_long.c3d"
    start = (struct.unpack("<H", head[16:18])[0] - 1) * 512
    longer.write_bytes(path.read_bytes()[:start + T * frame] + b"\x01" * (3 * frame + 600))
    m, msgs = _read(longer)
    assert m.times.size == T
    extra = 3 * frame + 600
    assert any(f"{extra} bytes after the declared last frame" in s and f"room for {extra // frame} more" in s
               for s in msgs), msgs


def test_file_cut_inside_a_frame_is_refused_in_one_line(written, tmp_path, capsys):
    from toolbox.cli import main

    m, path, data = written
    start, frame = _layout(path)
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[:start + 10 * frame + 7])  # ten frames and 7 bytes of the eleventh
    with pytest.raises(DemonstrationError, match=rf"cut.c3d: C3D: truncated: the header declares {T} frames "
                                                 rf"\({start + T * frame} bytes\) but the file has "
                                                 rf"{start + 10 * frame + 7} bytes \(10 whole frames and 7 bytes"):
        read_c3d(cut)
    assert main(["demo", "import", str(cut), "--out", str(tmp_path / "o.mcap")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"climb: error: {cut}: C3D: truncated"), err
    assert not (tmp_path / "o.mcap").exists()


def test_file_cut_between_frames_reads_the_whole_frames_with_a_warning(written, tmp_path):
    """Ending exactly on a frame boundary before the declared last frame looks like a header
    with a wrong frame count (the Optotrak sample: 1149 declared, 29 in the file)."""
    m, path, data = written
    start, frame = _layout(path)
    cut = tmp_path / "boundary.c3d"
    cut.write_bytes(data[:start + 10 * frame])
    back, msgs = _read(cut)
    assert back.times.size == 10
    assert np.allclose(back.positions["m1"], m.positions["m1"][:10], atol=1e-6)
    assert any(s.startswith(f"{cut}: the header declares {T} frames but the file holds 10 whole frames") for s in msgs)
