"""Workspace conditions: what a sweep tests at every pose.

A condition is any object with the members of :class:`Condition`; its ``evaluate``
answers for a chunk of poses at once (a :class:`~polycdpr.feasibility.BatchFeasibility`)
and may carry extra per-pose arrays in ``metrics`` (a :class:`ConditionResult`).  The
twist and wrench conditions built here are the public feasibility tests of
:mod:`polycdpr.twist` and :mod:`polycdpr.wrench`, fed with the robot's batched
Jacobians and wrench matrices.

Where it applies, ``evaluate`` runs a fused numba kernel
(:mod:`polycdpr.feasibility._kernels`, :mod:`polycdpr.feasibility._kernels_wrench`)
that builds each cable's Jacobian row inline and never forms the (k, m, n)
arrays: a :class:`~polycdpr.robot.CableRobot`, the ``"cable-space"`` twist
method with a box, zonotope or ellipsoid-sum RTS (a ball, a product of balls) and
a box or H-polytope ACVS, the
``"wrench-space"`` wrench method with a box or zonotope RWS and box tensions.
The numpy path (the public :mod:`polycdpr.twist` / :mod:`polycdpr.wrench` calls)
evaluates every other case, chunks of fewer than :data:`KERNEL_MIN_POSES` poses
(where it is the faster), the poses the kernel cannot certify, and, where the
kernel gives no per-constraint mask, the poses it finds infeasible (for their
violations), so the result is the
numpy path's: the same verdicts and violations, margins and MRCVs equal to
1e-12 of the pose's scale.  ``use_kernels=False`` on a condition asks for the
numpy path alone (the oracle of the tests and the benchmarks' baseline);
the module switch :data:`USE_KERNELS` does so for every condition.

(The module is over 600 lines so that each condition's kernel and numpy paths,
and the completion rule they share, read side by side.)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr import twist as _twist
from polycdpr import wrench as _wrench
from polycdpr._validation import as_finite, check_flag
from polycdpr.errors import InvalidInputError, PolycdprError
from polycdpr.feasibility import (
    BatchFeasibility,
    as_batch,
    limit_form,
    limits_box,
    required_form,
)
from polycdpr.feasibility.forms import BoxForm, EllipsoidForm, ZonotopeForm
from polycdpr.robot.model import CableRobot
from polycdpr.robot.protocol import Robot
from polycdpr.robot.rotations import as_rotation_matrices, rotation_tolerance
from polycdpr.sets.base import ConvexSet
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.vpolytope import VPolytope

__all__ = [
    "Condition",
    "ConditionResult",
    "TwistCondition",
    "WrenchCondition",
    "describe_set",
    "twist_condition",
    "wrench_condition",
]

Array = NDArray[np.float64]

#: the switch of the fused kernels for every condition (True: each condition's own
#: ``use_kernels`` decides; False: the numpy path everywhere, e.g. for a benchmark
#: of ``workspace.twist_feasible_workspace``, which builds its condition itself)
USE_KERNELS: bool = True

#: the fewest poses of a chunk the kernels evaluate (one block of the kernel); a
#: smaller chunk takes the numpy path.  Measured on CoGiRo (2 cores, after
#: compilation): the kernel's fixed cost (thread launch) makes it 0.1-0.2x the numpy
#: path at 16-128 poses, 2.5x (twist) and 1.05x (wrench) at 512, 10x and 1.7x at
#: 2048.  Margins of the two paths agree to 1e-12 of the pose's scale, not bit for
#: bit: a sweep whose chunks straddle this size mixes the two roundings.
KERNEL_MIN_POSES: int = 1024

#: the largest number of coefficients of a polytope written out in full in the metadata
MAX_DESCRIBED_NUMBERS = 4096


@dataclass(frozen=True, repr=False)  # BatchFeasibility's short repr
class ConditionResult(BatchFeasibility):
    """A :class:`BatchFeasibility` with the condition's extra per-pose arrays.

    Attributes
    ----------
    metrics : dict of str to array
        Arrays with one row per pose (e.g. ``"mrcv"`` (N, m)).
    """

    metrics: Mapping[str, Array] = field(default_factory=dict)


@runtime_checkable
class Condition(Protocol):
    """What a workspace sweep asks of a condition.

    Attributes
    ----------
    name : str
        Short name, used as the key of the condition's verdict and margin in a result
        (``"twist"``, ``"wrench"``).
    units : str
        Units of the margin.
    method : str
        The backend that computes it.
    metric_names : tuple of str
        The extra per-pose arrays ``evaluate`` returns in ``metrics`` (may be empty).
    constraint : str
        What a column of the violations counts, for a person (``"cable"``, ``"facet"``).

    Notes
    -----
    Two optional members serve conditions with per-pose inputs (the wrench
    condition's external wrench (N, n)): ``n_poses`` (int or None), checked against
    the sweep's pose count before it starts, and ``for_rows(rows) -> Condition``, the
    condition for the poses ``rows`` of the sweep, called before each chunk.
    """

    @property
    def name(self) -> str: ...

    @property
    def units(self) -> str: ...

    @property
    def method(self) -> str: ...

    @property
    def metric_names(self) -> tuple[str, ...]: ...

    @property
    def constraint(self) -> str: ...

    def evaluate(self, robot: Robot, positions: Array, orientation: Any) -> BatchFeasibility:
        """The verdict at the poses ``positions`` (k, dp) with ``orientation`` (None, one
        for all, or one per pose); a :class:`ConditionResult` to return metrics."""
        ...

    def margin_scale(self, robot: Robot) -> float:
        """The magnitude of the limits the margin is measured against (positive): a
        sweep over several conditions divides each margin by it to compare them."""
        ...

    def describe(self, robot: Robot) -> dict[str, Any]:
        """The condition's setting as JSON-ready values (sets, method, units)."""
        ...


def describe_set(S: Any) -> dict[str, Any]:
    """A set as JSON-ready values: its type and ``repr``, and its numbers where it has a
    closed form (box, zonotope, ellipsoid) or is a polytope of moderate size."""
    out: dict[str, Any] = {"type": type(S).__name__, "repr": repr(S)}
    box = S.as_box()
    if box is not None:
        out.update(lo=box[0].tolist(), hi=box[1].tolist())
        return out
    for name, form in (("zonotope", S.as_zonotope()), ("ellipsoid", S.as_ellipsoid())):
        if form is not None:
            out.update(center=form[0].tolist(),
                       **({"generators": form[1].tolist()} if name == "zonotope"
                          else {"L": form[1].tolist()}))
            return out
    if isinstance(S, HPolytope) and np.size(S.A) + np.size(S.Aeq) <= MAX_DESCRIBED_NUMBERS:
        out.update(A=np.asarray(S.A).tolist(), b=np.asarray(S.b).tolist(),
                   Aeq=np.asarray(S.Aeq).tolist(), beq=np.asarray(S.beq).tolist())
    elif isinstance(S, VPolytope) and np.size(S.vertices) <= MAX_DESCRIBED_NUMBERS:
        out.update(vertices=np.asarray(S.vertices).tolist())
    return out


def _limit_scale(S: ConvexSet) -> float:
    """The largest |coordinate| of a limit set along the axes (its support in ±e_i)."""
    m = S.ambient_dim
    D = np.vstack([np.eye(m), -np.eye(m)])
    return max(float(np.abs(np.asarray(S.support(D))).max()), tolerance.TINY)


def _check_set(name: str, S: Any) -> ConvexSet:
    # the dimension is checked against the robot's when the condition is evaluated
    if not isinstance(S, ConvexSet):
        raise InvalidInputError(
            f"{name} must be a polycdpr set (HPolytope, VPolytope, Zonotope, Box, ...), "
            f"got {type(S).__name__}"
        )
    return S


def _check_tol(tol: Any) -> float | None:
    if tol is not None:
        tolerance.rtol(tol)  # refuses a bad tolerance here, not in the first chunk
    return tol


# --------------------------------------------------------------------------------------
# Fused kernels: when they apply, and how their answer is completed by the numpy path
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _KernelPoses:
    """A chunk of poses as the kernels read them (checked as the robot checks them,
    except per-pose rotations: ``rotation_tol`` is then the tolerance the kernel
    checks them with)."""

    robot: CableRobot
    P: Array
    orientation: Any  # None, an angle, angles (N,), a rotation (3, 3) or rotations (N, 3, 3)
    batched: bool
    min_length: float
    rotation_tol: float | None = None

    def rows(self, k: NDArray[np.intp]) -> tuple[Array, Any]:
        """The positions and orientation of the poses ``k``."""
        return self.P[k], (self.orientation[k] if self.batched else self.orientation)


def _min_length(robot: CableRobot) -> float:
    """The length at or below which the robot raises ZeroLengthCableError."""
    a = np.asarray(robot.exit_points)
    b = np.asarray(robot.attachment_points)
    scale = float(max(np.abs(a).max(), np.abs(b).max(), tolerance.TINY))
    return float(tolerance.threshold(tolerance.rtol(), scale))


def _kernel_poses(robot: Any, positions: Any, orientation: Any,
                  min_length: float | None = None) -> _KernelPoses | None:
    """The poses for a kernel, or None when the kernel does not apply: a robot that
    is not a :class:`CableRobot` (its model may differ), or an orientation the
    robot would refuse (the numpy path then raises its own error).  A non-finite
    position is left to the kernel, which flags its pose (the numpy path then
    raises there)."""
    if type(robot) is not CableRobot:
        return None
    try:
        P = np.asarray(positions, dtype=np.float64)
        kind = robot.pattern.orientation
        if P.ndim != 2 or P.shape[0] < max(KERNEL_MIN_POSES, 1) or P.shape[1] != robot.dp:
            return None
        N = P.shape[0]
        orient: Any = None
        batched = False
        rot_tol: float | None = None
        if orientation is not None:
            if kind == "none":
                return None
            if kind == "angle":
                orient = np.asarray(orientation, dtype=np.float64)
                batched = orient.ndim == 1
                if orient.ndim > 1 or (batched and orient.shape[0] != N) \
                        or not np.isfinite(orient).all():
                    return None
            else:
                # one matrix is checked here; a batch by the kernel, which reads every
                # entry anyway and flags a pose whose matrix fails for the numpy path
                # (which raises the robot model's error there)
                R, single = as_rotation_matrices(orientation, "orientation",
                                                 check=np.ndim(orientation) == 2)
                batched = not single
                if batched and R.shape[0] != N:
                    return None
                orient = R[0] if single else R
                if batched:
                    rot_tol = 0.5 * rotation_tolerance()
    except (PolycdprError, TypeError, ValueError):
        return None
    if min_length is None:
        min_length = _min_length(robot)
    return _KernelPoses(robot, P, orient, batched, min_length, rot_tol)


def _fits(a: Any, shape: tuple[int, ...], dtype: Any, contiguous: bool = True) -> Any:
    """``a`` when it is a writeable array of that shape and dtype (and contiguous, if
    asked), else None."""
    if isinstance(a, np.ndarray) and a.shape == shape and a.dtype == dtype \
            and (a.flags.c_contiguous or not contiguous) and a.flags.writeable:
        return a
    return None


#: the most poses the numpy path completes at once (its memory is O(rows · m · n))
NUMPY_ROWS: int = 65536


def _numpy_rows(numpy_path: Any, k: NDArray[np.intp]) -> Any:
    """``numpy_path(k)`` in pieces of :data:`NUMPY_ROWS` rows, joined."""
    if k.size <= NUMPY_ROWS:
        return numpy_path(k)
    parts = [numpy_path(k[s:s + NUMPY_ROWS]) for s in range(0, k.size, NUMPY_ROWS)]
    viol = None if any(p.violations is None for p in parts) or len(
        {np.shape(p.violations)[1:] for p in parts}) != 1 \
        else np.concatenate([p.violations for p in parts])
    names = set.intersection(*(set(getattr(p, "metrics", {})) for p in parts))
    metrics = {name: np.concatenate([np.asarray(p.metrics[name]) for p in parts])
               for name in names}
    return ConditionResult(np.concatenate([p.feasible for p in parts]),
                           np.concatenate([p.margin for p in parts]), viol, parts[0].method,
                           metrics=metrics)


def _complete(
    margin: Array, feasible: NDArray[np.bool_], fallback: NDArray[np.bool_], width: int,
    method: str, numpy_path: Any, violations: NDArray[np.bool_] | None = None,
) -> tuple[ConditionResult, NDArray[np.intp]] | None:
    """The kernel's answer completed by ``numpy_path(rows)``, and the rows it took
    from there (the flagged poses).

    The numpy path decides the poses the kernel flagged (verdict, margin, metrics)
    and, unless the kernel gave its per-constraint mask ``violations``, gives the
    violations of those it found infeasible; there the kernel's margin is kept, so
    that a pose's margin does not depend on the poses evaluated beside it (batched BLAS rounds a
    row by its place in the batch).  None when the numpy path raises there (the
    caller then runs it on the whole chunk, which raises the error it always did,
    naming the chunk's pose) or contradicts a verdict of the kernel.
    """
    N = margin.shape[0]
    if violations is None:
        violations = np.zeros((N, width), dtype=bool)
        k = np.flatnonzero(fallback | ~feasible)
    else:
        violations[fallback] = False
        k = np.flatnonzero(fallback)
    if not k.size:
        return ConditionResult(feasible, margin, violations, method), k
    try:
        sub = _numpy_rows(numpy_path, k)
    except PolycdprError:
        return None
    if sub.violations is None or sub.violations.shape != (k.size, width):
        return None  # not the mask this width promised: the numpy path's answer alone
    flagged = fallback[k]
    if sub.feasible[~flagged].any():
        return None  # the kernel's verdict is not the numpy path's: trust neither piece
    f = k[flagged]
    margin[f] = sub.margin[flagged]
    feasible[f] = sub.feasible[flagged]
    violations[k] = sub.violations
    metrics = {name: np.asarray(v)[flagged] for name, v in getattr(sub, "metrics", {}).items()}
    return ConditionResult(feasible, margin, violations, sub.method or method,
                           metrics=metrics), f


#: the kernel plans of the last conditions evaluated, by ``id(condition)``: the
#: chunks of a sweep share one
_PLANS: dict[int, tuple[Any, Any, Any]] = {}
_MAX_PLANS = 8


@dataclass(frozen=True)
class _TwistPlan:
    """What the twist kernel takes besides the poses (see ``TwistCondition._kernel_plan``)."""

    c: Array  # the RTS centre
    kw: dict[str, Any]  # the sets' normal forms as keyword arguments of twist_margins
    rt: float
    width: int  # constraints of the violations mask
    mask: bool  # the kernel gives the per-cable mask (the hot path)
    min_length: float


@dataclass(frozen=True)
class TwistCondition:
    """Twist feasibility: the RTS is producible within the ACVS (seed paper, eq. (7)).

    Build it with :func:`twist_condition`.  ``evaluate`` returns the margin in m/s,
    ``metrics["mrcv"]`` (k, m), the maximum required cable velocity of each cable, and
    with ``capacity=True`` ``metrics["capacity"]`` (k,), the twist capacity.
    """

    rts: ConvexSet
    acvs: ConvexSet | None = None
    method: str = "cable-space"
    tol: float | None = None
    mrcv: bool = True
    name: str = "twist"
    units: str = "m/s"
    use_kernels: bool = True
    capacity: bool = False

    @property
    def metric_names(self) -> tuple[str, ...]:
        return (("mrcv",) if self.mrcv else ()) + (("capacity",) if self.capacity else ())

    @property
    def constraint(self) -> str:
        return "cable" if self.acvs is None or self.acvs.as_box() is not None else "ACVS row"

    def limits(self, robot: Robot) -> ConvexSet:
        """The ACVS: the one given, or the box of ``robot.velocity_limits``."""
        return limits_box(robot, "velocity_limits", "acvs") if self.acvs is None else self.acvs

    #: ``evaluate`` takes ``out=``: a sweep's arrays to write the results into
    writes_in_place: ClassVar[bool] = True

    def evaluate(self, robot: Robot, positions: Array, orientation: Any,
                 out: Mapping[str, NDArray[Any]] | None = None) -> ConditionResult:
        """Twist feasibility at the poses.

        ``out`` (optional): arrays ``"feasible"`` (k,), ``"margin"`` (k,) and, when
        their shapes fit, ``"mrcv"`` (k, m) and ``"violations"`` (k, m) the fused
        kernel writes its results into (a sweep's own, so that a chunk is not
        copied); the result's arrays are then those (the numpy path ignores it).

        Algorithm
        ---------
        The support-function closed form of :func:`polycdpr.twist.twist_feasible`
        (seed paper, eq. (7); the chosen backend) and the MRCV of
        :func:`polycdpr.twist.max_required_cable_velocity` (support function of the
        RTS in the directions of the Jacobian rows; seed paper, Fig. 4).  The fused
        kernel :func:`polycdpr.feasibility._kernels.twist_margins` computes both with
        each Jacobian row built inline when it applies (see the module docstring);
        otherwise, and for the poses it flags or finds infeasible, the batched
        Jacobians ``robot.jacobian`` (k, m, n) and the public calls.
        """
        acvs = self.limits(robot)
        # the capacity needs the Jacobians, which the kernel never forms
        if self.use_kernels and USE_KERNELS and self.method == "cable-space" \
                and not self.capacity:
            res = self._by_kernel(robot, positions, orientation, acvs, out)
            if res is not None:
                return res
        return self._by_numpy(robot, positions, orientation, acvs)

    def _by_numpy(self, robot: Any, positions: Any, orientation: Any,
                  acvs: ConvexSet) -> ConditionResult:
        J = np.asarray(robot.jacobian(positions, orientation), dtype=np.float64)
        if J.ndim == 2:
            J = J[None]
        metrics: dict[str, Array] = {}
        if self.mrcv and self.method == "cable-space":
            both, metrics["mrcv"] = _twist.feasibility_and_mrcv(J, self.rts, acvs, tol=self.tol)
            res = as_batch(both)
        else:
            res = as_batch(_twist.twist_feasible(J, self.rts, acvs, method=self.method,
                                                        tol=self.tol))
            if self.mrcv:
                metrics["mrcv"] = _twist.max_required_cable_velocity(J, self.rts)
        if self.capacity:
            metrics["capacity"] = np.asarray(_twist.twist_capacity(J, self.rts, acvs),
                                             dtype=np.float64)
        return ConditionResult(res.feasible, res.margin, res.violations, res.method,
                               metrics=metrics)

    def kernel_applies(self, robot: Robot) -> bool:
        """Whether ``evaluate`` runs the fused kernel for this robot (given poses it
        takes): a sweep then gives it large chunks, which it writes in place."""
        if not (self.use_kernels and USE_KERNELS and self.method == "cable-space"
                and not self.capacity):
            return False
        try:
            acvs = self.limits(robot)
        except PolycdprError:
            return False
        return self._kernel_plan(robot, acvs) is not None

    def _kernel_plan(self, robot: Robot, acvs: ConvexSet) -> _TwistPlan | None:
        """The kernel's arguments for this robot and ACVS (the sets' normal forms),
        or None when no kernel applies; kept for the chunks of a sweep."""
        # a condition and a robot are immutable, and so is the ACVS taken from the
        # robot: the pair is the key (by identity; the entry holds both alive)
        hit = _PLANS.get(id(self))
        if hit is not None and hit[0] is self and hit[1] is robot:
            return hit[2]
        plan = self._make_plan(robot, acvs)
        if len(_PLANS) >= _MAX_PLANS:
            _PLANS.pop(next(iter(_PLANS)), None)
        _PLANS[id(self)] = (self, robot, plan)  # one assignment: safe for threads
        return plan

    def _make_plan(self, robot: Robot, acvs: ConvexSet) -> _TwistPlan | None:
        if type(robot) is not CableRobot:
            return None
        from polycdpr.feasibility import _kernels  # numba compiles on first use only

        kw: dict[str, Any] = {}
        try:
            req = required_form("rts", self.rts, robot.n, "the twist (columns of J)")
            lim = limit_form("acvs", acvs, robot.m, "the cable velocity (rows of J)")
            rt = tolerance.rtol(self.tol)
            if lim.box is not None:
                kw["acvs_box"] = lim.box
            elif isinstance(acvs, HPolytope):
                kw["acvs_rows"] = (lim.C, lim.d)
            else:
                return None
            width = lim.n_constraints
        except PolycdprError:
            return None
        hot = False
        if isinstance(req, BoxForm):
            kw["rts_half_widths"] = req.h
            hot = True
        elif type(req) is ZonotopeForm:
            kw["rts_generators"] = req.G
        elif type(req) is EllipsoidForm:
            kw["rts_ellipsoids"] = list(req.Ls)
            hot = _kernels.coordinate_ellipsoids(req.Ls, robot.n) is not None
        else:
            return None
        # the hot path (box ACVS) gives the per-cable mask itself
        return _TwistPlan(np.asarray(req.c, dtype=np.float64), kw, rt, width,
                          hot and lim.box is not None, _min_length(robot))

    def _by_kernel(self, robot: Robot, positions: Any, orientation: Any, acvs: ConvexSet,
                   out: Mapping[str, NDArray[Any]] | None = None) -> ConditionResult | None:
        """The fused kernel's answer, or None where it does not apply."""
        plan = self._kernel_plan(robot, acvs)
        if plan is None:
            return None
        poses = _kernel_poses(robot, positions, orientation, plan.min_length)
        if poses is None:
            return None
        from polycdpr.feasibility import _kernels  # numba compiles on first use only

        N, m = poses.P.shape[0], int(robot.m)
        sink = dict(out or {})
        ends = (_fits(sink.get("margin"), (N,), np.float64),
                _fits(sink.get("feasible"), (N,), np.bool_), np.empty(N, dtype=bool))
        viol = None
        if plan.mask:
            # the kernel writes (N, m) results cable-major (in place into the
            # sweep's arrays, which are laid out so)
            viol = _fits(sink.get("violations"), (N, m), np.bool_, contiguous=False)
            viol = np.empty((m, N), dtype=bool).T if viol is None else viol
        mrcv_out = _fits(sink.get("mrcv"), (N, m), np.float64, contiguous=False) \
            if self.mrcv else None
        margin, feasible, mrcv, fallback = _kernels.twist_margins(
            robot.exit_points, robot.attachment_points, robot.motion_pattern, poses.P,
            poses.orientation, plan.c, rt=plan.rt, min_length=plan.min_length,
            rotation_tol=poses.rotation_tol,
            want_mrcv=self.mrcv, violations_out=viol, mrcv_out=mrcv_out,
            out=None if ends[0] is None or ends[1] is None else ends,
            **plan.kw)
        done = _complete(margin, feasible, fallback, plan.width, "cable-space",
                         lambda k: self._by_numpy(robot, *poses.rows(k), acvs), viol)
        if done is None:
            return None
        res, k = done
        metrics: dict[str, Array] = {}
        if self.mrcv:
            assert mrcv is not None
            if k.size:
                mrcv[k] = res.metrics["mrcv"]
            metrics["mrcv"] = mrcv
        return ConditionResult(res.feasible, res.margin, res.violations, res.method,
                               metrics=metrics)

    def margin_scale(self, robot: Robot) -> float:
        return _limit_scale(self.limits(robot))

    def describe(self, robot: Robot) -> dict[str, Any]:
        acvs = self.limits(robot)
        return {"name": self.name, "kind": "twist", "method": self.method, "mrcv": self.mrcv,
                "capacity": self.capacity, "units": self.units, "constraint": self.constraint,
                "tol": self.tol,
                "rts": describe_set(self.rts), "acvs": describe_set(acvs),
                "acvs_from": "robot.velocity_limits" if self.acvs is None else "argument"}


@dataclass(frozen=True)
class WrenchCondition:
    """Wrench feasibility: the RWS (plus external wrenches) is balanced by tensions in
    the tension set.  Build it with :func:`wrench_condition`.

    An external wrench per pose (N, n) is matched to the poses of a sweep by
    :meth:`for_rows`, which a sweep calls with each chunk's rows.
    """

    rws: ConvexSet
    tensions: ConvexSet | None = None
    gravity: bool = False
    external_wrench: Array | None = None
    method: str = "wrench-space"
    tol: float | None = None
    name: str = "wrench"
    metric_names: tuple[str, ...] = ()
    constraint: str = "facet"
    use_kernels: bool = True

    @property
    def units(self) -> str:
        return {"wrench-space": "N and N·m (capacity margin)",
                "tension-space": "N (tension margin)"}.get(self.method, "backend-defined")

    def __repr__(self) -> str:
        we = self.external_wrench
        ext = "None" if we is None else (
            f"per pose {we.shape}" if we.ndim == 2 else np.array2string(we, precision=4))
        return (f"WrenchCondition(rws={self.rws!r}, tensions={self.tensions!r}, "
                f"gravity={self.gravity}, external_wrench={ext}, method={self.method!r}, "
                f"tol={self.tol!r}, name={self.name!r})")

    @property
    def n_poses(self) -> int | None:
        """The number of poses of a per-pose external wrench, else None."""
        we = self.external_wrench
        return None if we is None or we.ndim == 1 else int(we.shape[0])

    def for_rows(self, rows: slice) -> WrenchCondition:
        """The condition for the poses ``rows`` of a sweep (slices a per-pose
        external wrench; the condition itself otherwise)."""
        if self.n_poses is None:
            return self
        assert self.external_wrench is not None
        return WrenchCondition(self.rws, self.tensions, self.gravity, self.external_wrench[rows],
                               self.method, self.tol, self.name, use_kernels=self.use_kernels)

    def limits(self, robot: Robot) -> ConvexSet:
        """The tension set: the one given, or the box of ``robot.tension_limits``."""
        if self.tensions is None:
            return limits_box(robot, "tension_limits", "tensions")
        return self.tensions

    def _check_robot(self, robot: Robot) -> None:
        n = int(robot.n)
        we = self.external_wrench
        if we is not None and we.shape[-1] != n:
            raise InvalidInputError(
                f"external_wrench must have shape ({n},) or (N, {n}), got {we.shape}"
            )
        if self.gravity and getattr(robot, "mass", None) is None:
            raise InvalidInputError(
                f"gravity=True but robot {getattr(robot, 'name', '')!r} has no mass"
            )

    def evaluate(self, robot: Robot, positions: Array, orientation: Any) -> BatchFeasibility:
        """Wrench feasibility at the poses.

        Algorithm
        ---------
        The external wrench (the given one plus ``robot.gravity_wrench`` when
        ``gravity``), then :func:`polycdpr.wrench.wrench_feasible` on the batched
        wrench matrices ``robot.wrench_matrix`` (k, n, m); its wrench-space backend
        is the hyperplane-shifting closed form batched over poses and facets
        (Gouttefarde and Krut 2010; Bouchard et al. 2010).  The fused kernel
        :func:`polycdpr.feasibility._kernels_wrench.wrench_margins` computes the same
        capacity margin with each wrench column built inline when it applies (see
        the module docstring), with the per-facet violations mask; the numpy path
        decides the poses it flags.
        """
        self._check_robot(robot)
        tensions = self.limits(robot)
        if self.use_kernels and USE_KERNELS and self.method == "wrench-space":
            res = self._by_kernel(robot, positions, orientation, tensions)
            if res is not None:
                return res
        positions = np.asarray(positions, dtype=np.float64)
        k = positions.shape[0] if positions.ndim == 2 else 1
        W = np.asarray(robot.wrench_matrix(positions, orientation), dtype=np.float64)
        return self._by_numpy(W, tensions, self._external(robot, positions, orientation, k))

    def _external(self, robot: Any, positions: Array, orientation: Any, k: int) -> Array | None:
        we: Array | None = None
        if self.external_wrench is not None:
            we = np.broadcast_to(self.external_wrench, (k, int(robot.n)))
        if self.gravity:
            g = np.asarray(robot.gravity_wrench(positions, orientation), dtype=np.float64)
            we = g if we is None else we + g
        return we

    def _by_numpy(self, W: Array, tensions: ConvexSet, we: Array | None) -> BatchFeasibility:
        return as_batch(_wrench.wrench_feasible(
            W, self.rws, tensions, method=self.method, tol=self.tol, external_wrench=we))

    def _by_kernel(self, robot: Robot, positions: Any, orientation: Any,
                   tensions: ConvexSet) -> BatchFeasibility | None:
        """The fused kernel's answer, or None where it does not apply."""
        poses = _kernel_poses(robot, positions, orientation)
        if poses is None:
            return None
        from polycdpr.feasibility import _kernels_wrench  # numba compiles on first use only

        n, m = int(robot.n), int(robot.m)
        try:
            req = required_form("rws", self.rws, n, "the wrench (rows of W)")
            ten = limit_form("tensions", tensions, m, "the tension vector (columns of W)",
                             bounded=True)
            rt = tolerance.rtol(self.tol)
            if ten.box is None or not isinstance(req, ZonotopeForm):
                return None
            lo, hi = ten.box
            # the generators of the AWS are the cables whose tension can vary
            subsets, _, _ = _kernels_wrench.facet_plan(n, int(np.count_nonzero(hi > lo)))
        except PolycdprError:
            return None
        N = poses.P.shape[0]
        width = 2 * subsets.shape[0] + 1
        we = self._external(robot, poses.P, poses.orientation, N)
        viol = np.empty((N, width), dtype=bool)
        margin, feasible, _, fallback = _kernels_wrench.wrench_margins(
            robot.exit_points, robot.attachment_points, robot.motion_pattern, poses.P,
            poses.orientation, (lo, hi), req.c, req.G, rws_box=isinstance(req, BoxForm),
            rws_size=req.size(), external_wrench=we, rt=rt, min_length=poses.min_length,
            rotation_tol=poses.rotation_tol,
            violations_out=viol)

        def numpy_rows(k: NDArray[np.intp]) -> BatchFeasibility:
            W = robot.wrench_matrix(*poses.rows(k))
            return self._by_numpy(W, tensions, None if we is None else we[k])

        done = _complete(margin, feasible, fallback, width, "wrench-space", numpy_rows, viol)
        if done is None:
            return None
        res = done[0]
        return BatchFeasibility(res.feasible, res.margin, res.violations, res.method)

    def margin_scale(self, robot: Robot) -> float:
        return _limit_scale(self.limits(robot))

    def describe(self, robot: Robot) -> dict[str, Any]:
        we = self.external_wrench
        return {"name": self.name, "kind": "wrench", "method": self.method,
                "units": self.units, "constraint": self.constraint, "tol": self.tol,
                "rws": describe_set(self.rws), "tensions": describe_set(self.limits(robot)),
                "tensions_from": "robot.tension_limits" if self.tensions is None else "argument",
                "gravity": self.gravity,
                "mass": getattr(robot, "mass", None) if self.gravity else None,
                "external_wrench": None if we is None else
                (we.tolist() if we.ndim == 1 else f"per pose ({we.shape[0]}, {we.shape[1]})")}


def twist_condition(
    rts: ConvexSet, acvs: ConvexSet | None = None, method: str = "cable-space",
    tol: float | None = None, *, mrcv: bool = True, use_kernels: bool = True,
    capacity: bool = False,
) -> TwistCondition:
    """The twist feasibility condition: the RTS can be produced within the ACVS.

    Parameters
    ----------
    rts : ConvexSet in R^n
        The required twist set.
    acvs : ConvexSet in R^m, optional
        The available cable velocity set; None: the box of the robot's
        ``velocity_limits`` (taken when the condition is evaluated).
    method : str
        A twist backend (:data:`polycdpr.twist.BACKENDS`).
    tol : float, optional
        Relative tolerance (:mod:`polycdpr.tolerance`).
    mrcv : bool
        Also give the maximum required cable velocity of each cable (``metrics["mrcv"]``
        (N, m)); False saves a pass over the Jacobians when only verdicts and margins
        are wanted.
    use_kernels : bool
        Evaluate with the fused numba kernel where it applies (the default; the same
        verdicts and violations as the numpy path, margins and MRCVs to 1e-12 of the
        pose's scale).  False: the numpy path alone.
    capacity : bool
        Also give the twist capacity, the largest scale ``s`` with ``s·RTS`` feasible
        (``metrics["capacity"]`` (N,), :func:`polycdpr.twist.twist_capacity`; ``inf``
        where no cable limit sees the RTS, ``-inf`` where no scale is feasible); needs
        a polyhedral ACVS, and takes the numpy path (the kernel does not form the
        Jacobians).

    Returns
    -------
    TwistCondition

    Algorithm
    ---------
    :func:`polycdpr.twist.twist_feasible` on the batched Jacobians of each chunk (seed
    paper, eqs. (7) and (14)), the MRCV of :func:`polycdpr.twist.max_required_cable_velocity`
    and the capacity of :func:`polycdpr.twist.twist_capacity` (ratios of the ACVS bounds
    to the support values of the RTS along the rows).

    Examples
    --------
    >>> from polycdpr import load_robot, workspace
    >>> from polycdpr.sets import Box
    >>> tc = workspace.twist_condition(Box([-0.5, -0.5], [0.5, 0.5]))
    >>> res = tc.evaluate(load_robot("paper-planar"), [[1.75, 1.25]], None)
    >>> bool(res.feasible[0]), res.metrics["mrcv"].shape
    (True, (1, 3))
    """
    _twist.BACKENDS.get(method)
    _check_set("rts", rts)
    if acvs is not None:
        _check_set("acvs", acvs)
    return TwistCondition(rts, acvs, method, _check_tol(tol), check_flag("mrcv", mrcv),
                          use_kernels=check_flag("use_kernels", use_kernels),
                          capacity=check_flag("capacity", capacity))


def wrench_condition(
    rws: ConvexSet, tensions: ConvexSet | None = None, gravity: bool = False,
    external_wrench: ArrayLike | None = None, method: str = "wrench-space",
    tol: float | None = None, *, use_kernels: bool = True,
) -> WrenchCondition:
    """The wrench feasibility condition: every required wrench is balanced by tensions.

    Parameters
    ----------
    rws : ConvexSet in R^n
        The required wrench set (sign convention of :mod:`polycdpr.wrench`: the
        cables produce ``-(w + w_e)``).
    tensions : ConvexSet in R^m, optional
        The tension set; None: the box of the robot's ``tension_limits``.
    gravity : bool
        Add the platform's weight ``robot.gravity_wrench(pose)`` to the external wrench.
    external_wrench : array (n,) or (N, n), optional
        A constant external wrench, or one per pose of the sweep.
    method : str
        A wrench backend (:data:`polycdpr.wrench.BACKENDS`).
    tol : float, optional
    use_kernels : bool
        Evaluate with the fused numba kernel where it applies (the default; the same
        verdicts and violations as the numpy path, margins to 1e-12 of the pose's
        scale).  False: the numpy path alone.

    Returns
    -------
    WrenchCondition

    Algorithm
    ---------
    :func:`polycdpr.wrench.wrench_feasible` on the batched wrench matrices of each
    chunk (hyperplane shifting, Gouttefarde and Krut 2010, for ``"wrench-space"``).

    Examples
    --------
    >>> from polycdpr import load_robot, workspace
    >>> from polycdpr.sets import Box
    >>> wc = workspace.wrench_condition(Box([0.0] * 6, [0.0] * 6), gravity=True)
    >>> bool(wc.evaluate(load_robot("cogiro"), [[0.0, 0.0, 2.0]], None).feasible[0])
    True
    """
    _wrench.BACKENDS.get(method)
    _check_set("rws", rws)
    if tensions is not None:
        _check_set("tensions", tensions)
    we = None if external_wrench is None else as_finite("external_wrench", external_wrench)
    if we is not None and we.ndim not in (1, 2):
        raise InvalidInputError(
            f"external_wrench must have shape (n,) or (N, n), got {we.shape}"
        )
    return WrenchCondition(rws, tensions, check_flag("gravity", gravity), we, method,
                           _check_tol(tol), use_kernels=check_flag("use_kernels", use_kernels))
