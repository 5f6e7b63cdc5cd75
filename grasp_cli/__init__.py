"""grasp: task-oriented grasp planning for robot hands on objects made of convex parts.

The Python API (:mod:`grasp_cli.api`) is here, loaded on first use so that the command line
starts without it: ``grasp_cli.plan``, ``load_scenario``, ``load_plan``, ``score``, ``verify``,
``export``."""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: the API's names, found in grasp_cli.api when first asked for
API = ("load_scenario", "load_plan", "plan", "score", "verify", "export", "PlanResult",
       "PlannedGrasp", "Posture")  # fmt: skip


def __getattr__(name: str) -> Any:
    if name in API:  # by name, so the package's own floor imports nothing (tests/test_layout.py)
        return getattr(importlib.import_module("grasp_cli.api"), name)
    raise AttributeError(f"module 'grasp_cli' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *API])
