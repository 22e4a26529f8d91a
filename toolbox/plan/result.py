"""What the planner returns: a :class:`Plan` of :class:`Posture` results, each with the
:class:`Attempt` records of its initialisation strategies and what rebuilds its problem
(structure, bound parameters, start point, effective torque limits). Nothing here refers to the
live planner, so a result stands alone (plan.json carries the same)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from toolbox.scene.contacts import ContactSpec, StageSpec
from toolbox.scene.environment import Environment
from toolbox.nlp.stage import StageStructure
from toolbox.solve.registry import StageSolution
from toolbox.plan.options import PlannerOptions

__all__ = ["Attempt", "ProblemRecord", "Posture", "Plan"]


@dataclass
class Attempt:
    """One initialisation strategy tried for a posture: ``ran`` False if it did not apply (the
    reason in ``note``); ``used`` True for the attempt whose solution the posture keeps."""

    strategy: str
    ran: bool
    status: str = ""
    success: bool = False
    iterations: int = 0
    time_s: float = 0.0
    max_violation: float = float("nan")
    used: bool = False
    note: str = ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d["max_violation"] = None if not np.isfinite(self.max_violation) else float(self.max_violation)
        return d


@dataclass
class ProblemRecord:
    """What rebuilds and re-solves the NLP that produced a posture: the structure, the builder's
    constants, the solver (and extra options), the parameter values by name, the start point x0."""

    structure: StageStructure
    builder: dict
    solver: str
    parameters: dict           # name -> list of floats
    x0: np.ndarray
    extra: dict = field(default_factory=dict)
    knot: str = ""  # "unload": the posture is the problem's look-ahead knot (a transition), "" its stance knot

    def to_dict(self) -> dict:
        d = {"structure": self.structure.to_dict(), "builder": dict(self.builder), "solver": self.solver,
             "solver_options": dict(self.extra), "parameters": self.parameters,
             "x0": [float(v) for v in self.x0]}
        if self.knot:
            d["knot"] = self.knot
        return d


@dataclass
class Posture:
    name: str
    kind: str          # "stance" | "transition"
    stage: int
    contacts: tuple[ContactSpec, ...]
    solution: StageSolution
    phase: int | None = None
    attempts: list[Attempt] = field(default_factory=list)
    problem: ProblemRecord | None = None

    @property
    def q(self) -> np.ndarray:
        return self.solution.q


@dataclass
class Plan:
    robot: object
    environment: Environment
    stages: list[StageSpec]
    postures: list[Posture] = field(default_factory=list)
    status: str = "complete"
    failure: str = ""
    options: PlannerOptions = field(default_factory=PlannerOptions)
    torque_limits: dict = field(default_factory=dict)  # the effective limits [N m] (robot.yaml + scenario)
    motion_plan: dict | None = None  # the motion planner's record (plan.json "motion_plan"), when planned
    adaptations: list = field(default_factory=list)  # toolbox.plan.adapt records, in the order applied

    @property
    def success(self) -> bool:
        return self.status == "complete"
