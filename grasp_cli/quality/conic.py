"""σ_min with the true friction cones (``edges: exact``): a second-order cone program (Clarabel).

A contact i with exact friction carries the force ``f_U,i (a_i n_i + μ_i u_i o_i + μ_i v_i t_i)``
with ``‖(u_i, v_i)‖ ≤ a_i`` (Coulomb's cone, not a pyramid), and a soft one also the moment
``f_U,i γ_i s_i n_i`` with ``|s_i| ≤ a_i`` (tangential force and torsion each limited by the full
normal force: the decoupled soft-finger limits, which the LP's shared edge budget approximates
from inside). ``a_i`` is the contact's load (normal force over its limit), so

    σ_min(w) = min σ  subject to  Σ (edge wrenches) λ + Σ_i J_i x_i = −w,
                                  load_i ≤ σ, λ ≥ 0, the cones above,

with contacts that keep a pyramid (a number of edges) entering through their edge wrenches as in
the LP. Each exact σ_min lies between the values of the inscribed and the circumscribed l-edge
pyramids (tests/test_conic.py checks both). The problem is built once per grasp; each wrench only
changes the right-hand side, which Clarabel updates in place (no rebuild, no new factorisation
pattern). An interior-point method has no basis to reuse, so each sample is one solve.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.quality.contacts import diagnose, edge_wrenches
from grasp_cli.quality.dual_simplex import INFEASIBLE
from grasp_cli.quality.friction import EXACT, Friction

_SOLVED = ("Solved", "AlmostSolved")
_INFEASIBLE = ("PrimalInfeasible", "AlmostPrimalInfeasible")


class ConicProgram:
    """σ_min for one grasp whose contacts (some or all) have exact friction cones."""

    def __init__(
        self, points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction
    ) -> None:
        exact = np.asarray(friction.edges) == EXACT
        keep = np.flatnonzero(~exact)
        self.contacts = len(points)
        self.edges = (
            edge_wrenches(points[keep], normals[keep], hints[keep], friction.rows(keep))
            if len(keep)
            else None
        )
        self.diagnosis = diagnose(points, friction)
        self._keep = keep
        self._exact = np.flatnonzero(exact)
        self._build(points, normals, hints, friction)
        self._solver: Any = None
        self.lp_solves = 0
        self.pivots = 0
        self.basis_checks = 0

    def _build(
        self, points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction
    ) -> None:
        """The columns (pyramid edges λ, then per exact contact a, u, v and s if soft, then σ)
        and the rows: 6 balance, then λ ≥ 0, the loads, the torsion limits, then the cones."""
        o, t = tangent_frames(normals, hints)
        n_edges = 0 if self.edges is None else self.edges.matrix.shape[1]
        soft = friction.torsions[self._exact] > 0
        widths = 3 + soft.astype(int)
        starts = n_edges + np.r_[0, np.cumsum(widths)][:-1]
        sigma = n_edges + int(widths.sum())
        balance = np.zeros((6, sigma + 1))
        if self.edges is not None:
            balance[:, :n_edges] = self.edges.matrix
        rows: list[FloatArray] = []  # nonnegative rows: A x ≤ 0
        for k in range(n_edges):  # λ ≥ 0
            rows.append(_row(sigma + 1, {k: -1.0}))
        if self.edges is not None:
            for contact in range(self.edges.contacts):  # Σ λ − σ ≤ 0
                cols = np.flatnonzero(self.edges.owner == contact)
                rows.append(_row(sigma + 1, {**dict.fromkeys(cols.tolist(), 1.0), sigma: -1.0}))
        cones: list[FloatArray] = []
        for j, i in enumerate(self._exact.tolist()):
            limit, mu, r = friction.force_limit[i], friction.mu[i], points[i]
            a = int(starts[j])
            u, v = a + 1, a + 2
            forces = (limit * normals[i], limit * mu * o[i], limit * mu * t[i])
            for col, force in zip((a, u, v), forces, strict=True):
                balance[:3, col] = force
                balance[3:, col] = np.cross(r, force)
            rows.append(_row(sigma + 1, {a: 1.0, sigma: -1.0}))  # load ≤ σ
            if soft[j]:
                s = a + 3
                balance[3:, s] = limit * friction.torsions[i] * normals[i]
                rows.append(_row(sigma + 1, {s: 1.0, a: -1.0}))  # |s| ≤ a
                rows.append(_row(sigma + 1, {s: -1.0, a: -1.0}))
            cones.append(np.stack([_row(sigma + 1, {c: -1.0}) for c in (a, u, v)]))
        self._balance_columns = balance
        from scipy import sparse  # slow to import: only exact cones need it

        self._matrix = sparse.csc_matrix(np.vstack([balance, *rows, *cones]))
        self._rows, self._cones, self._sigma = len(rows), len(cones), sigma
        self._starts, self._soft = starts, soft

    def _model(self, rhs: FloatArray) -> Any:
        import clarabel

        b = np.r_[rhs, np.zeros(self._rows + 3 * self._cones)]
        if self._solver is None:
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            settings.presolve_enable = False  # keeps every row, so b can be updated in place
            settings.max_threads = 1
            cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(self._rows)]
            cones += [clarabel.SecondOrderConeT(3)] * self._cones
            size = self._matrix.shape[1]
            cost = np.zeros(size)
            cost[self._sigma] = 1.0
            from scipy import sparse

            no_quadratic = sparse.csc_matrix((size, size))
            self._solver = clarabel.DefaultSolver(
                no_quadratic, cost, self._matrix, b, cones, settings
            )
        else:
            self._solver.update(b=b)
        return self._solver

    def release(self) -> None:
        """Free the solver (a program kept for later rebuilds it when asked again)."""
        self._solver = None

    def _solution(self, rhs: FloatArray) -> FloatArray | None:
        """The optimal columns for one right-hand side (−w), or None when it is infeasible."""
        solver = self._model(np.asarray(rhs, dtype=np.float64))
        self.lp_solves += 1
        solution = solver.solve()
        status = str(solution.status).rsplit(".", 1)[-1]
        if status in _SOLVED:
            return np.asarray(solution.x, dtype=np.float64)
        if status in _INFEASIBLE:
            return None
        raise SolverError(f"Clarabel ended with status '{status}' on a σ_min cone program")

    def solve(self, rhs: FloatArray) -> float:
        """σ_min for one right-hand side (−w); −1 when it cannot be balanced. rhs : (6,)"""
        x = self._solution(rhs)
        return INFEASIBLE if x is None else max(float(x[self._sigma]), 0.0)

    def sigmas(self, wrenches: FloatArray, stop_at_infeasible: bool = True) -> FloatArray:
        """σ_min of every wrench, as :meth:`SigmaProgram.sigmas`. wrenches : (K, 6) -> (K,)"""
        out = np.full(len(wrenches), np.nan)
        for k, w in enumerate(np.asarray(wrenches, dtype=np.float64)):
            out[k] = self.solve(-w)
            if out[k] == INFEASIBLE and stop_at_infeasible:
                break
        return out

    def contact_forces(self, rhs: FloatArray) -> tuple[float, FloatArray]:
        """σ_min and the contact forces (object frame) that reach it. rhs : (6,) -> σ, (c, 3)"""
        x = self._solution(rhs)
        forces = np.zeros((self.contacts, 3))
        if x is None:
            return INFEASIBLE, forces
        if self.edges is not None:
            n = self.edges.matrix.shape[1]
            np.add.at(forces, self._keep[self.edges.owner], self.edges.matrix[:3].T * x[:n, None])
        for j, i in enumerate(self._exact):
            cols = self._starts[j] + np.arange(3)
            forces[i] = self._balance_columns[:3, cols] @ x[cols]
        return max(float(x[self._sigma]), 0.0), forces


def _row(size: int, entries: dict[int, float]) -> FloatArray:
    row = np.zeros(size)
    for col, value in entries.items():
        row[col] = value
    return row
