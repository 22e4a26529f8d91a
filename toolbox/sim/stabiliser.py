"""Balance feedback on top of the joint loop (``ExecuteSettings.stabiliser``): the centre of mass
pulled back to the plan's by a virtual horizontal force applied through the contacts held
(:class:`CoMStabiliser`), and the held soles' measured contact wrenches pulled to the planned ones
(:class:`WrenchFeedback`, ``ExecuteSettings.stabiliser_force_gain``). Both run at
``stabiliser_rate_hz`` on what they see ``stabiliser_latency_s`` late (toolbox.sim.execute).

At every control step, with the state the controller sees (the joint loop's latency):

    F = kp (c_ref - c)_xy - kd (dc - dc_ref)_xy         [N], c the whole-body CoM (Pinocchio)
    tau += J_rel^T F,   J_rel = J_c,joints - J_c,base pinv(J_f,base) J_f,joints

J_c the CoM Jacobian, J_f the stacked Jacobians of the contacts held in the current segment:
J_rel maps joint velocities to the CoM's velocity with those contacts held, so J_rel^T F is the
joint torque that pushes the CoM with F against them (a virtual model). Which contacts, and
which gains:

- a segment that holds a sole (a surface site on a leg chain, :func:`~toolbox.io.controller.rigid_site`):
  the soles, as rigid 6-D contacts, with ``kp``, ``kd`` (``stabiliser_kp``/``_kd``,
  500 N/m, 200 N s/m). The palms a sole segment holds on a box top are left out: through them,
  the torque lands on the light arm joints, and with 2 ms of latency a stiff loop there goes
  unstable (measured: the scaled climb falls 4.5 s in, in a segment with both feet and both palms
  held, with 5000 N/m through every contact). A hand that grasps (closed around a box, held by
  the execution's grip constraint) is rigid like a sole and is pushed against with them: on the
  CMU ladder (its boards with edge rows, ``planner.edge_rows_thin``), hanging on the right hand and standing on the
  left foot in ``stage3->stage4/swing:r_foot``, the base drifted sideways 138 mm from lift-off
  with the soles alone, and stays within 9.8 mm of the plan over the whole climb with the grasp.
- a segment that holds no sole (knees, elbows and palms on the table): every held contact as a
  3-D point, with ``points_gains`` (``stabiliser_points_kp``/``_kd``; their defaults are
  :class:`~toolbox.sim.execute.ExecuteSettings`'s: 5000 N/m, 800 N s/m, critically damped for
  COMAN's 31.5 kg). On a line of two loaded points (a knee and the
  opposite elbow, the palms planned at 0.2-0.4 N) the CoM tips about that line unless the third
  contacts take load: the 0.32 m table's right-knee swing falls with 500 N/m and executes with
  2000-10000 (with the joint gains of 2026-12-22, 2000 and 3000 fell too); 10000 holds the scaled
  climb's right wrist at its torque limit through the final hold (docs/verification.md).

A segment whose held contacts do not fix the floating base (rank of J_f,base below 6: no contact,
one point, points on a line) gets no correction. The velocities are finite differences,
low-passed (time constant ``filter_s``). On by default (``ExecuteSettings.stabiliser``); the
scenario key ``execution.stabiliser: false`` or ``climb execute --no-stabiliser`` turns it off.
"""
from __future__ import annotations

import numpy as np

__all__ = ["CoMStabiliser", "WrenchFeedback"]


class CoMStabiliser:
    def __init__(self, robot, motion, kp: float, kd: float, time_step: float,
                 points_gains: tuple[float, float], filter_s: float = 0.01):
        import pinocchio as pin

        from toolbox.io.controller import rigid_site

        self.pin, self.robot, self.m = pin, robot, motion
        self.model = robot.model
        self.data = self.model.createData()
        self.kp, self.kd, self.dt = float(kp), float(kd), float(time_step)
        self.points_kp, self.points_kd = (float(g) for g in points_gains)
        self.alpha = min(1.0, time_step / max(filter_s, time_step))
        self.prev = None
        self.rate = np.zeros(3)
        self.soles = {name for name in robot.contact_sites if rigid_site(robot, name)}

    def _com(self, q):
        return self.pin.centerOfMass(self.model, self.data, q).copy()

    def support(self, contacts, grasping=()) -> tuple[list[str], float, float]:
        """The contacts the feedback pushes against in a segment holding ``contacts``, and its
        gains (kp [N/m], kd [N s/m]): the soles and the hands that grasp (``grasping``: closed
        around a box, rigid as a sole) if any sole is held, else every held contact (a sole the
        segment's gains treat as rolling is too: :meth:`torque`)."""
        held = [x for x in contacts if x in self.robot.contact_sites]
        soles = [x for x in held if x in self.soles]
        if soles:
            return soles + [x for x in held if x in grasping and x not in self.soles], self.kp, self.kd
        return held, self.points_kp, self.points_kd

    def torque(self, s: float, q: np.ndarray, q_ref: np.ndarray, contacts, grasping=()) -> np.ndarray:
        """The joint torques [N m] the feedback adds at time s [s] for the measured configuration q
        (base included), the planned q_ref, the segment's ``contacts`` and the hands among them
        that grasp (:meth:`support`). A sole the segment's gains
        design as rolling is still pushed against as a rigid 6-D contact here: as a 3-D point
        (measured 2026-12-24, MuJoCo, the default climb with 0.2 deg of joint noise) the worst base
        deviation went from 15.4 to 45.4 mm, in stage0->stage1/swing:r_hand."""
        from toolbox.io.controller import held_contact_jacobian

        pin = self.pin
        c, c_ref = self._com(q), self._com(q_ref)
        error = c - c_ref
        if self.prev is not None:
            self.rate += self.alpha * ((error - self.prev) / self.dt - self.rate)
        self.prev = error
        sites, kp, kd = self.support(contacts, grasping)
        none = np.zeros(self.model.nv - 6)
        if not sites or (kp == 0 and kd == 0):
            return none
        Jf = held_contact_jacobian(self.robot, self.data, q, sites)
        U, sv, Vt = np.linalg.svd(Jf[:, :6], full_matrices=False)
        if sv.size < 6 or sv[-1] <= 1e-6:  # matrix rank below 6 (numpy's tolerance of matrix_rank's tol=1e-6)
            return none
        F = np.zeros(3)
        F[:2] = -kp * error[:2] - kd * self.rate[:2]
        Jc = pin.jacobianCenterOfMass(self.model, self.data, q)
        J_rel = Jc[:, 6:] - ((Jc[:, :6] @ Vt.T) / sv) @ (U.T @ Jf[:, 6:])  # pinv(Jf_base) = V S^-1 U^T
        return J_rel.T @ F


class WrenchFeedback:
    """Feedback on the measured contact wrenches, tracking the plan's (``ExecuteSettings.stabiliser_force_gain``).

    At every update, for each sole held in the segment (:func:`~toolbox.io.controller.rigid_site`;
    palms, knees and elbows are left out, as the CoM feedback leaves the palms out where a sole is
    held: the scaled climb with 10 % more mass, which executes in PyBullet without this term, fell
    with it acting on every held contact in its right-knee swing, where the plan holds the body on
    a knee and an elbow with both palms at 0.2-0.4 N and the palms taking load is what keeps it up;
    measured 2026-12-24), with what the stabiliser sees (the contact points the simulator reports,
    as late as the joint state):

        w = [F n; sum_k (p_k - o) x (f_k n)]        the normal forces' wrench about the site frame's origin o

    measured (the points p_k, their normal forces f_k, n their mean normal) and planned (the plan's
    force points at the same configuration, their forces' components along n). A sole
    (:func:`~toolbox.io.controller.rigid_site`) not designed as rolling in the segment is tracked in
    all 6 components: its normal force and its centre of pressure; a rolling sole in its normal
    force alone. The error e = w_plan - w is
    low-passed (time constant ``filter_s``), projected on the wrenches the held contacts can change
    without changing their sum on the floating base (the null space of J_f,base^T: shifting load
    from one contact to another, moving a centre of pressure against another contact), and applied as

        tau += -gain J_f,joints^T P e

    the joint torques that change the contact forces by gain * P e at rest (M a + h = S^T tau + J^T f).
    The sum the contacts carry is the CoM feedback's (:class:`CoMStabiliser`): what the null space
    leaves out, a single sole's CoP included, is the centre of mass's motion. So in single support
    this term adds nothing, in double support it sets how the weight is shared between the feet and
    where each foot's CoP is, as planned. A plan without force points (``motion.forces.points``
    empty) gets no correction.
    """

    def __init__(self, robot, motion, gain: float, time_step: float, links: dict, filter_s: float = 0.01):
        import pinocchio as pin

        from toolbox.io.controller import rigid_site

        self.pin, self.robot, self.m = pin, robot, motion
        self.model = robot.model
        self.data = self.model.createData()
        self.gain = float(gain)
        self.alpha = min(1.0, time_step / max(filter_s, time_step))
        self.links = links  # {site: the robot link its contact points are on}
        self.rigid = {name for name in robot.contact_sites if rigid_site(robot, name)}
        self.points_of: dict[str, list[tuple[int, int]]] = {}  # site: [(column in vectors, frame id)]
        for k, (site, frame) in enumerate(motion.points if motion is not None else []):
            self.points_of.setdefault(site, []).append((k, robot.frame_id(frame)))
        self.site_frame = {name: robot.frame_id(site.frame) for name, site in robot.contact_sites.items()}
        self.error: dict[str, np.ndarray] = {}
        self.key = None

    @staticmethod
    def _wrench(o, n, positions, forces) -> np.ndarray:
        """[F n; sum (p - o) x (f n)] of normal forces ``forces`` (k,) at ``positions`` (k, 3) about ``o``."""
        forces = np.asarray(forces, float)
        if forces.size == 0:
            return np.zeros(6)
        a = forces @ (np.asarray(positions, float) - o)  # sum f (p - o): n is common
        return np.array([*(forces.sum() * n), a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2],
                         a[0] * n[1] - a[1] * n[0]])

    def torque(self, q: np.ndarray, vectors: np.ndarray | None, contacts, rolling, points) -> np.ndarray:
        """The joint torques [N m] the feedback adds for the measured configuration q (base
        included), the planned force vectors now ((n_points, 3) [N], the motion block's order), the
        segment's held ``contacts`` and ``rolling`` soles, and the measured ``points`` (a world's
        ``contact_points()``)."""
        none = np.zeros(self.model.nv - 6)
        held = [x for x in contacts if x in self.points_of and x in self.rigid]
        if self.gain == 0 or vectors is None or len(held) < 2:
            self.error, self.key = {}, None
            return none
        key = (tuple(held), tuple(rolling))
        if key != self.key:  # another segment's contacts: its errors start afresh
            self.error, self.key = {}, key
        from toolbox.io.controller import held_contact_jacobian

        J = held_contact_jacobian(self.robot, self.data, q, held, rolling)  # also places the frames at q
        e_all = []
        for site in held:
            o = self.data.oMf[self.site_frame[site]].translation
            mine = [(p, nrm, f) for lk, _, p, nrm, f in points if lk == self.links[site]]
            f = np.array([x[2] for x in mine])
            n = f @ np.array([x[1] for x in mine]) if mine else np.zeros(3)
            n = n / np.linalg.norm(n) if np.linalg.norm(n) > 1e-9 else np.array([0.0, 0.0, 1.0])
            measured = self._wrench(o, n, [x[0] for x in mine], f)
            cols = [k for k, _ in self.points_of[site]]
            corners = [self.data.oMf[fid].translation for _, fid in self.points_of[site]]
            planned = self._wrench(o, n, corners, vectors[cols] @ n)
            e = self.error.get(site)
            e = planned - measured if e is None else e + self.alpha * (planned - measured - e)
            self.error[site] = e
            six = site in self.rigid and site not in rolling
            e_all.append(e if six else e[:3])
        e = np.concatenate(e_all)
        G = J[:, :6].T
        try:  # the contacts fix the base (G has rank 6): P e = e - G^T (G G^T)^-1 G e
            L = np.linalg.cholesky(G @ G.T)
            Pe = e - G.T @ np.linalg.solve(L.T, np.linalg.solve(L, G @ e))
        except np.linalg.LinAlgError:
            Pe = e - np.linalg.pinv(G, rcond=1e-6) @ (G @ e)
        return -self.gain * J[:, 6:].T @ Pe
