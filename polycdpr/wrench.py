"""Wrench feasibility of cable-driven parallel robots: the dual of :mod:`polycdpr.twist`.

Static equilibrium of the platform is eq. (3) of the seed paper,

    W τ + w_e = 0,

with ``W`` (n, m) the wrench matrix, ``τ`` the cable tensions and ``w_e`` the
external wrench acting on the platform (e.g. its weight,
:meth:`polycdpr.robot.CableRobot.gravity_wrench`).  **Sign convention used
throughout this module:** a *required wrench* ``w`` (a point of the required
wrench set, RWS) is an external wrench applied to the platform, in addition to
the constant ``external_wrench`` ``w_e``; the cables must then produce

    W τ = -(w + w_e),        τ in the tension set T.

A pose is *wrench feasible* when this holds for every ``w`` of the RWS, i.e.
when ``-(RWS + w_e)`` lies in the *available wrench set* (AWS) ``W·T``.  With a
box of tensions the AWS is a zonotope (Bouchard et al. 2010).

Two interchangeable backends, as in :mod:`polycdpr.twist`:

* ``"wrench-space"``: ``-(RWS + w_e) ⊆ AWS`` through the AWS's facets in closed
  form (hyperplane shifting, Gouttefarde and Krut 2010; Bouchard et al. 2010),
  vectorised over poses.  Its margin is the *capacity margin*
  ``min_f (b_f - h_Q(n_f))`` over the facets (unit normals ``n_f``) of the AWS and
  the set ``Q = -(RWS + w_e)`` (Guay et al. 2014, Ruiz et al. 2015): a distance in
  wrench space, **in mixed units** (newtons along force directions, newton-metres
  along moment directions; the Euclidean norm of ``[f, μ]``).
* ``"tension-space"``: one LP per pose and RWS vertex in tension space (Clarabel, through
  :mod:`polycdpr.sets._lp`): the largest ``s`` such that every vertex ``w_j`` of the
  RWS is balanced by tensions at least ``s`` away from every tension limit.  Its
  margin is that ``s``, **in newtons of cable tension**: a different quantity from
  the capacity margin (both are positive exactly when the pose is feasible), so
  :func:`cross_check` compares the verdicts of the two, and margins only between
  backends whose margins are of the same kind.

``W`` of shape (n, m) gives a :class:`~polycdpr.feasibility.Feasibility`; a batch
(N, n, m) gives a :class:`~polycdpr.feasibility.BatchFeasibility`.

This module states the problem (the map W, the sets RWS and tensions, the
external wrench, the two margins) and hands it to the engine,
:mod:`polycdpr.feasibility`; its backends are
:mod:`~polycdpr.feasibility.wrench_space` and :mod:`~polycdpr.feasibility.tension_space`.

References
----------
S. Bouchard, C. M. Gosselin, B. Moore, "On the ability of a cable-driven robot to
generate a prescribed set of wrenches", ASME J. Mechanisms and Robotics 2(1), 2010.
M. Gouttefarde, S. Krut, "Characterization of parallel manipulator available wrench
set facets", Advances in Robot Kinematics, 2010.
A. L. C. Ruiz, S. Caro, P. Cardou, F. Guay, "ARACHNIS: Analysis of robots actuated
by cables with handy and neat interface software", CableCon 2015 (capacity margin).
F. Guay, P. Cardou, A. L. Cruz-Ruiz, S. Caro, "Measuring how well a structure
supports varying external wrenches", New Advances in Mechanisms, Transmissions and
Applications, 2014.
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist Feasibility Analysis of
Cable-Driven Parallel Robots", CableCon 2017 (the seed paper, eq. (3)).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError, NumericalError
from polycdpr.feasibility.conic import conic_wrench_backend
from polycdpr.feasibility.forms import check_set, limit_form
from polycdpr.feasibility.problem import WrenchProblem, wrench_matrices
from polycdpr.feasibility.registry import BackendRegistry, EngineBackend
from polycdpr.feasibility.results import BatchFeasibility, Feasibility
from polycdpr.feasibility.tension_space import equation_frame, tension_space
from polycdpr.feasibility.wrench_space import aws_facets_raw, wrench_space
from polycdpr.sets import _lp
from polycdpr.sets.base import ConvexSet
from polycdpr.sets.zonotope import Zonotope, facet_subsets

__all__ = [
    "BACKENDS",
    "AWSFacets",
    "TensionDistribution",
    "available_wrench_set",
    "aws_facets",
    "capacity_margin",
    "cross_check",
    "register_backend",
    "tension_distribution",
    "wrench_feasible",
]

Array = NDArray[np.float64]

#: the wrench-feasibility backends, by name.  Both accept a batch (N, n, m); their
#: margins measure different things (capacity in N and N·m, tension in N), and a
#: registered backend's margin is its own unless it says which kind it is
BACKENDS = BackendRegistry(kind="wrench", margins_shared=False)
BACKENDS.register("wrench-space", EngineBackend(wrench_space, WrenchProblem.build),
                  batched=True, margin_kind="wrench")
BACKENDS.register("tension-space", EngineBackend(tension_space, WrenchProblem.build),
                  batched=True, margin_kind="tension")
BACKENDS.register("conic", conic_wrench_backend, margin_kind="wrench")

#: the backends ``cross_check`` runs by default: the closed form and an independent
#: second opinion, the tension LPs for a polyhedral RWS and the SOCP for any other set
DEFAULT_CHECKS = {True: ("wrench-space", "tension-space"), False: ("wrench-space", "conic")}


@dataclass(frozen=True)
class AWSFacets:
    """The facets of the available wrench set(s) of a box or zonotope of tensions.

    Attributes
    ----------
    normals : (N, F, n) array
        Unit normal ``n_f`` of the hyperplane spanned by cable subset ``subsets[f]``
        (zero for a subset of dependent cables).  Subset f gives the two facets
        ``±n_f · w <= ±n_f · center + half_widths[f]``.
    half_widths : (N, F) array
        ``sum_j |n_f · g_j|`` over the generators ``g_j`` of the AWS.
    center : (N, n) array
        ``W c_T``, the image of the centre of the tension set.
    valid : (N, F) bool array
        Which subsets span a hyperplane.
    full_rank : (N,) bool array
        Whether the AWS is full-dimensional (rank of ``W G_T`` is n).  Where it is
        not, the subset facets do not describe the AWS: use :func:`available_wrench_set`
        (whose H-representation carries the equalities of its affine hull).
    subsets : (F, n-1) int array
        The cable (generator) subsets, in ``itertools.combinations`` order.
    complete : (N,) bool array or None
        Whether the facets of each pose are certified complete (where not,
        :func:`wrench_feasible` decides that pose without them).
    """

    normals: Array
    half_widths: Array
    center: Array
    valid: NDArray[np.bool_]
    full_rank: NDArray[np.bool_]
    subsets: NDArray[np.intp]
    complete: NDArray[np.bool_] | None = None

    def _summary(self) -> list[tuple[str, str]]:
        N, F, n = np.shape(self.normals)
        rows = [("poses", str(N)), ("wrench dimension n", str(n)),
                ("cable subsets F", f"{F} of {np.shape(self.subsets)[1]} cables"),
                ("subsets spanning a hyperplane", f"{int(np.count_nonzero(self.valid))} "
                                                      f"of {N * F}"),
                ("full-rank poses", f"{int(np.count_nonzero(self.full_rank))} of {N}")]
        if self.complete is not None:
            rows.append(("certified complete", f"{int(np.count_nonzero(self.complete))} of {N}"))
        return rows

    def __repr__(self) -> str:
        N, F, n = np.shape(self.normals)
        parts = [f"poses={N}", f"n={n}", f"subsets={F}",
                 f"valid={int(np.count_nonzero(self.valid))}/{N * F}",
                 f"full_rank={int(np.count_nonzero(self.full_rank))}/{N}"]
        if self.complete is not None:
            parts.append(f"complete={int(np.count_nonzero(self.complete))}/{N}")
        return f"AWSFacets({', '.join(parts)})"

    def _repr_html_(self) -> str:
        import html

        body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
                       for k, v in self._summary())
        return f"<table><caption>AWSFacets</caption>{body}</table>"



def register_backend(
    name: str,
    function: Callable[..., Any],
    replace: bool = False,
    batched: bool = False,
    margin_kind: str | None = None,
) -> None:
    """Add a wrench-feasibility backend.

    Parameters
    ----------
    name : str
        The name passed as ``method=`` to :func:`wrench_feasible`.
    function : callable
        ``function(W, rws, tensions, tol, external_wrench) -> Feasibility`` (the
        ``rws`` shifted by ``external_wrench`` as in the module docstring).
    replace : bool
        Overwrite a backend of the same name.
    batched : bool
        Whether ``function`` accepts a batch ``W`` (N, n, m) and returns a
        :class:`~polycdpr.feasibility.BatchFeasibility`; otherwise batches are fed to
        it one pose at a time.
    margin_kind : str, optional
        ``"wrench"`` when its margin is the capacity margin of ``"wrench-space"``,
        ``"tension"`` when it is the tension margin of ``"tension-space"``; another
        string (or None) for a margin of its own.  :func:`cross_check` compares
        margins only between backends of the same kind.
    """
    BACKENDS.register(name, function, replace=replace, batched=batched, margin_kind=margin_kind)


def wrench_feasible(
    W: ArrayLike,
    rws: ConvexSet,
    tensions: ConvexSet,
    method: str = "wrench-space",
    tol: float | None = None,
    external_wrench: ArrayLike | None = None,
) -> Feasibility | BatchFeasibility:
    """Whether every wrench of the RWS can be withstood at the pose(s) of ``W``.

    Parameters
    ----------
    W : array (n, m) or (N, n, m)
        The wrench matrix (eq. (4)), or one per pose.
    rws : ConvexSet in R^n
        The required wrench set: external wrenches ``w`` the platform must withstand
        (a Box, Zonotope, VPolytope or bounded HPolytope; need not contain 0).
    tensions : ConvexSet in R^m
        The tension set, typically ``Box(τ_min, τ_max)``.
    method : str
        A backend of :data:`BACKENDS`: ``"wrench-space"``, ``"tension-space"`` or a
        registered one.
    tol : float, optional
        Relative tolerance (:mod:`polycdpr.sets.tolerance`).
    external_wrench : array (n,) or (N, n), optional
        A constant external wrench ``w_e`` added to every required wrench (gravity:
        ``robot.gravity_wrench(...)``).  The cables must produce ``-(w + w_e)``:
        static equilibrium ``W τ + (w + w_e) = 0``, eq. (3).

    Returns
    -------
    Feasibility or BatchFeasibility
        Truthy when feasible.  ``margin``: the capacity margin (wrench-space, mixed
        N / N·m) or the tension margin (tension-space, N).  ``violations``: broken
        (constraint, RWS vertex) pairs, worst first; the constraint is the AWS facet
        ``2f`` (normal ``+n_f``) or ``2f+1`` (``-n_f``) of cable subset ``f`` of
        :func:`aws_facets`; when W is rank-deficient, the row of
        ``available_wrench_set(W, tensions).to_h()`` (at the default ``tol``):
        ``limit="facet"`` for a row of ``A``, ``limit="equality"`` for a row of
        ``Aeq`` (the affine hull); or the cable / tension row for the tension space.
        A batch gives an (N, C) mask: wrench space, C = 2F + 1 (the last column: the
        lower-dimensional AWS of a rank-deficient pose misses the RWS); tension
        space, C = cables (box) or tension rows, plus one column for a wrench outside
        range(W).

    Algorithm
    ---------
    The problem ``-(RWS + w_e) ⊆ W·T`` is put in normal form once
    (:class:`~polycdpr.feasibility.WrenchProblem`) and handed to the backend:
    :mod:`~polycdpr.feasibility.wrench_space` or
    :mod:`~polycdpr.feasibility.tension_space`.

    Examples
    --------
    >>> import numpy as np
    >>> from polycdpr import Box, wrench
    >>> W = np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]])
    >>> res = wrench.wrench_feasible(W, Box([-1, -1], [1, 1]), Box([0] * 4, [10] * 4))
    >>> bool(res), round(float(res.margin), 6)
    (True, 9.0)
    """
    BACKENDS.get(method)
    # validated and in normal form once, with clear errors, before any backend runs
    return BACKENDS.solve(method, WrenchProblem.build(W, rws, tensions, tol, external_wrench))


def cross_check(
    W: ArrayLike,
    rws: ConvexSet,
    tensions: ConvexSet,
    tol: float | None = None,
    external_wrench: ArrayLike | None = None,
    methods: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Run the backends (or ``methods``) and insist that they agree.

    By default wrench-space and an independent second opinion: tension-space for a
    polyhedral RWS, the conic program for any other convex set (:data:`DEFAULT_CHECKS`),
    plus every backend registered with :func:`register_backend`.

    Returns ``{name: result}``.  Raises :class:`~polycdpr.errors.BackendDisagreement`
    when two verdicts differ outside a band of width ``lp_rtol(tol) * scale`` around a
    zero margin (``scale``: the magnitude of the tensions, the cable wrenches and the
    required wrenches at the pose), or when two backends whose margins measure the
    same thing (see :func:`register_backend`) differ by more than that band.  The
    wrench-space (capacity, N and N·m) and tension-space (N of tension) margins are
    different quantities, so only their verdicts are compared.
    """
    problem = WrenchProblem.build(W, rws, tensions, tol, external_wrench)
    if methods is None:
        built_in = {"wrench-space", "tension-space", "conic"}
        methods = [*DEFAULT_CHECKS[bool(rws.is_polyhedral)],
                   *(n for n in BACKENDS.names() if n not in built_in)]
    return BACKENDS.check(
        lambda name: BACKENDS.solve(name, problem), methods, tolerance.lp_rtol(tol),
        problem.scale(),
    )


# --------------------------------------------------------------------------------------
# Sets and metrics
# --------------------------------------------------------------------------------------


def available_wrench_set(W: ArrayLike, tensions: ConvexSet) -> ConvexSet:
    """The available wrench set ``W·T``: every wrench the cables can apply.

    Parameters
    ----------
    W : array (n, m)
    tensions : ConvexSet in R^m
        A Box of tension limits, a Zonotope, or any bounded polytope.

    Returns
    -------
    Zonotope (Box or Zonotope tensions) or a polytope (``tensions.linear_map(W)``)
        For a box ``[τ_min, τ_max]`` the zonotope
        ``W (τ_min + τ_max)/2 + W diag((τ_max - τ_min)/2) u``.  Its affine dimension
        is ``rank(W)`` (for a full-dimensional tension box): a rank-deficient W gives
        a lower-dimensional set whose H-representation carries equalities.

    Algorithm
    ---------
    Image on the natural representation (Bouchard et al. 2010: a box of tensions
    maps to a zonotope); its H-representation is the closed-form facet formula of
    the zonotope (hyperplane shifting, Gouttefarde and Krut 2010; see also
    :func:`aws_facets`).
    """
    W3, single = wrench_matrices(W)
    if not single:
        raise InvalidInputError(f"W must be one wrench matrix (n, m) for a set; got {W3.shape}")
    S = check_set("tensions", tensions, W3.shape[2], "the tension vector (columns of W)")
    if not S.is_bounded():
        raise InvalidInputError("tensions must be a bounded set (cable tensions are limited)")
    zono = S.as_zonotope()
    if zono is not None:
        c, G = (np.asarray(a, dtype=np.float64) for a in zono)
        return Zonotope(W3[0] @ c, W3[0] @ G.reshape(W3.shape[2], -1))
    return S.linear_map(W3[0])


def aws_facets(W: ArrayLike, tensions: ConvexSet, tol: float | None = None) -> AWSFacets:
    """The facets of the available wrench set at every pose, in closed form.

    Parameters
    ----------
    W : array (n, m) or (N, n, m)
    tensions : Box or Zonotope in R^m
    tol : float, optional
        Relative threshold below which a cable subset counts as dependent and W as
        rank-deficient (:func:`~polycdpr.sets.tolerance.rtol`).

    Returns
    -------
    AWSFacets
        Arrays with N first (N = 1 for a single W).

    Algorithm
    ---------
    Hyperplane shifting (Gouttefarde and Krut 2010; Bouchard et al. 2010): the
    AWS is the zonotope ``W c_T + W G_T u``, and its facets are those of
    :func:`polycdpr.sets.zonotope.zonotope_facets_batched` (the normal of every
    (n-1)-subset of generators is the generalised cross product of its columns,
    for all subsets and all poses at once; the half-width is ``Σ_j |n·g_j|``).
    """
    W3, _ = wrench_matrices(W)
    ten = limit_form("tensions", tensions, W3.shape[2], "the tension vector (columns of W)",
                     bounded=True)
    if ten.zonotope is None:
        raise InvalidInputError(
            "aws_facets needs a Box or Zonotope of tensions (the AWS is then a zonotope); "
            f"got {type(tensions).__name__}: use available_wrench_set(W, tensions).to_h()"
        )
    cT, GT = ten.zonotope
    G = W3 @ GT
    fac = aws_facets_raw(W3 @ cT, G, tolerance.rtol(tol))
    return AWSFacets(fac.normals, fac.half_widths, fac.center, fac.valid, fac.full_rank,
                     facet_subsets(G.shape[1], G.shape[2]), fac.complete)


def capacity_margin(
    W: ArrayLike,
    rws: ConvexSet,
    tensions: ConvexSet,
    external_wrench: ArrayLike | None = None,
    tol: float | None = None,
) -> float | Array:
    """The capacity margin: signed distance from ``-(RWS + w_e)`` to the AWS boundary.

    Parameters
    ----------
    W : array (n, m) or (N, n, m)
    rws, tensions, external_wrench :
        As in :func:`wrench_feasible`.
    tol : float, optional

    Returns
    -------
    float or (N,) array
        ``min_f (b_f - h_Q(n_f))`` over the facets ``n_f·w <= b_f`` (unit normals) of
        the AWS, with ``Q = -(RWS + w_e)`` the wrenches the cables must produce:
        positive when every required wrench is available, with that much to spare in
        every facet direction; negative when not.  Mixed units: N along force
        directions, N·m along moment directions.  For a rank-deficient W the
        equalities of the AWS's affine hull count with ``-max |a·x - beq|``.

    Algorithm
    ---------
    Guay et al. 2014 / Ruiz et al. 2015, through the closed-form facets of
    the wrench-space backend (the same number as its margin).
    """
    res = BACKENDS.solve("wrench-space",
                         WrenchProblem.build(W, rws, tensions, tol, external_wrench))
    if isinstance(res, BatchFeasibility):
        return res.margin
    return float(res.margin)


@dataclass(frozen=True)
class TensionDistribution:
    """One tension vector balancing a wrench; truthy when one exists.

    Attributes
    ----------
    feasible : bool
    tensions : (m,) array or None
        The tension vector (None when infeasible).
    reason : str
        Why no tension vector exists (empty when feasible).
    method : str
        ``"lp"`` (minimum 1-norm) or ``"qp"`` (closest to the mid tensions).
    """

    feasible: bool
    tensions: Array | None
    reason: str = ""
    method: str = ""

    def __bool__(self) -> bool:
        return bool(self.feasible)


def tension_distribution(
    W: ArrayLike,
    w: ArrayLike,
    tensions: ConvexSet,
    method: str = "lp",
    tol: float | None = None,
) -> TensionDistribution:
    """A tension vector in ``tensions`` with ``W τ + w = 0`` (eq. (3)).

    Parameters
    ----------
    W : array (n, m)
    w : array (n,)
        The external wrench on the platform (e.g. ``robot.gravity_wrench(...)``): the
        cables produce ``-w``.
    tensions : ConvexSet in R^m
    method : {"lp", "qp"}
        ``"lp"``: the tensions of minimum 1-norm; ``"qp"``: the tensions closest (2-norm)
        to the middle of the tension set (its centre for a box or zonotope, its
        Chebyshev centre otherwise), which keeps every cable away from its limits.
    tol : float, optional

    Returns
    -------
    TensionDistribution
        ``feasible=False`` with the reason when ``-w`` is not in range(W) or no
        tensions within the set balance it.  A solver failure raises
        :class:`~polycdpr.errors.NumericalError`.

    Algorithm
    ---------
    Clarabel (through :mod:`polycdpr.sets._lp`): the LP
    ``min Σ t_i s.t. -t <= τ <= t, W τ = -w, τ in T``, or the QP
    ``min ||τ - τ_0||² s.t. W τ = -w, τ in T``; the equations reduced to range(W).
    """
    W3, single = wrench_matrices(W)
    if not single:
        raise InvalidInputError(f"W must be one wrench matrix (n, m); got a batch {W3.shape}")
    Wk = W3[0]
    n, m = Wk.shape
    wv = as_finite("w", w)
    if wv.shape != (n,):
        raise InvalidInputError(f"w must have shape ({n},), got {wv.shape}")
    if method not in ("lp", "qp"):
        raise InvalidInputError(f"method must be 'lp' or 'qp', got {method!r}")
    ten = limit_form("tensions", tensions, m, "the tension vector (columns of W)",
                     bounded=True)
    target = -wv
    # the equations row-equilibrated and reduced to their range (mixed units, near
    # singular W): the frame of the tension-space backend
    fr = equation_frame(Wk, ten, tolerance.rtol(tol))
    rhs = fr.rhs(target[None], Wk, ten)
    off = float(np.linalg.norm(fr.residual(rhs)))
    if fr.zero_rows.size:
        off = float(np.hypot(off, np.linalg.norm(target[fr.zero_rows]) / fr.unit))
    if off > tolerance.lp_rtol(tol) * max(float(np.linalg.norm(rhs)), 1.0):
        return TensionDistribution(
            False, None,
            f"the wrench -w is not in range(W): no tensions at all produce it "
            f"(distance {off * fr.unit:.6g} to range(W) in equilibrated units, "
            f"rank {fr.Ur.shape[1]} < {fr.rows.size + ten.Aeq.shape[0]})", method,
        )
    # E τ = e: the independent combinations of the equilibrated equations
    Eq = np.vstack([Wk[fr.rows] / fr.row_norm[:, None], ten.Aeq])
    E = fr.Ur.T @ Eq
    e = fr.Ur.T @ np.concatenate([target[fr.rows] / fr.row_norm, ten.beq])
    if method == "lp":
        # variables (τ, t): min Σ t, τ - t <= 0, -τ - t <= 0
        eye = np.eye(m)
        A_ub = np.vstack([
            np.hstack([ten.A, np.zeros((ten.A.shape[0], m))]),
            np.hstack([eye, -eye]),
            np.hstack([-eye, -eye]),
        ])
        b_ub = np.concatenate([ten.b, np.zeros(2 * m)])
        cost = np.concatenate([np.zeros(m), np.ones(m)])
        res = _lp.linprog(cost, A_ub, b_ub, np.hstack([E, np.zeros((E.shape[0], m))]), e)
        status, x = res.status, res.x[:m]
    else:
        tau0 = ten.center()
        qres = _lp.quadprog(np.eye(m), -tau0, ten.A, ten.b, E, e)
        status, x = qres.status, qres.x
    if status == "infeasible":
        return TensionDistribution(
            False, None,
            "no tensions within the limits balance the wrench (the "
            f"{'LP' if method == 'lp' else 'QP'} is infeasible): -w lies outside the "
            "available wrench set",
            method,
        )
    if status != "optimal":
        raise NumericalError(f"tension distribution: the solver ended {status!r}")
    return TensionDistribution(True, np.asarray(x, dtype=float), "", method)
