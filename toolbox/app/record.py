"""A climb run's results as a markdown table for the docs, written by ``climb run SCENARIO
--markdown FILE`` into FILE's ``<!-- climb run NAME -->`` ... ``<!-- /climb run NAME -->`` block
(docs/demonstrations.md holds the CMU ladder's), so a page's numbers are the ones the run measured.

:func:`run_record` reads them from the run's folder (plan.json, check.json) and measures what the
run does not (the statics at every motion knot, the box overlap); :func:`record_markdown` writes
the table. Every verdict in it is the run's own (check.json) or the independent statics check's.
"""
from __future__ import annotations

import json
from pathlib import Path

__all__ = ["run_record", "record_markdown", "record_block_name", "wall_time_block_name", "wall_time_markdown",
           "wall_time_text", "steps_of", "read_steps_executed", "knot_overlaps"]

#: a box overlap under this depth [m] is not counted (the planner's 5 mm clearance keeps soles off)
OVERLAP_COUNTED_M = 1e-3


def record_block_name(scenario_path) -> str:
    """The docs block a scenario's run record goes in: ``climb run <scenario file stem>``."""
    return f"climb run {Path(scenario_path).stem}"


def wall_time_block_name(record_block: str) -> str:
    """The docs block of a run's wall-time sentence alone (the README's): ``<record block>: wall time``."""
    return f"{record_block}: wall time"


def wall_time_text(t: dict) -> str:
    """``run_timings`` (check.json) as the phrase the docs use: total, then each phase [s]."""
    return (f"{t['total_s']:.0f} s: stances {t['plan_s']:.0f} s, motion {t['motion_s']:.0f} s, checks "
            f"{t['checks_s']:.0f} s, execution and video {t['execution_video_s']:.0f} s, "
            + (f"robustness {t['robustness_s']:.0f} s, " if t.get("robustness_s") else "")
            + f"figures {t['figures_s']:.0f} s")


def wall_time_markdown(plan_path, command: str, date: str) -> str:
    """The wall-time sentence of the run whose plan.json is ``plan_path`` (its check.json's
    ``run_timings``), saying the command and the date it was measured on."""
    from toolbox.errors import ToolboxError

    check = Path(plan_path).with_name("check.json")
    t = json.loads(check.read_text()).get("run_timings") if check.is_file() else None
    if not t:
        raise ToolboxError(f"{check}: no run_timings to write the wall time from (a climb run writes them)")
    return f"{wall_time_text(t)} (`{command}`, {date})\n"


def steps_of(plan: dict, robot) -> list[tuple[int, str]]:
    """The boxes a foot stands on (a leg chain's surface site; the floor excluded), each with the
    first stage that puts a foot on it, in stage order: a ladder's steps, a table's top."""
    feet = {s.name for s in robot.contact_sites.values()
            if s.kind == "surface" and robot.chains[s.chain].group == "leg"}
    first: dict[str, int] = {}
    for stage in sorted(plan["stages"], key=lambda s: s["index"]):
        for c in stage["contacts"]:
            box = c["surface"].split(".")[0]
            if c["site"] in feet and box != "floor" and box not in first:
                first[box] = int(stage["index"])
    return sorted(((i, b) for b, i in first.items()), key=lambda t: t[0])


def _statics_summary(results: list[dict]) -> dict:
    """Passed / total and the failing ones grouped by segment (a knot's name before '@k')."""
    bad: dict[str, list] = {}
    for r in results:
        if not r["passed"]:
            bad.setdefault(r["name"].split("@k")[0], []).append(r["failures"])
    return {"passed": sum(r["passed"] for r in results), "total": len(results),
            "failing": {seg: {"count": len(f), "failures": sorted({x.split("=")[0] for fs in f for x in fs})}
                        for seg, f in bad.items()}}


def knot_overlaps(plan: dict, robot) -> dict:
    """The box overlap (check.statics.box_overlap) at every motion knot: how many knots exceed
    OVERLAP_COUNTED_M and the deepest one. Measured for the record, not a verdict of the run."""
    import pinocchio as pin

    from toolbox.check.statics import box_overlap, environment_from_plan, motion_knot_postures
    from toolbox.kinematics.floating_base import posture_q

    env = environment_from_plan(plan)
    data = robot.model.createData()
    counted, worst = 0, (-1.0, "", "")
    for post in motion_knot_postures(plan, robot):
        pin.framesForwardKinematics(robot.model, data, posture_q(robot.model, post))
        depth, pair = box_overlap(robot, data, env, post["contacts"])
        counted += depth > OVERLAP_COUNTED_M
        if depth > worst[0]:
            worst = (depth, pair, post["name"])
    return {"knots_over_1mm": counted, "worst_m": worst[0], "worst_pair": worst[1], "worst_knot": worst[2]}


def run_record(plan_path) -> dict:
    """The numbers of a run's table, from its folder (plan.json and check.json beside it)."""
    from toolbox.check.statics import check_motion_statics, check_plan_statics
    from toolbox.model.robot import plan_with_robot

    plan_path = Path(plan_path)
    plan, robot = plan_with_robot(plan_path)
    check_path = plan_path.parent / "check.json"
    check = json.loads(check_path.read_text()) if check_path.is_file() else {}
    postures = plan["postures"]
    stage_of = {p["name"]: int(p["stage"]) for p in postures}
    planned_stages = {int(p["stage"]) for p in postures if p["kind"] == "stance" and p["solver"]["success"]}
    motion = plan.get("motion_plan")
    ex = check.get("execution")
    steps = steps_of(plan, robot)
    rec = {"scenario": plan.get("scenario", plan_path.parent.name),
           "steps": [b for _, b in steps], "steps_planned": [b for i, b in steps if i in planned_stages],
           "stances": _solves(postures, "stance"), "transitions": _solves(postures, "transition"),
           "adaptations": [{"stage": a.get("stage"), "rule": a.get("rule"), "outcome": a.get("outcome", ""),
                            "kept": a.get("kept", True)} for a in plan.get("adaptations", [])],
           "statics_postures": _statics_summary(check_plan_statics(plan, robot)),
           "run_timings": check.get("run_timings")}
    if motion is not None:
        segs = motion["segments"]
        rec["motion"] = {"planned": sum(s["success"] for s in segs), "segments": len(segs),
                         "duration_s": motion["duration_s"], "plan_s": motion["plan_s"], "failure": motion["failure"]}
        rec["statics_knots"] = _statics_summary(check_motion_statics(plan, robot))
        rec["overlap"] = knot_overlaps(plan, robot)
    if check.get("postures"):
        held = check["postures"]
        rec["holds"] = {"passed": sum(r["passed"] for r in held), "total": len(held),
                        "drift_mm": 1e3 * max(r["base_drift_m"] for r in held),
                        "slip_mm": 1e3 * max(r["max_contact_slip_m"] for r in held)}
    if check.get("dynamics"):
        from toolbox.app.report import format_dynamics

        rec["inertial"] = format_dynamics(check["dynamics"]).split(": ", 1)[1]
    if ex is not None:
        rec["execution"] = _execution(ex, stage_of, steps)
    return rec


def _solves(postures: list[dict], kind: str) -> dict:
    mine = [p for p in postures if p["kind"] == kind]
    longest = max(mine, key=lambda p: p["solver"]["time_s"], default=None)
    return {"passed": sum(p["solver"]["success"] for p in mine), "total": len(mine),
            "longest": None if longest is None else {"name": longest["name"],
                                                     "iterations": longest["solver"]["iterations"],
                                                     "time_s": longest["solver"]["time_s"]}}


def _execution(ex: dict, stage_of: dict, steps: list) -> dict:
    """The execution's verdict, how far it tracked the plan (executed_through) and the first
    segment that left it (not reached, or its base beyond the execution's deviation bound)."""
    moving = [s for s in ex["segments"] if s["kind"] != "hold"]
    bound = float(ex.get("settings", {}).get("max_base_deviation_m", 0.05))
    through = None if ex["executed"] else ex.get("executed_through")
    lost = None if ex["executed"] else next(
        (i for i, s in enumerate(moving) if not s["reached"] or s["max_base_deviation_m"] > bound), None)
    tracked = moving if lost is None else moving[:lost]
    reached = max(stage_of.values(), default=-1) if ex["executed"] else stage_of.get(through, -1)
    seg = None if lost is None else moving[lost]
    return {"executed": bool(ex["executed"]), "through": through,
            "steps_executed": [b for i, b in steps if i <= reached],
            "tracked_within_mm": 1e3 * max((s["max_base_deviation_m"] for s in tracked), default=0.0),
            "lost_in": None if seg is None else seg["name"],
            "lost_deviation_mm": None if seg is None or not seg["reached"] else 1e3 * seg["max_base_deviation_m"],
            "max_deviation_mm": 1e3 * ex["max_base_deviation_m"], "final_error_mm": 1e3 * ex["final_base_error_m"],
            "reasons": list(ex.get("reasons", [])),
            "grip_max_N": max((g["max_force_N"] for g in ex.get("grasps", [])), default=None)}


def _count(d: dict, what: str) -> str:
    return f"{d['passed']} of {d['total']} {what}"


def _failing(summary: dict) -> str:
    return "; ".join(f"`{seg}` ({f['count']}: {', '.join(f['failures'])})" for seg, f in summary["failing"].items())


def record_markdown(rec: dict, command: str, date: str) -> str:
    """The table (with the line saying how it was measured) for a docs block."""
    rows = []
    if rec["steps"]:
        ex = rec.get("execution")
        done = "" if ex is None else f"; {len(ex['steps_executed'])} executed ({', '.join(ex['steps_executed']) or 'none'})"
        rows.append(("steps (boxes a foot stands on)",
                     f"{len(rec['steps_planned'])} of {len(rec['steps'])} planned "
                     f"({', '.join(rec['steps_planned']) or 'none'}){done}"))
    st, tr = rec["stances"], rec["transitions"]
    text = f"{_count(st, 'stances')} and {_count(tr, 'transitions')} plan"
    if st["longest"]:
        lg = st["longest"]
        text += f"; the longest {lg['name']} ({lg['iterations']} iterations, {lg['time_s']:.0f} s)"
    rows.append(("stances", text))
    rows.append(("adaptations", "; ".join(f"stage {a['stage']} `{a['rule']}`" + ("" if a["kept"] else " (not kept)")
                                          + (f": {a['outcome']}" if a["outcome"] else "") for a in rec["adaptations"])
                 or "none"))
    if "motion" in rec:
        m = rec["motion"]
        rows.append(("motion", f"{m['planned']} of {m['segments']} segments plan, {m['duration_s']:.1f} s of motion, "
                               f"planned in {m['plan_s']:.0f} s" + (f"; {m['failure']}" if m["failure"] else "")))
    text = _count(rec["statics_postures"], "postures pass")
    if "statics_knots" in rec:
        text += "; " + _count(rec["statics_knots"], "motion knots pass")
        if rec["statics_knots"]["failing"]:
            text += ": failing " + _failing(rec["statics_knots"])
    if rec["statics_postures"]["failing"]:
        text += "; failing postures " + _failing(rec["statics_postures"])
    rows.append(("statics (Pinocchio)", text))
    if "overlap" in rec:
        o = rec["overlap"]
        rows.append(("box overlap at the knots (measured, not judged)",
                     f"{o['knots_over_1mm']} knots over 1 mm" + (
                         f"; the deepest {1e3 * o['worst_m']:.1f} mm, {o['worst_pair']} at `{o['worst_knot']}`"
                         if o["worst_m"] > OVERLAP_COUNTED_M else "")))
    if "holds" in rec:
        h = rec["holds"]
        rows.append(("holds (PyBullet)", f"{_count(h, 'hold')} (drift ≤ {h['drift_mm']:.1f} mm, "
                                         f"slip ≤ {h['slip_mm']:.1f} mm)"))
    if "inertial" in rec:
        rows.append(("inertial loads", rec["inertial"]))
    if "execution" in rec:
        rows.append(("execution (PyBullet)", _execution_text(rec["execution"])))
    head = f"Measured by `{command}` ({date}"
    t = rec.get("run_timings")
    if t:
        head += f"; {wall_time_text(t)}"
    lines = [head + "):", "", "| what | result |", "| --- | --- |"]
    lines += [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines) + "\n"


def _execution_text(e: dict) -> str:
    grip = "" if e["grip_max_N"] is None else f"; the grips carried up to {e['grip_max_N']:.0f} N"
    if e["executed"]:
        return (f"executed: worst base deviation {e['max_deviation_mm']:.1f} mm, final base error "
                f"{e['final_error_mm']:.1f} mm{grip}")
    text = f"tracked the plan through **{e['through']}**" if e["through"] else "tracked none of its stances"
    if e["lost_in"]:
        dev = "is not reached" if e["lost_deviation_mm"] is None else f"deviates {e['lost_deviation_mm']:.0f} mm"
        text += f"; the base within {e['tracked_within_mm']:.1f} mm of the plan until `{e['lost_in']}` {dev}"
    return (text + f"; worst base deviation {e['max_deviation_mm']:.0f} mm; not executed ("
            + "; ".join(e["reasons"]) + ")" + grip)


def read_steps_executed(markdown: str, name: str) -> int | None:
    """The executed-step count a docs block ``name`` states (None: no such block or no count)."""
    import re

    begin, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    if begin not in markdown or end not in markdown:
        return None
    block = markdown[markdown.index(begin):markdown.index(end)]
    m = re.search(r"\| steps \(boxes a foot stands on\) \| .*?; (\d+) executed", block)
    return int(m.group(1)) if m else None
