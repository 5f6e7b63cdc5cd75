"""Array type aliases used across the package."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from grasp_cli import sizes

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]


def row_chunks(rows: int, width: int) -> list[slice]:
    """Slices of ``rows`` so that each block × ``width`` stays under ``sizes.CHUNK_ELEMENTS``."""
    step = max(1, sizes.CHUNK_ELEMENTS // max(width, 1))
    return [slice(start, min(start + step, rows)) for start in range(0, rows, step)]


def first_of_runs(order: IntArray, key: IntArray) -> IntArray:
    """The first index of each run of equal ``key`` along ``order`` (an ordering that groups
    equal keys, e.g. a lexsort with ``key`` last): the best of each group. -> (groups,)"""
    grouped = key[order]
    return order[np.flatnonzero(np.r_[True, grouped[1:] != grouped[:-1]])]
