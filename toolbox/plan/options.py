"""Planner options: one dataclass, validated on construction, from which the scenario schema's
``planner`` section, docs/scenarios.md and the CLI flags are generated. A new option is one
field here (with its metadata).
"""
from __future__ import annotations

from dataclasses import dataclass

from toolbox.options import NUMBER as _NUM
from toolbox.nlp.registry import weight_options
from toolbox.options import OptionError, check_fields, opt, options_from_section, section_schema, weights_base

__all__ = ["PlannerOptions", "OptionError", "planner_schema", "options_from_config"]


def _solvers() -> list[str]:
    from toolbox.solve.registry import SOLVERS

    return list(SOLVERS)


def _strategies() -> list[str]:
    from toolbox.plan.strategies import STRATEGIES

    return list(STRATEGIES)


#: the stance NLPs' cost weights ``w_<cost>`` (planner.weights.<cost>), one per cost of the registry
#: weighted in the planner (toolbox.nlp.registry.COSTS)
StanceWeights = weights_base("StanceWeights", weight_options("planner"))


@dataclass
class PlannerOptions(StanceWeights):
    """How the planner solves a scenario's stages. Construction validates every field and raises
    :class:`OptionError` naming the scenario key, the value and what is allowed. The cost weights
    ``w_<cost>`` come first, generated from the cost registry (:data:`StanceWeights`)."""

    solver: str = opt("ipopt", "solver", "solver backend: ipopt | ipopt-lbfgs | sqpmethod", (str,), _solvers,
                      cli="--solver")
    mode: str = opt("nlp", "mode", "nlp (whole-body stage NLPs) or paper (the paper's pipeline, as a baseline)",
                    (str,), ("nlp", "paper"), cli="--mode")
    priorities: str = opt("soft", "priorities", "phase priorities: soft (weighted 1 / 0.1) or hard (lexicographic)",
                          (str,), ("soft", "hard"), cli="--priorities")
    transitions: bool = opt(True, "transitions", "solve transition postures between stances", (bool,))
    margin: float = opt(0.01, "margin", "force points kept this far inside surface bounds [m]", _NUM, minimum=0.0)
    soft_weight_low: float = opt(0.1, "soft_weight_low", "tracking weight of the lower-precedence contact of a chain",
                                 _NUM, minimum=0.0)
    torque_limits: dict = opt({}, "torque_limits", "joint -> torque limit [N m] overriding robot.yaml", (dict,))
    collision: bool = opt(True, "collision", "keep collision primitives out of obstacles", (bool,))
    self_collision: bool = opt(True, "self_collision", "keep limbs apart", (bool,))
    phases: dict = opt({}, "phases", "stage index -> phase (1: legs support, 2: arms support) overrides", (dict,))
    attempts: list = opt(["warm_small_mu", "friction_free", "warm", "adaptive_mu", "demonstrator_base", "lookahead_free",
                          "margin_free", "collision_free"],
                         "attempts",
                         "initialisation strategies tried in order until a solve succeeds: warm_small_mu (from the "
                         "posture before, Ipopt's barrier starting at warm_mu_init), friction_free (the same start "
                         "solved without the friction margin first, then with it from there), warm (from the posture "
                         "before), adaptive_mu (the same start with Ipopt's adaptive barrier strategy), demonstrator_base "
                         "(base placed as the demonstrator's; later strategies start from there), lookahead_free (the stance without its look-ahead knot first), margin_free (a solve without the stability margin first), collision_free (a "
                         "solve without collision terms first)",
                         (list,), each=_strategies)
    warm_mu_init: float = opt(1e-3, "warm_mu_init",
                              "Ipopt's initial barrier parameter in the warm_small_mu attempt (Ipopt's own default "
                              "is 0.1); measured on the default climb: postures within 4e-4 rad of the plan without "
                              "it, the stances' solves 35 s -> 10 s (docs/performance.md)", _NUM, minimum=1e-12)
    stall_iterations: int = opt(60, "stall_iterations",
                                "an attempt's Ipopt solve is stopped (the next strategy tried) once an inequality "
                                "row has stayed violated and unchanged for this many iterations, e.g. a collision "
                                "sphere sunk into a box where its row has no gradient; 0 lets Ipopt run to its own "
                                "verdict", (int,), minimum=0)
    stability_margin: float = opt(0.01, "stability_margin",
                                  "centre of pressure of every loaded surface contact (soles, palms) kept this far "
                                  "inside its corners, in every posture and motion knot [m]; 0 turns the term off",
                                  _NUM, minimum=0.0)
    torque_margin: float = opt(0.1, "torque_margin",
                               "share of every torque limit the planner leaves unused (postures and motion knots "
                               "plan |tau| <= (1 - torque_margin) tau_max), for the controller's corrections", _NUM,
                               minimum=0.0)
    friction_margin: float = opt(0.1, "friction_margin",
                                 "share of every surface's friction coefficient the planner leaves unused: the "
                                 "forces of postures and motion knots are planned inside the cone of "
                                 "(1 - friction_margin) mu, for slips the plan does not model (the statics check "
                                 "judges them against both); 0 turns it off. 0.1 measured on every shipped climbing "
                                 "scenario (docs/sweeps.md): each plans and executes, the scaled and low-friction "
                                 "climbs through two motion adaptations", _NUM, minimum=0.0)
    adaptation: bool = opt(True, "adaptation.enabled",
                           "when a stage's postures cannot be planned, try the adaptation rules of "
                           "toolbox.plan.adapt in order (step_up: the knee the stage makes replaced by that leg's "
                           "foot) and plan the stage again", (bool,))
    adaptation_attempts: int = opt(2, "adaptation.max_attempts", "alternatives tried per failed stage (and for a failed motion, in all), at most", (int,),
                                   minimum=0)
    max_plan_s: float = opt(840.0, "max_plan_s",
                            "wall time of the whole plan [s], from the start of its stances to the end of its "
                            "motion with every adaptation: after it no adaptation starts (of a failed stance or a failed "
                            "motion segment) and a running motion segment stops (a stance solve is not cut) (the plan then reports the segment, its blocking constraints and "
                            "the time spent), so that climb run on any scenario ends within about 15 minutes with "
                            "its checks; 0: no limit. The scaled 0.362 m climb plans in under 4 minutes on 2 cores",
                            _NUM, minimum=0.0)
    lookahead: bool = opt(True, "lookahead",
                          "plan every stance together with a second knot in which the contacts the next stage "
                          "breaks carry no load, in place (so the motion can shift the weight off them before the "
                          "limb lifts); false plans the stance alone", (bool,))
    contact_slack: float = opt(0.005, "contact_slack",
                               "collision spheres of a link in contact with a surface may come this much closer to "
                               "it than their radius in a posture's NLP [m] (the contact constraints hold that link; "
                               "the spheres are a crude cover of its shape): a shin hanging against a table edge "
                               "presses its spheres into the edge by up to this much. Only spheres of links in "
                               "contact (knees, elbows) feel it: soles and palms are boxes. 0.003 made the default "
                               "climb's stance 3 one from which the left knee's swing is infeasible (the right elbow "
                               "would lift 2.4 cm); with planner.pads off, 0.005 let the knees slip 13-26 mm in the "
                               "PyBullet hold; motion.contact_slack is the segments' own", _NUM,
                               minimum=0.0)
    lift_clearance: float = opt(0.03, "lift_clearance",
                                "a contact the stance before had and this stance breaks (a foot lifted) is kept this "
                                "far above its old surface, every force point [m]; 0 turns the term off", _NUM,
                                minimum=0.0)
    min_load: float = opt(0.0, "min_load",
                          "every held contact carries at least this share of the robot's weight along its surface "
                          "normal, in the stances and the motion's knots (a contact being loaded or unloaded excepted; "
                          "0: off, the default). Without it the default climb's knee swing rests on a knee and an elbow "
                          "with both hands held at 0 N; 0.03 makes that swing 4x slower to plan, the scaled climb's "
                          "stage3 infeasible and the default climb's MuJoCo execution slide (docs/verification.md)",
                          _NUM, minimum=0.0)
    pads: bool = opt(True, "pads",
                     "a point contact site on a collision sphere (the knees) touches with that sphere's lowest "
                     "point, as in PyBullet, whatever the limb's tilt; false: at the site's frame (the model "
                     "before, under which the default climb's knees rested beyond the table edge)", (bool,))
    edge_rows: bool = opt(False, "edge_rows",
                          "the robot's collision boxes (soles, palms) are also kept out of every box between their "
                          "corners, in the postures and in the motion (there for the moving limb's boxes): points "
                          "along each robot box's edges (every 1 cm) are kept clear of the box, and the box's own "
                          "corners and edge points (every 1 cm) outside the robot box, by the collision clearance; "
                          "the rows nearer than edge_rows_near along the start point are kept, every one checked "
                          "after the solve and the violated ones added. A box's plain rows hold a sole's corners "
                          "only, and a board or a table's edge can pass between them: without these rows the CMU "
                          "ladder's right foot went 87 mm into an 18 mm tread and the 0.20 m table's left foot "
                          "23 mm into the table's edge in a knee swing (toolbox.check.statics.box_overlap). A motion "
                          "segment's coarse problem keeps the corner rows only. Off by default for boxes at least "
                          "edge_rows_thin thick: on, the scaled 0.362 m climb's stance 3 does not solve "
                          "(docs/motion.md)", (bool,))
    edge_rows_thin: float = opt(0.05, "edge_rows_thin",
                                "a box whose smallest side is below this (a board: a ladder's tread or hold) gets "
                                "the edge rows with edge_rows off too; 0: none [m]. With corner rows only, the CMU "
                                "ladder's right foot went 87 mm into an 18 mm tread and the execution stopped at the "
                                "second step; with them it executes (docs/demonstrations.md)", _NUM, minimum=0.0)
    edge_rows_near: float = opt(0.02, "edge_rows_near", "edge rows kept when nearer than this at the start point "
                                "(postures) or along the guess (motion segments) [m]", _NUM, minimum=0.0)
    collision_rows: str = opt("all", "collision_rows",
                              "collision rows in a posture's NLP: all, or near (only those nearer than "
                              "collision_rows_near at the start point; every row is checked after the solve, the "
                              "violated ones added and the posture solved again: 3-4x faster, but Ipopt's path "
                              "differs and some postures reach another local minimum, docs/performance.md)",
                              (str,), ("all", "near"), cli="--collision-rows")
    collision_rows_near: float = opt(0.05, "collision_rows_near",
                                     "distance below which a collision row is kept at the start point [m]", _NUM,
                                     minimum=0.0)
    jit: bool = opt(False, "jit",
                    "compile each posture NLP's functions to C once and load them from the cache directory "
                    "($CLIMB_CACHE, else ~/.cache/climb-toolbox) in later runs: the same iterates, 3x faster "
                    "function evaluations; the first run on a machine compiles (about 14 s per NLP)", (bool,))
    workspace: float = opt(3.0, "workspace", "references farther than this from the origin are rejected [m]", _NUM,
                           minimum=0.0)

    def edge_row_boxes(self, boxes) -> tuple:
        """The environment boxes that get edge rows (StageStructure.edge_boxes): every box with
        ``edge_rows``, else those thinner than ``edge_rows_thin``; none without collision rows."""
        from toolbox.nlp.constraints import edge_boxes

        if not self.collision:
            return ()
        return edge_boxes([b for b in boxes if self.edge_rows or min(b.size) < self.edge_rows_thin])

    def __post_init__(self):
        check_fields(self, "planner")
        for j, v in self.torque_limits.items():
            if isinstance(v, bool) or not isinstance(v, _NUM) or not v > 0:
                raise OptionError(f"planner.torque_limits.{j}", v, f"expected a positive torque [N m], got {v!r}")
        for k, v in self.phases.items():
            if isinstance(k, bool) or not isinstance(k, int) or k < 0 or v not in (1, 2):
                raise OptionError(f"planner.phases.{k}", v, f"expected a stage index >= 0 -> 1 or 2, got {k!r}: {v!r}")
        if self.friction_margin >= 1.0:
            raise OptionError("planner.friction_margin", self.friction_margin,
                              f"expected a share below 1, got {self.friction_margin!r}")
        if self.torque_margin >= 1.0:
            raise OptionError("planner.torque_margin", self.torque_margin, f"expected a share below 1, got {self.torque_margin!r}")
        if self.min_load > 0.2:
            raise OptionError("planner.min_load", self.min_load, f"expected a share of the weight <= 0.2 (a stance of "
                              f"five contacts could not hold it otherwise), got {self.min_load!r}")
        if not self.attempts:
            raise OptionError("planner.attempts", self.attempts, "give at least one initialisation strategy",
                              _strategies())


def planner_schema(cls=None) -> dict:
    """The scenario schema's ``planner`` section, generated from PlannerOptions (or ``cls``)."""
    return section_schema(cls or PlannerOptions)


def options_from_config(planner: dict, cls=None, **extra):
    """PlannerOptions (or ``cls``) from a validated scenario section (nested keys)."""
    return options_from_section(planner, cls or PlannerOptions, **extra)
