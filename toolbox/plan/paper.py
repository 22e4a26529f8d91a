"""The paper's pipeline for one stance, as a baseline (``mode: paper``). Kinematics only (no
forces): (1) prioritised IK to the references (lexicographic phase priorities); (2) L-BFGS over
the contact positions on their surfaces for the stability cost (the posture follows); (3) final
whole-body IK to the optimised contact positions. Whether the result is statically feasible is
asked afterwards (:meth:`toolbox.plan.planner.Planner.forces_for`)."""
from __future__ import annotations

from toolbox.scene.contacts import ContactSpec
from toolbox.solve.registry import solve_stage
from toolbox.plan.planner import Planner, lexicographic
from toolbox.plan.result import Attempt, Posture

__all__ = ["paper_stance"]


def paper_stance(planner: Planner, name, stage_index, contacts, held_state, q_start, phase: int) -> Posture:
    from toolbox.nlp.priorities import group_of, phase_weights

    built = planner.builder.get(planner.structure(contacts, set(held_state), statics=False))
    high, _ = phase_weights(phase)
    steps, records = [], []

    def run(inputs, q0, solver="ipopt", extra=None):
        p = built.bind(inputs)
        x0 = planner.initial_guess(built, q0)
        sol = solve_stage(built, p, x0, solver, name=name, extra=extra)
        steps.append(sol)
        records.append(planner.record(built, p, x0, solver, extra))
        return sol

    def ik(group_weights, priority, start):
        q0 = q_start if start is None else start
        return run(planner.inputs(contacts, held_state, q_start, group_weights=group_weights, priority=priority), q0)

    groups = {group_of(planner.robot, c.site) for c in contacts if c.reference is not None and c.site not in held_state}
    if len(groups) > 1:
        first, second = lexicographic(ik, high)
        s1 = second if second is not None else first
    else:
        low = "arms" if high == "legs" else "legs"
        s1 = ik({high: 1.0, low: 0.0}, None, None)
    q1 = s1.q if s1.success else q_start
    s2 = run(planner.inputs(contacts, held_state, q1, tracking=False), q1, "ipopt-lbfgs", {"ipopt.max_iter": 300})
    q2 = s2.q if s2.max_violation <= 1e-6 else q1
    optimised = tuple(ContactSpec(c.site, c.surface, planner.contact_position(planner.robot.contact_site(c.site).frame, q2))
                      for c in contacts)
    s3 = run(planner.inputs(optimised, held_state, q2), q2)
    attempts = [Attempt(f"paper:{step}", True, s.status, s.success, s.iterations, s.time_s, s.max_violation,
                        used=(k == len(steps) - 1))
                for k, (step, s) in enumerate(zip(["ik"] * (len(steps) - 2) + ["stability", "final_ik"], steps))]
    s3.time_s = sum(s.time_s for s in steps)
    s3.iterations = sum(s.iterations for s in steps)
    s3.solver = "paper"
    s3.meta["steps"] = [[s.solver, s.status, s.iterations] for s in steps]
    return Posture(name, "stance", stage_index, tuple(contacts), s3, attempts=attempts, problem=records[-1])
