"""C3D files through ezc3d (pyomeca's maintained reader and writer).

What the reader takes from the file itself:

- **points**: ``POINT:USED`` of them; their labels are the first USED entries of
  ``POINT:LABELS`` (then ``LABELS2``, ``LABELS3`` ... for files with more than 255 points).
  Labels declared beyond USED are not points. An empty label becomes ``point<i>``; a duplicate
  label is kept as a distinct marker with a suffix (``LKNE``, ``LKNE_2``), with a warning.
- **non-marker points**: labels listed in ``POINT:ANGLES``, ``FORCES``, ``MOMENTS``, ``POWERS``,
  ``SCALARS`` or ``REACTIONS`` (Vicon model outputs) are kept apart, in
  :attr:`MarkerData.other` (file units, not converted), never among the markers.
- **units**: ``POINT:UNITS``, NUL- or space-padded, one string or one per point (mm, cm, m);
  without it (and without ``units`` from the side file) inferred from the skeleton's height
  (:mod:`toolbox.demo.infer`, warned), else mm.
- **time**: the first frame's index (``header first_frame``, as ezc3d reports it) over the rate:
  a recording starting at frame 704 at 200 Hz starts at 3.52 s.
- **missing samples**: a residual < 0 (ezc3d gives NaN) is NaN.
- **never-visible markers** are dropped with a warning (unless listed in ``keep``: then it is an
  error, since the mapping needs them).
- **broken files**: empty, shorter than a header, a wrong magic byte, unreadable by ezc3d, or
  truncated (the file ends inside a frame before the header's last frame: ezc3d trims its own
  header to what it could read, so the declared count is read from the file's header bytes and
  compared with the file size) raise :class:`DemonstrationError`. Bytes after the declared last
  frame (beyond its 512-byte block: padding, extra frames) are ignored with a warning; a file
  ending exactly on a frame boundary before the declared last frame is read to that frame with a
  warning (a wrong header count and a cut between frames look alike).
- **up axis**: ``POINT:Y_SCREEN`` names the axis drawn vertically (its letter is used, not its
  sign: Qualisys writes ``-Z`` for a Z-up lab), with ``POINT:X_SCREEN`` as the forward axis when it
  is perpendicular to it; without Y_SCREEN the up axis is inferred from the skeleton (the head
  highest, the feet lowest), else Z up is assumed with a warning; without a usable X_SCREEN the
  forward axis is inferred from the direction of travel (:mod:`toolbox.demo.infer`). ``up_axis``
  / ``forward_axis`` arguments (from the side file) override the file.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.axes import axes_matrix, length_scale, parse_axis, to_toolbox
from toolbox.demo.model import MarkerData

__all__ = ["read_c3d", "write_c3d", "c3d_labels", "NON_MARKER_GROUPS"]

#: POINT parameters listing labels that are model outputs, not marker positions
NON_MARKER_GROUPS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")


def _open(path: Path):
    import ezc3d

    src = str(path)
    if not path.is_file():
        raise DemonstrationError(src, "file", "not found")
    if path.stat().st_size < 512:
        raise DemonstrationError(src, "C3D", f"cannot be read: {path.stat().st_size} bytes, shorter than a C3D header (512)")
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if len(magic) < 2 or magic[1] != 0x50:
        raise DemonstrationError(src, "C3D", f"cannot be read: not a C3D file (byte 2 is {magic[1:2].hex() or 'missing'}, "
                                             "expected 0x50)")
    try:
        return ezc3d.c3d(src, extract_forceplat_data=False)
    except Exception as exc:  # ezc3d raises plain RuntimeError / IOError on malformed files
        raise DemonstrationError(src, "C3D", f"cannot be read ({type(exc).__name__}: {exc})") from None


def _declared_layout(path: Path, c) -> tuple[int, int, int] | None:
    """(first byte of the data section, bytes per frame, frames declared) from the file's own
    header: words 2 (points), 3 (analog samples per frame), 4 and 5 (first and last frame), 9
    (data start block); the word size from POINT:SCALE's sign (float 4 bytes, integer 2).
    ezc3d trims its header and POINT:FRAMES to what a truncated file holds, so the declared
    count is read from the bytes. None when the header cannot be decoded."""
    import struct

    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
            fh.seek(max(head[0] - 1, 0) * 512)
            pblock = fh.read(4)
        big = len(pblock) == 4 and pblock[3] == 86  # processor 84 Intel, 85 DEC, 86 MIPS (big-endian)
        w = struct.unpack((">" if big else "<") + "9H", head[:18])  # words 1..9 (7-8: the scale float)
        n_points, n_analog, first, last, block = w[1], w[2], w[3], w[4], w[8]
        scale = float((_values(c["parameters"]["POINT"], "SCALE") or [-1.0])[0])
        word = 4 if scale < 0 else 2
        declared = last - first + 1
        frames_param = int(float((_values(c["parameters"]["POINT"], "FRAMES") or [0])[0]))
        if last == 0xFFFF and frames_param > declared:  # more than 65535 frames: POINT:FRAMES holds the count
            declared = frames_param
        if block < 2 or declared < 0:
            return None
        return (block - 1) * 512, word * (4 * n_points + n_analog), declared
    except (KeyError, IndexError, ValueError, struct.error, TypeError):
        return None


def _check_length(path: Path, c, n_read: int) -> int:
    """The number of frames to keep. The header's declared frames when the file holds them all:
    bytes after them (padding beyond the last 512-byte block, extra frames) are ignored with a
    warning naming how many. A file that ends inside a frame before the declared last one is
    truncated (:class:`DemonstrationError`); one that ends exactly on a frame boundary before it
    (the Optotrak sample: header 1149 frames, 29 in the file) is read to its last whole frame
    with a warning, since a wrong header count and a cut between frames look the same."""
    src = str(path)
    layout = _declared_layout(path, c)
    if layout is None:
        return n_read
    start, frame_bytes, declared = layout
    size = path.stat().st_size
    need = start + declared * frame_bytes
    if size < need:
        whole, part = divmod(max(size - start, 0), frame_bytes) if frame_bytes else (0, 0)
        if part or not whole:
            raise DemonstrationError(src, "C3D", f"truncated: the header declares {declared} frames ({need} bytes) but "
                                                 f"the file has {size} bytes ({whole} whole frames and {part} bytes of "
                                                 "the next); the file was cut while being written or copied")
        warnings.warn(f"{src}: the header declares {declared} frames but the file holds {whole} whole frames, ending "
                      f"on a frame boundary (a wrong frame count, or a cut between frames); read the {whole}",
                      stacklevel=3)
        return min(whole, n_read)
    padded = -(-need // 512) * 512
    if size > padded:
        extra = size - need
        frames = extra // frame_bytes if frame_bytes else 0
        warnings.warn(f"{src}: {extra} bytes after the declared last frame (header frame {declared}; room for "
                      f"{frames} more frames) ignored; read the {declared} declared frames", stacklevel=3)
    return min(declared, n_read) if declared else n_read


def _values(group: dict, key: str) -> list:
    item = group.get(key)
    if not isinstance(item, dict):
        return []
    v = item.get("value")
    if isinstance(v, np.ndarray):
        return v.ravel().tolist()
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _clean(s) -> str:
    return str(s).replace("\x00", "").strip()


def _raw_labels(point: dict, n: int, src: str) -> list[str]:
    """The first ``n`` labels (LABELS, LABELS2, ...) as written, NULs and padding removed."""
    raw = _values(point, "LABELS")
    k = 2
    while f"LABELS{k}" in point:
        raw += _values(point, f"LABELS{k}")
        k += 1
    if len(raw) < n:
        warnings.warn(f"{src}: POINT:LABELS has {len(raw)} labels for {n} points; the others are named point<i>",
                      stacklevel=3)
    return [_clean(x) for x in raw[:n]] + [""] * max(0, n - len(raw))


def _unique(labels: list[str], src: str) -> list[str]:
    """Empty labels named ``point<i>``; duplicates suffixed ``_2``, ``_3`` ... with a warning."""
    out: list[str] = []
    taken: set[str] = set()
    for i, lab in enumerate(labels):
        lab = lab or f"point{i}"
        if lab in taken:
            k = 2
            while f"{lab}_{k}" in taken or f"{lab}_{k}" in labels:
                k += 1
            warnings.warn(f"{src}: point {i}: duplicate label '{lab}' kept as '{lab}_{k}'", stacklevel=3)
            lab = f"{lab}_{k}"
        taken.add(lab)
        out.append(lab)
    return out


def _unit_scales(point: dict, n: int, src: str) -> np.ndarray:
    """Metres per unit for each of the ``n`` points: one unit string for all (NUL/space padded),
    one per point (an array, or one string of space-separated units)."""
    tokens = [t for u in _values(point, "UNITS") for t in _clean(u).split()]
    if not tokens:
        warnings.warn(f"{src}: POINT:UNITS is missing or empty; assuming mm", stacklevel=3)
        tokens = ["mm"]
    if len(set(tokens)) == 1:
        return np.full(n, length_scale(tokens[0], src, "POINT:UNITS"))
    if len(tokens) < n:
        raise DemonstrationError(src, "POINT:UNITS", f"has {len(tokens)} different unit strings for {n} points; "
                                                     "expected one, or one per point")
    return np.array([length_scale(u, src, f"POINT:UNITS[{i}]") for i, u in enumerate(tokens[:n])])


def _up_forward(point: dict, up: str | None, forward: str | None) -> tuple[str | None, str | None]:
    """The up and forward axes from the arguments, else POINT:Y_SCREEN / X_SCREEN (None where
    neither says)."""
    if up is not None:
        return up, forward
    ys = [_clean(v) for v in _values(point, "Y_SCREEN")]
    xs = [_clean(v) for v in _values(point, "X_SCREEN")]
    if not ys or not ys[0]:
        return None, forward
    up = ys[0].lstrip("+-")
    if forward is None and xs and xs[0] and xs[0].lstrip("+-").lower() != up.lower():
        forward = xs[0].lstrip("+-")
    return up, forward


def _frame(point: dict, src: str, file_pos: dict[str, np.ndarray], index: dict[str, int], units, up_axis,
           forward_axis, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(metres per unit of each of the ``n`` points, rotation to the toolbox's axes): the
    arguments (side file), else the file's POINT:UNITS / Y_SCREEN / X_SCREEN, else inferred
    from the skeleton (:mod:`toolbox.demo.infer`, warned), else mm and +Z (warned).
    ``file_pos``: the markers in the file's units and axes, ``index`` their point indices."""
    from toolbox.demo.infer import infer_frame, inferred_warning

    stated_units = units is not None or any(_clean(u) for u in _values(point, "UNITS"))
    up, forward = _up_forward(point, up_axis, forward_axis)
    keys = ("up_axis" if up_axis is not None else "POINT:Y_SCREEN",
            "forward_axis" if forward_axis is not None else "POINT:X_SCREEN")
    for value, key in zip((up, forward), keys):
        if value is not None:
            parse_axis(value, src, key)  # a bad axis is an error before anything is inferred
    scales = None
    if units is not None:
        scales = np.full(n, length_scale(units, src, "units"))
    elif stated_units:
        scales = _unit_scales(point, n, src)
    if scales is None or up is None or forward is None:
        pos = file_pos if scales is None else {k: v * scales[index[k]] for k, v in file_pos.items()}
        inf = infer_frame(pos, None if scales is None else 1.0, up, forward, default_up="z", default_units=0.001)
        msg = inferred_warning(src, inf)
        if msg:
            warnings.warn(msg, stacklevel=3)
        if scales is None:
            if inf.units is None:
                warnings.warn(f"{src}: POINT:UNITS is missing or empty and no unit makes the skeleton 1.4-2.1 m "
                              "tall; assuming mm. Set units in the side file if it is not", stacklevel=3)
            scales = np.full(n, inf.units or 0.001)
        up = up or inf.up
        forward = forward or inf.forward
        if up is None:
            warnings.warn(f"{src}: the file does not say which axis is up (no POINT:Y_SCREEN); assuming +Z. "
                          "Set up_axis in the side file if it is not", stacklevel=3)
            up = "z"
    return scales, axes_matrix(up, forward, src, keys)


def c3d_labels(path: Path | str) -> list[str]:
    """Marker labels of a C3D file (points, duplicates suffixed; model outputs left out)."""
    c = _open(Path(path))
    point = c["parameters"]["POINT"]
    n = int(c["data"]["points"].shape[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = _raw_labels(point, n, str(path))
        labels = _unique(raw, str(path))
    other = {_clean(x) for g in NON_MARKER_GROUPS for x in _values(point, g)}
    return [lab for lab, r in zip(labels, raw) if r not in other]


def read_c3d(path: Path | str, up_axis: str | None = None, forward_axis: str | None = None,
             units=None, keep: tuple[str, ...] | list[str] = ()) -> MarkerData:
    """Markers of a C3D file [m], toolbox axes (x forward, y left, z up).

    ``units`` (a unit name or metres per unit) overrides POINT:UNITS; ``up_axis`` /
    ``forward_axis`` override POINT:Y_SCREEN / X_SCREEN; ``keep``: file labels that must not be
    dropped (a never-visible one is then an error)."""
    path = Path(path)
    src = str(path)
    c = _open(path)
    point = c["parameters"]["POINT"]
    data = np.asarray(c["data"]["points"], dtype=float)  # (4, n, T)
    n, T = int(data.shape[1]), int(data.shape[2])
    if T == 0:
        raise DemonstrationError(src, "C3D", "has no frames")
    keep_frames = _check_length(path, c, T)
    if keep_frames < T:  # a reader that took frames beyond the declared last one
        data, T = data[:, :, :keep_frames], keep_frames
    if n == 0:
        raise DemonstrationError(src, "C3D", "has no points (POINT:USED = 0)")
    rate = float(c["header"]["points"]["frame_rate"]) or float((_values(point, "RATE") or [0])[0])
    if not rate > 0:
        raise DemonstrationError(src, "POINT:RATE", f"expected a positive frame rate [Hz], got {rate}")
    raw = _raw_labels(point, n, src)
    labels = _unique(raw, src)
    resid = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float).reshape(n, -1)[:, :T] if \
        "meta_points" in c["data"] else np.zeros((n, T))
    other_labels = {}
    for g in NON_MARKER_GROUPS:
        for x in _values(point, g):
            if _clean(x):
                other_labels[_clean(x)] = g.lower()
    file_pos: dict[str, np.ndarray] = {}
    index: dict[str, int] = {}
    other: dict[str, np.ndarray] = {}
    other_kinds: dict[str, str] = {}
    dropped = []
    for i, lab in enumerate(labels):
        xyz = data[:3, i, :].T.copy()
        xyz[resid[i] < 0] = np.nan
        if raw[i] in other_labels:
            other[lab] = xyz
            other_kinds[lab] = other_labels[raw[i]]
            continue
        if np.all(np.isnan(xyz)):
            if lab in keep:
                raise DemonstrationError(src, f"marker '{lab}'", "is never visible (every sample missing), but the "
                                                                 "marker mapping needs it")
            dropped.append(lab)
            continue
        file_pos[lab], index[lab] = xyz, i
    scales, R = _frame(point, src, file_pos, index, units, up_axis, forward_axis, n)
    positions = {lab: to_toolbox(xyz, R, scales[index[lab]]) for lab, xyz in file_pos.items()}
    for lab in dropped:
        warnings.warn(f"{src}: marker '{lab}' is never visible (all {T} samples missing); dropped", stacklevel=2)
    if not positions:
        raise DemonstrationError(src, "POINT", f"no marker with a valid sample among {n} points")
    first = int(c["header"]["points"].get("first_frame", 0))
    times = (first + np.arange(T)) / rate
    return MarkerData(times, positions, rate, src, other, other_kinds)


def write_c3d(markers: MarkerData, path: Path | str) -> Path:
    """Markers as a C3D file: float points in millimetres, Z up (POINT:X_SCREEN +X, Y_SCREEN
    +Z), missing samples invalid; the first frame's time is not stored (times start at 0)."""
    import ezc3d

    path = Path(path)
    names = markers.names
    T = markers.times.size
    pts = np.ones((4, len(names), T))
    for i, n in enumerate(names):
        pts[:3, i, :] = markers.positions[n].T * 1000.0
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(markers.rate_hz)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c["data"]["points"] = pts
    c.add_parameter("POINT", "UNITS", ["mm"])
    c.add_parameter("POINT", "X_SCREEN", ["+X"])
    c.add_parameter("POINT", "Y_SCREEN", ["+Z"])
    c.write(str(path))
    return path
