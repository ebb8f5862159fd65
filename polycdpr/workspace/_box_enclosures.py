"""Interval enclosures over boxes of positions that every box test of
:func:`~polycdpr.workspace.certify` reads.

* the constant orientation and the rotated attachment points ``R b_i``;
* the Jacobian rows and cable vectors over a block of boxes (:func:`jacobian_enclosure`);
* the support function of a required set over interval directions, and points whose
  convex hull is that set (for the exact per-vertex ranges).

Every quantity is enclosed with outward-rounded interval arithmetic
(:mod:`polycdpr.interval`): rounding can widen an enclosure, never shrink it.

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist feasibility analysis of
cable-driven parallel robots", CableCon 2017 (eqs. (1), (2), (4), (6): the Jacobian).
M. Gouttefarde, D. Daney, J.-P. Merlet, "Interval-analysis-based determination of the
wrench-feasible workspace of parallel cable-driven robots", IEEE T-RO 27(1), 2011.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import interval as iv
from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import check_robot, check_set
from polycdpr.interval import Interval
from polycdpr.robot.model import CableRobot
from polycdpr.robot.protocol import Robot

__all__ = ["MAX_VERTICES", "jacobian_enclosure"]

Array = NDArray[np.float64]
Bool = NDArray[np.bool_]

#: largest number of RTS vertices for the exact per-vertex ranges (a box in R^6 has 64)
MAX_VERTICES = 64


# --------------------------------------------------------------------------------------
# Enclosures of the Jacobian rows over boxes of positions
# --------------------------------------------------------------------------------------


def _check_model(robot: Robot) -> None:
    """Refuse a robot whose kinematics may not be :class:`CableRobot`'s point-exit model.

    The enclosures are of that model, built from ``exit_points`` and
    ``attachment_points``; a user's robot (the :class:`~polycdpr.robot.protocol.Robot`
    protocol, or a subclass with its own ``jacobian``) would get proofs about another
    robot than the one its own methods describe.
    """
    cls = type(robot)
    own = [k for k in ("jacobian", "wrench_matrix", "gravity_wrench")
           if getattr(cls, k, None) is not getattr(CableRobot, k)]
    if not isinstance(robot, CableRobot) or own:
        raise InvalidInputError(
            f"robot must be a CableRobot for certification (its Jacobian is enclosed from the "
            f"exit and attachment points), got {cls.__name__}"
            + (f" with its own {', '.join(own)}" if isinstance(robot, CableRobot) else "")
        )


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
    _check_model(robot)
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

