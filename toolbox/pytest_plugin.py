"""pytest plugin (entry point ``climb``): check your own scenario files.

In a test file::

    def test_my_scenario(climb_check):
        result = climb_check("scenarios/my_climb.yaml")   # plans, checks in PyBullet
        assert result["plan"].success

``climb_check(path, pybullet=True)`` plans the scenario into a temporary folder and fails the
test with a readable report if a stage fails, a posture violates statics by the independent
Pinocchio check, or (with ``pybullet=True``) a posture does not hold in PyBullet. Or run
``pytest --climb-scenario scenarios/my_climb.yaml`` to check files without writing a test.

Loading the plugin limits BLAS/OpenMP to one thread, as the ``climb`` command does
(:func:`toolbox.solve.threads.limit_threads`; ``CLIMB_THREADS=N`` for more), so that a scenario
plans under pytest as it does with ``climb run``.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from toolbox.solve.threads import limit_threads

# Plan in a test process as the climb command does: single-threaded BLAS unless CLIMB_THREADS (or
# a thread variable the user set) says otherwise. The thread count changes the rounding in MUMPS,
# and a long solve can then take another path: with planner.friction_margin 0.1 the default
# climb's stage 3 took 938 iterations to a solution with 1 thread and, with 2, failed after 363 and
# reached another local minimum (1.05 rad away) by the next strategy. Set before numpy or casadi
# load, which pytest's own plugins do not import.
limit_threads()

__all__ = ["climb_check", "check_scenario"]


def check_scenario(path, out_dir, pybullet: bool = True, motion: bool | None = None) -> dict:
    """Plan + independent checks; raises AssertionError with a report on any failure: a stage that
    does not plan, a posture or a motion knot that fails the Pinocchio statics check, a motion that
    does not plan, and (``pybullet``) a posture that does not hold, a motion whose inertial loads
    its contacts cannot carry (:func:`toolbox.check.dynamics.check_motion_dynamics`) or a motion
    that does not execute. ``motion``: False skips the motion (None: as the scenario says)."""
    from toolbox.io.plan_json import read_plan_json
    from toolbox.app.report import check_plan_file, format_check
    from toolbox.app.pipeline import execute_as_scenario_says, format_summary, plan_scenario
    from toolbox.check.statics import check_motion_statics, check_plan_statics

    scenario, plan, paths = plan_scenario(path, out_dir, overrides={"motion.enabled": False} if motion is False else None)
    problems = []
    if not plan.success:
        problems.append(f"planning: {plan.failure}")
    if plan.motion_plan is not None and not plan.motion_plan["success"]:
        problems.append(f"motion: {plan.motion_plan['failure']}")
    data = read_plan_json(paths["plan.json"])
    for r in check_plan_statics(data, scenario.robot) + check_motion_statics(data, scenario.robot):
        if not r["passed"]:
            problems.append(f"statics: {r['name']}: " + ", ".join(r["failures"]))
    result = {"scenario": scenario, "plan": plan, "paths": paths}
    if pybullet:
        check, _ = check_plan_file(paths["plan.json"])
        result["check"] = check
        for r in check["postures"]:
            if not r["passed"]:
                problems.append(f"PyBullet: {r['name']}: drift {r['base_drift_m']:.3f} m, slip {r['max_contact_slip_m']:.3f} m")
        dyn = check.get("dynamics")
        if dyn is not None and not dyn["passed"]:
            bad = [s for s in dyn["segments"] if not s["passed"]]
            problems.append("inertial loads not carried: " + ", ".join(
                f"{s['name']} (factor {s['min_inertial_factor']:.2f} at {s['t_worst_s']} s)" for s in bad))
        ex = check.get("execution")
        if ex is not None and not ex["executed"]:
            problems.append(f"PyBullet: the motion does not execute (worst base deviation {ex['max_base_deviation_m']:.3f} m, "
                            f"final base error {ex['final_base_error_m']:.3f} m, fallen {ex['fallen']})")
        execute_as_scenario_says(scenario, check, paths["plan.json"], figures=False)  # its execution section
        for key, block in check.items():
            if key.startswith("execution_") and not block["executed"]:
                problems.append(f"{key[len('execution_'):]}: the motion does not execute ({'; '.join(block['reasons'])})")
            if key.startswith("robustness") and not block["all_required_executed"]:
                failed = [r["case"] for r in block["cases"] if r["required"] and not r["executed"]]
                problems.append(f"{key}: required cases not executed: {', '.join(failed)}")
    if problems:
        report = format_summary(plan) + ("\n" + format_check(result["check"]) if "check" in result else "")
        raise AssertionError(f"scenario {path} failed:\n  " + "\n  ".join(problems) + "\n" + report)
    return result


@pytest.fixture
def climb_check(tmp_path):
    def run(path, pybullet: bool = True, motion: bool | None = None) -> dict:
        return check_scenario(Path(path), tmp_path / Path(path).stem, pybullet, motion)

    return run


def pytest_addoption(parser):
    parser.addoption("--climb-scenario", action="append", default=[], metavar="PATH",
                     help="plan and check this scenario file (repeatable)")


def pytest_generate_tests(metafunc):
    if "climb_scenario_path" in metafunc.fixturenames:
        metafunc.parametrize("climb_scenario_path", metafunc.config.getoption("climb_scenario") or [])


def pytest_collection_modifyitems(session, config, items):
    paths = config.getoption("climb_scenario")
    if not paths:
        return
    for p in paths:
        items.append(_ScenarioItem.from_parent(session, name=f"climb-scenario[{p}]", path_str=p))


class _ScenarioItem(pytest.Item):
    def __init__(self, *, path_str, **kwargs):
        super().__init__(**kwargs)
        self.path_str = path_str

    def runtest(self):
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            check_scenario(Path(self.path_str), Path(tmp))

    def reportinfo(self):
        return self.path_str, 0, f"climb scenario {self.path_str}"
