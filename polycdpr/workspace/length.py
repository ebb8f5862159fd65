"""The cable length condition: every cable's length within its limits.

A winch holds a finite length of cable and cannot pay out less than the part that
stays on the drum: the robot's ``length_limits`` (m, 2) give, per cable, the shortest
and longest usable length.  :func:`length_condition` is the workspace condition of
those limits (:class:`~polycdpr.workspace.conditions.Condition`): it goes in a
:func:`~polycdpr.workspace.sweep` beside the twist and wrench conditions, in
:func:`~polycdpr.workspace.feasible_workspace` (``lengths=True``) and in
:func:`~polycdpr.workspace.certify` (an interval enclosure of the lengths over each box).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import interval as iv
from polycdpr import tolerance
from polycdpr._validation import as_finite, check_flag
from polycdpr.errors import InvalidInputError
from polycdpr.robot.protocol import Robot
from polycdpr.workspace.conditions import ConditionResult

__all__ = ["LengthCondition", "cable_length_text", "length_condition", "length_reasons"]

Array = NDArray[np.float64]
Bool = NDArray[np.bool_]


def _robot_limits(robot: Robot) -> Array:
    lim = getattr(robot, "length_limits", None)
    if lim is None:
        raise InvalidInputError(
            f"length_limits is None but robot {getattr(robot, 'name', '')!r} has no "
            "length_limits (give them to length_condition, CableRobot(length_limits=...) "
            "or in the robot file)"
        )
    return np.asarray(lim, dtype=np.float64)


def _check_limits(lim: Any, m: int | None) -> Array:
    L = as_finite("length_limits", lim)
    if L.ndim != 2 or L.shape[1] != 2 or (m is not None and L.shape[0] != m):
        rows = "m" if m is None else str(m)
        raise InvalidInputError(
            f"length_limits must have shape ({rows}, 2) (lo, hi per cable, m), got {L.shape}"
        )
    bad = np.flatnonzero((L[:, 0] < 0.0) | (L[:, 0] > L[:, 1]))
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(
            f"length_limits: cable {i + 1} has (lo, hi) = ({L[i, 0]:g}, {L[i, 1]:g}) m; "
            "need 0 <= lo <= hi"
        )
    return L


def _slack(robot: Robot, tol: float | None) -> float:
    """The absolute slack of the comparisons: ``rtol(tol)`` times the robot's size (the
    largest coordinate of its exit and attachment points), as
    :meth:`~polycdpr.robot.CableRobot.length_feasible` judges."""
    a = np.abs(np.asarray(robot.exit_points, dtype=np.float64))
    b = np.abs(np.asarray(robot.attachment_points, dtype=np.float64))
    scale = max(float(a.max(initial=0.0)), float(b.max(initial=0.0)), tolerance.TINY)
    return float(tolerance.threshold(tolerance.rtol(tol), scale))


def _pair(x: float, y: float) -> tuple[str, str]:
    """``x`` and ``y`` with the fewest significant digits (4 to 12) that tell them apart."""
    for digits in range(4, 13):
        a, b = f"{x:.{digits}g}", f"{y:.{digits}g}"
        if a != b:
            return a, b
    return f"{x:.17g}", f"{y:.17g}"


def cable_length_text(cable: int, length: float, lo: float, hi: float) -> str:
    """Why one cable (counted from 0) is outside its limits, for a person (from 1):
    ``"cable 3 too long: 6.2 m > 6 m"``; the digits tell the length from the limit.

    Examples
    --------
    >>> cable_length_text(0, 0.2, 0.5, 6.0)
    'cable 1 too short: 0.2 m < 0.5 m'
    """
    short = length < lo
    x, y = _pair(float(length), float(lo if short else hi))
    what, sign = ("short", "<") if short else ("long", ">")
    return f"cable {cable + 1} too {what}: {x} m {sign} {y} m"


def length_reasons(lengths: ArrayLike, limits: ArrayLike, infeasible: ArrayLike) -> list[str]:
    """Why the poses break their length limits, for a person.

    Parameters
    ----------
    lengths : array (N, m)
        Cable lengths (m).
    limits : array (m, 2)
        ``(lo, hi)`` per cable (m).
    infeasible : bool array (N,)
        The poses to explain.

    Returns
    -------
    list of str
        One string per pose: empty where ``infeasible`` is False, else the cable (from
        1) furthest outside its limits, e.g. ``"cable 3 too long: 6.2 m > 6 m"``.

    Examples
    --------
    >>> length_reasons([[1.0, 6.2]], [[0.5, 6.0], [0.5, 6.0]], [True])
    ['cable 2 too long: 6.2 m > 6 m']
    """
    L = np.atleast_2d(np.asarray(lengths, dtype=np.float64))
    lim = np.asarray(limits, dtype=np.float64)
    lo, hi = lim[:, 0], lim[:, 1]
    excess = np.maximum(lo - L, L - hi)
    out = [""] * L.shape[0]
    # strings only for the poses a person is shown
    for k in np.flatnonzero(np.asarray(infeasible, dtype=bool)).tolist():
        c = int(np.argmax(excess[k]))
        out[k] = cable_length_text(c, float(L[k, c]), float(lo[c]), float(hi[c]))
    return out


@dataclass(frozen=True)
class _LengthBoxTest:
    """The box test of :func:`polycdpr.workspace.certify` for the length limits."""

    lo: Array  # (m,)
    hi: Array  # (m,)
    slack: float
    cost = 1

    def status(self, boxes: Any, tol: float | None) -> tuple[Bool, Bool]:
        """(proved feasible, proved infeasible) per box from the enclosed cable vectors
        ``boxes.L`` (K, m, dp)."""
        N = iv.norm(boxes.L, axis=-1)  # (K, m): every length over the box lies in N
        feasible = np.asarray(((N.lo >= self.lo) & (N.hi <= self.hi)).all(axis=-1))
        # the pointwise test accepts an excess up to the slack: a proof of infeasibility
        # beats it everywhere in the box (twice, as the twist test does)
        beyond = (N.lo - self.hi > 2.0 * self.slack) | (self.lo - N.hi > 2.0 * self.slack)
        return feasible, np.asarray(beyond.any(axis=-1))


@dataclass(frozen=True)
class LengthCondition:
    """Cable lengths within their limits.  Build it with :func:`length_condition`.

    ``evaluate`` returns the margin in m (the smallest slack of a length to its
    limits; negative outside), the (k, m) violations of each cable's limits and
    ``metrics["cable_lengths"]`` (k, m).
    """

    length_limits: Array | None = None
    tol: float | None = None
    lengths: bool = True
    name: str = "length"
    units: str = "m"
    method: str = "cable-lengths"
    constraint: str = "cable"

    @property
    def metric_names(self) -> tuple[str, ...]:
        return ("cable_lengths",) if self.lengths else ()

    def limits(self, robot: Robot) -> Array:
        """The (m, 2) limits: the ones given, or ``robot.length_limits``."""
        lim = _robot_limits(robot) if self.length_limits is None else self.length_limits
        return _check_limits(lim, int(robot.m))

    def cable_lengths(self, robot: Robot, positions: Any, orientation: Any) -> Array:
        """The (k, m) cable lengths ``||a_i - p - R b_i||`` at the poses."""
        f = getattr(robot, "cable_lengths", None)
        if f is None:
            raise InvalidInputError(
                f"robot {getattr(robot, 'name', '')!r} has no cable_lengths(position, "
                "orientation): the length condition needs it"
            )
        L = np.asarray(f(positions, orientation, tol=self.tol), dtype=np.float64)
        return L.reshape(-1, int(robot.m))

    def evaluate(self, robot: Robot, positions: Array, orientation: Any) -> ConditionResult:
        """The length limits at the poses.

        Algorithm
        ---------
        The batched cable lengths ``l_i = ||a_i - p - R b_i||`` (eq. (1) of the seed
        paper) against ``(lo_i, hi_i)``: margin ``min_i min(l_i - lo_i, hi_i - l_i)``,
        cable i violated where ``max(lo_i - l_i, l_i - hi_i)`` exceeds the slack
        ``rtol(tol)`` times the robot's size (so a length on its limit is inside, as
        in :meth:`~polycdpr.robot.CableRobot.length_feasible`).
        """
        lim = self.limits(robot)
        L = self.cable_lengths(robot, positions, orientation)
        slack = _slack(robot, self.tol)
        excess = np.maximum(lim[:, 0] - L, L - lim[:, 1])  # (k, m)
        margin = -excess.max(axis=1)
        violations = excess > slack
        feasible: Bool = np.asarray(~violations.any(axis=1), dtype=np.bool_)
        return ConditionResult(feasible, margin, violations, self.method,
                               metrics={"cable_lengths": L} if self.lengths else {})

    def reasons(self, robot: Robot, result: Any) -> list[str]:
        """Why each pose of ``result`` (this condition's :class:`ConditionResult`)
        breaks the limits (:func:`length_reasons`)."""
        return length_reasons(result.metrics["cable_lengths"], self.limits(robot),
                              ~np.asarray(result.feasible, dtype=bool))

    def margin_scale(self, robot: Robot) -> float:
        return max(float(np.abs(self.limits(robot)).max(initial=0.0)), tolerance.TINY)

    def describe(self, robot: Robot) -> dict[str, Any]:
        return {"name": self.name, "kind": "length", "method": self.method,
                "units": self.units, "constraint": self.constraint, "tol": self.tol,
                "length_limits": self.limits(robot).tolist(),
                "length_limits_from": "robot.length_limits" if self.length_limits is None
                else "argument"}

    def box_test(self, robot: Robot) -> _LengthBoxTest:
        """The test :func:`polycdpr.workspace.certify` runs on each box of positions.

        Algorithm
        ---------
        Each cable vector ``a_i - p - R b_i`` enclosed over the box (outward-rounded
        interval arithmetic, :mod:`polycdpr.interval`), its norm enclosed by the exact
        range of the squares; a box is feasible when every enclosure lies within the
        limits, infeasible when one lies entirely beyond a limit by more than the
        pointwise slack.
        """
        lim = self.limits(robot)
        return _LengthBoxTest(lim[:, 0].copy(), lim[:, 1].copy(), _slack(robot, self.tol))


def length_condition(
    length_limits: ArrayLike | None = None, tol: float | None = None, *, lengths: bool = True,
) -> LengthCondition:
    """The cable length condition: every cable's length within its ``(lo, hi)`` limits.

    Parameters
    ----------
    length_limits : array_like (m, 2), optional
        Per-cable ``(lo, hi)`` lengths in m, ``0 <= lo <= hi``; None: the robot's
        ``length_limits`` (taken when the condition is evaluated).
    tol : float, optional
        Relative tolerance (:mod:`polycdpr.tolerance`): a length within ``rtol(tol)``
        times the robot's size of a limit counts as inside.
    lengths : bool
        Also give the cable lengths (``metrics["cable_lengths"]`` (N, m)).

    Returns
    -------
    LengthCondition
        Margin in m: the smallest slack of a cable length to its limits (negative by
        how far the worst cable is outside); violations (N, m): the cables outside.

    Algorithm
    ---------
    Batched cable lengths ``||a_i - p - R b_i||`` (seed paper, eq. (1)) compared with
    the limits; in :func:`~polycdpr.workspace.certify`, interval enclosures of those
    norms over each box (:meth:`LengthCondition.box_test`).

    Examples
    --------
    >>> from polycdpr import CableRobot, workspace
    >>> robot = CableRobot([[0, 0], [2, 0], [2, 2], [0, 2]], length_limits=[[0.5, 2.0]] * 4)
    >>> lc = workspace.length_condition()
    >>> res = lc.evaluate(robot, [[1.0, 1.0], [0.1, 0.1]], None)
    >>> res.feasible.tolist(), lc.reasons(robot, res)[1]
    ([True, False], 'cable 3 too long: 2.687 m > 2 m')
    """
    lim = None
    if length_limits is not None:
        lim = _check_limits(length_limits, None)
        lim.setflags(write=False)
    if tol is not None:
        tolerance.rtol(tol)  # refuses a bad tolerance here, not in the first chunk
    return LengthCondition(lim, tol, check_flag("lengths", lengths))
