"""The σ_min program of a grasp: the LP over pyramid edges (sigma.py) or, where a contact has the
exact friction cone, the second-order cone program (conic.py)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.quality.conic import ConicProgram
from grasp_cli.quality.contacts import Contacts, edge_wrenches_of
from grasp_cli.quality.friction import Friction
from grasp_cli.quality.patches import Patches, patch_edge_wrenches
from grasp_cli.quality.sigma import SigmaProgram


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
    return programs_for([(points, normals, hints, friction)])[0]


def programs_for(
    grasps: Sequence[Contacts], patches: Sequence[Patches] | None = None
) -> list[Program]:
    """:func:`program_for` of each grasp; the pyramids of grasps whose contacts have the same
    friction are built together (contact.edge_wrenches_of), with the same values."""
    out: list[Program | None] = [None] * len(grasps)
    groups: dict[tuple[object, ...], list[int]] = {}
    for i, (points, normals, hints, friction) in enumerate(grasps):
        if patches is not None and len(patches[i]):  # a grasp with patches: its own pyramids
            out[i] = SigmaProgram(patch_edge_wrenches(points, normals, hints, friction, patches[i]))
        elif friction.exact:
            out[i] = ConicProgram(points, normals, hints, friction)
        else:
            key = (
                len(points),
                friction.edges,
                friction.mu.tobytes(),
                friction.force_limit.tobytes(),
                friction.torsions.tobytes(),
            )
            groups.setdefault(key, []).append(i)
    for members in groups.values():
        chosen = [grasps[i] for i in members]
        built = edge_wrenches_of(
            np.stack([g[0] for g in chosen]),
            np.stack([g[1] for g in chosen]),
            np.stack([g[2] for g in chosen]),
            chosen[0][3],
        )
        for i, edges in zip(members, built, strict=True):
            out[i] = SigmaProgram(edges)
    return [p for p in out if p is not None]
