"""Verification of the certificates behind emptiness and boundedness verdicts (no solver here).

An LP solver's "infeasible" or "unbounded" is an opinion computed to a
stopping tolerance; on a needle of aspect ratio 1e10 and beyond it can be
wrong.  Here the certificate the solver returned (a dual vector, a direction)
is checked on the data as given, so that a verdict is never one of the
solver's rounding:

``farkas(A, b, E, e, y, z) -> bool``
    ``{A x <= b, E x = e}`` is empty: an exact Farkas vector is found near
    ``(y, z)``.
``stiemke(A, E, l, u) -> bool``
    ``{r : A r <= 0, E r = 0} = {0}`` (the set is bounded): ``l > 0`` with
    ``A^T l + E^T u = 0`` and ``[A; E]`` of full column rank, shown by a
    floating-point error bound or exactly.
``farkas_within_rounding(A, b, E, e, y, z) -> bool``
    the set is empty for data within their own rounding: ``(y, z)`` is an exact
    Farkas vector of unit rows changed by at most ``ROUNDING`` of their norm (the
    counterpart of a ray within rounding, for rows that are numerically parallel:
    their exact set may only have points ~1/eps of the data's scale away).
``recession_ray(A, E, r) -> bool``
    a direction ``r' != 0`` near ``r`` with ``A r' <= 0, E r' = 0`` exactly, or
    within the rounding of the data (Higham's ``gamma``).
``exact_vertex(A, b, E, e, order) -> x | None``
    a vertex of the set computed and checked in rational arithmetic (a proof
    of non-emptiness where the LPs' points do not verify), returned rounded.

All are one-sided: ``True`` is a proof about the floating-point data read as
exact rationals (for a ray: or about data within their own rounding);
``False`` only means that this certificate did not
prove it (the caller tries another or raises
:class:`~polycdpr.errors.NumericalError`).

Algorithm
---------
A floating-point certificate never satisfies ``A^T y = 0`` exactly, and a
residual of 1e-16 says nothing about a set whose points may lie 1e16 away.
So the certificate is *corrected* exactly, as exact LP codes verify a basis
found in floating point (Applegate, Cook, Dash and Espinoza, "Exact solutions
to linear programming problems", Oper. Res. Letters 35, 2007): the columns of
the homogeneous system ``K w = 0`` that carry the certificate are split into
a basis ``B`` (chosen by QR with column pivoting on ``K diag|w|``) and the rest
``N``; ``w_N`` keeps its floating-point values, read as exact rationals, and
``K_B w_B = -K_N w_N`` is solved in rational arithmetic (:mod:`fractions`), so
that ``K w = 0`` holds exactly; the signs (``y >= 0``, ``b^T y < 0``, ...) are
then checked exactly.  Farkas' lemma (Schrijver, "Theory of linear and
integer programming", 1986, corollary 7.1e) turns the exact vector into
emptiness, Stiemke's lemma (ibid., section 7.8) into boundedness.

Boundedness is first tried in floating point: with ``l >= l_min > 0`` and
``rho = A^T l + E^T u`` bounded above componentwise by
``|fl(rho)| + gamma_k (|A|^T l + |E|^T |u|)`` (Higham, "Accuracy and stability of
numerical algorithms", 2nd ed., 2002, section 3.1, ``gamma_k = k u / (1 - k u)``),
every ``r`` of the recession cone has ``l_min ||A r|| <= ||rho|| ||r||``, so
``sigma_min([A; E]) l_min > ||rho||`` (with the SVD's backward error taken off
``sigma_min``, Golub and Van Loan, "Matrix computations", 4th ed., 2013,
section 8.6) proves ``r = 0``: a few mat-vecs on a certificate the LP already
gave, for every well-conditioned set.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from polycdpr import tolerance

__all__ = [
    "UNIT_ROUNDOFF",
    "exact_vertex",
    "farkas",
    "farkas_within_rounding",
    "gamma",
    "recession_ray",
    "stiemke",
    "stiemke_float",
]

Array = NDArray[np.float64]

#: unit roundoff of IEEE double precision
UNIT_ROUNDOFF = float(np.finfo(float).eps) / 2.0
_U = UNIT_ROUNDOFF
#: a basis column or row counts when its QR pivot exceeds this share of the largest; a
#: choice of basis, not a tolerance: a wrong choice fails the exact check afterwards
_PIVOT = 1e-13


def gamma(k: int) -> float:
    """Higham's ``gamma_k = k u / (1 - k u)``: the relative error bound of a k-term dot product."""
    ku = k * _U
    return ku / (1.0 - ku) if ku < 0.5 else np.inf


def _frac(v: Array) -> list[Fraction]:
    return [Fraction(float(x)) for x in v]


def _solve_exact(M: list[list[Fraction]], rhs: list[Fraction]) -> list[Fraction] | None:
    """Gaussian elimination in rationals; None if ``M`` is singular."""
    k = len(rhs)
    R = [[*row, r] for row, r in zip(M, rhs, strict=True)]
    for c in range(k):
        p = next((i for i in range(c, k) if R[i][c] != 0), None)
        if p is None:
            return None
        R[c], R[p] = R[p], R[c]
        piv = R[c][c]
        for i in range(c + 1, k):
            f = R[i][c]
            if f != 0:
                f = f / piv
                Ri, Rc = R[i], R[c]
                for j in range(c, k + 1):
                    Ri[j] -= f * Rc[j]
    x = [Fraction(0)] * k
    for i in range(k - 1, -1, -1):
        s = R[i][k] - sum((R[i][j] * x[j] for j in range(i + 1, k)), Fraction(0))
        x[i] = s / R[i][i]
    return x


def _rank(M: Array) -> int:
    """Numerical rank of ``M`` with unit columns (a basis size, not a tolerance decision)."""
    if M.size == 0:
        return 0
    cn = np.linalg.norm(M, axis=0)
    M = M[:, cn > 0] / cn[cn > 0]
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > _PIVOT * s[0]))


def _pivots(M: Array, k: int) -> NDArray[np.intp]:
    """The first ``k`` columns of ``M`` chosen by QR with column pivoting."""
    if M.size == 0 or k == 0:
        return np.zeros(0, dtype=np.intp)
    _, piv = scipy.linalg.qr(M, mode="r", pivoting=True)
    return np.asarray(piv[:k], dtype=np.intp)


def _exact_null_vector(
    K: Array, w: Array, weight: Array, k: int | None = None
) -> tuple[list[Fraction], int] | None:
    """An exact ``w'`` with ``K_R w' = 0`` on a maximal independent set of rows ``R``.

    ``w'`` equals ``w`` (read exactly) off a basis ``B`` of ``k`` columns (the numerical
    rank of ``K`` unless given) chosen by QR with
    column pivoting on ``K diag(weight)``; on ``B`` it solves the rows ``R`` (chosen by
    pivoting on ``K_B^T``) exactly.  The other rows of ``K`` are *not* guaranteed: the
    caller checks every row exactly.  Returns ``(w', |B|)``; None when the chosen basis
    is exactly singular.
    """
    s = K.shape[1]
    if k is None:
        k = _rank(K)  # else forced (a basis of full rank is tried even if it looks singular)
    # weights floored so that a column the certificate does not use can still be basic
    weight = np.maximum(weight, 1e-30 * float(weight.max(initial=0.0)))
    B = _pivots(K * weight[None, :], k)
    wq = _frac(w)
    if B.size == 0:
        return wq, 0
    R = _pivots(K[:, B].T, B.size)
    inB = np.zeros(s, dtype=bool)
    inB[B] = True
    N = np.flatnonzero(~inB)
    M = [_frac(K[i, B]) for i in R]
    rhs = [-v for v in _exact_dots(K[np.ix_(R, N)], [wq[j] for j in N])] if N.size else (
        [Fraction(0)] * R.size)
    sol = _solve_exact(M, rhs)
    if sol is None:
        return None
    for j, v in zip(B, sol, strict=True):
        wq[j] = v
    return wq, int(B.size)


def _exact_dots(M: Array, w: list[Fraction]) -> list[Fraction]:
    """``M @ w`` exactly, ``M`` read as the rationals its floats are.

    In integers: each float of ``M`` is an integer times a power of two (one common
    power per matrix) and ``w`` is put over one denominator, so each row costs one
    integer dot product and one Fraction (the hot part of every exact check).
    """
    M = np.asarray(M, dtype=float).reshape(-1, len(w))
    if M.size == 0:
        return [Fraction(0)] * M.shape[0]
    den = math.lcm(*(x.denominator for x in w))
    W = [x.numerator * (den // x.denominator) for x in w]
    mant, ex = np.frexp(M)
    ints = (mant * 2.0**53).astype(np.int64)
    nz = ints != 0
    if not nz.any():
        return [Fraction(0)] * M.shape[0]
    e0 = int((ex[nz] - 53).min())
    shift = np.where(nz, ex - 53 - e0, 0)
    scale = Fraction(2) ** e0 / den
    out = []
    for i in range(M.shape[0]):
        acc = 0
        for j in np.flatnonzero(nz[i]):
            acc += (int(ints[i, j]) << int(shift[i, j])) * W[j]
        out.append(acc * scale)
    return out


def farkas(A: Array, b: Array, E: Array, e: Array, y: Array, z: Array) -> bool:
    """Whether ``(y, z)`` leads to an exact proof that ``{A x <= b, E x = e}`` is empty.

    The proof is a rational ``(y', z')`` with ``y' >= 0``, ``A^T y' + E^T z' = 0`` and
    ``b^T y' + e^T z' < 0`` (Farkas' lemma): it is found by the exact correction of
    the module docstring, with the rows where ``y`` is negligible (below 1e-12 of its
    largest entry) left out, and checked in rational arithmetic.

    Parameters
    ----------
    A, b, E, e : ndarray
        The data as given (not normalised: normalising rounds).
    y, z : ndarray
        The solver's multipliers of the inequalities and the equalities.
    """
    y = np.maximum(np.asarray(y, dtype=float), 0.0)
    z = np.asarray(z, dtype=float)
    top = max(float(y.max(initial=0.0)), float(np.abs(z).max(initial=0.0)))
    if not (top > 0.0 and np.isfinite(top)):
        return False
    y, z = y / top, z / top
    S = np.flatnonzero(y > 1e-12)
    K = np.hstack([A[S].T, E.T])
    w = np.concatenate([y[S], z])
    c = np.concatenate([b[S], e])
    # no refusal on the sign of c @ w in floating point: on a tiny gap far away the
    # solver's y leaves a residual that outweighs the gap until it is corrected
    found = _exact_null_vector(K, w, np.abs(w) * np.linalg.norm(K, axis=0))
    if found is None:
        return False
    wq = found[0]
    if any(v < 0 for v in wq[: S.size]):
        return False
    if any(v != 0 for v in _exact_dots(K, wq)):
        return False
    return _exact_dots(c, wq)[0] < 0


def farkas_within_rounding(A: Array, b: Array, E: Array, e: Array, y: Array, z: Array) -> bool:
    """Whether ``(y, z)`` shows ``{A x <= b, E x = e}`` empty for data within their rounding.

    On the unit rows ``[A'; E'] = D [A; E]`` (``D`` the inverse row norms; the
    certificate becomes ``w = D^-1 (y, z)``): with ``y >= 0`` and the residual
    ``r = A'^T w_y + E'^T w_z``, the rows ``M - w r^T / |w|^2`` (a change of norm
    ``|r| / |w|``) have ``w`` as an exact Farkas vector.  So when
    ``|r| <= ROUNDING |[A'; E']|_F |w|`` (rows within rounding, in norm, of rows
    for which the set is empty; the Eckart-Young sense of
    :func:`polycdpr.sets._polyhedral_lp.is_positively_spanning`'s rank rule) and
    ``b'^T w`` is negative beyond its rounding bound (Higham's ``gamma``), the set
    is empty for data within their rounding.  The counterpart of
    :func:`recession_ray`'s "within the rounding of the data": on rows that are
    numerically parallel the exact set of the floating-point data may keep points
    only about 1/eps of the data's scale away, which no LP finds and no exact
    vector rules out.
    """
    y = np.maximum(np.asarray(y, dtype=float), 0.0)
    z = np.asarray(z, dtype=float)
    nA = np.linalg.norm(A, axis=1)
    nE = np.linalg.norm(E, axis=1)
    if not (np.all(nA > 0) and np.all(nE > 0)):
        return False
    wy, wz = y * nA, z * nE
    top = max(float(wy.max(initial=0.0)), float(np.abs(wz).max(initial=0.0)))
    if not (top > 0.0 and np.isfinite(top)):
        return False
    wy, wz = wy / top, wz / top
    An, En = A / nA[:, None], E / nE[:, None]
    bn, en = b / nA, e / nE
    res = An.T @ wy + En.T @ wz
    size = float(np.sqrt(np.sum(An * An) + np.sum(En * En)))
    wn = float(np.sqrt(wy @ wy + wz @ wz))
    gap = float(bn @ wy + en @ wz)
    gap_err = max(gamma(wy.size + wz.size + 1), tolerance.ROUNDING) * float(
        np.abs(bn) @ wy + np.abs(en) @ np.abs(wz))
    return bool(float(np.linalg.norm(res)) <= tolerance.ROUNDING * size * wn
                and gap + gap_err < 0.0)


def stiemke(A: Array, E: Array, lam: Array | None = None, u: Array | None = None) -> bool:
    """Whether ``{r : A r <= 0, E r = 0} = {0}`` is proved by ``(lam, u)`` (or by ``lam = 1``).

    ``A`` must have no zero rows (they do not restrict the cone).  First the
    floating-point bound of the module docstring on ``(lam, u)``; then the exact
    correction, once from ``(lam, u)`` and once from ``lam = 1, u = 0`` (for ``d + 1``
    rows in R^d this is the exact test itself): the basis is ``n`` columns, so a
    non-singular exact solve also proves the full column rank.
    """
    m, n = A.shape
    p = E.shape[0]
    if m + p < n:
        return False
    tries: list[tuple[Array, Array]] = []
    if lam is not None:
        ll = np.asarray(lam, dtype=float)
        uu = np.zeros(p) if u is None else np.asarray(u, dtype=float)
        if ll.size == m and np.all(ll > 0) and np.all(np.isfinite(ll)):
            if stiemke_float(A, E, ll, uu):
                return True
            tries.append((ll, uu))
    tries.append((np.ones(m), np.zeros(p)))
    K = np.hstack([A.T, E.T])
    for ll, uu in tries:
        w = np.concatenate([ll, uu])
        weight = np.abs(w) * np.linalg.norm(K, axis=0)
        found = _exact_null_vector(K, w, weight, n)
        # the basis must be n columns: then the exact solve proves rank n
        if found is None or found[1] < n:
            continue
        wq = found[0]
        if any(v <= 0 for v in wq[:m]):
            continue
        if all(v == 0 for v in _exact_dots(K, wq)):
            return True
    return False


def stiemke_float(
    A: Array,
    E: Array,
    lam: Array,
    u: Array,
    *,
    sv: Array | None = None,
    row_err: float = 0.0,
) -> bool:
    """The floating-point proof of ``{A r <= 0, E r = 0} = {0}`` (module docstring).

    ``sv`` are the singular values of ``[A; E]`` if already computed; ``row_err``
    is a componentwise relative error of the rows of ``A`` against the data the
    claim is about (``u`` for rows divided by their norms, whose cone is the
    data's), added to both bounds.
    """
    n = A.shape[1]
    k = A.shape[0] + E.shape[0]
    if lam.size != A.shape[0] or not (np.all(lam > 0) and np.all(np.isfinite(lam))):
        return False
    absl = np.abs(A).T @ lam
    rho = A.T @ lam + E.T @ u
    err = row_err * (1.0 + 2.0 * _U)
    rho_hi = np.abs(rho) + gamma(k + 1) * (absl + np.abs(E).T @ np.abs(u)) + err * absl
    # the norm of the bound, itself rounded up
    rho_norm = float(np.linalg.norm(rho_hi)) * (1.0 + gamma(k + 1))
    s = np.linalg.svd(np.vstack([A, E]), compute_uv=False) if sv is None else sv
    if s.size < n:
        return False
    # the computed singular values are exact for S + dS with ||dS|| <= c u ||S||
    # (backward stability of the SVD), c taken generously; the rows' own error by Weyl
    s_min = float(s[-1]) - 10.0 * max(k, n) * _U * float(s[0])
    s_min -= err * float(np.linalg.norm(A)) * (1.0 + gamma(2))
    return s_min * float(lam.min()) * (1.0 - gamma(2)) > rho_norm


def recession_ray(A: Array, E: Array, r: Array) -> bool:
    """Whether a direction ``r' != 0`` near ``r`` is a ray of ``{A r' <= 0, E r' = 0}``.

    First ``r`` itself is checked in floating point (every row certainly negative,
    or every row within the rounding bound below).  Then ``r'`` keeps the
    components of ``r`` off a basis and solves exactly, on the
    basis, the equalities and the inequality rows tight at ``r`` (those with
    ``a_i·r`` above ``-1e-6 ||a_i|| ||r||``, added from the tightest while they are
    independent and leave a direction free).  It is a ray if every row holds in
    rational arithmetic, or, rounded to floating point (``|r'|`` of unit size),
    within the rounding of the data: ``a_i·r' <= g |a_i|·|r'|`` and
    ``|e_j·r'| <= g |e_j|·|r'|`` with ``g = max(gamma_(n+1), ROUNDING)`` (a row
    ``a_i·r'`` certainly above that refutes it).  The second kind is the
    direction along which a numerically rank-deficient set (the preimage under
    a rank-deficient map, e.g.) extends: its data, exactly, may close it 1e16
    times its size away; within their rounding they do not.  A row with
    ``a_i·r > 1e-6 ||a_i|| ||r||`` (left beyond any LP's accuracy) refutes ``r``
    at once.
    """
    r = np.asarray(r, dtype=float)
    n = r.size
    top = float(np.abs(r).max(initial=0.0))
    if not (top > 0.0 and np.isfinite(top)):
        return False
    r = r / top
    v = A @ r
    # normwise: a component of r at the rounding level makes no row tight or violated
    mag = np.linalg.norm(A, axis=1) * float(np.linalg.norm(r))
    if np.any(v > 1e-6 * mag):
        return False  # a row the direction clearly leaves (beyond any LP's accuracy)
    if E.shape[0] == 0 and np.all(v + gamma(n + 1) * (np.abs(A) @ np.abs(r)) < 0.0):
        return True  # every row certainly negative at r itself (Higham's dot-product bound)
    if _within_rounding(A, E, r):
        return True  # r itself (a polished LP vertex, say): no exact arithmetic needed
    tight = np.flatnonzero(v > -1e-6 * mag)
    order = tight[np.argsort(-v[tight] / np.where(mag[tight] > 0, mag[tight], 1.0),
                             kind="stable")]
    F = E.copy()
    rank = int(np.linalg.matrix_rank(F)) if F.shape[0] else 0
    if rank >= n:
        return False
    for i in order:
        if rank >= n - 1:
            break
        G = np.vstack([F, A[i : i + 1]])
        g = int(np.linalg.matrix_rank(G))
        if g > rank:
            F, rank = G, g
    found = _exact_null_vector(F, r, np.abs(r) + 1e-30) if F.shape[0] else (_frac(r), 0)
    if found is None:
        return False
    rq = found[0]
    if all(x == 0 for x in rq):
        return False
    if all(v == 0 for v in _exact_dots(E, rq)) and all(v <= 0 for v in _exact_dots(A, rq)):
        return True
    return _within_rounding(A, E, np.array([float(x) for x in rq]))


def _within_rounding(A: Array, E: Array, r: Array) -> bool:
    """``a_i·r <= g |a_i|·|r|`` and ``|e_j·r| <= g |e_j|·|r|``, g = max(gamma_(n+1), ROUNDING)."""
    top = float(np.abs(r).max(initial=0.0))
    if not top > 0.0:
        return False
    r = r / top
    rel = max(gamma(r.size + 1), tolerance.ROUNDING)
    ok_a = A @ r <= rel * (np.abs(A) @ np.abs(r))
    ok_e = np.abs(E @ r) <= rel * (np.abs(E) @ np.abs(r))
    return bool(ok_a.all() and ok_e.all())


def exact_vertex(
    A: Array, b: Array, E: Array, e: Array, order: NDArray[np.intp], tries: int | None = None
) -> Array | None:
    """A point of ``{A x <= b, E x = e}`` proved in rational arithmetic, rounded; or None.

    The candidate vertices solve the equalities and ``n - rank E`` inequality
    rows taken in ``order`` (e.g. the rows an infeasibility certificate leans on,
    largest multiplier first), leaving out one of the first ``n + 1`` rows in turn
    (for a simplex: each of its vertices).  A candidate counts only if it satisfies
    every row exactly; the rounded point then satisfies every row to the
    rounding of evaluating it.
    """
    n = A.shape[1]
    order = np.asarray(order, dtype=np.intp)
    kE = _rank(E.T) if E.shape[0] else 0
    RE = _pivots(E.T, kE) if kE else np.zeros(0, dtype=np.intp)
    n_out = min(order.size, n + 1) if tries is None else min(order.size, tries)
    for skip in range(n_out):
        rest = np.delete(order, skip)
        F = E[RE]
        chosen: list[int] = []
        rank = kE
        for i in rest:
            if rank >= n:
                break
            G = np.vstack([F, A[i : i + 1]])
            if _rank(G.T) > rank:
                F, rank = G, rank + 1
                chosen.append(int(i))
        # numerically dependent rows may still be independent exactly: fill up in order
        # and let the exact solve decide
        extra = [int(i) for i in rest if int(i) not in chosen][: n - rank]
        if rank + len(extra) < n:
            continue
        if extra:
            F = np.vstack([F, A[extra]])
            chosen += extra
        M = [_frac(row) for row in F]
        rhs = _frac(np.concatenate([e[RE], b[chosen]]))
        x = _solve_exact(M, rhs)
        if x is None:
            continue
        if any(v != Fraction(float(t)) for v, t in zip(_exact_dots(E, x), e, strict=True)):
            continue
        if all(v <= Fraction(float(t)) for v, t in zip(_exact_dots(A, x), b, strict=True)):
            return np.array([float(v) for v in x])
    return None
