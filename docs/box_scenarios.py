"""The shipped gripper on public box-like meshes: scenarios/gripper.yaml with only the object
changed (``convex: hull``), for ``docs/verify_study.py`` and the patch rows of docs/method.md.

    python docs/box_scenarios.py YCB_OBJECTS PYBULLET_DATA -o OUT
        [--compliance M] [--mesh NAME=PATH[:SCALE] ...] [--only NAME ...]

YCB_OBJECTS is pybullet-object-models' ``pybullet_object_models/ycb_objects`` folder (the YCB
scans, in m), PYBULLET_DATA pybullet's data folder (``python -c "import pybullet_data;
print(pybullet_data.getDataPath())"``: its wooden block, domino and toy brick). ``--compliance``
sets the pads' ``friction.default.compliance`` (m; default gripper.yaml's own, 9.2e-5 for its
30 Shore A silicone: docs/method.md, "Pads that give"; 0 for rigid pads); ``--mesh`` adds
another mesh (the YCB sugar box of Drake's RobotLocomotion/models:
``sugar=ycb/meshes/004_sugar_box_textured.obj``), ``--only`` keeps the named ones. Prints the
written paths.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
YCB = ["YcbCrackerBox", "YcbGelatinBox", "YcbPottedMeatCan", "YcbFoamBrick"]
#: pybullet_data meshes and the scale that makes them a wooden block (a 50 mm cube), a domino and
#: a toy brick (32 × 23 × 32 mm, its studs on top)
DATA = {
    "jenga": ("jenga/jenga.obj", 0.05),
    "domino": ("domino/domino.obj", 1.0),
    "lego": ("lego/lego.obj", 0.1),
}


def write(name: str, mesh: Path, scale: float, out: Path, compliance: float | None = None) -> Path:
    """gripper.yaml with the object replaced by one mesh part (its convex hull), its pads giving
    by ``compliance`` (m; None: gripper.yaml's own, 0: rigid)."""
    scenario = yaml.safe_load((ROOT / "scenarios" / "gripper.yaml").read_text())
    scenario["name"] = f"gripper_{name}"
    scenario["description"] = f"The shipped gripper on {mesh.name} ({name})"
    scenario["object"] = {
        "parts": [
            {"name": name, "kind": "mesh", "file": str(mesh.resolve()), "scale": scale,
             "convex": "hull"}
        ]
    }  # fmt: skip
    if compliance is not None:
        scenario["friction"]["default"]["compliance"] = compliance
    hand = scenario["hand"]
    hand["urdf"]["file"] = str((ROOT / "scenarios" / hand["urdf"]["file"]).resolve())
    path = out / f"gripper_{name}.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False, allow_unicode=True))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ycb", type=Path)
    parser.add_argument("data", type=Path)
    parser.add_argument("-o", "--output", type=Path, default=Path("grasp-out/boxes"))
    parser.add_argument("--compliance", type=float, default=None)
    parser.add_argument("--mesh", action="append", default=[], metavar="NAME=PATH[:SCALE]")
    parser.add_argument("--only", action="append", default=[], metavar="NAME")
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    meshes = {name: (args.ycb / name / "textured_simple_reoriented.obj", 1.0) for name in YCB}
    meshes |= {name: (args.data / file, scale) for name, (file, scale) in DATA.items()}
    for extra in args.mesh:
        name, _, rest = extra.partition("=")
        path, _, scale = rest.partition(":")
        meshes[name] = (Path(path), float(scale or 1.0))
    for name, (mesh, scale) in meshes.items():
        if not args.only or name in args.only:
            print(write(name, mesh, scale, args.output, args.compliance))


if __name__ == "__main__":
    main()
