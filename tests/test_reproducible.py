"""The same answers on every machine: the shipped scenarios planned with perturbed arithmetic
(numpy's SIMD paths off, one or two BLAS threads, the search's hand poses moved by one ulp) agree
with their golden results, borderline decisions set aside (grasp_cli/comparison.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from golden_results import GOLDEN, SCENARIOS, compare

RUNNER = Path(__file__).resolve().parent / "perturbed_run.py"


def _dispatched_simd() -> str:
    """The SIMD feature groups numpy dispatches to on this machine (beyond its baseline)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return " ".join(f for f in __cpu_dispatch__ if __cpu_features__.get(f))


BLAS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
VARIANTS: dict[str, tuple[dict[str, str], list[str]]] = {
    "no-simd": ({"NPY_DISABLE_CPU_FEATURES": _dispatched_simd()}, []),
    "blas-1": (dict.fromkeys(BLAS, "1"), []),
    "blas-2": (dict.fromkeys(BLAS, "2"), []),
    "ulp+1": ({}, ["--ulp", "1"]),
    "ulp-1": ({}, ["--ulp", "-1"]),
}
QUICK = {("gripper", "ulp+1"), ("bulb", "no-simd"), ("mug", "ulp-1")}


def _cases() -> list[object]:
    return [
        (name, variant)
        if (name, variant) in QUICK
        else pytest.param(name, variant, marks=pytest.mark.slow)
        for name in SCENARIOS
        for variant in VARIANTS
    ]


@pytest.mark.parametrize(("name", "variant"), _cases())
def test_perturbed_arithmetic_keeps_the_golden_results(name: str, variant: str) -> None:
    env, args = VARIANTS[variant]
    if variant == "no-simd" and not env["NPY_DISABLE_CPU_FEATURES"]:
        pytest.skip("numpy dispatches no SIMD paths beyond its baseline on this machine")
    done = subprocess.run(
        [sys.executable, str(RUNNER), name, *args],
        capture_output=True,
        text=True,
        env=os.environ | env,
        timeout=900,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    expected = json.loads((GOLDEN / f"{name}.json").read_text())
    problems = compare(expected, json.loads(done.stdout), name)
    assert not problems, f"{variant} moved results:\n" + "\n".join(problems[:40])


def test_no_simd_switches_numpy_off_its_dispatched_paths() -> None:
    """The perturbation is real: numpy in the child reports the features as missing."""
    features = _dispatched_simd()
    if not features:
        pytest.skip("numpy dispatches no SIMD paths beyond its baseline on this machine")
    code = (
        "from numpy._core._multiarray_umath import __cpu_features__ as f;"
        f"print(all(not f[n] for n in {features.split()!r}))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=os.environ | {"NPY_DISABLE_CPU_FEATURES": features},
        check=True,
    )
    assert done.stdout.strip() == "True"
