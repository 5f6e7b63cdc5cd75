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
for which it is still primal feasible (the paper's Proposition 5). :class:`SigmaProgram` keeps the
bases HiGHS found for a grasp and checks many samples against each with one small linear solve;
HiGHS (warm-started from its last basis) is called only for samples no known basis covers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import highspy
import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.contact import EdgeWrenches
from grasp_cli.errors import SolverError
from grasp_cli.tolerances import tol

INFEASIBLE = -1.0
#: bases kept per grasp; older ones are dropped first
MAX_BASES = 64


def constraint_matrix(edges: EdgeWrenches) -> FloatArray:
    """The LP's rows: 6 balance rows, then one load row per contact. returns : (6 + c, n + 1)"""
    n, c = edges.matrix.shape[1], edges.contacts
    a = np.zeros((6 + c, n + 1))
    a[:6, :n] = edges.matrix
    a[6 + edges.owner, np.arange(n)] = 1.0
    a[6:, n] = -1.0
    return a


@dataclass(frozen=True)
class _Basis:
    """An optimal basis, reduced to one matrix that maps right-hand sides to what must be checked.

    With basic columns S and nonbasic rows N (each at its bound: −w_j for balance rows, 0 for load
    rows), the basic variables are ``x_S = A[N, S]⁻¹ r_N``. Only the balance rows' bounds change, so
    ``x_S``, the activity of the basic load rows and the residual of any basic balance row are all
    linear in the six-vector r: ``check @ r``. The basis is optimal for r when
    ``x_S ≥ 0``, basic load rows ``≤ 0`` and basic balance residuals ``= 0`` (within tolerance).
    """

    check: FloatArray  # (|S| + basic rows, 6)
    columns: int  # |S|: the first rows of ``check`` are x_S
    balance_rows: BoolArray  # (q,) over the remaining rows: residuals that must vanish
    sigma_position: int  # position of σ among the basic columns, or -1 when σ is nonbasic

    def evaluate(self, rhs: FloatArray) -> tuple[BoolArray, FloatArray]:
        """σ for each right-hand side where this basis is still optimal.

        rhs : (k, 6) balance right-hand sides (−w) -> ok (k,) bool, sigma (k,) float
        """
        values = self.check @ rhs.T  # (q, k)
        x, rows = values[: self.columns], values[self.columns :]
        eps = tol.basis_feasibility * (1.0 + np.max(np.abs(x), axis=0))
        ok = np.all(x >= -eps, axis=0)
        if len(rows):
            ok &= np.all(np.where(self.balance_rows[:, None], np.abs(rows), rows) <= eps, axis=0)
        sigma = x[self.sigma_position] if self.sigma_position >= 0 else np.zeros(len(rhs))
        return ok, np.maximum(sigma, 0.0)

    @staticmethod
    def from_status(a: FloatArray, col_basic: BoolArray, row_basic: BoolArray) -> _Basis | None:
        """Build from HiGHS's basis status; None when the basis matrix is not usable."""
        cols = np.flatnonzero(col_basic)
        nonbasic, basic = np.flatnonzero(~row_basic), np.flatnonzero(row_basic)
        if len(cols) != len(nonbasic) or len(cols) == 0:
            return None
        block = a[nonbasic][:, cols]
        select = np.zeros((len(nonbasic), 6))  # r_N = select @ r: balance rows take their bound
        balance_nonbasic = np.flatnonzero(nonbasic < 6)
        select[balance_nonbasic, nonbasic[balance_nonbasic]] = 1.0
        try:
            x_map = np.linalg.solve(block, select)  # (|S|, 6)
        except np.linalg.LinAlgError:
            return None
        if np.max(np.abs(block @ x_map - select)) > 1e-9:
            return None  # too ill-conditioned to trust; HiGHS will be asked instead
        row_map = a[basic][:, cols] @ x_map  # activity of the basic rows
        is_balance = basic < 6
        row_map[np.flatnonzero(is_balance), basic[is_balance]] -= 1.0  # residual of balance rows
        where = np.flatnonzero(cols == a.shape[1] - 1)
        return _Basis(
            check=np.vstack([x_map, row_map]),
            columns=len(cols),
            balance_rows=is_balance,
            sigma_position=int(where[0]) if len(where) else -1,
        )


class SigmaProgram:
    """σ_min for one grasp and any number of wrenches, reusing optimal bases."""

    def __init__(self, edges: EdgeWrenches) -> None:
        self.a = constraint_matrix(edges)
        self.contacts = edges.contacts
        self.diagnosis = edges.diagnosis
        self._highs: Any = None
        self._bases: list[_Basis] = []
        self.lp_solves = 0
        self.basis_checks = 0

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
        is kept for later checks. rhs : (6,)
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

    def _keep_basis(self, basis: highspy.HighsBasis) -> None:
        kb = highspy.HighsBasisStatus.kBasic
        col_basic = np.array([s == kb for s in basis.col_status])
        row_basic = np.array([s == kb for s in basis.row_status])
        found = _Basis.from_status(self.a, col_basic, row_basic)
        if found is not None:
            self._bases.append(found)
            if len(self._bases) > MAX_BASES:
                self._bases.pop(0)

    def sigmas(self, wrenches: FloatArray, stop_at_infeasible: bool = True) -> FloatArray:
        """σ_min of every wrench; −1 where it cannot be balanced; NaN where not evaluated (after
        the first infeasible sample when ``stop_at_infeasible``). wrenches : (K, 6) -> (K,)"""
        rhs = -np.asarray(wrenches, dtype=np.float64)
        sigma = np.full(len(rhs), np.nan)
        pending = self._cover(rhs, np.arange(len(rhs)), sigma, self._bases[::-1])
        while len(pending):
            k, rest = pending[0], pending[1:]
            sigma[k] = self.solve(rhs[k])
            if sigma[k] == INFEASIBLE:
                if stop_at_infeasible:
                    break
                pending = rest
                continue
            pending = self._cover(rhs, rest, sigma, self._bases[-1:])
        return sigma

    def _cover(
        self, rhs: FloatArray, pending: IntArray, sigma: FloatArray, bases: list[_Basis]
    ) -> IntArray:
        """Fill ``sigma`` where one of ``bases`` is optimal; return the samples still uncovered."""
        for basis in bases:
            if len(pending) == 0:
                break
            self.basis_checks += 1
            ok, values = basis.evaluate(rhs[pending])
            sigma[pending[ok]] = values[ok]
            pending = pending[~ok]
        return pending


@dataclass(frozen=True)
class TaskQuality:
    """Quality of one grasp for one task: Q, the sample where σ peaks, and σ per sample."""

    quality: float  # NaN when it could not be computed (see ``reason``)
    peak: int
    sigma: FloatArray  # (K,), −1 where infeasible, NaN where not evaluated
    reason: str | None = None  # why the quality is −1 or could not be computed

    @property
    def balanced(self) -> bool:
        return self.quality >= 0


def unbalanced_reason(sample: int, diagnosis: str | None) -> str:
    """Why a quality is −1, for the report."""
    why = f"wrench #{sample} of the task (a sample or a vertex) cannot be balanced by the contacts"
    return f"{why} ({diagnosis})" if diagnosis else why


def task_quality(program: SigmaProgram, wrenches: FloatArray) -> TaskQuality:
    """Q = max over samples of σ_min, or −1 (with the first infeasible sample as the peak and the
    reason), or NaN with the reason when the solver failed."""
    try:
        sigma = program.sigmas(wrenches)
    except SolverError as exc:
        return TaskQuality(np.nan, -1, np.full(len(wrenches), np.nan), f"not computed: {exc}")
    infeasible = np.flatnonzero(sigma == INFEASIBLE)
    if len(infeasible):
        k = int(infeasible[0])
        return TaskQuality(INFEASIBLE, k, sigma, unbalanced_reason(k, program.diagnosis))
    peak = int(np.argmax(sigma))
    return TaskQuality(float(sigma[peak]), peak, sigma)
