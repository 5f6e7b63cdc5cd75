"""The quick tier: ``pytest -m "not slow"`` runs a sample of the largest parametrized checks
(every n-th case), the full suite runs all of them."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pytest


def tiered(cases: Sequence[Any], every: int) -> list[Any]:
    """``cases`` for ``pytest.mark.parametrize``, all but every ``every``-th one marked slow."""
    return [
        case if k % every == 0 else pytest.param(*_values(case), marks=pytest.mark.slow)
        for k, case in enumerate(cases)
    ]


def _values(case: Any) -> tuple[Any, ...]:
    return tuple(case) if isinstance(case, tuple) else (case,)
