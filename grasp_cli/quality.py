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

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import highspy
import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.contact import EdgeWrenches, Friction, edge_wrenches
from grasp_cli.errors import SolverError
from grasp_cli.tolerances import tol

INFEASIBLE = -1.0
#: bases kept per grasp; older ones are dropped first
MAX_BASES = 64
#: dual simplex pivots tried before HiGHS is asked
MAX_PIVOTS = 50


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
    """An optimal basis of the LP in standard form (a slack column for each load row, so every
    row is an equality with right-hand side b = (−w, 0)).

    The basic variables are ``x_B = B⁻¹ b``; only the six balance entries of b change between
    samples, so ``x_B = B⁻¹[:, :6] (−w)``. A basis that is dual feasible stays optimal for every
    sample at which ``x_B ≥ 0`` (within tolerance).
    """

    basic: IntArray  # (m,) standard-form column of each basic position
    inverse: FloatArray  # (m, m) B⁻¹
    sigma_position: int  # position of σ among the basic variables, or -1 when σ is nonbasic

    def evaluate(self, rhs: FloatArray) -> tuple[BoolArray, FloatArray]:
        """σ for each right-hand side where this basis is still optimal.

        rhs : (k, 6) balance right-hand sides (−w) -> ok (k,) bool, sigma (k,) float
        """
        x = self.inverse[:, :6] @ rhs.T  # (m, k)
        eps = tol.basis_feasibility * (1.0 + np.abs(x).max(axis=0))
        ok = (x >= -eps).all(axis=0)
        sigma = x[self.sigma_position] if self.sigma_position >= 0 else np.zeros(len(rhs))
        return ok, np.maximum(sigma, 0.0)


def _factor(std: FloatArray, cost: FloatArray, basic: IntArray) -> _Basis | None:
    """Factor a basis and confirm it is dual feasible (reduced costs ≥ 0); None otherwise."""
    try:
        inverse: FloatArray = np.asarray(np.linalg.inv(std[:, basic]), dtype=np.float64)
    except np.linalg.LinAlgError:
        return None
    return _checked(std, cost, basic, inverse)


def _checked(
    std: FloatArray, cost: FloatArray, basic: IntArray, inverse: FloatArray
) -> _Basis | None:
    """The basis with this inverse, if the inverse is accurate and the basis dual feasible.

    The last column of ``cost`` before the slacks is σ (the only column with a cost)."""
    if not np.isfinite(inverse).all():
        return None
    product = inverse @ std[:, basic]
    product.flat[:: len(basic) + 1] -= 1.0
    if np.abs(product).max() > 1e-9:
        return None  # too ill-conditioned to trust; HiGHS will be asked instead
    position = _sigma_position(basic, std)
    if position >= 0:  # σ has the only cost: the duals are its row of the inverse
        y = inverse[position]
        reduced = cost - y @ std
        reduced[basic] = 0.0
        if reduced.min() < -tol.basis_feasibility * (1.0 + float(np.abs(y).max())):
            return None
    return _Basis(basic=basic, inverse=inverse, sigma_position=position)


def _sigma_position(basic: IntArray, std: FloatArray) -> int:
    """Where σ (the last structural column) is among the basic variables, or −1."""
    where = (basic == std.shape[1] - 1 - (std.shape[0] - 6)).nonzero()[0]
    return int(where[0]) if len(where) else -1


@dataclass(frozen=True)
class SolverCounts:
    """How σ_min was obtained: HiGHS solves, dual simplex pivots taken here, basis checks."""

    solves: int = 0
    pivots: int = 0
    checks: int = 0

    def __add__(self, other: SolverCounts) -> SolverCounts:
        return SolverCounts(
            self.solves + other.solves, self.pivots + other.pivots, self.checks + other.checks
        )

    @staticmethod
    def of(programs: Sequence[Program]) -> SolverCounts:
        return sum(
            (SolverCounts(p.lp_solves, p.pivots, p.basis_checks) for p in programs),
            SolverCounts(),
        )


class SigmaProgram:
    """σ_min for one grasp and any number of wrenches, reusing optimal bases."""

    def __init__(self, edges: EdgeWrenches) -> None:
        self.edges = edges
        self.a = constraint_matrix(edges)
        self.contacts = edges.contacts
        self.diagnosis = edges.diagnosis
        rows, cols = self.a.shape
        # Standard form: a slack column per load row; σ stays the last structural column.
        self.std = np.hstack([self.a, np.vstack([np.zeros((6, rows - 6)), np.eye(rows - 6)])])
        self.cost = np.zeros(cols + rows - 6)
        self.cost[cols - 1] = 1.0
        self._highs: Any = None
        self._bases: list[_Basis] = []
        self.lp_solves = 0
        self.basis_checks = 0
        self.pivots = 0

    def release(self) -> None:
        """Free the HiGHS instance and all but the latest basis (a program kept for later)."""
        self._highs = None
        del self._bases[:-1]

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

    def contact_forces(self, rhs: FloatArray) -> tuple[float, FloatArray]:
        """σ_min and the contact forces (object frame) of one optimal solution for one
        right-hand side (−w). rhs : (6,) -> σ, forces (c, 3); zero forces when infeasible"""
        sigma, weights = self.solve_with_weights(rhs)
        forces = np.zeros((self.contacts, 3))
        owner = self.edges.owner.astype(np.intp)
        np.add.at(forces, owner, self.edges.matrix[:3].T * weights[:, None])
        return sigma, forces

    def _keep_basis(self, basis: highspy.HighsBasis) -> None:
        kb = highspy.HighsBasisStatus.kBasic
        cols = np.flatnonzero([st == kb for st in basis.col_status])
        rows = np.flatnonzero([st == kb for st in basis.row_status])
        if np.any(rows < 6):
            return  # a degenerate basic balance row has no standard-form column: not kept
        basic = np.r_[cols, self.a.shape[1] + rows - 6].astype(np.intp)
        if len(basic) == self.std.shape[0]:
            self._remember(_factor(self.std, self.cost, basic))

    def _remember(self, basis: _Basis | None) -> None:
        if basis is not None:
            self._bases.append(basis)
            if len(self._bases) > MAX_BASES:
                self._bases.pop(0)

    def _pivot(self, start: _Basis, rhs: FloatArray) -> _Basis | None:
        """Dual simplex pivots from a dual-feasible basis to one optimal for ``rhs`` (−w).

        Only the right-hand side changed, so the last optimal basis is dual feasible and a few
        pivots (the leaving variable is the most negative basic one, the entering one wins the
        dual ratio test) usually reach the new optimum: much cheaper than a call into HiGHS for
        a 10-row LP. The inverse, the basic values and the reduced costs are updated in product
        form; the result is accepted only if the inverse still matches the basis matrix (to
        1e−9) and the basis is dual feasible, both recomputed from scratch. Any trouble (no
        entering variable, a tiny pivot, too many pivots) returns None: HiGHS decides.
        """
        std = self.std
        basic, inverse = start.basic.copy(), start.inverse.copy()
        nonbasic = np.ones(std.shape[1], dtype=bool)
        nonbasic[basic] = False
        x = inverse[:, :6] @ rhs
        position = start.sigma_position
        reduced = self.cost - inverse[position] @ std if position >= 0 else self.cost.copy()
        for _ in range(MAX_PIVOTS):
            leave = int(x.argmin())
            if x[leave] >= -tol.basis_feasibility * (1.0 + float(np.abs(x).max())):
                # optimal for this sample if the updated inverse is still accurate and the
                # basis dual feasible: both checked, not assumed
                return _checked(std, self.cost, basic, inverse)
            alpha = inverse[leave] @ std
            candidates = (nonbasic & (alpha < -1e-12)).nonzero()[0]
            if len(candidates) == 0:
                return None  # the sample looks infeasible: HiGHS confirms
            ratios = np.maximum(reduced[candidates], 0.0) / -alpha[candidates]
            enter = int(candidates[ratios.argmin()])
            column = inverse @ std[:, enter]
            if abs(column[leave]) < 1e-9 * (1.0 + float(np.abs(column).max())):
                return None  # a pivot this small would wreck the inverse: HiGHS decides
            step = x[leave] / column[leave]
            x -= step * column
            x[leave] = step
            reduced -= (reduced[enter] / alpha[enter]) * alpha
            pivot_row = inverse[leave] / column[leave]
            inverse -= column[:, None] * pivot_row
            inverse[leave] = pivot_row
            nonbasic[basic[leave]], nonbasic[enter] = True, False
            basic[leave] = enter
            self.pivots += 1
        return None

    def sigmas(self, wrenches: FloatArray, stop_at_infeasible: bool = True) -> FloatArray:
        """σ_min of every wrench; −1 where it cannot be balanced; NaN where not evaluated (after
        the first infeasible sample when ``stop_at_infeasible``). wrenches : (K, 6) -> (K,)"""
        rhs = -np.asarray(wrenches, dtype=np.float64)
        sigma = np.full(len(rhs), np.nan)
        pending = self._cover(rhs, np.arange(len(rhs)), sigma, self._bases[::-1])
        while len(pending):
            k, rest = pending[0], pending[1:]
            if self._bases:
                found = self._pivot(self._bases[-1], rhs[k])
                if found is not None:
                    self._remember(found)
                    left = self._cover(rhs, pending, sigma, [found])
                    if len(left) == 0 or left[0] != k:
                        pending = left
                        continue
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


class Program(Protocol):
    """What scoring needs of a grasp's σ_min program: the LP (pyramids) or the cone program."""

    contacts: int
    diagnosis: str | None
    lp_solves: int
    pivots: int
    basis_checks: int

    def sigmas(self, wrenches: FloatArray, stop_at_infeasible: bool = True) -> FloatArray: ...

    def contact_forces(self, rhs: FloatArray) -> tuple[float, FloatArray]: ...

    def release(self) -> None: ...


def program_for(
    points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction
) -> Program:
    """The σ_min program of a grasp: the LP over pyramid edges, or, when some contact has an
    exact friction cone, the second-order cone program (conic.py)."""
    if friction.exact:
        from grasp_cli.conic import ConicProgram

        return ConicProgram(points, normals, hints, friction)
    return SigmaProgram(edge_wrenches(points, normals, hints, friction))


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


def task_quality(program: Program, wrenches: FloatArray) -> TaskQuality:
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
