"""Fused numba kernel for the wrench-space capacity margin and violations (issue 14).

The number computed is exactly the margin of the ``"wrench-space"`` backend of
:mod:`polycdpr.wrench` (``wrench.capacity_margin``) for a box of tensions and a
box or zonotope RWS, with a constant or per-pose external wrench (gravity): per
pose, the facets of the available wrench set ``W c_T + W G_T u`` from the
(n-1)-subsets of its generators (hyperplane shifting), and the slack of
``Q = -(RWS + w_e)`` against each of them.  The layout of the kernel follows
:mod:`polycdpr.feasibility._kernels` (blocks of poses in ``prange``, every wrench
column built inline, O(N) memory); so does the calling contract, with these sets:

* tensions: a box ``lo <= τ <= hi`` (m,) each; the cables with ``hi > lo`` are
  the generators of the AWS (``G_T = diag(h)`` restricted to them, as
  :mod:`polycdpr.wrench` builds it);
* RWS: centre ``c_r`` (n,) and generators ``G_r`` (n, k_r); ``rws_box=True``
  says ``G_r`` is the diagonal of a box (the faster ``Σ |n_i| h_i`` is then used);
  ``rws_size`` is ``wrench._Required.size()`` (``|c_r| + Σ_j |G_r,j|``);
* ``external_wrench``: (n,) or (N, n), e.g. ``robot.gravity_wrench(positions,
  orientation)``.

Poses flagged for the numpy path (``fallback``): a zero-length cable (for a
turning platform, one too short for its direction to be the numpy path's to the
accuracy: :func:`~polycdpr.feasibility._kernel_arrays.short_cable_sq`); a
rank-deficient or nearly rank-deficient W (the AWS is lower-dimensional and
needs its affine hull, :func:`polycdpr.sets.zonotope.zonotope_hrep`); a subset
whose independence test sits within a factor 2 of the threshold; a failed dual
QR; a facet near the minimum whose normal is too ill-conditioned to certify the
margin to ``accuracy * scale``; non-finite numbers; a margin within that
accuracy of the verdict threshold; when the violations mask is asked for, a
facet's slack (either sign) within ``accuracy * scale`` plus its normal's rounding
of the threshold.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility._kernel_arrays import (
    _f64,
    _rotation_tol,
    kernel_geometry,
    short_cable_sq,
)
from polycdpr.feasibility._kernels import (
    ACCURACY,
    BLOCK,
    _column,
    _not_rotation,
)
from polycdpr.sets._zonotope_kernels import use_dual_route

__all__ = ["facet_plan", "warm_up", "wrench_margins"]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]

_TINY = tolerance.TINY
_ROUNDING = tolerance.ROUNDING


def facet_plan(n: int, k: int) -> tuple[IntArray, IntArray, bool]:
    """``(subsets (F, n-1), complements (F, k-n+1), dual)`` for k generators in R^n,
    subsets in ``itertools.combinations`` order (the rows of the AWS facets)."""
    subsets = np.array(list(itertools.combinations(range(k), n - 1)), dtype=np.int64)
    subsets = subsets.reshape(-1, n - 1)
    others = np.array(
        [[j for j in range(k) if j not in set(s)] for s in subsets.tolist()], dtype=np.int64
    ).reshape(subsets.shape[0], max(k - n + 1, 0))
    dual = use_dual_route(n, k)
    if dual and k != n + 2:
        # the oracle's Gale dual with a 1-D or 0-D kernel; no motion pattern has n > 6
        raise InvalidInputError(f"no kernel for the Gale-dual facets of {k} generators in R^{n}")
    return subsets, others, dual


@numba.njit(parallel=True, cache=True, fastmath=False, nogil=True)
def _wrench_kernel(code: int, n: int, a: Array, b: Array, P: Array, rot: Array,
                   cT: Array, keep: IntArray, hT: Array, cR: Array, GR: Array, rws_box: bool,
                   hR: Array, we: Array, rt: float, rws_size: float, min_sq: float, acc: float,
                   subsets: IntArray, others: IntArray, dual: bool, dual_sign: Array,
                   rot_tol: float, want_viol: bool, margin: Array, verdict: BoolArray,
                   viol: BoolArray, flag: BoolArray) -> None:
    N = P.shape[0]
    m = a.shape[0]
    k = keep.shape[0]
    F = subsets.shape[0]
    kr = GR.shape[1]
    const_rot = rot.shape[0] == 1
    const_we = we.shape[0] == 1
    t = rt
    nblocks = (N + BLOCK - 1) // BLOCK
    for blk in numba.prange(nblocks):
        W = np.empty((n, m))
        col = np.empty(n)
        Gk = np.empty((n, k))
        Gu = np.empty((n, k))
        gnorm = np.empty(k)
        cvec = np.empty(n)
        x = np.empty(n)
        nv = np.empty(n)
        Mq = np.zeros((n, k))
        A = np.empty((n, n))
        Qm = np.empty((k, k))
        Mt = np.empty((k, n))
        R1 = np.empty((n, n))
        sl = np.empty(F)
        sp = np.empty(F)
        sm = np.empty(F)
        vol_f = np.empty(F)
        start = blk * BLOCK
        stop = min(start + BLOCK, N)
        for p in range(start, stop):
            kp = 0 if const_rot else p
            kw = 0 if const_we else p
            bad = code == 3 and not const_rot and rot_tol >= 0.0 \
                and _not_rotation(rot, kp, rot_tol)
            for i in range(m):
                sq = _column(code, a, b, P, rot, p, kp, i, col)
                if not (sq > min_sq):
                    bad = True
                for j in range(n):
                    W[j, i] = col[j]
            # AWS centre W c_T and generators h_j w_j (unit copies for the normals)
            for j in range(n):
                s = 0.0
                for i in range(m):
                    s += W[j, i] * cT[i]
                cvec[j] = s
            sn = 0.0
            for g in range(k):
                s = 0.0
                for j in range(n):
                    v = W[j, keep[g]] * hT[keep[g]]
                    Gk[j, g] = v
                    s += v * v
                nr = math.sqrt(s)
                gnorm[g] = nr
                sn += nr
                sf = nr if nr > 0.0 else 1.0
                for j in range(n):
                    Gu[j, g] = Gk[j, g] / sf
            cn = 0.0
            wn = 0.0
            for j in range(n):
                x[j] = (cvec[j] + cR[j]) + we[kw, j]
                cn += cvec[j] * cvec[j]
                wn += we[kw, j] * we[kw, j]
            cn = math.sqrt(cn)
            wn = math.sqrt(wn)
            pose_sign = 1.0  # sign(det Q · prod R1_jj): orients v as the oracle does
            if dual:
                # Householder QR of Gu^T (k, n): Q (k, k) = [Q1 | K], R1 (n, n)
                for i in range(k):
                    for j in range(n):
                        Mt[i, j] = Gu[j, i]
                    for j in range(k):
                        Qm[i, j] = 1.0 if i == j else 0.0
                for j in range(n):
                    s = 0.0
                    for i in range(j, k):
                        s += Mt[i, j] * Mt[i, j]
                    alpha = math.sqrt(s)
                    if Mt[j, j] > 0.0:
                        alpha = -alpha
                    v0 = Mt[j, j] - alpha
                    vv = s - Mt[j, j] * Mt[j, j] + v0 * v0
                    Mt[j, j] = v0
                    if alpha < 0.0:
                        pose_sign = -pose_sign
                    if vv > 0.0:
                        pose_sign = -pose_sign  # one Householder reflection: det -1
                        for c2 in range(j + 1, n):
                            dot = 0.0
                            for i in range(j, k):
                                dot += Mt[i, j] * Mt[i, c2]
                            f = 2.0 * dot / vv
                            for i in range(j, k):
                                Mt[i, c2] -= f * Mt[i, j]
                        # Q <- Q H_j (accumulate from the right)
                        for i in range(k):
                            dot = 0.0
                            for l2 in range(j, k):
                                dot += Qm[i, l2] * Mt[l2, j]
                            f = 2.0 * dot / vv
                            for l2 in range(j, k):
                                Qm[i, l2] -= f * Mt[l2, j]
                    R1[j, j] = alpha
                    for c2 in range(j + 1, n):
                        R1[j, c2] = Mt[j, c2]
                dmin = np.inf
                dmx = 0.0
                for j in range(n):
                    dj = abs(R1[j, j])
                    dmin = min(dmin, dj)
                    dmx = max(dmx, dj)
                if not (dmin > 2.0 * t * dmx):
                    bad = True
                else:
                    # M = R1^{-1} Q1^T (n, k) once per pose: the normal of subset S is
                    # then M v for the k-vector v that is nonzero only off S
                    for g in range(k):
                        for j in range(n - 1, -1, -1):
                            s = Qm[g, j]
                            for c2 in range(j + 1, n):
                                s -= R1[j, c2] * Mq[c2, g]
                            Mq[j, g] = s / R1[j, j]
            any_valid = False
            chk = 0.0  # an inf or NaN anywhere stays in this sum (min would drop a NaN)
            hmax = 0.0
            for f in range(F):
                if dual:
                    o0, o1, o2 = others[f, 0], others[f, 1], others[f, 2]
                    u0, u1, u2 = Qm[o0, n], Qm[o1, n], Qm[o2, n]
                    w0, w1, w2 = Qm[o0, n + 1], Qm[o1, n + 1], Qm[o2, n + 1]
                    # oriented as the primal cofactors, det([n | G_S]) > 0 (Jacobi's
                    # complementary minors, as in _zonotope_kernels._batched_dual)
                    o_s = pose_sign * dual_sign[f]
                    v0 = (u1 * w2 - u2 * w1) * o_s
                    v1 = (u2 * w0 - u0 * w2) * o_s
                    v2 = (u0 * w1 - u1 * w0) * o_s
                    vol = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
                    for j in range(n):
                        nv[j] = Mq[j, o0] * v0 + Mq[j, o1] * v1 + Mq[j, o2] * v2
                    ln = 0.0
                    for j in range(n):
                        ln += nv[j] * nv[j]
                    ln = math.sqrt(ln)
                elif n == 2:
                    g0 = subsets[f, 0]
                    nv[0] = Gu[1, g0]
                    nv[1] = -Gu[0, g0]
                    ln = math.sqrt(nv[0] * nv[0] + nv[1] * nv[1])
                    vol = ln
                elif n == 3:
                    g0, g1 = subsets[f, 0], subsets[f, 1]
                    nv[0] = Gu[1, g0] * Gu[2, g1] - Gu[2, g0] * Gu[1, g1]
                    nv[1] = Gu[2, g0] * Gu[0, g1] - Gu[0, g0] * Gu[2, g1]
                    nv[2] = Gu[0, g0] * Gu[1, g1] - Gu[1, g0] * Gu[0, g1]
                    ln = math.sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2])
                    vol = ln
                else:
                    for c2 in range(n - 1):
                        for j in range(n):
                            A[j, c2] = Gu[j, subsets[f, c2]]
                    vol = _qr_normal(A, n, nv)
                    ln = 1.0
                if not (math.isfinite(vol) and math.isfinite(ln)):
                    bad = True
                    sl[f] = sp[f] = sm[f] = np.inf
                    vol_f[f] = 0.0
                    continue
                if 0.5 * t < vol <= 2.0 * t:
                    bad = True  # the independence test is too close to call
                if not (vol > t and ln > 0.0):
                    sl[f] = sp[f] = sm[f] = np.inf
                    vol_f[f] = 0.0
                    continue
                any_valid = True
                inv = 1.0 / ln
                half = 0.0
                tf = 0.0
                for j in range(n):
                    nv[j] *= inv
                    tf += nv[j] * x[j]
                if dual:
                    # Gu^T raw = Q1 Q1^T v = v: the subset's generators are orthogonal to
                    # the normal and the others see v (hyperplane shifting's half-width)
                    half = (abs(v0) * gnorm[o0] + abs(v1) * gnorm[o1]
                            + abs(v2) * gnorm[o2]) * inv
                else:
                    for g in range(k):
                        s = 0.0
                        for j in range(n):
                            s += nv[j] * Gk[j, g]
                        half += abs(s)
                if half <= 2.0 * t * sn:
                    bad = True  # a flat (or nearly flat) direction: lower-dimensional AWS
                hmax = max(hmax, half)
                rad = 0.0
                if rws_box:
                    for j in range(n):
                        rad += abs(nv[j]) * hR[j]
                else:
                    for g in range(kr):
                        s = 0.0
                        for j in range(n):
                            s += nv[j] * GR[j, g]
                        rad += abs(s)
                base = half - rad
                chk += half + rad + abs(tf)
                sp[f] = base + tf
                sm[f] = base - tf
                sl[f] = min(sp[f], sm[f])
                vol_f[f] = vol
            if not any_valid:
                bad = True
            mg = np.inf
            for f in range(F):
                if sl[f] < mg:
                    mg = sl[f]
            scale = max(max(hmax + cn, rws_size + wn), _TINY)
            thr = rt * scale
            margin[p] = mg
            verdict[p] = mg >= -thr
            if not (math.isfinite(scale) and math.isfinite(mg) and math.isfinite(chk)):
                bad = True
            elif abs(mg + thr) <= acc * scale:
                bad = True
            else:
                # a facet whose normal carries a rounding error of about ROUNDING /
                # volume (relative; the condition number of unit generators grows as
                # 1 / volume) could be the minimum in an exact evaluation
                lim = mg - acc * scale
                for f in range(F):
                    if vol_f[f] > 0.0 and sl[f] - _ROUNDING * scale / vol_f[f] < lim:
                        bad = True
                        break
            if want_viol:
                # the oracle's mask: facet pair f is columns 2f (+n_f) and 2f+1 (-n_f),
                # broken when its slack is below -thr; a slack within its rounding
                # (as for the margin) of -thr goes to the numpy path
                for f in range(F):
                    if vol_f[f] > 0.0:
                        err = acc * scale + _ROUNDING * scale / vol_f[f]
                        viol[p, 2 * f] = sp[f] < -thr
                        viol[p, 2 * f + 1] = sm[f] < -thr
                        if not (abs(sp[f] + thr) > err and abs(sm[f] + thr) > err):
                            bad = True
                    else:
                        viol[p, 2 * f] = False
                        viol[p, 2 * f + 1] = False
                viol[p, 2 * F] = False
            flag[p] = bad


@numba.njit(inline="always", cache=True, fastmath=False, nogil=True)
def _qr_normal(A: Array, r: int, out: Array) -> float:
    """Unit normal of the r-1 columns of ``A`` (r, r-1) into ``out``, oriented as the
    cofactor vector (``det([out | A]) > 0``), and the (r-1)-volume they span
    (``prod |R_jj|``, the norm of their cofactor vector).

    Algorithm
    ---------
    Householder QR (Golub and Van Loan, *Matrix Computations*, Alg. 5.2.1); the
    normal is the last column of Q, ``H_0 ... H_{r-2} e_{r-1}``, and
    ``det([Q e_{r-1} | Q R]) = det Q · (-1)^(r-1) · prod R_jj`` gives its sign.  A is
    overwritten by the Householder vectors.
    """
    vol = 1.0
    sgn = -1.0 if (r - 1) % 2 else 1.0
    betas = np.empty(r)
    for j in range(r - 1):
        s = 0.0
        for i in range(j, r):
            s += A[i, j] * A[i, j]
        alpha = math.sqrt(s)
        if A[j, j] > 0.0:
            alpha = -alpha
        v0 = A[j, j] - alpha
        vv = s - A[j, j] * A[j, j] + v0 * v0
        A[j, j] = v0
        vol *= abs(alpha)
        if alpha < 0.0:
            sgn = -sgn
        if vv > 0.0:
            sgn = -sgn  # a reflection
        betas[j] = 2.0 / vv if vv > 0.0 else 0.0
        for c in range(j + 1, r - 1):
            dot = 0.0
            for i in range(j, r):
                dot += A[i, j] * A[i, c]
            f = betas[j] * dot
            for i in range(j, r):
                A[i, c] -= f * A[i, j]
    for i in range(r):
        out[i] = 0.0
    out[r - 1] = 1.0
    for j in range(r - 2, -1, -1):
        dot = 0.0
        for i in range(j, r):
            dot += A[i, j] * out[i]
        f = betas[j] * dot
        for i in range(j, r):
            out[i] -= f * A[i, j]
    if sgn < 0.0:
        for i in range(r):
            out[i] = -out[i]
    return vol


def wrench_margins(
    exit_points: Array,
    attachment_points: Array,
    pattern: Any,
    positions: Array,
    orientation: Any,
    tension_box: tuple[Array, Array],
    rws_center: Array,
    rws_generators: Array,
    *,
    rws_box: bool,
    rws_size: float,
    external_wrench: Array | None = None,
    rt: float,
    min_length: float,
    accuracy: float = ACCURACY,
    violations_out: BoolArray | None = None,
    rotation_tol: float | None = None,
) -> tuple[Array, BoolArray, None, BoolArray]:
    """Capacity margins, verdicts and (optionally) violated facets of many poses by
    one fused kernel.

    Parameters
    ----------
    exit_points, attachment_points, pattern, positions, orientation :
        As in :func:`polycdpr.feasibility._kernels.twist_margins`.
    tension_box : (lo (m,), hi (m,))
    rws_center : (n,)
    rws_generators : (n, k_r)
        For a box RWS, ``diag(h)`` restricted to ``h > 0`` with ``rws_box=True``.
    rws_box : bool
    rws_size : float
        ``|c_r| + Σ_j |G_r,j|`` (the RWS's part of the verdict's scale).
    external_wrench : (n,) or (N, n), optional
    rt, min_length, accuracy, rotation_tol :
        As in :func:`~polycdpr.feasibility._kernels.twist_margins`.
    violations_out : (N, 2F + 1) bool array, optional
        Filled with the wrench-space backend's violations mask (F = C(k, n-1) for
        the k cables whose tension can vary): columns ``2f`` / ``2f+1`` say that
        ``Q`` breaks the facet ``+n_f`` / ``-n_f`` of subset f (normals oriented
        ``det([n_f | G_S]) > 0``, as :func:`polycdpr.sets.zonotope.zonotope_facets_batched`
        orients them) by more than the verdict's threshold; the last column (the
        lower-dimensional AWS or a facet-free decision) is False.  A pose where a
        facet's slack is within its rounding of the threshold is flagged, and its
        row is to be taken from the numpy path.

    Returns
    -------
    margin (N,), verdict (N,), None, fallback (N,)

    Algorithm
    ---------
    Hyperplane shifting (Gouttefarde and Krut 2010; Bouchard et al. 2010) and the
    capacity margin ``min_f (b_f - h_Q(±n_f))`` (Guay et al. 2014, Ruiz et al.
    2015), per pose, with the oracle's normals: for 6 DOF and 8 cables the Gale
    dual (one Householder QR of the unit generators per pose; the normal of subset
    S is ``R1^{-1} Q1ᵀ v`` with v the cross product of the kernel-basis rows off
    S, and S is independent when ``|v| > rt``), otherwise the generalised cross
    product (explicit for n <= 3, through a Householder QR of the subset for
    larger n).  Half-widths ``Σ_j |n·g_j|``, slacks
    ``Σ_j |n·g_j| - Σ_j |n·G_r,j| ± n·(W c_T + c_r + w_e)``.

    Examples
    --------
    >>> import numpy as np
    >>> from polycdpr.robot import load_robot
    >>> r = load_robot("kntu-planar")
    >>> tl = np.asarray(r.tension_limits)
    >>> mg, ok, _, fb = wrench_margins(r.exit_points, r.attachment_points, "1R2T",
    ...     np.array([[0.0, 0.0]]), 0.0, (tl[:, 0], tl[:, 1]), np.zeros(3), np.eye(3),
    ...     rws_box=True, rws_size=3.0, rt=1e-9, min_length=1e-9)
    >>> mg.shape, bool(fb[0])
    ((1,), False)
    """
    code, n, _, a, b, m, P, N, rot = kernel_geometry(
        pattern, exit_points, attachment_points, positions, orientation)
    lo, hi = _f64(tension_box[0], (m,)), _f64(tension_box[1], (m,))
    cT = (lo + hi) / 2.0
    hT = (hi - lo) / 2.0
    keep = np.flatnonzero(hT > 0).astype(np.int64)
    cR = _f64(rws_center, (n,))
    GR = _f64(rws_generators).reshape(n, -1)
    hR = np.abs(np.diagonal(GR)).copy() if rws_box else np.zeros(n)
    if rws_box and (GR.shape[1] != n or np.count_nonzero(GR - np.diag(np.diagonal(GR)))):
        # a box with zero half-widths: the general sum (same numbers, no shortcut)
        rws_box = False
    if external_wrench is None:
        we = np.zeros((1, n))
    else:
        we = _f64(external_wrench).reshape(-1, n)
        if we.shape[0] not in (1, N):
            raise InvalidInputError(f"external_wrench must be (n,) or ({N}, {n}), got {we.shape}")
    subsets, others, dual = facet_plan(n, keep.size)
    F = subsets.shape[0]
    want_viol = violations_out is not None
    if violations_out is not None and (violations_out.shape != (N, 2 * F + 1)
                                       or violations_out.dtype != np.bool_
                                       or not violations_out.flags.c_contiguous):
        raise InvalidInputError(
            f"violations_out must be a contiguous ({N}, {2 * F + 1}) bool array")
    viol = violations_out if violations_out is not None else np.empty((0, 1), dtype=np.bool_)
    margin = np.empty(N)
    verdict = np.empty(N, dtype=np.bool_)
    flag = np.empty(N, dtype=np.bool_)
    _wrench_kernel(code, n, a, b, P, rot, cT, keep, hT, cR, GR, bool(rws_box), hR, we,
                   float(rt), float(rws_size), short_cable_sq(code, b, min_length, accuracy),
                   float(accuracy),
                   subsets, others, dual, _dual_signs(subsets, n),
                   _rotation_tol(rotation_tol), want_viol, margin, verdict, viol, flag)
    return margin, verdict, None, flag


def _dual_signs(subsets: IntArray, n: int) -> Array:
    """Per subset S (0-based): ``(-1)^(n(n+1)/2 + 1 + sum(S) + n - 1)``, the factor
    between the Gale dual's cross product and the primal cofactors beside
    ``sign(det Q · prod R1_jj)`` (see :func:`polycdpr.sets._zonotope_kernels._batched_dual`)."""
    parity = (n * (n + 1) // 2 + n + subsets.sum(axis=1)) % 2
    return np.where(parity == 0, 1.0, -1.0)


def warm_up() -> None:
    """Compile (or load from the on-disk cache) the wrench kernel."""
    a = np.array([[0.0, 1.0], [1.0, 1.0], [0.5, -1.0]])
    wrench_margins(a, np.zeros((3, 2)), "2T", np.array([[0.5, 0.2]]), None,
                   (np.zeros(3), np.ones(3)), np.zeros(2), np.eye(2), rws_box=True,
                   rws_size=2.0, rt=1e-9, min_length=1e-9,
                   violations_out=np.empty((1, 7), dtype=np.bool_))
