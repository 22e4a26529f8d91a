"""The ``climb`` command line: each subcommand parses arguments, calls one library function, prints."""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Optional, Sequence

from toolbox.errors import ToolboxError

__all__ = ["main", "build_parser"]


def _cmd_model(args) -> int:
    from toolbox.model.robot import Robot

    print(Robot.load(args.robot).summary())
    return 0


def _cmd_robot_check(args) -> int:
    from toolbox.model.robot import Robot
    from toolbox.model.robot_check import check_robot, format_robot_check

    robot = Robot.load(args.robot)
    results = check_robot(robot)
    print(format_robot_check(robot, results))
    return 0 if all(r["passed"] for r in results) else 1


def _cmd_robot_spheres(args) -> int:
    from toolbox.model.robot import Robot
    from toolbox.model.spheres import coverage_table, format_coverage_table

    target = Path(args.target)
    robot = None if target.suffix == ".urdf" else Robot.load(args.target)
    urdf = target if robot is None else robot.urdf_path  # the loaded copy: package:// meshes resolved
    counts = _int_list(args.spheres, "--spheres")
    if args.write:
        from toolbox.model.spheres import spheres_file

        if len(counts) != 1 or args.links:
            raise ToolboxError("--write: give one sphere count (--spheres N) and no --links: the file covers every "
                               "link the collision model cannot take as it is")
        command = f"climb robot spheres {args.target} --spheres {counts[0]} --write {args.write}"
        name = target.name if robot is None else robot.source_urdf_path.name
        Path(args.write).write_text(spheres_file(urdf, counts[0], args.use, args.samples, args.seed, command, name))
        print(f"wrote {args.write}")
        return 0
    links = [x for x in args.links.split(",") if x] if args.links else None
    print(format_coverage_table(coverage_table(urdf, counts, links, args.use, args.samples, args.seed)))
    return 0


def _int_list(text: str, flag: str) -> list[int]:
    try:
        out = [int(x) for x in text.split(",") if x]
    except ValueError:
        raise ToolboxError(f"{flag}: expected comma-separated whole numbers, got {text!r}") from None
    if not out or min(out) < 1:
        raise ToolboxError(f"{flag}: expected whole numbers >= 1, got {text!r}")
    return out


def _cmd_urdf(args) -> int:
    from toolbox.model.modelgen import load_table, urdf_xml

    table_path = Path(args.table)
    out = Path(args.out) if args.out else table_path.with_name(f"{load_table(table_path).get('name', 'robot')}.urdf")
    text = urdf_xml(load_table(table_path))
    if args.check:
        current = out.read_text() if out.is_file() else None
        if current != text:
            print(f"{out} is out of date with {table_path}; run: climb urdf {table_path}", file=sys.stderr)
            return 1
        print(f"{out} is current")
        return 0
    out.write_text(text)
    print(f"wrote {out}")
    return 0


def _bench_record(path) -> dict:
    """The planner bench record at ``path`` (for ``climb bench motion --into``)."""
    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ToolboxError(f"climb bench --into {path}: expected a planner bench record (JSON): {exc}") from None
    if not isinstance(record, dict) or "stage_nlp" not in record:
        raise ToolboxError(f"climb bench --into {path}: not a planner bench record (no 'stage_nlp' key)")
    return record


def _cmd_bench(args) -> int:
    if args.what == "kinematics":
        from toolbox.bench.kinematics import bench_kinematics, format_kinematics

        result = bench_kinematics(args.robot, backend=args.backend, repeats=200 if args.quick else 2000)
        print(format_kinematics(result))
    elif args.what == "motion":
        from toolbox.bench.motion import bench_motion, format_motion

        record = _bench_record(args.into) if args.into else None  # checked before the (minutes long) run
        result = {"motion": bench_motion(args.scenario, compare=args.compare_solvers, jit=not args.no_jit)}
        print(format_motion(result["motion"]))
        if record is not None:
            import datetime

            path = Path(args.into)
            before = record.get("motion") or {}
            kept = {}
            if "solvers" not in result["motion"] and before.get("solvers"):  # not compared this time: the
                # earlier comparison stays, labelled with the run that measured it
                kept = {"solvers": before["solvers"],
                        "solvers_measured": before.get("solvers_measured") or before.get("measured")
                        or "an earlier climb bench run"}
            record["motion"] = {**result["motion"], **kept, "measured": datetime.date.today().isoformat(),
                                "command": f"climb bench motion --scenario {args.scenario}"
                                           + (" --compare-solvers" if args.compare_solvers else "")
                                           + (" --no-jit" if args.no_jit else "") + f" --into {path}"}
            path.write_text(json.dumps(record, indent=2))
            print(f"wrote {path} (motion keys)")
            result = record
    else:
        from toolbox.bench.kinematics import bench_kinematics
        from toolbox.bench.planner import bench_planner, format_planner

        result = bench_planner(args.scenario, quick=args.quick, jit=False if args.no_jit else None)
        result["kinematics"] = bench_kinematics(args.robot, backend=args.backend, repeats=200 if args.quick else 2000)
        print(format_planner(result))
        if not args.quick:
            from toolbox.bench.motion import bench_motion, format_motion

            result["motion"] = bench_motion(args.scenario, compare=args.compare_solvers, jit=not args.no_jit)
            print(format_motion(result["motion"]))
            result["load"]["end"] = list(os.getloadavg())  # the run ends after its motion
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    if args.markdown:
        if args.what != "planner" and not (args.what == "motion" and args.into):
            raise ToolboxError("climb bench --markdown: only the planner benchmark writes docs/performance.md")
        from toolbox.bench.docs import write_docs

        for path in write_docs(result, args.markdown):
            print(f"wrote {path}")
    return 0


def _cmd_demo_synth(args) -> int:
    from toolbox.demo.io import write_all_formats
    from toolbox.demo.stages import extract_stages
    from toolbox.demo.synth import SynthSpec, synthesize

    demo = synthesize(SynthSpec(seed=args.seed, table_height=args.table_height))
    paths = write_all_formats(demo, args.out, args.name, extract_stages(demo))
    for kind, path in paths.items():
        print(f"wrote {kind:10s} {path}")
    return 0


def _cmd_demo_import(args) -> int:
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.mcap_log import write_demo_mcap
    from toolbox.demo.stages import extract_stages

    demo = load_demonstration(args.file, args.format, args.meta, args.events)
    stages = extract_stages(demo) if demo.events else None
    write_demo_mcap(demo, args.out, stages)
    m = demo.markers
    print(f"wrote {args.out}: {len(m.names)} markers, {m.times.size} frames at {m.rate_hz:g} Hz from "
          f"{m.times[0]:.3f} s, {len(m.other)} non-marker points left out, {len(demo.events)} events, "
          f"{len(stages or [])} stages")
    return 0


def _cmd_demo_tag(args) -> int:
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.tagging import compare_events, tag_demonstration, write_events_yaml

    demo = load_demonstration(args.file, meta=args.meta)
    suggested = tag_demonstration(demo)
    if args.out:
        write_events_yaml(suggested, args.out)
        print(f"wrote {len(suggested)} suggested events to {args.out}")
    if demo.events:
        r = compare_events(demo.events, suggested)
        print(f"{'part':10s} {'kind':6s} {'tagged [s]':>10s} {'suggested':>10s} {'error [ms]':>10s}")
        for m in r["matched"]:
            print(f"{m['part']:10s} {m['kind']:6s} {m['time']:10.3f} {m['suggested']:10.3f} {1e3 * m['error_s']:10.1f}")
        print(f"matched {len(r['matched'])}, missing {len(r['missing'])}, extra {len(r['extra'])}, "
              f"max |error| {1e3 * r['max_abs_error_s']:.1f} ms, median {1e3 * r['median_abs_error_s']:.1f} ms")
    elif not args.out:
        for e in suggested:
            print(f"{e.time:8.3f} s  {e.part:10s} {e.kind:6s} {e.surface}")
    return 0


def _cmd_demo_show(args) -> int:
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.stages import extract_stages
    from toolbox.plots.demo import plot_marker_heights, plot_stage_snapshots

    demo = load_demonstration(args.file, meta=args.meta)
    stages = extract_stages(demo) if demo.events else []
    for st in stages:
        print(f"stage {st.index}: {st.t_start:6.2f}-{st.t_end:6.2f} s  " + ", ".join(st.contacts))
    out = Path(args.out)
    paths = plot_marker_heights(demo, stages, out / "demo_marker_heights", formats=args.formats)
    if stages:
        paths += plot_stage_snapshots(demo, stages, out / "demo_stages", formats=args.formats)
    else:
        print("no contact tags: marker heights only (tag with climb demo tag; see docs/demonstrations.md)")
    for p in paths:
        print(f"wrote {p}")
    return 0


def _cmd_demo_map(args) -> int:
    from toolbox.demo.conventions import CONVENTIONS
    from toolbox.demo.mapping import TOOLBOX_MARKERS, side_file_skeleton

    text, mapping, conv = side_file_skeleton(args.file)
    if mapping:
        print(f"{args.file}: {conv} convention, {len(mapping)} of {len(TOOLBOX_MARKERS)} body parts found")
    else:
        known = ", ".join(c for c in CONVENTIONS if c != "toolbox")
        print(f"{args.file}: no known convention matched ({known}): map the body parts by hand")
    for part in TOOLBOX_MARKERS:
        print(f"  {part:11s} <- {mapping.get(part, '(not found)')}")
    if args.out:
        out = Path(args.out)
        if out.exists() and not args.force:
            print(f"climb: error: {out} exists; use --force to overwrite", file=sys.stderr)
            return 2
        out.write_text(text)
        print(f"wrote {out}")
    else:
        print(text, end="")
    return 0


def _cmd_demo_scenario(args) -> int:
    from toolbox.demo.autoscenario import write_scenario
    from toolbox.demo.obstacles import compare_boxes

    w = write_scenario(args.file, args.out, args.meta, args.robot, args.side, args.front_x, args.force, args.friction)
    inf = w.inferred
    for note in inf.notes:
        print(f"inferred {note}" if not note.startswith("inferred") else note)
    print("marker offsets [m]: "
          + ", ".join(f"{p} {v:.3f} ({inf.offsets.how[p]})" for p, v in inf.offsets.tagged.items()))
    print(f"{len(inf.boxes)} boxes (recording's frame) [m]:")
    for b in inf.boxes:
        lo, hi = b.box.offset - b.box.size / 2, b.box.offset + b.box.size / 2
        print(f"  {b.box.name:9s} top {b.box.top_z:6.3f}  x {lo[0]:6.3f}..{hi[0]:6.3f}  y {lo[1]:6.3f}..{hi[1]:6.3f}  "
              f"from {len(b.rests)} rests of {', '.join(b.parts)}")
    if inf.stated:
        print("against the boxes the recording's side file states [cm] (inferred - stated):")
        for r in compare_boxes([b.box for b in inf.boxes], inf.stated):
            if r["inferred"] is None:
                print(f"  {r['stated']:9s} no inferred box")
                continue
            print(f"  {r['stated']:9s} ~ {r['inferred']:9s} top {100 * r['top']:+5.1f}  x {100 * r['lower'][0]:+5.1f} "
                  f"{100 * r['upper'][0]:+5.1f}  y {100 * r['lower'][1]:+5.1f} {100 * r['upper'][1]:+5.1f}  "
                  f"worst {100 * r['worst']:.1f}")
    made = sum(e.kind == "make" for e in inf.demo.events)
    print(f"{len(inf.demo.events)} tags ({made} makes) on the inferred surfaces")
    if w.min_depth:
        print(f"treads deepened for the robot's sole (s = {w.scale:.3f}): "
              + ", ".join(f"{k} {v:g} m" for k, v in w.min_depth.items()))
    print(f"wrote {w.side}")
    print(f"wrote {w.scenario} (check it: climb validate {w.scenario})")
    return 0


def _cmd_plan(args) -> int:
    from toolbox.app.pipeline import format_summary, plan_scenario

    _, plan, paths = plan_scenario(args.scenario, args.out, _progress_for(args.scenario), planner_overrides(args))
    print(format_summary(plan))
    for kind, path in paths.items():
        print(f"wrote {path}")
    return 0 if plan.success else 1


class _Progress:
    """One line per posture on stderr, with a bar: [####......] k/N name status. k counts the
    distinct postures solved: a posture solved again (an adaptation re-plans it) is marked
    'again' and does not advance the bar; postures an adaptation adds raise N."""

    def __init__(self):
        self.names: list[str] = []
        self.total = None

    @property
    def k(self) -> int:
        return len(self.names)

    def __call__(self, post):
        again = post.name in self.names
        if not again:
            self.names.append(post.name)
        total = max(self.total or 0, self.k)
        width = 20
        done = int(width * self.k / total)
        s = post.solution
        print(f"  [{'#' * done}{'.' * (width - done)}] {self.k:2d}/{total} {post.name:16s} "
              f"{'ok' if s.success else 'FAILED'}{' (again)' if again else ''} "
              f"({s.iterations} it, {1e3 * s.time_s:.0f} ms)", file=sys.stderr, flush=True)


def _progress_for(scenario_path):
    bar = _Progress()
    try:
        from toolbox.model.data import resolve_scenario
        from toolbox.app.scenario import load_config

        cfg = load_config(resolve_scenario(scenario_path)[0])
        n = len(cfg["stages"]) if cfg["stages"] else None
        if n:
            bar.total = 2 * n - 1 if cfg["planner"]["transitions"] else n
    except ToolboxError:
        pass
    return bar


def _sim_progress(r):
    print(f"  PyBullet {r['name']:18s} {'pass' if r['passed'] else 'FAIL'} (drift {1e3 * r['base_drift_m']:.1f} mm, "
          f"slip {1e3 * r['max_contact_slip_m']:.1f} mm)", file=sys.stderr, flush=True)


def _cmd_run(args) -> int:
    from toolbox.app.pipeline import run_scenario
    from toolbox.app.report import format_execution, format_run

    pages, table = {}, None  # file -> the blocks it has: the run's table and / or its wall-time sentence
    if args.markdown:  # the blocks must exist before the run, not after it
        from toolbox.app.record import record_block_name, wall_time_block_name

        table = args.block or record_block_name(args.scenario)
        for page in args.markdown:
            pages[page] = [name for name in (table, wall_time_block_name(table)) if _has_block(page, name)]
            if not pages[page]:
                raise ToolboxError(f"{page}: no '<!-- {table} -->' ... '<!-- /{table} -->' block (the run's table) "
                                   f"and no '<!-- {wall_time_block_name(table)} -->' ... block (its wall time) to "
                                   "write into")
    res = run_scenario(args.scenario, args.out, _progress_for(args.scenario), figures=not args.no_figures,
                       overrides=planner_overrides(args), check_progress=_sim_progress)
    print(format_run(res["plan"], res["check"], res["statics"]))
    from toolbox.app.report import format_robustness

    for key, block in res["check"].items():
        if key.startswith("execution_"):
            print(f"{key[len('execution_'):]}: " + format_execution(block).splitlines()[-1])
        elif key.startswith("robustness"):
            print(format_robustness(block).replace("robustness:", f"{key}:", 1))
    t = res["check"].get("run_timings")
    if t:
        from toolbox.app.record import wall_time_text

        print(f"wall time {wall_time_text(t)}")
    for kind, path in res["paths"].items():
        if kind != "figures":
            print(f"wrote {path}")
    for path in res["paths"].get("figures", []):
        print(f"wrote {path}")
    if pages:
        command = (f"climb run {args.scenario}" + "".join(f" --markdown {page}" for page in pages)
                   + (f" --block '{args.block}'" if args.block else ""))
        for page, names in pages.items():
            for name in names:
                write_run_record(page, name, res["paths"]["plan.json"], command, sentence=name != table)
                print(f"wrote {page} (block '{name}')")
    return 0 if res["passed"] else 1


def _cmd_execute(args) -> int:
    from toolbox.app.report import execute_plan_file, format_execution, format_robustness

    if args.markdown and args.robustness is None:
        raise ToolboxError("climb execute: --markdown writes the robustness table: give --robustness too")

    progress = (lambda r: print(f"  {r['case']:<16} {'executed' if r['executed'] else 'NOT executed'}", flush=True)) \
        if args.robustness is not None and args.workers <= 1 else None
    settings = None
    if args.stabiliser is not None:
        from toolbox.sim.execute import ExecuteSettings

        settings = ExecuteSettings(stabiliser=args.stabiliser)
    execution, paths = execute_plan_file(args.plan, settings=settings, video=args.video, figures=not args.no_figures,
                                         robustness=args.robustness, workers=args.workers, progress=progress,
                                         simulator=args.sim)
    print(f"simulator: {args.sim}")
    print(format_execution(execution))
    ok = execution["executed"]
    if args.robustness is not None:
        from toolbox.app.report import robustness_key

        block = json.loads(paths[0].read_text())[robustness_key(args.sim)]
        print(format_robustness(block))
        ok = ok and block["all_required_executed"]
        if args.markdown:
            from toolbox.sim.robustness import robustness_markdown

            sim = ("" if args.sim == "pybullet" else f" --sim {args.sim}") + (" --no-stabiliser" if args.stabiliser is False else "")
            _write_block(args.markdown, args.block or robustness_key(args.sim),
                         robustness_markdown(block, f"`climb execute {args.plan}{sim} --robustness {args.robustness}`:"))
    for p in paths:
        print(f"wrote {p}")
    return 0 if ok else 1


def write_run_record(path, name: str, plan_json, command: str, sentence: bool = False) -> None:
    """The run record (toolbox.app.record) of the run whose plan.json is ``plan_json`` into the
    block ``name`` of the markdown file ``path``, headed by ``command`` and today's date
    (``sentence``: its wall-time sentence alone)."""
    import datetime

    from toolbox.app.record import record_markdown, run_record, wall_time_markdown

    today = datetime.date.today().isoformat()
    text = (wall_time_markdown(plan_json, command, today) if sentence
            else record_markdown(run_record(plan_json), command, today))
    _write_block(path, name, text)


def _has_block(path, name: str) -> bool:
    path = Path(path)
    doc = path.read_text() if path.is_file() else ""
    return f"<!-- {name} -->" in doc and f"<!-- /{name} -->" in doc


def _write_block(path, name: str, text: str | None) -> None:
    """Replace the text between ``<!-- name -->`` and ``<!-- /name -->`` in the file ``path``
    (``text`` None: only check that the block is there)."""
    from toolbox.errors import ToolboxError

    path = Path(path)
    doc = path.read_text() if path.is_file() else ""
    begin, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    if begin not in doc or end not in doc:
        raise ToolboxError(f"{path}: no '{begin}' ... '{end}' block to write the table into")
    if text is None:
        return
    a, b = doc.index(begin) + len(begin), doc.index(end)
    path.write_text(doc[:a] + "\n" + text + doc[b:])


def _cmd_check(args) -> int:
    from toolbox.app.report import check_plan_file, format_check
    from toolbox.sim.pybullet_check import CheckSettings

    result, path = check_plan_file(args.plan, CheckSettings(replay=args.replay), progress=_sim_progress)
    print(format_check(result))
    print(f"wrote {path}")
    return 0 if result["passed"] else 1


def _cmd_plot(args) -> int:
    from toolbox.io.plan_json import read_plan_json, robot_for_plan
    from toolbox.app.report import make_figures
    from toolbox.model.robot import Robot, robot_config_of_plan

    out = Path(args.dir)
    plan = read_plan_json(out / "plan.json")
    robot = robot_for_plan(Robot.load(robot_config_of_plan(plan, out)), plan)
    for path in make_figures(out, robot, tuple(args.formats)):
        print(f"wrote {path}")
    return 0


def _cmd_scenarios(args) -> int:
    from toolbox.model.data import packaged_scenarios
    from toolbox.app.scenario import load_config

    for name, path in packaged_scenarios().items():
        cfg = load_config(path)
        first = next((line[2:] for line in path.read_text().splitlines() if line.startswith("# ")), "")
        print(f"{name:28s} {first}")
        print(f"{'':28s} {path}  (robot {cfg['robot']})")
    return 0


def _cmd_validate(args) -> int:
    from toolbox.app.scenario import load_scenario

    sc = load_scenario(args.scenario)
    import numpy as np

    boxes = ", ".join(f"{b.name} {np.round(b.size, 3).tolist()} m" for b in sc.environment.boxes) or "no boxes"
    print(f"{sc.path}: valid; robot {sc.robot.name}, {len(sc.stages)} stages, {boxes}, solver {sc.options.solver}")
    for st in sc.stages:
        print(f"  {st.name}: " + ", ".join(f"{c.site}@{c.surface}" for c in st.contacts))
    return 0


def _cmd_sweep(args) -> int:
    from toolbox.app.sweep import plot_sweep, run_sweep

    def progress(k, n, rec):
        width = 20
        done = int(width * k / n)
        state = "climbed" if rec.get("climbed") else (rec.get("error") or rec.get("status", "?"))
        print(f"  [{'#' * done}{'.' * (width - done)}] {k}/{n} {rec.get('params', '')}: {str(state)[:80]}",
              file=sys.stderr, flush=True)

    results = run_sweep(args.scenario, args.grid, args.out, args.scheduler, args.workers, not args.no_pybullet,
                        progress, threads=args.threads)
    keys = sorted({k for r in results for k in r["params"]})
    print("  ".join(f"{k:>24s}" for k in keys) + f"  {'climbed':>8s}  {'stances ok':>10s}  error")
    for r in results:
        print("  ".join(f"{r['params'][k]!s:>24s}" for k in keys) +
              f"  {str(r['climbed']):>8s}  {sum(r.get('stages_ok', [])):>4d}/{r.get('stages', '?')!s:<5s}  {r.get('error', '')[:60]}")
    for path in plot_sweep(results, args.out):
        print(f"wrote {path}")
    print(f"wrote {Path(args.out) / 'results.csv'}")
    return 0


def _cmd_export(args) -> int:
    from toolbox.app.export import export_stage

    for kind, path in export_stage(args.scenario, args.stage, args.out).items():
        print(f"wrote {kind:6s} {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="climb", description="Humanoid obstacle climbing from human demonstrations.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--threads", type=int, default=None, metavar="N",
                        help="BLAS/OpenMP threads of this process and of sweep workers (default: $CLIMB_THREADS, "
                             "else 1: the stage NLPs are too small for a second thread to help)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for add in (_robot_commands, _demo_commands, _run_commands, _scenario_commands, _bench_command):
        add(sub)  # in this order: ``climb --help`` lists the commands as they are added
    return parser


def _robot_commands(sub) -> None:
    """climb model, climb robot check, climb urdf."""
    p = sub.add_parser("model", help="print a robot's joints, frames, chains and contact sites")
    p.add_argument("robot", nargs="?", default=None, help="robot folder or robot.yaml (default: robots/coman)")
    p.set_defaults(func=_cmd_model)

    robot = sub.add_parser("robot", help="robot descriptions: check, spheres")
    rsub = robot.add_subparsers(dest="robot_command", metavar="SUBCOMMAND")
    rsub.required = True
    p = rsub.add_parser("check", help="check a robot.yaml and its URDF: masses, limits, the home posture standing "
                                      "on both soles (exit 1 if a check fails)")
    p.add_argument("robot", nargs="?", default=None, help="robot folder or robot.yaml (default: robots/coman)")
    p.set_defaults(func=_cmd_robot_check)
    p = rsub.add_parser("spheres", help="fit collision spheres to each link's mesh geometry and print their coverage "
                                        "(a markdown table; docs/robot-model.md)")
    p.add_argument("target", help="a URDF file, a robot folder or robot.yaml, or a packaged robot's name")
    p.add_argument("--spheres", default="2,3", help="sphere counts per link, comma-separated (default 2,3)")
    p.add_argument("--links", default="", help="only these links, comma-separated (default: every link with a mesh)")
    p.add_argument("--use", default="collision", choices=("collision", "visual"), help="which geometry to cover")
    p.add_argument("--samples", type=int, default=20000, help="surface points the coverage is measured on")
    p.add_argument("--seed", type=int, default=1, help="the samples' seed")
    p.add_argument("--write", metavar="FILE", help="write the fitted spheres as a robot's collision_spheres file "
                                                   "(robot.yaml key collision_spheres) instead of the table")
    p.set_defaults(func=_cmd_robot_spheres)

    p = sub.add_parser("urdf", help="generate a robot's URDF from its parameter table (model.yaml)")
    p.add_argument("table", help="the parameter table, e.g. robots/coman/model.yaml")
    p.add_argument("--out", help="URDF to write (default: <name>.urdf beside the table)")
    p.add_argument("--check", action="store_true", help="only check that the URDF is current")
    p.set_defaults(func=_cmd_urdf)


def _demo_commands(sub) -> None:
    """climb demo synth|import|tag|show|map|scenario."""
    demo = sub.add_parser("demo", help="human demonstrations: synth, import, tag, show, map, scenario")
    dsub = demo.add_subparsers(dest="demo_command", metavar="SUBCOMMAND")
    dsub.required = True
    p = dsub.add_parser("synth", help="generate the synthetic table-climbing demonstration (MCAP, Motive CSV, C3D)")
    p.add_argument("--out", default="scenarios/demos", help="output folder")
    p.add_argument("--name", default="table_climb", help="file name stem")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--table-height", type=float, default=0.65, help="[m]")
    p.set_defaults(func=_cmd_demo_synth)
    p = dsub.add_parser("import", help="convert a Motive CSV / C3D / BVH recording (+ optional side file) to the MCAP log")
    p.add_argument("file")
    p.add_argument("--format", choices=["motive-csv", "c3d", "bvh", "mcap"], default=None)
    p.add_argument("--meta", default=None, help="side file (default: <name>.demo.yaml beside the file)")
    p.add_argument("--events", default=None, help="tags YAML (overrides the side file's)")
    p.add_argument("--out", required=True, help="MCAP file to write")
    p.set_defaults(func=_cmd_demo_import)
    p = dsub.add_parser("tag", help="suggest contact tags from marker kinematics; compare with the file's tags")
    p.add_argument("file")
    p.add_argument("--meta", default=None)
    p.add_argument("--out", default=None, help="write the suggested tags as YAML")
    p.set_defaults(func=_cmd_demo_tag)
    p = dsub.add_parser("show", help="print the contact stages and plot the demonstration")
    p.add_argument("file")
    p.add_argument("--meta", default=None)
    p.add_argument("--out", default="figures", help="folder for the figures")
    p.add_argument("--formats", nargs="+", default=["png", "pdf"])
    p.set_defaults(func=_cmd_demo_show)
    p = dsub.add_parser("map", help="suggest a marker mapping from a recording's labels; write a side file to edit")
    p.add_argument("file")
    p.add_argument("--out", default=None, help="side file to write (default: print it)")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_demo_map)
    p = dsub.add_parser("scenario", help="infer a recording's marker offsets, obstacles and tags; write them to a side "
                                         "file and a scenario that retargets the climb to a robot")
    p.add_argument("file", help="the recording (MCAP, Motive CSV, C3D, BVH)")
    p.add_argument("--out", required=True, help="scenario file to write (SCENARIO.yaml)")
    p.add_argument("--meta", default=None, help="the recording's side file (default: <name>.demo.yaml beside it; "
                                               "its mapping, units, axes, offsets, tagging are used)")
    p.add_argument("--side", default=None, help="side file to write (default: <SCENARIO stem>.demo.yaml beside it)")
    p.add_argument("--robot", default=None, help="robot folder or robot.yaml (default: robots/coman)")
    p.add_argument("--front-x", type=float, default=0.25, help="x of the first box's front face in the robot's world [m]")
    p.add_argument("--friction", type=float, default=None,
                   help="friction coefficient of the floor and the boxes, written as environment.friction (default: "
                        "left out, the environment's 0.5; a recording cannot tell it). The CMU ladder excerpt's "
                        "written scenario plans its stances at 0.8 (the hand-written scenario's) and not at 0.5 "
                        "(docs/demonstrations.md)")
    p.add_argument("--force", action="store_true", help="overwrite the scenario and side file")
    p.set_defaults(func=_cmd_demo_scenario)


def _run_commands(sub) -> None:
    """climb run, check, execute, plot, sweep."""
    p = sub.add_parser("run", help="the whole job: plan, PyBullet check, figures (DIR/plan.json, plan.mcap, "
                                   "check.json, figures/)")
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--out", default=None, help=OUT_HELP)
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--markdown", default=None, metavar="FILE", action="append",
                   help="also write the run's results table (toolbox.app.record) into FILE's "
                        "<!-- climb run <scenario stem> --> ... <!-- /climb run <scenario stem> --> block "
                        "(docs/demonstrations.md holds the ladder's) and its wall time per phase into FILE's "
                        "<!-- climb run <scenario stem>: wall time --> block (the README's), whichever FILE has; "
                        "checked before the run; may be given more than once")
    p.add_argument("--block", default=None, metavar="NAME",
                   help="with --markdown: the table block's name instead (the wall time's: 'NAME: wall time')")
    _planner_flags(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("check", help="check DIR/plan.json in PyBullet: DIR/check.json")
    p.add_argument("plan", help="a plan.json")
    p.add_argument("--replay", action="store_true",
                   help="also the naive replay: the postures joined by linear interpolation and executed "
                        "(check.json's replay block, reported, not judged; off by default)")
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("execute", help="execute DIR/plan.json's motion in PyBullet: DIR/check.json's execution "
                                       "block (exit 1: not executed, 2: bad input)")
    p.add_argument("plan", help="a plan.json with a motion block")
    p.add_argument("--video", action="store_true", help="also write DIR/figures/climb.mp4")
    p.add_argument("--no-figures", action="store_true", help="skip the contact-schedule figure")
    p.add_argument("--robustness", nargs="?", const="all", default=None, metavar="CASES",
                   help="also execute the motion under each perturbation alone: 'all' (the default), case names "
                        "separated by commas (nominal, latency_1ms, latency_2ms, latency_5ms, gains_x0.5, gains_x2, "
                        "friction_x0.7, mass_x1.1, noise_0.2deg, push_5Ns) or key=value (an ExecuteSettings field); "
                        "check.json's robustness block, figures/robustness.png; exit 1 also when a required case "
                        "(all but latency_5ms) is not executed")
    p.add_argument("--workers", type=int, default=1, help="processes running the robustness cases (default 1)")
    p.add_argument("--sim", default="pybullet", metavar="SIMULATOR",
                   help="pybullet (default; check.json's execution block) or mujoco (execution_mujoco)")
    p.add_argument("--markdown", default=None, metavar="FILE",
                   help="write the robustness table into FILE's <!-- robustness --> block (docs/verification.md; "
                        "robustness_mujoco with --sim mujoco)")
    p.add_argument("--block", default=None, metavar="NAME", help="with --markdown: the block's name instead")
    p.add_argument("--stabiliser", action=argparse.BooleanOptionalAction, default=None,
                   help="balance feedback on the centre of mass through the contacts held on top of the joint loop "
                        "(toolbox.sim.stabiliser; ExecuteSettings.stabiliser, on by default): --no-stabiliser "
                        "executes with the joint loop alone")
    p.set_defaults(func=_cmd_execute)

    p = sub.add_parser("plot", help="(re)draw the figures of an output folder")
    p.add_argument("dir", help="the folder holding plan.json (and convergence.json)")
    p.add_argument("--formats", nargs="+", default=["png", "pdf"])
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("sweep", help="a grid of full runs (plan + PyBullet check) on Dask: DIR/results.csv")
    p.add_argument("scenario")
    p.add_argument("--grid", action="append", required=True,
                   help="KEY=START:STOP:STEP or KEY=V1,V2 (scenario key path, e.g. environment.table.height); repeatable")
    p.add_argument("--out", required=True, help="output folder (re-running resumes)")
    p.add_argument("--scheduler", default=None, help="tcp://HOST:PORT of an existing Dask scheduler")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: cores)")
    p.add_argument("--no-pybullet", action="store_true", help="plan only")
    p.set_defaults(func=_cmd_sweep)


def _scenario_commands(sub) -> None:
    """climb scenarios, validate, export, plan."""
    p = sub.add_parser("scenarios", help="list the packaged scenarios (runnable by name: climb run table_climb)")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("validate", help="load and validate a scenario file; print its stages")
    p.add_argument("scenario")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("export", help="a stage's NLP for other planners: .casadi solver, C code, JSON")
    p.add_argument("scenario")
    p.add_argument("--stage", type=int, required=True, help="stage index")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("plan", help="plan every contact stage of a scenario: DIR/plan.json and DIR/plan.mcap")
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--out", default=None, help=OUT_HELP)
    _planner_flags(p)
    p.set_defaults(func=_cmd_plan)


def _bench_command(sub) -> None:
    """climb bench."""
    p = sub.add_parser("bench", help="benchmarks (see docs/performance.md)")
    p.add_argument("what", nargs="?", choices=["planner", "kinematics", "motion"], default="planner",
                   help="what to benchmark (default: planner, which includes kinematics and, without --quick, "
                        "the motion: motion.plan_s, motion.execute_s)")
    p.add_argument("--scenario", default="table_climb",
                   help="scenario for the planner benchmark (default: the packaged table_climb)")
    p.add_argument("--no-jit", action="store_true", help="skip the JIT-compiled solves (planner.jit, motion.jit)")
    p.add_argument("--robot", default=None, help="robot folder (default: robots/coman)")
    p.add_argument("--backend", default="transcribed", help="kinematics backend")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("--json", help="also write the results as JSON to this file")
    p.add_argument("--markdown", metavar="PERFORMANCE_MD",
                   help="rewrite the generated tables of this file (docs/performance.md) and the exact-vs-L-BFGS "
                        "sentence of the method.md beside it from this run")
    p.add_argument("--compare-solvers", action="store_true",
                   help="also plan the motion's first stance pair with Ipopt and with fatrop (slow: fatrop "
                        "generates its own derivatives of the whole segment graph)")
    p.add_argument("--into", metavar="BENCH_JSON",
                   help="with `motion`: replace the motion keys of this planner record (e.g. "
                        "docs/bench-results.json) with this run's and write it back (with --markdown: the docs "
                        "from the updated record)")
    p.set_defaults(func=_cmd_bench)


SCENARIO_HELP = "scenario YAML (e.g. scenarios/table_climb.yaml) or the name of a packaged one (climb scenarios)"
OUT_HELP = "output folder (default: the scenario's outputs.directory; ./out/<name> for a packaged scenario)"


def _planner_flags(p) -> None:
    """One flag per planner option that declares one (toolbox.plan.options.PlannerOptions), as a scenario override."""
    from toolbox.options import allowed_values, option_fields
    from toolbox.plan.options import PlannerOptions

    for f in option_fields(PlannerOptions):
        m = f.metadata
        if m["cli"]:
            allowed = f"{{{','.join(map(str, allowed_values(m['choices'])))}}}" if m["choices"] is not None else None
            p.add_argument(m["cli"], dest=f"planner.{m['key']}", default=None, metavar=allowed,
                           help=f"{m['doc']} (default: the scenario's; checked as planner.{m['key']})")


def planner_overrides(args) -> dict:
    """The planner flags given, as scenario overrides {planner.<key>: value}."""
    return {k: v for k, v in vars(args).items() if k.startswith("planner.") and v is not None}


def _threads_argument(argv: Sequence[str]) -> Optional[str]:
    """The value of a global ``--threads N`` / ``--threads=N`` (before the subcommand), or None."""
    for i, a in enumerate(argv):
        if a == "--threads" and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith("--threads="):
            return a.split("=", 1)[1]
        if not a.startswith("-"):
            break  # the subcommand: global options come before it
    return None


def main(argv: Optional[Sequence[str]] = None) -> int:
    import warnings

    from toolbox.solve.threads import limit_threads

    argv = list(sys.argv[1:] if argv is None else argv)
    try:  # before the parser is built: building it loads numpy and casadi
        limit_threads(_threads_argument(argv))
    except ToolboxError as exc:
        print(f"climb: error: {exc}", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    previous = warnings.formatwarning
    warnings.formatwarning = lambda message, *a, **k: f"climb: warning: {message}\n"
    try:
        return int(args.func(args) or 0)
    except ToolboxError as exc:
        if args.debug:
            raise
        print(f"climb: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("climb: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (climb scenarios | head): not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as exc:  # an internal error: one line unless --debug
        if args.debug:
            raise
        print(f"climb: internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)",
              file=sys.stderr)
        return 3
    finally:
        warnings.formatwarning = previous


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
