"""Certified winch sizing: bounds that hold at every pose of a box of positions.

:func:`polycdpr.sizing.winch_requirements` answers at sample poses; between the
samples it says nothing.  The functions here answer for **every** position of a
box (one constant orientation), with proofs:

* :func:`certified_peak_speed`: per cable an upper bound of the maximum required
  cable velocity over the box (interval branch and bound), and the largest
  sampled value below it;
* :func:`certified_winch_requirements`: uniform and per-cable upper tension
  limits with which :func:`polycdpr.workspace.certify` proves the whole box
  wrench (or dynamically) feasible, bracketed from below by the sampled
  requirement, with the certified peak speeds and a conservative power bound.

Both re-exported by :mod:`polycdpr.sizing`.  :func:`polytope_enclosure` makes ball
sets usable by the 6-D wrench proofs, which go through vertices.

(About 800 lines, over the house limit of ~600, nearly half of them docstrings: the
two certified sizings and the enclosure they need are one job, read together.)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr import twist as _twist
from polycdpr._validation import as_finite, check_flag
from polycdpr.errors import InvalidInputError, NumericalError
from polycdpr.feasibility import check_robot
from polycdpr.robot.protocol import Robot
from polycdpr.sets.base import ConvexSet

__all__ = ["CertifiedPeakSpeed", "CertifiedWinchRequirements", "certified_peak_speed",
           "certified_winch_requirements"]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------------------
# Certified peak speeds over a region
# --------------------------------------------------------------------------------------




@dataclass(frozen=True)
class CertifiedPeakSpeed:
    """Per cable, an upper bound of the MRCV over a whole box of positions.

    Attributes
    ----------
    bound : (m,) array
        ``bound[i] >= MRCV_i(p)`` for **every** position ``p`` of the region (m/s),
        proved by outward-rounded interval arithmetic.
    sampled : (m,) array
        The largest MRCV found at sampled positions (box centres and region corners):
        a lower bound of the true peak, attained at ``sampled_pose[i]``.
    sampled_pose : (m, dp) array
        Where each sampled maximum is attained.
    gap : float
        The requested relative gap.
    achieved_gap : (m,) array
        ``(bound - sampled) / sampled``: the true peak lies in
        ``[sampled, sampled (1 + achieved_gap)]``.
    converged : bool
        Whether every ``achieved_gap <= gap`` (False: ``min_width`` or ``max_boxes``
        stopped the refinement first; ``bound`` is still an upper bound).
    boxes : int
        Boxes evaluated.
    region : (lo, hi)
    """

    bound: Array
    sampled: Array
    sampled_pose: Array
    gap: float
    achieved_gap: Array
    converged: bool
    boxes: int
    region: tuple[Array, Array]

    def __repr__(self) -> str:
        return (f"CertifiedPeakSpeed(cables={np.shape(self.bound)[0]}, max bound="
                f"{float(np.max(self.bound)):.6g} m/s, max achieved_gap="
                f"{float(np.max(self.achieved_gap)):.3g}, converged={self.converged}, "
                f"boxes={self.boxes})")


def certified_peak_speed(
    robot: Robot,
    region: Any,
    rts: ConvexSet,
    *,
    orientation: Any = None,
    gap: float = 0.01,
    min_width: float | None = None,
    max_boxes: int = 200_000,
) -> CertifiedPeakSpeed:
    """Upper bounds of each cable's peak required speed over a box of positions.

    Parameters
    ----------
    robot : CableRobot
    region : (lo, hi)
        The box of positions, inside the robot's frame (as for
        :func:`polycdpr.workspace.certify`).
    rts : ConvexSet in R^n
        The required twist set (Box, Zonotope, Ball, or a bounded polytope).
    orientation : optional
        One constant orientation: None (2T, 3T; the reference orientation otherwise),
        an angle (1R2T), a rotation matrix (3R3T).
    gap : float
        Refine until ``bound <= sampled (1 + gap)`` for every cable, in (0, 1].
    min_width : float, optional
        Boxes narrower than this (m) are not bisected further; by default 1/256 of
        the region's widest side.
    max_boxes : int
        Largest number of boxes kept open at once.

    Returns
    -------
    CertifiedPeakSpeed

    Raises
    ------
    InvalidInputError
        When the region holds a position where some cable has zero length (its
        direction, hence its speed, is undefined).
    NumericalError
        When some box narrower than ``min_width`` may still hold a zero-length cable
        by the enclosures (close to such a position): no bound is claimed.

    Algorithm
    ---------
    Branch and bound on the maximum of ``MRCV_i(p) = max(h_RTS(J_i(p)), h_RTS(-J_i(p)))``
    (seed paper, eq. (13) and Fig. 4): over each box, ``h_RTS`` is bounded above on the
    interval enclosure of the Jacobian rows (:func:`polycdpr.workspace.certified.
    jacobian_enclosure`, Gouttefarde, Daney, Merlet, IEEE T-RO 27(1), 2011), and, for
    an RTS with at most 64 vertices, from the exact ranges of ``J_i t_j`` at its
    vertices; the smaller bound is kept.  The MRCV at each box centre is a lower bound
    of the peak.  A box is bisected across its widest side while its upper bound
    exceeds ``(1 + gap)`` times the best lower bound for some cable; the result is
    the largest upper bound over the boxes kept.

    Examples
    --------
    >>> from polycdpr import Box, load_robot, sizing
    >>> robot = load_robot("paper-planar")
    >>> res = sizing.certified_peak_speed(robot, ([1.0, 0.5], [2.5, 2.0]), Box([-1, -1], [1, 1]))
    >>> bool(res.converged and (res.sampled <= res.bound).all())
    True
    >>> bool((res.bound <= 1.01 * res.sampled).all())
    True
    """
    from polycdpr.interval import Interval
    from polycdpr.sets.zonotope import Box
    from polycdpr.workspace import certified as _cert

    check_robot("robot", robot, needs=("n", "m", "dp", "jacobian", "pattern"))
    n, m, dp = int(robot.n), int(robot.m), int(robot.dp)
    lo0, hi0 = _cert._region(robot, region)
    if not (isinstance(rts, ConvexSet) and rts.ambient_dim == n):
        raise InvalidInputError(f"rts must be a polycdpr set in R^{n}, got {rts!r}")
    gap_v = float(as_finite("gap", gap, ndim=0))
    if not 0.0 < gap_v <= 1.0:
        raise InvalidInputError(f"gap must be in (0, 1], got {gap_v!r}")
    if min_width is None:
        mw = float((hi0 - lo0).max()) / 256.0
    else:
        mw = float(as_finite("min_width", min_width, ndim=0))
        if not mw > 0.0:
            raise InvalidInputError(f"min_width must be positive, got {min_width!r}")
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, (int, np.integer)) \
            or max_boxes < 1:
        raise InvalidInputError(f"max_boxes must be a positive integer, got {max_boxes!r}")
    ori = _cert._orientation(robot, orientation)
    if isinstance(ori, Interval):
        if not (ori.lo == ori.hi).all():
            raise InvalidInputError("orientation must be one angle here, not a range")
        point_ori: Any = float(ori.lo)
    else:
        point_ori = ori if robot.pattern.orientation == "rotation" else None
    rb = _cert._rotated_attachments(robot, ori)
    # where cable i has zero length: p = a_i - R b_i (enclosed); inside the region the
    # Jacobian is undefined, so no bound exists
    a = np.asarray(robot.exit_points, dtype=float)
    z_lo, z_hi = (a, a) if rb is None else ((Interval(a) - rb).lo, (Interval(a) - rb).hi)
    hit = ((z_hi >= lo0) & (z_lo <= hi0)).all(axis=1)
    if hit.any():
        i = int(np.flatnonzero(hit)[0])
        raise InvalidInputError(
            f"region holds the position where cable {i + 1} has zero length "
            f"({z_lo[i].tolist()}): its speed is undefined there")
    eye = np.eye(n)
    if not np.asarray(rts.support(np.vstack([eye, -eye])), dtype=float).any():
        # RTS = {0}: every MRCV is 0 exactly; the bisection below would chase the
        # outward rounding of 0 (bounds of ~1e-300) and never meet a relative gap
        zero = np.zeros(m)
        return CertifiedPeakSpeed(zero, zero.copy(), np.tile(lo0 / 2 + hi0 / 2, (m, 1)),
                                  gap_v, zero.copy(), True, 0, (lo0, hi0))
    spec = _cert._Twist.of(robot, rts, Box(-np.ones(m), np.ones(m)), rb)
    block = int(np.clip(_cert.BLOCK_VALUES // (m * spec.cost), 64, _cert.BLOCK))

    def mrcv(P: Array) -> Array:
        J = np.asarray(robot.jacobian(P, point_ori), dtype=float).reshape(P.shape[0], m, n)
        return np.asarray(_twist.max_required_cable_velocity(J, rts)).reshape(P.shape[0], m)

    def upper(lo: Array, hi: Array) -> tuple[Array, NDArray[np.bool_]]:
        U = np.empty((lo.shape[0], m))
        sing = np.empty(lo.shape[0], dtype=bool)
        for a in range(0, lo.shape[0], block):
            sl = slice(a, a + block)
            bx = _cert._enclose(robot, lo[sl], hi[sl], rb)
            S = spec._hull_support(bx).hi
            u = np.maximum(S[:, :m], S[:, m:])
            if spec.W is not None:
                V = spec._vertex_support(bx.L).hi
                u = np.minimum(u, np.maximum(V[:, :m], V[:, m:]))
            U[sl] = np.where(bx.singular[:, None], np.inf, u)
            sing[sl] = bx.singular
        return U, sing

    corners = np.where(((np.arange(2**dp)[:, None] >> np.arange(dp)) & 1).astype(bool),
                       hi0, lo0)
    samples = mrcv(corners)
    k = np.argmax(samples, axis=0)
    best, best_pose = samples[k, np.arange(m)], corners[k]
    bound = np.zeros(m)
    act_lo, act_hi = lo0[None].copy(), hi0[None].copy()
    evaluated = 0
    converged = True
    while act_lo.shape[0]:
        evaluated += act_lo.shape[0]
        U, sing = upper(act_lo, act_hi)
        C = act_lo / 2.0 + act_hi / 2.0
        vals = mrcv(C)
        k = np.argmax(vals, axis=0)
        better = vals[k, np.arange(m)] > best
        best = np.where(better, vals[k, np.arange(m)], best)
        best_pose = np.where(better[:, None], C[k], best_pose)
        width = act_hi - act_lo
        axis = np.argmax(width, axis=1)
        rows = np.arange(act_lo.shape[0])
        mid = act_lo[rows, axis] / 2.0 + act_hi[rows, axis] / 2.0
        splittable = (width.max(axis=1) >= mw) & (mid > act_lo[rows, axis]) & \
            (mid < act_hi[rows, axis])
        need = (U > best + gap_v * np.maximum(best, tolerance.TINY)).any(axis=1)
        open_ = need & splittable
        if 2 * int(open_.sum()) > max_boxes:
            open_[:] = False
        done = ~open_
        if (done & sing).any():
            b = int(np.flatnonzero(done & sing)[0])
            raise NumericalError(
                f"certified_peak_speed: the box {act_lo[b].tolist()} - {act_hi[b].tolist()} "
                "may hold a zero-length cable (an exit point): the Jacobian is undefined "
                "there; keep the region away from the exit points")
        converged = converged and not (done & need).any()
        if done.any():
            bound = np.maximum(bound, U[done].max(axis=0))
        o = np.flatnonzero(open_)
        lo_l, hi_l = act_lo[o].copy(), act_hi[o].copy()
        hi_l[np.arange(o.size), axis[o]] = mid[o]
        lo_r, hi_r = act_lo[o].copy(), act_hi[o].copy()
        lo_r[np.arange(o.size), axis[o]] = mid[o]
        act_lo, act_hi = np.concatenate([lo_l, lo_r]), np.concatenate([hi_l, hi_r])
    with np.errstate(divide="ignore", invalid="ignore"):
        achieved = np.where(best > 0.0, (bound - best) / best, np.where(bound > 0, np.inf, 0.0))
    converged = bool(converged and (achieved <= gap_v).all())
    return CertifiedPeakSpeed(bound, best, best_pose, gap_v, achieved, converged, evaluated,
                              (lo0, hi0))


# --------------------------------------------------------------------------------------
# Polytope enclosures of ellipsoidal sets
# --------------------------------------------------------------------------------------

#: the 6-D wrench box test of ``certify`` proves a required set through its vertices,
#: at most this many (``polycdpr.workspace.certified.MAX_VERTICES``)
_MAX_VERTICES = 64
#: lower bounds of the inradii of the hulls of the 64- and 32-point Fibonacci spheres
#: (unit circumradius); tests/test_sizing_certified.py checks them against two hulls
_FIB_INRADIUS = {64: 0.9423, 32: 0.8855}


def fibonacci_sphere(count: int) -> Array:
    """``count`` nearly uniform unit vectors of R^3 (rows), the Fibonacci lattice.

    Examples
    --------
    >>> bool(np.allclose(np.linalg.norm(fibonacci_sphere(32), axis=1), 1.0))
    True
    """
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _ball_polytope(k: int, budget: int) -> Array | None:
    """Vertices (rows) of a polytope of R^k containing the unit ball, at most ``budget``
    of them, or None for the cube (the caller keeps it as zonotope generators)."""
    pad = 1.0 + tolerance.RTOL  # enlarge: the vertices' rounding must not cut the ball
    if k == 1:
        return np.array([[-1.0], [1.0]])
    if k == 2 and budget >= 5:
        N = min(budget, _MAX_VERTICES)
        a = 2.0 * np.pi * np.arange(N) / N
        # the regular N-gon of inradius cos(pi/N) times that of its circumcircle
        rho = np.floor(np.cos(np.pi / N) * 1e4) / 1e4
        return np.column_stack([np.cos(a), np.sin(a)]) * (pad / rho)
    if k == 3:
        for N in (64, 32):
            if budget >= N:
                return fibonacci_sphere(N) * (pad / _FIB_INRADIUS[N])
    return None


def polytope_enclosure(S: ConvexSet) -> tuple[ConvexSet, str]:
    """A polytope containing ``S`` with at most 64 vertices where one is needed.

    Zonotopes and bounded V-polytopes are returned as they are.  A sum of ellipsoids
    ``c + Σ_b L_b u_b`` (Ball, Ellipsoid, products of balls) becomes the sum of
    polytopes around each term: a segment for one column of ``L_b``, a regular polygon
    for two, the hull of a Fibonacci sphere (32 or 64 points) for three, the cube
    ``L_b [-1, 1]^k`` otherwise, within a budget of 64 vertices in all.

    Returns
    -------
    (set, description)
        The enclosure (``S`` itself when none was needed) and a sentence saying how it
        was made ("" when the result is ``S`` itself, or equals it).

    Algorithm
    ---------
    Each parameter ball ``||u_b|| <= 1`` lies in a polytope whose inradius is at least
    1 (vertices scaled by the inverse of a proven lower bound of the inradius,
    enlarged by ``tolerance.RTOL``); its image under ``L_b`` contains the term, and the
    Minkowski sum of the images contains ``S``.  The worst-direction overestimate is the
    polytope's circumradius over its inradius: 1.061 (64 points), 1.129 (32), 1.001
    (a 64-gon), sqrt(k) (a cube).
    """
    from polycdpr.sets.vpolytope import VPolytope
    from polycdpr.sets.zonotope import Zonotope

    if S.as_zonotope() is not None or (isinstance(S, VPolytope) and S.is_bounded()):
        return S, ""
    es = S.as_ellipsoid_sum()
    if es is None:
        return S, ""
    c = np.asarray(es[0], dtype=float)
    n = c.size
    terms = []
    for L in es[1]:
        L = np.asarray(L, dtype=float).reshape(n, -1)
        L = L[:, np.abs(L).sum(axis=0) > 0]  # zero columns (a point factor) add nothing
        if L.shape[1]:
            terms.append(L)
    if not terms:
        return Zonotope(c, np.zeros((n, 0))), ""
    # the cheapest enclosure of each term first: 2 vertices per column of a cube
    cost = [2 ** L.shape[1] for L in terms]
    gens: list[Array] = []
    parts: list[Array] = []
    words: list[str] = []
    big = [i for i, L in enumerate(terms) if L.shape[1] in (2, 3)]
    for i, L in enumerate(terms):
        k = L.shape[1]
        others = int(np.prod([cost[j] for j in range(len(terms)) if j != i]))
        budget = _MAX_VERTICES // max(others, 1) if len(big) == 1 and i in big else 0
        P = _ball_polytope(k, budget if k > 1 else 2)
        if P is None:
            gens.append(L)
            words.append(f"a {k}-cube (overestimate up to {np.sqrt(k):.3g}x)")
        elif k == 1:
            gens.append(L)
            words.append("a segment (exact)")
        else:
            parts.append(P @ L.T)
            words.append(f"a {P.shape[0]}-vertex polytope")
    G = np.hstack(gens) if gens else np.zeros((n, 0))
    exact = all(L.shape[1] == 1 for L in terms)  # segments: the zonotope is the set
    how = "" if exact else "ellipsoidal terms enclosed by " + ", ".join(words)
    if not parts:
        return Zonotope(c, G), how
    g = G.shape[1]
    signs = 1.0 - 2.0 * ((np.arange(2**g)[:, None] >> np.arange(g)[None, :]) & 1)
    V = c + signs @ G.T
    for Pv in parts:
        V = (V[:, None, :] + Pv[None, :, :]).reshape(-1, n)
    return VPolytope(V), how


# --------------------------------------------------------------------------------------
# Certified tension limits over a region
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CertifiedWinchRequirements:
    """Winch requirements proved over a box of positions; ``str()`` gives the table.

    Attributes
    ----------
    tension_bound : float
        A uniform upper tension limit (N) with which :func:`polycdpr.workspace.certify`
        proved **every** box of the region feasible (``proof``).
    tension_sampled : float
        The requirement at the sample poses (:func:`polycdpr.sizing.winch_requirements`
        on a grid of the region): the true requirement lies in
        ``[tension_sampled, tension_bound]`` (the sampled value to the grid bisection's
        resolution of 1e-4).
    tension_unproved : float or None
        The largest limit below ``tension_bound`` that certify was asked and did not
        prove (boxes left undetermined); None when none was.
    tension_refuted : float or None
        The largest limit at which certify proved some box infeasible: a rigorous lower
        bound of the requirement; None when no box was.
    cable_tension_bound : (m,) array or None
        Per cable, an upper limit of that cable alone, with the others at
        ``tension_bound``, proved sufficient by certify (each a proof of its own; not
        jointly sufficient).
    cable_tension_sampled : (m,) array or None
        The same requirement at the sample poses (the lower ends).
    speed_bound, speed_sampled : (m,) arrays or None
        :func:`certified_peak_speed`: a proved upper bound of each cable's required
        speed over the region and the largest sampled value (m/s); None without ``rts``.
    power_bound : (m,) array or None
        ``speed_bound × tension_bound`` (W): ``|l̇_i τ_i|`` never exceeds it at any pose
        of the region (conservative: the two peaks need not coincide).
    lower : (m,) array
        The lower tension limits (N).
    region : (lo, hi)
    samples : int
        The number of sample poses.
    kind : str
        ``"static"`` or ``"dynamic"``.
    exact : bool
        Whether the required wrench sets are exact (False: the velocity terms are
        enclosed; the bounds stay valid, only looser).
    enclosure : str
        How a non-polytopal acceleration or wrench set was enclosed by a polytope for
        the 6-D proofs ("" when it was not: the proofs are about the set itself).
    proof : CertifiedWorkspace
        The certification at ``tension_bound``: every box ``"feasible"``.
    certify_calls : int
        The number of certify runs.
    resolution : float
        The relative resolution of the bisections (of ``tension_bound`` for the
        per-cable limits).
    robot_name : str
    """

    tension_bound: float
    tension_sampled: float
    tension_unproved: float | None
    tension_refuted: float | None
    cable_tension_bound: Array | None
    cable_tension_sampled: Array | None
    speed_bound: Array | None
    speed_sampled: Array | None
    power_bound: Array | None
    lower: Array
    region: tuple[Array, Array]
    samples: int
    kind: str
    exact: bool
    enclosure: str
    proof: Any
    certify_calls: int
    resolution: float
    robot_name: str = ""

    def __repr__(self) -> str:
        speed = "None" if self.speed_bound is None \
            else f"{float(np.max(self.speed_bound)):.4g} m/s"
        return (f"CertifiedWinchRequirements(robot={self.robot_name!r}, "
                f"cables={self.lower.shape[0]}, kind={self.kind!r}, "
                f"tension_bound={self.tension_bound:.6g} N, "
                f"tension_sampled={self.tension_sampled:.6g} N, max speed_bound={speed}, "
                f"certify_calls={self.certify_calls})")

    def table(self) -> str:
        """The per-cable table (1-based cable numbers): certified bound and sampled value."""
        m = self.lower.shape[0]
        head = ["cable", "speed bound (m/s)", "sampled", "tension bound (N)", "sampled",
                "power bound (W)"]

        def col(a: Array | None, i: int, fmt: str) -> str:
            return "-" if a is None else format(float(a[i]), fmt)

        cab = self.cable_tension_bound
        cab_s = self.cable_tension_sampled
        rows = [[str(i + 1), col(self.speed_bound, i, ".4g"), col(self.speed_sampled, i, ".4g"),
                 col(cab, i, ".6g") if cab is not None else f"{self.tension_bound:.6g}",
                 col(cab_s, i, ".6g") if cab_s is not None else f"{self.tension_sampled:.6g}",
                 col(self.power_bound, i, ".5g")] for i in range(m)]
        widths = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(head)]
        lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
        lines += ["  ".join(v.rjust(w) for v, w in zip(r, widths, strict=True)) for r in rows]
        return "\n".join(lines)

    def __str__(self) -> str:
        lo, hi = self.region
        box = " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi, strict=True))
        lw = np.unique(self.lower)
        lower = f"{lw[0]:g} N" if lw.size == 1 else "per cable " + ", ".join(
            f"{x:g}" for x in self.lower) + " N"
        gap = self.tension_bound / self.tension_sampled - 1.0 if self.tension_sampled > 0 \
            else float("inf")
        lines = [
            f"certified winch requirements of {self.robot_name or 'the robot'} over the region "
            f"{box} m ({self.kind}{'' if self.exact else ', enclosed velocity terms'})",
            f"uniform upper tension limit: {self.tension_bound:.6g} N proved sufficient at "
            f"every pose (lower limit {lower}; {self.proof.status.size} boxes, all feasible)",
            f"sampled requirement: {self.tension_sampled:.6g} N over {self.samples} poses "
            f"(the true one lies between: bound {gap:+.2%} above it)",
        ]
        if self.tension_refuted is not None:
            lines.append(f"proved insufficient: {self.tension_refuted:.6g} N (a box infeasible)")
        if self.enclosure:
            lines.append(f"for the 6-D proofs: {self.enclosure} (the bounds are conservative)")
        lines.append(f"{self.certify_calls} certify runs, relative resolution "
                     f"{self.resolution:g}; power bound = speed bound x uniform tension bound")
        lines.append(self.table())
        return "\n".join(lines)


def _shifted(S: ConvexSet, w: Array | None) -> ConvexSet:
    """``S + {w}`` in the representation of ``S``."""
    if w is None or not w.any():
        return S
    from polycdpr.sets.ellipsoid import Ellipsoid
    from polycdpr.sets.vpolytope import VPolytope
    from polycdpr.sets.zonotope import Zonotope

    z = S.as_zonotope()
    if z is not None:
        return Zonotope(np.asarray(z[0], dtype=float) + w, z[1])
    if isinstance(S, VPolytope) and S.is_bounded():
        return VPolytope(np.asarray(S.vertices, dtype=float) + w)
    e = S.as_ellipsoid()
    if e is not None:
        return Ellipsoid(np.asarray(e[0], dtype=float) + w, e[1])
    return S + Zonotope(w, np.zeros((w.size, 0)))


def _single_orientation(robot: Robot, orientation: Any) -> Any:
    kind = robot.pattern.orientation
    if orientation is None:
        return None
    if kind == "none":
        raise InvalidInputError(
            f"orientation must be None for motion pattern {robot.motion_pattern!r}")
    if kind == "angle":
        th = as_finite("orientation", orientation)
        if th.ndim != 0:
            raise InvalidInputError("orientation must be one angle here, not a range")
        return float(th)
    R = as_finite("orientation", getattr(orientation, "as_matrix", lambda: orientation)())
    if R.shape != (3, 3):
        raise InvalidInputError(f"orientation must be one rotation matrix (3, 3), got {R.shape}")
    return R


def certified_winch_requirements(
    robot: Robot,
    region: Any,
    rts: ConvexSet | None = None,
    rws: ConvexSet | None = None,
    *,
    accelerations: ConvexSet | None = None,
    twists: ConvexSet | None = None,
    lower: ArrayLike | None = None,
    gravity: bool = True,
    external: ArrayLike | None = None,
    orientation: Any = None,
    per_cable: bool = True,
    resolution: float = 0.01,
    samples: int = 5,
    min_width: float | None = None,
    max_boxes: int = 5_000,
    max_tension: float | None = None,
    speed_gap: float = 0.01,
    tol: float | None = None,
    progress: Callable[[str, float, bool], Any] | None = None,
) -> CertifiedWinchRequirements:
    """Tension, speed and power bounds proved at every pose of a box of positions.

    Parameters
    ----------
    robot : CableRobot
    region : (lo, hi)
        The box of positions (as for :func:`polycdpr.workspace.certify`).
    rts, rws, accelerations, twists, lower, gravity, external
        As for :func:`polycdpr.sizing.winch_requirements`: the required twist set (the
        speeds; the twists of the dynamics by default), static (``rws``) or dynamic
        (``accelerations``) sizing, the lower tension limits, the weight and a constant
        external wrench.
    orientation : optional
        One constant orientation: None, an angle (1R2T) or a rotation matrix (3R3T).
    per_cable : bool
        Also certify per-cable limits (about ``log2(1 / resolution)`` certify runs per
        cable).
    resolution : float
        Relative resolution of the bisections on the certified limits, in (0, 0.1].
    samples : int
        Sample poses per axis of the region (its corners included) for the lower ends.
    min_width, max_boxes
        Passed to every :func:`polycdpr.workspace.certify` run; a run that hits
        ``max_boxes`` proves nothing.  Smaller boxes and more of them bring the bound
        closer to the sampled requirement, at a cost.
    max_tension : float, optional
        The largest limit tried (N); the default of ``winch_requirements``.
    speed_gap : float
        The ``gap`` of :func:`certified_peak_speed`.
    tol : float, optional
    progress : callable, optional
        ``progress(what, limit, proved)`` after each certify run: ``what`` is
        ``"uniform"`` or ``"cable i"`` (1-based), ``limit`` the upper limit tried (N).

    Returns
    -------
    CertifiedWinchRequirements

    Raises
    ------
    NumericalError
        When no limit up to ``max_tension`` is proved (certify leaves boxes
        undetermined): no bound is claimed.  For 3R3T the proofs need a required set
        with at most 64 vertices (an acceleration box and no range of angular
        velocities; balls are enclosed by polytopes here).
    InvalidInputError
        Bad input; or a region holding poses proved infeasible at ``max_tension``.

    Algorithm
    ---------
    The lower end is :func:`polycdpr.sizing.winch_requirements` on a grid of the region.
    From it the uniform limit ``t`` is raised geometrically (steps ``2 resolution``,
    doubling) until :func:`polycdpr.workspace.certify` proves every box of the region
    feasible with tensions in ``[lower, t]`` (wrench condition, or dynamic condition:
    one required wrench set at the constant orientation, Gagliardini, Gouttefarde, Caro
    2016), then bisected between the last unproved and the proved limit.  Only limits
    with a complete proof are returned (proofs are not monotone in ``t``: each returned
    value is one certify run's verdict, not an interpolation).  The per-cable limits
    bisect cable ``i``'s limit on ``[sampled, t]`` with the others at ``t``.  For
    6-D wrench spaces, ellipsoidal sets are first enclosed by polytopes with at most 64
    vertices (:func:`polytope_enclosure`).  Speeds: :func:`certified_peak_speed`.

    Examples
    --------
    >>> import numpy as np
    >>> from polycdpr import CableRobot, sizing
    >>> from polycdpr.sets import Ball
    >>> a = [[-2, -2, 3], [2, -2, 3], [2, 2, 3], [-2, 2, 3], [0, 0, -1]]
    >>> robot = CableRobot(a, None, "3T", tension_limits=[[10, 800]] * 5, mass=10.0)
    >>> req = sizing.certified_winch_requirements(
    ...     robot, ([-0.3, -0.3, 1.0], [0.3, 0.3, 1.5]), rts=Ball.origin(3, 1.0),
    ...     accelerations=Ball.origin(3, 1.0), per_cable=False, resolution=0.05)
    >>> bool(req.tension_sampled <= req.tension_bound <= 1.3 * req.tension_sampled)
    True
    """
    from polycdpr import dynamics, workspace
    from polycdpr.sets.zonotope import Box, Zonotope
    from polycdpr.sizing import _bisect, _Problem, _tension_ceiling, winch_requirements
    from polycdpr.workspace import certified as _cert

    check_robot("robot", robot, needs=("n", "m", "dp", "jacobian", "wrench_matrix", "pattern"))
    n, m, dp = int(robot.n), int(robot.m), int(robot.dp)
    if rws is not None and accelerations is not None:
        raise InvalidInputError("give rws (static sizing) or accelerations (dynamic), not both")
    lo_r, hi_r = _cert._region(robot, region)
    res_v = float(as_finite("resolution", resolution, ndim=0))
    if not 0.0 < res_v <= 0.1:
        raise InvalidInputError(f"resolution must be in (0, 0.1], got {res_v!r}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise InvalidInputError(f"samples must be an integer >= 2, got {samples!r}")
    if progress is not None and not callable(progress):
        raise InvalidInputError("progress must be callable or None")
    grav = check_flag("gravity", gravity)
    we = None if external is None else as_finite("external", external)
    if we is not None and we.shape != (n,):
        raise InvalidInputError(f"external must have shape ({n},), got {we.shape}")
    ori = _single_orientation(robot, orientation)

    # the speed bounds first (cheap): a twist set the interval bounds cannot read (a
    # product of balls) is enclosed, and then only the grid's exact values are samples
    speed = speed_s = None
    if rts is not None:
        from polycdpr.sets.vpolytope import VPolytope

        readable = rts.as_zonotope() is not None or rts.as_ellipsoid() is not None or \
            isinstance(rts, VPolytope)
        sp = certified_peak_speed(robot, (lo_r, hi_r),
                                  rts if readable else polytope_enclosure(rts)[0],
                                  orientation=ori, gap=speed_gap)
        speed = sp.bound

    # the lower ends, at the sample poses
    spec = np.column_stack([lo_r, hi_r, np.full(dp, int(samples))])
    grid = workspace.grid(spec, orientation=ori)
    samp = winch_requirements(
        robot, grid, rts=rts, rws=rws, accelerations=accelerations, twists=twists,
        lower=lower, gravity=grav, external=we, per_cable=False, resolution=1e-4,
        max_tension=max_tension, tol=tol)
    if speed is not None:
        assert samp.peak_speed is not None
        speed_s = np.maximum(sp.sampled, samp.peak_speed) if readable else samp.peak_speed
    lo_t = samp.lower
    base = float(lo_t.max())
    rating, t_max = _tension_ceiling(robot, base, max_tension)

    enclosure = ""
    if accelerations is not None:
        acc_c = accelerations
        if n == 6:
            acc_c, enclosure = polytope_enclosure(accelerations)
        dyn_twists = twists if twists is not None else rts

        def condition(hi: Array) -> Any:
            return dynamics.dynamic_condition(acc_c, dyn_twists, Box(lo_t, hi), gravity=grav,
                                              external=we, tol=tol)
    else:
        rws_c = rws if rws is not None else Zonotope(np.zeros(n), np.zeros((n, 0)))
        if n == 6:
            rws_c, enclosure = polytope_enclosure(rws_c)
        rws_c = _shifted(rws_c, we)

        def condition(hi: Array) -> Any:
            return workspace.wrench_condition(rws_c, Box(lo_t, hi), gravity=grav, tol=tol)

    calls = 0
    refuted: list[float] = []

    def certify(hi: Array, what: str = "uniform") -> tuple[bool, Any]:
        """Whether certify proves every box feasible with tensions in [lower, hi]."""
        nonlocal calls
        calls += 1
        cw = workspace.certify(robot, (lo_r, hi_r), [condition(np.maximum(hi, lo_t))],
                               orientation=ori, min_width=min_width, max_boxes=max_boxes,
                               tol=tol)
        status = np.asarray(cw.status)
        # an infeasible box refutes the limit only for the set itself, not an enclosure
        if (status == "infeasible").any() and (hi == hi[0]).all() and not enclosure:
            refuted.append(float(hi[0]))
        ok = bool(not cw.truncated and (status == "feasible").all())
        if progress is not None:
            progress(what, float(hi.max() if what == "uniform" else hi.min()), ok)
        return ok, cw

    # the uniform limit: up geometrically from the sampled requirement, then bisect
    t_s = float(samp.tension_limit)
    start = t_s if t_s > 0.0 else max(rating, 1.0)
    step = 2.0 * res_v
    unproved: float | None = None
    while True:
        t = min(start * (1.0 + step), t_max)
        ok, cw = certify(np.full(m, t))
        if ok:
            break
        if t >= t_max:
            st = np.asarray(cw.status)
            if (st == "infeasible").any() and not enclosure:
                raise InvalidInputError(
                    f"region: certify proved some of its poses infeasible with every upper "
                    f"tension limit up to max_tension = {t_max:.6g} N")
            raise NumericalError(
                f"certified_winch_requirements: certify left "
                f"{np.mean(st != 'feasible'):.1%} of the boxes unproved at max_tension = "
                f"{t_max:.6g} N{' (max_boxes reached)' if cw.truncated else ''}: no certified "
                "bound; try a smaller min_width, a larger max_boxes or a smaller region (for "
                "3R3T the proofs need a required set with at most 64 vertices)")
        unproved = t
        step *= 2.0
    t_hi, proof = t, cw
    t_lo = unproved if unproved is not None else t_s
    while t_hi - t_lo > res_v * t_hi:
        mid = 0.5 * (t_lo + t_hi)
        ok, cw = certify(np.full(m, mid))
        if ok:
            t_hi, proof = mid, cw
        else:
            t_lo = unproved = mid

    cab = cab_s = None
    if per_cable:
        zero = Zonotope(np.zeros(n), np.zeros((n, 0)))
        prob = _Problem(
            robot, np.asarray(grid.positions, dtype=float), ori,
            None if accelerations is not None else (rws if rws is not None else zero),
            accelerations,
            None if accelerations is None else (twists if twists is not None else rts),
            grav, we, "wrench-space", tol)
        cab = np.empty(m)
        cab_s = np.empty(m)
        for i in range(m):
            def sampled_ok(t: float, i: int = i) -> bool:
                hi = np.full(m, t_hi)
                hi[i] = t
                return bool(prob.evaluate(lo_t, np.maximum(hi, lo_t))[0].all())

            cab_s[i] = lo_t[i] if sampled_ok(float(lo_t[i])) else _bisect(
                sampled_ok, float(lo_t[i]), t_hi, 1e-4)
            a, b = float(cab_s[i]), t_hi
            while b - a > res_v * t_hi:
                mid = 0.5 * (a + b)
                hi = np.full(m, t_hi)
                hi[i] = mid
                if certify(hi, f"cable {i + 1}")[0]:
                    b = mid
                else:
                    a = mid
            cab[i] = b

    power = None if speed is None else speed * t_hi
    return CertifiedWinchRequirements(
        float(t_hi), t_s, unproved, max(refuted) if refuted else None, cab, cab_s, speed,
        speed_s, power, lo_t, (lo_r, hi_r), int(np.asarray(grid.positions).shape[0]),
        samp.kind, samp.exact, enclosure, proof, calls, res_v,
        str(getattr(robot, "name", "")),
    )
