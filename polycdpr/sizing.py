"""Winch sizing: the speed, tension and power each winch must deliver over a workspace.

:func:`winch_requirements` answers the designer's inverse question: for a set
of poses and a specification (a required twist set, and either a required
wrench set or a set of accelerations for the dynamics), what must each winch
deliver?

* **Peak speed** per cable: the maximum over the poses of the maximum required
  cable velocity (MRCV, :func:`polycdpr.twist.max_required_cable_velocity`),
  with the pose where it peaks.
* **Uniform upper tension limit**: the smallest ``τ_max`` such that, with
  tensions in ``[τ_min, τ_max]`` for every cable (``τ_min`` given), every pose is
  wrench feasible (static) or dynamically feasible
  (:mod:`polycdpr.dynamics`), with the pose that binds.
* **Per-cable upper limit**: for each cable, the smallest upper limit of that
  cable alone with every other cable at the uniform limit (a per-winch
  requirement: lowering one winch's rating below it breaks some pose even with
  the others at the uniform rating; the per-cable values are not jointly
  sufficient in general).
* **Peak power** per cable: ``peak speed × uniform tension limit``, a
  conservative bound on ``|l̇_i τ_i|`` over the poses.

The tension limits come from a bisection on the verdict of the wrench
(or dynamic) feasibility test, batched over all poses at every step: feasibility
grows with the upper limit (the available wrench set of a larger box of
tensions contains the smaller one's), so the predicate is monotone.  The
returned limit is verified feasible; one ``resolution`` below it some pose is
not.  ``method="lp"`` instead solves, for every pose and vertex of the required
set, the LP ``min t s.t. W τ = w, τ_min <= τ <= t`` and takes the maximum: exact
(up to the LP solver's accuracy) for the uniform limit, one small LP per pose and
vertex, so only for small problems; it serves as an oracle of the bisection.

:func:`certified_peak_speed` bounds the peak speeds over a continuous box of
positions (every pose, not samples) by interval enclosures of the Jacobian rows
refined by bisection.

(About 700 lines, over the house limit of ~600: the sampled and the certified
sizing share the module's vocabulary and are read together.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import dynamics as _dynamics
from polycdpr import tolerance
from polycdpr import twist as _twist
from polycdpr import wrench as _wrench
from polycdpr._validation import as_finite, check_flag
from polycdpr.errors import InvalidInputError, NumericalError
from polycdpr.feasibility import check_robot
from polycdpr.robot.protocol import Robot
from polycdpr.sets.base import ConvexSet

__all__ = ["CertifiedPeakSpeed", "WinchRequirements", "certified_peak_speed",
           "winch_requirements"]

Array = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: the largest number of (pose, vertex) LPs ``method="lp"`` solves
_MAX_LPS = 20000


@dataclass(frozen=True)
class WinchRequirements:
    """What each winch must deliver; ``str()`` gives the per-cable table.

    Attributes
    ----------
    peak_speed : (m,) array or None
        Per cable, the largest required cable speed over the poses (m/s); None
        without a twist set.
    peak_speed_pose : (m,) int array or None
        Index of the pose where it peaks.
    tension_limit : float
        The smallest uniform upper tension limit (N) with which every pose is feasible.
    tension_limit_pose : int
        The pose that binds (smallest margin at that limit).
    cable_tension_limit : (m,) array or None
        Per cable, its smallest upper limit with the others at ``tension_limit`` (N).
    cable_tension_pose : (m,) int array or None
        The pose that binds for each.
    peak_power : (m,) array or None
        ``peak_speed × tension_limit`` (W): a conservative bound of ``|l̇_i τ_i|``.
    lower : (m,) array
        The lower tension limits used (N).
    positions : (N, dp) array
        The poses' positions (``pose`` indices refer to their rows).
    kind : str
        ``"static"`` (wrench feasibility) or ``"dynamic"``.
    exact : bool
        Whether the required wrench sets are exact (False: enclosures, so the
        limits are conservative).
    method : str
        How the tension limits were found.
    resolution : float
        Relative resolution of the bisection (0 for the LP).
    robot_name : str
    """

    peak_speed: Array | None
    peak_speed_pose: IntArray | None
    tension_limit: float
    tension_limit_pose: int
    cable_tension_limit: Array | None
    cable_tension_pose: IntArray | None
    peak_power: Array | None
    lower: Array
    positions: Array
    kind: str
    exact: bool
    method: str
    resolution: float
    robot_name: str = ""

    def __repr__(self) -> str:
        speed = "None" if self.peak_speed is None else f"{float(np.max(self.peak_speed)):.4g} m/s"
        return (f"WinchRequirements(robot={self.robot_name!r}, poses={self.positions.shape[0]}, "
                f"cables={self.lower.shape[0]}, kind={self.kind!r}, max peak_speed={speed}, "
                f"tension_limit={self.tension_limit:.6g} N, exact={self.exact})")

    def table(self) -> str:
        """The per-cable table (1-based cable numbers)."""
        m = self.lower.shape[0]
        head = ["cable", "peak speed (m/s)", "at pose", "tension limit (N)", "at pose",
                "peak power (W)"]
        rows = []
        for i in range(m):
            rows.append([
                str(i + 1),
                "-" if self.peak_speed is None else f"{self.peak_speed[i]:.4g}",
                "-" if self.peak_speed_pose is None else str(int(self.peak_speed_pose[i])),
                "-" if self.cable_tension_limit is None else f"{self.cable_tension_limit[i]:.6g}",
                "-" if self.cable_tension_pose is None else str(int(self.cable_tension_pose[i])),
                "-" if self.peak_power is None else f"{self.peak_power[i]:.5g}",
            ])
        widths = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(head)]
        lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
        lines += ["  ".join(v.rjust(w) for v, w in zip(r, widths, strict=True)) for r in rows]
        return "\n".join(lines)

    def __str__(self) -> str:
        N = self.positions.shape[0]
        p = self.positions[self.tension_limit_pose]
        where = "(" + ", ".join(f"{x:g}" for x in p) + ")"
        lo = np.unique(self.lower)
        lower = f"{lo[0]:g} N" if lo.size == 1 else "per cable " + ", ".join(
            f"{x:g}" for x in self.lower) + " N"
        lines = [
            f"winch requirements of {self.robot_name or 'the robot'} over {N} poses "
            f"({self.kind}{'' if self.exact else ', enclosed velocity terms: conservative'})",
            f"uniform upper tension limit: {self.tension_limit:.6g} N (lower limit {lower}), "
            f"binding at pose {self.tension_limit_pose} {where}",
            f"method: {self.method}",
            self.table(),
        ]
        return "\n".join(lines)


def _poses(robot: Robot, poses: Any) -> tuple[Array, Any]:
    positions, ori = _dynamics._split_pose(poses, None)
    P = as_finite("poses", positions)
    dp = int(robot.dp)
    if P.ndim == 1 and P.shape[0] == dp:
        P = P[None]
    if P.ndim != 2 or P.shape[1] != dp or P.shape[0] == 0:
        raise InvalidInputError(
            f"poses must be positions (N, {dp}) with N >= 1, a (positions, orientation) pair "
            f"or a PoseGrid; got positions of shape {P.shape}"
        )
    return P, ori


class _Problem:
    """The poses grouped by orientation, each group with its wrench matrices and its
    required set (wrench-module sign), evaluated for a given tension box."""

    def __init__(self, robot: Robot, P: Array, ori: Any, rws: ConvexSet | None,
                 accelerations: ConvexSet | None, twists: ConvexSet | None,
                 gravity: bool, external: Array | None, method: str, tol: float | None) -> None:
        self.N = P.shape[0]
        self.method = method
        self.tol = tol
        oris, index = _dynamics._orientation_groups(robot, self.N, ori)
        oarr = None if index is None else np.asarray(
            ori.as_matrix() if hasattr(ori, "as_matrix") else ori, dtype=float)
        self.groups: list[tuple[IntArray, Array, ConvexSet]] = []
        self.exact = True
        n = int(robot.n)
        for k, o in enumerate(oris):
            rows = np.arange(self.N) if index is None else np.flatnonzero(index == k)
            W = np.asarray(robot.wrench_matrix(P[rows], ori if oarr is None else oarr[rows]))
            if accelerations is not None:
                req = _dynamics.required_wrench_set(
                    robot, (np.zeros(int(robot.dp)), o), accelerations, twists, external,
                    gravity=gravity)
                self.exact = self.exact and req.exact
                S = req.rws
            else:
                assert rws is not None
                S = rws
                shift = np.zeros(n)
                if gravity:
                    shift += np.asarray(robot.gravity_wrench(None, o), dtype=float)
                if external is not None:
                    shift += external
                if shift.any():
                    from polycdpr.sets.zonotope import Zonotope

                    S = S + Zonotope(shift, np.zeros((n, 0)))
            self.groups.append((rows, W, S))

    def evaluate(self, lo: Array, hi: Array) -> tuple[NDArray[np.bool_], Array]:
        from polycdpr.sets.zonotope import Box

        ten = Box(lo, hi)
        feasible = np.zeros(self.N, dtype=bool)
        margin = np.zeros(self.N)
        for rows, W, S in self.groups:
            res = _wrench.wrench_feasible(W, S, ten, method=self.method, tol=self.tol)
            feasible[rows] = res.feasible
            margin[rows] = res.margin
        return feasible, margin


def _bisect(feasible_at: Any, lo: float, hi: float, resolution: float) -> float:
    """The smallest ``t`` in ``(lo, hi]`` with ``feasible_at(t)`` to relative
    ``resolution``, given ``feasible_at(hi)`` and not ``feasible_at(lo)``."""
    while hi - lo > resolution * hi:
        mid = 0.5 * (lo + hi)
        if feasible_at(mid):
            hi = mid
        else:
            lo = mid
    return hi


def winch_requirements(
    robot: Robot,
    poses: Any,
    rts: ConvexSet | None = None,
    rws: ConvexSet | None = None,
    *,
    accelerations: ConvexSet | None = None,
    twists: ConvexSet | None = None,
    lower: ArrayLike | None = None,
    gravity: bool = True,
    external: ArrayLike | None = None,
    per_cable: bool = True,
    method: str = "bisection",
    resolution: float = 1e-4,
    max_tension: float | None = None,
    tol: float | None = None,
) -> WinchRequirements:
    """Per cable: peak speed, smallest upper tension limit and peak power over poses.

    Parameters
    ----------
    robot : CableRobot
    poses : positions (N, dp), (positions, orientation), or a PoseGrid
    rts : ConvexSet in R^n, optional
        The required twist set (for the speeds; also the twist set of the dynamics
        when ``twists`` is not given).
    rws : ConvexSet in R^n, optional
        Static sizing: the required wrench set in the sign convention of
        :mod:`polycdpr.wrench` (external wrenches on the platform); the zero
        wrench by default.  Exclusive with ``accelerations``.
    accelerations : ConvexSet in R^n, optional
        Dynamic sizing: platform accelerations (:func:`polycdpr.dynamics.required_wrench_set`).
    twists : ConvexSet in R^n, optional
        The twists of the dynamics (``rts`` by default).
    lower : array_like (m,) or float, optional
        Lower tension limits (N); by default the robot's.
    gravity : bool
        Include the platform weight (needs ``robot.mass``).
    external : array_like (n,), optional
        A constant external wrench on the platform.
    per_cable : bool
        Also find the per-cable limits (m more bisections).
    method : {"bisection", "lp"}
        How the uniform limit is found (see the module docstring); per-cable
        limits always by bisection.
    resolution : float
        Relative resolution of the bisection, in (0, 0.1].
    max_tension : float, optional
        The largest upper limit searched (N); by default 100 times the robot's
        largest tension limit or the largest lower limit, whichever is larger
        (10^6 N when both are zero).  A pose infeasible up to it is an error: far beyond any winch's
        rating, verdicts would only rest on tolerances relative to huge tensions.
    tol : float, optional
        Tolerance of the feasibility verdicts.

    Returns
    -------
    WinchRequirements

    See Also
    --------
    certified_peak_speed : peak speeds proved over every pose of a box of positions.

    Algorithm
    ---------
    Peak speeds: :func:`polycdpr.twist.max_required_cable_velocity` on the batch of
    Jacobians (closed form).  Tension limits: bisection on the verdict of
    :func:`polycdpr.wrench.wrench_feasible` (wrench space: the hyperplane-shifting
    closed form, Gouttefarde and Krut 2010) with tensions ``[τ_min, t]``, all poses
    per step, the required set built once per orientation; the bracket's upper end
    is found by doubling.  ``method="lp"``: Clarabel LPs per pose and required-set
    vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from polycdpr import Box, load_robot, sizing
    >>> robot = load_robot("cogiro")
    >>> P = np.array([[0.0, 0.0, 1.0], [2.0, 1.0, 2.0]])
    >>> req = sizing.winch_requirements(robot, P, rts=Box(-np.ones(6), np.ones(6)),
    ...                                 per_cable=False)
    >>> bool(100.0 < req.tension_limit < 5000.0)
    True
    """
    check_robot("robot", robot, needs=("n", "m", "dp", "jacobian", "wrench_matrix"))
    n, m = int(robot.n), int(robot.m)
    if rws is not None and accelerations is not None:
        raise InvalidInputError("give rws (static sizing) or accelerations (dynamic), not both")
    if method not in ("bisection", "lp"):
        raise InvalidInputError(f"method must be 'bisection' or 'lp', got {method!r}")
    res_v = float(as_finite("resolution", resolution, ndim=0))
    if not 0.0 < res_v <= 0.1:
        raise InvalidInputError(f"resolution must be in (0, 0.1], got {res_v!r}")
    if tol is not None:
        tolerance.rtol(tol)
    grav = check_flag("gravity", gravity)
    if grav and getattr(robot, "mass", None) is None:
        raise InvalidInputError(
            f"gravity=True but robot {getattr(robot, 'name', '')!r} has no mass")
    we = None if external is None else as_finite("external", external)
    if we is not None and we.shape != (n,):
        raise InvalidInputError(f"external must have shape ({n},), got {we.shape}")
    P, ori = _poses(robot, poses)
    for name, S in (("rts", rts), ("rws", rws), ("accelerations", accelerations),
                    ("twists", twists)):
        if S is not None and not (isinstance(S, ConvexSet) and S.ambient_dim == n):
            raise InvalidInputError(f"{name} must be a polycdpr set in R^{n}, got {S!r}")
    if lower is None:
        lim = getattr(robot, "tension_limits", None)
        if lim is None:
            raise InvalidInputError(
                f"robot {getattr(robot, 'name', '')!r} has no tension limits: pass lower=")
        lo = np.asarray(lim, dtype=float)[:, 0].copy()
    else:
        lo = np.broadcast_to(as_finite("lower", lower), (m,)).astype(float)
        if (lo < 0).any():
            raise InvalidInputError("lower tension limits must be >= 0 (cables only pull)")

    # speeds
    peak = peak_pose = None
    if rts is not None:
        J = np.asarray(robot.jacobian(P, ori))
        mrcv = np.asarray(_twist.max_required_cable_velocity(J, rts)).reshape(P.shape[0], m)
        peak_pose = np.argmax(mrcv, axis=0).astype(np.intp)
        peak = mrcv[peak_pose, np.arange(m)]

    dyn_twists = twists if twists is not None else rts
    if accelerations is None and rws is None:
        from polycdpr.sets.zonotope import Zonotope

        rws = Zonotope(np.zeros(n), np.zeros((n, 0)))
    prob = _Problem(robot, P, ori, rws, accelerations,
                    dyn_twists if accelerations is not None else None, grav, we,
                    "wrench-space", tol)

    def all_feasible(hi: Array) -> bool:
        return bool(prob.evaluate(lo, np.maximum(hi, lo))[0].all())

    base = float(lo.max())
    lim = getattr(robot, "tension_limits", None)
    rating = float(np.asarray(lim)[:, 1].max()) if lim is not None else base
    if max_tension is None:
        t_max = 100.0 * max(rating, base) if max(rating, base) > 0.0 else 1e6
    else:
        t_max = float(as_finite("max_tension", max_tension, ndim=0))
        if not t_max > base:
            raise InvalidInputError(
                f"max_tension must exceed the lower limits ({base:g} N), got {t_max!r}")
    # the bracket: doubling from the robot's rating until feasible, up to t_max
    t_lo, t_hi = base, min(max(2.0 * base, rating, 1.0), t_max)
    while not all_feasible(np.full(m, t_hi)):
        if t_hi >= t_max:
            bad = int(np.flatnonzero(~prob.evaluate(lo, np.full(m, t_max))[0])[0])
            raise InvalidInputError(
                f"poses: pose {bad} {P[bad].tolist()} is infeasible for every upper tension "
                f"limit up to max_tension = {t_max:.6g} N")
        t_lo, t_hi = t_hi, min(2.0 * t_hi, t_max)
    if all_feasible(np.full(m, base)):
        t_star = base
    elif method == "lp":
        t_star, _ = _lp_uniform(P, prob, lo, m, t_max)
    else:
        t_star = _bisect(lambda t: all_feasible(np.full(m, t)), t_lo, t_hi, res_v)
    _, marg = prob.evaluate(lo, np.maximum(np.full(m, t_star), lo))
    t_pose = int(np.argmin(marg))
    how = ("bisection on the wrench-space verdict (all poses per step), relative "
           f"resolution {res_v:g}" if method == "bisection" else
           "exact: the largest optimum of the LPs min t s.t. W tau = w, lower <= tau <= t "
           "over poses and required-set vertices (Clarabel)")

    cab = cab_pose = None
    if per_cable:
        cab = np.empty(m)
        cab_pose = np.empty(m, dtype=np.intp)
        for i in range(m):
            def feas_i(t: float, i: int = i) -> bool:
                hi = np.full(m, t_star)
                hi[i] = t
                return all_feasible(hi)

            if feas_i(float(lo[i])):
                cab[i] = lo[i]
            else:
                cab[i] = _bisect(feas_i, float(lo[i]), t_star, res_v)
            hi = np.full(m, t_star)
            hi[i] = cab[i]
            cab_pose[i] = int(np.argmin(prob.evaluate(lo, np.maximum(hi, lo))[1]))
    power = None if peak is None else peak * t_star
    return WinchRequirements(
        peak, peak_pose, float(t_star), t_pose, cab, cab_pose, power, lo, P,
        "dynamic" if accelerations is not None else "static", prob.exact, how,
        res_v if method == "bisection" else 0.0, str(getattr(robot, "name", "")),
    )


def _lp_uniform(P: Array, prob: _Problem, lo: Array, m: int,
                t_max: float) -> tuple[float, int]:
    """``max over poses k, vertices w_j of min t s.t. W_k τ = -w_j, lo <= τ <= t <= t_max``."""
    from polycdpr.sets import _lp

    total = 0
    best, best_pose = -np.inf, 0
    for rows, W, S in prob.groups:
        V = _vertices(S)
        total += rows.size * V.shape[0]
        if total > _MAX_LPS:
            raise InvalidInputError(
                f"method='lp' would solve more than {_MAX_LPS} LPs (poses x required-set "
                "vertices): use method='bisection'")
        unit = max(float(np.abs(V).max(initial=0.0)), float(lo.max()), tolerance.TINY)
        # variables (τ, t): min t, τ_i - t <= 0, -τ_i <= -lo_i, t <= t_max
        A_ub = np.vstack([np.hstack([np.eye(m), -np.ones((m, 1))]),
                          np.hstack([-np.eye(m), np.zeros((m, 1))]),
                          np.eye(1, m + 1, m)])
        b_ub = np.concatenate([np.zeros(m), -lo / unit, [t_max / unit]])
        cost = np.eye(1, m + 1, m)[0]
        for k, Wk in zip(rows, W, strict=True):
            A_eq = np.hstack([Wk, np.zeros((Wk.shape[0], 1))])
            for w in V:
                res = _lp.linprog(cost, A_ub, b_ub, A_eq, -w / unit)
                if res.status == "infeasible":
                    raise InvalidInputError(
                        f"poses: pose {int(k)} {P[k].tolist()} cannot balance a required "
                        f"wrench with tensions between lower and max_tension = {t_max:.6g} N")
                if res.status != "optimal":
                    raise NumericalError(f"sizing LP ended {res.status!r}")
                t = float(res.x[-1]) * unit
                if t > best:
                    best, best_pose = t, int(k)
    return best, best_pose


def _vertices(S: ConvexSet) -> Array:
    z = S.as_zonotope()
    if z is not None:
        c, G = np.asarray(z[0], dtype=float), np.asarray(z[1], dtype=float)
        G = G.reshape(c.size, -1)
        G = G[:, np.abs(G).sum(axis=0) > 0]
        k = G.shape[1]
        if k > 14:
            raise InvalidInputError(
                f"method='lp' needs the required set's vertices; it has {k} generators "
                "(2^k sign vectors): use method='bisection'")
        bits = (np.arange(2**k)[:, None] >> np.arange(k)[None, :]) & 1
        return np.asarray(c[None, :] + (2.0 * bits - 1.0) @ G.T)
    return np.asarray(S.to_v().vertices, dtype=float)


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
