"""Task priorities as the paper sets them.

Two task groups: the legs' contacts and the arms' contacts. Phase 1 (the legs support while the
arms reach): legs at priority 2 over arms at priority 1. Phase 2 (the arms support while the legs
climb): arms over legs. :data:`PHASE_TABLE` is that table; :func:`stage_phases` derives each
stage's phase from the stage sequence.

Within one chain, two contacts share one priority level with soft weights W: diagonal 1 for the
higher-precedence contact, 0.1 for the lower (wrist < elbow < shoulder; foot < knee < hip):
:data:`PRECEDENCE_TABLE` and :func:`toolbox.plan.soft_weights`.

Treatments of the phase priorities (``priorities``):

- ``soft``: one solve, the higher group's tracking weighted 1, the lower group's ``SOFT_LOW`` (0.1);
- ``hard``: lexicographic, two solves: the higher group alone, then both with the higher group's
  optimum kept as a constraint (tracking_high <= T* (1 + rel_tol) + abs_tol).
"""
from __future__ import annotations

__all__ = ["PHASE_TABLE", "PRECEDENCE_TABLE", "SOFT_LOW", "group_of", "stage_phases", "phase_weights",
           "jacobian_ranks", "hard_priority_qp", "soft_priority_qp"]

PHASE_TABLE = {1: {"legs": 2, "arms": 1}, 2: {"arms": 2, "legs": 1}}
PRECEDENCE_TABLE = {"arm": ["wrist", "elbow", "shoulder"], "leg": ["foot", "knee", "hip"]}
SOFT_LOW = 0.1


def group_of(robot, site: str) -> str:
    """'legs' or 'arms': the group of the contact site's chain in robot.yaml (leg -> legs; arm and
    torso -> arms)."""
    return "legs" if robot.group_of_site(site) == "leg" else "arms"


def stage_phases(robot, stages, overrides: dict | None = None) -> list[int]:
    """Phase of every stage: 2 once the arms bear load (an arm contact is active) and a leg moves
    next (a leg contact is made in this stage or changes before the next one); else 1.
    ``overrides``: {stage index: phase}."""
    phases = []
    for k, st in enumerate(stages):
        arms_active = any(group_of(robot, c.site) == "arms" for c in st.contacts)
        made_legs = any(group_of(robot, s) == "legs" for s in st.made) and k > 0
        nxt = stages[k + 1] if k + 1 < len(stages) else None
        leg_changes_next = False
        if nxt is not None:
            now = {(c.site, c.surface) for c in st.contacts if group_of(robot, c.site) == "legs"}
            then = {(c.site, c.surface) for c in nxt.contacts if group_of(robot, c.site) == "legs"}
            leg_changes_next = now != then
        phases.append(2 if arms_active and (made_legs or leg_changes_next) else 1)
    for k, ph in (overrides or {}).items():
        if ph not in PHASE_TABLE:
            raise ValueError(f"stage {k}: phase must be 1 or 2, got {ph!r}")
        phases[int(k)] = int(ph)
    return phases


def phase_weights(phase: int) -> tuple[str, dict[str, float]]:
    """(the higher-priority group, soft weights per group) of a phase."""
    table = PHASE_TABLE[phase]
    high = max(table, key=table.get)
    return high, {g: (1.0 if g == high else SOFT_LOW) for g in table}


def jacobian_ranks(J1, J2, tol: float = 1e-9) -> tuple[int, int, int]:
    """rank(J1), rank(J2) and rank([J1; J2]): two tasks on one chain share joints, so the stacked
    rank falls below the sum (the paper's eq. 4, whose printed inequality is reversed)."""
    import numpy as np

    r = lambda A: int(np.linalg.matrix_rank(A, tol))  # noqa: E731
    return r(J1), r(J2), r(np.vstack([J1, J2]))


def hard_priority_qp(J1, e1, J2, e2):
    """Both tasks as hard equalities J_i dq = e_i (min ||dq||^2): infeasible when the stacked
    Jacobian has lost rank and the errors do not lie in its range. Returns (status, dq)."""
    import casadi as ca
    import numpy as np

    A = np.vstack([J1, J2])
    b = np.concatenate([e1, e2])
    n = A.shape[1]
    qp = {"h": ca.DM.eye(n).sparsity(), "a": ca.DM(A).sparsity()}
    S = ca.conic("hard_priority", "qpoases", qp, {"printLevel": "none", "error_on_fail": False})
    res = S(h=ca.DM.eye(n), g=ca.DM.zeros(n), a=ca.DM(A), lba=b, uba=b)
    st = S.stats()
    return str(st.get("return_status")), bool(st.get("success")), np.array(res["x"]).ravel()


def soft_priority_qp(J1, e1, J2, e2, w1: float = 1.0, w2: float = SOFT_LOW, damping: float = 1e-6):
    """One level with soft weights: min w1 ||J1 dq - e1||^2 + w2 ||J2 dq - e2||^2 + damping ||dq||^2.
    Returns (dq, residual1, residual2)."""
    import numpy as np

    A = np.vstack([np.sqrt(w1) * J1, np.sqrt(w2) * J2, np.sqrt(damping) * np.eye(J1.shape[1])])
    b = np.concatenate([np.sqrt(w1) * e1, np.sqrt(w2) * e2, np.zeros(J1.shape[1])])
    dq = np.linalg.lstsq(A, b, rcond=None)[0]
    return dq, float(np.linalg.norm(J1 @ dq - e1)), float(np.linalg.norm(J2 @ dq - e2))
