"""Small linear-algebra helpers shared by the package.

Each is a few lines of numpy that several modules need with the same meaning:
rows of unit norm, the numerical rank under the one tolerance policy, an
orthonormal basis of a row space, determinants of stacks of small matrices,
read-only copies, and the affine frame of a point cloud (the coordinates in
which a thin set becomes round, so that flatness and tolerances are judged
along each direction at the set's own size in it).

Algorithm
---------
Ranks and frames by the singular value decomposition (Golub and Van Loan,
"Matrix Computations", 4th ed., 2013, section 2.4): a singular value counts
when it exceeds ``rtol * s_max * max(shape)``, the usual numerical-rank
threshold scaled by the relative tolerance of :mod:`polycdpr.tolerance`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance

__all__ = [
    "affine_frame",
    "det",
    "frozen",
    "magnitude",
    "numerical_rank",
    "range_basis",
    "readonly",
    "rounding_rank",
    "unit_rows",
]

Array = NDArray[np.float64]


def frozen(a: ArrayLike) -> Array:
    """A read-only float copy of ``a``."""
    out = np.array(a, dtype=float, copy=True)
    out.flags.writeable = False
    return out


def readonly(a: NDArray[Any]) -> NDArray[Any]:
    """``a`` itself, made read-only (no copy: for arrays nobody else holds)."""
    a.flags.writeable = False
    return a


def magnitude(*arrays: ArrayLike) -> float:
    """The largest absolute entry of the arrays (0 when all are empty)."""
    return float(
        max((np.abs(np.asarray(a, dtype=float)).max(initial=0.0) for a in arrays), default=0.0)
    )


def unit_rows(A: Array, b: Array | None = None) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Rows of ``A`` (and entries of ``b``) divided by the row norms; zero rows kept as they are.

    Returns ``(A / ||a_i||, b / ||a_i||, nonzero)``; ``b`` defaults to zeros.
    """
    A = np.asarray(A, dtype=float)
    bb = np.zeros(A.shape[0]) if b is None else np.asarray(b, dtype=float)
    nrm = np.linalg.norm(A, axis=1)
    nz = nrm > 0
    d = np.where(nz, nrm, 1.0)
    return A / d[:, None], bb / d, nz


def numerical_rank(s: Array, shape: tuple[int, ...], tol: float | None = None) -> int:
    """How many singular values ``s`` (descending) of a matrix of ``shape`` count.

    ``s_i > rtol(tol) * s_0 * max(shape)``: relative to the largest, so units do not matter.
    """
    if s.size == 0 or not s[0] > 0:
        return 0
    return int(np.sum(s > tolerance.rtol(tol) * s[0] * max(shape)))


def rounding_rank(s: Array) -> int:
    """How many singular values ``s`` (descending) exceed ``ROUNDING · ||s||``: the rank
    of every matrix within rounding (in Frobenius norm, Eckart-Young) of the one whose
    singular values these are; below :func:`numerical_rank`'s tolerance, for rows the
    data cannot tell from rank-deficient ones."""
    return int(np.sum(s > tolerance.ROUNDING * float(np.linalg.norm(s))))


def range_basis(M: Array, tol: float | None = None) -> tuple[Array, Array, Array]:
    """``(basis (r, n), s (r,), U (p, r))``: an orthonormal basis of the row space of M (p, n).

    ``M = U diag(s) basis`` up to the singular values that do not count.
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[1]
    if M.shape[0] == 0:
        return np.zeros((0, n)), np.zeros(0), np.zeros((0, 0))
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    r = numerical_rank(s, M.shape, tol)
    return Vt[:r], s[:r], U[:, :r]


def det(M: Array) -> Array:
    """Determinants of a stack of small square matrices (closed form up to 2 x 2)."""
    n = M.shape[-1]
    if n == 1:
        return M[..., 0, 0]
    if n == 2:
        return M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    return np.asarray(np.linalg.det(M))


def affine_frame(
    points: Array, directions: Array | None = None, tol: float | None = None
) -> tuple[Array, Array, Array, Array]:
    """The affine frame of ``conv(points) + cone/span(directions)``.

    Returns ``(c, U, w, N)``: ``c`` the centroid of the points, ``U`` (r, d)
    orthonormal rows spanning the directions in which the set extends, ``w``
    (r,) the set's width along each (``inf`` along a direction of the cone),
    ``N`` (d - r, d) orthonormal rows of the directions in which it is flat.

    A direction is flat when the set's width along it is at most
    ``rtol(tol) * size + ROUNDING * |points|``: below the relative tolerance of
    the set's own size (its largest width), or below the rounding of its
    coordinates.  An aspect ratio of 1e8 is therefore not flat under the
    default tolerance of 1e-9; one of 1e10 is.

    Algorithm
    ---------
    Principal axes of the centred points (and of the unit directions, counted
    at the points' size) by the SVD; the width along each axis measured
    exactly on the points, ``max - min`` of their coordinates.
    """
    P = np.asarray(points, dtype=float)
    d = P.shape[1]
    c = P.mean(axis=0) if P.shape[0] else np.zeros(d)
    Y = P - c
    size = float(np.linalg.norm(Y, axis=1).max(initial=0.0))
    rows = [Y]
    Dn = np.zeros((0, d))
    if directions is not None and np.asarray(directions).shape[0]:
        Dn, _, nz = unit_rows(np.asarray(directions, dtype=float))
        Dn = Dn[nz]
        rows.append(Dn * (size or 1.0))
    M = np.vstack(rows)
    if M.shape[0] == 0 or not np.abs(M).max(initial=0.0) > 0:
        return c, np.zeros((0, d)), np.zeros(0), np.eye(d)
    Vt = np.linalg.svd(M, full_matrices=True)[2]
    Z = Y @ Vt.T
    w = Z.max(axis=0, initial=0.0) - Z.min(axis=0, initial=0.0) if Y.shape[0] else np.zeros(d)
    if Dn.shape[0]:
        along = np.abs(Dn @ Vt.T).max(axis=0) > tolerance.rtol(tol)
        w = np.where(along, np.inf, w)
    finite = w[np.isfinite(w)]
    top = float(finite.max(initial=0.0))
    floor = tolerance.rtol(tol) * top + tolerance.ROUNDING * magnitude(P)
    keep = w > floor
    return c, Vt[keep], w[keep], Vt[~keep]
