"""The hand's ``touch`` section: which fingers a grasp needs touching, and where the others stand.

Without it every finger's tip touches (the paper's rule)::

    hand:
      touch:
        at_least: 3          # contacts a grasp needs: fingers that touch, and the palm
        fingers: [thumb]     # fingers that must touch (default: none in particular)
        idle: closed         # where a finger that touches nothing stands: closed | open
        links: true          # any link may touch, the way a hand closes (GraspIt!'s rule)
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from grasp_cli.model.validation import StrictModel


class TouchModel(StrictModel):
    """Which fingers a grasp needs touching. A finger not named in ``fingers`` may touch nothing:
    it then closes to its bound β.hi clear of the object all the way (``idle: closed``, the way
    a hand closes: every finger until it touches or reaches its limit), or stays at β.lo
    (``idle: open``); its links are checked against the object and the other fingers."""

    at_least: int | None = Field(
        None,
        ge=1,
        description="the fewest contacts a grasp may have: fingers that touch (with links: "
        "every contact of every finger), and the palm where it touches (default: every finger "
        "touches)",
    )
    fingers: list[str] = Field(
        default_factory=list, description="fingers that must touch in every grasp (e.g. the thumb)"
    )
    idle: Literal["closed", "open"] = Field(
        "closed",
        description="where a finger that touches nothing stands: closed (at beta.hi, having met "
        "nothing as it closed) or open (at beta.lo)",
    )
    links: bool = Field(
        False,
        description="any link may touch: each finger closes from beta.lo until one of its "
        "links meets the object; that link is a contact and stops the joints before it, the "
        "joints after it close on until their links touch or reach beta.hi (GraspIt!'s "
        "closing); off: only the fingertip touches, and a link that meets the object rules "
        "the grasp out",
    )
