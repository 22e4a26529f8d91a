"""Marker mapping: the toolbox's body-part names <- a recording's labels.

The toolbox names the body parts it uses (:data:`TOOLBOX_MARKERS`): the contact parts
(ankles, knees, wrists, elbows, mapped to contact sites by robot.yaml's
``demonstration_markers``) and the parts that draw the skeleton and give the base hint (hips,
shoulders, head). A side file's ``markers: {l_knee: LKNE, ...}`` renames the recording's labels
to these names when it is loaded (:func:`apply_mapping`); every other label is kept as it is.
:func:`suggest_mapping` proposes a mapping from a file's labels for the common conventions
(Vicon Plug-in Gait, CMU / BVH joint names, OptiTrack Motive skeleton markers, ISB anatomical
labels as in Qualisys' sets), and :func:`side_file_skeleton` writes a side file to edit
(``climb demo map FILE``).
"""
from __future__ import annotations

import difflib
import warnings
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.model import MarkerData

__all__ = ["TOOLBOX_MARKERS", "CONVENTIONS", "apply_mapping", "suggest_mapping", "recording_labels",
           "side_file_skeleton", "did_you_mean"]

#: body part -> what it stands for
TOOLBOX_MARKERS: dict[str, str] = {
    "l_ankle": "left ankle (lateral malleolus / BVH foot joint)", "r_ankle": "right ankle",
    "l_knee": "left knee (lateral epicondyle / BVH leg joint)", "r_knee": "right knee",
    "l_hip": "left hip (ASIS / BVH up-leg joint)", "r_hip": "right hip",
    "l_wrist": "left wrist (radial styloid / BVH hand joint)", "r_wrist": "right wrist",
    "l_elbow": "left elbow (lateral epicondyle / BVH forearm joint)", "r_elbow": "right elbow",
    "l_shoulder": "left shoulder (acromion / BVH arm joint)", "r_shoulder": "right shoulder",
    "head": "head (top or front)",
}

# convention -> body part -> candidate labels (first found wins; compared case-insensitively,
# after any "Subject:" prefix); "{S}" is L or R, "{Side}" Left or Right, "{s}" l or r.
_PATTERNS: dict[str, dict[str, list[str]]] = {
    "Plug-in Gait (Vicon)": {
        "ankle": ["{S}ANK"], "knee": ["{S}KNE"], "hip": ["{S}ASI"], "wrist": ["{S}WRA", "{S}WRB", "{S}WRI"],
        "elbow": ["{S}ELB"], "shoulder": ["{S}SHO"], "head": ["LFHD", "RFHD", "HEAD"]},
    "CMU / BVH joints": {
        "ankle": ["{Side}Foot", "{Side}Ankle"], "knee": ["{Side}Leg", "{Side}Knee", "{Side}LowerLeg", "{Side}Shin"],
        "hip": ["{Side}UpLeg", "{Side}Hip", "{Side}Thigh", "{Side}UpperLeg"],
        "wrist": ["{Side}Hand", "{Side}Wrist"], "elbow": ["{Side}ForeArm", "{Side}Elbow", "{Side}LowerArm"],
        "shoulder": ["{Side}Arm", "{Side}UpperArm", "{Side}Shoulder"], "head": ["Head", "Head_End"]},
    "OptiTrack Motive skeleton": {
        "ankle": ["{S}AnkleOut", "{S}Ankle"], "knee": ["{S}KneeOut", "{S}Knee"], "hip": ["Waist{S}Front", "{S}Hip"],
        "wrist": ["{S}WristOut", "{S}WristIn", "{S}Wrist"], "elbow": ["{S}ElbowOut", "{S}Elbow"],
        "shoulder": ["{S}ShoulderTop", "{S}Shoulder"], "head": ["HeadTop", "HeadFront"]},
    "ISB anatomical (Qualisys)": {
        "ankle": ["{S}_FAL", "{S}_LM"], "knee": ["{S}_FLE", "{S}_LE"], "hip": ["{S}_IAS", "{S}_ASIS"],
        "wrist": ["{S}_RSP", "{S}_US"], "elbow": ["{S}_HLE", "{S}_LHE"], "shoulder": ["{S}_SAE", "{S}_SAJ", "{S}_AC"],
        "head": ["HEAD", "L_HDF", "R_HDF"]},
    "toolbox": {part: [f"{{s}}_{part}"] for part in ("ankle", "knee", "hip", "wrist", "elbow", "shoulder")}
    | {"head": ["head"]},
}

#: convention -> body part -> candidates, expanded per side
CONVENTIONS: dict[str, dict[str, list[str]]] = {}
for _conv, _parts in _PATTERNS.items():
    CONVENTIONS[_conv] = {}
    for _part, _cands in _parts.items():
        if _part == "head":
            CONVENTIONS[_conv]["head"] = list(_cands)
            continue
        for _s, _S, _Side in (("l", "L", "Left"), ("r", "R", "Right")):
            CONVENTIONS[_conv][f"{_s}_{_part}"] = [c.format(s=_s, S=_S, Side=_Side) for c in _cands]


def did_you_mean(name: str, valid, n: int = 3) -> str:
    close = difflib.get_close_matches(str(name), [str(v) for v in valid], n=n, cutoff=0.5)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def _bare(label: str) -> str:
    return label.rsplit(":", 1)[-1].lower()


def suggest_mapping(labels) -> tuple[dict[str, str], str]:
    """The best convention's mapping {body part: label} for these labels, and its name (the
    convention that maps the most body parts)."""
    labels = list(labels)
    index = {}
    for lab in labels:
        index.setdefault(_bare(lab), lab)
    best: tuple[dict[str, str], str] = ({}, "none")
    for conv, parts in CONVENTIONS.items():
        found = {}
        for part, cands in parts.items():
            for c in cands:
                if c.lower() in index:
                    found[part] = index[c.lower()]
                    break
        if len(found) > len(best[0]):
            best = (found, conv)
    return best


def apply_mapping(markers: MarkerData, mapping: dict, source: str, key: str = "markers") -> MarkerData:
    """Rename the recording's labels to body-part names: ``mapping`` is {body part: label}.

    A body part not in :data:`TOOLBOX_MARKERS`, a label the recording does not have, or a label
    given twice raises :class:`DemonstrationError` with "did you mean"; an unmapped label that
    already has a body part's name is replaced by the mapped one, with a warning."""
    if not mapping:
        return markers
    if not isinstance(mapping, dict):
        raise DemonstrationError(source, key, f"expected {{body part: label}}, got {type(mapping).__name__}")
    labels = markers.names
    used: dict[str, str] = {}
    for part, label in mapping.items():
        part, label = str(part), str(label)
        if part not in TOOLBOX_MARKERS:
            raise DemonstrationError(source, f"{key}.{part}", f"unknown body part{did_you_mean(part, TOOLBOX_MARKERS)}; "
                                                              f"expected one of {', '.join(TOOLBOX_MARKERS)}")
        if label not in markers.positions:
            raise DemonstrationError(source, f"{key}.{part}",
                                     f"label '{label}' is not in {markers.source}{did_you_mean(label, labels)}")
        if label in used:
            raise DemonstrationError(source, f"{key}.{part}", f"label '{label}' is already mapped to '{used[label]}'")
        used[label] = part
    pos: dict[str, np.ndarray] = {}
    for label, part in used.items():
        pos[part] = markers.positions[label]
    for label, arr in markers.positions.items():
        if label in used:
            continue
        if label in pos:
            warnings.warn(f"{markers.source}: marker '{label}' replaced by '{[k for k, v in used.items() if v == label][0]}' "
                          f"(mapped to '{label}' by {key})", stacklevel=2)
            continue
        pos[label] = arr
    return MarkerData(markers.times, pos, markers.rate_hz, markers.source, markers.other, markers.other_kinds)


def recording_labels(path: Path | str) -> list[str]:
    """Marker labels of any readable recording (C3D points, BVH joints, Motive CSV markers,
    MCAP markers), without reading the side file."""
    from toolbox.demo.model import FORMATS

    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt == "c3d":
        from toolbox.demo.c3d_io import c3d_labels

        return c3d_labels(path)
    if fmt == "bvh":
        from toolbox.demo.bvh import parse_bvh

        return parse_bvh(path).names
    if fmt == "motive-csv":
        from toolbox.demo.motive_csv import read_motive_csv

        return read_motive_csv(path).names
    if fmt == "mcap":
        from toolbox.demo.mcap_log import read_demo_mcap

        return read_demo_mcap(path).markers.names
    raise DemonstrationError(str(path), "format", f"unknown format {path.suffix!r}; expected one of "
                                                  f"{', '.join(sorted(FORMATS))}")


def side_file_skeleton(path: Path | str) -> tuple[str, dict[str, str], str]:
    """A side file (YAML text) to edit for ``path``: the suggested mapping, the axes and units
    the file does not state, placeholders for obstacles and tags. Returns (text, mapping,
    convention)."""
    import yaml

    path = Path(path)
    labels = recording_labels(path)
    mapping, conv = suggest_mapping(labels)
    missing = [p for p in TOOLBOX_MARKERS if p not in mapping]
    bvh = path.suffix.lower() == ".bvh"
    lines = [f"# Side file for {path.name} (written by `climb demo map`; edit, then keep it beside the recording",
             f"# as {path.name.rsplit('.', 1)[0]}.demo.yaml). Keys: docs/demonstrations.md.",
             f"# Marker mapping suggested from the {conv} convention: toolbox body part -> label in the file."
             if mapping else "# No known marker convention matched: map toolbox body parts to labels by hand."]
    if missing:
        lines.append(f"# Not found (map by hand if the file has them): {', '.join(missing)}")
    lines.append(yaml.safe_dump({"markers": mapping or {}}, sort_keys=False).rstrip())
    lines.append(f"# Labels in the file: {', '.join(labels[:60])}{' ...' if len(labels) > 60 else ''}")
    if bvh:
        from toolbox.demo.bvh import CMU_UNITS, looks_like_cmu

        cmu = looks_like_cmu(labels)
        lines += ["# BVH files state neither units nor axes: metres per file unit (or mm, cm, m, in) and the",
                  "# file's up and forward (climbing direction) axes.",
                  f"units: {CMU_UNITS:.9f}   # the CMU skeleton's joints: CMU's 0.45 units per inch" if cmu
                  else "units: 1.0", "up_axis: y", "forward_axis: z"]
    else:
        lines += ["# Axes and units are read from the file; uncomment to override.",
                  "# units: mm", "# up_axis: z", "# forward_axis: x"]
    lines += ["# Obstacles in the recording's frame after the axis change (x forward, y left, z up) [m]:",
              "floor_z: 0.0",
              "obstacles: []   # e.g. [{name: step1, center: [x, y, z], size: [depth, width, height]}]",
              "# Height [m] of each contact marker above the surface it touches:",
              yaml.safe_dump({"marker_offsets": {p: (0.07 if "ankle" in p else 0.03) for p in mapping
                                                 if p.split("_")[-1] in ("ankle", "knee", "wrist", "elbow")}},
                             sort_keys=False).rstrip(),
              "subject_height: 1.75", "events: []   # tags: climb demo tag FILE --out tags.yaml, then events: tags.yaml"]
    return "\n".join(lines) + "\n", mapping, conv
