"""A segment's NLP built per knot type: derivatives generated once per type, not for all N knots.

Every knot's constraints and costs (the same terms as the stance, :func:`toolbox.nlp.stage.constraint_terms`
plus Posture and ForceRegularisation) become one SX Function ``knot(z, p) -> (g, cost)`` of that knot's
variables ``z = (q, f~)`` and its parameter column ``p``; the segment's NLP is an MX graph that applies it
with ``Function.map`` over the knots that share it. The knot types: the regular knots; the first (a
leaving limb may touch its surface: other collision rows); the last when a contact arrives (other
collision rows and the arriving contact's terms). The lift-off and approach rows are small functions of
one knot's q; the smoothness and force-rate costs are SX functions of all the variables (quadratic:
their Hessian is constant). The NLP's derivative functions (gradient, constraint Jacobian, Hessian of the
Lagrangian) are assembled from the knot types' mapped derivative functions, block by block, so nlpsol
differentiates nothing over the whole graph. Mathematically the NLP is the one
:class:`toolbox.motion.problem.SegmentProblemSX` builds: the same rows, bounds and costs (Ipopt takes the
same iterates: the knots agree to 1e-15). ``include_first=False`` leaves out the first knot's rows and
costs, constants when all its variables are fixed by bounds (they are still evaluated after the solve).

Variables are ordered knot by knot, ``x = (z_0, z_1, ..., z_N-1)``.

Shape ``"fatrop"`` poses the same NLP in the optimal-control form fatrop needs: stage k has the state
``s_k = (q_k, dq_k-1, f~_k-1)`` (stage 0: ``q_0``) and the control ``u_k = (dq_k, f~_k)`` (the last
stage: ``f~_N-1``), the gap-closing constraints ``s_k+1 = (q_k + dq_k, dq_k, f~_k)`` first in each stage,
and every stage's constraints and costs depend on ``(s_k, u_k)`` alone (velocity ``||dq_k||^2``,
acceleration ``||dq_k - dq_k-1||^2``, force rate ``||f~_k - f~_k-1||^2``). fatrop's nlpsol interface
takes no derivative functions, so it differentiates the graph itself (expanded to SX: 2-8 s of setup
per NLP), and its Riccati recursion over the dense stages (3 nq + 2 n_f wide) costs 2-3x as much per
iteration as Ipopt's MUMPS factorisation here (measured on the default climb's first stance pair; it
takes fewer iterations). It needs the fixed end knots' bounds relaxed (SegmentProblem.solve).
"""
from __future__ import annotations

import weakref
from dataclasses import dataclass

import casadi as ca
import numpy as np

from toolbox.nlp.problem import StageProblem
from toolbox.nlp.stage import bind_terms
from toolbox.motion.terms import (Approach, CouplingCost, Differences, LiftOff, StepLimits, coupling_terms,
                                   matrix_differences)

__all__ = ["KnotType", "SegmentNLP", "MappedSegment"]

# Knot types by builder, then by everything their graph depends on (structure, frames, collision rows
# kept, links touching a surface, an arriving contact): the re-solves of a segment with more knots or
# more rows, and segments with the same contacts, reuse the derivatives generated once.
_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_CACHE_SIZE = 32


def _freeze_rows(rows) -> tuple | None:
    if rows is None:
        return None
    out = []
    for body, sel in sorted(rows.items()):
        if isinstance(sel, (set, frozenset)):
            out.append((body, frozenset(sel)))
        else:
            out.append((body, frozenset(sel.spheres), frozenset(sel.corners), frozenset(sel.edges)))
    return tuple(out)


@dataclass(eq=False)
class KnotType:
    """One knot's terms as an SX Function ``(z, p) -> (g, weighted cost)`` and what labels and bounds
    its rows (``problem``: the single-knot StageProblem it was built from)."""

    name: str
    problem: StageProblem
    terms: list
    points: list
    fn: ca.Function = None
    term_fn: ca.Function = None
    jit: bool = False  # the functions the NLP maps over the knots as compiled C (motion.jit)

    def __post_init__(self):
        P = self.problem
        z, p, g, c = P.x, P.p, P.g, P.f
        self.fn = ca.Function(self.name, [z, p], [g, c], ["z", "p"], ["g", "f"])
        self.g_fn = self._compiled(ca.Function(f"{self.name}_g", [z, p], [g]))
        self.f_fn = self._compiled(ca.Function(f"{self.name}_f", [z, p], [c]))
        self._derivs = None

    def _compiled(self, fn: ca.Function) -> ca.Function:
        if not self.jit:
            return fn
        from toolbox.solve.registry import compiled_function

        return compiled_function(fn, "motion.jit")

    def _derivatives(self):
        """(z, p) -> (g, dg/dz); (z, p, lam_f, lam_g) -> the Hessian of lam_f cost + lam_g' g;
        (z, p) -> (cost, d cost/dz): generated once per knot type, on first use."""
        if self._derivs is None:
            P = self.problem
            z, p, g, c = P.x, P.p, P.g, P.f
            jac = ca.Function(f"{self.name}_jac", [z, p], [g, ca.jacobian(g, z)])
            grad = ca.Function(f"{self.name}_grad", [z, p], [c, ca.gradient(c, z)])
            lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
            H = ca.hessian(lam_f * c + ca.dot(lam_g, g), z)[0]
            hess = ca.Function(f"{self.name}_hess", [z, p, lam_f, lam_g], [H])
            self._derivs = tuple(self._compiled(f) for f in (jac, hess, grad))
        return self._derivs

    @property
    def jac_fn(self) -> ca.Function:
        return self._derivatives()[0]

    @property
    def grad_fn(self) -> ca.Function:
        return self._derivatives()[2]

    @property
    def hess_fn(self) -> ca.Function:
        return self._derivatives()[1]

    @property
    def ng(self) -> int:
        return int(self.problem.g.numel())

    def terms_function(self) -> ca.Function:
        if self.term_fn is None:
            self.term_fn = self.problem.term_function()
        return self.term_fn


@dataclass(eq=False)
class SegmentNLP:
    """An assembled NLP: the casadi dict, its derivative functions (nlpsol options ``grad_f``,
    ``jac_g``, ``hess_lag``), constraint bounds, and the variables' map to the knot matrix Z:
    variable i = Z[ia[i]] - Z[ib[i]] (ib -1: Z[ia[i]]), ``primary`` the ones carrying bounds;
    ``stages``: (nx, nu, ng) per stage for fatrop."""

    nlp: dict
    derivatives: dict
    lbg: np.ndarray
    ubg: np.ndarray
    nw: int
    ia: np.ndarray
    ib: np.ndarray
    primary: np.ndarray
    stages: tuple | None = None

    def x_of(self, Zflat: np.ndarray) -> np.ndarray:
        Zflat = np.asarray(Zflat, float)
        return Zflat[self.ia] - np.where(self.ib >= 0, Zflat[np.maximum(self.ib, 0)], 0.0)

    def bounds_of(self, lo: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lbx, ubx = np.full(self.nw, -np.inf), np.full(self.nw, np.inf)
        lbx[self.primary], ubx[self.primary] = lo[self.ia[self.primary]], up[self.ia[self.primary]]
        return lbx, ubx

    def z_of(self, x: np.ndarray, nz_total: int) -> np.ndarray:
        Z = np.zeros(nz_total)
        Z[self.ia[self.primary]] = np.asarray(x, float)[self.primary]
        return Z


class MappedSegment:
    """The knot types, clearance functions and the MX NLP of one segment (see the module docstring).

    ``seg``: the :class:`~toolbox.motion.problem.SegmentProblem` whose spec, structure, rows and
    settings it uses."""

    def __init__(self, seg, rows):
        self.seg = seg
        b, robot, spec, n = seg.builder, seg.robot, seg.spec, seg.n
        extra = [pair[0] for pair in (spec.lift, spec.arrive) if pair is not None]

        cache = _CACHE.setdefault(b, {})
        frozen = _freeze_rows(rows)
        jit = bool(getattr(seg.settings, "jit", False))  # MotionSettings refuses it with fatrop

        def make(name, touching, arrive):
            key = (name, seg.structure, tuple(extra), frozen, arrive, jit, seg.swing_links,
                   tuple(sorted((body, frozenset(v)) for body, v in (touching or {}).items())))
            if key not in cache:
                cache[key] = build(name, touching, arrive)
                while len(cache) > _CACHE_SIZE:
                    cache.pop(next(iter(cache)))
            return cache[key]

        def build(name, touching, arrive):
            P = StageProblem(name)
            knot = b.knot(P, seg.structure, "", extra)
            from toolbox.nlp.stage import knot_terms

            terms = knot_terms(robot, seg.structure, b.geometry, touching, rows, spec.arrive[0] if arrive else None,
                               seg.swing_links)
            for t in terms:
                t.build(knot)
            return KnotType(name, P, terms, knot.points, jit=jit)

        regular = make("knot", None, False)
        self.points = regular.points
        self.nq, self.nf = robot.model.nq, 3 * len(regular.points)
        self.nz = self.nq + self.nf
        self.types = [regular]
        self.first = regular
        if 0 in seg.touching:
            self.first = make("knot_first", seg.touching[0], False)
        self.last = regular
        if spec.arrive is not None:
            self.last = make("knot_last", seg.touching.get(n - 1), True)
            self.types.append(self.last)
        if self.first is not regular:
            self.types.append(self.first)
        self.knots = {kt.name: [] for kt in self.types}
        for k in range(n):
            self.knots[self.type_of(k).name].append(k)
        # lift-off / approach rows: functions of one knot's q
        self.coupling = coupling_terms(self.points, b.weight)
        self.clearance = []
        m_lift, m_approach = seg.clearance_knots
        terms = []
        if spec.lift is not None and n >= 3:
            terms.append(LiftOff(robot.contact_site(spec.lift[0]), spec.lift[1], m_lift))
        if spec.arrive is not None and n >= 3:
            terms.append(Approach(robot.contact_site(spec.arrive[0]), spec.arrive[1], m_approach))
        for t in terms:
            P = StageProblem(t.name.replace(".", "_"))
            kn = b.knot(P, seg.structure, "", extra)
            t.build([kn] * (t.k + 1))
            fn = ca.Function(P.name, [kn.q, P.p], [P.g])
            self.clearance.append((t, P, fn))
        self._nlp = {}

    def type_of(self, k: int) -> KnotType:
        if k == 0:
            return self.first
        if k == self.seg.n - 1:
            return self.last
        return self.types[0]

    # ------------------------------------------------------------------ parameters
    def knot_parameters(self, inputs_of) -> dict:
        """{knot type name: (np, knots) matrix}: every knot's parameter column, ``inputs_of(k)`` its
        StageInputs."""
        out = {}
        for kt in self._all_types():
            cols = [kt.problem.pack_parameters(bind_terms(kt.terms, inputs_of(k))) for k in self.knots[kt.name]]
            out[kt.name] = np.array(cols).T if cols else np.zeros((kt.problem.np, 0))
        return out

    def clearance_parameters(self, cv: dict) -> list[np.ndarray]:
        return [P.pack_parameters(t.bind(cv)) for t, P, _ in self.clearance]

    def _all_types(self):
        return list(dict.fromkeys([self.types[0], self.first, self.last]))

    # ------------------------------------------------------------------ the NLP
    def nlp(self, shape: str, include_first: bool) -> "SegmentNLP":
        """The segment's NLP in ``shape`` "ipopt" (x = vec(Z), knot by knot) or "fatrop" (the stage
        variables of the module docstring), with its derivative functions assembled from the knot
        types' (so nlpsol generates none over the whole graph)."""
        key = (shape, include_first)
        if key not in self._nlp:
            self._nlp[key] = self._build(shape, include_first)
        return self._nlp[key]

    def _layout(self, shape):
        """(nw, ia, ib, primary, stage dims): variable i of the NLP is Z[ia[i]] - Z[ib[i]] (ib -1:
        Z[ia[i]]), Z flat column-major; ``primary``: the variables that are a knot's q or f (they
        carry the knot's bounds)."""
        n, nq, nf, nz = self.seg.n, self.nq, self.nf, self.nz
        if shape == "ipopt":
            ia = np.arange(nz * n)
            return nz * n, ia, np.full(nz * n, -1), np.ones(nz * n, bool), None
        ia, ib, prim = [], [], []

        def add(a, b, pr):
            ia.extend(a)
            ib.extend(b)
            prim.extend([pr] * len(a))
        for k in range(n):
            q = list(range(k * nz, k * nz + nq))
            f = list(range(k * nz + nq, (k + 1) * nz))
            add(q, [-1] * nq, True)                                   # s_k: q_k
            if k > 0:
                add(q, [i - nz for i in q], False)                     # dq_k-1 = q_k - q_k-1
                add([i - nz for i in f], [-1] * nf, False)             # f~_k-1
            if k < n - 1:
                add([i + nz for i in q], q, False)                     # u_k: dq_k = q_k+1 - q_k
            add(f, [-1] * nf, True)                                    # f~_k
        nx = [nq] + [2 * nq + nf] * (n - 1)
        nu = [nq + nf] * (n - 1) + [nf]
        return len(ia), np.array(ia), np.array(ib), np.array(prim), (nx, nu)

    def _build(self, shape: str, include_first: bool) -> "SegmentNLP":
        nw, ia, ib, prim, dims = self._layout(shape)
        A = _Assembly(self, shape, nw, ia, ib, prim)
        pmat = {}
        for kt in self._all_types():
            pmat[kt.name] = ca.MX.sym(f"p_{kt.name}", kt.problem.np, len(self.knots[kt.name]))
            A.ps.append(ca.vec(pmat[kt.name]))
        pcs = []
        for t, P, fn in self.clearance:
            pcs.append(ca.MX.sym(f"p_{P.name}", P.np))
            A.ps.append(pcs[-1])
        specs = [spec for term in self.coupling for spec in term.parameters()]
        wts = ca.MX.sym("coupling", sum(spec.size for spec in specs))  # the coupling terms' parameters, by name
        A.ps.append(wts)
        for kt in self._all_types():
            A.add_knots(kt, [k for k in self.knots[kt.name] if include_first or k > 0], pmat[kt.name])
        for (t, P, fn), pc in zip(self.clearance, pcs):
            A.add_clearance(t, P, fn, pc, self._clear_fn(t, P, fn))
        self._add_coupling(A, shape, dims, specs, wts)
        return A.finish(dims)

    def _add_coupling(self, A: "_Assembly", shape: str, dims, specs, wts) -> None:
        """The coupling terms (:mod:`toolbox.motion.terms`): their costs and step-limit rows from the
        differences between knots the shape has (Ipopt: every interval of the knot matrix at once;
        fatrop: each stage's controls), and fatrop's gap-closing rows. All are linear or quadratic
        in x: one SX function of x and the coupling parameters each."""
        n, nq, nw = self.seg.n, self.nq, A.nw
        xs = ca.SX.sym("x", nw)
        ws = ca.SX.sym("w", wts.numel())
        par, off = {}, 0
        for spec in specs:
            par[spec.name] = ws[off:off + spec.size]
            off += spec.size
        costs = [t for t in self.coupling if isinstance(t, CouplingCost)]
        steps = next(t for t in self.coupling if isinstance(t, StepLimits))
        limits = tuple(par[s.name] for s in steps.parameters())
        Zs = ca.SX(self.nz * n, 1)
        Zs[np.nonzero(A.zpos >= 0)[0].tolist()] = xs[A.zpos[A.zpos >= 0].tolist()]
        Zs = ca.reshape(Zs, self.nz, n)
        cpl = 0
        if shape == "ipopt":
            d = matrix_differences(Zs[:nq, :], Zs[nq:, :])
            for t in costs:
                v = t.value(d)
                if v is not None:
                    cpl += par[t.w.name] * v
            for i in range(n - 1):
                A.add_linear(steps.rows(d.dq[:, i], d.df[:, i], limits), (i, 3), -1.0, 1.0)
        else:
            nx, nu = dims
            o, S, U = 0, [], []
            for k in range(n):
                S.append(xs[o:o + nx[k]])
                U.append(xs[o + nx[k]:o + nx[k] + nu[k]])
                o += nx[k] + nu[k]
            for k in range(n):
                fk = U[k][nq:] if k < n - 1 else U[k]
                dq = U[k][:nq] if k < n - 1 else None
                d = Differences(dq, dq - S[k][nq:2 * nq] if dq is not None and k >= 1 else None,
                                fk - S[k][2 * nq:] if k >= 1 else None)
                if dq is not None:
                    A.add_linear(S[k + 1] - ca.vertcat(S[k][:nq] + dq, dq, fk), (k, 0), 0.0, 0.0)
                    A.add_linear(steps.rows(dq, None, limits), (k, 3), -1.0, 1.0)
                for t in costs:
                    v = t.value(d)
                    if v is not None:
                        cpl += par[t.w.name] * v
                if d.df is not None:
                    A.add_linear(steps.rows(None, d.df, limits), (k, 3), -1.0, 1.0)
        A.add_coupling(xs, ws, cpl, wts)

    def _clear_fn(self, t, P, fn):
        key = ("clear", t.name)
        if key not in self._nlp:
            q, pc = fn.sx_in(0), fn.sx_in(1)
            g = fn(q, pc)
            lam = ca.SX.sym("lam", g.numel())
            self._nlp[key] = {"jac": ca.Function(f"{P.name}_jac", [q, pc], [g, ca.jacobian(g, q)]),
                              "hess": ca.Function(f"{P.name}_hess", [q, pc, lam], [ca.hessian(ca.dot(lam, g), q)[0]])}
        return self._nlp[key]

    def coupling_parameters(self) -> list:
        """The coupling terms' parameters, in the order of the NLP's last parameter block."""
        return [spec for term in self.coupling for spec in term.parameters()]

    def pack_p(self, knot_p: dict, clear_p: list, coupling: dict) -> np.ndarray:
        """The NLP's parameter vector: every knot type's columns, the clearance terms', then the
        coupling terms' (``coupling``: value by parameter name, :meth:`coupling_parameters`)."""
        parts = [np.asarray(knot_p[kt.name], float).ravel(order="F") for kt in self._all_types()]
        tail = [np.asarray(coupling[spec.name], float).ravel() for spec in self.coupling_parameters()]
        return np.concatenate(parts + [np.asarray(v, float).ravel() for v in clear_p] + tail)

    # ------------------------------------------------------------------ after a solve
    def evaluate(self, Z: np.ndarray, knot_p: dict, clear_p: list, coupling: dict | None = None) -> tuple[dict, dict]:
        """Worst violation of every constraint at every knot (names as the SX problem's: ``name@kK``)
        and the worst row's label of the violated ones."""
        viol, rows = {}, {}
        for kt in self._all_types():
            fn = kt.terms_function()
            for c, k in enumerate(self.knots[kt.name]):
                _, v, r = kt.problem.evaluate(Z[:, k], knot_p[kt.name][:, c], fn)
                for name, val in v.items():
                    if name.startswith("bounds:"):
                        continue
                    viol[f"{name}@k{k}"] = val
                    if name in r:
                        rows[f"{name}@k{k}"] = r[name].replace(name, f"{name}@k{k}", 1)
        for (t, P, fn), pc in zip(self.clearance, clear_p):
            g = np.array(fn(Z[:self.nq, t.k], pc)).ravel()
            c = P.constraints[t.name]
            v = c.violation(g)
            viol[f"{t.name}@k{t.k}"] = float(v.max(initial=0.0))
            if v.max(initial=0.0) > 0:
                rows[f"{t.name}@k{t.k}"] = c.row_label(int(np.argmax(v))).replace(t.name, f"{t.name}@k{t.k}", 1)
        if coupling is not None and self.seg.n > 1:
            steps = next(t for t in self.coupling if isinstance(t, StepLimits))
            v = np.maximum(np.abs(steps.reference(Z[:self.nq], Z[self.nq:], coupling)) - 1.0, 0.0)
            for i in range(self.seg.n - 1):
                viol[f"step_limits@k{i}"] = float(v[:, i].max(initial=0.0))
                if v[:, i].max(initial=0.0) > 0:
                    rows[f"step_limits@k{i}"] = f"step_limits@k{i}[{int(np.argmax(v[:, i]))}]"
        return viol, rows


class _Assembly:
    """The blocks of one segment NLP being assembled (:meth:`MappedSegment._build`): constraint rows
    with their bounds and stage tags, the objective and its gradient, the Jacobian's row blocks and
    the Hessian's contributions, all in the knot matrix' coordinates z and mapped to x at the end."""

    def __init__(self, seg: "MappedSegment", shape: str, nw: int, ia, ib, prim):
        self.seg, self.shape, self.nw = seg, shape, nw
        self.seg_ia, self.seg_ib, self.seg_prim = ia, ib, prim
        self.n, self.nz = seg.seg.n, seg.nz
        self.NZ = self.nz * self.n
        self.identity = shape == "ipopt"
        # position in x of every knot's z = (q, f~)
        self.zpos = np.full(self.NZ, -1)
        for i in np.nonzero(prim)[0]:
            self.zpos[ia[i]] = i
        self.X = ca.MX.sym("x", nw)
        self.lam_f = ca.MX.sym("lam_f")
        self.ps = []
        self.blocks = []  # (lbg, ubg, tag per row) in block order; tag: (stage, order)
        self.G, self.Gj, self.J, self.F, self.Fg, self.grads, self.lam_users = [], [], [], 0, 0, [], []
        self.row = 0
        self.lin, self.lin_tags, self.lin_lb, self.lin_ub = [], [], [], []
        self.Ez = ca.DM(ca.Sparsity.triplet(self.NZ, nw, list(range(self.NZ)), [int(i) for i in self.zpos]), 1.0)

    def take(self, i0, i1):
        """The x entries of z[i0:i1]."""
        return self.X[i0:i1] if self.identity else self.X[[int(i) for i in self.zpos[i0:i1]]]

    def cols(self, M, c0):
        return ca.horzcat(ca.MX(M.size1(), c0), M, ca.MX(M.size1(), self.NZ - c0 - M.size2()))

    def diag(self, M, c0):
        NZ = self.NZ
        return ca.diagcat(ca.MX(c0, c0), M, ca.MX(NZ - c0 - M.size1(), NZ - c0 - M.size1()))

    def add_knots(self, kt: KnotType, ks: list[int], pmat) -> None:
        """Knot type ``kt`` mapped over its knots ``ks`` (``pmat``: its parameter columns, all knots)."""
        if not ks:
            return
        nz = self.nz
        m, ng = len(ks), kt.ng
        c0 = self.seg.knots[kt.name].index(ks[0])
        Pk = pmat[:, c0:c0 + m]
        E = ks[0] * nz
        Zk = ca.reshape(self.take(ks[0] * nz, (ks[-1] + 1) * nz), nz, m)
        mapped = (lambda fn: fn if m == 1 else fn.map(m))
        self.G.append(ca.vec(mapped(kt.g_fn)(Zk, Pk)))
        self.F += ca.sum2(mapped(kt.f_fn)(Zk, Pk))
        g, Jh = mapped(kt.jac_fn)(Zk, Pk)
        self.Gj.append(ca.vec(g))
        self.J.append(self.cols(ca.diagcat(*ca.horzsplit(Jh, nz)) if m > 1 else Jh, E))
        c, gc = mapped(kt.grad_fn)(Zk, Pk)
        self.Fg += ca.sum2(c)
        self.grads.append(ca.vertcat(ca.MX(E, 1), ca.vec(gc), ca.MX(self.NZ - E - nz * m, 1)))
        self.lam_users.append(("knots", kt, ks, Pk, Zk, E, self.row))
        tags = [(k, 1) for k in ks for _ in range(ng)]
        self.blocks.append((np.tile(kt.problem.lbg, m), np.tile(kt.problem.ubg, m), tags))
        self.row += ng * m

    def add_clearance(self, t, P, fn, pc, fns: dict) -> None:
        """A lift-off / approach term's rows at its knot (``fns``: its jac and hess functions)."""
        E = t.k * self.nz
        q = self.take(E, E + self.seg.nq)
        g, Jq = fns["jac"](q, pc)
        self.G.append(fn(q, pc))
        self.Gj.append(g)
        self.J.append(self.cols(Jq, E))
        self.lam_users.append(("clear", fns, P, pc, q, E, self.row))
        self.blocks.append((P.lbg, P.ubg, [(t.k, 2)] * int(P.lbg.size)))
        self.row += int(P.lbg.size)

    def add_linear(self, g, tag, lb, ub) -> None:
        """Rows linear in x (step limits, gap closing) with bounds ``lb`` / ``ub`` and their stage tag."""
        self.lin.append(g)
        self.lin_tags.extend([tag] * g.numel())
        self.lin_lb.append(np.full(g.numel(), lb))
        self.lin_ub.append(np.full(g.numel(), ub))

    def add_coupling(self, xs, ws, cpl, wts) -> None:
        """The coupling cost ``cpl`` (an SX function of x ``xs`` and the coupling parameters ``ws``;
        quadratic: its Hessian is constant) and the linear rows collected so far."""
        X = self.X
        hc, gcpl = ca.hessian(cpl, xs)
        c, gc = ca.Function("coupling_grad", [xs, ws], [cpl, gcpl])(X, wts)
        self.F += ca.Function("coupling", [xs, ws], [cpl])(X, wts)
        self.Fg += c
        self.hcm = ca.Function("coupling_hess", [ws], [hc])(wts)
        self.J = [ca.vertcat(*self.J)] if self.identity else [ca.mtimes(ca.vertcat(*self.J), self.Ez)]
        grad_z = sum(self.grads[1:], self.grads[0])
        self.grad_f = (grad_z if self.identity else ca.mtimes(self.Ez.T, grad_z)) + gc
        if self.lin:  # gap closing (fatrop), step limits: linear in x
            lin = ca.vertcat(*self.lin)
            g, Jg = ca.Function("linear", [xs, ws], [lin, ca.jacobian(lin, xs)])(X, wts)
            self.G.append(g)
            self.Gj.append(g)
            self.J.append(Jg)
            self.blocks.append((np.concatenate(self.lin_lb), np.concatenate(self.lin_ub), self.lin_tags))

    def _hessian(self, lam_b):
        """The Hessian of the Lagrangian in x: the knot types' mapped blocks, the clearance terms'
        blocks and the coupling cost's constant one."""
        nz, lam_f = self.nz, self.lam_f
        Hz = ca.MX(self.NZ, self.NZ)
        for u in self.lam_users:
            if u[0] == "knots":
                _, kt, ks, Pk, Zk, E, r0 = u
                m = len(ks)
                lk = ca.reshape(lam_b[r0:r0 + kt.ng * m], kt.ng, m)
                fh = kt.hess_fn if m == 1 else kt.hess_fn.map(m)
                Hh = fh(Zk, Pk, ca.repmat(lam_f, 1, m), lk)
                BD = ca.diagcat(*ca.horzsplit(Hh, nz)) if m > 1 else Hh
                Hz += self.diag(BD, E)
            else:
                _, fns, P, pc, q, E, r0 = u
                Hq = fns["hess"](q, pc, lam_b[r0:r0 + int(P.lbg.size)])
                Hz += self.diag(Hq, E)
        return self.hcm * lam_f + (Hz if self.identity else ca.mtimes([self.Ez.T, Hz, self.Ez]))

    def finish(self, dims) -> "SegmentNLP":
        """The NLP: rows in fatrop's order for that shape (stage by stage, gap closing first), the
        derivative functions nlpsol takes (Ipopt: grad_f, jac_g, hess_lag; fatrop: its own forms)."""
        X, lam_f, n = self.X, self.lam_f, self.n
        identity = self.identity
        lbg = np.concatenate([b[0] for b in self.blocks])
        ubg = np.concatenate([b[1] for b in self.blocks])
        tags = [t for b in self.blocks for t in b[2]]
        perm = np.arange(len(tags))
        if not identity:
            perm = np.array(sorted(range(len(tags)), key=lambda i: (tags[i], i)))
        Gb, Gjb, Jb = ca.vertcat(*self.G), ca.vertcat(*self.Gj), ca.vertcat(*self.J)
        g_all = Gb if identity else Gb[perm.tolist()]
        gj_all = Gjb if identity else Gjb[perm.tolist()]
        J_all = Jb if identity else Jb[perm.tolist(), :]
        lam_g = ca.MX.sym("lam_g", len(tags))
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.size)
        H = self._hessian(lam_g if identity else lam_g[inv.tolist()])
        p_all = ca.vertcat(*self.ps)
        nlp = {"x": X, "p": p_all, "f": self.F, "g": g_all}
        jac_g = ca.Function("jac_g", [X, p_all], [gj_all, J_all])
        if identity:
            derivs = {"grad_f": ca.Function("grad_f", [X, p_all], [self.Fg, self.grad_f]), "jac_g": jac_g,
                      "hess_lag": ca.Function("hess_lag", [X, p_all, lam_f, lam_g], [ca.triu(H)])}
        else:
            grad_l = lam_f * self.grad_f + ca.mtimes(J_all.T, lam_g)
            derivs = {"grad_f": ca.Function("grad_f", [X, p_all], [self.grad_f]), "jac_g": jac_g,
                      "hess_lag": ca.Function("hess_lag", [X, p_all, lam_f, lam_g], [grad_l, H])}
        stages = None
        if dims is not None:
            ng = [sum(1 for t in tags if t[0] == k and t[1] > 0) for k in range(n)]
            stages = (dims[0], dims[1], ng)
        return SegmentNLP(nlp, derivs, lbg[perm], ubg[perm], self.nw, self.seg_ia, self.seg_ib, self.seg_prim, stages)
