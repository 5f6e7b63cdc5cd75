"""A picture of one simulated trial: how far the object moved at each sample, beside the planned
σ of that sample (``grasp verify --plot``)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.files import write_atomic
from grasp_cli.sim.trial import Trial

#: the picture's vertical axis ends here at most (a Q of 40 would flatten the rest)
CLIP = 3.0


def draw_trial(path: Path, title: str, trial: Trial, sigma: FloatArray, kind: str) -> None:
    """The object's motion relative to the held limits and the planned σ, per sample, on one
    axis: 1 is where the planner puts a contact at its limit and where the test stops holding.

    sigma : (K,) the planner's σ at each sample (−1 where it cannot balance)"""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.2), dpi=110)
    samples = np.arange(len(sigma))
    motion = np.full((len(sigma), 2), np.nan)
    if trial.motion:
        motion[: len(trial.motion)] = np.array(trial.motion)
    style = {"marker": "o", "ms": 3, "ls": "none"} if kind == "box" else {"lw": 1.4}
    balanced = np.where(sigma >= 0, sigma, np.nan)
    ax.plot(
        samples,
        balanced,
        color="#e3a857",
        alpha=0.9,
        label="planned σ (1: a contact at its limit)",
        **style,
    )
    ax.plot(samples, motion[:, 0], color="#2a6fdb", label="displacement / its limit", **style)
    ax.plot(samples, motion[:, 1], color="#7b3fb5", label="rotation / its limit", **style)
    ax.axhline(1.0, color="#555555", lw=0.8, ls="--")
    if trial.slip_sample is not None:
        ax.axvline(trial.slip_sample, color="#d62728", lw=1.2, label="slipped")
    ax.set_xlabel("box vertex" if kind == "box" else "sample")
    ax.set_ylabel("relative to the limit (1: the edge)")
    values = np.concatenate([balanced, motion.ravel()])
    top = float(np.nanmax(values)) if np.any(np.isfinite(values)) else 1.0
    ax.set_ylim(0.0, min(max(1.25, 1.05 * top), CLIP))  # larger values run off the top
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4, fontsize=8, frameon=False)
    verdict = "held" if trial.held else ("did not settle" if not trial.settled else "slipped")
    ax.set_title(f"{title}: {verdict}", fontsize=11)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    write_atomic(path, buffer.getvalue())
