"""Every term class of the stage NLP: its value at a random configuration against an independent
computation with Pinocchio numerics, its derivative against finite differences, and one property
each (satisfied where it should be, violated where it should not)."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from toolbox.scene.contacts import ContactSpec
from toolbox.scene.environment import Box, Environment
from toolbox.nlp import constraints as C
from toolbox.nlp.problem import UnboundParameterError
from toolbox.nlp.stage import StageBuilder, StageStructure, stage_terms
from toolbox.nlp.registry import weights_from
from toolbox.nlp.term import StageInputs
from toolbox.plan.options import PlannerOptions

ENV = Environment(0.0, 0.6, [Box("table", [0.6, 0.0, 0.15], [0.5, 0.8, 0.3])])
CONTACTS = (ContactSpec("l_foot", "floor", np.array([0.0, 0.1, 0.0])), ContactSpec("r_knee", "floor", np.array([0.05, -0.1, 0.0])),
            ContactSpec("l_hand", "table", np.array([0.45, 0.2, 0.3])), ContactSpec("r_elbow", "table", None))
STRUCTURE = StageStructure((("l_foot", True), ("r_knee", False), ("l_hand", False), ("r_elbow", False)),
                           ("floor", "floor", "table", "table"), ("table",), cop_margin=True, min_load=True)


@pytest.fixture(scope="module")
def setup(robot):
    from toolbox.kinematics import SymbolicKinematics

    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    built = builder.get(STRUCTURE)
    rng = np.random.default_rng(7)
    limits = {j: 50.0 for j in robot.joint_names}
    weights = weights_from(PlannerOptions(), "planner")  # every registered cost's default weight
    inputs = StageInputs(robot, ENV, CONTACTS, robot.q_home.copy(), weights, limits,
                         held={"l_foot": (np.array([0.01, 0.09, 0.0]), np.array([1.0, 0.05]))},
                         site_weights={"l_foot": 1.0, "r_knee": 1.0, "l_hand": 1.0, "r_elbow": 1.0},
                         priority={"group": "arms", "bound": 0.01}, stability_margin=0.02, torque_margin=0.1,
                         min_load=12.0, min_load_exempt=frozenset({"r_knee"}))
    p = built.bind(inputs)
    fn = built.problem.term_function()
    q = robot.random_configuration(rng, 0.3)
    f = rng.normal(size=built.problem.variables["f"].sym.numel())
    x = built.problem.pack({"q": q, "f": f})
    return builder, built, inputs, p, fn, x, q, f * builder.weight


def _frames(robot, q):
    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, q)
    return d


def _value(built, fn, x, p, name):
    key = f"cost:{name}" if name in built.problem.costs else f"g:{name}"
    return np.array(fn(x=x, p=p)[key]).ravel()


def _numeric_knot(robot, builder, inputs, q, F, points):
    from toolbox.nlp.reference import NumericKnot

    return NumericKnot(robot, inputs, q, {pt: F[3 * k:3 * k + 3] for k, pt in enumerate(points)}, builder.weight)


def test_every_term_value_against_its_numpy_reference(robot, setup):
    """Each term's CasADi value equals its own numpy reference (Pinocchio numerics, no CasADi):
    the test dispatches on the term (``term.reference``), so a new term brings its check with it."""
    builder, built, inputs, p, fn, x, q, F = setup
    nk = _numeric_knot(robot, builder, inputs, q, F, built.force_points)
    checked = set()
    for term in built.terms:
        want = term.reference(nk)
        if want is None:  # the box distance is smoothed: checked by its property below
            assert isinstance(term, C.BoxCollision), term
            continue
        got = _value(built, fn, x, p, term.name)
        np.testing.assert_allclose(got, np.asarray(want, float), rtol=1e-9, atol=1e-10, err_msg=term.name)
        checked.add(type(term).__name__)
    assert checked >= {"CopMargin", "MinLoad", "QuaternionNorm", "OnSurface", "Held", "HeldYaw", "Flat", "Upright", "InsideSurface", "FrictionCone",
                       "StaticEquilibrium", "TorqueLimits", "FloorCollision", "SelfCollision", "Stability", "Tracking",
                       "Posture", "ForceRegularisation", "Priority"}


def test_references_are_independent_of_the_expression(robot, setup):
    """The references are computed from Pinocchio, not from the graph: a few by hand here (the
    quaternion norm, the torque rows from Pinocchio's gravity torques and frame Jacobians)."""
    builder, built, inputs, p, fn, x, q, F = setup
    nk = _numeric_knot(robot, builder, inputs, q, F, built.force_points)
    assert C.QuaternionNorm().reference(nk) == [pytest.approx(float(q[3:7] @ q[3:7]))]
    model = robot.model
    d = model.createData()
    pin.computeJointJacobians(model, d, q)
    pin.framesForwardKinematics(model, d, q)
    tau = pin.computeGeneralizedGravity(model, d, q).copy()
    for k, (site, frame) in enumerate(built.force_points):
        tau -= pin.getFrameJacobian(model, d, robot.frame_id(frame), pin.LOCAL_WORLD_ALIGNED)[:3].T @ F[3 * k:3 * k + 3]
    np.testing.assert_allclose(C.StaticEquilibrium().reference(nk), tau[:6] / builder.weight, rtol=1e-12)
    np.testing.assert_allclose(C.TorqueLimits(robot.joint_names).reference(nk), tau[6:] / (50.0 * 0.9), rtol=1e-12)


def test_every_term_derivative_against_finite_differences(setup):
    builder, built, inputs, p, fn, x, q, F = setup
    P = built.problem
    X = P.x
    rng = np.random.default_rng(3)
    v = rng.normal(size=P.nx)
    v /= np.linalg.norm(v)
    h = 1e-6
    for term in built.terms:
        expr = P.costs[term.name].expr if term.name in P.costs else P.constraints[term.name].g
        J = ca.Function("J", [X, P.p], [ca.jacobian(expr, X) @ v])
        E = ca.Function("E", [X, P.p], [expr])
        fd = (np.array(E(x + h * v, p)) - np.array(E(x - h * v, p))).ravel() / (2 * h)
        an = np.array(J(x, p)).ravel()
        np.testing.assert_allclose(an, fd, rtol=1e-4, atol=1e-6, err_msg=term.name)


def _rows(built, fn, x, p, name):
    c = built.problem.constraints[name]
    return c.violation(_value(built, fn, x, p, name))


def test_friction_cone_inside_and_outside(setup):
    builder, built, inputs, p, fn, x, q, F = setup
    P = built.problem
    k = built.force_points.index(("l_foot", built.force_points[0][1]))
    f = np.zeros((len(built.force_points), 3))
    f[k] = [0.1, 0.1, 1.0]  # tangential 0.14 < mu/sqrt(2) * 1 = 0.42 per axis: inside
    xi = P.pack({"q": q, "f": f.ravel()})
    assert _rows(built, fn, xi, p, "friction.l_foot").max() == 0.0
    f[k] = [0.5, 0.0, 1.0]  # 0.5 > 0.42: outside the inner pyramid
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "friction.l_foot").max() > 0.0
    f[k] = [0.0, 0.0, -0.1]  # pulling on the floor
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "friction.l_foot").max() > 0.0


def test_contact_terms_at_home_and_away(robot, setup):
    """At the home posture the feet are flat on the floor: on_surface, flat and upright hold; lifted
    1 cm and tilted they do not. The held foot: inside its tolerance at the previous point only."""
    builder, built, inputs, p, fn, x, q, F = setup
    P = built.problem
    qh = robot.q_home.copy()
    d = _frames(robot, qh)
    sole = d.oMf[robot.frame_id("l_sole")]
    held = {"l_foot": (sole.translation.copy(), np.array([sole.rotation[0, 0], sole.rotation[1, 0]]))}
    p2 = built.bind(StageInputs(robot, ENV, CONTACTS, qh, inputs.weights, inputs.torque_limits, held=held,
                                site_weights=inputs.site_weights))
    xh = P.pack({"q": qh})
    for name in ("contact.l_foot.on_surface", "contact.l_foot.flat", "contact.l_foot.upright", "contact.l_foot.held",
                 "contact.l_foot.held_yaw", "contact.l_foot.inside"):
        assert _rows(built, fn, xh, p2, name).max() < 1e-8, name  # home base height given to 1e-8 m
    up = qh.copy()
    up[2] += 0.01
    assert _rows(built, fn, P.pack({"q": up}), p2, "contact.l_foot.on_surface").max() == pytest.approx(0.01, rel=1e-6)
    moved = qh.copy()
    moved[0] += 0.01
    assert _rows(built, fn, P.pack({"q": moved}), p2, "contact.l_foot.held").max() == pytest.approx(0.0095, rel=1e-6)
    tilted = qh.copy()
    tilted[3:7] = [np.sin(0.1), 0.0, 0.0, np.cos(0.1)]
    assert _rows(built, fn, P.pack({"q": tilted}), p2, "contact.l_foot.flat").max() > 0.1
    far = qh.copy()
    far[1] = 2e3  # beyond the floor's (capped) 1 km bounds
    assert _rows(built, fn, P.pack({"q": far}), p2, "contact.l_foot.inside").max() > 0.0


def test_box_collision_sign_follows_the_true_distance(robot, setup):
    """The smoothed box distance row is negative exactly for spheres that overlap the box (away from
    the touching boundary, where smoothing decides)."""
    builder, built, inputs, p, fn, x, q, F = setup
    term = next(t for t in built.terms if isinstance(t, C.BoxCollision))
    box = ENV.box("table")
    rng = np.random.default_rng(11)
    n_in = n_out = 0
    for _ in range(20):
        qr = robot.random_configuration(rng, 0.6)
        qr[2] = rng.uniform(0.0, 0.6)
        rows = _value(built, fn, built.problem.pack({"q": qr}), p, term.name)
        d = _frames(robot, qr)
        for i, s in enumerate(term.geo.spheres):
            c = d.oMf[robot.frame_id(s.link)].rotation @ s.center + d.oMf[robot.frame_id(s.link)].translation
            gap = box.signed_distance(c) - s.radius
            if gap > 0.01:
                assert rows[i] > 0, (s.link, gap)
                n_out += 1
            elif gap < -0.01:
                assert rows[i] < 0, (s.link, gap)
                n_in += 1
    assert n_in > 5 and n_out > 5


def test_torque_limits_and_equilibrium_properties(robot, setup):
    """Standing at home on both feet with the weight split by a statics solve: equilibrium holds and
    torques are within 50 N m; with 1 N m limits the same posture violates them."""
    from toolbox.nlp.stage import StageStructure

    builder = setup[0]
    st = StageStructure((("l_foot", False), ("r_foot", False)), ("floor", "floor"), ("table",))
    built = builder.get(st)
    feet = (ContactSpec("l_foot", "floor"), ContactSpec("r_foot", "floor"))
    base = dict(weights=weights_from(PlannerOptions(), "planner", tracking=0.0),
                site_weights={"l_foot": 1.0, "r_foot": 1.0})
    qh = robot.q_home.copy()
    p = built.bind(StageInputs(robot, ENV, feet, qh, torque_limits={j: 50.0 for j in robot.joint_names}, **base))
    P = built.problem
    lbx, ubx = P.lbx.copy(), P.ubx.copy()
    lbx[:robot.model.nq] = ubx[:robot.model.nq] = qh
    S = ca.nlpsol("fixed", "ipopt", P.nlp_dict(), {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    r = S(x0=P.pack({"q": qh, "f": np.tile([0, 0, 0.125], 8)}), p=p, lbx=lbx, ubx=ubx, lbg=P.lbg, ubg=P.ubg)
    assert S.stats()["success"]
    fn = P.term_function()
    xs = np.array(r["x"]).ravel()
    assert _rows(built, fn, xs, p, "static_equilibrium").max() < 1e-8
    assert _rows(built, fn, xs, p, "torque_limits").max() == 0.0
    p1 = built.bind(StageInputs(robot, ENV, feet, qh, torque_limits={j: 1.0 for j in robot.joint_names}, **base))
    assert _rows(built, fn, xs, p1, "torque_limits").max() > 0.5


def test_unbound_required_parameter_is_named(robot, setup):
    builder, built, inputs, p, fn, x, q, F = setup
    values = {}
    for t in built.terms:
        values.update(t.bind(inputs))
    values.pop("box.table.center")
    with pytest.raises(UnboundParameterError, match=r"parameter\(s\) not bound: box.table.center"):
        built.problem.pack_parameters(values)


def test_terms_instantiate_per_knot_with_suffixed_names(robot, setup):
    """The same term classes at two knots of one problem: names carry the knot (``@k1``), shared
    parameters are shared, per-knot ones (q_ref) are not."""
    from toolbox.nlp.problem import StageProblem

    builder = setup[0]
    P = StageProblem("two_knots")
    for k in range(2):
        knot = builder.knot(P, STRUCTURE, f"@k{k}")
        for t in stage_terms(robot, STRUCTURE, builder.geometry):
            t.build(knot)
    assert "friction.l_hand@k0" in P.constraints and "friction.l_hand@k1" in P.constraints
    assert "stability@k1" in P.costs
    assert "q_ref@k0" in P.parameters and "q_ref@k1" in P.parameters and "q_ref" not in P.parameters
    assert "contact.l_hand.normal" in P.parameters and "contact.l_hand.normal@k1" not in P.parameters
    assert P.nx == 2 * builder.get(STRUCTURE).problem.nx


def test_cop_margin_inside_and_near_the_edge(robot, setup):
    """The sole loaded evenly (CoP at its centre) keeps a 2 cm margin; all the load on the two toe
    corners (CoP on the toe edge) violates it."""
    builder, built, inputs, p, fn, x, q, F = setup
    P = built.problem
    feet = [i for i, (s, _) in enumerate(built.force_points) if s == "l_foot"]
    f = np.zeros((len(built.force_points), 3))
    f[feet, 2] = 0.1
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "contact.l_foot.cop_margin").max() == 0.0
    f[feet, 2] = [0.2, 0.2, 0.0, 0.0]  # upper_left, upper_right: the toe corners (x = +0.13 m)
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "contact.l_foot.cop_margin").max() > 0.0


def test_min_load_binds_per_site_and_bounds_the_normal_load(robot, setup):
    """planner.min_load: each held contact's normal load summed over its points is at least the
    bound (12 N here), an exempt contact's (r_knee) at least 0."""
    builder, built, inputs, p, fn, x, q, F = setup
    P = built.problem
    hand = [i for i, (s, _) in enumerate(built.force_points) if s == "l_hand"]
    knee = [i for i, (s, _) in enumerate(built.force_points) if s == "r_knee"]
    f = np.zeros((len(built.force_points), 3))
    f[hand, 2] = 12.5 / len(hand) / builder.weight  # 12.5 N in all (normal +z on the table top)
    x_ok = P.pack({"q": q, "f": f.ravel()})
    assert _rows(built, fn, x_ok, p, "contact.l_hand.min_load").max() == 0.0
    assert _rows(built, fn, x_ok, p, "contact.r_knee.min_load").max() == 0.0  # exempt: 0 N is allowed
    f[hand, 2] = 11.0 / len(hand) / builder.weight
    f[knee, 2] = 0.0
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "contact.l_hand.min_load").max() > 0.0
    assert _rows(built, fn, P.pack({"q": q, "f": f.ravel()}), p, "contact.r_elbow.min_load").max() > 0.0


def test_lookahead_knot_keeps_contacts_and_drops_the_unloaded_forces(robot, setup):
    """A structure with ``unload``: the second knot has no force variables for the unloaded site,
    and its coincidence rows equal the Pinocchio values (tangent offsets of the contact frame
    from the stance knot's, and the yaw row x_u . y_stance), at two random configurations."""
    from dataclasses import replace

    from toolbox.nlp.stage import UNLOAD

    builder, _, inputs, _, _, _, _, _ = setup
    built = builder.get(replace(STRUCTURE, unload=("r_knee",)))
    assert [pt for pt in built.force_points if pt[0] != "r_knee"] == built.unload_points
    assert any(pt[0] == "r_knee" for pt in built.force_points)
    names = {t.name for t in built.unload_terms}
    assert {"contact.l_foot.coincident", "contact.r_knee.coincident", "friction.l_hand"} <= names
    assert "friction.r_knee" not in names
    p = built.bind(inputs)
    fn = built.problem.term_function()
    rng = np.random.default_rng(11)
    q1, q2 = robot.random_configuration(rng, 0.3), robot.random_configuration(rng, 0.3)
    x = built.problem.pack({"q": q1, "q" + UNLOAD: q2})
    d1, d2 = _frames(robot, q1), _frames(robot, q2)
    for site_name in ("l_foot", "r_knee", "l_hand"):
        site = robot.contact_site(site_name)
        s = inputs.surfaces[inputs.contact(site_name).surface]
        fid = robot.frame_id(site.frame)
        dd = d2.oMf[fid].translation - d1.oMf[fid].translation
        rows = [s.t1 @ dd, s.t2 @ dd]
        if site.kind == "surface":
            rows.append(d2.oMf[fid].rotation[:, 0] @ d1.oMf[fid].rotation[:, 1])
        want = np.concatenate([np.array(rows) - 5e-4, np.array(rows) + 5e-4])
        got = _value(built, fn, x, p, f"contact.{site_name}.coincident{UNLOAD}")
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-10, err_msg=site_name)
    # the same configuration at both knots satisfies every coincidence row; a moved one does not
    x_same = built.problem.pack({"q": q1, "q" + UNLOAD: q1})
    viol = _rows(built, fn, x_same, p, f"contact.l_hand.coincident{UNLOAD}")
    assert np.max(viol) == 0.0
    q3 = q1.copy()
    q3[0] += 0.01
    viol = _rows(built, fn, built.problem.pack({"q": q1, "q" + UNLOAD: q3}), p, f"contact.l_hand.coincident{UNLOAD}")
    assert np.max(viol) > 1e-3


def test_lifted_rows_against_pinocchio_and_their_sign(robot, setup):
    """``lifted.<site>``: n . (p - p0) - lift_clearance at every force point of a site broken since
    the stance before, equal to Pinocchio's values; satisfied with the sole high enough, violated
    with the sole on the floor."""
    from dataclasses import replace


    builder, _, inputs, _, _, _, _, _ = setup
    built = builder.get(replace(STRUCTURE, lifted=(("r_foot", "floor"),)))
    inp = replace(inputs, lift_clearance=0.03)
    p = built.bind(inp)
    fn = built.problem.term_function()
    site = robot.contact_site("r_foot")
    for q in (robot.random_configuration(np.random.default_rng(5), 0.3), robot.q_home.copy()):
        d = _frames(robot, q)
        want = [d.oMf[robot.frame_id(f)].translation[2] - 0.03 for f in site.force_frames]
        got = _value(built, fn, built.problem.pack({"q": q}), p, "lifted.r_foot")
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-10)
    home = built.problem.pack({"q": robot.q_home.copy()})  # soles on z = 0: 3 cm short
    assert np.max(_rows(built, fn, home, p, "lifted.r_foot")) == pytest.approx(0.03, abs=1e-3)
    up = robot.q_home.copy()
    up[2] += 0.05
    assert np.max(_rows(built, fn, built.problem.pack({"q": up}), p, "lifted.r_foot")) == 0.0


def test_lookahead_and_lifted_terms_against_their_references(robot, setup):
    """The terms only a look-ahead knot (``unload``) or a lifted contact brings (Coincident at the
    second knot, Lifted, and every other term there), against their numpy references at random
    configurations and forces of both knots."""
    from dataclasses import replace

    from toolbox.nlp.reference import NumericKnot
    from toolbox.nlp.stage import UNLOAD

    builder, _, inputs, _, _, _, _, _ = setup
    built = builder.get(replace(STRUCTURE, unload=("r_knee",), lifted=(("r_foot", "floor"),)))
    inp = replace(inputs, lift_clearance=0.03)
    p = built.bind(inp)
    fn = built.problem.term_function()
    rng = np.random.default_rng(21)
    q1, q2 = robot.random_configuration(rng, 0.3), robot.random_configuration(rng, 0.3)
    f1 = rng.normal(size=3 * len(built.force_points))
    f2 = rng.normal(size=3 * len(built.unload_points))
    x = built.problem.pack({"q": q1, "f": f1, "q" + UNLOAD: q2, "f" + UNLOAD: f2})
    W = builder.weight
    stance = NumericKnot(robot, inp, q1, {pt: W * f1[3 * k:3 * k + 3] for k, pt in enumerate(built.force_points)}, W)
    ahead = NumericKnot(robot, inp, q2, {pt: W * f2[3 * k:3 * k + 3] for k, pt in enumerate(built.unload_points)}, W,
                        anchor=stance)
    names = set()
    for terms, nk, suffix in ((built.terms, stance, ""), (built.unload_terms, ahead, UNLOAD)):
        for term in terms:
            want = term.reference(nk)
            if want is None:
                continue
            got = _value(built, fn, x, p, term.name + suffix)
            np.testing.assert_allclose(got, np.asarray(want, float), rtol=1e-9, atol=1e-10, err_msg=term.name + suffix)
            names.add(type(term).__name__ + suffix)
    assert {"Lifted", "Coincident" + UNLOAD, "FrictionCone" + UNLOAD, "StaticEquilibrium" + UNLOAD} <= names


def test_box_push_out_row_pushes_out_from_deep_inside_and_is_never_looser():
    """A point deep inside a box: the plain row's gradient is ~0 there (the stationary point of the
    violation where Ipopt reports a segment locally infeasible, docs/motion.md), the push-out row's
    points to the nearest face with a slope of about twice the depth. Outside, the push-out row is
    never larger than the plain one and within 2e-5 m^2 of it beyond 5 mm from the box."""
    geo = C.CollisionGeometry([], [], 300.0, 0.005, 0.0)
    box = ENV.box("table")
    c = ca.SX.sym("c", 3)

    class Knot:
        def param(self, spec):
            return ca.DM(box.center) if spec.name.endswith("center") else ca.DM(box.size / 2)

    rows = {}
    for push in (False, True):
        term = C.BoxCollision(geo, "table", set(), push_out=push)
        g = term._distance_sq(Knot(), c) - 0.005 ** 2
        rows[push] = ca.Function("g", [c], [g, ca.gradient(g, c)])
    front = box.center[0] - box.size[0] / 2
    inside = np.array([front + 0.03, 0.0, box.center[2]])  # 3 cm behind the front face
    assert abs(box.signed_distance(inside) + 0.03) < 1e-9
    g0, d0 = (np.array(v).ravel() for v in rows[False](inside))
    g1, d1 = (np.array(v).ravel() for v in rows[True](inside))
    assert np.linalg.norm(d0) < 1e-6
    assert d1[0] < -0.05 and abs(d1[1]) < 1e-6 and abs(d1[2]) < 1e-3  # towards the front face (-x)
    assert g1 < g0 - 8e-4
    rng = np.random.default_rng(3)
    n = 0
    for _ in range(400):
        p = box.center + rng.uniform(-1, 1, 3) * (box.size / 2 + 0.1)
        g0, g1 = float(rows[False](p)[0]), float(rows[True](p)[0])
        assert g1 <= g0 + 1e-15
        if box.signed_distance(p) > 0.005:
            assert g0 - g1 < 2e-5, (p, g0, g1)
            n += 1
    assert n > 100


def test_worst_rows_of_squared_distances_carry_their_unit():
    """Box and self-collision rows are d^2 - r^2: their violations are printed in m^2; the floor's
    row (a height) and the others in their own units, unmarked."""
    text = C.worst_text([("collision.table@k8[RFoot.corner2]", 6.25e-4), ("self_collision@k1[a#0~b#0]", 1e-4),
                         ("collision.floor@k2[LFoot.corner0]", 2e-3), ("static_equilibrium@k3[2]", 0.5)])
    assert text == ("collision.table@k8[RFoot.corner2] (6.25e-04 m^2), self_collision@k1[a#0~b#0] (1.00e-04 m^2), "
                    "collision.floor@k2[LFoot.corner0] (2.00e-03), static_equilibrium@k3[2] (5.00e-01)")
    assert C.worst_text([("collision.table[x]", 1.0)] * 5, 3).count("m^2") == 3
