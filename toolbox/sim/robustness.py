"""The same motion executed under one perturbation at a time: what a robot would see (latency,
gains, friction, masses, sensor noise, a push). ``climb execute --robustness`` and
:func:`toolbox.app.report.execute_plan_file` write the table as check.json's ``robustness``
block; the plain verdict stays the nominal execution's.

A case is a name and the :class:`~toolbox.sim.execute.ExecuteSettings` fields it changes
(:data:`CASES`); a spec names cases (``all``, ``latency_1ms,gains_x2``) or gives one ad hoc
(``latency_s=0.003``).
"""
from __future__ import annotations

import dataclasses
import time

from toolbox.errors import ToolboxError
from toolbox.sim.execute import PERTURBATIONS, ExecuteSettings

__all__ = ["CASES", "REQUIRED", "parse_cases", "run_robustness", "robustness_markdown"]

#: name -> the execution settings it changes (the push: 5 N s on the base, forwards, over 0.1 s at half
#: the motion's duration: 50 N, about 0.16 m/s of the whole robot's momentum for COMAN's 31.5 kg)
CASES: dict[str, dict] = {
    "nominal": {},
    "latency_1ms": {"latency_s": 0.001},
    "latency_2ms": {"latency_s": 0.002},
    "latency_5ms": {"latency_s": 0.005},
    "gains_x0.5": {"gain_scale": 0.5},
    "gains_x2": {"gain_scale": 2.0},
    "friction_x0.7": {"friction_scale": 0.7},
    "mass_x1.1": {"mass_scale": 1.1},
    "noise_0.2deg": {"position_noise_rad": 0.0035},
    "push_5Ns": {"push_N_s": 5.0},
}

#: the cases a robot's execution must survive (latency_5ms is reported, not required)
REQUIRED = tuple(c for c in CASES if c != "latency_5ms")


def _value(key: str, text: str, spec: str):
    field = {f.name: f for f in dataclasses.fields(ExecuteSettings)}[key]
    try:
        if key == "push_direction":
            v = tuple(float(x) for x in text.split(":"))
        elif key == "noise_seed":
            v = int(text)
        else:
            v = float(text)
    except ValueError:
        raise ToolboxError(f"--robustness {spec!r}: {key} expects "
                           f"{'x:y:z' if key == 'push_direction' else 'a number'}, got {text!r}") from None
    del field
    return v


def parse_cases(spec: str | None) -> dict[str, dict]:
    """{case name: settings it changes} of a spec: ``all`` (or None), names of :data:`CASES`
    separated by commas, or ad hoc ``key=value`` items (one case each; ``key`` a perturbation field
    of ExecuteSettings). The nominal case always comes first."""
    spec = "all" if spec is None else str(spec).strip()
    if not spec:
        raise ToolboxError("--robustness: empty case list; give 'all' or names from " + ", ".join(CASES))
    out = {"nominal": {}}
    for item in (s.strip() for s in spec.split(",")):
        if item == "all":
            out.update(CASES)
        elif "=" in item:
            key, text = (x.strip() for x in item.split("=", 1))
            if key not in PERTURBATIONS:
                raise ToolboxError(f"--robustness {spec!r}: unknown setting {key!r}; allowed: {', '.join(PERTURBATIONS)}")
            out[f"{key}={text}"] = {key: _value(key, text, spec)}
        elif item in CASES:
            out[item] = CASES[item]
        else:
            raise ToolboxError(f"--robustness {spec!r}: unknown case {item!r}; allowed: all, {', '.join(CASES)}, "
                               "or key=value with a key of " + ", ".join(PERTURBATIONS))
    for name, change in out.items():  # every case's settings validate (a bad value names its key)
        dataclasses.replace(ExecuteSettings(), **change)
    return out


def _failed_in(execution: dict) -> str | None:
    """The segment where a failed execution went wrong: where it fell, else its worst deviation."""
    if execution["executed"]:
        return None
    segs = [s for s in execution["segments"] if s.get("reached")]
    if execution.get("fell_at_s") is not None:
        t = execution["fell_at_s"]
        for s in segs:
            if s["t0"] <= t < s["t1"] or s["kind"] == "hold" and t >= s["t0"]:
                return s["name"]
    return max(segs, key=lambda s: s["max_base_deviation_m"])["name"] if segs else None


def _row(name: str, change: dict, execution: dict, wall_s: float, required: bool) -> dict:
    sat = max((s["saturated_fraction"] for s in execution["segments"]), default=0.0)
    return {"case": name, "perturbation": change, "required": bool(required),
            "executed": execution["executed"], "reasons": execution["reasons"],
            "max_base_deviation_m": execution["max_base_deviation_m"],
            "final_base_error_m": execution["final_base_error_m"], "fell_at_s": execution["fell_at_s"],
            "failed_in": _failed_in(execution), "max_saturated_fraction": sat,
            "rms_normal_error_N": execution.get("rms_normal_error_N"), "wall_s": wall_s}


def _run_case(plan: dict, robot, base: ExecuteSettings, name: str, change: dict, required: bool,
              motion=None) -> dict:
    from toolbox.sim.execute import execute_motion

    t0 = time.perf_counter()
    execution = execute_motion(plan, robot, dataclasses.replace(base, **change), motion=motion)
    return _row(name, change, execution, time.perf_counter() - t0, required)


def _worker(args) -> dict:
    plan_path, name, change, base, required = args
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(plan_path)
    return _run_case(plan, robot, base, name, change, required)


def run_robustness(plan: dict, robot, cases: dict[str, dict], base: ExecuteSettings | None = None,
                   workers: int = 1, plan_path=None, motion=None, progress=None, required=None) -> dict:
    """check.json's ``robustness`` block: one row per case (executed, worst base deviation, final
    error, where it failed, the worst share of saturated steps in a segment, the RMS difference between
    the held contacts' realised and planned normal forces), in ``cases`` order.
    ``required``: the case names that must execute (None: :data:`REQUIRED`); ``workers`` > 1 runs
    cases in that many processes (needs ``plan_path``)."""
    base = base or ExecuteSettings()
    need = set(REQUIRED if required is None else required) | {"nominal"}
    t0 = time.perf_counter()
    items = [(n, c, n in need) for n, c in cases.items()]
    if workers > 1 and plan_path is not None and len(items) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            rows = list(pool.map(_worker, [(str(plan_path), n, c, base, r) for n, c, r in items]))
    else:
        rows = []
        for n, c, r in items:
            rows.append(_run_case(plan, robot, base, n, c, r, motion))
            if progress is not None:
                progress(rows[-1])
    return {"cases": rows, "required": [r["case"] for r in rows if r["required"]],
            "all_required_executed": all(r["executed"] for r in rows if r["required"]),
            "push": "push_N_s on the base's origin along push_direction over push_duration_s, at push_at_s "
                    "(< 0: half the motion)", "wall_s": time.perf_counter() - t0, "workers": workers}


def robustness_markdown(block: dict, title: str) -> str:
    """A markdown table of a ``robustness`` block."""
    L = [f"{title}", "", "| case | perturbation | executed | worst base deviation [mm] | final error [mm] | "
         "failed in | worst saturated share | RMS normal-force error [N] |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in block["cases"]:
        pert = ", ".join(f"{k} = {v}" for k, v in r["perturbation"].items()) or "-"
        ok = "yes" if r["executed"] else ("**no**" if r["required"] else "no (reported)")
        fell = f" (fell at {r['fell_at_s']:.2f} s)" if r["fell_at_s"] is not None else ""
        L.append(f"| {r['case']} | {pert} | {ok} | {1e3 * r['max_base_deviation_m']:.1f} | "
                 f"{1e3 * r['final_base_error_m']:.1f} | {(r['failed_in'] or '-') + fell} | "
                 f"{r['max_saturated_fraction']:.2f} | "
                 f"{'-' if r.get('rms_normal_error_N') is None else format(r['rms_normal_error_N'], '.1f')} |")
    return "\n".join(L) + "\n"
