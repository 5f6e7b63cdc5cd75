"""The README's pictures of grasp view: the shipped gripper and the Allegro hand on the mug,
planned with --view and opened in the tests' browser (Debian's headless Chromium, offline).

    python docs/view_screenshots.py   # docs/view-gripper-mug.png, docs/view-allegro-mug.png
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from browser import visit  # noqa: E402  (the tests' browser)

SHOTS = {"gripper": "view-gripper-mug.png", "allegro_mug": "view-allegro-mug.png"}


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for scenario, png in SHOTS.items():
            out = Path(tmp) / scenario
            subprocess.run(
                ["grasp", "plan", str(ROOT / "scenarios" / f"{scenario}.yaml"), "-o", str(out)]
                + ["-q", "--view"],
                check=True,
            )
            with visit(out / "view.html", width=1400, height=860) as seen:
                if seen.errors:
                    raise SystemExit(f"{scenario}: the page logged errors: {seen.errors}")
                seen.page.screenshot(path=str(ROOT / "docs" / png))
            print(f"wrote docs/{png}")


if __name__ == "__main__":
    main()
