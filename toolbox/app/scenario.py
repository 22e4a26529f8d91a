"""Scenario files: load and validate, then build the robot, environment, stages and options.

A scenario is YAML; every key is checked against :data:`SCHEMA` (unknown keys are rejected, so
typos are caught) and errors name the file, the key path, and what was expected. Paths are
relative to the scenario file. See docs/scenarios.md for every key and its default.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from toolbox.scene.contacts import ContactSpec, StageSpec
from toolbox.scene.environment import Box, Environment
from toolbox.errors import ToolboxError
from toolbox.motion.settings import MotionSettings
from toolbox.options import OptionError, options_from_section, section_schema
from toolbox.plan.options import PlannerOptions

__all__ = ["ScenarioError", "Scenario", "load_scenario", "SCHEMA", "schema_markdown"]


class ScenarioError(ToolboxError):
    def __init__(self, path, key: str, reason: str, line: int | None = None):
        self.path, self.key, self.reason, self.line = Path(path), key, reason, line
        where = f":{line}" if line else ""
        super().__init__(f"{self.path}{where}: {key}: {reason}")


_NUM = (int, float)
# key -> (types, default, doc) or a nested dict
SCHEMA: dict[str, Any] = {
    "name": ((str,), "scenario", "a name for reports"),
    "robot": ((str,), "../robots/coman", "robot folder or robot.yaml"),
    "demonstration": {
        "file": ((str, type(None)), None, "MCAP / Motive CSV / C3D recording"),
        "events": ((str, type(None)), None, "tags YAML overriding the recording's tags"),
        "meta": ((str, type(None)), None, "side file for CSV/C3D/BVH (default <name>.demo.yaml)"),
        "side": ((dict, type(None)), None, "side-file keys overriding the recording's side file (markers, up_axis, "
                                          "forward_axis, units, obstacles, ...; docs/demonstrations.md)"),
    },
    "stages": ((list, type(None)), None, "explicit stages instead of a demonstration: "
                                         "[{name, contacts: [{site, surface, reference: [x, y, z] | null}]}]"),
    "environment": {
        "floor_z": (_NUM, 0.0, "floor height [m]"),
        "friction": (_NUM, 0.5, "friction coefficient of the floor and (by default) the table"),
        "table": {
            "height": (_NUM + (str,), 0.22, "table height [m], or 'scaled' (the demonstration's, scaled; "
                                            "without a demonstration 0.22 m)"),
            "front_x": (_NUM, 0.25, "x of the table's front face [m]"),
            "depth": (_NUM + (str,), "scaled", "depth along x [m] or 'scaled' (without a demonstration 0.45 m)"),
            "width": (_NUM + (str,), "scaled", "width along y [m] or 'scaled' (without a demonstration 0.8 m)"),
            "friction": (_NUM + (type(None),), None, "friction of the table (default: environment.friction)"),
        },
        "boxes": ((list, dict, type(None)), None, "several obstacles instead of the table: [{name, center, size, "
                                                  "friction?}] [m], or {scaled: {front_x, min_depth}} (the "
                                                  "demonstration's boxes scaled); replaces table"),
        "grasp": ((list,), [], "boxes whose top a hand grasps (a rail, a rung, a ladder's hold): a palm on it may "
                               "pull and twist, up to the site's grip_force in robot.yaml, instead of only pressing "
                               "inside the friction cone; the executions hold it with a grip constraint"),
    },
    "planner": section_schema(PlannerOptions),  # generated from PlannerOptions (toolbox.plan.options)
    "motion": section_schema(MotionSettings),  # generated from MotionSettings (toolbox.motion.settings)
    "execution": {
        "robustness": ((str, type(None)), None, "climb run also executes the motion under one perturbation at a "
                                               "time: a case spec as `climb execute --robustness` takes ('all', case "
                                               "names, key=value; docs/verification.md); null: off"),
        "required": ((list, type(None)), None, "the cases that must execute for climb run to pass (default: every "
                                              "named case run but latency_5ms; ad hoc key=value cases are reported)"),
        "workers": ((int,), 1, "processes running the robustness cases"),
        "simulators": ((list,), ["pybullet"], "where climb run executes the motion (and its robustness cases): "
                                              "pybullet, mujoco; every one is judged"),
        "stabiliser": ((bool,), True, "balance feedback on the centre of mass on top of the joint loop, through "
                                      "the soles held, or with no sole held through the knees, elbows and palms "
                                      "(toolbox.sim.stabiliser), in every execution of climb run"),
        "stabiliser_force_gain": ((int, float), 0.25, "with the stabiliser: the share of the error between the held "
                                                     "soles' measured and planned wrenches (normal forces, centres of "
                                                     "pressure) the joint torques correct; 0: off (0.5 made the scaled "
                                                     "climb with 10 % more mass fall in PyBullet)"),
        "stabiliser_rate_hz": ((int, float), 1000.0, "the stabiliser's update rate [Hz] (at most the control "
                                                     "rate, 1 / execution time step)"),
        "stabiliser_latency_s": ((int, float), -1.0, "how late the stabiliser sees the robot (base pose, joints, "
                                                     "contacts) [s], whole control steps; < 0: as the joint loop"),
        "fall_min_load": ((int, float), 0.03, "climb run and climb sweep: a plan whose PyBullet execution falls is "
                                              "planned again with planner.min_load at this share of the weight on "
                                              "every held contact (when the scenario's own is lower), checked and "
                                              "executed again; the first attempt is kept in DIR/fell/ (0: off). "
                                              "On the default climb at 0.34 m the plan that fell held the right-knee "
                                              "swing on two points, the palms at 0 N; with 0.03 it executes "
                                              "(docs/sweeps.md)"),
    },
    "outputs": {
        "directory": ((str,), "out", "output folder (relative to the scenario)"),
        "figure_formats": ((list,), ["png", "pdf"], "figure file formats"),
    },
}


def _key_lines(text: str) -> dict:
    """key path -> 1-based line of that key in the YAML text (where the parser gives it)."""
    lines = {}
    try:
        root = yaml.compose(text)
    except yaml.YAMLError:
        return lines

    def walk(node, prefix):
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                key = f"{prefix}{k.value}"
                lines[key] = k.start_mark.line + 1
                walk(v, key + ".")
        elif isinstance(node, yaml.SequenceNode):
            for i, v in enumerate(node.value):
                lines[f"{prefix[:-1]}[{i}]"] = v.start_mark.line + 1
                walk(v, f"{prefix[:-1]}[{i}].")

    walk(root, "")
    return lines


def _validate(path, data, schema, prefix="", lines=None) -> dict:
    lines = lines or {}
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(path, prefix or "<top level>", f"expected a mapping, got {type(data).__name__}",
                            lines.get(prefix[:-1]))
    unknown = sorted(set(data) - set(schema))
    if unknown:
        key = f"{prefix}{unknown[0]}"
        import difflib

        close = difflib.get_close_matches(unknown[0], list(schema), n=1)
        hint = f" (did you mean '{prefix}{close[0]}'?)" if close else ""
        raise ScenarioError(path, key, f"unknown key{hint}; valid keys here: {', '.join(schema)}", lines.get(key))
    out = {}
    for key, spec in schema.items():
        if isinstance(spec, dict):
            out[key] = _validate(path, data.get(key), spec, f"{prefix}{key}.", lines)
            continue
        types, default, _doc = spec
        value = data.get(key, default)
        where = f"{prefix}{key}"
        if isinstance(value, bool) and bool not in types:
            raise ScenarioError(path, where, f"expected {'/'.join(t.__name__ for t in types)}, got {value!r}",
                                lines.get(where))
        if not isinstance(value, types):
            raise ScenarioError(path, where,
                                f"expected {'/'.join(t.__name__ for t in types)}, got {type(value).__name__} {value!r}",
                                lines.get(where))
        if isinstance(value, float) and not np.isfinite(value):
            raise ScenarioError(path, where, f"expected a finite number, got {value!r}", lines.get(where))
        out[key] = value
    return out


@dataclass
class Scenario:
    path: Path
    config: dict
    robot: Any
    environment: Environment
    stages: list[StageSpec]
    options: PlannerOptions
    demo: Any = None
    packaged: bool = False
    motion: Any = None  # MotionSettings

    @property
    def output_dir(self) -> Path:
        """``outputs.directory`` relative to the scenario; for a packaged scenario (inside the
        installed package) ``./out/<name>`` in the working directory instead."""
        if self.packaged:
            return (Path.cwd() / "out" / self.path.stem).resolve()
        return (self.path.parent / self.config["outputs"]["directory"]).resolve()


def load_config(path: Path | str) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(path, "file", "scenario file not found")
    text = path.read_text()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise ScenarioError(path, "YAML", f"does not parse: {getattr(exc, 'problem', exc)}",
                            mark.line + 1 if mark else None) from None
    return _validate(path, data, SCHEMA, lines=_key_lines(text))


def load_scenario(path: Path | str, overrides: dict | None = None) -> Scenario:
    """Load, validate and build everything the planner needs (no NLP is built here). ``path``: a
    scenario file, or the name of a packaged scenario (``table_climb``)."""
    from toolbox.model.data import resolve_scenario
    from toolbox.errors import DemonstrationError, ModelFileError, RobotConfigError
    from toolbox.model.robot import Robot

    path, packaged = resolve_scenario(path)
    path = path.resolve()
    cfg = load_config(path)
    lines = _key_lines(path.read_text())
    for key, value in (overrides or {}).items():
        node = cfg
        parts = key.split(".")
        for p in parts[:-1]:
            if p not in node or not isinstance(node[p], dict):
                raise ScenarioError(path, key, "override names no key of the schema")
            node = node[p]
        if parts[-1] not in node:
            raise ScenarioError(path, key, "override names no key of the schema")
        node[parts[-1]] = value
    if overrides:
        cfg = _validate(path, cfg, SCHEMA)
    base = path.parent
    try:
        robot = Robot.load(base / cfg["robot"])
    except (ModelFileError, RobotConfigError) as exc:
        raise ScenarioError(path, "robot", str(exc)) from None
    demo = None
    dcfg = cfg["demonstration"]
    if cfg["stages"] is None and not dcfg["file"]:
        raise ScenarioError(path, "demonstration.file", "give a demonstration file or an explicit 'stages' list")
    if cfg["stages"] is not None and dcfg["file"]:
        raise ScenarioError(path, "stages", "give either 'stages' or 'demonstration.file', not both")
    env_cfg = cfg["environment"]
    t = env_cfg["table"]
    if dcfg["file"]:
        from toolbox.demo.io import load_demonstration
        from toolbox.demo.retarget import retarget, robot_scale, scaled_table
        from toolbox.demo.stages import extract_stages

        try:
            demo = load_demonstration(base / dcfg["file"], meta=base / dcfg["meta"] if dcfg["meta"] else None,
                                      events=base / dcfg["events"] if dcfg["events"] else None,
                                      overrides=dcfg["side"],
                                      require_side=Path(dcfg["file"]).suffix.lower() != ".mcap")
        except DemonstrationError as exc:
            raise ScenarioError(path, "demonstration.file", str(exc)) from None
        scale = robot_scale(demo, robot)
        table = scaled_table(demo, scale, float(t["front_x"]))
        size = table.size.copy()
    else:
        size = np.array([0.45, 0.8, 0.22])
    for i, k in enumerate(("depth", "width", "height")):
        v = t[k]
        if isinstance(v, str):
            if v != "scaled":
                raise ScenarioError(path, f"environment.table.{k}", f"expected a number [m] or 'scaled', got {v!r}")
        else:
            if v <= 0:
                raise ScenarioError(path, f"environment.table.{k}", f"expected a positive length [m], got {v}")
            size[i] = float(v)
    fr = float(env_cfg["friction"])
    if fr <= 0:
        raise ScenarioError(path, "environment.friction", f"expected a positive friction coefficient, got {fr}")
    bcfg = env_cfg["boxes"]
    if isinstance(bcfg, list):
        from toolbox.scene.environment import EnvironmentConfigError, boxes_from_config

        try:
            boxes = boxes_from_config(bcfg, path, "environment.boxes", fr)
        except EnvironmentConfigError as exc:
            raise ScenarioError(path, exc.key, exc.reason, lines.get(exc.key) or lines.get("environment.boxes")) from None
    elif isinstance(bcfg, dict):
        extra = set(bcfg) - {"scaled"}
        if extra or not isinstance(bcfg.get("scaled") or {}, dict):
            raise ScenarioError(path, "environment.boxes", "expected a list of boxes or {scaled: {front_x, min_depth}}",
                                lines.get("environment.boxes"))
        if demo is None:
            raise ScenarioError(path, "environment.boxes.scaled", "needs a demonstration (demonstration.file)",
                                lines.get("environment.boxes"))
        from toolbox.demo.retarget import scaled_boxes

        sc = bcfg.get("scaled") or {}
        try:
            boxes = scaled_boxes(demo, scale, float(sc.get("front_x", t["front_x"])), fr, float(env_cfg["floor_z"]),
                                 sc.get("min_depth"))
        except DemonstrationError as exc:
            raise ScenarioError(path, "environment.boxes.scaled", str(exc)) from None
    else:
        boxes = [Box("table", [float(t["front_x"]) + size[0] / 2, 0.0, float(env_cfg["floor_z"]) + size[2] / 2], size,
                     float(t["friction"]) if t["friction"] is not None else fr)]
    boxes = _grasped(path, env_cfg["grasp"], boxes, lines)
    env = Environment(float(env_cfg["floor_z"]), fr, boxes)
    if demo is not None:
        stages = retarget(demo, extract_stages(demo), robot, env)
    else:
        stages = _explicit_stages(path, cfg["stages"], robot, env)
    p = cfg["planner"]
    for k in p["phases"]:
        if not isinstance(k, int) or not 0 <= k < len(stages):
            raise ScenarioError(path, f"planner.phases.{k}", f"expected a stage index 0..{len(stages) - 1}, got {k!r}",
                                lines.get(f"planner.phases.{k}"))
    try:
        options = options_from_section(p, PlannerOptions)
        from toolbox.plan.planner import effective_torque_limits

        effective_torque_limits(robot, options)
        motion = options_from_section(cfg["motion"], MotionSettings)
    except OptionError as exc:
        given = next((k for k in (overrides or {}) if exc.key == k or exc.key.startswith(k + ".") or exc.key.startswith(k + "[")), None)
        if given is not None:  # the value came from an override (a CLI flag, a sweep point), not the file
            raise ScenarioError(path, f"{exc.key} (override {given}={overrides[given]!r})", exc.reason) from None
        raise ScenarioError(path, exc.key, exc.reason, lines.get(exc.key)) from None
    if not options.pads:
        robot = robot.without_pads()
    _check_execution(path, cfg["execution"], lines)
    return Scenario(path, cfg, robot, env, stages, options, demo, packaged, motion)


#: the execution section's numeric stabiliser keys, each an ExecuteSettings field of the same name
STABILISER_KEYS = ("stabiliser_force_gain", "stabiliser_rate_hz", "stabiliser_latency_s")


def _check_execution(path, ex: dict, lines: dict) -> None:
    """The ``execution`` section: the robustness spec parses and every required case is in it."""
    if ex["workers"] < 1:
        raise ScenarioError(path, "execution.workers", f"expected an integer >= 1, got {ex['workers']!r}",
                            lines.get("execution.workers"))
    from toolbox.sim.execute import SIMULATORS

    bad = [x for x in ex["simulators"] if x not in SIMULATORS]
    if bad or not ex["simulators"]:
        raise ScenarioError(path, "execution.simulators", f"expected a list of {', '.join(SIMULATORS)}, got "
                            f"{ex['simulators']!r}", lines.get("execution.simulators"))
    from toolbox.sim.execute import ExecuteSettings

    share = ex["fall_min_load"]
    if not 0.0 <= share <= 0.2:  # planner.min_load's own range
        raise ScenarioError(path, "execution.fall_min_load", f"expected a share of the weight in [0, 0.2] (0: off), "
                            f"got {share!r}", lines.get("execution.fall_min_load"))
    keys = STABILISER_KEYS
    try:  # the stabiliser's settings, judged by the execution's own rules before anything is planned
        ExecuteSettings(**{k: float(ex[k]) for k in keys})
    except ToolboxError as exc:
        key = next((k for k in keys if f"execution.{k}:" in str(exc)), keys[0])
        raise ScenarioError(path, f"execution.{key}", str(exc).split(": ", 1)[-1],
                            lines.get(f"execution.{key}")) from None
    if ex["robustness"] is None:
        if ex["required"]:
            raise ScenarioError(path, "execution.required", "needs execution.robustness (the cases to run)",
                                lines.get("execution.required"))
        return
    from toolbox.sim.robustness import parse_cases

    try:
        cases = parse_cases(ex["robustness"])
    except ToolboxError as exc:
        raise ScenarioError(path, "execution.robustness", str(exc), lines.get("execution.robustness")) from None
    unknown = [c for c in ex["required"] or [] if c not in cases]
    if unknown:
        raise ScenarioError(path, "execution.required", f"case {unknown[0]!r} is not run; the cases run: "
                            f"{', '.join(cases)}", lines.get("execution.required"))


def _grasped(path, names, boxes: list[Box], lines: dict) -> list[Box]:
    """``boxes`` with ``grasp`` set on those named in ``environment.grasp`` (each must name a box)."""
    import difflib
    from dataclasses import replace

    known = [b.name for b in boxes]
    for i, name in enumerate(names):
        if name not in known:
            close = difflib.get_close_matches(str(name), known, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ScenarioError(path, f"environment.grasp[{i}]", f"no box named {name!r}{hint}; the boxes: "
                                f"{', '.join(known) or 'none'}", lines.get("environment.grasp"))
    return [replace(b, grasp=True) if b.name in names else b for b in boxes]


def _explicit_stages(path, items, robot, env) -> list[StageSpec]:
    out = []
    surfaces = env.surfaces()
    if not items:
        raise ScenarioError(path, "stages", "expected at least one stage {name, contacts: [...]}, got an empty list")
    for i, st in enumerate(items):
        key = f"stages[{i}]"
        if not isinstance(st, dict) or "contacts" not in st:
            raise ScenarioError(path, key, "expected {name, contacts: [...]}")
        extra = set(st) - {"name", "contacts"}
        if extra:
            raise ScenarioError(path, f"{key}.{sorted(extra)[0]}", "unknown key; valid keys: name, contacts")
        if not st["contacts"]:
            raise ScenarioError(path, f"{key}.contacts", "a stage needs at least one contact")
        contacts = []
        for j, c in enumerate(st["contacts"]):
            ck = f"{key}.contacts[{j}]"
            if not isinstance(c, dict) or "site" not in c or "surface" not in c:
                raise ScenarioError(path, ck, "expected {site, surface, reference}")
            if any(c["site"] == x.site for x in contacts):
                raise ScenarioError(path, f"{ck}.site", f"site '{c['site']}' is listed twice in this stage; a site "
                                                        "makes one contact per stage")
            if c["site"] not in robot.contact_sites:
                raise ScenarioError(path, f"{ck}.site", f"unknown contact site '{c['site']}'; sites: "
                                                        f"{', '.join(robot.contact_sites)}")
            if c["surface"] not in surfaces:
                raise ScenarioError(path, f"{ck}.surface", f"unknown surface '{c['surface']}'; surfaces: "
                                                           f"{', '.join(surfaces)}")
            ref = c.get("reference")
            if ref is not None:
                try:
                    ref = np.asarray(ref, float).reshape(3)
                except (TypeError, ValueError):
                    raise ScenarioError(path, f"{ck}.reference", f"expected [x, y, z] in metres, got {ref!r}") from None
                if not np.all(np.isfinite(ref)):
                    raise ScenarioError(path, f"{ck}.reference", f"expected finite [x, y, z] in metres, got {ref.tolist()}")
            contacts.append(ContactSpec(c["site"], c["surface"], ref))
        prev = {c.site for c in out[-1].contacts} if out else set()
        out.append(StageSpec(i, tuple(contacts), tuple(c.site for c in contacts if c.site not in prev),
                             name=str(st.get("name", f"stage{i}"))))
    return out


def schema_markdown() -> str:
    """docs/scenarios.md's key reference, generated from :data:`SCHEMA` (a test keeps it current)."""
    rows = ["| key | type | default | meaning |", "| --- | --- | --- | --- |"]

    def walk(schema, prefix):
        for key, spec in schema.items():
            if isinstance(spec, dict):
                walk(spec, f"{prefix}{key}.")
                continue
            types, default, doc = spec
            tnames = "/".join(sorted({"number" if t in (int, float) else ("null" if t is type(None) else t.__name__)
                                      for t in types}))
            rows.append(f"| `{prefix}{key}` | {tnames} | `{default!r}` | {doc.replace('|', chr(92) + '|')} |")

    walk(SCHEMA, "")
    return "\n".join(rows) + "\n"
