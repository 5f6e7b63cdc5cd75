"""The task-oriented quality of a grasp (the paper's Algorithm 2), by LP with basis reuse.

For one external wrench w, with the edge wrenches w_ih of the contacts' friction pyramids,

    σ_min(w) = min σ
               subject to  Σ_ih λ_ih w_ih = −w            (6 equality rows)
                           Σ_h λ_ih − σ ≤ 0  for each i   (c inequality rows)
                           λ ≥ 0, σ ≥ 0

is the smallest load index (largest normal force relative to its limit) of contact forces that
balance w. A task's quality is the largest σ_min over its samples (or vertices), or −1 when some
sample cannot be balanced.

Only the right-hand side changes between samples, so an optimal basis stays optimal for every sample
for which it is still primal feasible (the paper's Proposition 5). Each grasp's basis is checked
against all its samples at once, then dual simplex pivots take it to the first sample it does not
cover, and so on; the LPs of many grasps (all of one shape) are pivoted together (dual_simplex.py).
HiGHS (warm-started from its last basis) settles what the pivots do not: a sample that cannot be
balanced, a pivot too small to trust, a basis that fails its check.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import highspy
import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality import dual_simplex
from grasp_cli.quality.contacts import EdgeWrenches

INFEASIBLE = dual_simplex.INFEASIBLE


def constraint_matrix(edges: EdgeWrenches) -> FloatArray:
    """The LP's rows: 6 balance rows, one load row per contact, then the coupling rows (a pad's
    shear within its normal force: ``coupling @ λ ≤ 0``, no σ). returns : (6 + c + p, n + 1)"""
    n, c = edges.matrix.shape[1], edges.contacts
    coupling = np.zeros((0, n)) if edges.coupling is None else edges.coupling
    a = np.zeros((6 + c + len(coupling), n + 1))
    a[:6, :n] = edges.matrix
    a[6 + edges.owner, np.arange(n)] = 1.0 if edges.load is None else edges.load
    a[6 : 6 + c, n] = -1.0
    a[6 + c :, :n] = coupling
    return a


class SigmaProgram:
    """σ_min for one grasp and any number of wrenches, reusing its last optimal basis."""

    def __init__(self, edges: EdgeWrenches) -> None:
        self.edges = edges
        self.a = constraint_matrix(edges)
        self.contacts = edges.contacts
        self.diagnosis = edges.diagnosis
        rows, cols = self.a.shape
        # Standard form: a slack column per load row; σ stays the last structural column.
        self.std = np.hstack([self.a, np.vstack([np.zeros((6, rows - 6)), np.eye(rows - 6)])])
        self.sigma_column = cols - 1
        self._highs: Any = None
        self.basis: dual_simplex.Basis | None = None  # the last optimal (basic, B⁻¹)
        self.lp_solves = 0
        self.basis_checks = 0
        self.pivots = 0

    def release(self) -> None:
        """Free the HiGHS instance (a program kept for later keeps its last basis)."""
        self._highs = None

    def _model(self) -> Any:
        if self._highs is None:
            rows, cols = self.a.shape
            inf = highspy.kHighsInf
            lp = highspy.HighsLp()
            lp.num_col_, lp.num_row_ = cols, rows
            lp.col_cost_ = np.r_[np.zeros(cols - 1), 1.0]
            lp.col_lower_ = np.zeros(cols)
            lp.col_upper_ = np.full(cols, inf)
            lp.row_lower_ = np.r_[np.zeros(6), np.full(rows - 6, -inf)]
            lp.row_upper_ = np.zeros(rows)
            nz_rows, nz_cols = np.nonzero(self.a.T)  # column-wise triplets
            lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
            lp.a_matrix_.start_ = np.searchsorted(nz_rows, np.arange(cols + 1)).astype(np.int32)
            lp.a_matrix_.index_ = nz_cols.astype(np.int32)
            lp.a_matrix_.value_ = self.a.T[nz_rows, nz_cols]
            # The raw binding: the public wrapper prints a banner on construction, before any
            # option can silence it, and adds interrupt handling this tiny LP does not need.
            h = highspy._core._Highs()
            h.setOptionValue("output_flag", False)
            h.setOptionValue("presolve", "off")
            h.setOptionValue("threads", 1)
            h.passModel(lp)
            self._highs = h
        return self._highs

    def solve(self, rhs: FloatArray) -> float:
        """σ_min for one right-hand side (−w) by HiGHS, warm-started; −1 when infeasible.

        A status other than optimal or infeasible is retried from scratch, then with the
        interior-point method; if it persists, :class:`SolverError` names it. The optimal basis
        is kept for the next samples. rhs : (6,)
        """
        h = self._model()
        h.changeRowsBounds(6, np.arange(6, dtype=np.int32), rhs, rhs)
        self.lp_solves += 1
        status = None
        for attempt in ("warm", "fresh", "ipm"):
            if attempt == "fresh":
                h.clearSolver()  # the warm start may have been the trouble
            elif attempt == "ipm":
                h.clearSolver()
                h.setOptionValue("solver", "ipm")
            h.run()
            status = h.getModelStatus()
            if attempt == "ipm":
                h.setOptionValue("solver", "choose")
            if status == highspy.HighsModelStatus.kOptimal:
                self._keep_basis(h.getBasis())
                return max(float(h.getInfo().objective_function_value), 0.0)
            if status == highspy.HighsModelStatus.kInfeasible:
                return INFEASIBLE
        raise SolverError(
            f"HiGHS ended with status '{h.modelStatusToString(status)}' on a σ_min LP, also "
            "after a fresh solve and with the interior-point method"
        )

    def solve_with_weights(self, rhs: FloatArray) -> tuple[float, FloatArray]:
        """σ_min and one optimal set of edge weights λ for one right-hand side (−w).

        rhs : (6,) -> σ, λ (n,); σ is −1 and λ zero when the wrench cannot be balanced
        """
        sigma = self.solve(rhs)
        n = self.a.shape[1] - 1
        if sigma == INFEASIBLE:
            return sigma, np.zeros(n)
        values = np.asarray(self._model().getSolution().col_value, dtype=np.float64)
        return sigma, np.maximum(values[:n], 0.0)

    def contact_forces(self, rhs: FloatArray) -> tuple[float, FloatArray]:
        """σ_min and the contact forces (object frame) of one optimal solution for one
        right-hand side (−w). rhs : (6,) -> σ, forces (c, 3); zero forces when infeasible"""
        sigma, weights = self.solve_with_weights(rhs)
        forces = np.zeros((self.contacts, 3))
        owner = self.edges.owner.astype(np.intp)
        np.add.at(forces, owner, self.edges.matrix[:3].T * weights[:, None])
        return sigma, forces

    def _keep_basis(self, basis: highspy.HighsBasis) -> bool:
        """Keep HiGHS's optimal basis if it factors accurately and is dual feasible."""
        kb = highspy.HighsBasisStatus.kBasic
        cols = np.flatnonzero([st == kb for st in basis.col_status])
        rows = np.flatnonzero([st == kb for st in basis.row_status])
        if np.any(rows < 6):
            return False  # a degenerate basic balance row has no standard-form column
        basic = np.r_[cols, self.a.shape[1] + rows - 6].astype(np.intp)
        if len(basic) != self.std.shape[0]:
            return False
        inverse, ok = dual_simplex.factor(self.std[None], basic[None])
        if not ok[0]:
            return False
        found = dual_simplex.Bases(basic[None], inverse)
        if not dual_simplex.dual_feasible(self.std[None], found, self.sigma_column)[0]:
            return False
        self.basis = (basic, inverse[0])
        return True

    def settle(self, rhs: FloatArray) -> tuple[float, dual_simplex.Basis | None]:
        """σ_min by HiGHS for a sample the pivots did not settle, with the basis it kept."""
        before = self.basis
        sigma = self.solve(rhs)
        return sigma, self.basis if self.basis is not before else None

    def sigmas(self, wrenches: FloatArray, stop_at_infeasible: bool = True) -> FloatArray:
        """σ_min of every wrench; −1 where it cannot be balanced; NaN where not evaluated (after
        the first infeasible sample when ``stop_at_infeasible``). wrenches : (K, 6) -> (K,)"""
        found = lp_sigmas([self], wrenches, stop_at_infeasible)[0]
        if isinstance(found, SolverError):
            raise found
        return found


class _Settle:
    """The batch's fallback: HiGHS for one program and sample; a failure is kept, not raised."""

    def __init__(
        self, group: list[SigmaProgram], rhs: FloatArray, errors: dict[int, SolverError]
    ) -> None:
        self.group, self.rhs, self.errors = group, rhs, errors

    def __call__(self, lp: int, sample: int) -> tuple[float, dual_simplex.Basis | None]:
        try:
            return self.group[lp].settle(self.rhs[sample])
        except SolverError as exc:
            self.errors[lp] = exc
            return np.nan, None


def lp_sigmas(
    programs: Sequence[SigmaProgram], wrenches: FloatArray, stop_at_infeasible: bool = True
) -> list[FloatArray | SolverError]:
    """σ_min of every wrench for each program (as :meth:`SigmaProgram.sigmas`), programs of one
    LP shape pivoted together (dual_simplex.py); a program whose HiGHS call failed gets the
    error instead. Each program's values are those it would get alone. wrenches : (K, 6)"""
    rhs = -np.asarray(wrenches, dtype=np.float64)
    out: list[FloatArray | SolverError] = [np.empty(0)] * len(programs)
    groups: dict[tuple[int, ...], list[int]] = {}
    for i, program in enumerate(programs):
        groups.setdefault((*program.std.shape, program.sigma_column), []).append(i)
    step = sizes.LP_BATCH
    batches = [m[j : j + step] for m in groups.values() for j in range(0, len(m), step)]
    for members in batches:
        group = [programs[i] for i in members]
        errors: dict[int, SolverError] = {}
        m = group[0].std.shape[0]
        started = np.array([p.basis is not None for p in group])
        start = dual_simplex.Bases(
            np.stack([p.basis[0] if p.basis else np.arange(m) for p in group]),
            np.stack([p.basis[1] if p.basis else np.eye(m) for p in group]),
        )
        std = np.stack([p.std for p in group])
        found = dual_simplex.solve_samples(
            std,
            group[0].sigma_column,
            rhs,
            start,
            started,
            _Settle(group, rhs, errors),
            stop_at_infeasible,
        )
        for lp, (i, program) in enumerate(zip(members, group, strict=True)):
            program.pivots += int(found.pivots[lp])
            program.basis_checks += int(found.checks[lp])
            if found.solved[lp]:
                program.basis = (found.bases.basic[lp].copy(), found.bases.inverse[lp].copy())
            out[i] = errors.get(lp, found.sigma[lp])
    return out
