"""The physical units the tool must know: where it computes in SI (the simulator, motion tasks),
the scenario's ``units.length`` and ``units.force`` say what its numbers are."""

from __future__ import annotations

from grasp_cli.errors import InputError
from grasp_cli.model.scenario import Scenario

#: metres per unit of length in ``units.length``
LENGTHS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "um": 1e-6, "in": 0.0254, "ft": 0.3048}
#: newtons per unit of force in ``units.force``
FORCES = {"N": 1.0, "mN": 0.001, "kN": 1000.0}


def unit_scale(scn: Scenario, key: str, who: str) -> tuple[float, str]:
    """SI units per scenario unit of ``key`` ("length" or "force"), and the unit as read (metres
    and newtons when the scenario names none). ``who`` needs it, for the message."""
    table, default = (LENGTHS, "m") if key == "length" else (FORCES, "N")
    name = scn.units.get(key)
    if name is None:
        return table[default], f"{default} (assumed: the scenario's units name no {key})"
    if name not in table:
        raise InputError(
            f"{scn.where('units', key)}{who} needs to know the {key} unit; {name!r} is "
            f"not one of {sorted(table)}"
        )
    return table[name], name
