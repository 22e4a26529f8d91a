"""A segment's NLP built per knot type: derivatives generated once per type, not for all N knots.

Every knot's constraints and costs (the same terms as the stance, :func:`toolbox.nlp.stage.constraint_terms`
plus Posture and ForceRegularisation) become one SX Function ``knot(z, p) -> (g, cost)`` of that knot's
variables ``z = (q, f~)`` and its parameter column ``p``; the segment's NLP is an MX graph that applies it
with ``Function.map`` over the knots that share it. The knot types: the regular knots; the first (a
leaving limb may touch its surface: other collision rows); the last when a contact arrives (other
collision rows and the arriving contact's terms). The lift-off and approach rows are small functions of
one knot's q; the smoothness and force-rate costs are MX expressions of the knot matrix. Mathematically
the NLP is the one :class:`toolbox.motion.problem.SegmentProblemSX` builds: the same rows, bounds and costs,
except the first knot's rows and costs when all its variables are fixed by bounds (they are constants
then; they are still evaluated after the solve, so the reported violation covers them).

Variables are ordered knot by knot, ``x = (z_0, z_1, ..., z_N-1)``.

With ``solver="fatrop"`` the same NLP is posed in the optimal-control shape fatrop needs
(:meth:`MappedSegment.fatrop_nlp`): stage k has the state ``s_k = (q_k, dq_k-1, f~_k-1)`` (stage 0: ``q_0``)
and the control ``u_k = (dq_k, f~_k)`` (the last stage: ``f~_N-1``), the gap-closing constraints
``s_k+1 = (q_k + dq_k, dq_k, f~_k)``, and every stage's constraints and costs depend on ``(s_k, u_k)``
alone (velocity ``||dq_k||^2``, acceleration ``||dq_k - dq_k-1||^2``, force rate ``||f~_k - f~_k-1||^2``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..nlp import constraints as C
from ..nlp import costs
from ..nlp.problem import StageProblem
from ..nlp.stage import bind_terms, constraint_terms
from .terms import Approach, LiftOff

__all__ = ["KnotType", "MappedSegment"]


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
    knots: list = field(default_factory=list)  # the segment's knots of this type

    def __post_init__(self):
        P = self.problem
        self.fn = ca.Function(self.name, [P.x, P.p], [P.g, P.f], ["z", "p"], ["g", "f"])

    @property
    def ng(self) -> int:
        return int(self.problem.g.numel())

    def terms_function(self) -> ca.Function:
        if self.term_fn is None:
            self.term_fn = self.problem.term_function()
        return self.term_fn


class MappedSegment:
    """The knot types, clearance functions and the MX NLP of one segment (see the module docstring).

    ``seg``: the :class:`~toolbox.motion.problem.SegmentProblem` whose spec, structure, rows and
    settings it uses."""

    def __init__(self, seg, rows):
        self.seg = seg
        b, robot, spec, n = seg.builder, seg.robot, seg.spec, seg.n
        extra = [pair[0] for pair in (spec.lift, spec.arrive) if pair is not None]

        def make(name, touching, arrive):
            P = StageProblem(name)
            knot = b.knot(P, seg.structure, "", extra)
            terms = constraint_terms(robot, seg.structure, b.geometry, touching, rows)
            terms += [costs.Posture(robot.model.nq), costs.ForceRegularisation()]
            if arrive:
                site = robot.contact_site(spec.arrive[0])
                terms += [C.OnSurface(site), C.Held(site)] + ([C.HeldYaw(site), C.Flat(site), C.Upright(site)]
                                                               if site.kind == "surface" else [])
            for t in terms:
                t.build(knot)
            return KnotType(name, P, terms, knot.points), knot

        regular, knot = make("knot", None, False)
        self.points = knot.points
        self.nq, self.nf = robot.model.nq, 3 * len(knot.points)
        self.nz = self.nq + self.nf
        self.types = [regular]
        self.first = regular
        if 0 in seg.touching:
            self.first = make("knot_first", seg.touching[0], False)[0]
        self.last = regular
        if spec.arrive is not None:
            self.last = make("knot_last", seg.touching.get(n - 1), True)[0]
            self.types.append(self.last)
        if self.first is not regular:
            self.types.append(self.first)
        for k in range(n):
            self.type_of(k).knots.append(k)
        # lift-off / approach rows: functions of one knot's q
        self.clearance = []
        m = seg.clearance_knot
        terms = []
        if spec.lift is not None and n >= 3:
            terms.append(LiftOff(robot.contact_site(spec.lift[0]), spec.lift[1], m))
        if spec.arrive is not None and n >= 3:
            terms.append(Approach(robot.contact_site(spec.arrive[0]), spec.arrive[1], n - 1 - m))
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
            cols = [kt.problem.pack_parameters(bind_terms(kt.terms, inputs_of(k))) for k in kt.knots]
            out[kt.name] = np.array(cols).T if cols else np.zeros((kt.problem.np, 0))
        return out

    def clearance_parameters(self, cv: dict) -> list[np.ndarray]:
        return [P.pack_parameters(t.bind(cv)) for t, P, _ in self.clearance]

    def _all_types(self):
        return list(dict.fromkeys([self.types[0], self.first, self.last]))

    # ------------------------------------------------------------------ the NLP
    def nlp(self, include_first: bool):
        """(nlp dict, lbg, ubg, row labels): the MX NLP with x = (z_0, ..., z_N-1) and p = (every knot
        type's parameter matrix, the clearance parameters, w_velocity, w_acceleration, w_force_rate)."""
        if include_first in self._nlp:
            return self._nlp[include_first]
        n, nz, nq = self.seg.n, self.nz, self.nq
        x = ca.MX.sym("x", nz * n)
        Z = ca.reshape(x, nz, n)
        Q, F = Z[:nq, :], Z[nq:, :]
        ps, gs, lbg, ubg, labels = [], [], [], [], []
        f = 0
        pmat = {}
        for kt in self._all_types():
            pmat[kt.name] = ca.MX.sym(f"p_{kt.name}", kt.problem.np, len(kt.knots))
            ps.append(ca.vec(pmat[kt.name]))
        for kt in self._all_types():
            ks = [k for k in kt.knots if include_first or k > 0]
            cols = [kt.knots.index(k) for k in ks]
            if not ks:
                continue
            zk = ca.horzcat(*[Z[:, k] for k in ks]) if ks != list(range(ks[0], ks[-1] + 1)) else Z[:, ks[0]:ks[-1] + 1]
            pk = pmat[kt.name] if len(cols) == len(kt.knots) else ca.horzcat(*[pmat[kt.name][:, c] for c in cols])
            fn = kt.fn if len(ks) == 1 else kt.fn.map(len(ks))
            g, c = fn(zk, pk)
            gs.append(ca.vec(g))
            f += ca.sum2(c)
            lo, up = kt.problem.lbg, kt.problem.ubg
            lbg += [lo] * len(ks)
            ubg += [up] * len(ks)
            labels += [(kt, k) for k in ks]
        for t, P, fn in self.clearance:
            pc = ca.MX.sym(f"p_{P.name}", P.np)
            ps.append(pc)
            gs.append(fn(Q[:, t.k], pc))
            lbg.append(P.lbg)
            ubg.append(P.ubg)
            labels.append((t, P))
        w = ca.MX.sym("w", 3)
        ps.append(w)
        dQ = Q[:, 1:] - Q[:, :-1]
        f += w[0] * ca.sumsqr(dQ)
        if n >= 3:
            f += w[1] * ca.sumsqr(dQ[:, 1:] - dQ[:, :-1])
        f += w[2] * ca.sumsqr(F[:, 1:] - F[:, :-1])
        out = ({"x": x, "p": ca.vertcat(*ps), "f": f, "g": ca.vertcat(*gs)}, np.concatenate(lbg), np.concatenate(ubg),
               labels)
        self._nlp[include_first] = out
        return out

    def pack_p(self, knot_p: dict, clear_p: list, weights) -> np.ndarray:
        parts = [np.asarray(knot_p[kt.name], float).ravel(order="F") for kt in self._all_types()]
        return np.concatenate(parts + [np.asarray(v, float).ravel() for v in clear_p] + [np.asarray(weights, float)])

    # ------------------------------------------------------------------ after a solve
    def evaluate(self, Z: np.ndarray, knot_p: dict, clear_p: list) -> tuple[dict, dict]:
        """Worst violation of every constraint at every knot (names as the SX problem's: ``name@kK``)
        and the worst row's label of the violated ones."""
        viol, rows = {}, {}
        for kt in self._all_types():
            fn = kt.terms_function()
            for c, k in enumerate(kt.knots):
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
        return viol, rows

    # ------------------------------------------------------------------ fatrop's shape
    def fatrop_nlp(self, include_first: bool):
        """The NLP in the optimal-control shape (module docstring): (nlp dict, lbg, ubg, equality flags,
        (nx, nu, ng) per stage, Functions from the stage variables w to vec(Z) and back, the index in vec(Z) of
        every stage variable or -1)."""
        key = ("fatrop", include_first)
        if key in self._nlp:
            return self._nlp[key]
        n, nq, nf, nz = self.seg.n, self.nq, self.nf, self.nz
        _, _, _, _ = self.nlp(include_first)  # same p layout
        pmat, ps = {}, []
        for kt in self._all_types():
            pmat[kt.name] = ca.MX.sym(f"p_{kt.name}", kt.problem.np, len(kt.knots))
            ps.append(ca.vec(pmat[kt.name]))
        pcs = []
        for t, P, fn in self.clearance:
            pcs.append(ca.MX.sym(f"p_{P.name}", P.np))
            ps.append(pcs[-1])
        w = ca.MX.sym("w", 3)
        ps.append(w)
        nx = [nq] + [2 * nq + nf] * (n - 1)
        nu = [nq + nf] * (n - 1) + [nf]
        ws, S, U = [], [], []
        for k in range(n):
            S.append(ca.MX.sym(f"s{k}", nx[k]))
            U.append(ca.MX.sym(f"u{k}", nu[k]))
            ws += [S[-1], U[-1]]
        gs, lbg, ubg, eq, ng = [], [], [], [], []
        f = 0
        clear_at = {}
        for (t, P, fn), pc in zip(self.clearance, pcs):
            clear_at.setdefault(t.k, []).append((t, P, fn, pc))
        for k in range(n):
            q = S[k][:nq]
            dq = U[k][:nq] if k < n - 1 else None
            fk = U[k][nq:] if k < n - 1 else U[k]
            if k < n - 1:  # gap closing first
                gs.append(S[k + 1] - ca.vertcat(q + dq, dq, fk))
                lbg.append(np.zeros(nx[k + 1]))
                ubg.append(np.zeros(nx[k + 1]))
                eq += [True] * nx[k + 1]
            rows_k = 0
            kt = self.type_of(k)
            if k > 0 or include_first:
                g, c = kt.fn(ca.vertcat(q, fk), pmat[kt.name][:, kt.knots.index(k)])
                gs.append(g)
                lbg.append(kt.problem.lbg)
                ubg.append(kt.problem.ubg)
                eq += list(kt.problem.lbg == kt.problem.ubg)
                rows_k += kt.ng
                f += c
            for t, P, fn, pc in clear_at.get(k, []):
                gs.append(fn(q, pc))
                lbg.append(P.lbg)
                ubg.append(P.ubg)
                eq += list(P.lbg == P.ubg)
                rows_k += int(P.lbg.size)
            if k < n - 1:
                f += w[0] * ca.sumsqr(dq)
            if k >= 1 and k < n - 1:
                f += w[1] * ca.sumsqr(dq - S[k][nq:2 * nq])
            if k >= 1:
                f += w[2] * ca.sumsqr(fk - S[k][2 * nq:])
            ng.append(rows_k)
        wv = ca.vertcat(*ws)
        # where each stage variable sits in the knot matrix Z (flat, column-major), -1: a difference
        zidx = []
        for k in range(n):
            qk, fk = list(range(k * nz, k * nz + nq)), list(range(k * nz + nq, (k + 1) * nz))
            zidx += qk + ([-1] * (nq + nf) if k > 0 else [])
            zidx += ([-1] * nq + fk) if k < n - 1 else fk
        zidx = np.array(zidx)
        # Z (knot matrix) from the stage variables, and the stage variables from Z
        Zs = ca.horzcat(*[ca.vertcat(S[k][:nq], U[k][nq:] if k < n - 1 else U[k]) for k in range(n)])
        z_of_w = ca.Function("z_of_w", [wv], [ca.vec(Zs)])
        x = ca.MX.sym("x", nz * n)
        Z = ca.reshape(x, nz, n)
        wparts = []
        for k in range(n):
            if k == 0:
                wparts.append(Z[:nq, 0])
            else:
                wparts += [Z[:nq, k], Z[:nq, k] - Z[:nq, k - 1], Z[nq:, k - 1]]
            wparts.append(ca.vertcat(Z[:nq, k + 1] - Z[:nq, k], Z[nq:, k]) if k < n - 1 else Z[nq:, k])
        w_of_z = ca.Function("w_of_z", [x], [ca.vertcat(*wparts)])
        out = ({"x": wv, "p": ca.vertcat(*ps), "f": f, "g": ca.vertcat(*gs)}, np.concatenate(lbg), np.concatenate(ubg),
               eq, (nx, nu, ng), z_of_w, w_of_z, zidx)
        self._nlp[key] = out
        return out
