"""OptiTrack Motive CSV export (marker data), read and write.

Layout of a Motive export (format version 1.2x):

    Format Version,1.23,Take Name,...,Export Frame Rate,120.000000,...,Length Units,Meters,...
    <empty line>
    ,Type,Marker,Marker,Marker,...
    ,Name,l_knee,l_knee,l_knee,...
    ,ID,1,1,1,...
    ,,Position,Position,Position,...
    Frame,Time (Seconds),X,Y,Z,X,Y,Z,...
    0,0.000000,0.123456,0.456789,...

Occluded samples are empty cells. Motive is Y-up (right-handed); the toolbox is Z-up: a Motive
point (X, Y, Z) is the toolbox point (x, y, z) = (Z, X, Y) (a cyclic permutation, which keeps
handedness). Length units "Meters" or "Millimeters" (also "Centimeters").
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.model import MarkerData

__all__ = ["read_motive_csv", "write_motive_csv", "UNITS"]

UNITS = {"meters": 1.0, "centimeters": 0.01, "millimeters": 0.001}


def _to_zup(p_yup: np.ndarray) -> np.ndarray:
    return p_yup[..., [2, 0, 1]]


def _to_yup(p_zup: np.ndarray) -> np.ndarray:
    return p_zup[..., [1, 2, 0]]


def read_motive_csv(path: Path | str) -> MarkerData:
    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise DemonstrationError(src, "file", "not found")
    rows = list(csv.reader(io.StringIO(path.read_text(errors="replace"))))
    if not rows or not rows[0] or rows[0][0] != "Format Version":
        raise DemonstrationError(src, "line 1", "not a Motive CSV export: expected it to start with 'Format Version'")
    header = dict(zip(rows[0][0::2], rows[0][1::2]))
    units_name = header.get("Length Units", "Meters").strip().lower()
    if units_name not in UNITS:
        raise DemonstrationError(src, "header 'Length Units'",
                                 f"unknown units {header.get('Length Units')!r}; expected one of Meters, Centimeters, Millimeters")
    scale = UNITS[units_name]
    try:
        rate = float(header.get("Export Frame Rate") or header.get("Capture Frame Rate"))
    except (TypeError, ValueError):
        raise DemonstrationError(src, "header 'Export Frame Rate'", "missing or not a number") from None

    def find(label: str, col: int = 1) -> int:
        for i, r in enumerate(rows[:12]):
            if len(r) > col and r[col] == label:
                return i
        raise DemonstrationError(src, f"header row '{label}'", "missing: the file is truncated or not a marker export")

    i_type, i_name = find("Type"), find("Name")
    i_axes = find("Time (Seconds)")
    types, names, axes = rows[i_type], rows[i_name], rows[i_axes]
    columns: dict[str, dict[str, int]] = {}
    for c in range(2, len(axes)):
        if c < len(types) and types[c] == "Marker":
            columns.setdefault(names[c], {})[axes[c]] = c
    if not columns:
        raise DemonstrationError(src, "row 'Type'", "has no Marker columns")
    for name, cols in columns.items():
        if set(cols) != {"X", "Y", "Z"}:
            raise DemonstrationError(src, f"marker '{name}'", f"expected X, Y, Z position columns, got {sorted(cols)}")
    data = [r for r in rows[i_axes + 1:] if r and any(x.strip() for x in r)]
    if not data:
        raise DemonstrationError(src, "data", "no frames after the header")
    width = len(axes)
    times = np.empty(len(data))
    pos = {n: np.full((len(data), 3), np.nan) for n in columns}
    for k, r in enumerate(data):
        line = i_axes + 2 + k
        if len(r) < width:
            raise DemonstrationError(src, f"line {line}", f"has {len(r)} columns, expected {width} (truncated file?)")
        try:
            times[k] = float(r[1])
            for name, cols in columns.items():
                vals = [r[cols[a]] for a in "XYZ"]
                if all(v.strip() for v in vals):
                    pos[name][k] = [float(v) for v in vals]
        except ValueError as exc:
            raise DemonstrationError(src, f"line {line}", f"not a number: {exc}") from None
    pos = {n: _to_zup(p) * scale for n, p in pos.items()}
    return MarkerData(times, pos, rate, src)


def write_motive_csv(markers: MarkerData, path: Path | str, units: str = "Meters", take: str = "synthetic") -> Path:
    path = Path(path)
    scale = 1.0 / UNITS[units.lower()]
    names = markers.names
    n = markers.times.size
    head = ["Format Version", "1.23", "Take Name", take, "Capture Frame Rate", f"{markers.rate_hz:.6f}",
            "Export Frame Rate", f"{markers.rate_hz:.6f}", "Total Frames in Take", str(n),
            "Total Exported Frames", str(n), "Rotation Type", "Quaternion", "Length Units", units,
            "Coordinate Space", "Global"]
    decimals = 6 if units.lower() == "meters" else 3
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(head)
    w.writerow([])
    w.writerow(["", "Type"] + ["Marker"] * (3 * len(names)))
    w.writerow(["", "Name"] + [m for m in names for _ in range(3)])
    w.writerow(["", "ID"] + [str(i + 1) for i in range(len(names)) for _ in range(3)])
    w.writerow(["", ""] + ["Position"] * (3 * len(names)))
    w.writerow(["Frame", "Time (Seconds)"] + ["X", "Y", "Z"] * len(names))
    yup = {m: _to_yup(markers.positions[m]) * scale for m in names}
    for k in range(n):
        row = [str(k), f"{markers.times[k]:.6f}"]
        for m in names:
            p = yup[m][k]
            row += ["", "", ""] if np.isnan(p).any() else [f"{v:.{decimals}f}" for v in p]
        w.writerow(row)
    path.write_text(buf.getvalue())
    return path
