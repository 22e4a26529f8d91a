"""The ``climb`` command line: each subcommand parses arguments, calls one library function, prints."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Optional, Sequence

from .errors import ToolboxError

__all__ = ["main", "build_parser"]


def _cmd_model(args) -> int:
    from .robot import Robot

    print(Robot.load(args.robot).summary())
    return 0


def _cmd_urdf(args) -> int:
    from .modelgen import load_table, urdf_xml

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


def _cmd_bench(args) -> int:
    if args.what == "kinematics":
        from .bench.kinematics import bench_kinematics, format_kinematics

        result = bench_kinematics(args.robot, backend=args.backend, repeats=200 if args.quick else 2000)
        print(format_kinematics(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="climb", description="Humanoid obstacle climbing from human demonstrations.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("model", help="print a robot's joints, frames, chains and contact sites")
    p.add_argument("robot", nargs="?", default=None, help="robot folder or robot.yaml (default: robots/coman)")
    p.set_defaults(func=_cmd_model)

    p = sub.add_parser("urdf", help="generate a robot's URDF from its parameter table (model.yaml)")
    p.add_argument("table", help="the parameter table, e.g. robots/coman/model.yaml")
    p.add_argument("--out", help="URDF to write (default: <name>.urdf beside the table)")
    p.add_argument("--check", action="store_true", help="only check that the URDF is current")
    p.set_defaults(func=_cmd_urdf)

    p = sub.add_parser("bench", help="benchmarks (see docs/performance.md)")
    p.add_argument("what", choices=["kinematics"], help="what to benchmark")
    p.add_argument("--robot", default=None, help="robot folder (default: robots/coman)")
    p.add_argument("--backend", default="transcribed", help="kinematics backend")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("--json", help="also write the results as JSON to this file")
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ToolboxError as exc:
        if args.debug:
            raise
        print(f"climb: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
