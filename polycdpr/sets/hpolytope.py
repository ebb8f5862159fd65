"""H-polytopes ``{x : A x <= b, Aeq x = beq}`` (possibly unbounded, empty or flat).

About 700 lines, one class and its two vectorised membership kernels; the LPs
live in :mod:`._polyhedral_lp`, cdd in :mod:`._cdd`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr._linalg import affine_frame, magnitude, range_basis, unit_rows
from polycdpr._linalg import frozen as _frozen
from polycdpr._validation import (
    as_finite,
    as_matrix,
    as_points,
    as_vector,
    check_overflow,
    norms,
)
from polycdpr.errors import InvalidInputError, NumericalError, UnboundedError
from polycdpr.sets import _cdd
from polycdpr.sets import _polyhedral_lp as plp
from polycdpr.sets.base import ConvexSet

if TYPE_CHECKING:
    from polycdpr.sets.vpolytope import VPolytope

__all__ = ["HPolytope"]

Array = NDArray[np.float64]


class HPolytope(ConvexSet):
    """The polyhedron ``{x in R^d : A x <= b, Aeq x = beq}``.

    Parameters
    ----------
    A : array_like, shape (m, d)
        Inequality rows; ``(0, d)`` for none.
    b : array_like, shape (m,)
    Aeq : array_like, shape (p, d), optional
        Equality rows (a lower-dimensional set carries them).
    beq : array_like, shape (p,), optional
        Required exactly when ``Aeq`` is given.

    Notes
    -----
    Immutable: the arrays are stored as read-only copies.  Emptiness,
    boundedness, the affine dimension and the V-representation are computed
    on first use and cached (tri-state caches, as CORA does).
    """

    def __init__(
        self,
        A: ArrayLike,
        b: ArrayLike,
        Aeq: ArrayLike | None = None,
        beq: ArrayLike | None = None,
    ) -> None:
        A_ = as_matrix("A", A)
        d = A_.shape[1]
        if d == 0:
            raise InvalidInputError("A must have at least one column (the ambient dimension)")
        b_ = as_vector("b", b, A_.shape[0]) if A_.shape[0] else _empty_vector("b", b)
        if (Aeq is None) != (beq is None):
            raise InvalidInputError("Aeq and beq must be given together")
        if Aeq is None:
            Ae, be = np.zeros((0, d)), np.zeros(0)
        else:
            Ae = as_matrix("Aeq", Aeq, cols=d)
            be = as_vector("beq", beq, Ae.shape[0]) if Ae.shape[0] else _empty_vector("beq", beq)
        self._set_arrays(A_, b_, Ae, be)

    def _set_arrays(self, A: Array, b: Array, Aeq: Array, beq: Array) -> None:
        self._A, self._b = _frozen(A), _frozen(b)
        self._Aeq, self._beq = _frozen(Aeq), _frozen(beq)
        self._empty: bool | None = None
        self._bounded: bool | None = None
        self._dim: int | None = None
        self._v: VPolytope | None = None
        self._minimal: HPolytope | None = None
        # a point deep inside (None until is_empty() ran, or if empty): the reference
        # point that makes scales and LPs independent of where the origin is
        self._x0: Array | None = None
        # the rounding frame (c, T) of a bounded set; False once known to be unavailable
        self._frame_cache: tuple[Array, Array] | bool | None = None
        # the set's width along each unit inequality row (None until known)
        self._widths: Array | None = None

    @classmethod
    def _trusted(
        cls,
        A: Array,
        b: Array,
        Aeq: Array | None = None,
        beq: Array | None = None,
        *,
        empty: bool | None = None,
        bounded: bool | None = None,
        dim: int | None = None,
        x0: Array | None = None,
        v: VPolytope | None = None,
        widths: Array | None = None,
        minimal: bool = False,
    ) -> HPolytope:
        """An H-polytope from arrays this package computed, with what is known of it.

        The one way for another set (a V-polytope's facets, a minimal form, a
        zonotope's closed form) to hand over facts it has established, instead
        of writing into this object's caches: the arrays are not validated
        again, and every fact given must be true of the set.
        """
        out = cls.__new__(cls)
        d = A.shape[1]
        Ae = np.zeros((0, d)) if Aeq is None else Aeq
        be = np.zeros(0) if beq is None else beq
        out._set_arrays(A, b, Ae, be)
        out._empty, out._bounded, out._dim, out._x0, out._v = empty, bounded, dim, x0, v
        if widths is not None:
            out._widths = _frozen(widths)
        if minimal:
            out._minimal = out
        return out

    # ---- attributes ----------------------------------------------------------

    @property
    def A(self) -> Array:
        """Inequality matrix, shape (m, d) (read-only)."""
        return self._A

    @property
    def b(self) -> Array:
        """Inequality offsets, shape (m,) (read-only)."""
        return self._b

    @property
    def Aeq(self) -> Array:
        """Equality matrix, shape (p, d), p = 0 when none (read-only)."""
        return self._Aeq

    @property
    def beq(self) -> Array:
        """Equality offsets, shape (p,) (read-only)."""
        return self._beq

    @property
    def ambient_dim(self) -> int:
        return int(self._A.shape[1])

    # ---- predicates --------------------------------------------------------------

    def is_empty(self) -> bool:
        """Whether no point satisfies the constraints.

        Each answer is verified: ``False`` comes with a point that satisfies
        every row within ``lp_rtol()`` of the set's size (kept as the set's
        reference point), ``True`` with a Farkas certificate proved in exact
        arithmetic on the data as given or, for rows parallel to rounding (the
        preimage of a box under a rank-deficient map), on data within their own
        rounding; when none verifies the answer is withheld
        (:class:`~polycdpr.errors.NumericalError`).

        Algorithm
        ---------
        Feasibility of the Chebyshev-centre LP (capped radius), by Clarabel,
        refined around its own answer (:func:`polycdpr.sets.plp.interior_point`),
        so that a set far from the origin is judged at its own size: a gap of
        1e-3 between two half-spaces at x = 1e6 is an empty set.  An
        infeasibility verdict is accepted only through Farkas' lemma: ``y >= 0``,
        ``z`` with ``A^T y + Aeq^T z = 0`` and ``b^T y + beq^T z < 0``, taken from
        the LP's dual ray and corrected to an exact rational vector on a basis
        (Applegate et al., Oper. Res. Letters 35, 2007;
        :mod:`polycdpr.sets._lp_certificates`); otherwise HiGHS is asked for a
        point and a Farkas vector, and a vertex is tried in exact arithmetic.

        Raises
        ------
        NumericalError
            If neither a point nor an emptiness certificate verifies.
        """
        if self._empty is None:
            self._x0 = plp.interior_point(self._A, self._b, self._Aeq, self._beq)
            self._empty = self._x0 is None
        return self._empty

    def _origin(self) -> Array:
        """The cached interior point (the set must be non-empty)."""
        if self._x0 is None:
            if self._empty is not None and not self._empty:
                # emptiness was decided elsewhere (e.g. set by a constructor): find the point
                self._x0 = plp.interior_point(self._A, self._b, self._Aeq, self._beq)
            elif self.is_empty():
                raise InvalidInputError("an empty set has no interior point")
            if self._x0 is None:
                raise NumericalError("no point found in a set known to be non-empty")
        return self._x0

    def is_bounded(self) -> bool:
        """Whether the set is bounded (the empty set is).

        ``True`` comes with a verified Stiemke certificate, ``False`` with a
        recession direction verified exactly or within the rounding of the
        data (``a_i·r <= gamma_n |a_i|·|r|``, Higham, "Accuracy and stability
        of numerical algorithms", 2002, section 3.1); when neither verifies,
        :class:`~polycdpr.errors.NumericalError`.

        Algorithm
        ---------
        The recession cone ``{y : A y <= 0, Aeq y = 0}`` is ``{0}`` iff, by
        Stiemke's lemma, ``[A; Aeq]`` has full column rank and ``A^T l`` lies in
        the row space of ``Aeq`` for some ``l >= 1`` (one LP).  The LP's ``l`` is
        verified by a floating-point error bound (``sigma_min([A; Aeq]) min l``
        above the rounding bound of ``||A^T l + Aeq^T u||``), else corrected and
        checked in exact arithmetic; rays come from support LPs over the cone
        cut by a box (:func:`polycdpr.sets.plp.is_positively_spanning`).

        Raises
        ------
        NumericalError
            If neither a certificate of boundedness nor a ray verifies.
        """
        if self._bounded is None:
            self._bounded = self.is_empty() or plp.is_positively_spanning(self._A, self._Aeq)
        return self._bounded

    def dim(self) -> int:
        """Affine dimension: ``d - rank`` of the equalities (given and implicit); -1 if empty.

        Algorithm
        ---------
        Implicit equalities by the iterated common-slack LP
        (:func:`polycdpr.sets.plp.implicit_equalities`), then the rank of the
        equality rows by SVD.
        """
        if self._dim is None:
            frame = self._frame()
            if self.is_empty():
                self._dim = -1
            elif frame is not None:
                self._dim = int(frame[1].shape[1])
            elif self._minimal is not None:
                self._dim = self._minimal._dim_of_equalities()
            else:
                P = self.normalized()
                x0 = self._origin()
                imp = plp.implicit_equalities(P.A, P.b - P.A @ x0, P.Aeq, P.beq - P.Aeq @ x0)
                if imp is None:
                    # the set has a verified point: an LP that finds none is not evidence
                    raise NumericalError(
                        "implicit-equality LP found no point in a set with a verified point"
                    )
                else:
                    self._dim = self.ambient_dim - _rank(np.vstack([P.Aeq, P.A[imp]]))
        return self._dim

    def _dim_of_equalities(self) -> int:
        return self.ambient_dim - _rank(self._Aeq)

    def _frame(self) -> tuple[Array, Array] | None:
        """The rounding frame ``(c, T)`` of a bounded non-empty set (cached), else None.

        None also when the LPs cannot round the set (an LP reports a bounded set
        unbounded, e.g. at aspect ratios near 1e12); callers then use the
        methods that need no frame.
        """
        if self._frame_cache is None:
            self._frame_cache = False
            if self._v is None and not self.is_empty() and self.is_bounded():
                try:
                    frame = plp.rounding_frame(
                        self._A, self._b, self._Aeq, self._beq, self._origin()
                    )
                except NumericalError:
                    frame = None
                if frame is not None:
                    self._frame_cache = frame
        return self._frame_cache if isinstance(self._frame_cache, tuple) else None

    def contains_points(self, X: ArrayLike, tol: float | None = None) -> Any:
        """Which rows of ``X`` satisfy every constraint, within ``rtol(tol)``.

        Each row is judged along its own normal (:func:`polycdpr.tolerance.along`),
        so that a set thin along one normal is not judged at the size of another.
        When the set came from its vertices, a unit row ``a·x <= b`` holds when
        ``a·x - b <= tol * w + ROUNDING * (|a|·|x| + |b|)`` with ``w`` the set's
        exact width along ``a``; otherwise ``w`` is
        ``max(b - a·x0, |a·(x - x0)|)`` with ``x0`` an interior point (the row's
        distance from the set's inside, a lower bound of the width, and the
        point's offset along the normal): measured from the set itself, so
        that the verdict does not depend on where the origin is, and computed
        without an LP.  Equalities at ``tol`` times the set's size
        (``max(||x - x0||, max_j |b_j - a_j·x0|)``), with ``|.|``.
        Returns an (N,) bool array, or a bool for a single point (d,).
        """
        P, single = as_points("X", X, self.ambient_dim)
        rt = tolerance.rtol(tol)
        if self.is_empty():
            out = np.zeros(P.shape[0], dtype=bool)
        else:
            widths = self._widths
            if widths is None:
                out = _satisfies(self._A, self._b, self._Aeq, self._beq, P, rt, self._origin())
            else:
                out = _satisfies_along(self._A, self._b, self._Aeq, self._beq, P, tol, widths)
        return bool(out[0]) if single else out

    # ---- support function ----------------------------------------------------

    def support(self, D: ArrayLike) -> Any:
        """Support values ``max {d·x : x in P}`` for directions as rows of ``D``.

        ``+inf`` in directions of unboundedness.

        Algorithm
        ---------
        Closed form ``max V d`` when the V-representation is cached and the set
        is bounded; otherwise one Clarabel LP per direction on a single
        factorised problem (:func:`polycdpr.sets.plp.support_values`).  LP values
        carry relative errors of about 1e-9 (see ``tolerance.lp_rtol``).

        Raises
        ------
        InvalidInputError
            On an empty set, or malformed ``D``.
        """
        Dm, single = as_points("D", D, self.ambient_dim)
        if self.is_empty():
            raise InvalidInputError("support of an empty set is undefined")
        if self._v is not None and self._v.is_bounded():
            vals = self._v.support(Dm)
        else:
            vals, _ = plp.support_values(
                Dm, self._A, self._b, self._Aeq, self._beq, origin=self._origin()
            )
        return float(vals[0]) if single else vals

    # ---- conversions -----------------------------------------------------------

    def to_h(self) -> HPolytope:
        """This set (already an H-representation)."""
        return self

    def to_v(self) -> VPolytope:
        """The V-representation (vertices, rays, lines) by cdd; cached.

        Algorithm
        ---------
        :func:`polycdpr.sets._cdd.h_to_v`: cdd's double description, for a
        bounded set in its rounding frame (round in every direction, flat
        directions taken out, see :meth:`dim`), otherwise after row
        normalisation, a shift to the Chebyshev centre and unit scaling;
        verified afterwards, and checked against :meth:`is_bounded`.  The
        result's ``dim()`` is this set's.  An empty set gives vertices of shape
        (0, d).
        """
        if self._v is None:
            from polycdpr.sets.vpolytope import VPolytope

            if self.is_empty():
                V = np.zeros((0, self.ambient_dim))
                R = L = V
            else:
                found = self._round_vertices() if self._bounded is not False else None
                if found is None:
                    bounded = self.is_bounded()
                    frame = self._frame()
                    V, R, L = _cdd.h_to_v(self._A, self._b, self._Aeq, self._beq, frame=frame)
                else:
                    # cdd's answer passed the edge-completeness certificate with no ray:
                    # every edge from a vertex ends at a vertex, so the set is bounded
                    V, R, L = found
                    if self._bounded is None:
                        self._bounded = True
                    bounded = self._bounded
                if V.shape[0] == 0:
                    raise NumericalError("cdd found no vertex although the LP found a point")
                if bounded != (R.shape[0] + L.shape[0] == 0):
                    raise NumericalError(
                        "cdd H-to-V disagrees with the boundedness LP "
                        f"(bounded: {bounded}, rays and lines found: {R.shape[0] + L.shape[0]})"
                    )
            self._v = VPolytope._trusted(V, R, L, h=self, dim=self.dim())
        return self._v

    def _round_vertices(self) -> tuple[Array, Array, Array] | None:
        """cdd's vertices in the plain frame when they show a round full-dimensional set.

        A set whose vertices span every direction with widths within a factor
        of 1e3 of each other is far from flat, so the rounding frame (2d LPs per
        round) would change nothing; otherwise None, and the frame is used.
        """
        if self._Aeq.shape[0] or self._dim is not None or self._frame_cache is not None:
            return None
        try:
            V, R, L = _cdd.h_to_v(self._A, self._b, self._Aeq, self._beq)
        except NumericalError:
            return None
        if R.shape[0] or L.shape[0] or V.shape[0] == 0:
            return None
        _, U, w, _ = affine_frame(V)
        d = self.ambient_dim
        if U.shape[0] != d or not float(w.max()) < plp.ROUND_ENOUGH * float(w.min()):
            return None
        self._dim = d
        return V, R, L

    @property
    def vertices(self) -> Array:
        """The vertices, rows of shape (n, d) ((0, d) if empty).

        Raises
        ------
        UnboundedError
            If the set is unbounded (use :meth:`to_v` for rays and lines).
        """
        if not self.is_bounded():
            raise UnboundedError("vertices of an unbounded H-polytope; use to_v() for rays/lines")
        return self.to_v().vertices

    # ---- operations ---------------------------------------------------------

    def linear_map(self, M: ArrayLike) -> HPolytope:
        """The image ``{M x : x in P}`` for M (p, d), as an H-polytope.

        Algorithm
        ---------
        Image on the V-representation (Polyhedra.jl's choice): vertices, rays
        and lines mapped row-wise, then V-to-H by cdd with ``lin_set``, so a
        rank-deficient map yields a lower-dimensional set with equalities.
        """
        Mm = self._check_map(M)
        if self.is_empty():
            return _empty_h(Mm.shape[0])
        return self.to_v().linear_map(Mm).to_h()

    def preimage(self, M: ArrayLike) -> HPolytope:
        """``{x : M x in P}`` for M (d, n): rows ``A M x <= b``, ``Aeq M x = beq``.

        Unbounded along ``ker M`` when M is rank-deficient (not an error).
        """
        Mm = as_matrix("M", M, rows=self.ambient_dim)
        if Mm.shape[1] == 0:
            raise InvalidInputError("M must have at least one column")
        A, Aeq = self._A @ Mm, self._Aeq @ Mm
        check_overflow("the preimage rows A M of the H-polytope", A, Aeq)
        return HPolytope(A, self._b, Aeq, self._beq)

    def __and__(self, other: object) -> HPolytope:
        """Intersection: the constraints of both sets stacked."""
        if not isinstance(other, ConvexSet):
            return NotImplemented
        if other.ambient_dim != self.ambient_dim:
            raise InvalidInputError(
                f"intersection of sets in R^{self.ambient_dim} and R^{other.ambient_dim}"
            )
        Q = other.to_h()
        return HPolytope(
            np.vstack([self._A, Q.A]),
            np.concatenate([self._b, Q.b]),
            np.vstack([self._Aeq, Q.Aeq]),
            np.concatenate([self._beq, Q.beq]),
        )

    def normalized(self) -> HPolytope:
        """Same set, every row of unit 2-norm.

        Zero rows ``0 <= b_i`` with ``b_i >= 0`` (and ``0 = 0``) are dropped; an
        impossible zero row is kept as ``0 <= -1`` (or ``0 = 1``).
        """
        A, b = _unit_or_flag(self._A, self._b, equality=False)
        Ae, be = _unit_or_flag(self._Aeq, self._beq, equality=True)
        return HPolytope._trusted(
            A, b, Ae, be, empty=self._empty, bounded=self._bounded, dim=self._dim, x0=self._x0
        )

    def minimal(self, tol: float | None = None) -> HPolytope:
        """An irredundant description of the same set.

        Implicit equalities are moved to ``Aeq``; ``Aeq`` is reduced to
        orthonormal independent rows; inequalities are projected onto the
        affine hull and redundant ones removed.  An empty set gives the
        canonical ``0 <= -1``.

        Algorithm
        ---------
        Implicit equalities by iterated common-slack LPs, redundancy by one LP
        per row tested against the rows kept so far (Fukuda, "Polyhedral
        computation", 2020, sections 7.1-7.2), all in Clarabel, after row
        normalisation and in coordinates centred on an interior point (so
        that "tight" and "redundant" are judged relative to the set's size,
        not to its distance from the origin).
        """
        if tol is None and self._minimal is not None:
            return self._minimal
        d = self.ambient_dim
        if self.is_empty():
            out = _empty_h(d)
        else:
            P = self.normalized()
            # y = x - x0: offsets of the size of the set
            x0 = self._origin()
            Pb, Pbeq = P.b - P.A @ x0, P.beq - P.Aeq @ x0
            imp = plp.implicit_equalities(P.A, Pb, P.Aeq, Pbeq, tol)
            if imp is None:
                # the set has a verified point: an LP that finds none is not evidence
                raise NumericalError(
                    "implicit-equality LP found no point in a set with a verified point"
                )
            else:
                E = np.vstack([P.Aeq, P.A[imp]])
                e = np.concatenate([Pbeq, Pb[imp]])
                A, b = P.A[~imp], Pb[~imp]
                basis, x_p = _orthonormal_equalities(E, e)
                # project the inequalities onto the affine hull {x_p + null(basis)}
                if basis.shape[0]:
                    b = b - A @ x_p
                    A = A - (A @ basis.T) @ basis
                    b = b + A @ x_p
                A, b = _unit_or_flag(A, b, equality=False)
                if A.shape[0]:
                    red = plp.redundant_rows(A, b, basis, basis @ x_p, tol)
                    A, b = A[~red], b[~red]
                out = HPolytope._trusted(
                    A, b + A @ x0, basis, basis @ x_p + basis @ x0,
                    empty=False, bounded=self._bounded, dim=d - basis.shape[0], x0=x0,
                    minimal=True,
                )
        if tol is None:
            self._minimal = out
        if self._dim is None:
            self._dim = out._dim
        return out

    def chebyshev_center(self) -> tuple[Array, float]:
        """The centre and radius of the largest ball inside the set.

        For a lower-dimensional set the ball is taken within its affine hull
        (implicit equalities are found first), so the radius is positive for
        every non-empty set that is not a single point.  An unbounded set whose
        balls grow without limit gives radius ``inf`` and some point of the set.

        Algorithm
        ---------
        The Chebyshev-centre LP (Boyd and Vandenberghe, "Convex Optimization",
        section 8.5.1) on the minimal description, with row norms measured
        after projection onto the affine hull.

        Raises
        ------
        InvalidInputError
            If the set is empty.
        """
        if self.is_empty():
            raise InvalidInputError("the Chebyshev centre of an empty set is undefined")
        P = self.minimal()
        if P.A.shape[0] == 0:
            # an affine subspace: a point (radius 0) or unbounded balls
            basis, x_p = _orthonormal_equalities(P.Aeq, P.beq)
            return x_p, (0.0 if basis.shape[0] == self.ambient_dim else float(np.inf))
        # P.A is already projected onto the affine hull, so its row norms are the relative
        # ones; the LP is solved around an interior point (offsets of the set's size)
        x0 = self._origin()
        Pb, Pbeq = P.b - P.A @ x0, P.beq - P.Aeq @ x0
        res = plp.chebyshev_ball(P.A, Pb, P.Aeq, Pbeq)
        if res.status == "optimal":
            return res.x[:-1] + x0, max(float(res.x[-1]), 0.0)
        if res.status == "unbounded":
            cap = magnitude(Pb, Pbeq) or 1.0
            res = plp.chebyshev_ball(P.A, Pb, P.Aeq, Pbeq, r_max=cap)
            if res.status == "optimal":
                return res.x[:-1] + x0, float(np.inf)
        raise NumericalError(f"Chebyshev-centre LP ended {res.status} on a non-empty set")

    def __repr__(self) -> str:
        return (
            f"<HPolytope in R^{self.ambient_dim}: {self._A.shape[0]} inequalities, "
            f"{self._Aeq.shape[0]} equalities>"
        )


# ---- helpers ------------------------------------------------------------------


def _empty_vector(name: str, v: Any) -> Array:
    arr = as_finite(name, v) if v is not None else np.zeros(0)
    if arr.size != 0:
        raise InvalidInputError(f"{name} must be empty when its matrix has no rows: {arr.shape}")
    return np.zeros(0)


def _empty_h(d: int) -> HPolytope:
    return HPolytope._trusted(
        np.zeros((1, d)), np.array([-1.0]), empty=True, bounded=True, dim=-1, minimal=True
    )


def _rank(M: Array) -> int:
    return int(range_basis(M)[0].shape[0])


def _orthonormal_equalities(E: Array, e: Array) -> tuple[Array, Array]:
    """An orthonormal basis of the row space of E and the least-norm solution x_p."""
    basis, s, U = range_basis(E)
    if basis.shape[0] == 0:
        return basis, np.zeros(E.shape[1])
    return basis, basis.T @ ((U.T @ e) / s)


def _unit_or_flag(A: Array, b: Array, *, equality: bool) -> tuple[Array, Array]:
    """Rows scaled to unit norm; trivially true zero rows dropped, false ones kept as
    one canonical ``0 <= -1`` (``0 = 1``)."""
    d = A.shape[1]
    nrm = np.linalg.norm(A, axis=1)
    nz = nrm > 0
    An, bn = A[nz] / nrm[nz, None], b[nz] / nrm[nz]
    zb = b[~nz]
    # zero rows are judged against the other rows' scale (exactly when there are none)
    scale = magnitude(bn) * tolerance.rtol()
    bad = np.abs(zb) > scale if equality else zb < -scale
    if bad.any():
        An = np.vstack([An, np.zeros((1, d))])
        bn = np.concatenate([bn, [1.0 if equality else -1.0]])
    return An, bn




def _satisfies(
    A: Array, b: Array, Aeq: Array, beq: Array, X: Array, rt: float, x0: Array
) -> Any:
    """Vectorised membership with normalised rows and a translation-invariant scale.

    With ``x0`` a point of the set, the scale of a comparison is
    ``max(||x - x0||, max |b - A x0|)`` over the normalised rows: the distance
    of the point from the set and the set's own size, so that the rounding
    error of a computed representation (relative to the set's size) is
    tolerated even for points near the set, and a unit box centred at 1e6
    gets the same verdicts as one centred at 0.  The rounding floor of
    evaluating ``a·x - b`` at the magnitudes involved is added when ``rt > 0``.
    """
    An, bn, _ = unit_rows(A, b)
    En, en, _ = unit_rows(Aeq, beq)
    b0, e0 = bn - An @ x0, en - En @ x0
    size = magnitude(b0, e0)
    Y = X - x0
    check_overflow("X: the points' distances from the set", Y)
    thr = rt * np.maximum(np.maximum(norms(Y, axis=1), size), tolerance.TINY)
    if rt > 0:
        thr = thr + tolerance.ROUNDING * (norms(X, axis=1) + magnitude(bn, en))
    ok = np.ones(X.shape[0], dtype=bool)
    if An.shape[0]:
        # along each normal: the row's distance from x0 (a lower bound of the set's width
        # there) and the point's offset along the normal, not the largest extent
        YA = Y @ An.T
        thr_a = rt * np.maximum(np.maximum(np.abs(YA), np.abs(b0)), tolerance.TINY)
        if rt > 0:
            thr_a = thr_a + tolerance.ROUNDING * (np.abs(X) @ np.abs(An).T + np.abs(bn))
        ok &= (YA - b0 <= thr_a).all(axis=1)
    if En.shape[0]:
        ok &= (np.abs(Y @ En.T - e0) <= thr[:, None]).all(axis=1)
    return ok


def _satisfies_along(
    A: Array, b: Array, Aeq: Array, beq: Array, X: Array, tol: float | None, widths: Array
) -> Any:
    """Vectorised membership, each unit row judged along its own normal.

    ``a·x - b <= tolerance.along(w)`` with ``w`` the set's width along the row,
    plus the rounding of evaluating the row; equalities at ``tol`` times the
    set's size (its largest width: a flat set is flat below that).
    """
    An, bn, _ = unit_rows(A, b)
    En, en, _ = unit_rows(Aeq, beq)
    check_overflow("X: the points", X)
    absX = np.abs(X)
    ok = np.ones(X.shape[0], dtype=bool)
    if An.shape[0]:
        mag = absX @ np.abs(An).T + np.abs(bn)
        slack = tolerance.along(widths, tol, magnitude=mag)
        ok &= (X @ An.T - bn <= slack).all(axis=1)
    if En.shape[0]:
        size = float(widths.max(initial=0.0))
        mag = absX @ np.abs(En).T + np.abs(en)
        slack = tolerance.along(np.full(En.shape[0], size), tol, magnitude=mag)
        ok &= (np.abs(X @ En.T - en) <= slack).all(axis=1)
    return ok
