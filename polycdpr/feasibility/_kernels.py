"""Fused numba kernels for the batched twist closed forms (issue 14, item 1).

Each kernel runs over poses in parallel (``numba.prange`` over blocks of
:data:`BLOCK` poses), builds every cable's wrench-matrix column (hence its
Jacobian row, ``J = -Wᵀ``) inline from the robot geometry and reduces it straight
to the pose's margin, verdict and, when asked, its maximum required cable
velocities.  Memory is O(N): no (N, m, n) array is ever formed.

Contract (the caller validates; these functions only reshape)
---------------------------------------------------------------
``exit_points`` (m, dp) and ``attachment_points`` (m, dp) are the robot's ``a_i``
and ``b_i``; ``pattern`` is ``"2T"``, ``"1R2T"``, ``"3T"`` or ``"3R3T"`` (or its
code in :data:`PATTERN_CODES`); ``positions`` (N, dp); ``orientation`` is None
for 2T / 3T, angles (N,) or one angle for 1R2T, rotation matrices (N, 3, 3) or
one (3, 3) for 3R3T (already checked to be rotations).  ``min_length`` is the
length at or below which a cable counts as zero (the robot model raises
``ZeroLengthCableError`` there: ``rtol(tol) * robot scale``); with
``rotation_tol``, per-pose rotations are checked by the kernel instead (a pose
whose matrix fails is flagged).  Sets arrive in
the normal forms of :mod:`polycdpr.twist`: the RTS as a centre ``c`` (n,) with
half-widths ``h`` (n,) (a box), generators ``G`` (n, k) (a zonotope) or the
``L_b`` (n, k_b) of a sum of ellipsoids (a ball, a product of balls);
the ACVS as a box ``(lo, hi)`` (m,) each or as unit-norm rows ``C`` (R, m),
``d`` (R,) (``C l <= d``).  ``rt`` is the relative tolerance
(:func:`polycdpr.tolerance.rtol`).

Every function returns ``(margin (N,), verdict (N,), mrcv (N, m) or None,
fallback (N,))``.  ``fallback[k]`` is True where the kernel cannot certify pose k
(a zero-length cable, a cable of a turning platform shorter than
``ROUNDING · max|b| / accuracy``, whose direction the rounding of ``R b`` leaves
uncertain beyond ``accuracy``, a non-finite product, a margin within its rounding
error of the verdict threshold): the caller must
evaluate those poses with the numpy path, which raises the right error or decides
them; their other entries are unspecified.  On every other pose the margin equals
the numpy path's to within ``accuracy * scale`` (scale: the largest |quantity| compared, as in
:mod:`polycdpr.twist`) and the verdict is the numpy path's.

The caller completes the flagged poses with the numpy path, e.g.::

    mg, ok, mrcv, fb = twist_margins(...)
    k = np.flatnonzero(fb)
    if k.size:
        J = robot.jacobian(positions[k], orientation[k] if batched else orientation)
        res = twist.twist_feasible(J, rts, acvs, tol=tol)  # raises where it must
        mg[k], ok[k] = res.margin, res.feasible
        mrcv[k] = twist.max_required_cable_velocity(J, rts)

Layout: the hot path (a box RTS, or a ball / product of balls in the twist's
coordinates, against a box ACVS) runs cables outside and the poses of a block
inside, over contiguous per-block arrays, so that the inner loop is
straight-line code that vectorises (SIMD square roots and divisions); the
general path (zonotope or other ellipsoid RTS, or H-polytope ACVS) runs one pose
at a time.  The hot loop is compiled once per (planar or spatial, box or ball)
pair, its switches passed as literals, so that no copy of it branches inside.
The (N, m) results (MRCV, violations) are written cable-major, one contiguous run
per cable and block: a fresh one is the (N, m) view of an (m, N) array, and a
sweep lays its own arrays out so, so that the kernel writes them in place.

(Over 600 lines: the hot and the general kernel, their shared inline geometry and
the one entry that chooses between them stay together; the arrays they take and
write, and their checks, are in :mod:`polycdpr.feasibility._kernel_arrays`.)

Compilation happens once and is cached on disk (``cache=True``, in
``__pycache__`` beside this file or ``NUMBA_CACHE_DIR``): :func:`warm_up`
compiles or loads every kernel of this module on tiny inputs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility._kernel_arrays import (
    PATTERN_CODES,
    _CableMajor,
    _f64,
    _rotation_tol,
    as_kernel_orientation,
    coordinate_ellipsoids,
    kernel_geometry,
    short_cable_sq,
)

__all__ = [
    "ACCURACY",
    "BLOCK",
    "PATTERN_CODES",
    "as_kernel_orientation",
    "coordinate_ellipsoids",
    "twist_margins",
    "warm_up",
]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: poses per block of a kernel: each block allocates its scratch once
BLOCK: int = 1024

#: relative accuracy (in units of the pose's scale) to which a kernel certifies a
#: margin; poses it cannot certify to this are flagged for the numpy path.  Not a
#: feasibility tolerance (that is ``rt``): it bounds the disagreement between two
#: correct floating-point evaluations of the same closed form.
ACCURACY: float = 1e-12

_TINY = tolerance.TINY
_ROUNDING = tolerance.ROUNDING


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _column(code: int, a: Array, b: Array, P: Array, rot: Array, k: int, kr: int, i: int,
            out: Array) -> float:
    """Column i of W at pose k into ``out[:n]``; returns the squared cable length.

    ``l = (a_i - p) - R b_i``, ``d = l / |l|``, column ``[d; (R b_i) × d]`` (the
    planar moment is its z-component), as :meth:`CableRobot.wrench_matrix`.
    """
    if code == 3:
        b0, b1, b2 = b[i, 0], b[i, 1], b[i, 2]
        rb0 = rot[kr, 0] * b0 + rot[kr, 1] * b1 + rot[kr, 2] * b2
        rb1 = rot[kr, 3] * b0 + rot[kr, 4] * b1 + rot[kr, 5] * b2
        rb2 = rot[kr, 6] * b0 + rot[kr, 7] * b1 + rot[kr, 8] * b2
        l0 = (a[i, 0] - P[k, 0]) - rb0
        l1 = (a[i, 1] - P[k, 1]) - rb1
        l2 = (a[i, 2] - P[k, 2]) - rb2
        sq = l0 * l0 + l1 * l1 + l2 * l2
        inv = 1.0 / math.sqrt(sq)
        d0, d1, d2 = l0 * inv, l1 * inv, l2 * inv
        out[0] = d0
        out[1] = d1
        out[2] = d2
        out[3] = rb1 * d2 - rb2 * d1
        out[4] = rb2 * d0 - rb0 * d2
        out[5] = rb0 * d1 - rb1 * d0
        return sq
    if code == 1:
        c = math.cos(rot[kr, 0])
        s = math.sin(rot[kr, 0])
        bx, by = b[i, 0], b[i, 1]
        rb0 = bx * c - by * s
        rb1 = bx * s + by * c
        l0 = (a[i, 0] - P[k, 0]) - rb0
        l1 = (a[i, 1] - P[k, 1]) - rb1
        sq = l0 * l0 + l1 * l1
        inv = 1.0 / math.sqrt(sq)
        d0, d1 = l0 * inv, l1 * inv
        out[0] = d0
        out[1] = d1
        out[2] = rb0 * d1 - rb1 * d0
        return sq
    if code == 2:
        l0 = (a[i, 0] - P[k, 0]) - b[i, 0]
        l1 = (a[i, 1] - P[k, 1]) - b[i, 1]
        l2 = (a[i, 2] - P[k, 2]) - b[i, 2]
        sq = l0 * l0 + l1 * l1 + l2 * l2
        inv = 1.0 / math.sqrt(sq)
        out[0] = l0 * inv
        out[1] = l1 * inv
        out[2] = l2 * inv
        return sq
    l0 = (a[i, 0] - P[k, 0]) - b[i, 0]
    l1 = (a[i, 1] - P[k, 1]) - b[i, 1]
    sq = l0 * l0 + l1 * l1
    inv = 1.0 / math.sqrt(sq)
    out[0] = l0 * inv
    out[1] = l1 * inv
    return sq


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _not_rotation(rot: Array, kr: int, tol: float) -> bool:
    """Whether row ``kr`` of ``rot`` (a 3x3 matrix, row-major) may not be a rotation:
    ``max |RᵀR - I| > tol`` or ``det R <= 1/2``, in the closed form of
    :func:`polycdpr.robot.rotations.check_rotation_entries` (a NaN entry fails).
    Called with half the robot model's tolerance, so that every matrix it passes
    the model passes too; the others go to the numpy path, which decides (or
    raises its error)."""
    a0, a1, a2 = rot[kr, 0], rot[kr, 3], rot[kr, 6]
    b0, b1, b2 = rot[kr, 1], rot[kr, 4], rot[kr, 7]
    c0, c1, c2 = rot[kr, 2], rot[kr, 5], rot[kr, 8]
    err = abs(a0 * a0 + a1 * a1 + a2 * a2 - 1.0)
    err = max(err, abs(b0 * b0 + b1 * b1 + b2 * b2 - 1.0))
    err = max(err, abs(c0 * c0 + c1 * c1 + c2 * c2 - 1.0))
    err = max(err, abs(a0 * b0 + a1 * b1 + a2 * b2))
    err = max(err, abs(a0 * c0 + a1 * c1 + a2 * c2))
    err = max(err, abs(b0 * c0 + b1 * c1 + b2 * c2))
    det = (a0 * (b1 * c2 - b2 * c1) + a1 * (b2 * c0 - b0 * c2) + a2 * (b0 * c1 - b1 * c0))
    return not (err <= tol and det > 0.5 and math.isfinite(err))


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _box_body(spatial: bool, kind: int, L: int, ax: float, ay: float, az: float, px: Array,
              py: Array, pz: Array, rbx: Array, rby: Array, rbz: Array, h6: Array, c6: Array,
              E: Array, lo_i: float, hi_i: float, mg: Array, big: Array, sqmin: Array,
              chk: Array, mr: Array, sl: Array) -> None:
    """One cable over the poses of a block: straight-line code over contiguous
    arrays, so that the loop vectorises.  ``spatial`` and ``kind`` are passed as
    literals by :func:`_box_cable`, so that every copy of this loop is branch-free.

    ``R b_i`` is ``(rbx, rby, rbz)[q]``; the row is ``J_i = -w_i`` (eq. (6)) with
    ``w_i = [d; (R b_i) × d]`` (the planar moment is its z-component), and its range
    over the RTS ``J_i c ± r_i``: ``r_i = |J_i| h`` for a box (kind 0),
    ``Σ_b ||E_b ∘ J_i||`` for axis-aligned ellipsoids in disjoint coordinates
    (kind 1: a ball, a product of balls; ``E`` (2, 6) their semi-axes, zero-padded).
    ``mr`` receives the cable's MRCV, ``sl`` its slack (for the violations mask).
    A zero centre gives ``J_i c = ±0`` exactly, so the centred case needs no copy."""
    for q in range(L):
        r0 = rbx[q]
        r1 = rby[q]
        l0 = (ax - px[q]) - r0
        l1 = (ay - py[q]) - r1
        if spatial:
            r2 = rbz[q]
            l2 = (az - pz[q]) - r2
            sq = l0 * l0 + l1 * l1 + l2 * l2
            inv = 1.0 / math.sqrt(sq)
            j0 = -(l0 * inv)
            j1 = -(l1 * inv)
            j2 = -(l2 * inv)
            # -(R b_i) × d = (R b_i) × (-d)
            j3 = r1 * j2 - r2 * j1
            j4 = r2 * j0 - r0 * j2
            j5 = r0 * j1 - r1 * j0
        else:
            sq = l0 * l0 + l1 * l1
            inv = 1.0 / math.sqrt(sq)
            j0 = -(l0 * inv)
            j1 = -(l1 * inv)
            j2 = r0 * j1 - r1 * j0
            j3 = 0.0
            j4 = 0.0
            j5 = 0.0
        if kind == 0:
            rad = (abs(j0) * h6[0] + abs(j1) * h6[1] + abs(j2) * h6[2]
                   + abs(j3) * h6[3] + abs(j4) * h6[4] + abs(j5) * h6[5])
        else:
            e0 = j0 * E[0, 0]
            e1 = j1 * E[0, 1]
            e2 = j2 * E[0, 2]
            e3 = j3 * E[0, 3]
            e4 = j4 * E[0, 4]
            e5 = j5 * E[0, 5]
            f0 = j0 * E[1, 0]
            f1 = j1 * E[1, 1]
            f2 = j2 * E[1, 2]
            f3 = j3 * E[1, 3]
            f4 = j4 * E[1, 4]
            f5 = j5 * E[1, 5]
            rad = (math.sqrt(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4 + e5 * e5)
                   + math.sqrt(f0 * f0 + f1 * f1 + f2 * f2 + f3 * f3 + f4 * f4 + f5 * f5))
        mid = (j0 * c6[0] + j1 * c6[1] + j2 * c6[2] + j3 * c6[3] + j4 * c6[4] + j5 * c6[5])
        lov = mid - rad
        hiv = mid + rad
        top = max(-lov, hiv)
        mr[q] = top
        slack = min(hi_i - hiv, lov - lo_i)
        sl[q] = slack
        mg[q] = min(mg[q], slack)
        big[q] = max(big[q], top)
        sqmin[q] = min(sqmin[q], sq)
        chk[q] += rad + abs(mid) + sq  # inf or NaN anywhere stays in it


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _box_cable(spatial: bool, kind: int, L: int, ax: float, ay: float, az: float, px: Array,
               py: Array, pz: Array, rbx: Array, rby: Array, rbz: Array, h6: Array,
               c6: Array, E: Array, lo_i: float, hi_i: float, mg: Array, big: Array,
               sqmin: Array, chk: Array, mr: Array, sl: Array) -> None:
    """:func:`_box_body` with its switches as literals: one branch-free loop each."""
    if spatial:
        if kind == 0:
            _box_body(True, 0, L, ax, ay, az, px, py, pz, rbx, rby, rbz, h6, c6, E, lo_i, hi_i,
                      mg, big, sqmin, chk, mr, sl)
        else:
            _box_body(True, 1, L, ax, ay, az, px, py, pz, rbx, rby, rbz, h6, c6, E, lo_i, hi_i,
                      mg, big, sqmin, chk, mr, sl)
    elif kind == 0:
        _box_body(False, 0, L, ax, ay, az, px, py, pz, rbx, rby, rbz, h6, c6, E, lo_i, hi_i,
                  mg, big, sqmin, chk, mr, sl)
    else:
        _box_body(False, 1, L, ax, ay, az, px, py, pz, rbx, rby, rbz, h6, c6, E, lo_i, hi_i,
                  mg, big, sqmin, chk, mr, sl)


@numba.njit(parallel=True, cache=True, fastmath=False, nogil=True)
def _twist_box_kernel(code: int, a: Array, b: Array, P: Array, rot: Array, kind: int,
                      c6: Array, h6: Array, E: Array, lo: Array, hi: Array, rt: float,
                      min_sq: float, acc: float, dmax: float, rot_tol: float,
                      want_mrcv: bool, want_viol: bool, margin: Array, verdict: BoolArray,
                      mflat: Array, mS: int, vflat: BoolArray, vS: int,
                      flag: BoolArray) -> None:
    """The hot path (box or coordinate-ellipsoid RTS, box ACVS), poses innermost
    within a block; every per-pose pass is a loop over contiguous arrays.

    The MRCV and the violations mask are written cable-major: entry (k, i) at
    ``mflat[i * mS + k]`` (``vflat[i * vS + k]``), so that each cable's loop stores
    one contiguous run (a pose-major (N, m) store is a transpose per block).
    ``rot_tol >= 0``: per-pose rotations are checked here (:func:`_not_rotation`)."""
    N = P.shape[0]
    m = a.shape[0]
    spatial = code >= 2
    turning = code == 1 or code == 3
    per_pose = turning and rot.shape[0] > 1
    nblocks = (N + BLOCK - 1) // BLOCK
    for blk in numba.prange(nblocks):
        start = blk * BLOCK
        L = min(start + BLOCK, N) - start
        px = np.empty(L)
        py = np.empty(L)
        pz = np.zeros(L)
        for q in range(L):
            px[q] = P[start + q, 0]
            py[q] = P[start + q, 1]
        if spatial:
            for q in range(L):
                pz[q] = P[start + q, 2]
        # orientation entries of the block as contiguous rows (cos, sin for 1R2T)
        nr = 9 if code == 3 else 2
        Rs = np.empty((nr, L if per_pose else 1))
        rbad = np.zeros(L, dtype=np.bool_)
        for q in range(Rs.shape[1]):
            kr = start + q if per_pose else 0
            if code == 3:
                for e in range(9):
                    Rs[e, q] = rot[kr, e]
                if per_pose and rot_tol >= 0.0:
                    rbad[q] = _not_rotation(rot, kr, rot_tol)
            elif code == 1:
                Rs[0, q] = math.cos(rot[kr, 0])
                Rs[1, q] = math.sin(rot[kr, 0])
        rbx = np.empty(L)
        rby = np.empty(L)
        rbz = np.zeros(L)
        mg = np.full(L, np.inf)
        big = np.full(L, dmax)
        sqmin = np.full(L, np.inf)
        chk = np.zeros(L)
        scratch = np.empty(L)  # the MRCV of a cable when it is not asked for
        sl_blk = np.empty((m if want_viol else 1, L))
        for i in range(m):
            b0 = b[i, 0]
            b1 = b[i, 1]
            b2 = b[i, 2] if spatial else 0.0
            if per_pose:
                # R b_i, the rows of R times b_i as the robot model forms them
                if code == 3:
                    for q in range(L):
                        rbx[q] = Rs[0, q] * b0 + Rs[1, q] * b1 + Rs[2, q] * b2
                        rby[q] = Rs[3, q] * b0 + Rs[4, q] * b1 + Rs[5, q] * b2
                        rbz[q] = Rs[6, q] * b0 + Rs[7, q] * b1 + Rs[8, q] * b2
                else:
                    for q in range(L):
                        rbx[q] = b0 * Rs[0, q] - b1 * Rs[1, q]
                        rby[q] = b0 * Rs[1, q] + b1 * Rs[0, q]
            else:
                # one R b_i for the block, broadcast: the loop reads it as it reads
                # a per-pose one (one copy of the loop, no per-pose branch)
                if not turning:
                    r0, r1, r2 = b0, b1, b2
                elif code == 3:
                    r0 = Rs[0, 0] * b0 + Rs[1, 0] * b1 + Rs[2, 0] * b2
                    r1 = Rs[3, 0] * b0 + Rs[4, 0] * b1 + Rs[5, 0] * b2
                    r2 = Rs[6, 0] * b0 + Rs[7, 0] * b1 + Rs[8, 0] * b2
                else:
                    r0 = b0 * Rs[0, 0] - b1 * Rs[1, 0]
                    r1 = b0 * Rs[1, 0] + b1 * Rs[0, 0]
                    r2 = 0.0
                rbx[:] = r0
                rby[:] = r1
                rbz[:] = r2
            az = a[i, 2] if spatial else 0.0
            mr = mflat[i * mS + start:i * mS + start + L] if want_mrcv else scratch
            _box_cable(spatial, kind, L, a[i, 0], a[i, 1], az, px, py, pz, rbx, rby, rbz, h6,
                       c6, E, lo[i], hi[i], mg, big, sqmin, chk, mr,
                       sl_blk[i if want_viol else 0])
        nthr = np.empty(L)  # -rt * scale: a slack below it is a violation
        near = np.empty(L)  # accuracy * scale: the rounding a verdict must clear
        for q in range(L):
            k = start + q
            scale = max(big[q], _TINY)
            thr = rt * scale
            nthr[q] = -thr
            near[q] = acc * scale
            margin[k] = mg[q]
            verdict[k] = mg[q] >= -thr
            # a zero-length cable (or one too short for its direction to be the numpy
            # path's to acc), an overflow, or a margin the rounding could put on the
            # other side of the threshold: the numpy path decides (or raises)
            flag[k] = ((not (sqmin[q] > min_sq)) | (not math.isfinite(chk[q]))
                       | (not math.isfinite(scale)) | (abs(mg[q] + thr) <= acc * scale)
                       | rbad[q])
        if want_viol:
            # cable i is broken when its slack is below -thr (the numpy mask; on a
            # feasible pose every slack is >= the margin >= -thr); a slack within
            # the rounding of -thr is left to the numpy path (on a feasible pose
            # it puts the margin there too, which is flagged already)
            gap = np.full(L, np.inf)  # the least |slack + thr| over the cables
            for i in range(m):
                row = vflat[i * vS + start:i * vS + start + L]
                sl = sl_blk[i]
                for q in range(L):
                    dq = sl[q] - nthr[q]
                    row[q] = dq < 0.0
                    gap[q] = min(gap[q], abs(dq))
            for q in range(L):
                flag[start + q] |= gap[q] <= near[q]


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _spread(x: Array, n: int, zono: bool, ell: bool, G: Array, Lall: Array,
            boff: NDArray[np.int64], h: Array) -> float:
    """``max_{t in RTS - c} x t`` for a row ``x`` (n,): ``Σ_g |x G_g|`` (a zonotope),
    ``Σ_b ||x L_b||`` (a sum of ellipsoids, ``EllipsoidForm.radius``) or
    ``Σ_j |x_j| h_j`` (a box); even in ``x``."""
    rad = 0.0
    if zono:
        for g in range(G.shape[1]):
            s = 0.0
            for j in range(n):
                s += x[j] * G[j, g]
            rad += abs(s)
    elif ell:
        for bb in range(boff.shape[0] - 1):
            s2 = 0.0
            for g in range(boff[bb], boff[bb + 1]):
                s = 0.0
                for j in range(n):
                    s += x[j] * Lall[j, g]
                s2 += s * s
            rad += math.sqrt(s2)
    else:
        for j in range(n):
            rad += abs(x[j]) * h[j]
    return rad


@numba.njit(parallel=True, cache=True, fastmath=False, nogil=True)
def _twist_kernel(code: int, n: int, a: Array, b: Array, P: Array, rot: Array,
                  c: Array, h: Array, G: Array, zono: bool, ell: bool, Lall: Array,
                  boff: NDArray[np.int64], box_acvs: bool, lo: Array, hi: Array, C: Array, d: Array,
                  rt: float, min_sq: float, acc: float, dmax: float, rot_tol: float,
                  want_mrcv: bool, margin: Array, verdict: BoolArray, mflat: Array,
                  mS: int, flag: BoolArray) -> None:
    N = P.shape[0]
    m = a.shape[0]
    R = C.shape[0]
    const_rot = rot.shape[0] == 1
    need_J = not box_acvs
    centred = True
    for j in range(n):
        if c[j] != 0.0:
            centred = False
    nblocks = (N + BLOCK - 1) // BLOCK
    for blk in numba.prange(nblocks):
        w = np.empty(n)
        J = np.empty((m, n))
        lov = np.empty(m)
        hiv = np.empty(m)
        cj = np.empty(n)
        start = blk * BLOCK
        stop = min(start + BLOCK, N)
        for k in range(start, stop):
            kr = 0 if const_rot else k
            bad = code == 3 and not const_rot and rot_tol >= 0.0 \
                and _not_rotation(rot, kr, rot_tol)
            big = dmax
            chk = 0.0  # an inf or NaN anywhere stays in this sum (min/max would drop a NaN)
            for i in range(m):
                sq = _column(code, a, b, P, rot, k, kr, i, w)
                if not (sq > min_sq):
                    bad = True
                # J_i = -w_i (eq. (6)); its range over the RTS: J_i c ± radius
                mid = 0.0
                if need_J:
                    for j in range(n):
                        J[i, j] = -w[j]
                if not centred:
                    for j in range(n):
                        mid += -w[j] * c[j]
                # the half-range of J_i = -w_i over the RTS is that of w_i
                rad = _spread(w, n, zono, ell, G, Lall, boff, h)
                if centred:
                    lov[i] = -rad
                    hiv[i] = rad
                else:
                    lov[i] = mid - rad
                    hiv[i] = mid + rad
                mr = max(-lov[i], hiv[i])
                chk += abs(mid) + rad + sq
                if want_mrcv:
                    mflat[i * mS + k] = mr
                if box_acvs and mr > big:
                    big = mr
            if box_acvs:
                mg = np.inf
                for i in range(m):
                    s_hi = hi[i] - hiv[i]
                    s_lo = lov[i] - lo[i]
                    if s_hi < mg:
                        mg = s_hi
                    if s_lo < mg:
                        mg = s_lo
            else:
                # rows c_r of the ACVS: support c_r J c + Σ_g |c_r J G_g|
                mg = np.inf
                for r in range(R):
                    for j in range(n):
                        s = 0.0
                        for i in range(m):
                            s += C[r, i] * J[i, j]
                        cj[j] = s
                    sup = 0.0
                    for j in range(n):
                        sup += cj[j] * c[j]
                    sup += _spread(cj, n, zono, ell, G, Lall, boff, h)
                    chk += abs(sup)
                    if abs(sup) > big:
                        big = abs(sup)
                    sl = d[r] - sup
                    if sl < mg:
                        mg = sl
            scale = max(big, _TINY)
            thr = rt * scale
            margin[k] = mg
            verdict[k] = mg >= -thr
            # a non-finite product, or a margin the rounding could put on the
            # other side of the threshold: the numpy path decides (or raises)
            if bad or not math.isfinite(chk) or not math.isfinite(scale) \
                    or not math.isfinite(mg) or abs(mg + thr) <= acc * scale:
                flag[k] = True
            else:
                flag[k] = False


def twist_margins(
    exit_points: Array,
    attachment_points: Array,
    pattern: Any,
    positions: Array,
    orientation: Any,
    rts_center: Array,
    *,
    rts_half_widths: Array | None = None,
    rts_generators: Array | None = None,
    rts_ellipsoids: Sequence[Array] | None = None,
    acvs_box: tuple[Array, Array] | None = None,
    acvs_rows: tuple[Array, Array] | None = None,
    rt: float,
    min_length: float,
    want_mrcv: bool = False,
    accuracy: float = ACCURACY,
    violations_out: BoolArray | None = None,
    out: tuple[Array, BoolArray, BoolArray] | None = None,
    mrcv_out: Array | None = None,
    rotation_tol: float | None = None,
) -> tuple[Array, BoolArray, Array | None, BoolArray]:
    """Twist margins, verdicts and MRCVs of many poses by one fused kernel.

    Parameters
    ----------
    exit_points, attachment_points : (m, dp)
    pattern : str or int
    positions : (N, dp)
    orientation : None, angles or rotation matrices (see the module docstring)
    rts_center : (n,)
    rts_half_widths : (n,), optional
        A box RTS ``c ± h`` (exactly one of this, ``rts_generators`` and
        ``rts_ellipsoids``).
    rts_generators : (n, k), optional
        A zonotope RTS ``c + G u``.
    rts_ellipsoids : sequence of (n, k_b), optional
        A sum of ellipsoids ``c + Σ_b {L_b u : ||u|| <= 1}`` (an ellipsoid, a ball,
        a product of balls: :class:`~polycdpr.feasibility.forms.EllipsoidForm`).
    acvs_box : (lo (m,), hi (m,)), optional
        A box ACVS (exactly one of this and ``acvs_rows``).
    acvs_rows : (C (R, m), d (R,)), optional
        An H-polytope ACVS with unit-norm rows (equalities as two opposite rows).
    rt : float
        Relative tolerance of the verdict.
    min_length : float
        A cable of this length or shorter flags the pose (as does, for 1R2T and
        3R3T, one shorter than ``ROUNDING · max|b| / accuracy``, whose direction the
        rounding of ``R b`` leaves uncertain beyond ``accuracy``).
    want_mrcv : bool
        Also return the MRCV ``max_{t in RTS} |J_i t|`` (N, m).
    accuracy : float
        Relative accuracy to which margins are certified (see :data:`ACCURACY`).
    violations_out : (N, m) bool array, optional
        For a box ACVS with a box RTS or a ball / product of balls in the
        coordinates (see :func:`coordinate_ellipsoids`) only: receives the
        per-cable violations mask of the numpy path (cable i broken: its slack
        below ``-rt * scale``); a pose where a cable's slack is within
        ``accuracy * scale`` of that is flagged.  Its rows are unspecified on
        flagged poses.  Any layout; one whose columns are contiguous (``strides[0]``
        one item, e.g. ``np.empty((m, N), bool).T``) is written in place, any other
        through a copy.
    out : (margin (N,), verdict (N,), fallback (N,)), optional
        Contiguous float64, bool, bool arrays to write the results into.
    mrcv_out : (N, m) float64 array, optional
        With ``want_mrcv``: the array the MRCV is written into (any layout, as
        ``violations_out``).
    rotation_tol : float, optional
        Per-pose rotation matrices (3R3T) not checked by the caller: a pose whose
        matrix is not a rotation to within this tolerance (``max |RᵀR - I|``, and
        ``det R > 1/2``) is flagged.  Pass half the tolerance the numpy path checks
        with, so that the numpy path decides the poses between the two.

    Returns
    -------
    margin (N,), verdict (N,), mrcv (N, m) or None, fallback (N,)
        A fresh MRCV is cable-major: the (N, m) view of an (m, N) array.

    Algorithm
    ---------
    The support-function closed forms of :mod:`polycdpr.twist` (seed paper,
    Section 3.1, eq. (7); Girard 2005 for zonotopes): per cable the range
    ``J_i c ± r_i`` with ``r_i = Σ_j |J_i G_j|`` (``|J_i| h`` for a box,
    ``Σ_b ||J_i L_b||`` for a sum of ellipsoids); for a box ACVS the margin is
    ``min_i min(l_max,i - (J_i c + r_i), (J_i c - r_i) - l_min,i)``, for rows
    ``c_r l <= d_r`` it is ``min_r d_r - h_RTS(c_r J)``.  Each Jacobian row is
    eq. (1)-(2), (4)-(6) of the seed paper computed inline, poses in parallel
    (numba ``prange``).

    Examples
    --------
    >>> import numpy as np
    >>> from polycdpr.robot import load_robot
    >>> r = load_robot("paper-planar")
    >>> lim = np.asarray(r.velocity_limits)
    >>> mg, ok, _, fb = twist_margins(r.exit_points, r.attachment_points, "2T",
    ...     np.array([[0.1, 0.2]]), None, np.zeros(2), rts_half_widths=np.full(2, 0.1),
    ...     acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9, min_length=1e-9)
    >>> bool(fb[0]), mg.shape
    (False, (1,))
    """
    code, n, _, a, b, m, P, N, rot = kernel_geometry(
        pattern, exit_points, attachment_points, positions, orientation)
    c = _f64(rts_center, (n,))
    if sum(x is not None for x in (rts_half_widths, rts_generators, rts_ellipsoids)) != 1:
        raise InvalidInputError(
            "pass exactly one of rts_half_widths, rts_generators and rts_ellipsoids")
    if (acvs_box is None) == (acvs_rows is None):
        raise InvalidInputError("pass exactly one of acvs_box and acvs_rows")
    zono = rts_generators is not None
    ell = rts_ellipsoids is not None
    h = _f64(rts_half_widths, (n,)) if rts_half_widths is not None else np.zeros(n)
    G = _f64(rts_generators).reshape(n, -1) if rts_generators is not None else np.zeros((n, 0))
    E: Array | None = None
    if rts_ellipsoids is not None:
        Ls = [_f64(L).reshape(n, -1) for L in rts_ellipsoids]
        E = coordinate_ellipsoids(Ls, n)
        Lall = np.ascontiguousarray(np.hstack(Ls)) if Ls else np.zeros((n, 0))
        boff = np.cumsum([0] + [L.shape[1] for L in Ls]).astype(np.int64)
    else:
        Lall, boff = np.zeros((n, 0)), np.zeros(1, dtype=np.int64)
    if acvs_box is not None:
        lo, hi = _f64(acvs_box[0], (m,)), _f64(acvs_box[1], (m,))
        C, d = np.zeros((0, m)), np.zeros(0)
        dmax = float(max(np.abs(lo).max(initial=0.0), np.abs(hi).max(initial=0.0)))
    else:
        assert acvs_rows is not None
        C = _f64(acvs_rows[0]).reshape(-1, m)
        d = _f64(acvs_rows[1]).reshape(-1)
        lo = hi = np.zeros(m)
        dmax = float(np.abs(d).max(initial=0.0))
    if out is not None:
        margin, verdict, flag = out
        for arr, dt in zip(out, (np.float64, np.bool_, np.bool_), strict=True):
            if arr.shape != (N,) or arr.dtype != dt or not arr.flags.c_contiguous:
                raise InvalidInputError(f"out must be contiguous ({N},) float64, bool, bool")
    else:
        margin = np.empty(N)
        verdict = np.empty(N, dtype=np.bool_)
        flag = np.empty(N, dtype=np.bool_)
    hot = acvs_box is not None and (rts_half_widths is not None or E is not None)
    want_viol = violations_out is not None
    min_sq = short_cable_sq(code, b, min_length, accuracy)
    if want_viol and not hot:
        raise InvalidInputError(
            "violations_out needs a box ACVS and a box or coordinate-ball RTS")
    mrcv = _CableMajor(mrcv_out if want_mrcv else None, N, m, np.float64, "mrcv_out",
                       want_mrcv)
    viol = _CableMajor(violations_out, N, m, np.bool_, "violations_out", want_viol)
    if hot:
        c6 = np.zeros(6)
        h6 = np.zeros(6)
        c6[:n] = c
        h6[:n] = h
        _twist_box_kernel(code, a, b, P, rot, 0 if E is None else 1, c6, h6,
                          np.zeros((2, 6)) if E is None else E, lo, hi, float(rt),
                          min_sq, float(accuracy), max(dmax, _TINY),
                          _rotation_tol(rotation_tol), bool(want_mrcv), want_viol, margin,
                          verdict, mrcv.flat, mrcv.stride, viol.flat, viol.stride, flag)
    else:
        _twist_kernel(code, n, a, b, P, rot, c, h, G, zono, ell, Lall, boff,
                      acvs_box is not None, lo, hi, C, d, float(rt), min_sq,
                      float(accuracy), max(dmax, _TINY), _rotation_tol(rotation_tol),
                      bool(want_mrcv), margin, verdict, mrcv.flat, mrcv.stride, flag)
    viol.finish()
    return margin, verdict, mrcv.finish() if want_mrcv else None, flag


def warm_up() -> None:
    """Compile (or load from the on-disk cache) every kernel of this module."""
    a = np.array([[0.0, 1.0], [1.0, 1.0], [0.5, -1.0]])
    b = np.zeros((3, 2))
    P = np.array([[0.5, 0.2]])
    box = (-np.ones(3), np.ones(3))
    twist_margins(a, b, "2T", P, None, np.zeros(2), rts_half_widths=np.ones(2), acvs_box=box,
                  rt=1e-9, min_length=1e-9, want_mrcv=True,
                  violations_out=np.empty((1, 3), dtype=np.bool_))
    twist_margins(a, b, "2T", P, None, np.zeros(2), rts_generators=np.eye(2), acvs_box=box,
                  rt=1e-9, min_length=1e-9, want_mrcv=True)
