"""H-to-V and V-to-H conversion through cdd: the only module that imports ``cdd``.

Functions
---------
``h_to_v(A, b, Aeq, beq, tol=None) -> (V, R, L)``
    Vertices, rays and lines (rows) of ``{A x <= b, Aeq x = beq}``; an empty
    set gives ``V`` of shape ``(0, d)``.
``v_to_h(V, R, L, tol=None) -> (A, b, Aeq, beq)``
    Inequalities and equalities of ``conv(V) + cone(R) + span(L)``, rows of unit
    2-norm; ``V`` must have at least one row.

Both conditioning steps recommended by MPT3 are applied before cdd runs, and
cdd's answer is verified afterwards (cdd works in floating point and can drop
or corrupt facets when the data are badly scaled, see DESIGN.md "Known traps").
"""

from __future__ import annotations

import cdd
import numpy as np
from numpy.typing import NDArray

from polycdpr.errors import NumericalError
from polycdpr.sets import _lp, tolerance

__all__ = ["h_to_v", "v_to_h"]

Array = NDArray[np.float64]


def _unit_rows(M: Array) -> Array:
    nrm = np.linalg.norm(M, axis=1)
    keep = nrm > 0
    return M[keep] / nrm[keep, None]


def _lin(lin_set: object) -> NDArray[np.intp]:
    return np.fromiter(sorted(lin_set), dtype=np.intp)  # type: ignore[call-overload]


def h_to_v(
    A: Array, b: Array, Aeq: Array, beq: Array, tol: float | None = None
) -> tuple[Array, Array, Array]:
    """Vertex enumeration of ``{x : A x <= b, Aeq x = beq}``.

    Returns ``(V, R, L)``: vertices, unit rays and unit lines as rows.  The set
    is ``conv(V) + cone(R) + span(L)``; an empty set gives ``V.shape == (0, d)``
    (and no rays or lines).

    Algorithm
    ---------
    The double description method of cdd (Fukuda and Prodon, "Double
    description method revisited", 1996) in floating point, after MPT3's
    conditioning (Herceg et al., "Multi-Parametric Toolbox 3.0", ECC 2013):
    rows normalised to unit norm, the origin moved to the Chebyshev centre
    (an interior point, relative to the equalities), and lengths scaled so that
    the largest offset is 1.  Equalities go to cdd as ``lin_set`` rows; cdd's
    output ``lin_set`` marks lines.  Every returned vertex is checked against
    every row, and every ray and line against the recession cone.

    Raises
    ------
    NumericalError
        When cdd's output violates the input rows beyond ``lp_rtol(tol)``
        times the set's scale.
    """
    d = A.shape[1]
    empty = (np.zeros((0, d)), np.zeros((0, d)), np.zeros((0, d)))
    An, bn, nz = _lp._normalise(A, b)
    if np.any(~nz & (bn < 0)):
        # 0 <= b_i < 0 is false at every point; feasibility LPs below agree but a
        # zero row would otherwise be silently dropped.
        return empty
    An, bn = An[nz], bn[nz]
    En, en, enz = _lp._normalise(Aeq, beq)
    if np.any(~enz & (np.abs(en) > 0)):
        return empty
    En, en = En[enz], en[enz]
    # A point of the set, as deep inside as possible (capped so that unbounded sets
    # still give one).
    cap = _lp._scale(bn, en) or 1.0
    ball = _lp.chebyshev_ball(An, bn, En, en, r_max=cap)
    if ball.status == "infeasible":
        return empty
    if ball.status != "optimal":
        raise NumericalError(f"Chebyshev-centre LP ended {ball.status} with a capped radius")
    x0 = ball.x[:-1]
    b0 = bn - An @ x0
    e0 = en - En @ x0
    s = _lp._scale(b0)
    if s == 0.0:
        s = 1.0
    # rows [b | -A] for b - A y >= 0 in the scaled coordinates y = (x - x0) / s
    rows = np.vstack([np.hstack([e0[:, None] / s, -En]), np.hstack([b0[:, None] / s, -An])])
    if rows.shape[0] == 0:
        # no constraint at all: the whole space
        return np.zeros((1, d)) + x0, np.zeros((0, d)), np.eye(d)
    mat = cdd.matrix_from_array(
        rows,  # type: ignore[arg-type]  # cdd accepts 2-D numpy arrays
        lin_set=range(En.shape[0]), rep_type=cdd.RepType.INEQUALITY
    )
    poly = cdd.polyhedron_from_matrix(mat)
    gen = cdd.copy_generators(poly)
    G = np.array(gen.array, dtype=float).reshape(-1, d + 1)
    if G.shape[0] == 0:
        return empty
    lines_mask = np.zeros(G.shape[0], dtype=bool)
    lines_mask[_lin(gen.lin_set)] = True
    point_mask = G[:, 0] > 0.5
    if not point_mask.any():
        # cdd reads a homogeneous system (every offset 0: a cone with apex x0) as a cone
        # and lists no point; the apex x0 is in the set.
        G = np.vstack([np.hstack([[1.0], np.zeros(d)]), G])
        lines_mask = np.concatenate([[False], lines_mask])
        point_mask = np.concatenate([[True], point_mask])
    V = x0 + s * G[point_mask, 1:] / G[point_mask, :1]
    R = _unit_rows(G[~point_mask & ~lines_mask, 1:])
    L = _unit_rows(G[~point_mask & lines_mask, 1:])
    _verify_h_against_v(An, bn, En, en, V, R, L, x0, s, tol, "H-to-V")
    return V, R, L


def v_to_h(
    V: Array, R: Array, L: Array, tol: float | None = None
) -> tuple[Array, Array, Array, Array]:
    """Facet enumeration of ``conv(V) + cone(R) + span(L)`` (``V`` non-empty).

    Returns ``(A, b, Aeq, beq)`` with unit-norm rows.

    Algorithm
    ---------
    The double description method of cdd on the generators, after moving the
    origin to the centroid of ``V`` (a relative-interior point of ``conv V``) and
    scaling lengths so that the farthest vertex is at distance 1; rays and
    lines are normalised.  cdd's output ``lin_set`` marks equalities, which are
    returned as ``Aeq`` (a lower-dimensional set is never widened to a
    half-space).  Every generator is checked against every output row.

    Raises
    ------
    NumericalError
        When an output row is violated by a generator beyond ``rtol(tol)``
        times the scale, or is not tight at any vertex (a facet must touch the set).
    """
    d = V.shape[1]
    x0 = V.mean(axis=0)
    Y = V - x0
    s = float(np.linalg.norm(Y, axis=1).max())
    if s == 0.0:
        s = 1.0
    Y = Y / s
    Rn, Ln = _unit_rows(R), _unit_rows(L)
    nv, nr = Y.shape[0], Rn.shape[0]
    gens = np.vstack([
        np.hstack([np.ones((nv, 1)), Y]),
        np.hstack([np.zeros((nr, 1)), Rn]),
        np.hstack([np.zeros((Ln.shape[0], 1)), Ln]),
    ])
    mat = cdd.matrix_from_array(
        gens,  # type: ignore[arg-type]  # cdd accepts 2-D numpy arrays
        lin_set=range(nv + nr, gens.shape[0]), rep_type=cdd.RepType.GENERATOR
    )
    poly = cdd.polyhedron_from_matrix(mat)
    ineq = cdd.copy_inequalities(poly)
    H = np.array(ineq.array, dtype=float).reshape(-1, d + 1)
    eq_mask = np.zeros(H.shape[0], dtype=bool)
    eq_mask[_lin(ineq.lin_set)] = True
    # cdd may return the trivial row 1 >= 0 (the homogenising face); it carries no information
    nrm = np.linalg.norm(H[:, 1:], axis=1)
    trivial = nrm == 0.0
    if np.any(trivial & ((H[:, 0] < 0) | eq_mask)):
        raise NumericalError("cdd returned an infeasible constant row for a non-empty V-polytope")
    H = H[~trivial]
    eq_mask = eq_mask[~trivial]
    nrm = nrm[~trivial]
    # b - A y >= 0 with y = (x - x0)/s  ->  A x <= s b + A x0 ; then unit rows
    Aall = -H[:, 1:] / nrm[:, None]
    ball = s * H[:, 0] / nrm + Aall @ x0
    A, b = Aall[~eq_mask], ball[~eq_mask]
    Aeq, beq = Aall[eq_mask], ball[eq_mask]
    _verify_h_against_v(A, b, Aeq, beq, V, Rn, Ln, x0, s, tol, "V-to-H", require_tight=True)
    return A, b, Aeq, beq


def _verify_h_against_v(
    A: Array,
    b: Array,
    Aeq: Array,
    beq: Array,
    V: Array,
    R: Array,
    L: Array,
    x0: Array,
    s: float,
    tol: float | None,
    what: str,
    *,
    require_tight: bool = False,
) -> None:
    """Raise NumericalError unless the unit-row H-rep holds on every generator.

    Residuals are measured about ``x0`` and relative to the set's scale ``s``.
    """
    eps = tolerance.lp_rtol(tol) * s
    b0 = b - A @ x0
    e0 = beq - Aeq @ x0
    Y = V - x0
    if A.shape[0]:
        slack = b0[:, None] - A @ Y.T  # (m, nv)
        if slack.size and slack.min() < -eps:
            raise NumericalError(
                f"cdd {what}: a vertex violates an inequality by {-slack.min():.3g} "
                f"(scale {s:.3g})"
            )
        if require_tight and slack.size and slack.min(axis=1).max() > eps:
            raise NumericalError(f"cdd {what}: an inequality does not touch the set")
        if R.shape[0] and (A @ R.T).max() > tolerance.lp_rtol(tol):
            raise NumericalError(f"cdd {what}: a ray leaves an inequality")
        if L.shape[0] and np.abs(A @ L.T).max() > tolerance.lp_rtol(tol):
            raise NumericalError(f"cdd {what}: a line leaves an inequality")
    if Aeq.shape[0]:
        if V.shape[0] and np.abs(Aeq @ Y.T - e0[:, None]).max() > eps:
            raise NumericalError(f"cdd {what}: a vertex violates an equality")
        RL = np.vstack([R, L])
        if RL.shape[0] and np.abs(Aeq @ RL.T).max() > tolerance.lp_rtol(tol):
            raise NumericalError(f"cdd {what}: a ray or line leaves an equality")
