"""The planner: options, results, chaining, initialisation strategies, the paper's pipeline and
rebuilding a posture's problem from plan.json.

- :mod:`toolbox.plan.options`: :class:`PlannerOptions` (validated; the scenario schema is generated from it)
- :mod:`toolbox.plan.result`: :class:`Plan`, :class:`Posture`, :class:`Attempt`
- :mod:`toolbox.plan.planner`: :class:`Planner` (build, bind, solve through the strategies), ``lexicographic``
- :mod:`toolbox.plan.strategies`: initialisation strategies, registered by name
- :mod:`toolbox.plan.chain`: :func:`plan_stages`, the ``nlp`` and ``paper`` pipelines
- :mod:`toolbox.plan.paper`: the paper's pipeline for one stance
- :mod:`toolbox.plan.rebuild`: :func:`rebuild_stage`
"""
from __future__ import annotations

__all__ = ["PlannerOptions", "OptionError", "Plan", "Posture", "Attempt", "Planner", "PlanningError", "plan_stages",
           "validate_stages", "soft_weights", "rebuild_stage", "lexicographic"]

_WHERE = {"PlannerOptions": "options", "OptionError": "options", "Plan": "result", "Posture": "result",
          "Attempt": "result", "Planner": "planner", "soft_weights": "planner", "lexicographic": "planner",
          "PlanningError": "chain", "plan_stages": "chain", "validate_stages": "chain", "rebuild_stage": "rebuild"}


def __getattr__(name):  # the submodules load CasADi: import them on first use
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
