"""Rebuild the exact NLP that produced a posture, from plan.json alone.

A posture's ``problem`` block holds the stage structure, the builder's constants, the solver and
its extra options, every parameter by name and the start point x0; the robot comes from the
plan's robot folder. ``rebuild_stage(path, name).solve()`` re-solves it (deterministically: the
same solution as stored)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from toolbox.errors import ToolboxError, UnknownNameError

__all__ = ["RebuiltStage", "rebuild_stage", "robot_of_plan"]


@dataclass
class RebuiltStage:
    """A posture's problem rebuilt: ``built`` (BuiltStage), parameters ``p``, start ``x0``, the
    ``solver`` and its ``extra`` options, and the plan.json posture it came from."""

    built: object
    p: np.ndarray
    x0: np.ndarray
    solver: str
    extra: dict
    posture: dict
    knot: str = ""
    robot: object = None  # the Robot (a look-ahead transition's forces are laid out by its contact sites)

    def solve(self, solver: str | None = None):
        """Solve from the stored start (``solver`` overrides the stored backend). For a transition
        that is a stance's look-ahead knot (``knot`` "unload") the solution is that knot's."""
        from toolbox.solve.registry import solve_stage

        sol = solve_stage(self.built, self.p, self.x0, solver or self.solver, name=self.posture["name"],
                          extra=self.extra or None)
        if self.knot == "unload":
            from toolbox.plan.chain import lookahead_solution

            sol = lookahead_solution(self.robot, sol, self.posture["name"],
                                     [c["site"] for c in self.posture["contacts"]])
        return sol


def robot_of_plan(plan: dict):
    """The Robot a plan.json was made with (its robot folder, relative to the file)."""
    from toolbox.io.plan_json import robot_for_plan
    from toolbox.model.robot import Robot, robot_config_of_plan

    return robot_for_plan(Robot.load(robot_config_of_plan(plan, Path(plan.get("_path", ".")).parent)), plan)


def rebuild_stage(plan, posture: str, builder=None) -> RebuiltStage:
    """The NLP, parameters and start point of posture ``posture`` of a plan (a plan.json path or
    the dict ``read_plan_json`` returns). Pass a ``builder`` (StageBuilder of the same robot and
    constants) to reuse built graphs."""
    from toolbox.nlp.stage import StageBuilder, StageStructure
    from toolbox.io.plan_json import read_plan_json

    if not isinstance(plan, dict):
        plan = read_plan_json(plan)
    where = plan.get("_path", "plan")
    names = [p["name"] for p in plan["postures"]]
    if posture not in names:
        raise UnknownNameError(posture, names, f"{where}: postures")
    post = plan["postures"][names.index(posture)]
    rec = post.get("problem")
    if not rec:
        raise ToolboxError(f"{where}: posture '{posture}': no 'problem' block (written by an older toolbox?)")
    if builder is None:
        from toolbox.kinematics import SymbolicKinematics

        robot = robot_of_plan(plan)
        builder = StageBuilder(robot, SymbolicKinematics(robot.model), **rec["builder"])
    elif builder.settings != rec["builder"]:
        raise ToolboxError(f"{where}: posture '{posture}': built with {rec['builder']}, the builder given has "
                           f"{builder.settings}")
    built = builder.get(StageStructure.from_dict(rec["structure"]))
    P = built.problem
    stored = rec["parameters"]
    unknown = sorted(set(stored) - set(P.parameters))
    missing = sorted(set(P.parameters) - set(stored))
    if unknown or missing:
        raise ToolboxError(f"{where}: posture '{posture}': stored parameters do not match the rebuilt problem "
                           f"(not in the problem: {unknown[:5]}; not stored: {missing[:5]})")
    p = P.pack_parameters(stored)
    x0 = np.asarray(rec["x0"], float)
    if x0.size != P.nx:
        raise ToolboxError(f"{where}: posture '{posture}': x0 has {x0.size} values, the problem {P.nx}")
    knot = rec.get("knot", "")
    if knot not in ("", "unload"):
        raise ToolboxError(f"{where}: posture '{posture}': problem.knot: expected 'unload' or absent, got {knot!r}")
    return RebuiltStage(built, p, x0, rec["solver"], dict(rec.get("solver_options") or {}), post, knot,
                        builder.robot)
