"""Marker and skeleton naming conventions: which label of a recording stands for which of the
toolbox's body parts (:data:`TOOLBOX_MARKERS`).

Each convention lists, per body part, candidate labels (the first present wins; compared
case-insensitively after a ``Subject:`` prefix, except candidates that carry their own prefix,
such as Mixamo's ``mixamorig:``, compared with the whole label), and a few *signature* labels
that only that exporter writes (non-mapped joints: ``LHipJoint`` for CMU, ``L5`` for Xsens,
``spine_01`` for Unreal, ...). :func:`suggest_mapping` takes the convention that maps the most
body parts, ties broken by the most signature labels present, then by the order below. In BVH
files a joint stands at its proximal end, so a shank joint (``LeftLeg``, ``CC_Base_L_Calf``,
``calf_l``) is the knee, a foot joint the ankle, an upper-arm joint the shoulder.

What each exporter's names are based on (the joint lists their skeletons publish):

- Vicon Plug-in Gait: its marker set (``LANK``, ``LKNE``, ``LASI``, ``LWRA``, ``LELB``, ``LSHO``, ``LFHD``).
- CMU / BVH joints: the CMU database's BVH skeleton (``LeftUpLeg``, ``LeftLeg``, ``LeftFoot``, ...).
- OptiTrack Motive skeleton markers (``LKneeOut``, ``WaistLFront``, ``HeadTop``).
- ISB anatomical labels as in Qualisys' sets (``L_FLE``, ``L_FAL``, ``L_IAS``).
- Character Creator / iClone: the CC base skeleton (``CC_Base_Hip``, ``CC_Base_L_Thigh``,
  ``CC_Base_L_Calf``, ``CC_Base_L_Foot``, ``CC_Base_L_Upperarm``, ``CC_Base_L_Forearm``,
  ``CC_Base_L_Hand``, ``CC_Base_Head``).
- Mixamo: the ``mixamorig:`` rig (``mixamorig:Hips``, ``mixamorig:LeftUpLeg``, ``mixamorig:LeftLeg``,
  ``mixamorig:LeftFoot``, ``mixamorig:LeftArm``, ``mixamorig:LeftForeArm``, ``mixamorig:LeftHand``,
  ``mixamorig:Head``, ``mixamorig:HeadTop_End``; ``mixamorig1:`` / ``mixamorig_`` prefixes too).
- SMPL / AMASS: SMPL's 24 joint names (``pelvis``, ``left_hip``, ``left_knee``, ``left_ankle``,
  ``left_collar``, ``left_shoulder``, ``left_elbow``, ``left_wrist``, ``head``) and the short
  form BVH converters of AMASS write (``Pelvis``, ``L_Hip``, ``L_Knee``, ``L_Ankle``, ...).
- Xsens MVN: its 23 segments (``Pelvis``, ``L5``, ``L3``, ``T12``, ``T8``, ``Neck``, ``Head``,
  ``LeftShoulder``, ``LeftUpperArm``, ``LeftForeArm``, ``LeftHand``, ``LeftUpperLeg``,
  ``LeftLowerLeg``, ``LeftFoot``, ``LeftToe``).
- Unreal mannequin: ``pelvis``, ``spine_01``..., ``neck_01``, ``head``, ``clavicle_l``,
  ``upperarm_l``, ``lowerarm_l``, ``hand_l``, ``thigh_l``, ``calf_l``, ``foot_l``, ``ball_l``.
- Rokoko (Studio's Newton skeleton): ``Hips``, ``LeftThigh``, ``LeftShin``, ``LeftFoot``,
  ``LeftToe``, ``Spine1``..``Spine4``, ``Neck``, ``Head``, ``LeftShoulder``, ``LeftArm``,
  ``LeftForeArm``, ``LeftHand``.
"""
from __future__ import annotations

import re

__all__ = ["TOOLBOX_MARKERS", "CONVENTIONS", "SIGNATURES", "suggest_mapping"]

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

# convention -> body part -> candidate labels; "{S}" is L or R, "{Side}" Left or Right, "{s}" l
# or r, "{side}" left or right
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
    "Character Creator / iClone": {
        "ankle": ["CC_Base_{S}_Foot"], "knee": ["CC_Base_{S}_Calf"], "hip": ["CC_Base_{S}_Thigh"],
        "wrist": ["CC_Base_{S}_Hand"], "elbow": ["CC_Base_{S}_Forearm"], "shoulder": ["CC_Base_{S}_Upperarm"],
        "head": ["CC_Base_Head"]},
    "Mixamo": {
        "ankle": ["mixamorig:{Side}Foot"], "knee": ["mixamorig:{Side}Leg"], "hip": ["mixamorig:{Side}UpLeg"],
        "wrist": ["mixamorig:{Side}Hand"], "elbow": ["mixamorig:{Side}ForeArm"], "shoulder": ["mixamorig:{Side}Arm"],
        "head": ["mixamorig:Head", "mixamorig:HeadTop_End"]},
    "SMPL / AMASS": {
        "ankle": ["{side}_ankle", "{S}_Ankle"], "knee": ["{side}_knee", "{S}_Knee"], "hip": ["{side}_hip", "{S}_Hip"],
        "wrist": ["{side}_wrist", "{S}_Wrist"], "elbow": ["{side}_elbow", "{S}_Elbow"],
        "shoulder": ["{side}_shoulder", "{S}_Shoulder"], "head": ["head"]},
    "Xsens MVN": {
        "ankle": ["{Side}Foot"], "knee": ["{Side}LowerLeg"], "hip": ["{Side}UpperLeg"], "wrist": ["{Side}Hand"],
        "elbow": ["{Side}ForeArm"], "shoulder": ["{Side}UpperArm"], "head": ["Head"]},
    "Unreal mannequin": {
        "ankle": ["foot_{s}"], "knee": ["calf_{s}"], "hip": ["thigh_{s}"], "wrist": ["hand_{s}"],
        "elbow": ["lowerarm_{s}"], "shoulder": ["upperarm_{s}"], "head": ["head"]},
    "Rokoko": {
        "ankle": ["{Side}Foot"], "knee": ["{Side}Shin"], "hip": ["{Side}Thigh"], "wrist": ["{Side}Hand"],
        "elbow": ["{Side}ForeArm"], "shoulder": ["{Side}Arm"], "head": ["Head"]},
}

#: convention -> labels only that exporter writes (they break ties between conventions that map
#: as many body parts: Xsens' LeftUpperLeg is also in the CMU list)
SIGNATURES: dict[str, list[str]] = {
    "CMU / BVH joints": ["LHipJoint", "RHipJoint", "LowerBack", "Neck1", "LFingers", "RFingers"],
    "Character Creator / iClone": ["CC_Base_BoneRoot", "CC_Base_Hip", "CC_Base_Pelvis", "CC_Base_Waist"],
    "Mixamo": ["mixamorig:Hips", "mixamorig:Spine", "mixamorig:HeadTop_End"],
    "SMPL / AMASS": ["pelvis", "spine1", "spine2", "spine3", "left_collar", "right_collar", "L_Collar", "R_Collar"],
    "Xsens MVN": ["Pelvis", "L5", "L3", "T12", "T8"],
    "Unreal mannequin": ["pelvis", "spine_01", "neck_01", "clavicle_l", "clavicle_r", "ball_l", "ball_r"],
    "Rokoko": ["Spine4", "LeftThigh", "LeftShin", "RightThigh", "RightShin"],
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
            _side = _Side.lower()
            CONVENTIONS[_conv][f"{_s}_{_part}"] = [c.format(s=_s, S=_S, Side=_Side, side=_side) for c in _cands]

_MIXAMO = re.compile(r"^mixamorig\d*[:_]", re.IGNORECASE)


def _keys(label: str) -> tuple[str, str]:
    """(the label without a ``Subject:`` prefix, the whole label with Mixamo's prefix variants
    written ``mixamorig:``), lower case."""
    full = _MIXAMO.sub("mixamorig:", label).lower()
    bare = label.rsplit(":", 1)[-1].lower() if not full.startswith("mixamorig:") else full
    return bare, full


def suggest_mapping(labels) -> tuple[dict[str, str], str]:
    """The best convention's mapping {body part: label} for these labels, and its name (the
    convention that maps the most body parts, then has the most signature labels; ``({},
    "none")`` when none maps any)."""
    labels = list(labels)
    bare: dict[str, str] = {}
    full: dict[str, str] = {}
    for lab in labels:
        b, f = _keys(lab)
        bare.setdefault(b, lab)
        full.setdefault(f, lab)
        if f.startswith("mixamorig:"):
            bare.setdefault(f.split(":", 1)[1], lab)

    def find(cand: str):
        c = cand.lower()
        return full.get(c) if ":" in c else bare.get(c)

    best: tuple[dict[str, str], str] = ({}, "none")
    best_score = (0, 0)
    for conv, parts in CONVENTIONS.items():
        found = {}
        for part, cands in parts.items():
            for c in cands:
                hit = find(c)
                if hit is not None:
                    found[part] = hit
                    break
        score = (len(found), sum(find(s) is not None for s in SIGNATURES.get(conv, [])))
        if found and score > best_score:
            best, best_score = (found, conv), score
    return best
