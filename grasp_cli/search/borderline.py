"""Decisions that the last bits of the arithmetic could flip: borderline placements.

The search takes yes/no decisions at thresholds: a joint sample's ρ is negative or not (a root
exists), a tip faces the object or not, a root touches one part or another where they share a
face (taken with a margin: :func:`grasp_cli.search.finger_roots.model_contacts`), a finger closing
on a mesh's triangles touches them or slides off (and which way it starts), the fingers' β meet
the coupling or not, a link sinks deeper than the collision tolerance or not, a pad's face seats
flat and which vertices touch.
Values a few ulps apart (another CPU's SIMD paths, another BLAS, another order of a sum) agree on
every such decision except those whose value lies within rounding of its threshold. No margin
removes that: a margin is a threshold too. So each decision whose value lies within
``tol.borderline`` (relative: :func:`grasp_cli.tolerances.within_rounding`) of its threshold is
*borderline*, and the placement it belongs to is reported as such in plan.json
(``search.borderline``), with what it added to every count. A comparison of two plans (the
goldens, a user's regression test) then sets the borderline placements of either side aside and
requires everything else to match exactly (:mod:`grasp_cli.comparison`).

Placements are independent in the search (each one's roots, combinations, collisions and
patches depend on it alone), so a flip at one placement moves that placement's counts and
grasps only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from grasp_cli.arrays import IntArray

#: the decisions that can be borderline, as plan.json names them
DECISIONS = ("grid_sign", "facing", "part", "march", "first_link", "coupling", "collision",
             "patch")  # fmt: skip


@dataclass
class Borderline:
    """A chunk's borderline decisions: per decision, the placements (chunk-local) where one
    fell within rounding of its threshold, each as many times as such decisions were taken."""

    by_decision: dict[str, list[int]] = field(default_factory=dict)

    def add(self, decision: str, placements: IntArray | list[int]) -> None:
        assert decision in DECISIONS, decision
        rows = [int(p) for p in np.asarray(placements, dtype=np.intp).ravel()]
        if rows:
            self.by_decision.setdefault(decision, []).extend(rows)

    def placements(self) -> list[int]:
        """The chunk-local placements with any borderline decision, in order."""
        return sorted({p for rows in self.by_decision.values() for p in rows})

    def decisions_at(self, placement: int) -> list[str]:
        return [d for d in DECISIONS if placement in self.by_decision.get(d, ())]

    def counts(self) -> dict[str, int]:
        return {d: len(rows) for d, rows in self.by_decision.items()}

    def within(self, rows: IntArray) -> Borderline:
        """The same record, for a step that sees only placements ``rows`` (its placement k is
        this chunk's ``rows[k]``)."""
        return _Within(self.by_decision, np.asarray(rows, dtype=np.intp))


@dataclass
class _Within(Borderline):
    rows: IntArray = field(default_factory=lambda: np.empty(0, dtype=np.intp))

    def add(self, decision: str, placements: IntArray | list[int]) -> None:
        super().add(decision, self.rows[np.asarray(placements, dtype=np.intp)])


@dataclass(frozen=True)
class BorderlinePlacement:
    """A placement with a borderline decision: which decisions, what it added to each of the
    search's counts (the names of plan.json's ``search`` section) and the grasps found there."""

    family: int
    index: int
    decisions: tuple[str, ...]
    counts: dict[str, Any]
    grasps: tuple[int, ...] = ()  # the ids of the grasps found there

    def entry(self) -> dict[str, Any]:
        return {
            "family": self.family,
            "index": self.index,
            "decisions": list(self.decisions),
            "counts": self.counts,
            "grasps": list(self.grasps),
        }
