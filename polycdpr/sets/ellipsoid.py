"""Ellipsoids ``{c + L u : ||u||_2 <= 1}`` and Euclidean balls, in closed form.

An ellipsoid is given by its centre ``c`` (d,) and a shape factor ``L`` (d, k)
of any rank: a rank-deficient ``L`` gives a flat ellipsoid (an ellipse in a
plane of R^3, a segment, a point), which carries its affine hull as equalities
``U_⊥ᵀ (x - c) = 0`` the way a degenerate zonotope does.

Algorithm
---------
With the thin SVD ``L = U_r S_r V_rᵀ`` (r the numerical rank):

* support function ``h(d) = d·c + ||Lᵀ d||_2`` (Cauchy–Schwarz: the maximum of
  ``d·L u`` over the unit ball is attained at ``u = Lᵀd / ||Lᵀd||``);
* image ``M E = {M c + M L u}``: an ellipsoid for every M (exact);
* membership: the minimum-norm solution ``u = V_r S_r⁻¹ U_rᵀ (x - c)`` of the
  least-squares problem ``L u = x - c`` and the residual ``U_⊥ᵀ (x - c)`` (the
  range check); the point ``p = c + U_r U_rᵀ(x - c) / max(1, ||u||)`` lies in
  E, so ``||x - p||`` bounds the distance from x to E and is compared with the
  tolerance.

References
----------
S. Boyd and L. Vandenberghe, "Convex Optimization", Cambridge University
Press, 2004, sections 2.2.2 (ellipsoids) and 3.1.5 (support functions).
A. A. Kurzhanskiy and P. Varaiya, "Ellipsoidal Toolbox", UC Berkeley
EECS-2006-46 (support function and affine image of degenerate ellipsoids).
"""

from __future__ import annotations

import functools
import numbers
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_matrix, as_points, as_vector, check_overflow, norms
from polycdpr.errors import InvalidInputError, UnsupportedOperationError
from polycdpr.sets.base import ConvexSet
from polycdpr.tolerance import ROUNDING, TINY, rtol

if TYPE_CHECKING:
    from polycdpr.sets.hpolytope import HPolytope
    from polycdpr.sets.vpolytope import VPolytope

__all__ = ["Ball", "Ellipsoid"]

FloatArray = NDArray[np.float64]


def _readonly(a: FloatArray) -> FloatArray:
    a.flags.writeable = False
    return a


class Ellipsoid(ConvexSet):
    """The ellipsoid ``{c + L u : ||u||_2 <= 1}``, L of shape (d, k), any rank.

    Parameters
    ----------
    center : array_like, shape (d,)
    L : array_like, shape (d, k)
        Shape factor; k = 0 or ``L = 0`` is the single point c.  ``L Lᵀ`` is the
        shape matrix Q of ``{x : (x - c)ᵀ Q⁻¹ (x - c) <= 1}`` (see
        :meth:`from_shape_matrix`).

    Notes
    -----
    Immutable; the SVD of ``L`` is computed once, on first use.
    ``is_polyhedral`` is False: an ellipsoid of dimension >= 2 has no finite
    H- or V-representation (``to_h``/``to_v`` raise
    :class:`~polycdpr.errors.UnsupportedOperationError`; a point or a segment,
    dimension <= 1, does convert).

    Examples
    --------
    >>> import numpy as np
    >>> E = Ellipsoid([0.0, 0.0], np.diag([2.0, 1.0]))
    >>> float(E.support([1.0, 0.0]))
    2.0
    >>> E.contains_points([[1.9, 0.0], [0.0, 1.1]]).tolist()
    [True, False]
    """

    is_polyhedral = False

    def __init__(self, center: ArrayLike, L: ArrayLike) -> None:
        c = as_vector("center", center)
        if c.size == 0:
            raise InvalidInputError("center must have at least one coordinate, got shape (0,)")
        Lm = as_matrix("L", L)
        if Lm.shape[0] != c.size:
            raise InvalidInputError(
                f"L must have shape ({c.size}, k) to match center of length {c.size}, "
                f"got shape {Lm.shape}"
            )
        self._center = _readonly(c)
        self._L = _readonly(Lm)

    @classmethod
    def from_shape_matrix(cls, center: ArrayLike, Q: ArrayLike) -> Ellipsoid:
        """The ellipsoid ``{x : (x - c)ᵀ Q⁻¹ (x - c) <= 1}`` for Q symmetric PSD (d, d).

        A singular Q gives a flat ellipsoid (``Q⁻¹`` read as the pseudo-inverse on
        range(Q), with ``x - c`` restricted to range(Q)).

        Raises
        ------
        InvalidInputError
            If Q is not square of the centre's size, not symmetric (relative
            asymmetry above the tolerance policy's ``rtol``) or has a negative
            eigenvalue beyond ``rtol`` times the largest.

        Algorithm
        ---------
        Symmetric eigendecomposition ``Q = V diag(w) Vᵀ`` and ``L = V diag(sqrt(w))``,
        so that ``L Lᵀ = Q``.
        """
        c = as_vector("center", center)
        Qm = as_matrix("Q", Q, rows=c.size, cols=c.size)
        t = rtol()
        scale = max(float(np.abs(Qm).max()), TINY)
        if float(np.abs(Qm - Qm.T).max()) > t * scale:
            raise InvalidInputError("Q must be symmetric (a shape matrix), got an asymmetric Q")
        w, V = np.linalg.eigh(0.5 * (Qm + Qm.T))
        if w.size and w.min() < -t * max(float(np.abs(w).max()), TINY):
            raise InvalidInputError(
                f"Q must be positive semidefinite, got an eigenvalue {float(w.min())!r}"
            )
        return cls(c, V * np.sqrt(np.maximum(w, 0.0)))

    # ---- data -------------------------------------------------------------

    @property
    def center(self) -> FloatArray:
        """The centre c, shape (d,)."""
        return self._center

    @property
    def L(self) -> FloatArray:
        """The shape factor L, shape (d, k)."""
        return self._L

    @property
    def shape_matrix(self) -> FloatArray:
        """``Q = L Lᵀ``, shape (d, d)."""
        return self._L @ self._L.T

    @property
    def ambient_dim(self) -> int:
        return int(self._center.size)

    @functools.cached_property
    def _svd(self) -> tuple[FloatArray, FloatArray, int]:
        """``(U, s, r)``: full left singular vectors, singular values, numerical rank."""
        d, k = self._L.shape
        if k == 0:
            return np.eye(d), np.zeros(0), 0
        U, s, _ = np.linalg.svd(self._L, full_matrices=True)
        r = 0 if s[0] == 0.0 else int(np.count_nonzero(s > rtol() * s[0]))
        return U, s, r

    def dim(self) -> int:
        """The affine dimension: the numerical rank of L (singular values above
        ``RTOL`` times the largest)."""
        return self._svd[2]

    def is_empty(self) -> bool:
        return False

    def is_bounded(self) -> bool:
        return True

    def as_ellipsoid(self) -> tuple[FloatArray, FloatArray]:
        """``(center, L)``: an ellipsoid is its own closed form."""
        return self._center, self._L

    @property
    def equalities(self) -> tuple[FloatArray, FloatArray]:
        """``(Aeq, beq)`` of the affine hull: ``Aeq x = beq`` with orthonormal rows
        (zero rows for a full-dimensional ellipsoid)."""
        U, _, r = self._svd
        Aeq = np.ascontiguousarray(U[:, r:].T)
        return Aeq, Aeq @ self._center

    # ---- queries ----------------------------------------------------------

    def support(self, D: ArrayLike) -> Any:
        """Support function ``h(d) = d·c + ||Lᵀ d||_2`` for directions as rows of D.

        Algorithm
        ---------
        Closed form (Cauchy–Schwarz), all directions at once.
        """
        X, single = as_points("D", D, self.ambient_dim)
        h = X @ self._center + norms(X @ self._L, axis=1)
        check_overflow("the support values of the ellipsoid", h)
        return float(h[0]) if single else h

    def support_points(self, D: ArrayLike) -> FloatArray:
        """Points of the ellipsoid attaining the support values: ``c + L Lᵀd / ||Lᵀd||``.

        Rows (N, d) for directions as rows (N, d); a direction orthogonal to
        range(L) gives the centre.
        """
        X, _ = as_points("D", D, self.ambient_dim)
        Y = X @ self._L
        n = norms(Y, axis=1)
        safe = np.where(n > 0.0, n, 1.0)
        return self._center + (Y / safe[:, None]) @ self._L.T

    def _excess(self, P: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(distance bound, scale, radial norm)`` of the rows of P (see the module)."""
        U, s, r = self._svd
        Y = P - self._center
        check_overflow("X: the points' distances from the centre", Y)
        C = Y @ U  # coordinates in the singular basis
        Cr, Cp = C[:, :r], C[:, r:]
        z = norms(Cr / s[:r], axis=1) if r else np.zeros(P.shape[0])
        shrink = 1.0 - 1.0 / np.maximum(z, 1.0)
        along = norms(Cr, axis=1) * shrink
        across = norms(Cp, axis=1) if Cp.shape[1] else np.zeros(P.shape[0])
        size = max(float(s[0]) if s.size else 0.0, TINY)
        scale = np.maximum(norms(Y, axis=1), size)
        return np.hypot(along, across), scale, z

    def contains_points(self, X: ArrayLike, tol: float | None = None) -> Any:
        """Membership of the rows of X: least squares in the singular basis.

        A point counts as inside when its distance bound to the ellipsoid (module
        docstring) is at most ``tol * max(||x - c||, s_max)`` (``s_max`` the
        largest semi-axis), plus for ``tol > 0`` the rounding floor
        ``ROUNDING * (||x|| + ||c||)``: independent of units and of where the
        origin is.
        """
        P, single = as_points("X", X, self.ambient_dim)
        t = rtol(tol)
        dist, scale, _ = self._excess(P)
        slack = t * scale
        if t > 0:
            slack = slack + ROUNDING * (norms(P, axis=1) + float(norms(self._center[None], 1)[0]))
        ok = dist <= slack
        return bool(ok[0]) if single else ok

    # ---- conversions --------------------------------------------------------

    def _polyhedral_generators(self, what: str) -> FloatArray:
        U, s, r = self._svd
        if r > 1:
            raise UnsupportedOperationError(
                f"{what}: an Ellipsoid of dimension {r} (>= 2) has no finite "
                "H- or V-representation; use support(), contains() or a polytope "
                "approximation (inscribed or circumscribed) explicitly"
            )
        return U[:, :r] * s[:r]

    def to_h(self) -> HPolytope:
        """The H-representation of a point or a segment (dimension <= 1).

        Raises
        ------
        UnsupportedOperationError
            For dimension >= 2 (no finite representation exists).
        """
        from polycdpr.sets.zonotope import Zonotope

        return Zonotope(self._center, self._polyhedral_generators("to_h")).to_h()

    def to_v(self) -> VPolytope:
        """The V-representation of a point or a segment (dimension <= 1).

        Raises
        ------
        UnsupportedOperationError
            For dimension >= 2 (no finite representation exists).
        """
        from polycdpr.sets.zonotope import Zonotope

        return Zonotope(self._center, self._polyhedral_generators("to_v")).to_v()

    # ---- operations -----------------------------------------------------------

    def linear_map(self, M: ArrayLike) -> Ellipsoid:
        """The image ``M E = Ellipsoid(M c, M L)`` (exact for any M of shape (p, d))."""
        Mm = self._check_map(M)
        c, L = Mm @ self._center, Mm @ self._L
        check_overflow("the image M E of the ellipsoid by M", c, L)
        return Ellipsoid(c, L)

    def project(self, dims: Sequence[int] | ArrayLike) -> Ellipsoid:
        """The coordinate projection onto ``dims``: ``Ellipsoid(c[dims], L[dims])``."""
        idx = np.nonzero(self._selection(dims))[1]
        return Ellipsoid(self._center[idx], self._L[idx])

    def translate(self, v: ArrayLike) -> Ellipsoid:
        """The translate ``E + v``."""
        vv = as_vector("v", v, size=self.ambient_dim)
        return Ellipsoid(self._center + vv, self._L)

    def __add__(self, other: object) -> ConvexSet:
        """Minkowski sum with a point (an Ellipsoid, Zonotope or V-polytope of
        dimension 0): a translate.

        Raises
        ------
        UnsupportedOperationError
            For any other summand: the sum of an ellipsoid and a set of
            dimension >= 1 is in general not an ellipsoid, nor a polytope.
        """
        if not isinstance(other, ConvexSet):
            return NotImplemented
        if other.ambient_dim != self.ambient_dim:
            raise InvalidInputError(
                "Minkowski sum of sets of different ambient dimensions "
                f"({self.ambient_dim} and {other.ambient_dim})"
            )
        p = _as_point(other)
        if p is not None:
            return self.translate(p)
        if self.dim() == 0:
            return other + _point_set(self._center)
        raise UnsupportedOperationError(
            f"Minkowski sum of an Ellipsoid and a {type(other).__name__}: the result is "
            "neither an ellipsoid nor a polytope; use CvxSet for an exact description"
        )

    def __radd__(self, other: object) -> ConvexSet:
        return self.__add__(other)

    def __repr__(self) -> str:
        return f"Ellipsoid(ambient_dim={self.ambient_dim}, rank={self.dim()})"


def _as_point(S: ConvexSet) -> FloatArray | None:
    """The single point of S when S is a point given in closed form, else None."""
    e = S.as_ellipsoid()
    if e is not None and isinstance(S, Ellipsoid) and S.dim() == 0:
        return e[0]
    z = S.as_zonotope()
    if z is not None and not np.any(z[1]):
        return z[0]
    return None


def _point_set(c: FloatArray) -> ConvexSet:
    from polycdpr.sets.zonotope import Zonotope

    return Zonotope(c, np.zeros((c.size, 0)))


class Ball(Ellipsoid):
    """The Euclidean ball ``{x : ||x - c||_2 <= radius}``, an Ellipsoid with ``L = radius I``.

    Parameters
    ----------
    center : array_like, shape (d,)
        The centre; its length fixes the dimension (see :meth:`origin` for a
        ball about the origin given by its dimension).
    radius : float
        Finite and >= 0 (0 is the point ``center``).

    Examples
    --------
    >>> B = Ball.origin(3, 1.0)
    >>> float(B.support([3.0, 4.0, 0.0]))
    5.0
    """

    def __init__(self, center: ArrayLike, radius: float) -> None:
        c = as_vector("center", center)
        if c.size == 0:
            raise InvalidInputError("center must have at least one coordinate, got shape (0,)")
        if isinstance(radius, (bool, np.bool_)) or not isinstance(radius, numbers.Real):
            raise InvalidInputError(f"radius must be a real number, got {radius!r}")
        r = float(radius)
        if not np.isfinite(r) or r < 0.0:
            raise InvalidInputError(f"radius must be finite and >= 0, got {radius!r}")
        super().__init__(c, r * np.eye(c.size))
        self._radius: float = r

    @classmethod
    def origin(cls, dim: int, radius: float) -> Ball:
        """The ball of ``radius`` about the origin of R^dim."""
        if isinstance(dim, (bool, np.bool_)) or not isinstance(dim, numbers.Integral) or dim < 1:
            raise InvalidInputError(f"dim must be a positive integer, got {dim!r}")
        return cls(np.zeros(int(dim)), radius)

    @property
    def radius(self) -> float:
        """The radius."""
        return self._radius

    def dim(self) -> int:
        return self.ambient_dim if self._radius > 0.0 else 0

    def support(self, D: ArrayLike) -> Any:
        """``h(d) = d·c + radius ||d||_2`` (closed form)."""
        X, single = as_points("D", D, self.ambient_dim)
        h = X @ self._center + self._radius * norms(X, axis=1)
        check_overflow("the support values of the ball", h)
        return float(h[0]) if single else h

    def contains_points(self, X: ArrayLike, tol: float | None = None) -> Any:
        """``||x - c|| <= radius + tol * max(||x - c||, radius)`` (plus, for ``tol > 0``,
        the rounding floor of the coordinates)."""
        P, single = as_points("X", X, self.ambient_dim)
        t = rtol(tol)
        Y = P - self._center
        check_overflow("X: the points' distances from the centre", Y)
        n = norms(Y, axis=1)
        slack = t * np.maximum(n, max(self._radius, TINY))
        if t > 0:
            slack = slack + ROUNDING * (norms(P, axis=1) + float(norms(self._center[None], 1)[0]))
        ok = n - self._radius <= slack
        return bool(ok[0]) if single else ok

    def project(self, dims: Sequence[int] | ArrayLike) -> Ball:
        """The coordinate projection onto ``dims``: a ball of the same radius."""
        idx = np.nonzero(self._selection(dims))[1]
        return Ball(self._center[idx], self._radius)

    def translate(self, v: ArrayLike) -> Ball:
        vv = as_vector("v", v, size=self.ambient_dim)
        return Ball(self._center + vv, self._radius)

    def __repr__(self) -> str:
        if self._center.size <= 12:  # a larger ball by its dimension (notebooks)
            return f"Ball(center={self._center.tolist()}, radius={self._radius!r})"
        return f"Ball(ambient_dim={self._center.size}, radius={self._radius!r})"
