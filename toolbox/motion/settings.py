"""The motion's options (scenario section ``motion``): one dataclass, validated on construction;
the scenario schema and docs/scenarios.md are generated from it (like PlannerOptions)."""
from __future__ import annotations

from dataclasses import dataclass

from toolbox.motion.terms import coupling_weights
from toolbox.nlp.registry import weight_options
from toolbox.options import OptionError, check_fields, opt, weights_base

__all__ = ["MotionSettings"]

_NUM = (int, float)


#: the segment NLPs' cost weights ``w_<cost>`` (motion.weights.<cost>): the registry's costs weighted in the
#: motion (toolbox.nlp.registry.COSTS), then the coupling costs (toolbox.motion.terms.COUPLING)
SegmentWeights = weights_base("SegmentWeights", weight_options("motion", coupling_weights()))


@dataclass
class MotionSettings(SegmentWeights):
    """The motion's options (scenario section ``motion``), validated on construction. Speeds are
    the time scaling's limits; the weights those of the segment NLPs' costs."""

    enabled: bool = opt(True, "enabled", "plan the motion between stances (and execute it in climb run)", (bool,))
    rate_hz: float = opt(50.0, "rate_hz", "sampling rate of plan.json's motion block [Hz] (>= 50)", _NUM, minimum=50.0)
    joint_speed: float = opt(0.5, "joint_speed", "joint speed limit of the time scaling [rad/s]", _NUM, minimum=1e-3)
    base_speed: float = opt(0.1, "base_speed", "base speed limit of the time scaling [m/s]", _NUM, minimum=1e-3)
    force_rate: float = opt(150.0, "force_rate", "largest change of a contact's load [N/s]", _NUM, minimum=1e-3)
    max_knot_dt: float = opt(0.1, "max_knot_dt", "largest knot spacing after time scaling [s]", _NUM, minimum=1e-3)
    min_knot_dt: float = opt(0.02, "min_knot_dt", "smallest knot spacing [s]", _NUM, minimum=0.0)
    swing_height: float = opt(0.02, "swing_height", "lift-off and approach clearance along the surface normal [m]",
                              _NUM, minimum=0.0)
    swing_tol: float = opt(0.01, "swing_tol", "tangential tolerance of lift-off and approach [m]", _NUM, minimum=0.0)
    swing_clearance: float = opt(0.02, "swing_clearance",
                                 "a swing's moving foot or hand (the sole's / palm's link to its chain's tip; not a knee "
                                 "or elbow) keeps this much more than "
                                 "the collision rows' clearance from every surface between its lift-off and approach "
                                 "knots [m] (0: off); without it a feet-only 0.12 m step-up's swinging foot caught the box's "
                                 "edge in PyBullet, and 0.03 made the default climb's right-knee swing infeasible", _NUM,
                                 minimum=0.0)
    min_knots: int = opt(4, "min_knots", "fewest knots of a segment", (int,), minimum=3)
    max_knots: int = opt(80, "max_knots", "most knots of a segment", (int,), minimum=3)
    solver: str = opt("ipopt", "solver", "solver of the segment NLPs: ipopt (default) | fatrop (the same NLP in "
                      "optimal-control form, for comparison: on the default climb's first stance pair fewer iterations, "
                      "each 2-3x as long as Ipopt's, and 2-8 s of setup per NLP)", (str,),
                      ("ipopt", "fatrop"))
    coarse_knots: int = opt(14, "coarse_knots", "a swing with more knots (a place with more than twice as many) is "
                            "first solved with this many and no step limits; that path's duration sets the knot "
                            "count and, resampled evenly in time, it is the initial guess (0: off)", (int,), minimum=0)
    coarse_tolerance: float = opt(0.0, "coarse_tolerance",
                                  "the coarse problem is the fine solves' guess: with a tolerance > 0 its solve stops "
                                  "(Ipopt's acceptable exit, Solved_To_Acceptable_Level) once its largest constraint "
                                  "violation has stayed below it for 15 iterations, optimal or not, and counts as "
                                  "solved; the fine solves converge fully (0, the default: the coarse one converges "
                                  "too). At 1e-4 the default climb's coarse right-knee swing (at 2.5e-5 for 350 "
                                  "iterations while its dual infeasibility oscillated) took 242 iterations instead of "
                                  "537 and 17 s instead of 38, the motion 49 s instead of 70, executed; not the default: "
                                  "the scaled climb then made stage4_via twice (via_stance remade it) and it slipped 13.3 mm in "
                                  "its hold (CI dry run, 2026-12-25; docs/motion.md)", _NUM, minimum=0.0)
    coarse_fail_fast: bool = opt(True, "coarse_fail_fast",
                                 "a segment whose coarse problem (coarse_knots) Ipopt finds locally infeasible, from the "
                                 "guess and again with the adaptive barrier, fails at once, without the fine solves: the "
                                 "coarse problem has a subset of the fine one's knot rows and no step limits. On the "
                                 "default climb at friction 0.35 the right-knee swing then fails in 15 s instead of "
                                 "its 180 s time budget (docs/motion.md)", (bool,))
    contact_slack: float = opt(0.008, "contact_slack",
                               "collision slack of links in contact in the segment NLPs [m] (planner.contact_slack "
                               "in the postures; the segments' end postures satisfy any larger value): while one knee "
                               "swings, the other shin hangs against the table edge, and at 0.005 the default climb's "
                               "right-knee swing in stage3->stage4 needed 0.3 mm more and Ipopt reported it infeasible",
                               _NUM, minimum=0.0)
    push_out: str = opt("recover", "push_out",
                        "box collision rows that push a link found inside a box out (the squared depth to the box's "
                        "nearest face subtracted; never looser than the plain row): recover (default) turns them on "
                        "for the rest of a segment whose solve (coarse or fine) failed with a box row among the "
                        "worst-violated; a link deep inside a box is a stationary point of the plain row's violation, "
                        "where Ipopt stops (the default climb on a 0.20 m table: the right foot inside the table's "
                        "front face in stage3->stage4/swing:r_knee); always | off", (str,),
                        ("recover", "always", "off"))
    max_rounds: int = opt(3, "max_rounds", "re-solves with more knots when the spacing exceeds max_knot_dt", (int,),
                          minimum=1)
    near_rows: float = opt(0.05, "near_rows", "collision rows kept when nearer than this along the guess [m]", _NUM,
                           minimum=0.0)
    workers: int = opt(0, "workers", "processes planning stance pairs at once (0: one per CPU core; 1: in this "
                       "process; sweep points use 1)", (int,), minimum=0)
    max_row_rounds: int = opt(4, "max_row_rounds", "re-solves adding collision rows found violated", (int,), minimum=1)
    mu_init: float = opt(0.0, "mu_init", "Ipopt's initial barrier parameter of a first try of each segment solve "
                         "(0: off, Ipopt's 0.1 only); that try gets at most mu_init_iterations, and a failed one is "
                         "solved again from the same guess at 0.1 (the iterations count against max_iterations). Off by "
                         "default: on the default climb 1e-3 cut the first 12 segments from 998 to 596 iterations, but "
                         "their solutions differ and stage3->stage4/swing:r_knee then failed (1721 iterations, "
                         "infeasible)",
                         _NUM, minimum=0.0)
    mu_init_iterations: int = opt(200, "mu_init_iterations", "iteration limit of the mu_init first try", (int,),
                                  minimum=1)
    jit: bool = opt(False, "jit", "evaluate the segment NLPs' knot functions (constraints, cost and their derivatives) "
                    "as C compiled once per function into the cache folder ($CLIMB_CACHE, like planner.jit) and loaded "
                    "from there by later runs; Ipopt takes the same iterates. Needs a C compiler ($CC or gcc); the "
                    "first run on a machine pays the compiles (docs/performance.md). Ipopt only (refused with fatrop)", (bool,))
    max_iterations: int = opt(2000, "max_iterations", "Ipopt iterations one segment may use over all its solves "
                              "(coarse path, rounds with more knots, collision-row re-solves, the adaptive-barrier "
                              "retry); a segment that spends them fails", (int,), minimum=1)
    max_segment_s: float = opt(600.0, "max_segment_s",
                               "wall time one segment may use over all its solves [s], a guard behind "
                               "max_iterations: no solve starts after it and a running one stops at it (an Ipopt "
                               "iteration callback); 0: no limit. The iteration budget decides a segment's verdict, "
                               "so a plan does not depend on the machine's load; this one only stops a segment whose "
                               "iterations are pathologically slow. The scaled climb's failing right-knee swing "
                               "(two stalled solves, 697 iterations) takes 276 s on 2 cores", _NUM, minimum=0.0)
    stall_window: int = opt(300, "stall_window",
                            "a segment's Ipopt solve stops (status Stalled) when its largest constraint violation, at "
                            "its best so far, is above 2e-4 and not 10x lower than this many iterations before; 0: "
                            "off. The scaled climb's elbow swing sat at 2e-2 from iteration 50 to Ipopt's limit "
                            "(1500, 70-112 s); no solve that converged in the traced climbs was that slow to make "
                            "progress", (int,), minimum=0)

    def __post_init__(self):
        check_fields(self, "motion")
        if self.jit and self.solver != "ipopt":
            raise OptionError("motion.jit", self.jit, f"expected false with motion.solver {self.solver!r} (it "
                              "differentiates the whole segment graph itself, which compiled functions do not "
                              "allow); or motion.solver: ipopt")
        if 0 < self.coarse_knots < self.min_knots:
            raise OptionError("motion.coarse_knots", self.coarse_knots,
                              f"expected 0 (off) or at least min_knots ({self.min_knots}), got {self.coarse_knots!r}")


