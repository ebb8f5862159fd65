"""Certified workspaces: feasibility proved over continuous boxes of poses.

A grid sweep decides feasibility at sample poses and colours the space between them
by hope.  :func:`certify` instead proves, for each box of a branch-and-bound
subdivision of a region of positions, that **every** pose in the box is feasible
(``"feasible"``), that **no** pose in it is (``"infeasible"``: one condition fails
everywhere in the box), or leaves it ``"undetermined"`` once it is narrower than
``min_width``.  Rounding can only make a box undetermined, never wrong: every
quantity is enclosed with outward-rounded interval arithmetic
(:mod:`polycdpr.interval`).

This module is the branch and bound; the box tests and the result live in their own
modules and every name is importable from here:

* :mod:`polycdpr.workspace._box_enclosures`: the Jacobian rows and support functions
  enclosed over boxes (:func:`jacobian_enclosure`);
* :mod:`polycdpr.workspace._box_twist`: the twist box test (:func:`twist_box_status`);
* :mod:`polycdpr.workspace._box_wrench`: the wrench box test (:func:`wrench_box_status`);
* :mod:`polycdpr.workspace.certified_result`: :class:`CertifiedWorkspace`.

Conditions are read through their attributes (duck typing), so that any object
with them works:

* a **twist** condition has ``rts`` (required twist set) and ``acvs`` (available
  cable velocity set; ``None``: the box of ``robot.velocity_limits``);
* a **wrench** condition has ``rws`` (required wrench set), ``tensions`` (a box;
  ``None``: ``robot.tension_limits``) and ``gravity`` (add the platform weight);
* a **dynamic** condition (:func:`polycdpr.dynamics.dynamic_condition`) has
  ``accelerations``, ``twists``, ``tensions``, ``gravity``, ``external`` and ``g``: at a
  constant orientation its required wrench set does not depend on the position, so it
  is certified as the wrench condition of that set.  Where that set is an enclosure
  (enclosed velocity terms of a rotating platform) "feasible" stays rigorous and no
  box is called infeasible by this condition (a proof about the enclosure is none
  about the set);
* any other condition brings its own box test, ``box_test(robot)``, with ``cost`` and
  ``status(boxes, tol) -> (feasible, infeasible)`` over the enclosures of a block of
  boxes (:func:`polycdpr.workspace.length_condition`: cable lengths).

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist feasibility analysis of
cable-driven parallel robots", CableCon 2017 (eq. (13): the support of the RTS along
each Jacobian row against its limit).
M. Gouttefarde, D. Daney, J.-P. Merlet, "Interval-analysis-based determination of the
wrench-feasible workspace of parallel cable-driven robots", IEEE T-RO 27(1), 2011.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import check_robot
from polycdpr.interval import Interval
from polycdpr.robot.protocol import Robot
from polycdpr.sets.zonotope import Zonotope
from polycdpr.workspace._box_enclosures import _Boxes, _check_model, jacobian_enclosure
from polycdpr.workspace._box_enclosures import _enclose as _enclose
from polycdpr.workspace._box_enclosures import _orientation as _orientation
from polycdpr.workspace._box_enclosures import _rotated_attachments as _rotated_attachments
from polycdpr.workspace._box_twist import _Twist as _Twist
from polycdpr.workspace._box_twist import twist_box_status
from polycdpr.workspace._box_wrench import _Wrench, wrench_box_status
from polycdpr.workspace.certified_result import STATUSES, CertifiedWorkspace

__all__ = [
    "STATUSES",
    "CertifiedWorkspace",
    "TwistConditionLike",
    "WrenchConditionLike",
    "certify",
    "jacobian_enclosure",
    "twist_box_status",
    "wrench_box_status",
]

Array = NDArray[np.float64]
Bool = NDArray[np.bool_]
Progress = Callable[[int, float, float], Any]

#: boxes evaluated per array computation (bounds the memory of one level)
BLOCK = 16384
#: interval values computed per block by the per-vertex twist ranges
BLOCK_VALUES = 4_000_000


class TwistConditionLike(Protocol):
    """What :func:`certify` reads from a twist condition."""

    rts: Any
    acvs: Any


class WrenchConditionLike(Protocol):
    """What :func:`certify` reads from a wrench condition."""

    rws: Any
    tensions: Any
    gravity: bool

# --------------------------------------------------------------------------------------
# Branch and bound
# --------------------------------------------------------------------------------------


def _frame(robot: Robot) -> Array:
    """(dp, 2): the bounding box of the exit points and of ``robot.workspace_bounds``."""
    fb = np.array(robot.frame_bounds, dtype=np.float64)
    wb = getattr(robot, "workspace_bounds", None)
    if wb is not None:
        wb = np.asarray(wb, dtype=np.float64)
        fb = np.stack([np.minimum(fb[:, 0], wb[:, 0]), np.maximum(fb[:, 1], wb[:, 1])], axis=1)
    return fb


def _region(robot: Robot, region: Any) -> tuple[Array, Array]:
    """The region checked against the robot's frame (and the robot against the model the
    enclosures assume: every caller encloses the Jacobian over the region)."""
    _check_model(robot)
    try:
        lo_r, hi_r = region
    except (TypeError, ValueError):
        raise InvalidInputError(
            "region must be a pair (lo, hi) of position arrays, e.g. ([0, 0], [3.5, 2.5])"
        ) from None
    dp = robot.dp
    lo = as_finite("region", lo_r).reshape(-1)
    hi = as_finite("region", hi_r).reshape(-1)
    if lo.shape != (dp,) or hi.shape != (dp,):
        raise InvalidInputError(
            f"region must be (lo, hi) with lo and hi of length {dp}, got {lo.shape} and {hi.shape}"
        )
    if not (lo < hi).all():
        k = int(np.flatnonzero(~(lo < hi))[0])
        raise InvalidInputError(
            f"region is empty: lo[{k}] = {lo[k]!r} is not below hi[{k}] = {hi[k]!r}"
        )
    fb = _frame(robot)
    if (lo < fb[:, 0]).any() or (hi > fb[:, 1]).any():
        box = " x ".join(f"[{a:g}, {b:g}]" for a, b in fb)
        raise InvalidInputError(
            f"region must lie inside the frame of robot {robot.name!r} (the box of its exit "
            f"points and workspace_bounds, {box} m)"
        )
    return lo, hi


def _with_external(c: Any) -> Any:
    """The condition's RWS shifted by its constant external wrench (``W tau + w_e + w = 0``
    for every w: the cables see ``rws + w_e``)."""
    we = getattr(c, "external_wrench", None)
    if we is None:
        return c.rws
    we = as_finite("external_wrench", we)
    if we.ndim != 1:
        raise InvalidInputError(
            "certify: a wrench condition's external_wrench must be one constant wrench (n,), "
            f"got shape {we.shape}"
        )
    z = c.rws.as_zonotope()
    if z is None:
        raise InvalidInputError(
            f"certify: an external wrench with a {type(c.rws).__name__} RWS is not supported; "
            "give the RWS already shifted by it"
        )
    return Zonotope(z[0] + we, z[1])


def _dynamic_rws(robot: Robot, c: Any, ori: Any) -> tuple[Any, bool]:
    """A dynamic condition's required wrench set, in the wrench-module sign convention.

    At a constant orientation the mass matrix, the bias wrench and the weight's wrench
    (moment about the platform origin) do not depend on the position, so one required
    wrench set (:func:`polycdpr.dynamics.required_wrench_set`, an enclosure when not
    exact) holds over every box: the condition is a wrench condition with that RWS,
    gravity already in it.  Returns the RWS and whether it is exact.
    """
    from polycdpr import dynamics

    if isinstance(ori, Interval):
        if not (ori.lo == ori.hi).all():
            raise InvalidInputError(
                "certify: a dynamic condition needs one orientation angle, not a range "
                "(the required wrench set depends on the orientation)"
            )
        ori = float(ori.lo)
    grav = bool(getattr(c, "gravity", True))
    req = dynamics.required_wrench_set(
        robot, (np.zeros(robot.dp), ori), c.accelerations, getattr(c, "twists", None),
        getattr(c, "external", None), gravity=grav, g=float(getattr(c, "g", 9.81)),
    )
    return req.rws, bool(req.exact)


@dataclass(frozen=True)
class _FeasibleOnly:
    """A box test whose infeasibility proofs are dropped: they would be about an
    enclosure of the required set, not about the set itself."""

    spec: Any
    cost = 1

    def status(self, boxes: _Boxes, tol: float | None) -> tuple[Bool, Bool]:
        f, _ = self.spec.status(boxes, tol)
        return f, np.zeros_like(f)


def _conditions(robot: Robot, conditions: Any, ori: Any, rb: Interval | None) -> list[Any]:
    if any(hasattr(conditions, k) for k in ("rts", "rws", "accelerations", "box_test")):
        conditions = [conditions]
    try:
        items = list(conditions)
    except TypeError:
        raise InvalidInputError(
            "conditions must be a list of twist / wrench conditions"
        ) from None
    if not items:
        raise InvalidInputError("conditions must hold at least one condition")
    specs: list[Any] = []
    for c in items:
        kinds = [k for k in ("rts", "rws", "accelerations", "box_test") if hasattr(c, k)]
        if len(kinds) > 1:
            raise InvalidInputError(
                f"conditions: {type(c).__name__} has {', '.join(kinds)}: give a twist (rts), "
                "a wrench (rws), a dynamic (accelerations) and a length (box_test) condition "
                "separately"
            )
        if hasattr(c, "box_test"):  # a condition with its own box test (cable lengths)
            specs.append(c.box_test(robot))
        elif hasattr(c, "rts"):
            specs.append(_Twist.of(robot, c.rts, getattr(c, "acvs", None), rb))
        elif hasattr(c, "accelerations"):
            rws, exact = _dynamic_rws(robot, c, ori)
            spec = _Wrench.of(robot, rws, getattr(c, "tensions", None), False, ori)
            specs.append(spec if exact else _FeasibleOnly(spec))
        elif hasattr(c, "rws"):
            specs.append(_Wrench.of(robot, _with_external(c), getattr(c, "tensions", None),
                                    bool(getattr(c, "gravity", False)), ori))
        else:
            raise InvalidInputError(
                f"conditions: {type(c).__name__} is neither a twist condition (rts, acvs), "
                "a wrench condition (rws, tensions, gravity), a dynamic condition "
                "(accelerations, twists, tensions, gravity, external, g) nor one with "
                "box_test(robot)"
            )
    return specs


def _evaluate(robot: Robot, specs: list[Any], lo: Array, hi: Array, rb: Interval | None,
              tol: float | None) -> tuple[Bool, Bool]:
    feas = np.ones(lo.shape[0], dtype=bool)
    infeas = np.zeros(lo.shape[0], dtype=bool)
    # blocks small enough that the per-vertex ranges stay within a few hundred MB
    block = int(np.clip(BLOCK_VALUES // (robot.m * max(s.cost for s in specs)), 64, BLOCK))
    for start in range(0, lo.shape[0], block):
        sl = slice(start, start + block)
        boxes = _enclose(robot, lo[sl], hi[sl], rb)
        for spec in specs:
            f, i = spec.status(boxes, tol)
            feas[sl] &= f
            infeas[sl] |= i
    return feas & ~infeas, infeas


def certify(
    robot: Robot,
    region: Any,
    conditions: Any,
    *,
    orientation: Any = None,
    min_width: float | None = None,
    max_boxes: int = 1_000_000,
    tol: float | None = None,
    progress: Progress | None = None,
) -> CertifiedWorkspace:
    """Prove feasibility over a box of positions by branch and bound.

    Parameters
    ----------
    robot : CableRobot
    region : (lo, hi)
        The box of positions to certify, each of length ``robot.dp``, inside the robot's
        frame (the box of its exit points and ``workspace_bounds``).
    conditions : condition or sequence of conditions
        Twist conditions (attributes ``rts``, ``acvs``) and wrench conditions
        (``rws``, ``tensions``, ``gravity``), and dynamic conditions
        (:func:`polycdpr.dynamics.dynamic_condition`: its required wrench set, gravity
        included, is the same at every position of the constant orientation); a pose
        is feasible when it meets all.
    orientation : optional
        The constant orientation (see :func:`jacobian_enclosure`); for 1R2T a
        ``(lo, hi)`` pair certifies every angle of that range (it is not bisected;
        not with a dynamic condition, whose required set depends on the angle).
    min_width : float, optional
        Boxes whose widest side is below this (m) are left undetermined; by default
        1/128 of the region's widest side.
    max_boxes : int
        Upper bound on the number of boxes of the result; when the next bisection would
        exceed it, the open boxes are left undetermined (``truncated`` is then True).
    tol : float, optional
        The tolerance of the pointwise tests: an infeasibility proof must beat it.
    progress : callable, optional
        ``progress(level, proved_fraction, unproved_fraction)`` after each bisection
        level (fractions of the region's volume).

    Returns
    -------
    CertifiedWorkspace

    Algorithm
    ---------
    Branch and bound (Gouttefarde, Daney, Merlet, IEEE T-RO 27(1), 2011): every box of
    one level is tested at once (:func:`twist_box_status`, :func:`wrench_box_status`
    on shared Jacobian enclosures, in blocks of :data:`BLOCK` boxes); boxes that are
    neither proved feasible nor infeasible are bisected across their widest side.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from polycdpr import Box, load_robot
    >>> robot = load_robot("paper-planar")
    >>> cond = SimpleNamespace(rts=Box([-1, -1], [1, 1]), acvs=None)
    >>> cw = certify(robot, ([0.5, 0.3], [3.0, 2.0]), [cond], min_width=0.05)
    >>> 0.0 < cw.fraction("feasible") < 1.0
    True
    """
    check_robot("robot", robot)
    lo0, hi0 = _region(robot, region)
    if min_width is None:
        mw = float((hi0 - lo0).max()) / 128.0
    else:
        mw = float(as_finite("min_width", min_width, ndim=0))
        if not mw > 0.0:
            raise InvalidInputError(f"min_width must be positive, got {min_width!r}")
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, (int, np.integer)) or max_boxes < 1:
        raise InvalidInputError(f"max_boxes must be a positive integer, got {max_boxes!r}")
    if progress is not None and not callable(progress):
        raise InvalidInputError("progress must be callable or None")
    tolerance.rtol(tol)
    ori = _orientation(robot, orientation)
    rb = _rotated_attachments(robot, ori)
    specs = _conditions(robot, conditions, ori, rb)

    tree = _Tree(lo0.size)
    act_lo, act_hi = lo0[None].copy(), hi0[None].copy()
    act_node = np.array([0], dtype=np.int64)
    out_lo: list[Array] = []
    out_hi: list[Array] = []
    out_st: list[NDArray[np.int8]] = []
    n_final = 0
    truncated = False
    vol0 = float(np.prod(hi0 - lo0))
    proved = 0.0
    level = 0
    while act_lo.shape[0]:
        feas, infeas = _evaluate(robot, specs, act_lo, act_hi, rb, tol)
        width = act_hi - act_lo
        small = width.max(axis=1) < mw
        axis = np.argmax(width, axis=1)
        rows = np.arange(act_lo.shape[0])
        mid = act_lo[rows, axis] / 2.0 + act_hi[rows, axis] / 2.0
        splittable = (mid > act_lo[rows, axis]) & (mid < act_hi[rows, axis])
        open_ = ~feas & ~infeas & ~small & splittable
        if n_final + int((~open_).sum()) + 2 * int(open_.sum()) > max_boxes:
            truncated = bool(open_.any())
            open_[:] = False
        done = ~open_
        code = np.where(feas, 0, np.where(infeas, 1, 2)).astype(np.int8)[done]
        tree.leaves(act_node[done], n_final + np.arange(int(done.sum())))
        out_lo.append(act_lo[done])
        out_hi.append(act_hi[done])
        out_st.append(code)
        n_final += int(done.sum())
        proved += float(np.prod(width[done & (feas | infeas)], axis=1).sum())
        o = np.flatnonzero(open_)
        left, right = tree.split(act_node[o], axis[o], mid[o])
        lo_l, hi_l = act_lo[o].copy(), act_hi[o].copy()
        hi_l[np.arange(o.size), axis[o]] = mid[o]
        lo_r, hi_r = act_lo[o].copy(), act_hi[o].copy()
        lo_r[np.arange(o.size), axis[o]] = mid[o]
        act_lo = np.concatenate([lo_l, lo_r])
        act_hi = np.concatenate([hi_l, hi_r])
        act_node = np.concatenate([left, right])
        level += 1
        if progress is not None:
            progress(level, proved / vol0, max(0.0, 1.0 - proved / vol0))
    return CertifiedWorkspace(
        np.concatenate(out_lo), np.concatenate(out_hi),
        np.asarray(STATUSES)[np.concatenate(out_st)], (lo0, hi0),
        tree=tree.arrays(), truncated=truncated, min_width=mw,
    )


class _Tree:
    """The bisection tree (for point location): per node its split or its leaf box."""

    def __init__(self, d: int) -> None:
        self.axis: list[NDArray[np.int64]] = [np.array([-1])]
        self.value: list[Array] = [np.array([np.nan])]
        self.left: list[NDArray[np.int64]] = [np.array([-1])]
        self.leaf: list[NDArray[np.int64]] = [np.array([-1])]
        self.size = 1
        self._pending: dict[str, list[Any]] = {"split": [], "leaf": []}

    def split(self, nodes: NDArray[np.int64], axis: NDArray[np.int64], value: Array
              ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        k = nodes.size
        left = self.size + 2 * np.arange(k, dtype=np.int64)
        self.size += 2 * k
        for lst, val in ((self.axis, -1), (self.left, -1), (self.leaf, -1)):
            lst.append(np.full(2 * k, val, dtype=np.int64))
        self.value.append(np.full(2 * k, np.nan))
        self._pending["split"].append((nodes, axis, value, left))
        return left, left + 1

    def leaves(self, nodes: NDArray[np.int64], boxes: NDArray[np.int64]) -> None:
        self._pending["leaf"].append((nodes, boxes))

    def arrays(self) -> dict[str, NDArray[Any]]:
        axis = np.concatenate(self.axis)
        value = np.concatenate(self.value)
        left = np.concatenate(self.left)
        leaf = np.concatenate(self.leaf)
        for nodes, ax, val, lft in self._pending["split"]:
            axis[nodes], value[nodes], left[nodes] = ax, val, lft
        for nodes, boxes in self._pending["leaf"]:
            leaf[nodes] = boxes
        return {"axis": axis, "value": value, "left": left, "leaf": leaf}
