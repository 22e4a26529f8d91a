"""C3D marker files through the ``c3d`` package (PyPI). Points are stored in millimetres,
Z up; an occluded sample has a negative residual."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import DemonstrationError
from .model import MarkerData

__all__ = ["read_c3d", "write_c3d"]

_UNIT_SCALE = {"mm": 0.001, "cm": 0.01, "m": 1.0}


def write_c3d(markers: MarkerData, path: Path | str) -> Path:
    import c3d

    path = Path(path)
    names = markers.names
    writer = c3d.Writer(point_rate=float(markers.rate_hz), point_units="mm  ")
    writer.set_point_labels(names)
    frames = []
    for k in range(markers.times.size):
        pts = np.zeros((len(names), 5), dtype=np.float32)
        for i, n in enumerate(names):
            p = markers.positions[n][k]
            if np.isnan(p).any():
                pts[i, 3] = -1.0
            else:
                pts[i, :3] = p * 1000.0
        frames.append((pts, np.zeros((0, 0), dtype=np.float32)))
    writer.add_frames(frames)
    with open(path, "wb") as fh, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "No analog data found" is expected
        writer.write(fh)
    return path


def read_c3d(path: Path | str) -> MarkerData:
    import c3d

    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise DemonstrationError(src, "file", "not found")
    try:
        with open(path, "rb") as fh, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "No analog data found" is expected for marker files
            reader = c3d.Reader(fh)
            names = [str(n).strip() for n in reader.point_labels]
            units = reader.get("POINT:UNITS").string_value.strip().lower() if reader.get("POINT:UNITS") else "mm"
            rate = float(reader.point_rate)
            frames = [points.copy() for _, points, _ in reader.read_frames()]
    except Exception as exc:
        raise DemonstrationError(src, "C3D", f"cannot be read ({type(exc).__name__}: {exc})") from None
    if units not in _UNIT_SCALE:
        raise DemonstrationError(src, "POINT:UNITS", f"unknown units {units!r}; expected mm, cm or m")
    if not frames:
        raise DemonstrationError(src, "C3D", "has no frames")
    data = np.stack(frames)  # (T, n, 5)
    scale = _UNIT_SCALE[units]
    pos = {}
    for i, n in enumerate(names):
        p = data[:, i, :3].astype(float) * scale
        p[data[:, i, 3] < 0] = np.nan
        pos[n] = p
    times = np.arange(len(frames)) / rate
    return MarkerData(times, pos, rate, src)
