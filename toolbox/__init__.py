"""Humanoid multi-contact obstacle-climbing toolbox.

The main entry points, importable from here (each loads its module on first use, so
``import toolbox`` itself stays light)::

    import toolbox
    scenario = toolbox.load_scenario("table_climb")            # a path or a packaged scenario
    scenario, plan, paths = toolbox.plan_scenario("table_climb", "out/tc")   # plan.json, plan.mcap
    statics = toolbox.check_plan_statics(toolbox.read_plan_json(paths["plan.json"]), scenario.robot)
    rebuilt = toolbox.rebuild_stage(paths["plan.json"], "stage1")   # the exact NLP of a posture
    check, _ = toolbox.check_plan_file(paths["plan.json"])          # PyBullet

See docs/api.md.
"""
__version__ = "0.2.0"

__all__ = ["__version__", "load_scenario", "plan_scenario", "run_scenario", "plan_stages", "PlannerOptions",
           "read_plan_json", "check_plan_statics", "StaticsTolerance", "check_motion_dynamics", "check_plan_file", "rebuild_stage",
           "stage_for_embedding", "export_stage", "packaged_scenarios", "Robot", "ToolboxError",
           "motion_block", "validate_motion", "read_motion", "execute_motion", "execute_plan_file", "default_gains"]

_WHERE = {"load_scenario": "app.scenario", "plan_scenario": "app.pipeline", "run_scenario": "app.pipeline",
          "plan_stages": "plan", "PlannerOptions": "plan.options", "read_plan_json": "io.plan_json",
          "check_plan_statics": "check.statics", "StaticsTolerance": "check.statics",
          "check_motion_dynamics": "check.dynamics",
          "check_plan_file": "app.report", "rebuild_stage": "plan.rebuild", "stage_for_embedding": "app.export",
          "export_stage": "app.export", "packaged_scenarios": "model.data", "Robot": "model.robot",
          "ToolboxError": "errors", "motion_block": "io.motion_block", "validate_motion": "io.motion_block",
          "read_motion": "io.motion_block", "execute_motion": "sim.execute", "execute_plan_file": "app.report",
          "default_gains": "io.controller"}


def __getattr__(name):
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
