"""The twist box test: is a required twist set feasible at every pose of a box, or at none?

:func:`twist_box_status` and the ``_Twist`` test :func:`~polycdpr.workspace.certify`
runs on the shared enclosures of :mod:`polycdpr.workspace._box_enclosures`.

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist feasibility analysis of
cable-driven parallel robots", CableCon 2017 (eq. (13): the support of the RTS along
each Jacobian row against its limit).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import interval as iv
from polycdpr import tolerance
from polycdpr.feasibility import check_set, limits_box
from polycdpr.interval import Interval
from polycdpr.robot.protocol import Robot
from polycdpr.workspace._box_enclosures import _Boxes, _boxes, _rts_points, _Support

__all__ = ["twist_box_status"]

Array = NDArray[np.float64]
Bool = NDArray[np.bool_]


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


def _directions(T: Interval, rb: Interval | None, m: int, dp: int) -> tuple[Array, Array, bool]:
    """``w_ij = -(v_j + ω_j × R b_i)`` so that ``J_i t_j = w_ij · d_i``, as midpoints
    (m, V, dp) and radius sums (m, V); and whether the set of points is symmetric.

    Only the points with a positive first nonzero coordinate are kept when the set is
    symmetric about 0 (the others give the negated ranges).
    """
    sym = False
    if (T.lo == T.hi).all():
        pts = T.lo
        # {0} alone is symmetric too, but has no point to keep
        sym = bool(pts.any()) and {tuple(r) for r in pts} == {tuple(r) for r in -pts}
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
