"""Adversarial review of the specialised twist kernel and its cable-major results.

Oracles: the numpy path (``use_kernels=False``: ``robot.jacobian`` and the public
:mod:`polycdpr.twist` closed forms) for verdicts, margins, MRCVs and violation masks;
for the layout of :class:`polycdpr.feasibility._kernel_arrays._CableMajor`, the plain
(N, m) array the kernel's flat writes stand for.  Margins and MRCVs agree to 1e-12 of
the pose's scale (two correct float64 evaluations of one closed form differ by
rounding only), verdicts and masks exactly.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from polycdpr import tolerance, twist, workspace
from polycdpr.errors import InvalidInputError, NumericalError, ZeroLengthCableError
from polycdpr.feasibility import _kernel_arrays, _kernels
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets import Ball, CartesianProduct
from polycdpr.sets.zonotope import Box
from polycdpr.workspace import conditions

AGREE = 1e-12
N = 1100  # above conditions.KERNEL_MIN_POSES


def _robot(pattern: str, m: int, unit: float, rng: np.random.Generator) -> CableRobot:
    dp = 2 if pattern in ("2T", "1R2T") else 3
    a = rng.uniform(-3.0, 3.0, (m, dp)) * unit
    b = rng.uniform(-0.3, 0.3, (m, dp)) * unit
    return CableRobot(a, b, pattern, velocity_limits=np.tile([-1.0, 1.5], (m, 1)) * unit,
                      tension_limits=np.tile([10.0, 1000.0], (m, 1)))


def _orientation(robot: CableRobot, n: int, rng: np.random.Generator, batched: bool) -> Any:
    kind = robot.pattern.orientation
    if kind == "angle":
        return rng.uniform(-0.5, 0.5, n) if batched else 0.3
    if kind == "rotation":
        if batched:
            return Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.3).as_matrix()
        return Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    return None


def _both(robot: CableRobot, P: Any, ori: Any, rts: Any, acvs: Any = None) -> tuple[Any, Any]:
    fast = workspace.twist_condition(rts, acvs).evaluate(robot, P, ori)
    slow = workspace.twist_condition(rts, acvs, use_kernels=False).evaluate(robot, P, ori)
    return fast, slow


def _agree(fast: Any, slow: Any, robot: CableRobot, acvs: Any = None) -> None:
    lim = np.abs(np.asarray(robot.velocity_limits if acvs is None else
                            np.asarray(acvs.as_box()))).max()
    scale = np.maximum(slow.metrics["mrcv"].max(axis=1), lim)
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_array_equal(fast.violations, slow.violations)
    np.testing.assert_array_less(np.abs(fast.margin - slow.margin), AGREE * scale)
    np.testing.assert_array_less(
        np.abs(fast.metrics["mrcv"] - slow.metrics["mrcv"]).max(axis=1), AGREE * scale)


def _at_median(robot: CableRobot, P: Any, ori: Any, make: Callable[[float], Any]) -> Any:
    """``make(s)`` (``s · make(1)``) at the median twist capacity of ``make(1)``, so that
    verdicts are mixed."""
    cap = np.asarray(twist.twist_capacity(robot.jacobian(P, ori), make(1.0),
                                          Box(*np.asarray(robot.velocity_limits).T)))
    return make(float(np.median(cap[np.isfinite(cap)])))


CASES = [("3R3T", 7), ("3R3T", 8), ("3R3T", 9), ("3T", 7), ("1R2T", 4), ("1R2T", 5), ("2T", 3)]


@pytest.mark.parametrize("pattern,m", CASES)
@pytest.mark.parametrize("batched", [False, True])
@pytest.mark.parametrize("unit", [1e-3, 1.0, 1e3])
def test_random_robots_offset_sets_and_units_are_the_numpy_path(
        pattern: str, m: int, batched: bool, unit: float, kernel_poses: list[int]) -> None:
    rng = np.random.default_rng(zlib.crc32(repr((pattern, m, batched, unit)).encode()))
    robot = _robot(pattern, m, unit, rng)
    P = rng.uniform(-1.0, 1.0, (N, robot.dp)) * unit
    ori = _orientation(robot, N, rng, batched)
    n = robot.n
    c = rng.uniform(-0.3, 0.3, n) * unit
    h = rng.uniform(0.1, 1.0, n) * unit
    box = _at_median(robot, P, ori, lambda s: Box(s * (c - h), s * (c + h)))
    ball = _at_median(robot, P, ori, lambda s: Ball(s * c, s * unit))
    for rts in (box, ball):
        fast, slow = _both(robot, P, ori, rts)
        assert slow.feasible.any() and not slow.feasible.all()  # a test that can fail
        _agree(fast, slow, robot)
        assert fast.violations.any() and not fast.violations.all()
    # an ACVS that excludes zero (lo > 0) and a lopsided one, the RTS offset
    lo = rng.uniform(0.01, 0.2, m) * unit
    for acvs in (Box(lo, lo + rng.uniform(0.5, 2.0, m) * unit),
                 Box(-rng.uniform(0.05, 2.0, m) * unit, rng.uniform(0.05, 2.0, m) * unit)):
        fast, slow = _both(robot, P, ori, box, acvs)
        _agree(fast, slow, robot, acvs)
    assert kernel_poses == [N] * 4


def test_bundled_robots_with_a_product_of_offset_balls(kernel_poses: list[int]) -> None:
    # the coordinate-ball hot path with a non-zero centre in both blocks
    rng = np.random.default_rng(41)
    for name in ("cogiro", "ipanema3"):
        robot = load_robot(name)
        lo, hi = np.asarray(robot.frame_bounds, dtype=float).T
        P = lo + (hi - lo) * (0.25 + 0.5 * rng.random((N, 3)))
        R = _orientation(robot, N, rng, True)
        c = rng.uniform(-0.2, 0.2, 6)
        rts = _at_median(robot, P, R, lambda s, c=c: CartesianProduct(  # type: ignore[misc]
            Ball(s * c[:3], s), Ball(s * c[3:], 0.5 * s)))
        fast, slow = _both(robot, P, R, rts)
        assert slow.feasible.any() and not slow.feasible.all()
        _agree(fast, slow, robot)
    assert kernel_poses == [N, N]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_positions_are_refused_on_both_paths(bad: float) -> None:
    robot = load_robot("cogiro")
    P = np.tile([0.1, 0.2, 2.0], (N, 1))
    P[7, 1] = bad
    for kernels in (True, False):
        tc = workspace.twist_condition(Box(-np.full(6, 0.1), np.full(6, 0.1)),
                                       use_kernels=kernels)
        with pytest.raises(InvalidInputError, match="finite"):
            workspace.sweep(robot, (P, np.eye(3)), tc)


@pytest.mark.filterwarnings("ignore::polycdpr.errors.OutsideFrameWarning")
@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
@pytest.mark.parametrize("far", [1e155, 1e300])
def test_a_cable_length_that_overflows_is_an_error_not_a_verdict(far: float) -> None:
    # |l|^2 overflows: 1/|l| = 0 gave a Jacobian row of zeros, an MRCV of 0 and
    # "feasible" with the whole limit as margin, on the numpy path and hence on the
    # poses the kernel flagged there
    robot = load_robot("cogiro")
    P = np.tile([0.1, 0.2, 2.0], (N, 1))
    P[7, 1] = far
    for kernels in (True, False):
        tc = workspace.twist_condition(Box(-np.full(6, 0.1), np.full(6, 0.1)),
                                       use_kernels=kernels)
        with pytest.raises(NumericalError, match="overflows"):
            tc.evaluate(robot, P, np.eye(3))
        with pytest.raises(NumericalError, match="overflows"):
            robot.jacobian(P[7], np.eye(3))


@pytest.mark.filterwarnings("ignore::polycdpr.errors.OutsideFrameWarning")
def test_far_but_representable_poses_still_agree(kernel_poses: list[int]) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(3)
    P = rng.uniform(-1.0, 1.0, (N, 3)) * 1e150
    fast, slow = _both(robot, P, np.eye(3), Box(-np.full(6, 0.5), np.full(6, 0.5)))
    _agree(fast, slow, robot)
    assert kernel_poses == [N]


def test_cables_at_the_zero_length_threshold_agree_with_the_numpy_path() -> None:
    # a cable of length min_length (1 + e), e a few ulps either side: the kernel flags
    # what the robot model refuses, and decides the rest as the numpy path does
    robot = load_robot("cogiro")
    ml = conditions._min_length(robot)
    a, b = np.asarray(robot.exit_points), np.asarray(robot.attachment_points)
    R = Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix()
    rng = np.random.default_rng(9)
    base = np.tile([0.1, 0.2, 2.0], (N, 1))
    rts = Box(-np.full(6, 0.1), np.full(6, 0.1))
    outcomes = set()
    for e in np.arange(-6, 7) * 2e-16:
        u = rng.normal(size=3)
        P = base.copy()
        P[5] = a[2] - R @ b[2] - u / np.linalg.norm(u) * ml * (1 + e)
        got: list[tuple[Any, ...]] = []
        for kernels in (True, False):
            try:
                res = workspace.twist_condition(rts, use_kernels=kernels).evaluate(robot, P, R)
                got.append(("verdict", bool(res.feasible[5])))
            except ZeroLengthCableError as exc:
                got.append(("zero", exc.pose, exc.cable))
        assert got[0] == got[1]
        outcomes.add(got[0][0])
    assert outcomes == {"verdict", "zero"}  # both sides of the threshold were hit


# --------------------------------------------------------------------------- _CableMajor


def _layouts(N: int, m: int, dtype: Any) -> dict[str, np.ndarray]:
    size = np.dtype(dtype).itemsize
    return {
        "C": np.zeros((N, m), dtype),
        "F": np.zeros((m, N), dtype).T,
        "F padded": np.zeros((m, N + 7), dtype).T[:N],
        "F row range": np.zeros((m, N + 50), dtype).T[25:N + 25],
        "F every other column": np.zeros((2 * m, N), dtype).T[:, ::2],
        "F columns reversed": np.zeros((m, N), dtype).T[:, ::-1],
        "F rows reversed": np.zeros((m, N), dtype).T[::-1],
        "C every other row": np.zeros((2 * N, m), dtype)[::2],
        "C both reversed": np.zeros((N, m), dtype)[::-1, ::-1],
        "odd column stride": np.lib.stride_tricks.as_strided(
            np.zeros(m * (N + 3), dtype), shape=(N, m), strides=(size, size * (N + 3))),
    }


@pytest.mark.parametrize("shape", [(1, 1), (1, 5), (6, 1), (2, 2), (37, 8)])
@pytest.mark.parametrize("dtype", [np.float64, np.bool_])
def test_cable_major_writes_mean_entry_k_i_in_every_layout(shape: tuple[int, int],
                                                            dtype: Any) -> None:
    Nn, m = shape
    rng = np.random.default_rng(Nn * 10 + m)
    want = rng.random((Nn, m)) if dtype is np.float64 else rng.random((Nn, m)) < 0.5
    fresh = _kernels._CableMajor(None, Nn, m, dtype, "mrcv_out", True)
    for name, given in [("fresh", None), *_layouts(Nn, m, dtype).items()]:
        cm = fresh if given is None else _kernels._CableMajor(given, Nn, m, dtype, "mrcv_out",
                                                              True)
        for k in range(Nn):
            for i in range(m):
                cm.flat[i * cm.stride + k] = want[k, i]
        out = cm.finish()
        np.testing.assert_array_equal(out, want, err_msg=name)
        if given is not None:
            assert out is given, name  # the caller's array, written in place or copied
    assert fresh.result.flags.f_contiguous and fresh.result.shape == (Nn, m)


@pytest.mark.parametrize("layout", ["F", "F padded", "F row range", "F every other column",
                                    "odd column stride"])
def test_kernel_writes_a_cable_major_array_in_place(layout: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(12)
    lo, hi = np.asarray(robot.workspace_bounds, dtype=float).T
    P = lo + (hi - lo) * rng.random((N, 3))
    lim = np.asarray(robot.velocity_limits)
    kw: dict[str, Any] = dict(
        rts_half_widths=np.full(6, 0.6), acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9,
        min_length=conditions._min_length(robot), want_mrcv=True)
    args = (robot.exit_points, robot.attachment_points, "3R3T", P, np.eye(3), np.full(6, .01))
    ref_v = np.zeros((N, 8), bool)
    mg0, ok0, mr0, _ = _kernels.twist_margins(*args, violations_out=ref_v, **kw)
    assert ref_v.any() and not ref_v.all() and ok0.any() and not ok0.all()
    mo = _layouts(N, 8, np.float64)[layout]
    vo = _layouts(N, 8, np.bool_)[layout]
    writes: list[Any] = []
    real = _kernels._twist_box_kernel

    def spy(*a: Any) -> Any:
        writes.append((a[-5], a[-3]))  # the flat arrays the kernel writes
        return real(*a)

    monkeypatch.setattr(_kernels, "_twist_box_kernel", spy)
    mg, _, mr, _ = _kernels.twist_margins(*args, mrcv_out=mo, violations_out=vo, **kw)
    assert mr is mo
    np.testing.assert_array_equal(mo, mr0)
    np.testing.assert_array_equal(vo, ref_v)
    np.testing.assert_array_equal(mg, mg0)
    (mflat, vflat), = writes
    assert np.shares_memory(mflat, mo) and np.shares_memory(vflat, vo)  # no copy


@pytest.mark.parametrize("bad", [
    "read-only", "broadcast", "list", "float32", "big-endian", "shape", "transposed shape",
])
def test_out_arrays_the_kernel_cannot_write_are_refused(bad: str) -> None:
    robot = load_robot("paper-planar")
    P = np.array([[1.0, 1.0], [1.5, 1.2], [2.0, 0.8]])
    lim = np.asarray(robot.velocity_limits)

    def make(dtype: Any) -> Any:
        if bad == "read-only":
            a = np.zeros((3, 3), dtype)
            a.flags.writeable = False
            return a
        if bad == "broadcast":
            return np.broadcast_to(np.zeros((3, 1), dtype), (3, 3))
        if bad == "list":
            return np.zeros((3, 3), dtype).tolist()
        if bad == "float32":
            return np.zeros((3, 3), np.float32 if dtype is np.float64 else np.uint8)
        if bad == "big-endian":
            return np.zeros((3, 3), ">f8" if dtype is np.float64 else ">i2")
        if bad == "shape":
            return np.zeros((3, 4), dtype)
        return np.zeros((3, 3), dtype)[:2]

    for name in ("mrcv_out", "violations_out"):
        kw: dict[str, Any] = {name: make(np.float64 if name == "mrcv_out" else np.bool_)}
        with pytest.raises(InvalidInputError, match=name):
            _kernels.twist_margins(robot.exit_points, robot.attachment_points, "2T", P, None,
                                   np.zeros(2), rts_half_widths=np.full(2, 0.1),
                                   acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9, min_length=1e-9,
                                   want_mrcv=True, **kw)


@pytest.mark.parametrize("strides", [(8, 8), (8, 0), (0, 8), (16, 8)])
def test_a_self_overlapping_out_array_is_refused_not_filled_with_garbage(
        strides: tuple[int, int]) -> None:
    # a writeable view whose entries share memory (as_strided): the copy into it
    # cannot hold the (N, m) result, and what it would return is not the MRCV
    robot = load_robot("cogiro")
    rng = np.random.default_rng(13)
    lo, hi = np.asarray(robot.workspace_bounds, dtype=float).T
    P = lo + (hi - lo) * rng.random((N, 3))
    lim = np.asarray(robot.velocity_limits)
    kw: dict[str, Any] = dict(
        rts_half_widths=np.full(6, 0.3), acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9,
        min_length=conditions._min_length(robot), want_mrcv=True)
    args = (robot.exit_points, robot.attachment_points, "3R3T", P, np.eye(3), np.zeros(6))
    mem = np.zeros(2 * N + 16)
    out = np.lib.stride_tricks.as_strided(mem, shape=(N, 8), strides=strides)
    assert out.flags.writeable
    with pytest.raises(InvalidInputError, match="mrcv_out"):
        _kernels.twist_margins(*args, mrcv_out=out, **kw)


def test_an_interleaved_layout_that_does_not_overlap_is_accepted() -> None:
    # entries at 3k + 2i items: no two share memory, though neither axis steps over
    # the other's extent (the read-back, not the layout, decides)
    want = np.arange(6.0).reshape(2, 3) + 1.0
    mem = np.zeros(8)
    given = np.lib.stride_tricks.as_strided(mem, shape=(2, 3), strides=(24, 16))
    cm = _kernels._CableMajor(given, 2, 3, np.float64, "mrcv_out", True)
    for k in range(2):
        for i in range(3):
            cm.flat[i * cm.stride + k] = want[k, i]
    assert cm.finish() is given
    np.testing.assert_array_equal(given, want)
    assert not _kernel_arrays._nested(given) and _kernel_arrays._nested(np.zeros((3, 2)).T[::-1])


def _short_cable_poses(robot: CableRobot, length: float, rng: np.random.Generator
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Poses with cable 3 of ``length`` and one rotation per pose."""
    a, b = np.asarray(robot.exit_points), np.asarray(robot.attachment_points)
    R = Rotation.from_rotvec(rng.normal(size=(N, 3)) * 0.3).as_matrix()
    u = rng.normal(size=(N, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return a[2] - R @ b[2] - u * length, R


@pytest.mark.parametrize("length", [1e-8, 1e-6, 1e-5])
def test_short_cables_are_flagged_where_the_kernel_cannot_certify_its_accuracy(
        length: float) -> None:
    # l = (a - p) - R b has an error of a few ulps of |a| + |p| + |b|, so a cable much
    # shorter than the coordinates has a direction known to eps·S/|l| only, and R b
    # per pose rounds differently in the kernel and in the robot model: on a pose it
    # does not flag, the kernel's MRCV and margin must still be the numpy path's to
    # ACCURACY of the scale
    robot = load_robot("cogiro")
    P, R = _short_cable_poses(robot, length, np.random.default_rng(17))
    rts = Box(-np.full(6, 0.3), np.full(6, 0.3))
    lim = np.asarray(robot.velocity_limits)
    mg, ok, mrcv, fb = _kernels.twist_margins(
        robot.exit_points, robot.attachment_points, "3R3T", P, R, np.zeros(6),
        rts_half_widths=np.full(6, 0.3), acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9,
        min_length=conditions._min_length(robot), want_mrcv=True)
    slow = workspace.twist_condition(rts, use_kernels=False).evaluate(robot, P, R)
    scale = np.maximum(slow.metrics["mrcv"].max(axis=1), np.abs(lim).max())
    good = ~fb
    assert mrcv is not None
    np.testing.assert_array_less(np.abs(mrcv - slow.metrics["mrcv"]).max(axis=1)[good],
                                 AGREE * scale[good])
    np.testing.assert_array_less(np.abs(mg - slow.margin)[good], AGREE * scale[good])
    np.testing.assert_array_equal(ok[good], slow.feasible[good])


@pytest.mark.parametrize("length", [1e-8, 1e-6, 1e-5])
def test_short_cables_in_the_wrench_kernel(length: float) -> None:
    # the wrench kernel builds W from the same inline columns: on a pose it does not
    # flag, its capacity margin is the numpy path's to ACCURACY of the pose's scale
    from polycdpr import feasibility, wrench
    from polycdpr.feasibility import _kernels_wrench, as_batch
    from polycdpr.feasibility.forms import ZonotopeForm

    robot = load_robot("cogiro")
    P, R = _short_cable_poses(robot, length, np.random.default_rng(19))
    tl = np.asarray(robot.tension_limits)
    rws = Box(-np.full(6, 20.0), np.full(6, 20.0))
    req = feasibility.required_form("rws", rws, 6, "the wrench")
    assert isinstance(req, ZonotopeForm)
    mg, ok, _, fb = _kernels_wrench.wrench_margins(
        robot.exit_points, robot.attachment_points, "3R3T", P, R, (tl[:, 0], tl[:, 1]),
        req.c, req.G, rws_box=True, rws_size=req.size(), rt=tolerance.rtol(),
        min_length=conditions._min_length(robot))
    W = robot.wrench_matrix(P, R)
    ref = as_batch(wrench.wrench_feasible(W, rws, Box(tl[:, 0], tl[:, 1]),
                                          method="wrench-space"))
    aws = (np.linalg.norm(W @ tl.mean(axis=1), axis=1)
           + (np.linalg.norm(W, axis=1) * (tl[:, 1] - tl[:, 0]) / 2).sum(axis=1))
    scale = np.maximum(aws, req.size())
    good = ~fb
    if length < 1e-4:
        assert fb.all()  # shorter than ROUNDING · max|b| / ACCURACY on every pose
    np.testing.assert_array_less(np.abs(mg - ref.margin)[good], AGREE * scale[good] + 1e-300)
    np.testing.assert_array_equal(ok[good], ref.feasible[good])
    assert _kernels.short_cable_sq(3, np.asarray(robot.attachment_points), 0.0, 1e-12) \
        > (1e-4) ** 2


def test_a_verdict_on_a_short_cable_is_the_numpy_paths() -> None:
    # the ACVS widened so that the verdict threshold falls between the two
    # evaluations' margins at the pose where they differ most: the kernel called it
    # feasible, the numpy path infeasible, and the kernel had not flagged it
    robot = load_robot("cogiro")
    P, R = _short_cable_poses(robot, 1e-8, np.random.default_rng(0))
    rts = Box(-np.full(6, 0.3), np.full(6, 0.3))
    lim = np.asarray(robot.velocity_limits)
    fast, slow = _both(robot, P, R, rts, Box(lim[:, 0], lim[:, 1]))
    k = int(np.argmax(np.abs(fast.margin - slow.margin)))
    mid = 0.5 * (fast.margin[k] + slow.margin[k])
    rt = tolerance.rtol()
    delta = (-rt * 2.0 - mid) / (1.0 + rt)  # mid + delta = -rt * (2 + delta): the threshold
    acvs = Box(lim[:, 0] - delta, lim[:, 1] + delta)
    fast, slow = _both(robot, P, R, rts, acvs)
    assert abs(slow.margin[k] + rt * (2.0 + delta)) < 1e-9  # at the threshold
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_array_equal(fast.violations, slow.violations)


def test_near_singular_and_rank_deficient_poses_are_the_numpy_path(
        kernel_poses: list[int]) -> None:
    # a point mass in (and just off) the plane of its four exit points, and a planar
    # point on (and just off) the line of its three: J of rank 2 and 1 there
    flat = CableRobot([[0, 0, 1], [2, 0, 1], [2, 2, 1], [0, 2, 1]], np.zeros((4, 3)), "3T",
                      velocity_limits=np.tile([-1.0, 1.0], (4, 1)),
                      tension_limits=np.tile([1.0, 100.0], (4, 1)))
    line = CableRobot([[0.0, 0.0], [4.0, 0.0], [8.0, 0.0]], np.zeros((3, 2)), "2T",
                      velocity_limits=np.tile([-1.0, 1.0], (3, 1)),
                      tension_limits=np.tile([1.0, 10.0], (3, 1)))
    rng = np.random.default_rng(21)
    off = rng.choice([0.0, 1e-12, -1e-9, 1e-6, 1e-3, 0.3], N)
    for robot, P in ((flat, np.column_stack([rng.uniform(0.2, 1.8, (N, 2)), 1.0 + off])),
                     (line, np.column_stack([rng.uniform(0.5, 7.5, N), off]))):
        d = robot.dp
        c = rng.uniform(-0.1, 0.1, d)
        for rts in (_at_median(robot, P, None,
                               lambda s, c=c: Box(s * (c - 1), s * (c + 1))),  # type: ignore[misc]
                    _at_median(robot, P, None,
                               lambda s, c=c: Ball(s * c, s))):  # type: ignore[misc]
            fast, slow = _both(robot, P, None, rts)
            assert slow.feasible.any() and not slow.feasible.all()
            _agree(fast, slow, robot)
    assert kernel_poses == [N] * 4


@pytest.mark.filterwarnings("ignore::polycdpr.errors.OutsideFrameWarning")
def test_a_robot_far_from_the_origin_is_not_left_to_the_numpy_path() -> None:
    # geo-referenced coordinates: (a - p) is the same arithmetic on both paths, so only
    # R b decides which cables are too short to certify, not the size of a and p
    cog = load_robot("cogiro")
    shift = np.array([3e5, -2e5, 100.0])
    far = CableRobot(np.asarray(cog.exit_points) + shift, cog.attachment_points, "3R3T",
                     velocity_limits=cog.velocity_limits, tension_limits=cog.tension_limits)
    rng = np.random.default_rng(23)
    lo, hi = np.asarray(cog.workspace_bounds, dtype=float).T
    P = lo + (hi - lo) * rng.random((N, 3)) + shift
    R = _orientation(far, N, rng, True)
    rts = _at_median(far, P, R, lambda s: Box(-np.full(6, s), np.full(6, s)))
    lim = np.asarray(far.velocity_limits)
    _, _, _, fb = _kernels.twist_margins(
        far.exit_points, far.attachment_points, "3R3T", P, R, np.zeros(6),
        rts_half_widths=np.asarray(rts.hi), acvs_box=(lim[:, 0], lim[:, 1]), rt=1e-9,
        min_length=conditions._min_length(far))
    assert fb.sum() <= N // 100
    fast, slow = _both(far, P, R, rts)
    assert slow.feasible.any() and not slow.feasible.all()
    _agree(fast, slow, far)
