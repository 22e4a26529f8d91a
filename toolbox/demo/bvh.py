"""Biovision Hierarchy (BVH) motion files: a skeleton hierarchy and per-frame channel values.

Layout::

    HIERARCHY
    ROOT Hips
    {
        OFFSET 0 0 0
        CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
        JOINT LeftUpLeg
        {
            OFFSET 1.36 -1.79 0.84
            CHANNELS 3 Zrotation Yrotation Xrotation
            End Site
            {
                OFFSET 0 0 1.19
            }
        }
    }
    MOTION
    Frames: 4511
    Frame Time: .0083333
    <one line per frame: every joint's channels, in hierarchy order>

Forward kinematics: a joint's local transform is a translation by its OFFSET plus its position
channels, then its rotation channels applied in the order they are declared (``Zrotation
Yrotation Xrotation`` is R = Rz(a) Ry(b) Rx(c), angles in degrees). A joint's world position is
its parent's world transform applied to that translation. Every joint (and every End Site,
named ``<joint>_End``) becomes a "marker" at its world position, so the rest of the toolbox
treats a BVH file like a marker recording. BVH files carry neither units nor axes: they come
from the side file (``units``, ``up_axis``, ``forward_axis``) or, on import without them, are
inferred from the skeleton (:mod:`toolbox.demo.infer`; Y up when the head and feet are not
found, as most BVH exporters write).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.axes import CMU_UNITS, axes_matrix, to_toolbox
from toolbox.demo.model import MarkerData

__all__ = ["BVHJoint", "BVHMotion", "parse_bvh", "bvh_positions", "read_bvh", "bvh_markers", "write_bvh", "CMU_UNITS",
           "looks_like_cmu"]

_CMU_JOINTS = {"LHipJoint", "RHipJoint", "LowerBack", "Neck1", "LFingers", "RFingers"}


def looks_like_cmu(names) -> bool:
    """True for the CMU skeleton's joint names (LHipJoint, LowerBack, Neck1, LFingers, ...)."""
    return _CMU_JOINTS <= set(names)

_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


@dataclass
class BVHJoint:
    """One joint (or End Site: no channels, ``end=True``) of the hierarchy. ``offset`` is in the
    file's units; ``parent`` is the index of the parent joint (-1 for the root)."""

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...] = ()
    end: bool = False
    first_channel: int = 0


@dataclass
class BVHMotion:
    """A parsed BVH file: joints in hierarchy order (parents first), ``frame_time`` [s] and the
    motion ``values`` (frames, channels) in the file's units and degrees."""

    source: str
    joints: list[BVHJoint]
    frame_time: float
    values: np.ndarray
    hierarchy_text: str = field(default="", repr=False)

    @property
    def rate_hz(self) -> float:
        rate = 1.0 / self.frame_time
        return float(round(rate)) if abs(rate - round(rate)) < 0.01 else rate

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]


def _tokens(text: str):
    for lineno, line in enumerate(text.splitlines(), 1):
        for tok in line.split():
            yield tok, lineno


def parse_bvh(path: Path | str) -> BVHMotion:
    """Read the hierarchy and the motion block; every structural problem raises
    :class:`DemonstrationError` with the line number."""
    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise DemonstrationError(src, "file", "not found")
    text = path.read_text(errors="replace")
    head, sep, motion = text.partition("MOTION")
    if not head.lstrip().startswith("HIERARCHY"):
        raise DemonstrationError(src, "line 1", "not a BVH file: expected it to start with 'HIERARCHY'")
    if not sep:
        raise DemonstrationError(src, "MOTION", "missing: the file has a hierarchy but no motion block (truncated?)")
    toks = list(_tokens(head))
    joints: list[BVHJoint] = []
    stack: list[int] = []
    n_channels = 0
    i = 1  # after HIERARCHY

    def expect(cond: bool, what: str):
        line = toks[min(i, len(toks) - 1)][1]
        if not cond:
            got = toks[i][0] if i < len(toks) else "end of hierarchy"
            raise DemonstrationError(src, f"line {line}", f"expected {what}, got {got!r}")

    def number(k: int) -> float:
        tok, line = toks[k] if k < len(toks) else ("end of hierarchy", toks[-1][1])
        try:
            return float(tok)
        except ValueError:
            raise DemonstrationError(src, f"line {line}", f"expected a number, got {tok!r}") from None

    while i < len(toks):
        tok = toks[i][0]
        if tok in ("ROOT", "JOINT") or (tok == "End" and i + 1 < len(toks) and toks[i + 1][0] == "Site"):
            if tok == "ROOT" and joints:
                expect(not stack, "one ROOT (a second skeleton is not supported)")
            if tok == "JOINT":
                expect(bool(stack), "JOINT inside a joint's braces")
            end = tok == "End"
            parent = stack[-1] if stack else -1
            expect(end or i + 1 < len(toks), "a joint name")
            name = f"{joints[parent].name}_End" if end else toks[i + 1][0]
            i += 2
            expect(i < len(toks) and toks[i][0] == "{", "'{'")
            i += 1
            expect(i < len(toks) and toks[i][0] == "OFFSET", "OFFSET x y z")
            offset = np.array([number(i + 1), number(i + 2), number(i + 3)])
            i += 4
            channels: tuple[str, ...] = ()
            if not end:
                expect(i < len(toks) and toks[i][0] == "CHANNELS", "CHANNELS n ...")
                try:
                    n = int(toks[i + 1][0])
                except (ValueError, IndexError):
                    i += 1
                    expect(False, "a channel count")
                channels = tuple(t for t, _ in toks[i + 2:i + 2 + n])
                for c in channels:
                    if c not in _CHANNELS:
                        i += 2
                        raise DemonstrationError(src, f"line {toks[i][1]}", f"joint '{name}': unknown channel {c!r}; "
                                                                            f"expected {', '.join(_CHANNELS)}")
                i += 2 + n
            if name in [j.name for j in joints]:
                raise DemonstrationError(src, f"line {toks[i - 1][1]}", f"duplicate joint name '{name}'")
            joints.append(BVHJoint(name, parent, offset, channels, end, n_channels))
            n_channels += len(channels)
            stack.append(len(joints) - 1)
        elif tok == "}":
            expect(bool(stack), "a joint before '}'")
            stack.pop()
            i += 1
        else:
            expect(False, "ROOT, JOINT, End Site or '}'")
    if not joints:
        raise DemonstrationError(src, "HIERARCHY", "has no ROOT joint")
    if stack:
        raise DemonstrationError(src, "HIERARCHY", f"joint '{joints[stack[-1]].name}' has no closing '}}'")
    head_lines = head.count("\n") + 1
    lines = motion.splitlines()
    try:
        frames_line = next(k for k, ln in enumerate(lines) if ln.strip())
        key, _, val = lines[frames_line].partition(":")
        if key.strip() != "Frames":
            raise ValueError
        n_frames = int(val)
        key, _, val = lines[frames_line + 1].partition(":")
        if key.strip() != "Frame Time":
            raise ValueError
        frame_time = float(val)
    except (StopIteration, ValueError, IndexError):
        raise DemonstrationError(src, f"line {head_lines + 1}",
                                 "expected 'Frames: N' and 'Frame Time: seconds' after MOTION") from None
    if not frame_time > 0:
        raise DemonstrationError(src, "Frame Time", f"expected a positive frame time [s], got {frame_time}")
    first = frames_line + 2
    rows = [ln for ln in lines[first:] if ln.strip()]
    if len(rows) < n_frames:
        raise DemonstrationError(src, "MOTION", f"declares {n_frames} frames but has {len(rows)} (truncated file?)")
    rows = rows[:n_frames]
    values = np.empty((n_frames, n_channels))
    for k, row in enumerate(rows):
        parts = row.split()
        if len(parts) != n_channels:
            raise DemonstrationError(src, f"line {head_lines + first + k}",
                                     f"frame {k} has {len(parts)} values, expected {n_channels} (one per channel)")
        try:
            values[k] = [float(x) for x in parts]
        except ValueError as exc:
            raise DemonstrationError(src, f"line {head_lines + first + k}", f"not a number: {exc}") from None
    return BVHMotion(src, joints, frame_time, values, head.rstrip() + "\n")


def _rot(axis: str, deg: np.ndarray) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i = "XYZ".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    R[..., i, i] = 1.0
    R[..., j, j] = c
    R[..., k, k] = c
    R[..., k, j] = s
    R[..., j, k] = -s
    return R


def bvh_positions(motion: BVHMotion) -> dict[str, np.ndarray]:
    """World positions (frames, 3) of every joint and End Site, in the file's units and axes."""
    T = motion.values.shape[0]
    Rw: list[np.ndarray] = []
    pw: list[np.ndarray] = []
    out = {}
    for j in motion.joints:
        trans = np.broadcast_to(j.offset, (T, 3)).copy()
        R = np.broadcast_to(np.eye(3), (T, 3, 3)).copy()
        for c_index, ch in enumerate(j.channels):
            v = motion.values[:, j.first_channel + c_index]
            if ch.endswith("position"):
                trans[:, "XYZ".index(ch[0])] += v
            else:
                R = R @ _rot(ch[0], v)
        if j.parent < 0:
            p, Rj = trans, R
        else:
            p = pw[j.parent] + np.einsum("tij,tj->ti", Rw[j.parent], trans)
            Rj = Rw[j.parent] @ R
        Rw.append(Rj)
        pw.append(p)
        out[j.name] = p
    return out


def read_bvh(path: Path | str, units=1.0, up_axis: str = "y", forward_axis: str | None = None) -> MarkerData:
    """Joint world positions as markers [m], toolbox axes (x forward, y left, z up).

    ``units``: metres per file unit or a unit name (BVH files do not say); ``up_axis`` and
    ``forward_axis``: signed axis names of the file (see :mod:`toolbox.demo.axes`)."""
    return bvh_markers(parse_bvh(path), units, up_axis, forward_axis)


def bvh_markers(motion: BVHMotion, units=1.0, up_axis: str = "y", forward_axis: str | None = None,
                positions: dict[str, np.ndarray] | None = None) -> MarkerData:
    """:func:`read_bvh` on a parsed file; ``positions``: its :func:`bvh_positions` (file units
    and axes) when already computed."""
    from toolbox.demo.axes import length_scale

    scale = length_scale(units, motion.source, "units")
    R = axes_matrix(up_axis, forward_axis, motion.source)
    raw = bvh_positions(motion) if positions is None else positions
    pos = {n: to_toolbox(p, R, scale) for n, p in raw.items()}
    times = np.arange(motion.values.shape[0]) / motion.rate_hz
    return MarkerData(times, pos, motion.rate_hz, motion.source)


def write_bvh(motion: BVHMotion, path: Path | str, frames: slice | np.ndarray | None = None,
              header_comment: str = "") -> Path:
    """Write ``motion`` (optionally a subset of frames, e.g. ``slice(a, b, step)``: the frame
    time is multiplied by the step) with its original hierarchy text. BVH has no comment syntax,
    so ``header_comment`` is ignored here; attribution belongs in the side file."""
    path = Path(path)
    step = 1
    values = motion.values
    if frames is not None:
        values = values[frames]
        if isinstance(frames, slice) and frames.step:
            step = frames.step
    lines = [motion.hierarchy_text.rstrip(), "MOTION", f"Frames: {values.shape[0]}",
             f"Frame Time: {motion.frame_time * step:.7f}"]
    lines += [" ".join(f"{x:.4f}".rstrip("0").rstrip(".") if x != 0 else "0" for x in row) for row in values]
    path.write_text("\n".join(lines) + "\n")
    return path
