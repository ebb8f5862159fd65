"""The wrench box test: is a required wrench set feasible at every pose of a box, or at none?

:func:`wrench_box_status` and the ``_Wrench`` test :func:`~polycdpr.workspace.certify`
runs on the shared enclosures of :mod:`polycdpr.workspace._box_enclosures`: hyperplane
shifting over the enclosed wrench matrix, and an interval existence test of tensions.

References
----------
M. Gouttefarde, D. Daney, J.-P. Merlet, "Interval-analysis-based determination of the
wrench-feasible workspace of parallel cable-driven robots", IEEE T-RO 27(1), 2011.
S. Bouchard, C. Gosselin, B. Moore, "On the ability of a cable-driven robot to generate
a prescribed set of wrenches", ASME J. Mechanisms Robotics 2(1), 2010.
R. E. Moore, R. B. Kearfott, M. J. Cloud, "Introduction to Interval Analysis", SIAM
2009, Ch. 8.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import interval as iv
from polycdpr import tolerance
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import check_set, limits_box
from polycdpr.interval import Interval
from polycdpr.robot.protocol import Robot
from polycdpr.workspace._box_enclosures import (
    _Boxes,
    _boxes,
    _orientation,
    _rts_points,
    _Support,
)

__all__ = ["wrench_box_status"]

Array = NDArray[np.float64]
Bool = NDArray[np.bool_]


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
        if n == 6 or m < n - 1:
            # fixed directions (any ν refutes containment where h_Q(ν) > h_AWS(ν)):
            # the facet normals of the AWS at each box centre, from (n-1)-column
            # subsets; with fewer cables, the normals of the span of all of them
            s = min(n - 1, m)
            subsets = np.array(list(combinations(range(m), s)), dtype=np.int64)
            Wc = w.mid
            nu_c = np.linalg.svd(Wc[:, subsets, :])[2][..., s:, :].reshape(K, -1, n)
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
