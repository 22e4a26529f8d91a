"""docs/performance.md's planner tables and docs/method.md's exact-vs-L-BFGS sentence, written from
a `climb bench` JSON record (``climb bench --json FILE --markdown docs/performance.md``), so the
numbers in the docs are the ones measured (tests/test_bench_docs.py checks they still are).

Each generated part sits between two marker lines; everything outside them is left as written.
"""
from __future__ import annotations

from pathlib import Path

from toolbox.errors import ToolboxError

__all__ = ["BEGIN", "END", "LBFGS_BEGIN", "LBFGS_END", "performance_markdown", "lbfgs_sentence", "replace_block",
           "write_docs", "TARGETS", "DocsError"]

BEGIN = "<!-- climb bench --markdown: begin (generated from docs/bench-results.json; do not edit) -->"
END = "<!-- climb bench --markdown: end -->"
LBFGS_BEGIN = "<!-- climb bench: exact vs L-BFGS (generated) -->"
LBFGS_END = "<!-- /climb bench -->"

#: The issue's targets: (key, label, bound, "<=" or ">=").
TARGETS = [("stage_nlp.exact.median_ms", "stage NLP median, Ipopt exact [ms]", 20.0, "<="),
           ("stage_nlp.exact.solved", "postures solved from the plan's start (of 13)", 13, ">="),
           ("plan.warm_s", "whole plan, warm [s]", 1.0, "<="),
           ("plan.cold_s", "whole plan, cold: new process to plan.json [s]", 5.0, "<="),
           ("speedup_vs_scipy", "speed-up vs SLSQP with exact derivatives (median over postures)", 20.0, ">="),
           ("motion.plan_s", "motion: all segments of the default climb [s]", 10.0, "<="),
           ("peak_rss_mb", "peak RSS of a new process planning the climb (the cold plan) [MB]", 500.0, "<=")]


class DocsError(ToolboxError):
    """A docs file without the markers the generated part goes between (``path``, ``marker``)."""

    def __init__(self, path, marker: str):
        self.path, self.marker = Path(path), marker
        super().__init__(f"{self.path}: marker line {marker!r} not found (the generated part goes between the "
                         f"begin and end markers)")


def _get(r: dict, key: str):
    node = r
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _fmt(v, digits: int = 1) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{digits}f}"


def _lever_value(r: dict, key: str, lever: str):
    """The target's value with a lever configuration (None where the bench has no such number)."""
    lv = r.get("levers", {}).get(lever, {})
    if "skipped" in lv or not lv:
        return None
    cold = (r.get("plan", {}).get("levers_cold") or {}).get(lever, {})
    return {"stage_nlp.exact.median_ms": _get(lv, "stage_nlp.median_ms"), "stage_nlp.exact.solved": _get(lv, "stage_nlp.solved"),
            "plan.warm_s": lv.get("warm_s"), "plan.cold_s": cold.get("wall_s"),
            "speedup_vs_scipy": r.get("speedup_vs_scipy_levers") if lever == _get(r, "baseline_scipy.levers.configuration") else None,
            "peak_rss_mb": cold.get("peak_rss_mb"),
            "motion.plan_s": _get(r, "motion.jit.plan_s")}.get(key)


def _default_value(r: dict, key: str):
    """The target's value in the default configuration; peak RSS is the default cold plan's (a new
    process, as in the opt-in column), the bench process's in a record without cold plans."""
    if key == "peak_rss_mb":
        cold = _get(r, "plan.levers_cold.default.peak_rss_mb")
        return cold if cold is not None else _get(r, key)
    return _get(r, key)


def _verdict(v, bound, op) -> str:
    if v is None:
        return "not measured"
    ok = v <= bound if op == "<=" else v >= bound
    return "met" if ok else "MISSED"


def _load_sentence(r: dict) -> str:
    """What the record says of other work on the machine during the run."""
    ld = r.get("load")
    if not ld:  # records before 2026-12-18 kept no load average; those runs shared the machine
        return "The machine is shared: other solves ran on the same 2 cores, so the times are noisy."
    fmt = lambda v: " / ".join(f"{x:.2f}" for x in v)  # noqa: E731
    return (f"Load average (1 / 5 / 15 min) {fmt(ld['start'])} when the run started and {fmt(ld['end'])} when it "
            f"ended (the run itself keeps about one of the {r['machine'].get('cpus')} cores busy, two while the "
            f"motion's stance pairs run in parallel).")


def performance_markdown(r: dict) -> str:
    """The generated part of docs/performance.md (between :data:`BEGIN` and :data:`END`)."""
    m = r["machine"]
    L = [BEGIN, "",
         f"Measured by `climb bench --json docs/bench-results.json --markdown docs/performance.md` "
         f"({'quick' if r['quick'] else 'full'} run, median of {r['repeats']} per solve) on {m.get('cpus')} cores "
         f"({m.get('cpu', '?')}), Python {m.get('python')}, casadi {m.get('casadi')}, pinocchio {m.get('pinocchio')}; "
         f"BLAS threads {r.get('threads', {}).get('OPENBLAS_NUM_THREADS')}. " + _load_sentence(r), ""]
    # targets
    L += ["### Targets (issue 15)", "",
          "`default` is the behaviour the tests pin (every collision row, no JIT). `rows + JIT` is the opt-in "
          "configuration `planner.collision_rows: near`, `planner.jit: true`; it changes which local minimum some "
          "postures reach (below), so it is not the default. For the motion that column is `motion.jit: true` "
          "(compiled knot functions, loaded from the cache; the same iterates as without).", "",
          "| key | target | default | verdict | rows + JIT (opt-in) | verdict |", "| --- | --- | --- | --- | --- | --- |"]
    for key, label, bound, op in TARGETS:
        v = _default_value(r, key)
        lv = _lever_value(r, key, "rows_jit")
        L.append(f"| `{key}`: {label} | {op} {_fmt(bound) if isinstance(bound, float) else bound} | {_fmt(v)} | "
                 f"{_verdict(v, bound, op)} | {_fmt(lv)} | {_verdict(lv, bound, op) if lv is not None else '–'} |")
    bench_rss = _fmt(_get(r, "peak_rss_mb"), 0)
    if _get(r, "plan.levers_cold.default.peak_rss_mb") is not None:
        L += ["", "Peak RSS is a new process's that plans the climb to plan.json (median of the cold runs); the bench "
              f"process itself, which holds every configuration's graphs, peaked at {bench_rss} MB (`peak_rss_mb` in "
              "the JSON).", ""]
    else:  # --quick: no cold runs
        L += ["", f"Peak RSS: no cold runs in this record, so the default column is the bench process's ({bench_rss} "
              "MB, which holds every configuration's graphs).", ""]
    # solvers
    s = r["stage_nlp"]
    L += ["### Stage NLPs: every solver from the plan's start points", "",
          "| solver | median [ms] | median CPU [ms] | max [ms] | median iterations | solved |",
          "| --- | --- | --- | --- | --- | --- |"]
    for k, label in (("exact", "Ipopt, exact Hessian"), ("lbfgs", "Ipopt, L-BFGS"), ("sqpmethod", "sqpmethod (1 run)")):
        v = s[k]
        L.append(f"| {label} | {_fmt(v['median_ms'])} | {_fmt(v.get('median_cpu_ms'))} | {_fmt(v.get('max_ms'))} | "
                 f"{v['iterations']:.0f} | {v['solved']}/{v['of']} |")
    j = s.get("exact_jit", {})
    if "median_ms" in j:
        L += ["", f"JIT alone ({j['stage']}, every row): {_fmt(j['median_ms'])} ms vs {_fmt(j['without_jit_ms'])} ms "
              f"without; library built or loaded in {_fmt(j['compile_s'], 2)} s; the same posture "
              f"(max |dq| {j['max_dq_vs_without']:.1e})."]
    # levers
    L += ["", "### Levers, alone and together", "",
          "| configuration | stage median [ms] | stage median CPU [ms] | max [ms] | solved | structures | plan first [s] | "
          "plan warm [s] | cold wall [s] | cold CPU [s] | cold system [s] | cold peak RSS [MB] | postures moved vs default |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    cold = r["plan"].get("levers_cold") or {}
    for name, v in r["levers"].items():
        if "skipped" in v:
            L.append(f"| {name} | skipped: {v['skipped']} |  |  |  |  |  |  |  |  |  |  |  |")
            continue
        c = cold.get(name, {})
        moved = v.get("postures_moved")
        L.append(f"| {name} | {_fmt(v['stage_nlp']['median_ms'])} | {_fmt(v['stage_nlp'].get('median_cpu_ms'))} | "
                 f"{_fmt(v['stage_nlp']['max_ms'])} | "
                 f"{v['stage_nlp']['solved']}/{v['stage_nlp']['of']} | {v['structures']} | {_fmt(v['first_s'], 2)} | "
                 f"{_fmt(v['warm_s'], 2)} | {_fmt(c.get('wall_s'), 2)} | {_fmt(c.get('cpu_s'), 2)} | "
                 f"{_fmt(c.get('system_s'), 2)} | {_fmt(c.get('peak_rss_mb'), 0)} | "
                 f"{'–' if moved is None else (str(len(moved)) + (': ' + ', '.join(moved) if moved else ''))} |")
    L += ["", "Where the solve time goes (Ipopt's timers, summed over the per-posture solves above; the rest of a "
          "solve is Ipopt itself: MUMPS factorisations of the KKT system and the iteration's bookkeeping):", "",
          "| configuration | solve total [ms] | objective + gradient [ms] | constraints [ms] | constraint Jacobian [ms] | "
          "Hessian of the Lagrangian [ms] | Ipopt itself [ms] | Ipopt itself [%] |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, v in r["levers"].items():
        pr = v.get("profile")
        if not pr:
            continue
        L.append(f"| {name} | {pr['total_ms']:.0f} | {pr['f_ms']:.0f} | {pr['g_ms']:.0f} | {pr['jac_g_ms']:.0f} | "
                 f"{pr['hess_ms']:.0f} | {pr['ipopt_ms']:.0f} | {100 * pr['ipopt_ms'] / max(pr['total_ms'], 1e-9):.0f} |")
    t = cold.get("default_blas_threads")
    if t:
        d = cold["default"]
        L += ["", f"Threads (cold default plan, median of {t['runs']}): one BLAS/OpenMP thread {_fmt(d['wall_s'], 2)} s "
              f"wall, {_fmt(d['cpu_s'], 2)} s CPU, {_fmt(d['system_s'], 2)} s system; the libraries' default (one per "
              f"core) {_fmt(t['wall_s'], 2)} s wall, {_fmt(t['cpu_s'], 2)} s CPU, {_fmt(t['system_s'], 2)} s system."]
    rows = r["levers"].get("rows", {})
    if "per_posture" in rows:
        L += ["", "Per posture with `collision_rows: near` (its own plan; the default plan's posture for comparison):", "",
              "| posture | rows kept | ms | solved | cost | default's cost | max abs(dq) vs default [rad or m] |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
        for p in rows["per_posture"]:
            L.append(f"| {p['posture']} | {p.get('collision_rows')} | {_fmt(p['ms'])} | {_fmt(p['success'])} | "
                     f"{p['cost']:.6g} | {p.get('cost_default', float('nan')):.6g} | {p.get('max_dq_vs_default', float('nan')):.2g} |")
    # baselines
    b = r["baseline_scipy"]
    L += ["", "### Baselines side by side (each posture's own NLP, every collision row, from its stored start)", "",
          f"Solved means the solver reports success and the largest violation over every row and bound is "
          f"<= {b['feasibility_tol']:g}. Graph building and imports are outside the timings; one SLSQP run per form.", ""]
    L += _baseline_tables(b, "Ipopt exact")
    lb = b.get("levers")
    if lb:
        L += ["", f"The same on the NLPs of the `{lb['configuration']}` configuration (fewer collision rows; SLSQP "
              f"solves exactly the problems Ipopt solves there, every row checked after):", ""]
        L += _baseline_tables(lb, f"Ipopt exact ({lb['configuration']})")
    pp = r.get("paper_pipeline", {})
    if "nlp" in pp:
        L += ["", "### The paper's pipeline on the same stages (`compare_modes`)", "",
              "| mode | solve time, all postures [s] | median stability cost [m] | statically feasible stances |",
              "| --- | --- | --- | --- |"]
        for mode in ("nlp", "paper"):
            v = pp[mode]
            L.append(f"| {mode} | {_fmt(v['time_s'], 2)} | {v['median_stability_cost']:.4f} | {v['feasible']}/{v['stances']} |")
        if pp["nlp"].get("per_stance") and pp["paper"].get("per_stance"):
            L += ["", "| stance | NLP [ms] | paper [ms] | paper / NLP |", "| --- | --- | --- | --- |"]
            for a, c in zip(pp["nlp"]["per_stance"], pp["paper"]["per_stance"]):
                L.append(f"| {a['stage']} | {1e3 * a['time_s']:.0f} | {1e3 * c['time_s']:.0f} | "
                         f"{c['time_s'] / a['time_s']:.1f} |")
    L += _motion_tables(r.get("motion") or {})
    L += ["", END]
    return "\n".join(L)


def _motion_tables(mo: dict) -> list[str]:
    """The motion between the default climb's stances (``motion`` of the bench record)."""
    if not mo or "skipped" in mo or not mo.get("stances_complete", False):
        return ["", "### Motion", "", f"Not measured in this run: {mo.get('skipped') or mo.get('failure') or 'no record'}."]
    L = ["", "### Motion between the stances (all segments, `climb bench motion`)", "",
         f"{mo['segments']} segments, {mo['knots']} knots, {_fmt(mo['duration_s'])} s of motion: planned "
         f"{'successfully' if mo['success'] else 'with a failure'} in {_fmt(mo['plan_s'])} s "
         f"(`motion.plan_s`; stance pairs on `motion.workers` processes"
         + (f"; measured {mo['measured']} by `{mo['command']}`" if mo.get("command") else "") + ")"
         + (f", executed in PyBullet in {_fmt(mo['execute_s'])} s (`motion.execute_s`): "
            f"{'EXECUTED' if mo['executed'] else 'not executed'}, worst base deviation "
            f"{1e3 * mo['max_base_deviation_m']:.1f} mm, final base error {1e3 * mo['final_base_error_m']:.1f} mm"
            if "execute_s" in mo else "") + ".", "",
         ]
    rb = mo.get("robustness")
    if rb:
        L += [f"The full robustness table of that motion (`climb execute --robustness all`, every case of "
              f"docs/verification.md): {rb['cases']} executions in {_fmt(rb['wall_s'])} s on {rb['workers']} processes "
              f"(`motion.robustness.wall_s`), {rb['executed']} executed"
              + (f" (not: {', '.join(rb['failed'])})" if rb["failed"] else "") + ".", ""]
    j = mo.get("jit") or {}
    jit = "plan_s" in j
    if jit:
        L += [f"With `motion.jit: true` (the knot functions compiled C): planned "
              f"{'successfully' if j['success'] else 'with a failure'} in {_fmt(j['plan_s'])} s with every library "
              f"loaded from the cache; the first run took {_fmt(j['first_s'])} s and compiled {j['compiled']} "
              f"functions. The same iterations per segment as without: {_fmt(j['same_iterations'])}.", ""]
    elif j:
        L += [f"`motion.jit` not measured: {j['skipped']}.", ""]
    L += ["| segment | knots | iterations | solve [s] |" + (" solve, motion.jit [s] |" if jit else ""),
          "| --- | --- | --- | --- |" + (" --- |" if jit else "")]
    with_jit = {s["name"]: s for s in j.get("per_segment", [])}
    for s in mo["per_segment"]:
        cell = ""
        if jit:
            js = with_jit.get(s["name"])
            cell = f" {_fmt(js['solve_s']) if js else '–'} |"
        L.append(f"| {s['name']} | {s['n_knots']} | {s['iterations']} | {_fmt(s['solve_s'])} |" + cell
                 + ("" if s["success"] else " FAILED"))
    sv = mo.get("solvers") or {}
    if sv:
        pair = " → ".join(next(iter(sv.values()))["pair"])
        when = f"; measured {mo['solvers_measured']}" if mo.get("solvers_measured") else ""
        L += ["", f"Ipopt and fatrop on the same segments ({pair}, one process{when}):", "",
              "| solver | planned | time [s] | iterations | per segment: knots / iterations / solve [s] |",
              "| --- | --- | --- | --- | --- |"]
        for name, v in sv.items():
            segs = "; ".join(f"{s['name'].split('/')[-1]} {s['n_knots']} / {s['iterations']} / {_fmt(s['solve_s'])}"
                             + ("" if s["success"] else " FAILED") for s in v["per_segment"])
            L.append(f"| {name} | {_fmt(v['success'])} | {_fmt(v['plan_s'])} | "
                     f"{sum(s['iterations'] for s in v['per_segment'])} | {segs} |")
    return L


def _baseline_tables(b: dict, ours: str) -> list[str]:
    def cell(ms, ok, viol=None):
        return f"{ms:.0f}" + ("" if ok else " (failed" + (f", viol {viol:.0e})" if viol is not None else ")"))

    lbfgs = "ratio_lbfgs" in b
    L = [f"| posture | {ours} [ms] |" + (" Ipopt L-BFGS [ms] |" if lbfgs else "") +
         " SLSQP exact derivatives [ms] | SLSQP finite differences [ms] | SLSQP exact / Ipopt exact |",
         "| --- | --- |" + (" --- |" if lbfgs else "") + " --- | --- | --- |"]
    for p in b["per_posture"]:
        e, f = p["slsqp_exact"], p["slsqp_fd"]
        L.append(f"| {p['posture']} | {cell(p['ours_ms'], p['ours_success'])} |" +
                 (f" {cell(p['lbfgs_ms'], p['lbfgs_success'])} |" if lbfgs else "") +
                 f" {cell(e['ms'], e['success'], e['max_violation'])} | {cell(f['ms'], f['success'], f['max_violation'])} | "
                 f"{e['ms'] / p['ours_ms']:.1f} |")
    so = b["solved"]
    L += ["", f"| ratio to {ours} | median | worst (smallest) | largest | solved |", "| --- | --- | --- | --- | --- |"]
    keys = [("ratio_slsqp_exact", "SLSQP, exact derivatives", "slsqp_exact"),
            ("ratio_slsqp_fd", "SLSQP, finite differences", "slsqp_fd")]
    if lbfgs:
        keys.append(("ratio_lbfgs", "Ipopt L-BFGS", "lbfgs"))
    for key, label, sk in keys:
        q = b[key]
        L.append(f"| {label} | {q['median']:.1f} | {q['worst']:.1f} | {q['best']:.1f} | {so[sk]}/{b['postures']} |")
    L.append(f"| ({ours} itself) |  |  |  | {so['ours']}/{b['postures']} |")
    return L


def lbfgs_sentence(r: dict, rel: float = 1e-4) -> str:
    """The exact-Hessian vs L-BFGS statement of docs/method.md, from the same run."""
    rows = r["per_posture"]
    agree, differ = [], []
    for p in rows:
        a, b = p["exact"]["cost"], p["lbfgs"]["cost"]
        d = abs(a - b) / max(abs(a), 1e-12)
        (agree if d < rel and p["exact"]["success"] and p["lbfgs"]["success"] else differ).append((p["posture"], d))
    text = (f"Exact Hessian and L-BFGS reach the same cost (relative difference < {rel:g}) on {len(agree)} of "
            f"{len(rows)} postures when started from the same point (docs/bench-results.json)")
    if differ:
        text += "; on " + ", ".join(f"{n} ({d:.2g})" for n, d in differ) + " they differ (relative cost difference)"
    return f"{LBFGS_BEGIN}\n{text}.\n{LBFGS_END}"


def replace_block(text: str, block: str, begin: str, end: str, path="docs") -> str:
    """``text`` with the lines from ``begin`` to ``end`` replaced by ``block`` (which has both)."""
    i = text.find(begin)
    if i < 0:
        raise DocsError(path, begin)
    j = text.find(end, i)
    if j < 0:
        raise DocsError(path, end)
    return text[:i] + block + text[j + len(end):]


def write_docs(r: dict, performance_md, method_md=None) -> list[Path]:
    """Rewrite the generated parts of performance.md (and method.md: the default is the one
    beside it) from a bench record; returns the files written."""
    perf = Path(performance_md)
    method = Path(method_md) if method_md else perf.with_name("method.md")
    out = []
    perf.write_text(replace_block(perf.read_text(), performance_markdown(r), BEGIN, END, perf))
    out.append(perf)
    if method.is_file():
        method.write_text(replace_block(method.read_text(), lbfgs_sentence(r), LBFGS_BEGIN, LBFGS_END, method))
        out.append(method)
    return out
