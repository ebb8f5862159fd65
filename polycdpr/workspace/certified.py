"""Certified workspaces: feasibility proved over continuous boxes of poses.

A grid sweep decides feasibility at sample poses and colours the space between them
by hope.  :func:`certify` instead proves, for each box of a branch-and-bound
subdivision of a region of positions, that **every** pose in the box is feasible
(``"feasible"``), that **no** pose in it is (``"infeasible"``: one condition fails
everywhere in the box), or leaves it ``"undetermined"`` once it is narrower than
``min_width``.  Rounding can only make a box undetermined, never wrong: every
quantity is enclosed with outward-rounded interval arithmetic
(:mod:`polycdpr.interval`).

This module is about 1200 lines, over the house limit of ~600: the enclosures, the two
box tests, the branch and bound and its result are one algorithm read together; when
it moves into the ``polycdpr.workspace`` package, :class:`CertifiedWorkspace` (the last
third) can become a module of its own without other changes.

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

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import interval as iv
from polycdpr import tolerance
from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import check_robot, check_set, limits_box
from polycdpr.interval import Interval
from polycdpr.robot.protocol import Robot
from polycdpr.sets.zonotope import Zonotope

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

STATUSES = ("feasible", "infeasible", "undetermined")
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
# Enclosures of the Jacobian rows over boxes of positions
# --------------------------------------------------------------------------------------


def _orientation(robot: Robot, orientation: Any) -> Any:
    """The constant orientation as the enclosures need it.

    None for translation-only patterns; an angle Interval (scalar) for 1R2T; a (3, 3)
    rotation matrix for 3R3T.
    """
    kind = robot.pattern.orientation
    if kind == "none":
        if orientation is not None:
            raise InvalidInputError(
                f"orientation must be None for motion pattern {robot.motion_pattern!r}"
            )
        return None
    if kind == "angle":
        if orientation is None:
            return Interval(0.0)
        th = as_finite("orientation", orientation)
        if th.shape == ():
            return Interval(th)
        if th.shape == (2,) and th[0] <= th[1]:
            return Interval(th[0], th[1])
        raise InvalidInputError(
            "orientation must be an angle (rad) or a (lo, hi) pair of angles for "
            f"motion pattern '1R2T', got shape {th.shape}"
        )
    if orientation is None:
        return np.eye(3)
    from polycdpr.robot.rotations import as_rotation_matrices

    R, single = as_rotation_matrices(orientation, "orientation")
    if not single:
        raise InvalidInputError(
            "orientation must be one rotation (3, 3): it is constant over a box"
        )
    return R[0]


def _rotated_attachments(robot: Robot, ori: Any) -> Interval | None:
    """``R b_i`` enclosed, (m, dp); None for a point mass (all ``b_i`` zero)."""
    b = np.asarray(robot.attachment_points, dtype=np.float64)
    if not b.any():
        return None
    if robot.pattern.orientation == "none":
        return Interval(b)  # a translating platform: R = I
    if robot.pattern.orientation == "angle":
        c, s = iv.cos(ori), iv.sin(ori)
        return iv.stack([b[:, 0] * c - b[:, 1] * s, b[:, 0] * s + b[:, 1] * c], axis=-1)
    return iv.matmul(b, np.asarray(ori).T)


@dataclass(frozen=True)
class _Boxes:
    """One block of boxes: the enclosures every box test reads."""

    J: Interval  # (K, m, n) Jacobian rows
    singular: Bool  # (K,) some cable may have zero length
    L: Interval  # (K, m, dp) cable vectors l_i = a_i - p - R b_i


def _enclose(robot: Robot, lo: Array, hi: Array, rb: Interval | None) -> _Boxes:
    a = np.asarray(robot.exit_points, dtype=np.float64)
    P = Interval._raw(lo[:, None, :], hi[:, None, :])
    L = (a - P) if rb is None else ((Interval(a) - rb) - P)
    u, singular = iv.normalize(L)
    singular = np.asarray(singular.any(axis=-1))
    kind = robot.pattern.orientation
    if kind == "none":
        return _Boxes(-u, singular, L)
    if rb is None:
        zeros = Interval(np.zeros(u.shape[:-1] + ((1,) if kind == "angle" else (3,))))
        J = iv.stack([*(-u[..., k] for k in range(u.shape[-1])),
                      *(zeros[..., k] for k in range(zeros.shape[-1]))], axis=-1)
        return _Boxes(J, singular, L)
    rbk = rb[None]
    if kind == "angle":
        mz = rbk[..., 0] * u[..., 1] - rbk[..., 1] * u[..., 0]
        return _Boxes(-iv.stack([u[..., 0], u[..., 1], mz], axis=-1), singular, L)
    mom = iv.cross(iv.Interval._raw(np.broadcast_to(rbk.lo, u.shape),
                                    np.broadcast_to(rbk.hi, u.shape)), u)
    J = -iv.stack([*(u[..., k] for k in range(3)), *(mom[..., k] for k in range(3))], axis=-1)
    return _Boxes(J, singular, L)


def jacobian_enclosure(
    robot: Robot, lo: ArrayLike, hi: ArrayLike, orientation: Any = None
) -> tuple[Interval, Bool]:
    """Interval enclosures of the Jacobian over boxes of positions.

    Parameters
    ----------
    robot : CableRobot
    lo, hi : array_like (K, dp)
        The boxes of positions (rows).
    orientation : optional
        The constant orientation: None (2T, 3T; the reference orientation otherwise),
        an angle or a ``(lo, hi)`` pair of angles (1R2T), a rotation matrix (3R3T).

    Returns
    -------
    J : Interval (K, m, n)
        For every position in box k, ``robot.jacobian(position, orientation)`` lies in
        ``J[k]`` elementwise.
    singular : bool array (K,)
        Boxes where some cable may have zero length (``J`` is undefined there).

    Algorithm
    ---------
    Row i is ``-[d_i; (R b_i) × d_i]`` with ``d_i = l_i/||l_i||``, ``l_i = a_i - p - R b_i``
    (seed paper, eqs. (1), (2), (4), (6)).  ``l_i`` ranges over a box; the unit vector's
    componentwise range over that box is exact by monotonicity
    (:func:`polycdpr.interval.normalize`); ``R b_i`` (interval sine and cosine for
    1R2T) and the moment part use outward-rounded interval arithmetic.

    Examples
    --------
    >>> from polycdpr import load_robot
    >>> robot = load_robot("paper-planar")
    >>> J, sing = jacobian_enclosure(robot, [[1.0, 1.0]], [[1.1, 1.1]])
    >>> bool((J.lo <= robot.jacobian([1.05, 1.05])).all()), bool(sing[0])
    (True, False)
    """
    boxes, _ = _boxes(robot, lo, hi, orientation)
    return boxes.J, boxes.singular


def _boxes(robot: Robot, lo: ArrayLike, hi: ArrayLike, orientation: Any
           ) -> tuple[_Boxes, Interval | None]:
    check_robot("robot", robot)
    lo_a = as_finite("lo", lo)
    hi_a = as_finite("hi", hi)
    if lo_a.ndim != 2 or lo_a.shape[1] != robot.dp or hi_a.shape != lo_a.shape:
        raise InvalidInputError(
            f"lo and hi must both have shape (K, {robot.dp}), got {lo_a.shape} and {hi_a.shape}"
        )
    if (lo_a > hi_a).any():
        raise InvalidInputError("lo must not exceed hi")
    ori = _orientation(robot, orientation)
    rb = _rotated_attachments(robot, ori)
    return _enclose(robot, lo_a, hi_a, rb), rb


# --------------------------------------------------------------------------------------
# Support functions over interval directions
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Support:
    """A required set in the closed form its support function needs.

    ``kind``: ``"zonotope"`` (``c``, ``G``), ``"ellipsoid"`` (``c``, ``G`` = L) or
    ``"vertices"`` (``T`` rows).
    """

    kind: str
    c: Array | None = None
    G: Array | None = None
    T: Array | None = None

    @classmethod
    def of(cls, name: str, S: Any, dim: int) -> _Support:
        S = check_set(name, S, dim, f"the {'twist' if name == 'rts' else 'wrench'}", "")
        z = S.as_zonotope()
        if z is not None:
            return cls("zonotope", c=np.asarray(z[0], float), G=np.asarray(z[1], float))
        e = S.as_ellipsoid()
        if e is not None:
            return cls("ellipsoid", c=np.asarray(e[0], float), G=np.asarray(e[1], float))
        if not S.is_bounded():
            raise InvalidInputError(f"{name} must be bounded")
        T = np.asarray(S.to_v().vertices, dtype=np.float64).reshape(-1, dim)
        if T.shape[0] == 0:
            raise InvalidInputError(f"{name} is empty")
        return cls("vertices", T=T)

    def __call__(self, D: Interval) -> Interval:
        """``h(d) = max_{x in S} d·x`` enclosed for interval directions ``D`` (..., n)."""
        if self.kind == "vertices":
            assert self.T is not None
            return iv.matmul(D, self.T.T).max(axis=-1)
        assert self.c is not None and self.G is not None
        mid = iv.matmul(D, self.c[:, None])[..., 0]
        if self.G.shape[1] == 0:
            return mid
        DG = iv.matmul(D, self.G)
        if self.kind == "zonotope":
            return mid + DG.abs().sum(axis=-1)
        return mid + iv.norm(DG, axis=-1)


def _acvs_rows(acvs: Any, m: int) -> tuple[Array | None, Array]:
    """The ACVS as rows ``C l <= d``; ``C`` None for a box (rows ``[I; -I]``)."""
    S = check_set("acvs", acvs, m, "the cable velocity (rows of J)", "")
    box = S.as_box()
    if box is not None:
        return None, np.concatenate([np.asarray(box[1], float), -np.asarray(box[0], float)])
    H = S.to_h()
    A = np.asarray(H.A, float).reshape(-1, m)
    Aeq = np.asarray(H.Aeq, float).reshape(-1, m)
    C = np.vstack([A, Aeq, -Aeq])
    d = np.concatenate([np.asarray(H.b, float).reshape(-1), np.asarray(H.beq, float).reshape(-1),
                        -np.asarray(H.beq, float).reshape(-1)])
    return C, d


# --------------------------------------------------------------------------------------
# The box tests
# --------------------------------------------------------------------------------------


#: largest number of RTS vertices for the exact per-vertex ranges (a box in R^6 has 64)
MAX_VERTICES = 64


def _rts_points(rts: Any, sup: _Support) -> Interval | None:
    """Points whose convex hull is the RTS (a superset of its vertices), enclosed.

    None when there would be more than :data:`MAX_VERTICES` (then the support is
    bounded over the Jacobian enclosure instead).
    """
    box = rts.as_box()
    if box is not None:
        lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
        n = lo.size
        if 2**n > MAX_VERTICES:
            return None
        bits = ((np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1).astype(bool)
        return Interval(np.unique(np.where(bits, hi, lo), axis=0))
    if sup.kind == "vertices":
        assert sup.T is not None
        return Interval(sup.T) if sup.T.shape[0] <= MAX_VERTICES else None
    if sup.kind == "zonotope":
        assert sup.c is not None and sup.G is not None
        k = sup.G.shape[1]
        if 2**k > MAX_VERTICES:
            return None
        signs = 1.0 - 2.0 * ((np.arange(2**k)[:, None] >> np.arange(k)[None, :]) & 1)
        return sup.c + iv.matmul(signs, sup.G.T)  # every vertex is c + G s, s in {±1}^k
    return None


def _directions(T: Interval, rb: Interval | None, m: int, dp: int) -> tuple[Array, Array, bool]:
    """``w_ij = -(v_j + ω_j × R b_i)`` so that ``J_i t_j = w_ij · d_i``, as midpoints
    (m, V, dp) and radius sums (m, V); and whether the set of points is symmetric.

    Only the points with a positive first nonzero coordinate are kept when the set is
    symmetric about 0 (the others give the negated ranges).
    """
    sym = False
    if (T.lo == T.hi).all():
        pts = T.lo
        sym = {tuple(r) for r in pts} == {tuple(r) for r in -pts}
        if sym:
            first = np.array([r[np.flatnonzero(r)[0]] if r.any() else 0.0 for r in pts])
            T = T[first > 0.0]
    v = T[:, :dp]
    V = v.shape[0]
    if rb is None:
        w = Interval._raw(np.broadcast_to(-v.hi, (m, V, dp)), np.broadcast_to(-v.lo, (m, V, dp)))
    else:
        rbk = rb[:, None, :]  # (m, 1, dp)
        if dp == 2:
            om = T[:, 2][None, :]
            wr = iv.stack([-(om * rbk[..., 1]), om * rbk[..., 0]], axis=-1)
        else:
            om = T[:, 3:6][None, :, :]
            wr = iv.cross(Interval._raw(np.broadcast_to(om.lo, (m, V, 3)),
                                        np.broadcast_to(om.hi, (m, V, 3))),
                          Interval._raw(np.broadcast_to(rbk.lo, (m, V, 3)),
                                        np.broadcast_to(rbk.hi, (m, V, 3))))
        w = -(v[None] + wr)
    mid = w.mid
    rad = np.maximum(w.hi - mid, mid - w.lo)
    rsum = np.nextafter(rad.sum(axis=-1) * (1.0 + 1e-12), np.inf)
    return np.ascontiguousarray(mid), rsum, sym


@dataclass(frozen=True)
class _Twist:
    support: _Support
    C: Array | None
    d: Array
    W: Array | None = None  # (m, V, dp) directions of the exact per-vertex ranges
    W_rad: Array | None = None  # (m, V)
    symmetric: bool = False

    @classmethod
    def of(cls, robot: Robot, rts: Any, acvs: Any, rb: Interval | None = None) -> _Twist:
        if acvs is None:
            acvs = limits_box(robot, "velocity_limits", "acvs")
        C, d = _acvs_rows(acvs, robot.m)
        sup = _Support.of("rts", rts, robot.n)
        T = _rts_points(rts, sup)
        if T is None:
            return cls(sup, C, d)
        W, W_rad, sym = _directions(T, rb if robot.pattern.rotates else None, robot.m, robot.dp)
        return cls(sup, C, d, W, W_rad, sym)

    @property
    def cost(self) -> int:
        """Interval values per box and cable (to size blocks)."""
        return 1 if self.W is None else int(self.W.shape[1]) * 20

    def _hull_support(self, boxes: _Boxes) -> Interval:
        """``h_RTS(c_r J)`` over the Jacobian enclosure, (K, R): cheap, first order."""
        J = boxes.J
        if self.C is None:
            D = iv.stack([*(J[:, i] for i in range(J.shape[1])),
                          *(-J[:, i] for i in range(J.shape[1]))], axis=1)
        else:
            D = iv.matmul(self.C, J)
        return self.support(D)

    def _vertex_support(self, L: Interval) -> Interval:
        """``h_RTS(c_r J)`` from the exact ranges of every ``J_i t_j``, (K, R)."""
        assert self.W is not None and self.W_rad is not None
        # E[k, i, j]: the range of J_i t_j = w_ij · d_i over box k (exact up to rounding)
        E = iv.normalized_dot_range(L, self.W) + Interval(-self.W_rad, self.W_rad)
        if self.symmetric:
            E = Interval._raw(np.concatenate([E.lo, -E.hi], axis=-1),
                              np.concatenate([E.hi, -E.lo], axis=-1))
        if self.C is None:
            return Interval._raw(np.concatenate([E.lo.max(-1), -E.hi.min(-1)], axis=-1),
                                 np.concatenate([E.hi.max(-1), -E.lo.min(-1)], axis=-1))
        return iv.matmul(self.C, E).max(axis=-1)

    def _decide(self, S: Interval, tol: float | None) -> tuple[Bool, Bool]:
        feasible = np.asarray((S.hi <= self.d).all(axis=-1))
        # the pointwise test accepts a violation up to rtol * scale: a proof of
        # infeasibility must beat that slack everywhere in the box
        scale = np.maximum(S.mag.max(axis=-1, initial=0.0),
                           max(float(np.abs(self.d).max(initial=0.0)), tolerance.TINY))
        thr = 2.0 * tolerance.rtol(tol) * scale
        infeasible = np.asarray((S.lo - self.d > thr[:, None]).any(axis=-1))
        return feasible, infeasible

    def status(self, boxes: _Boxes, tol: float | None) -> tuple[Bool, Bool]:
        # the first-order test decides boxes far from the boundary; the exact per-vertex
        # ranges (when the RTS has few vertices) are computed for the others only
        feasible, infeasible = self._decide(self._hull_support(boxes), tol)
        ok = ~boxes.singular
        rest = np.flatnonzero(ok & ~feasible & ~infeasible)
        if self.W is not None and rest.size:
            f, i = self._decide(self._vertex_support(boxes.L[rest]), tol)
            feasible[rest] = f
            infeasible[rest] = i
        return feasible & ok, infeasible & ok


def twist_box_status(
    robot: Robot, lo: ArrayLike, hi: ArrayLike, rts: Any, acvs: Any = None, *,
    orientation: Any = None, tol: float | None = None,
) -> tuple[Bool, Bool]:
    """Whether the RTS is proved feasible / infeasible over each box of positions.

    Parameters
    ----------
    robot : CableRobot
    lo, hi : array_like (K, dp)
        Boxes of positions.
    rts : ConvexSet in R^n
        The required twist set: a Box, Zonotope, a set with ``as_ellipsoid()`` (Ball),
        or any bounded polytope (through its vertices).
    acvs : ConvexSet in R^m, optional
        A Box or any polytope; by default the box of ``robot.velocity_limits``.
    orientation : optional
        See :func:`jacobian_enclosure`.
    tol : float, optional
        The pointwise test's tolerance: a box is called infeasible only if its
        violation exceeds that slack everywhere.

    Returns
    -------
    proved_feasible, proved_infeasible : bool arrays (K,)
        ``proved_feasible[k]``: every pose of box k is twist feasible;
        ``proved_infeasible[k]``: none is.  Both False: undetermined.

    Algorithm
    ---------
    Seed paper, eq. (13): a pose is feasible iff ``h_RTS(c_r J) <= d_r`` for every row
    ``c_r l <= d_r`` of the ACVS.  The support ``h`` is evaluated in interval
    arithmetic over the enclosure of ``J`` (:func:`jacobian_enclosure`): its upper
    bound below ``d_r`` for every row proves the box feasible; its lower bound above
    ``d_r`` for one row proves it infeasible.

    Examples
    --------
    >>> from polycdpr import Box, load_robot
    >>> robot = load_robot("paper-planar")
    >>> f, i = twist_box_status(robot, [[1.6, 0.2]], [[1.9, 0.4]], Box([-1, -1], [1, 1]))
    >>> bool(f[0]), bool(i[0])
    (True, False)
    """
    boxes, rb = _boxes(robot, lo, hi, orientation)
    return _Twist.of(robot, rts, acvs, rb).status(boxes, tol)


@dataclass(frozen=True)
class _Wrench:
    support: _Support
    tau_lo: Array
    tau_hi: Array
    external: Interval | None
    points: Interval | None  # (V, n) points spanning the RWS (for the existence test)

    @classmethod
    def of(cls, robot: Robot, rws: Any, tensions: Any, gravity: bool, ori: Any) -> _Wrench:
        if robot.n not in (2, 3, 6):
            raise InvalidInputError(f"wrench certification: unsupported n = {robot.n}")
        if tensions is None:
            tensions = limits_box(robot, "tension_limits", "tensions")
        S = check_set("tensions", tensions, robot.m, "the tensions (columns of W)", "")
        box = S.as_box()
        if box is None:
            raise InvalidInputError("tensions must be a Box for wrench certification")
        ext = _gravity(robot, ori) if gravity else None
        sup = _Support.of("rws", rws, robot.n)
        return cls(sup, np.asarray(box[0], float), np.asarray(box[1], float), ext,
                   _rts_points(check_set("rws", rws, robot.n, "the wrench", ""), sup))

    cost = 1

    def _facets(self, nu: Interval, a: Interval, tol: float | None) -> tuple[Bool, Bool]:
        """``h_Q(±ν) <= h_AWS(±ν)`` for every normal: (all hold, one fails) per box."""
        K = a.shape[0]
        out_f = np.ones(K, dtype=bool)
        out_i = np.zeros(K, dtype=bool)
        rt = tolerance.lp_rtol(tol)
        for sign in (1.0, -1.0):
            s_a = a if sign > 0 else -a
            # h_AWS(nu) = sum_j max(a_j τlo_j, a_j τhi_j): the support of a box under W
            p_lo, p_hi = s_a * self.tau_lo, s_a * self.tau_hi
            hz = Interval._raw(np.maximum(p_lo.lo, p_hi.lo), np.maximum(p_lo.hi, p_hi.hi)
                               ).sum(axis=-1)
            snu = nu if sign > 0 else -nu
            # the cables produce -(w + w_e): h_Q(nu) = h_RWS(-nu) - nu·w_e
            hq = self.support(-snu)
            if self.external is not None:
                hq = hq - iv.dot(snu, self.external, axis=-1)
            f = hq - hz
            out_f &= (f.hi <= 0.0).all(axis=-1)
            scale = s_a.mag @ np.maximum(np.abs(self.tau_lo), np.abs(self.tau_hi)) + hq.mag
            out_i |= (f.lo > 2.0 * rt * np.maximum(scale, tolerance.TINY)).any(axis=-1)
        return out_f, out_i

    def _exists(self, w: Interval) -> Bool:
        """A tension vector exists for every RWS point at every pose of the box.

        ``τ = τ0 + X y`` with ``X`` a float right inverse of the centre's ``W``: when
        ``ρ = ||I - [W] X||_inf < 1``, ``[W] X y = q - [W] τ0`` has a solution with
        ``||y||_inf <= ||q - [W] τ0||_inf / (1 - ρ)`` for every ``W`` in ``[W]``
        (Neumann series; an interval Newton / Krawczyk-type existence test, Moore,
        Kearfott, Cloud 2009, Ch. 8), so ``|τ - τ0| <= |X| 1 ||y||_inf``.
        """
        K = w.shape[0]
        if self.points is None:
            return np.zeros(K, dtype=bool)
        WI = w.swapaxes(1, 2)  # (K, n, m)
        n = WI.shape[1]
        Wc = WI.mid
        try:
            X = np.linalg.pinv(Wc)  # (K, m, n)
        except np.linalg.LinAlgError:
            return np.zeros(K, dtype=bool)
        g = 4.0 * (n + WI.shape[2] + 2) * float(np.finfo(float).eps)
        E = Interval(np.eye(n)) - iv.matmul(WI, X)
        rho = np.nextafter(E.mag.sum(axis=-1) * (1.0 + g), np.inf).max(axis=-1)  # (K,)
        q = -(self.points if self.external is None else self.points + self.external)
        tmid = self.tau_lo / 2.0 + self.tau_hi / 2.0
        rhs = q.mid[None, :, :] - (Wc @ tmid)[:, None, :]
        tau0 = tmid + np.einsum("kmn,kvn->kvm", X, rhs)  # (K, V, m)
        Wb = Interval._raw(WI.lo[:, None], WI.hi[:, None])
        r = q - iv.matmul(Wb, tau0[..., None])[..., 0]  # (K, V, n)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            den = np.nextafter(1.0 - rho, -np.inf)
            ybound = np.nextafter(r.mag.max(axis=-1) / den[:, None], np.inf)
            yb = np.where(rho[:, None] < 1.0, ybound, np.inf)
            xs = np.nextafter(np.abs(X).sum(axis=-1) * (1.0 + g), np.inf)  # (K, m)
            dev = np.nextafter(yb[..., None] * xs[:, None, :] * (1.0 + g), np.inf)
            lo_ok = np.nextafter(tau0 - dev, -np.inf) >= self.tau_lo
            hi_ok = np.nextafter(tau0 + dev, np.inf) <= self.tau_hi
        return np.asarray((lo_ok & hi_ok).all(axis=(1, 2)) & (rho < 1.0))

    def status(self, boxes: _Boxes, tol: float | None) -> tuple[Bool, Bool]:
        singular = boxes.singular
        w = -boxes.J  # columns of W = -J^T, as rows (K, m, n)
        K, m, n = w.shape
        if n == 6:
            # fixed directions (any ν refutes containment where h_Q(ν) > h_AWS(ν)):
            # the facet normals of the AWS at each box centre, from 5-column subsets
            subsets = np.array(list(combinations(range(m), 5)))
            Wc = w.mid
            nu_c = np.linalg.svd(Wc[:, subsets, :])[2][..., -1, :]  # (K, S, 6)
            nu = Interval(nu_c)
            _, out_i = self._facets(nu, iv.matmul(nu, w.swapaxes(1, 2)), tol)
            out_f = self._exists(w)
            return out_f & ~singular, out_i & ~singular
        if n == 2:
            nu = iv.stack([-w[..., 1], w[..., 0]], axis=-1)  # (K, m, 2): perp(w_i)
            pairs: list[tuple[int, ...]] = [(i,) for i in range(m)]
        else:
            pairs = list(combinations(range(m), 2))
            ii = np.array([p[0] for p in pairs])
            jj = np.array([p[1] for p in pairs])
            nu = iv.cross(w[:, ii], w[:, jj])  # (K, P, 3)
        # a[k, p, j] = nu_p · w_j
        a = iv.matmul(nu, w.swapaxes(1, 2))
        own = np.zeros(a.shape[1:], dtype=bool)
        for p, pr in enumerate(pairs):
            own[p, list(pr)] = True
        # full dimension: some nu_p · w_j (a 2x2 or 3x3 determinant) bounded away from 0
        full = ((a.lo > 0.0) | (a.hi < 0.0))[:, ~own].any(axis=-1) if (~own).any() else \
            np.zeros(K, dtype=bool)
        # nu_p · w_j is identically 0 for the generators that span nu_p
        a = Interval._raw(np.where(own, 0.0, a.lo), np.where(own, 0.0, a.hi))
        out_f, out_i = self._facets(nu, a, tol)
        out_f = (out_f & full) | self._exists(w)
        return out_f & ~singular, out_i & ~singular


def _gravity(robot: Robot, ori: Any) -> Interval:
    """The weight's wrench ``w_e`` enclosed (its moment depends on the orientation)."""
    if robot.mass is None:
        raise InvalidInputError(
            f"gravity=True but robot {robot.name!r} has no mass (CableRobot(mass=...))"
        )
    weight = Interval(robot.mass) * 9.81
    n, dp = robot.n, robot.dp
    parts = [Interval(0.0)] * n
    parts[dp - 1] = -weight
    com = np.zeros(dp) if robot.com is None else np.asarray(robot.com, float)
    if robot.pattern.orientation == "angle":
        rcx = com[0] * iv.cos(ori) - com[1] * iv.sin(ori)
        parts[2] = -(rcx * weight)
    elif robot.pattern.orientation == "rotation":
        rc = iv.matmul(np.asarray(ori), com[:, None])[..., 0]
        parts[3] = -(rc[1] * weight)
        parts[4] = rc[0] * weight
    return iv.stack(parts, axis=-1)


def wrench_box_status(
    robot: Robot, lo: ArrayLike, hi: ArrayLike, rws: Any, tensions: Any = None,
    gravity: bool = False, *, orientation: Any = None, tol: float | None = None,
) -> tuple[Bool, Bool]:
    """Whether the RWS is proved feasible / infeasible over each box of positions.

    Parameters
    ----------
    robot : CableRobot
        Any pattern (the wrench space has dimension 2, 3 or 6).
    lo, hi : array_like (K, dp)
    rws : ConvexSet in R^n
        Required wrenches the platform must withstand (sign convention of
        :func:`polycdpr.wrench.wrench_feasible`): a Box, Zonotope, Ball or polytope.
    tensions : Box, optional
        By default the box of ``robot.tension_limits``.
    gravity : bool
        Add the platform weight (``robot.mass``, g = 9.81 m/s²) to every required wrench.

    Returns
    -------
    proved_feasible, proved_infeasible : bool arrays (K,)

    Algorithm
    ---------
    Hyperplane shifting (Bouchard, Gosselin, Moore 2010; Gouttefarde, Daney, Merlet,
    IEEE T-RO 27(1), 2011, who evaluate it over boxes with interval analysis): the
    available wrench set ``W [τ]`` is a zonotope whose facet normals are the
    ``w_i × w_j`` (n = 3) or ``perp(w_i)`` (n = 2); ``Q = -(RWS + w_e)`` lies in it iff
    ``h_Q(±ν) <= h_AWS(±ν)`` for every such ``ν``, provided the AWS is full-dimensional.
    Both sides are evaluated in interval arithmetic over the enclosure of the columns of
    W; the box is proved feasible when every upper bound holds and some determinant
    ``det(w_i, w_j[, w_k])`` is bounded away from 0 (full dimension everywhere), and
    proved infeasible when one lower bound is violated (any direction with
    ``h_Q > h_AWS`` refutes containment, whatever the rank).

    A second feasibility proof, and the only one for n = 6, is an existence test:
    with ``X`` a right inverse of ``W`` at the box centre, ``ρ = ||I - [W] X||_inf < 1``
    guarantees for every ``W`` in the enclosure and every RWS vertex ``q`` a solution
    ``τ = τ0 + X y`` of ``W τ = q`` with ``||y||_inf <= ||q - [W] τ0||_inf / (1 - ρ)``
    (Neumann series; Moore, Kearfott, Cloud 2009, Ch. 8); the box is feasible when that
    ball of tensions lies in the tension box.  For n = 6 infeasibility is refuted along
    fixed directions: the AWS facet normals at the box centre (5-column subsets).

    Examples
    --------
    >>> from polycdpr import Box, load_robot
    >>> robot = load_robot("paper-planar")
    >>> f, i = wrench_box_status(robot, [[1.6, 0.9]], [[1.9, 1.1]], Box([-5, -5], [5, 5]))
    >>> bool(f[0]), bool(i[0])
    (True, False)
    """
    ori = _orientation(robot, orientation)
    boxes, _ = _boxes(robot, lo, hi, orientation)
    return _Wrench.of(robot, rws, tensions, gravity, ori).status(boxes, tol)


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


# --------------------------------------------------------------------------------------
# The result
# --------------------------------------------------------------------------------------

_COLOURS = {"feasible": "#4daf4a", "infeasible": "#e41a1c", "undetermined": "#bdbdbd"}


class CertifiedWorkspace:
    """Boxes of positions, each proved feasible, proved infeasible or undetermined.

    Attributes
    ----------
    lo, hi : ndarray (K, d)
        The boxes (rows); together they tile ``region``.
    status : ndarray (K,) of str
        ``"feasible"``, ``"infeasible"`` or ``"undetermined"``.
    region : (lo, hi)
    truncated : bool
        True when ``max_boxes`` stopped the bisection early.
    min_width : float
    """

    def __init__(self, lo: ArrayLike, hi: ArrayLike, status: ArrayLike, region: Any, *,
                 tree: dict[str, NDArray[Any]] | None = None, truncated: bool = False,
                 min_width: float = float("nan")) -> None:
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        self.status = np.asarray(status).astype("<U12")
        bad = ~np.isin(self.status, STATUSES)
        if bad.any():
            raise InvalidInputError(
                f"status must be one of {STATUSES}, got {self.status[bad][0]!r}"
            )
        self.region = (np.asarray(region[0], dtype=np.float64), np.asarray(region[1], np.float64))
        self.truncated = bool(truncated)
        self.min_width = float(min_width)
        self._tree = tree
        for arr in (self.lo, self.hi, self.status):
            arr.setflags(write=False)

    @property
    def dim(self) -> int:
        return int(self.lo.shape[1])

    def _mask(self, status: str | None) -> Bool:
        if status is None:
            return np.ones(self.status.shape, dtype=bool)
        if status not in STATUSES:
            raise InvalidInputError(f"status must be one of {STATUSES} or None, got {status!r}")
        return np.asarray(self.status == status)

    def volume(self, status: str | None = None) -> float:
        """Total volume (area in 2-D) of the boxes with ``status`` (all boxes for None)."""
        m = self._mask(status)
        return float(np.prod(self.hi[m] - self.lo[m], axis=1).sum())

    def fraction(self, status: str | None = None) -> float:
        """``volume(status)`` over the region's volume."""
        return self.volume(status) / float(np.prod(self.region[1] - self.region[0]))

    def graph(self, status: str = "feasible") -> Any:
        """A :class:`networkx.Graph` of the boxes with ``status``; edges join boxes that
        share a face (a (d-1)-dimensional piece of boundary)."""
        import networkx as nx

        idx = np.flatnonzero(self._mask(status))
        G = nx.Graph()
        G.add_nodes_from(idx.tolist())
        lo, hi = self.lo[idx], self.hi[idx]
        d = self.dim
        for ax in range(d):
            others = [o for o in range(d) if o != ax]
            o_hi = np.argsort(hi[:, ax], kind="stable")
            o_lo = np.argsort(lo[:, ax], kind="stable")
            vh, vl = hi[o_hi, ax], lo[o_lo, ax]
            for v in np.intersect1d(vh, vl):
                Ib = o_hi[np.searchsorted(vh, v, "left"):np.searchsorted(vh, v, "right")]
                Jb = o_lo[np.searchsorted(vl, v, "left"):np.searchsorted(vl, v, "right")]
                ok = np.ones((Ib.size, Jb.size), dtype=bool)
                for o in others:
                    ok &= (lo[Ib, None, o] < hi[None, Jb, o]) & (lo[None, Jb, o] < hi[Ib, None, o])
                a, b = np.nonzero(ok)
                G.add_edges_from(zip(idx[Ib[a]].tolist(), idx[Jb[b]].tolist(), strict=True))
        return G

    def components(self, status: str = "feasible") -> list[NDArray[np.int64]]:
        """Connected sets of boxes with ``status`` (box indices), largest volume first."""
        import networkx as nx

        comps = [np.array(sorted(c), dtype=np.int64)
                 for c in nx.connected_components(self.graph(status))]
        vol = np.prod(self.hi - self.lo, axis=1)
        return sorted(comps, key=lambda c: -float(vol[c].sum()))

    def contains(self, poses: ArrayLike) -> NDArray[np.int64]:
        """The index of the certified box holding each position (N, d); -1 outside.

        A position on a face shared by two boxes gets one of them.
        """
        X = as_finite("poses", poses)
        if X.ndim == 1:
            X = X[None]
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise InvalidInputError(f"poses must have shape (N, {self.dim}), got {X.shape}")
        inside = ((X >= self.region[0]) & (X <= self.region[1])).all(axis=1)
        if self._tree is None:
            out = np.full(X.shape[0], -1, dtype=np.int64)
            for k in range(0, X.shape[0], 256):
                blk = X[k:k + 256]
                inb = (blk[:, None] >= self.lo) & (blk[:, None] <= self.hi)
                hit = np.asarray(inb.all(axis=2))
                out[k:k + 256] = np.where(hit.any(axis=1), hit.argmax(axis=1), -1)
            return out
        t = self._tree
        node = np.zeros(X.shape[0], dtype=np.int64)
        rows = np.arange(X.shape[0])
        while True:
            inner = np.asarray(t["left"][node] >= 0)
            if not inner.any():
                break
            r, nd = rows[inner], node[inner]
            go_right = X[r, t["axis"][nd]] > t["value"][nd]
            node[r] = t["left"][nd] + go_right
        return np.where(inside, t["leaf"][node], -1).astype(np.int64)

    def plot(self, ax: Any = None, *, at: float | None = None, dims: Sequence[int] = (0, 1)) -> Any:
        """Draw the boxes coloured by status (2-D), or the slice ``x[other] = at`` (3-D).

        ``at`` defaults to the middle of the region along the coordinate not in
        ``dims``.  Returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection
        from matplotlib.patches import Patch

        i, j = (int(dims[0]), int(dims[1]))
        keep = np.ones(self.status.shape, dtype=bool)
        if self.dim == 3:
            k = ({0, 1, 2} - {i, j}).pop()
            z = float(self.region[0][k] / 2 + self.region[1][k] / 2) if at is None else float(at)
            keep = (self.lo[:, k] <= z) & (z <= self.hi[:, k])
        if ax is None:
            _, ax = plt.subplots()
        for st in STATUSES:
            m = keep & (self.status == st)
            lo, hi = self.lo[m], self.hi[m]
            quads = np.stack([np.stack([lo[:, i], lo[:, j]], 1), np.stack([hi[:, i], lo[:, j]], 1),
                              np.stack([hi[:, i], hi[:, j]], 1), np.stack([lo[:, i], hi[:, j]], 1)],
                             axis=1)
            ax.add_collection(
                PolyCollection(list(quads), facecolors=_COLOURS[st], edgecolors="none")
            )
        ax.set_xlim(self.region[0][i], self.region[1][i])
        ax.set_ylim(self.region[0][j], self.region[1][j])
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[i]} (m)")
        ax.set_ylabel(f"{'xyz'[j]} (m)")
        ax.legend(handles=[Patch(color=_COLOURS[s], label=f"{s} ({100 * self.fraction(s):.1f} %)")
                           for s in STATUSES], loc="upper right", fontsize="small")
        return ax

    def save(self, path: str | Path) -> None:
        """Write the boxes, statuses, region and bisection tree to an ``.npz`` file."""
        tree: dict[str, Any] = dict(self._tree or {})
        np.savez_compressed(
            path, lo=self.lo, hi=self.hi,
            status=np.searchsorted(np.asarray(STATUSES), self.status).astype(np.int8),
            region_lo=self.region[0], region_hi=self.region[1],
            truncated=self.truncated, min_width=self.min_width,
            **{f"tree_{k}": v for k, v in tree.items()},
        )

    @classmethod
    def load(cls, path: str | Path) -> CertifiedWorkspace:
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as f:
            keys = set(f.files)
            tree = ({k[5:]: f[k] for k in keys if k.startswith("tree_")}
                    if "tree_leaf" in keys else None)
            return cls(f["lo"], f["hi"], np.asarray(STATUSES)[f["status"]],
                       (f["region_lo"], f["region_hi"]), tree=tree,
                       truncated=bool(f["truncated"]), min_width=float(f["min_width"]))

    def __repr__(self) -> str:
        parts = ", ".join(f"{s} {100 * self.fraction(s):.1f} %" for s in STATUSES)
        trunc = ", truncated" if self.truncated else ""
        return f"CertifiedWorkspace({self.status.size} boxes in {self.dim}-D: {parts}{trunc})"
