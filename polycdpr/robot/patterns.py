"""Motion patterns of cable robots: degrees of freedom and what a pose is.

A motion pattern fixes the number ``n`` of degrees of freedom, the dimension
``dp`` of the position vector and of the points ``a_i``, ``b_i``, and what an
orientation is:

========  ===  ==  ==================================================
pattern    n   dp  orientation
========  ===  ==  ==================================================
``2T``     2   2   none (planar point mass or translating platform)
``1R2T``   3   2   an angle about z (rad), scalar or (N,)
``3T``     3   3   none (spatial translation)
``3R3T``   6   3   a rotation matrix (3, 3), a batch (N, 3, 3) or a
                   :class:`scipy.spatial.transform.Rotation`
========  ===  ==  ==================================================

The twist is ``[linear velocity, angular velocity]`` (the angular velocity in
the base frame; a scalar rate about z for ``1R2T``); the wrench is
``[force, moment]`` with the moment about the platform origin.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from polycdpr.errors import InvalidInputError

__all__ = ["PATTERNS", "MotionPattern", "get_pattern"]

OrientationKind = Literal["none", "angle", "rotation"]


@dataclass(frozen=True)
class MotionPattern:
    """A motion pattern of a cable robot.

    Attributes
    ----------
    name : str
        ``"2T"``, ``"1R2T"``, ``"3T"`` or ``"3R3T"``.
    n : int
        Degrees of freedom (rows of the wrench matrix, columns of the Jacobian).
    dp : int
        Dimension of positions and of the points ``a_i``, ``b_i`` (2 planar, 3 spatial).
    orientation : {"none", "angle", "rotation"}
        What an orientation is for this pattern.
    """

    name: str
    n: int
    dp: int
    orientation: OrientationKind

    @property
    def planar(self) -> bool:
        """True for the planar patterns (``dp == 2``)."""
        return self.dp == 2

    @property
    def rotates(self) -> bool:
        """True when the platform has rotational degrees of freedom."""
        return self.orientation != "none"

    @property
    def n_rot(self) -> int:
        """Number of rotational degrees of freedom (0, 1 or 3)."""
        return self.n - self.dp


PATTERNS: dict[str, MotionPattern] = {
    "2T": MotionPattern("2T", 2, 2, "none"),
    "1R2T": MotionPattern("1R2T", 3, 2, "angle"),
    "3T": MotionPattern("3T", 3, 3, "none"),
    "3R3T": MotionPattern("3R3T", 6, 3, "rotation"),
}


def get_pattern(name: object) -> MotionPattern:
    """The :class:`MotionPattern` called ``name`` (a pattern object passes through)."""
    if isinstance(name, MotionPattern):
        return name
    if not isinstance(name, str) or name not in PATTERNS:
        raise InvalidInputError(
            f"motion_pattern must be one of {sorted(PATTERNS)}, got {name!r}"
        )
    return PATTERNS[name]
