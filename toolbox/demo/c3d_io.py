"""C3D files through ezc3d (pyomeca's maintained reader and writer).

What the reader takes from the file itself:

- **points**: ``POINT:USED`` of them; their labels are the first USED entries of
  ``POINT:LABELS`` (then ``LABELS2``, ``LABELS3`` ... for files with more than 255 points).
  Labels declared beyond USED are not points. An empty label becomes ``point<i>``; a duplicate
  label is kept as a distinct marker with a suffix (``LKNE``, ``LKNE_2``), with a warning.
- **non-marker points**: labels listed in ``POINT:ANGLES``, ``FORCES``, ``MOMENTS``, ``POWERS``,
  ``SCALARS`` or ``REACTIONS`` (Vicon model outputs) are kept apart, in
  :attr:`MarkerData.other` (file units, not converted), never among the markers.
- **units**: ``POINT:UNITS``, NUL- or space-padded, one string or one per point (mm, cm, m).
- **time**: the first frame's index (``header first_frame``, as ezc3d reports it) over the rate:
  a recording starting at frame 704 at 200 Hz starts at 3.52 s.
- **missing samples**: a residual < 0 (ezc3d gives NaN) is NaN.
- **never-visible markers** are dropped with a warning (unless listed in ``keep``: then it is an
  error, since the mapping needs them).
- **broken files**: empty, shorter than a header, a wrong magic byte, unreadable by ezc3d, or
  truncated (more than one 512-byte block left after the last whole frame: ezc3d trims its own
  header to what it could read, so this is checked from the file size) raise
  :class:`DemonstrationError`.
- **up axis**: ``POINT:Y_SCREEN`` names the axis drawn vertically (its letter is used, not its
  sign: Qualisys writes ``-Z`` for a Z-up lab), with ``POINT:X_SCREEN`` as the forward axis when it
  is perpendicular to it; without Y_SCREEN, Z up is assumed with a warning. ``up_axis`` /
  ``forward_axis`` arguments (from the side file) override the file.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.axes import axes_matrix, length_scale, to_toolbox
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


def _leftover_bytes(path: Path, c, n_points: int, n_frames: int) -> int | None:
    """Bytes of the file's data section beyond the ``n_frames`` frames ezc3d read (ezc3d trims
    its header and POINT:FRAMES to what a truncated file holds, so this is checked from the file
    size). A complete file leaves only its last block's padding (at most 512 bytes); a
    truncated one leaves a partial frame. None when the layout cannot be computed."""
    import struct

    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
            fh.seek(max(head[0] - 1, 0) * 512)
            pblock = fh.read(4)
        big = len(pblock) == 4 and pblock[3] == 86  # processor 84 Intel, 85 DEC, 86 MIPS (big-endian)
        start = (struct.unpack(">H" if big else "<H", head[16:18])[0] - 1) * 512
        params = c["parameters"]
        scale = float((_values(params["POINT"], "SCALE") or [-1.0])[0])
        word = 4 if scale < 0 else 2
        analog = c["header"].get("analogs", {})
        n_analog = int(analog.get("size", 0) or 0)
        a_rate, p_rate = float(analog.get("frame_rate", 0) or 0), float(c["header"]["points"]["frame_rate"] or 0)
        per_frame = int(round(a_rate / p_rate)) if n_analog and p_rate else 0
        frame_bytes = word * (4 * n_points + n_analog * per_frame)
        return path.stat().st_size - start - n_frames * frame_bytes
    except (KeyError, IndexError, ValueError, struct.error, ZeroDivisionError, TypeError):
        return None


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


def _up_forward(point: dict, src: str, up: str | None, forward: str | None) -> tuple[str, str | None]:
    if up is not None:
        return up, forward
    ys = [_clean(v) for v in _values(point, "Y_SCREEN")]
    xs = [_clean(v) for v in _values(point, "X_SCREEN")]
    if not ys or not ys[0]:
        warnings.warn(f"{src}: the file does not say which axis is up (no POINT:Y_SCREEN); assuming +Z. "
                      "Set up_axis in the side file if it is not", stacklevel=3)
        return "z", forward
    up = ys[0].lstrip("+-")
    if forward is None and xs and xs[0] and xs[0].lstrip("+-").lower() != up.lower():
        forward = xs[0].lstrip("+-")
    return up, forward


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
    left = _leftover_bytes(path, c, n, T)
    if left is not None and left > 512:
        raise DemonstrationError(src, "C3D", f"truncated: {left} bytes after the last whole frame ({T} frames read); "
                                             "the file was cut while being written or copied")
    if n == 0:
        raise DemonstrationError(src, "C3D", "has no points (POINT:USED = 0)")
    rate = float(c["header"]["points"]["frame_rate"]) or float((_values(point, "RATE") or [0])[0])
    if not rate > 0:
        raise DemonstrationError(src, "POINT:RATE", f"expected a positive frame rate [Hz], got {rate}")
    raw = _raw_labels(point, n, src)
    labels = _unique(raw, src)
    scales = np.full(n, length_scale(units, src, "units")) if units is not None else _unit_scales(point, n, src)
    up, forward = _up_forward(point, src, up_axis, forward_axis)
    keys = ("up_axis" if up_axis is not None else "POINT:Y_SCREEN",
            "forward_axis" if forward_axis is not None else "POINT:X_SCREEN")
    R = axes_matrix(up, forward, src, keys)
    resid = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float).reshape(n, T) if \
        "meta_points" in c["data"] else np.zeros((n, T))
    other_labels = {}
    for g in NON_MARKER_GROUPS:
        for x in _values(point, g):
            if _clean(x):
                other_labels[_clean(x)] = g.lower()
    positions: dict[str, np.ndarray] = {}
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
        positions[lab] = to_toolbox(xyz, R, scales[i])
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
