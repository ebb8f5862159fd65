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

Over a continuous box of positions (every pose, not samples) the same questions
have certified answers in :mod:`polycdpr.sizing_certified`, re-exported here:
:func:`certified_peak_speed` (interval bounds of the peak speeds) and
:func:`certified_winch_requirements` (tension limits proved by
:func:`polycdpr.workspace.certify`, with speed and power bounds).
"""

from __future__ import annotations

from collections.abc import Callable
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

__all__ = ["CertifiedPeakSpeed", "CertifiedWinchRequirements", "WinchRequirements",
           "certified_peak_speed", "certified_winch_requirements", "winch_requirements"]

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


def _tension_ceiling(robot: Robot, base: float, max_tension: float | None
                    ) -> tuple[float, float]:
    """The robot's largest rated tension (``base`` without ratings) and the largest
    upper limit a search tries: ``max_tension``, checked to exceed ``base``, or by
    default 100 times the larger of the two (10^6 N when both are zero)."""
    lim = getattr(robot, "tension_limits", None)
    rating = float(np.asarray(lim)[:, 1].max()) if lim is not None else base
    if max_tension is None:
        return rating, 100.0 * max(rating, base) if max(rating, base) > 0.0 else 1e6
    t_max = float(as_finite("max_tension", max_tension, ndim=0))
    if not t_max > base:
        raise InvalidInputError(
            f"max_tension must exceed the lower limits ({base:g} N), got {t_max!r}")
    return rating, t_max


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
    progress: Callable[[int, int], None] | None = None,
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
    progress : callable, optional
        ``progress(done, total)`` after each feasibility evaluation over all poses
        (``total`` is the expected number, revised upward when the search needs more).

    Returns
    -------
    WinchRequirements

    See Also
    --------
    certified_peak_speed : peak speeds proved over every pose of a box of positions.
    certified_winch_requirements : speed, tension and power bounds proved over a box.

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
    if progress is not None and not callable(progress):
        raise InvalidInputError("progress must be callable or None")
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

    # bisection steps to the resolution from a bracket [t, 2t], and one bracket
    # step: the expected evaluations of each search (the bar's total)
    steps = int(np.ceil(np.log2(1.0 / res_v))) + 2
    count = [0, steps * (1 + (m if per_cable else 0))]

    def all_feasible(hi: Array) -> bool:
        ok = bool(prob.evaluate(lo, np.maximum(hi, lo))[0].all())
        if progress is not None:
            count[0] += 1
            count[1] = max(count[1], count[0] + 1)
            progress(count[0], count[1])
        return ok

    base = float(lo.max())
    rating, t_max = _tension_ceiling(robot, base, max_tension)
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
    if progress is not None:
        progress(count[0], count[0])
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


# the certified variants build on the sampled ones above (imported last: they import this module)
from polycdpr.sizing_certified import (  # noqa: E402
    CertifiedPeakSpeed,
    CertifiedWinchRequirements,
    certified_peak_speed,
    certified_winch_requirements,
)
