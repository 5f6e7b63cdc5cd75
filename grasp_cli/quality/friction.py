"""Friction and contact models: one entry per contact (μ, force limit, pyramid edges or the exact
cone, torsion), assembled from a scenario's ``friction`` section or a grasps file's contacts.

The rules of a contact model (a soft contact needs a torsion length, a frictionless one has no
cone) are the scenario's (:func:`grasp_cli.model.scenario.contact_model_problem`); they are
checked here again on each body's merged values (its override over the default).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.patch import PatchTolerance
from grasp_cli.model.friction_model import contact_model_problem
from grasp_cli.model.scenario import Scenario

if TYPE_CHECKING:
    from grasp_cli.model.grasps_file import ContactRecord

#: the edge count that stands for an exact friction cone (``edges: exact``; see conic.py)
EXACT = 0
#: the edges of the pyramid that stands for an exact cone where a metric needs edges
EXACT_EDGES = 16


@dataclass(frozen=True)
class Friction:
    """Friction coefficient, normal-force limit and pyramid edge count of each contact."""

    mu: FloatArray  # (c,)
    force_limit: FloatArray  # (c,)
    edges: tuple[int, ...]  # (c,) pyramid edges, or EXACT
    bodies: tuple[str, ...] = ()  # (c,) the finger or "palm" of each entry, when known
    torsion: FloatArray | None = None  # (c,) soft contacts' torsion lengths (0: a point contact)
    #: (c,) how far each contact's pad gives under its limit (a length; 0: rigid)
    compliance: FloatArray | None = None

    @property
    def torsions(self) -> FloatArray:
        return np.zeros(len(self.mu)) if self.torsion is None else self.torsion

    @property
    def compliances(self) -> FloatArray:
        return np.zeros(len(self.mu)) if self.compliance is None else self.compliance

    def of(self, bodies: tuple[str, ...], links: tuple[str, ...] = ()) -> Friction:
        """The entries of the contacts made by ``bodies`` (each named in ``self.bodies``): a
        contact on one of ``links`` that has an entry of its own takes that one, but for the
        compliance, which is its finger's pad's."""
        keys = [
            link if link in self.bodies else body
            for body, link in zip(bodies, links or bodies, strict=True)
        ]
        out = self.rows(np.array([self.bodies.index(k) for k in keys], dtype=np.intp))
        pads = self.compliances[[self.bodies.index(b) for b in bodies]]
        return replace(out, compliance=pads)

    def rows(self, rows: IntArray) -> Friction:
        """The entries at ``rows``, in that order."""
        return Friction(
            self.mu[rows],
            self.force_limit[rows],
            tuple(self.edges[i] for i in rows),
            tuple(self.bodies[i] for i in rows) if self.bodies else (),
            self.torsions[rows],
            self.compliances[rows],
        )

    @property
    def exact(self) -> bool:
        """Some contact has an exact friction cone (``edges: exact``)."""
        return EXACT in self.edges


def _merged(scn: Scenario, body: str, name: str) -> Any:
    """A ``friction`` value of ``body`` (a finger or "palm"): its override, else the default."""
    o = scn.friction.contacts.get(body)
    value = None if o is None else getattr(o, name)
    return getattr(scn.friction.default, name) if value is None else value


def contact_params(scn: Scenario, body: str) -> tuple[float, float, int, float]:
    """μ, force limit, edges and torsion of the contacts of ``body`` (a finger or "palm"):
    its override in ``friction.contacts``, else the default. A frictionless contact has μ = 0,
    a point or frictionless one no torsion."""
    model, edges = _merged(scn, body, "model"), _merged(scn, body, "edges")
    mu = 0.0 if model == "frictionless" else _merged(scn, body, "mu")
    torsion = _merged(scn, body, "torsion") if model == "soft" else 0.0
    problem = contact_model_problem(model, edges, torsion)
    if problem is not None:
        raise InputError(f"{scn.where('friction', 'contacts', body)}{problem}")
    return float(mu), float(_merged(scn, body, "force_limit")), edge_count(edges), float(torsion)


def pad_compliance(scn: Scenario) -> dict[str, float]:
    """Per finger name, how far its pad gives under its force limit (a length; 0: rigid). A
    compliance set for the palm or a link is refused: only a finger's pad gives."""
    fingers = {f.name for f in scn.hand.fingers}
    for key, entry in scn.friction.contacts.items():
        if entry.compliance and key not in fingers:
            raise InputError(
                f"{scn.where('friction', 'contacts', key, 'compliance')}only a finger's pad "
                "gives (the palm and the links touch as rigid bodies): set the compliance on "
                "the fingers, or in friction.default"
            )
    return {f.name: float(_merged(scn, f.name, "compliance")) for f in scn.hand.fingers}


def patch_rules(scn: Scenario, collision_tolerance: float) -> tuple[PatchTolerance | None, ...]:
    """Per finger, how its tip's flat face makes a contact patch, or None where it makes none:
    ``patch: false``, or the exact cone (a patch takes a pyramid)."""
    out: list[PatchTolerance | None] = []
    gives = pad_compliance(scn)
    for finger in scn.hand.fingers:
        if not _merged(scn, finger.name, "patch") or _merged(scn, finger.name, "edges") == "exact":
            out.append(None)
            continue
        gap, angle = (
            _merged(scn, finger.name, "patch_gap"),
            _merged(scn, finger.name, "patch_angle"),
        )
        out.append(
            PatchTolerance(
                float(collision_tolerance if gap is None else gap),
                None if angle is None else float(angle),
                gives[finger.name],
            )
        )
    return tuple(out)


def edge_count(edges: int | str) -> int:
    """A pyramid's edge count, or EXACT for ``edges: exact``."""
    return EXACT if edges == "exact" else int(edges)


def hand_friction(scn: Scenario) -> Friction:
    """The friction of a scenario's hand: one entry per finger in order, then the palm, then
    each link that ``friction.contacts`` names (where links touch: a contact on such a link
    takes its entry, any other its finger's)."""
    contacts = [f.name for f in scn.hand.fingers] + ["palm"]
    contacts += [k for k in scn.friction.contacts if k not in contacts]
    mu, limit, edges, torsion = zip(*(contact_params(scn, name) for name in contacts), strict=True)
    gives = pad_compliance(scn)
    return Friction(
        np.array(mu),
        np.array(limit),
        tuple(edges),
        tuple(contacts),
        np.array(torsion),
        np.array([gives.get(name, 0.0) for name in contacts]),
    )


def record_friction(
    contacts: tuple[ContactRecord, ...] | list[ContactRecord], scn: Scenario
) -> Friction:
    """The friction of a saved grasp's contacts: each record's own values, else its body's entry
    in the scenario, else the default; a contact with no body is named "contact N". A finger's
    contact takes its pad's compliance (the palm's is rigid)."""
    mu, limit, edges, torsion, bodies, give = [], [], [], [], [], []
    gives = pad_compliance(scn)
    for k, c in enumerate(contacts):
        own = c.link is not None and c.link in scn.friction.contacts
        base = contact_params(scn, c.link if own and c.link else c.body or "")
        mu.append(base[0] if c.mu is None else c.mu)
        limit.append(base[1] if c.force_limit is None else c.force_limit)
        edges.append(base[2] if c.edges is None else edge_count(c.edges))
        torsion.append(base[3])
        bodies.append(c.body or f"contact {k + 1}")
        give.append(gives.get(c.body or "", 0.0))
    return Friction(
        np.array(mu),
        np.array(limit),
        tuple(edges),
        tuple(bodies),
        np.array(torsion),
        np.array(give),
    )
