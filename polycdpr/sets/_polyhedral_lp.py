"""Polyhedral LPs of :mod:`polycdpr.sets` on top of the solver wrapper :mod:`._lp`.

About 760 lines: the LPs of one H-polytope share the normalisation, the
unit-size scaling and the verification of their answers (the certificates
themselves are checked in :mod:`._lp_certificates`, solver-free); split by
purpose they would import each other.

Functions (all take plain numpy arrays; rows of ``A`` need not be normalised):

``support_values(D, A, b, Aeq=None, beq=None, *, origin=None) -> (values, points)``
    The support function of the H-polytope for every direction (row) of ``D``,
    one factorised problem whose cost vector is updated per direction.  ``+inf``
    where unbounded; raises :class:`~polycdpr.errors.InvalidInputError` when the
    polytope is empty.
``interior_point(A, b, Aeq=None, beq=None) -> x | None``
    A point deep inside the set (a capped Chebyshev centre, refined in
    coordinates centred on it so that a set far from the origin is solved at
    its own size), verified; ``None`` when the set is empty, proved by an exact
    Farkas certificate.
``chebyshev_ball(A, b, Aeq=None, beq=None, *, norms=None, r_max=None) -> LPResult``
    ``max r  s.t.  A x + r * norms <= b, Aeq x = beq, r >= 0 (, r <= r_max)``;
    ``x = result.x[:-1]``, ``r = result.x[-1]``.
``implicit_equalities(A, b, Aeq=None, beq=None, tol=None) -> mask | None``
    Which inequality rows hold with equality on the whole set (``None`` if empty).
``redundant_rows(A, b, Aeq=None, beq=None, tol=None) -> mask``
    Rows that can be removed without changing the set (removed one after the
    other, so of two duplicates exactly one is kept).
``hull_distance(X, V, R=None, L=None) -> (N,)``
    The infinity-norm distance of each point (row of ``X``) to
    ``conv(V) + cone(R) + span(L)``: 0 for a member.
``is_positively_spanning(A, Aeq=None) -> bool``
    Whether ``{y : A y <= 0, Aeq y = 0} = {0}`` (the H-polytope is bounded),
    either answer proved for the data (:mod:`._lp_certificates`).

Every LP is solved in coordinates of unit size (Clarabel's stopping tests have
absolute parts), through :func:`polycdpr.sets._lp.linprog` or a kept
:class:`polycdpr.sets._lp.Problem`, whose failures are
:class:`~polycdpr.errors.NumericalError`.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr._linalg import magnitude as _scale
from polycdpr._linalg import numerical_rank, range_basis, rounding_rank, unit_rows
from polycdpr.errors import InvalidInputError, NumericalError
from polycdpr.sets import _lp_certificates as cert
from polycdpr.sets._lp import LPResult, Problem, linprog, simplex_point, simplex_solve

__all__ = [
    "chebyshev_ball",
    "hull_distance",
    "implicit_equalities",
    "interior_point",
    "is_positively_spanning",
    "redundant_rows",
    "support_values",
]

Array = NDArray[np.float64]


def _as2d(M: Array | None, n: int) -> Array:
    return np.zeros((0, n)) if M is None else np.asarray(M, dtype=float).reshape(-1, n)


def _as1d(v: Array | None) -> Array:
    return np.zeros(0) if v is None else np.asarray(v, dtype=float).reshape(-1)


def _normalise(A: Array, b: Array) -> tuple[Array, Array, NDArray[np.bool_]]:
    return unit_rows(A, b)


def support_values(
    D: Array,
    A: Array,
    b: Array,
    Aeq: Array | None = None,
    beq: Array | None = None,
    *,
    origin: Array | None = None,
) -> tuple[Array, Array]:
    """``h(d) = max {d·x : A x <= b, Aeq x = beq}`` for every row d of ``D``.

    Returns ``(values (N,), points (N, n))``: a maximiser per direction, or,
    where the value is ``+inf``, a direction of unboundedness.  ``origin``
    (e.g. :func:`interior_point`) is a point of the set around which the LP is
    solved: the errors are then relative to the set's size, not to its
    distance from the origin.

    Algorithm
    ---------
    One Clarabel problem set up once; only the cost vector changes between
    directions (``DefaultSolver.update``), so the KKT structure is reused.  Each
    answer is polished to the exact optimal vertex where a KKT certificate
    holds (:func:`_polish_vertex`), otherwise kept at the solver's accuracy.
    """
    D = np.asarray(D, dtype=float)
    n = D.shape[1]
    A, b, Ae, be = _as2d(A, n), _as1d(b), _as2d(Aeq, n), _as1d(beq)
    values = np.empty(D.shape[0])
    points = np.zeros((D.shape[0], n))
    if D.shape[0] == 0:
        return values, points
    # Clarabel's stopping tests have absolute parts: solve in unit size around the
    # origin given, scale back
    x0 = np.zeros(n) if origin is None else np.asarray(origin, dtype=float).reshape(n)
    b, be = b - A @ x0, be - Ae @ x0
    A, b, _ = _normalise(A, b)
    Ae, be, _ = _normalise(Ae, be)
    s = _scale(b, be) or 1.0
    dn = np.linalg.norm(D, axis=1)
    Dn = D / np.where(dn > 0, dn, 1.0)[:, None]
    prob = Problem(-Dn[0], A, b / s, Ae, be / s)
    for i in range(D.shape[0]):
        status, x, _ = prob.solve(q=-Dn[i] if i else None)
        if status == "infeasible":
            if origin is not None:
                # the caller holds a verified point of the set: the LP is what failed
                raise NumericalError("support LP reports infeasible on a set with a verified point")
            raise InvalidInputError("support of an empty set is undefined (the polytope is empty)")
        if status == "optimal":
            y = _polish_vertex(Dn[i], x, A, b / s, Ae, be / s)
            points[i] = s * (x if y is None else y)
            values[i] = D[i] @ points[i] + D[i] @ x0
            points[i] += x0
        else:
            points[i] = x
            values[i] = np.inf
    return values, points


def _polish_vertex(
    c: Array, x: Array, A: Array, b: Array, E: Array, e: Array
) -> Array | None:
    """The exact optimal vertex near an interior-point answer ``x`` of ``max c·x``, or None.

    The rows tightest at ``x`` (the equalities and the ``n - p`` smallest slacks)
    are solved as a linear system; the vertex is accepted only with a KKT
    certificate: it satisfies every row to the rounding of the data, and the
    multipliers ``c = A_T^T l`` of its rows are non-negative, so it is optimal
    and its value is exact to the conditioning of ``A_T`` instead of the
    solver's stopping tolerance (Clarabel's support values are off by up to
    1e-6 relative on random polytopes; the vertex by a few ulps).

    Algorithm
    ---------
    Active-set identification from the interior-point iterate followed by a
    basis solve, the "crossover" of interior-point LP codes (Megiddo, "On finding
    primal- and dual-optimal bases", ORSA J. Computing, 1991), certified by
    the sign of the multipliers.
    """
    n = x.shape[0]
    p = E.shape[0]
    k = n - p
    if k < 0 or k > A.shape[0]:
        return None
    slack = b - A @ x
    rows = np.argsort(slack, kind="stable")[:k]
    M = np.vstack([E, A[rows]])
    rhs = np.concatenate([e, b[rows]])
    try:
        sv = np.linalg.svd(M, compute_uv=False)
        if not sv[-1] > 1e-8 * sv[0]:
            return None
        y = np.linalg.solve(M, rhs)
        lam = np.linalg.solve(M.T, c)
    except np.linalg.LinAlgError:
        return None
    floor = tolerance.ROUNDING * max(1.0, float(np.abs(y).max())) * np.sqrt(n) * 4.0
    if np.any(A @ y - b > floor) or np.any(lam[p:] < -tolerance.ROUNDING * np.sqrt(n) * 4.0):
        return None
    return np.asarray(y, dtype=float)


def chebyshev_ball(
    A: Array,
    b: Array,
    Aeq: Array | None = None,
    beq: Array | None = None,
    *,
    norms: Array | None = None,
    r_max: float | None = None,
) -> LPResult:
    """The largest ball ``{x + r u : ||u|| <= 1}`` inside ``{A x <= b, Aeq x = beq}``.

    ``norms`` replaces the row norms (e.g. the norms of the rows projected onto
    the affine hull, for a ball relative to it).  The LP variable is ``(x, r)``.

    Algorithm
    ---------
    The Chebyshev-centre LP ``max r  s.t.  a_i·x + ||a_i|| r <= b_i`` (Boyd and
    Vandenberghe, "Convex Optimization", 2004, section 8.5.1).
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[1]
    b = _as1d(b)
    Ae, be = _as2d(Aeq, n), _as1d(beq)
    w = np.linalg.norm(A, axis=1) if norms is None else np.asarray(norms, dtype=float)
    rows = [np.hstack([A, w[:, None]]), np.hstack([np.zeros((1, n)), [[-1.0]]])]
    rhs = [b, np.zeros(1)]
    if r_max is not None:
        rows.append(np.hstack([np.zeros((1, n)), [[1.0]]]))
        rhs.append(np.array([r_max]))
    c = np.zeros(n + 1)
    c[-1] = 1.0
    # solved in unit size (Clarabel's stopping tests have absolute parts), scaled back
    s = _scale(*rhs, be) or 1.0
    res = linprog(
        c, np.vstack(rows), np.concatenate(rhs) / s,
        np.hstack([Ae, np.zeros((Ae.shape[0], 1))]), be / s,
        maximize=True,
    )
    return LPResult(res.status, res.x * s, res.value * s, res.z, res.y)


def interior_point(
    A: Array, b: Array, Aeq: Array | None = None, beq: Array | None = None
) -> Array | None:
    """A point deep inside ``{A x <= b, Aeq x = beq}``, or ``None`` if the set is empty.

    The point is the Chebyshev centre with the radius capped at the size of
    the offsets (so that unbounded sets give one too).  Its value as a
    reference point is translation invariance: the sizes that tolerances and
    Clarabel's stopping tests are relative to become ``max |b - A x|`` (the
    set's own extent) instead of ``max |b|`` (which grows with the distance
    of the set from the origin: a unit box centred at 1e6 is then solved at
    size 1, not 1e6).

    Both answers are verified.  A point is returned only if it satisfies every
    (unit) row within ``lp_rtol()`` times the set's size seen from it
    (``max |b - A x|``, at least the offsets its LP was solved at) plus the
    rounding of evaluating the row (:func:`_is_point`).  ``None`` is returned
    only with an exact Farkas certificate
    (:func:`polycdpr.sets._lp_certificates.farkas`): the data, read as exact
    rationals, describe an empty set.

    Algorithm
    ---------
    The capped Chebyshev-centre LP (Boyd and Vandenberghe, "Convex
    Optimization", 2004, section 8.5.1), repeated in coordinates centred on
    the previous answer while that shrinks the offsets tenfold or more (at
    most four rounds): the first round is accurate to Clarabel's tolerance
    relative to ``max |b|``, the next one relative to the set's size.  An
    infeasibility verdict is checked by Farkas' lemma on Clarabel's
    certificate of infeasibility (its dual ray), corrected and verified in
    exact arithmetic; failing that, HiGHS's simplex is asked for a point (a
    vertex within rounding of every row) and then for a Farkas vector of its
    own, and last a vertex is computed from the rows Clarabel's certificate
    leans on and checked in exact arithmetic (:func:`_verdict_of_infeasible`).

    Raises
    ------
    NumericalError
        If an LP ends without a verdict in both Clarabel and HiGHS, or if
        neither a point nor an emptiness certificate verifies.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[1]
    b_, Ae_, be_ = _as1d(b), _as2d(Aeq, n), _as1d(beq)
    An, bn, _ = _normalise(A, b_)
    Ae, be, _ = _normalise(Ae_, be_)
    x = np.zeros(n)
    size = _scale(bn, be)
    for _ in range(4):
        b0, e0 = bn - An @ x, be - Ae @ x
        cap = _scale(b0, e0) or 1.0
        res = chebyshev_ball(An, b0, Ae, e0, r_max=cap)
        if res.status == "infeasible":
            return _verdict_of_infeasible((A, b_, Ae_, be_), (An, b0, Ae, e0), x, res)
        if res.status != "optimal":
            raise NumericalError(f"Chebyshev-centre LP ended {res.status} with a capped radius")
        x_prev, x = x, x + res.x[:-1]
        new = _scale(bn - An @ x, be - Ae @ x)
        if not new < 0.1 * size:
            break
        size = new
    # the last LP was accurate relative to its offsets (cap); the point before it may be
    # the better one (a single point: the LP's answer is noise around it)
    for point in (x, x_prev):
        if _is_point(An, bn, Ae, be, point, cap):
            return point
    y = simplex_point(An, bn - An @ x, Ae, be - Ae @ x)
    if y is not None:
        return x + y
    raise NumericalError(
        "non-emptiness unverified: the Chebyshev centre leaves a row beyond the tolerance "
        "and HiGHS finds no point"
    )


def _is_point(A: Array, b: Array, E: Array, e: Array, x: Array, scale: float) -> bool:
    """Whether ``x`` satisfies the unit rows within ``lp_rtol()`` of the set's size.

    ``a·x - b <= lp_rtol() * size + ROUNDING * (|a|·|x| + |b|)`` (and ``|E x - e|``
    alike), ``size = max(|b - A x|, |e - E x|, scale)`` with ``scale`` the offsets the
    LP that produced ``x`` was solved at: the LP's accuracy relative to its own
    size, plus the rounding floor of evaluating the rows.
    """
    slack_a, slack_e = b - A @ x, e - E @ x
    size = max(_scale(slack_a, slack_e), scale)
    t = tolerance.lp_rtol()
    ok_a = -slack_a <= t * size + tolerance.ROUNDING * (np.abs(A) @ np.abs(x) + np.abs(b))
    ok_e = np.abs(slack_e) <= t * size + tolerance.ROUNDING * (np.abs(E) @ np.abs(x) + np.abs(e))
    return bool(ok_a.all() and ok_e.all())


def _verdict_of_infeasible(
    data: tuple[Array, Array, Array, Array],
    scaled: tuple[Array, Array, Array, Array],
    x: Array,
    res: LPResult,
) -> Array | None:
    """None (empty) with a verified Farkas certificate, a verified point, or NumericalError.

    ``data`` are the rows as given (the certificate is checked on them: normalising
    rounds), ``scaled`` the unit rows shifted by ``x`` that the LP saw, ``res`` the
    Chebyshev-centre LP that reported infeasibility: its multipliers of the rows
    ``A x + r ||a|| <= b`` (and the equalities) are, with the unit rows' norms
    divided out, a Farkas vector of the original system (the radius column only
    adds a non-negative term).
    """
    A, b, E, e = data
    An, b0, Ae, e0 = scaled
    m, p = A.shape[0], E.shape[0]
    nA = np.linalg.norm(A, axis=1)
    nE = np.linalg.norm(E, axis=1)
    dA, dE = np.where(nA > 0, nA, 1.0), np.where(nE > 0, nE, 1.0)
    if cert.farkas(A, b, E, e, res.z[:m] / dA, res.y[:p] / dE):
        return None
    # an interior-point "infeasible" on a needle can be wrong: a simplex vertex that
    # satisfies every row to rounding is a point, and the set is not empty
    y = simplex_point(An, b0, Ae, e0)
    if y is not None:
        return x + y
    # the second solver's own Farkas vector: a vertex of
    # {y >= 0, A^T y + E^T z = 0, b^T y + e^T z >= -1}, minimising b^T y + e^T z
    k = An.shape[0]
    c = np.concatenate([b0, e0])
    w = simplex_solve(
        c, -c[None, :], np.ones(1), np.hstack([An.T, Ae.T]), np.zeros(An.shape[1]),
        lower=np.concatenate([np.zeros(k), np.full(p, -np.inf)]),
    )
    if w is not None and cert.farkas(A, b, E, e, w[:k] / dA, w[k:] / dE):
        return None
    # a vertex proved exactly, from the rows the (wrong) certificate leans on
    z = np.abs(res.z[:m])
    v = cert.exact_vertex(A, b, E, e, np.argsort(-z, kind="stable"))
    if v is not None:
        return v
    # rows parallel to rounding (a rank-deficient map's preimage): empty for data
    # within their own rounding, as a ray within rounding makes such a set unbounded.
    # The solvers' vectors leave residuals of their own stopping tolerance; the same
    # LP on the rows' numerical range (the singular directions above rounding) gives
    # a vector whose residual is that of the rows' rounding only
    found = [(res.z[:m] / dA, res.y[:p] / dE)]
    if w is not None:
        found.append((w[:k] / dA, w[k:] / dE))
    S = np.vstack([An, Ae])
    _, sv, Vt = np.linalg.svd(S, full_matrices=False)
    r = rounding_rank(sv)
    if 0 < r < S.shape[1]:
        w2 = simplex_solve(
            c, -c[None, :], np.ones(1), Vt[:r] @ S.T, np.zeros(r),
            lower=np.concatenate([np.zeros(k), np.full(p, -np.inf)]),
        )
        if w2 is not None:
            found.append((w2[:k] / dA, w2[k:] / dE))
    for yy, zz in found:
        if cert.farkas_within_rounding(A, b, E, e, yy, zz):
            return None
    raise NumericalError(
        "emptiness undecided: the LP reports the set infeasible, but no Farkas certificate "
        "verifies and no solver finds a point"
    )


def implicit_equalities(
    A: Array, b: Array, Aeq: Array | None = None, beq: Array | None = None, tol: float | None = None
) -> NDArray[np.bool_] | None:
    """Mask of the rows of ``A x <= b`` that are tight everywhere on the set.

    Returns ``None`` when the set is empty.  Rows are normalised internally; a
    row counts as strict when some point of the set has slack above
    ``lp_rtol(tol) * max(|b|)`` (a slab thinner than that, relative to the
    set's scale, is treated as flat).

    Algorithm
    ---------
    Iterated "maximise the common slack" LP (Fukuda, "Polyhedral computation",
    2020, section 7.2): ``max t  s.t.  a_i·x + t <= b_i`` for the undecided rows
    ``I``, ``t <= 1``.  If ``t* > 0`` no row of ``I`` is implicit.  If ``t* = 0``
    the multipliers of ``I`` are a certificate ``sum y_i a_i = 0,
    sum y_i b_i = 0, y >= 0``, so every row with ``y_i > 0`` is implicit; rows
    with positive slack at the optimum are strict.  Each round decides at least
    one row.
    """
    A = np.asarray(A, dtype=float)
    m, n = A.shape
    An, bn, nz = _normalise(A, _as1d(b))
    Ae, be = _as2d(Aeq, n), _as1d(beq)
    rt = tolerance.lp_rtol(tol)
    # unit size (a homogeneous system, all offsets 0, is a cone: t* is 0 or the cap 1)
    size = _scale(bn, be) or 1.0
    bn, be = bn / size, be / size
    eps = rt
    if np.any(~nz & (bn < -eps)):
        return None
    implicit = np.zeros(m, dtype=bool)
    # zero rows 0 <= b_i with b_i >= -eps say nothing; they are never moved to equalities
    undecided = nz.copy()
    while True:
        S = np.flatnonzero(undecided)
        K = np.flatnonzero(nz & ~undecided & ~implicit)
        Aub = np.vstack([
            np.hstack([An[S], np.ones((S.size, 1))]),
            np.hstack([An[K], np.zeros((K.size, 1))]),
            np.hstack([np.zeros((1, n)), np.ones((1, 1))]),
        ])
        bub = np.concatenate([bn[S], bn[K], [1.0]])
        E = np.vstack([Ae, An[implicit]])
        e = np.concatenate([be, bn[implicit]])
        c = np.zeros(n + 1)
        c[-1] = 1.0
        res = linprog(c, Aub, bub, np.hstack([E, np.zeros((E.shape[0], 1))]), e, maximize=True)
        if res.status == "infeasible":
            return None
        if res.status == "unbounded":
            raise NumericalError("implicit-equality LP reported unbounded although t is capped")
        t = res.x[-1]
        if S.size == 0 or t > eps:
            return implicit
        if t < -eps:
            return None
        zS = res.z[: S.size]
        slack = bn[S] - An[S] @ res.x[:-1]
        new = (zS >= np.sqrt(rt) * zS.max()) & (slack <= eps)
        if not new.any():
            raise NumericalError(
                "implicit-equality LP: zero common slack but no multiplier certificate"
            )
        implicit[S[new]] = True
        undecided[S[new]] = False
        undecided[S[~new & (slack > eps)]] = False


def redundant_rows(
    A: Array, b: Array, Aeq: Array | None = None, beq: Array | None = None, tol: float | None = None
) -> NDArray[np.bool_]:
    """Mask of inequality rows that can be dropped without changing a non-empty set.

    Rows are tested one after the other against the rows still kept, so of
    several identical rows exactly one survives.  Zero rows with ``b_i >= 0``
    are redundant.

    Algorithm
    ---------
    Row ``i`` is redundant iff ``max a_i·x`` over the other kept rows and
    ``a_i·x <= b_i + s`` (``s`` the set's scale, so the LP stays bounded) does
    not exceed ``b_i`` (Fukuda, "Polyhedral computation", 2020, section 7.1).
    The comparison uses ``lp_rtol(tol)`` times the scale.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[1]
    An, bn, nz = _normalise(A, _as1d(b))
    Ae, be = _as2d(Aeq, n), _as1d(beq)
    size = _scale(bn, be) or 1.0
    bn, be = bn / size, be / size  # unit size for Clarabel's absolute stopping tests
    eps = tolerance.lp_rtol(tol)
    keep = nz | (bn < 0)
    for i in np.flatnonzero(nz):
        keep[i] = False
        rows = np.vstack([An[keep], An[i : i + 1]])
        rhs = np.concatenate([bn[keep], [bn[i] + 1.0]])
        res = linprog(An[i], rows, rhs, Ae, be, maximize=True)
        if res.status == "infeasible":
            raise InvalidInputError("redundancy removal needs a non-empty set")
        if res.status == "unbounded":
            raise NumericalError("redundancy LP reported unbounded although the row is capped")
        if res.value > bn[i] + eps:
            keep[i] = True
    return ~keep


def hull_distance(
    X: Array, V: Array, R: Array | None = None, L: Array | None = None
) -> Array:
    """Infinity-norm distance of every row of ``X`` to ``conv(V) + cone(R) + span(L)``.

    Algorithm
    ---------
    ``min t  s.t.  -t <= V^T l + R^T m + L^T n - x <= t, sum l = 1, l, m >= 0``:
    one Clarabel problem; only the right-hand side changes between points.
    A single point (no rays, no lines) in closed form, ``max |x - v|``.
    """
    X = np.asarray(X, dtype=float)
    V = np.asarray(V, dtype=float)
    d = V.shape[1]
    R, L = _as2d(R, d), _as2d(L, d)
    if V.shape[0] == 0:
        raise InvalidInputError("distance to an empty set is undefined")
    # centred on V and of unit size for Clarabel's absolute stopping tests; scaled back
    c = V.mean(axis=0)
    extent = float(np.abs(V - c).max())
    if extent == 0.0 and R.shape[0] == 0 and L.shape[0] == 0:
        # a single point: the distance in closed form (the LP would have no size to be
        # accurate relative to)
        return np.abs(X - c).max(axis=1, initial=0.0)
    size = extent or float(np.abs(X - c).max(initial=0.0)) or 1.0
    V, X = (V - c) / size, (X - c) / size
    R, L = _normalise(R, np.zeros(R.shape[0]))[0], _normalise(L, np.zeros(L.shape[0]))[0]
    nv, nr, nl = V.shape[0], R.shape[0], L.shape[0]
    nvar = nv + nr + nl + 1
    G = np.hstack([V.T, R.T, L.T])  # (d, nv+nr+nl)
    one = np.ones((d, 1))
    # rows: G w - t <= x ; -G w - t <= -x ; -l <= 0 ; -m <= 0
    Aub = np.vstack([
        np.hstack([G, -one]),
        np.hstack([-G, -one]),
        np.hstack([-np.eye(nv + nr), np.zeros((nv + nr, nl + 1))]),
    ])
    Aeq = np.hstack([np.ones((1, nv)), np.zeros((1, nr + nl + 1))])
    q = np.zeros(nvar)
    q[-1] = 1.0
    zeros = np.zeros(nv + nr)
    out = np.empty(X.shape[0])
    prob: Problem | None = None
    for i, x in enumerate(X):
        bub = np.concatenate([x, -x, zeros])
        if prob is None:
            prob = Problem(q, Aub, bub, Aeq, np.ones(1))
            status, w, _ = prob.solve()
        else:
            status, w, _ = prob.solve(b=np.concatenate([np.ones(1), bub]))
        if status != "optimal":
            raise NumericalError(f"hull-distance LP ended {status} (always feasible, bounded)")
        out[i] = max(w[-1], 0.0) * size
    return out


def is_positively_spanning(A: Array, Aeq: Array | None = None) -> bool:
    """Whether ``{y : A y <= 0, Aeq y = 0}`` is ``{0}``, each answer verified.

    ``True`` only with a Stiemke certificate that is proved for the data as given
    (:func:`polycdpr.sets._lp_certificates.stiemke`: a floating-point error bound,
    or an exact correction), ``False`` only with a recession direction verified
    exactly or within the rounding of the data
    (:func:`polycdpr.sets._lp_certificates.recession_ray`), or when there are
    fewer rows than columns (a null space exists).  Where the rows span only
    within the rank tolerance of :func:`polycdpr._linalg.numerical_rank` (a line,
    or a needle of aspect ratio beyond about 1e9), a ray is looked for first, so
    that the preimage under a numerically rank-deficient map is unbounded along
    its kernel even where the data, read exactly, close it 1e16 times its size
    away.

    Algorithm
    ---------
    Stiemke's lemma (Schrijver, "Theory of linear and integer programming",
    1986, section 7.8): the cone is ``{0}`` iff ``[A; Aeq]`` has full column rank
    and some ``l > 0`` gives ``A^T l + Aeq^T u = 0``.  The LP ``l >= 1`` by
    Clarabel gives the certificate, verified; failing that (or first, for
    numerically rank-deficient rows), directions of the cone cut by a box
    (:func:`_ray_candidates`) are verified as rays; then the certificate with
    ``l = 1`` off a basis (exact for ``d + 1`` rows in R^d) and HiGHS's vertex
    of the same LP are tried.

    Raises
    ------
    NumericalError
        When neither a certificate of boundedness nor a ray verifies (an LP
        that cannot decide, e.g. beyond aspect ratios the data resolve).
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[1]
    Ae = _as2d(Aeq, n)
    nrm = np.linalg.norm(A, axis=1)
    nz = nrm > 0
    # the rows as given are what certificates are proved for; the LPs see unit rows
    Ao = A[nz]
    An = Ao / nrm[nz, None]
    stacked = np.vstack([An, Ae])
    if stacked.shape[0] < n:
        return False  # fewer rows than columns: a null space, exactly
    k, p = An.shape[0], Ae.shape[0]
    s = np.linalg.svd(stacked, compute_uv=False)
    full = numerical_rank(s, stacked.shape) == n
    if full and k == 0:
        if cert.stiemke(Ao, Ae):
            return True  # full-rank equalities: a point
    elif full:
        # variables (l (k), u (p)); A^T l + Aeq^T u = 0 ; l >= 1
        res = linprog(
            np.zeros(k + p),
            np.hstack([-np.eye(k), np.zeros((k, p))]),
            -np.ones(k),
            np.hstack([An.T, Ae.T]),
            np.zeros(n),
        )
        # proved on the unit rows (with their rounding against the data's rows) from the
        # singular values at hand, else on the data's rows, exactly if need be
        if res.status == "optimal" and (
            cert.stiemke_float(An, Ae, res.x[:k], res.x[k:], sv=s,
                               row_err=cert.UNIT_ROUNDOFF)
            or cert.stiemke(Ao, Ae, res.x[:k] / nrm[nz], res.x[k:])
        ):
            return True
    if rounding_rank(s) < n:
        # unit rows within rounding (in norm) of rank-deficient ones (Eckart-Young: the
        # nearest rank-deficient rows are sigma_min away, and their null direction is a
        # ray of them both ways): the set is unbounded for data within their rounding,
        # as the preimage under a numerically rank-deficient map is along its kernel,
        # even where the data read exactly close it ~1/eps of its size away
        return False
    # a ray, exact or within rounding
    for r in _ray_candidates(An, Ae):
        if cert.recession_ray(Ao, Ae, r):
            return False
    if cert.stiemke(Ao, Ae):
        return True
    if k:
        w = simplex_solve(
            np.zeros(k + p), None, None, np.hstack([An.T, Ae.T]), np.zeros(n),
            lower=np.concatenate([np.ones(k), np.full(p, -np.inf)]),
        )
        if w is not None and cert.stiemke(Ao, Ae, w[:k] / nrm[nz], w[k:]):
            return True
    raise NumericalError(
        "boundedness undecided: neither a Stiemke certificate nor a recession direction "
        "verifies on the data"
    )


def _ray_candidates(A: Array, E: Array) -> Iterator[Array]:
    """Directions that may be rays of ``{y : A y <= 0, E y = 0}`` (rows of unit norm), best first.

    The null directions of ``[A; E]`` (a line), then the maximisers of the cone
    cut by the box ``|y|_inf <= 1`` along ``±e_j`` (polished vertices,
    :func:`_polish_vertex`) that reach beyond ``sqrt(LP_RTOL)``, each followed
    by its projection onto the face of the cone it nearly lies on (a real ray
    survives the projection).  Generated lazily: the caller stops at the first
    it proves (:func:`polycdpr.sets._lp_certificates.recession_ray`).
    """
    n = A.shape[1]
    S = np.vstack([A, E])
    _, sv, Vt = np.linalg.svd(S, full_matrices=True)
    rank = numerical_rank(sv, S.shape)
    for v in Vt[rank:]:
        yield v
        yield -v
    box = np.vstack([np.eye(n), -np.eye(n)])
    rows = np.vstack([A, box])
    rhs = np.concatenate([np.zeros(A.shape[0]), np.ones(2 * n)])
    vals, pts = support_values(box, rows, rhs, E, np.zeros(E.shape[0]))
    floor = np.sqrt(tolerance.LP_RTOL)
    for j in np.argsort(-vals, kind="stable")[:4]:
        if not vals[j] >= floor:
            break
        y = pts[j]
        yield y
        near = A @ y >= -floor * float(np.abs(y).max())
        F = np.vstack([E, A[near]])
        if F.shape[0]:
            yield y - np.linalg.pinv(F) @ (F @ y)


#: rounds of the frame iteration at most (each: 2k support LPs on one factorisation)
_FRAME_ROUNDS = 8
#: a frame is round enough when its axes' extents are within this ratio of each other
#: (cdd and the LPs are accurate on such sets; a cost bound, not a tolerance)
ROUND_ENOUGH = 1e3


def rounding_frame(
    A: Array, b: Array, Aeq: Array, beq: Array, x0: Array, tol: float | None = None
) -> tuple[Array, Array] | None:
    """Coordinates ``x = c + T z`` in which the bounded set is round: ``(c, T)``.

    ``T`` (d, r) spans the directions in which the set has width (r its affine
    dimension); along every other direction the set's width is at most
    ``rtol(tol) * size * r`` (its own size, the largest width), i.e. it is flat
    there.  ``c`` is a point of the set.  ``None`` when the set is unbounded.

    Algorithm
    ---------
    Iterated bounding boxes: in the current coordinates, the support LPs along
    ``±e_j`` give, per axis, a segment of the set from its lowest to its highest
    point; the SVD of those segments (rows) gives the principal axes and
    extents, and the next coordinates are scaled to unit extent along them.
    Each round is solved in the previous round's coordinates, so a width of
    1e-8 of the set's size, lost in the first round's LP noise, is measured
    accurately in the next.  A direction is flat when its width, accumulated
    over the rounds, stays at or below ``rtol * size * r`` in two consecutive
    rounds (one LP's noise cannot make a direction flat), or below the rounding
    of the data (``ROUNDING`` times the magnitude of the offsets and of
    ``|A|·|c|``).  A set whose largest width collapses from one round to the
    next (by more than 1e6) is a single point.  Rows are normalised
    in every frame (MPT3's conditioning, Herceg et al., ECC 2013).
    """
    d = A.shape[1]
    An, bn, nz = unit_rows(A, b)
    An, bn = An[nz], bn[nz]
    B = range_basis(Aeq)[0] if Aeq.shape[0] else np.zeros((0, d))
    if B.shape[0]:
        Vt = np.linalg.svd(B, full_matrices=True)[2]
        T = Vt[B.shape[0]:].T.copy()
    else:
        T = np.eye(d)
    c = np.asarray(x0, dtype=float).copy()
    rt = tolerance.rtol(tol)
    seen_flat = 0
    prev_size = 0.0
    for _ in range(_FRAME_ROUNDS):
        k = T.shape[1]
        if k == 0:
            break
        D = np.vstack([np.eye(k), -np.eye(k)])
        try:
            vals, pts = support_values(D, An @ T, bn - An @ c)
        except InvalidInputError as exc:
            # x0 is a verified point of the set: an infeasible support LP is the LP's failure
            raise NumericalError("support LP reports infeasible on a set with a point") from exc
        if not np.all(np.isfinite(vals)):
            return None
        _, sv, Vt = np.linalg.svd(pts[:k] - pts[k:])
        top = float(sv[0])
        c = c + T @ pts.mean(axis=0)
        if not top > 0.0:
            return c, np.zeros((d, 0))
        # a width lost in noise is stretched by at most 1e12 per round
        T = (T @ Vt.T) * np.maximum(sv, 1e-12 * top)
        widths = np.linalg.norm(T, axis=0)
        size = float(widths.max())
        if size < 1e-6 * prev_size:
            # the largest width, measured in a frame where the previous one was its unit,
            # collapsed: that one was noise around a single point
            return c, np.zeros((d, 0))
        prev_size = size
        # below the rounding of the data nothing is resolved, whatever the set's own size
        floor = tolerance.ROUNDING * max(_scale(bn), float((np.abs(An) @ np.abs(c)).max()))
        flat = (widths <= rt * float(widths.max()) * k) | (widths <= floor)
        n_flat = int(flat.sum())
        if n_flat:
            if n_flat != seen_flat:
                seen_flat = n_flat  # measure once more in the stretched frame
                continue
            T, sv = T[:, ~flat], sv[~flat]
        seen_flat = 0
        if float(sv.min(initial=top)) * ROUND_ENOUGH >= top:
            break
    else:
        raise NumericalError("the rounding frame did not settle (a set at the rounding limit)")
    return c, T
