"""The LP and QP solver wrapper of :mod:`polycdpr.sets`: the only module that imports
Clarabel and scipy's HiGHS.

``linprog(c, A_ub=None, b_ub=None, A_eq=None, b_eq=None, *, maximize=False) -> LPResult``
    One LP ``min/max c·x  s.t.  A_ub x <= b_ub, A_eq x = b_eq``.  ``LPResult.status``
    is ``"optimal"``, ``"infeasible"`` or ``"unbounded"``; anything else raises
    :class:`~polycdpr.errors.NumericalError`.
``quadprog(P, q, A_ub, b_ub, A_eq, b_eq) -> LPResult``
    One convex QP.
``Problem(q, A_ub, b_ub, A_eq, b_eq)``
    An LP kept for updates of its cost or right-hand side (the factorisation is
    reused), for the polyhedral LPs of :mod:`polycdpr.sets._polyhedral_lp`.

Every problem is solved by Clarabel first (called directly).  If Clarabel stops
without a verdict (e.g. "almost solved" on an ill-posed flat set), HiGHS
(through scipy) is asked for a second opinion; only if both fail is it a
:class:`~polycdpr.errors.NumericalError`.  "Infeasible" and "unbounded" are
answers, not errors.  Results are accurate to Clarabel's tolerance (relative
errors of a few 1e-9): predicates fed by them use
:func:`polycdpr.tolerance.lp_rtol`.

The solvers are imported on first use, so that importing the package (and the
modules that import this one at their top) does not load them.  The polyhedral
LPs (support values, interior points, implicit equalities, redundancy, hull
distances) live in :mod:`polycdpr.sets._polyhedral_lp` and are reachable here
under their old names.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import NumericalError

if TYPE_CHECKING:
    import clarabel

__all__ = ["LPResult", "Problem", "linprog", "quadprog", "simplex_point", "simplex_solve"]

Status = Literal["optimal", "infeasible", "unbounded"]
Array = NDArray[np.float64]

#: the polyhedral LPs, re-exported lazily (their module imports this one)
_POLYHEDRAL = (
    "chebyshev_ball",
    "hull_distance",
    "implicit_equalities",
    "interior_point",
    "is_positively_spanning",
    "redundant_rows",
    "support_values",
)


def __getattr__(name: str) -> Any:
    if name in _POLYHEDRAL:
        from polycdpr.sets import _polyhedral_lp

        return getattr(_polyhedral_lp, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@functools.cache
def _clarabel() -> ModuleType:
    import clarabel

    return clarabel


@functools.cache
def _status_map() -> dict[object, Status]:
    S = _clarabel().SolverStatus
    return {S.Solved: "optimal", S.PrimalInfeasible: "infeasible", S.DualInfeasible: "unbounded"}


@dataclass(frozen=True)
class LPResult:
    """The outcome of one LP.

    Attributes
    ----------
    status : {"optimal", "infeasible", "unbounded"}
    x : ndarray
        The primal solution (optimal), or a direction of unboundedness
        (unbounded), or zeros (infeasible).
    value : float
        ``c·x`` at the optimum; ``+inf``/``-inf`` when unbounded (in the sense
        of the objective), ``nan``-free: ``+inf`` for minimisation when infeasible.
    z : ndarray
        The multipliers of the inequality rows (>= 0 at an optimum).
    y : ndarray
        The multipliers of the equality rows.
    """

    status: Status
    x: Array
    value: float
    z: Array
    y: Array


def _settings() -> clarabel.DefaultSettings:
    s = _clarabel().DefaultSettings()
    s.verbose = False
    # presolve drops rows with infinite bounds only; we never pass those, and keeping the
    # problem shape fixed lets update() reuse the factorisation.
    s.presolve_enable = False
    return s


def _as2d(M: Array | None, n: int) -> Array:
    return np.zeros((0, n)) if M is None else np.asarray(M, dtype=float).reshape(-1, n)


def _as1d(v: Array | None) -> Array:
    return np.zeros(0) if v is None else np.asarray(v, dtype=float).reshape(-1)


def _dense_csc(M: Array) -> sp.csc_matrix:
    """A dense matrix as CSC without scipy's generic conversion (a hot path for small LPs)."""
    m, n = M.shape
    indptr = np.arange(0, m * n + 1, m, dtype=np.int32)
    indices = np.tile(np.arange(m, dtype=np.int32), n)
    return sp.csc_matrix((M.T.ravel(), indices, indptr), shape=(m, n))


class Problem:
    """A Clarabel LP ``min q·x  s.t.  A_eq x = b_eq, A_ub x <= b_ub`` kept for updates."""

    def __init__(self, q: Array, A_ub: Array, b_ub: Array, A_eq: Array, b_eq: Array) -> None:
        n = q.shape[0]
        self.n, self.p, self.m = n, A_eq.shape[0], A_ub.shape[0]
        # Clarabel needs at least one constraint row; 0·x <= 1 is harmless.
        if self.p + self.m == 0:
            A_ub, b_ub, self.m = np.zeros((1, n)), np.ones(1), 1
        self.A = np.vstack([A_eq, A_ub])
        A = _dense_csc(self.A)
        self.b = np.concatenate([b_eq, b_ub])
        self.q = q
        cones = []
        if self.p:
            cones.append(_clarabel().ZeroConeT(self.p))
        if self.m:
            cones.append(_clarabel().NonnegativeConeT(self.m))
        P = sp.csc_matrix((np.zeros(0), np.zeros(0, np.int32), np.zeros(n + 1, np.int32)), (n, n))
        self.solver = _clarabel().DefaultSolver(P, q, A, self.b, cones, _settings())

    def solve(self, q: Array | None = None, b: Array | None = None) -> tuple[Status, Array, Array]:
        if q is not None or b is not None:
            kw: dict[str, Array] = {}
            if q is not None:
                kw["q"] = self.q = q
            if b is not None:
                kw["b"] = self.b = b
            self.solver.update(**kw)
        sol = self.solver.solve()
        status = _status_map().get(sol.status)
        if status is None:
            return self._second_opinion(str(sol.status))
        return status, np.asarray(sol.x, dtype=float), np.asarray(sol.z, dtype=float)

    def _second_opinion(self, clarabel_status: str) -> tuple[Status, Array, Array]:
        """HiGHS (simplex) on the same data when Clarabel stops short of a verdict.

        Clarabel's "almost solved" ends on ill-posed but legitimate LPs (e.g. flat
        sets whose equalities come out of cdd); a simplex method settles them.  Only
        if HiGHS fails too is it a :class:`NumericalError`.  Multipliers follow
        Clarabel's sign convention (``z = -marginals``); for an unbounded LP no ray
        is available and ``x`` is zero.
        """
        from scipy.optimize import linprog as highs

        p = self.p
        res = highs(
            self.q, A_ub=self.A[p:] if self.m else None, b_ub=self.b[p:] if self.m else None,
            A_eq=self.A[:p] if p else None, b_eq=self.b[:p] if p else None,
            bounds=(None, None), method="highs",
        )
        if res.status == 0:
            z = np.concatenate([
                -np.asarray(res.eqlin.marginals) if p else np.zeros(0),
                -np.asarray(res.ineqlin.marginals) if self.m else np.zeros(0),
            ])
            return "optimal", np.asarray(res.x, dtype=float), z
        if res.status in (2, 3):
            return ("infeasible" if res.status == 2 else "unbounded"), np.zeros(self.n), np.zeros(
                self.p + self.m
            )
        raise NumericalError(
            f"Clarabel did not solve the LP (status {clarabel_status}) and HiGHS neither "
            f"({res.message})"
        )


def linprog(
    c: Array,
    A_ub: Array | None = None,
    b_ub: Array | None = None,
    A_eq: Array | None = None,
    b_eq: Array | None = None,
    *,
    maximize: bool = False,
) -> LPResult:
    """Solve ``min (or max) c·x  s.t.  A_ub x <= b_ub, A_eq x = b_eq`` (x free).

    Algorithm
    ---------
    Clarabel's interior-point method (Goulart and Chen, "Clarabel: An
    interior-point solver for conic programs with quadratic objectives", 2024)
    called directly, without the cvxpy modelling layer.

    Raises
    ------
    NumericalError
        When Clarabel stops with any status other than solved, primal
        infeasible or dual infeasible (unbounded).
    """
    c = np.asarray(c, dtype=float).reshape(-1)
    n = c.shape[0]
    Au, bu, Ae, be = _as2d(A_ub, n), _as1d(b_ub), _as2d(A_eq, n), _as1d(b_eq)
    q = -c if maximize else c
    prob = Problem(q, Au, bu, Ae, be)
    status, x, z = prob.solve()
    y, zu = z[: prob.p], z[prob.p : prob.p + Au.shape[0]]
    sign = -1.0 if maximize else 1.0
    if status == "optimal":
        value = float(c @ x)
    elif status == "unbounded":
        value = -np.inf * sign
    else:
        value = np.inf * sign
        x = np.zeros(n)
    return LPResult(status, x, value, zu, y)


def quadprog(
    P: Array,
    q: Array,
    A_ub: Array | None = None,
    b_ub: Array | None = None,
    A_eq: Array | None = None,
    b_eq: Array | None = None,
) -> LPResult:
    """Solve the convex QP ``min ½ xᵀ P x + q·x  s.t.  A_ub x <= b_ub, A_eq x = b_eq``.

    ``P`` must be symmetric positive semidefinite (only its upper triangle is read).
    Returns an :class:`LPResult` (``value`` is the objective at the optimum).

    Algorithm
    ---------
    Clarabel's interior-point method, which takes the quadratic term natively
    (Goulart and Chen, 2024).

    Raises
    ------
    NumericalError
        When Clarabel stops with any status other than solved, primal infeasible
        or dual infeasible (unbounded).
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    n = q.shape[0]
    Pm = np.asarray(P, dtype=float).reshape(n, n)
    Au, bu, Ae, be = _as2d(A_ub, n), _as1d(b_ub), _as2d(A_eq, n), _as1d(b_eq)
    if Au.shape[0] + Ae.shape[0] == 0:
        Au, bu = np.zeros((1, n)), np.ones(1)
    A = sp.csc_matrix(np.vstack([Ae, Au]))
    cones = []
    if Ae.shape[0]:
        cones.append(_clarabel().ZeroConeT(Ae.shape[0]))
    if Au.shape[0]:
        cones.append(_clarabel().NonnegativeConeT(Au.shape[0]))
    solver = _clarabel().DefaultSolver(
        sp.csc_matrix(np.triu(Pm)), q, A, np.concatenate([be, bu]), cones, _settings()
    )
    sol = solver.solve()
    status = _status_map().get(sol.status)
    if status is None:
        raise NumericalError(f"Clarabel did not solve the QP: status {sol.status}")
    x = np.asarray(sol.x, dtype=float)
    z = np.asarray(sol.z, dtype=float)
    if status == "optimal":
        value = float(0.5 * x @ Pm @ x + q @ x)
    elif status == "unbounded":
        value = -np.inf
    else:
        value, x = np.inf, np.zeros(n)
    return LPResult(status, x, value, z[Ae.shape[0]:], z[: Ae.shape[0]])


def simplex_point(A: Array, b: Array, E: Array, e: Array) -> Array | None:
    """A point of ``{A x <= b, E x = e}`` by HiGHS's simplex, verified; None if there is none.

    A second opinion where an interior-point method reports infeasibility: the
    simplex returns a vertex, which is accepted only if it satisfies every row
    to the rounding of the data (rows of unit norm), so a "feasible" answer is
    always a point of the set.  None when HiGHS finds no such point.

    Algorithm
    ---------
    HiGHS's dual simplex on the feasibility problem (Huangfu and Hall,
    "Parallelizing the dual revised simplex method", Math. Prog. Comp., 2018).
    """
    from scipy.optimize import linprog as highs

    n = A.shape[1]
    res = highs(
        np.zeros(n), A_ub=A if A.shape[0] else None, b_ub=b if A.shape[0] else None,
        A_eq=E if E.shape[0] else None, b_eq=e if E.shape[0] else None,
        bounds=(None, None), method="highs",
    )
    if res.status != 0:
        return None
    x = np.asarray(res.x, dtype=float)
    scale = max(float(np.abs(b).max(initial=0.0)), float(np.abs(e).max(initial=0.0)),
                float(np.abs(x).max(initial=0.0)), 1e-300)
    floor = 2.0 * tolerance.ROUNDING * scale * np.sqrt(n)
    if (A @ x - b).max(initial=-np.inf) > floor or np.abs(E @ x - e).max(initial=0.0) > floor:
        return None
    return x


def simplex_solve(
    c: Array,
    A_ub: Array | None,
    b_ub: Array | None,
    A_eq: Array | None,
    b_eq: Array | None,
    lower: Array | None = None,
) -> Array | None:
    """An optimal vertex of ``min c·x  s.t.  A_ub x <= b_ub, A_eq x = b_eq, x >= lower`` by HiGHS.

    ``lower`` holds one bound per variable (``-inf`` for a free one; all free when
    None).  None unless HiGHS reports an optimum: the second solver asked for a
    certificate (a Farkas or Stiemke vector) that Clarabel's answer did not give;
    the caller verifies whatever is returned.

    Algorithm
    ---------
    HiGHS's dual simplex (Huangfu and Hall, Math. Prog. Comp., 2018): a vertex, so
    the certificate has few non-zero entries, which eases its exact verification.
    """
    from scipy.optimize import linprog as highs

    c = np.asarray(c, dtype=float).reshape(-1)
    n = c.shape[0]
    Au, bu, Ae, be = _as2d(A_ub, n), _as1d(b_ub), _as2d(A_eq, n), _as1d(b_eq)
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    res = highs(
        c, A_ub=Au if Au.shape[0] else None, b_ub=bu if Au.shape[0] else None,
        A_eq=Ae if Ae.shape[0] else None, b_eq=be if Ae.shape[0] else None,
        bounds=[(None if not np.isfinite(v) else float(v), None) for v in lo], method="highs",
    )
    if res.status != 0:
        return None
    return np.asarray(res.x, dtype=float)
