"""Fused numba kernels against the numpy closed forms they replace (the oracle).

The oracle is the public numpy path only: ``twist.twist_feasible`` on
``robot.jacobian(...)``, ``twist.max_required_cable_velocity``,
``twist.feasibility_and_mrcv``, ``wrench.wrench_feasible(..., method="wrench-space")``
on ``robot.wrench_matrix(...)`` and ``wrench.capacity_margin``.  On every pose a
kernel does not flag, its margin must agree with the numpy path's to 1e-12 of
the pose's scale (the magnitude of the quantities the margin is a difference of:
two correct float64 evaluations of the same closed form differ by rounding,
~1e-16 of that scale, amplified by conditioning), and its verdict must be
identical.  The kernels' arguments are the sets' normal forms
(:func:`polycdpr.feasibility.required_form`, :func:`~polycdpr.feasibility.limit_form`).
Flagged poses must be rare on generic geometry and must include every pose the
kernel cannot decide (zero-length cables, overflow, rank-deficient wrench matrices).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from polycdpr import feasibility, tolerance, twist, wrench
from polycdpr.errors import InvalidInputError, NumericalError, ZeroLengthCableError
from polycdpr.feasibility import _kernels as K
from polycdpr.feasibility import _kernels_wrench as KW
from polycdpr.feasibility import as_batch
from polycdpr.feasibility.forms import BoxForm, ZonotopeForm
from polycdpr.robot import CableRobot, list_robots, load_robot
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.zonotope import Box, Zonotope

AGREE = 1e-12
RT = tolerance.rtol()
PATTERNS = ("2T", "1R2T", "3T", "3R3T")


# --------------------------------------------------------------------------- helpers


def _min_length(robot: CableRobot) -> float:
    # the length at or below which the robot raises ZeroLengthCableError
    scale = max(np.abs(robot.exit_points).max(), np.abs(robot.attachment_points).max(),
                tolerance.TINY)
    return float(tolerance.threshold(RT, scale))


def _random_robot(pattern: str, m: int, rng: np.random.Generator) -> CableRobot:
    dp = 2 if pattern in ("2T", "1R2T") else 3
    a = rng.uniform(-3.0, 3.0, (m, dp))
    b = rng.uniform(-0.3, 0.3, (m, dp))
    return CableRobot(
        a, b, pattern, velocity_limits=np.tile([-1.0, 1.5], (m, 1)),
        tension_limits=np.tile([10.0, 1000.0], (m, 1)),
    )


def _twist_kernel(robot: CableRobot, P: Any, orient: Any, rts: Any, acvs: Any,
                  **extra: Any) -> tuple[Any, Any, Any, Any]:
    req = feasibility.required_form("rts", rts, robot.n, "the twist")
    assert isinstance(req, (BoxForm, ZonotopeForm))
    lim = feasibility.limit_form("acvs", acvs, robot.m, "the cable velocity")
    kw: dict[str, Any] = {}
    if isinstance(req, BoxForm):
        kw["rts_half_widths"] = req.h
    else:
        kw["rts_generators"] = req.G
    if lim.box is not None:
        kw["acvs_box"] = lim.box
    else:
        kw["acvs_rows"] = (lim.C, lim.d)
    return K.twist_margins(
        robot.exit_points, robot.attachment_points, robot.motion_pattern, P, orient, req.c,
        rt=RT, min_length=_min_length(robot), want_mrcv=True, **kw, **extra,
    )


def _check_twist(robot: CableRobot, P: Any, orient: Any, rts: Any, acvs: Any,
                 mixed: bool = True) -> np.ndarray:
    """Kernel vs numpy on every unflagged pose; returns the fallback mask."""
    J = robot.jacobian(P, orient)
    ref = as_batch(twist.twist_feasible(J, rts, acvs))
    mrcv_ref = twist.max_required_cable_velocity(J, rts)
    both, mrcv_both = twist.feasibility_and_mrcv(J, rts, acvs)
    np.testing.assert_array_equal(both.feasible, ref.feasible)
    np.testing.assert_allclose(mrcv_both, mrcv_ref, rtol=1e-15, atol=0.0)
    scale = _twist_scale(J, rts, acvs, mrcv_ref)
    mg, ok, mrcv, fb = _twist_kernel(robot, P, orient, rts, acvs)
    good = ~fb
    assert fb.sum() <= max(2, fb.size // 100), "too many poses left to the numpy path"
    np.testing.assert_array_less(np.abs(mg - ref.margin)[good], AGREE * scale[good] + 1e-300)
    np.testing.assert_array_equal(ok[good], ref.feasible[good])
    assert mrcv is not None
    np.testing.assert_array_less(
        np.abs(mrcv - mrcv_ref).max(axis=1)[good], AGREE * scale[good] + 1e-300
    )
    if mixed:
        assert ref.feasible[good].any() and not ref.feasible[good].all(), "a test that can fail"
    if rts.as_box() is not None and acvs.as_box() is not None:
        # the hot path's per-cable mask is the numpy path's violations
        viol = np.empty((len(mg), robot.m), dtype=bool)
        mg2, _, _, fb2 = _twist_kernel(robot, P, orient, rts, acvs, violations_out=viol)
        assert fb2[~fb].sum() <= max(2, fb.size // 100)
        np.testing.assert_array_equal(mg2, mg)
        assert ref.violations is not None
        np.testing.assert_array_equal(viol[~fb2], ref.violations[~fb2])
    return fb


def _twist_scale(J: np.ndarray, rts: Any, acvs: Any, mrcv: np.ndarray) -> np.ndarray:
    """The magnitude of what a pose's twist margin compares (N,): the largest
    required cable velocity along a limit row, and the largest limit."""
    box = acvs.as_box()
    if box is not None:
        big = mrcv.max(axis=1)
        dmax = float(np.abs(np.asarray(box)).max())
    else:
        A = np.asarray(acvs.A, dtype=float)
        b = np.asarray(acvs.b, dtype=float)
        nrm = np.linalg.norm(A, axis=1)
        C = A / nrm[:, None]
        D = np.matmul(C, J)  # (N, R, n): each row's direction in twist space
        big = np.abs(rts.support(D.reshape(-1, J.shape[2]))).reshape(D.shape[:2]).max(axis=1)
        dmax = float(np.abs(b / nrm).max())
    return np.maximum(big, max(dmax, tolerance.TINY))


def _scaled_rts(robot: CableRobot, P: Any, orient: Any, rts: Any, acvs: Any) -> Any:
    """``rts`` scaled so that about half the poses are feasible."""
    cap = twist.twist_capacity(robot.jacobian(P, orient), rts, acvs)
    assert isinstance(cap, np.ndarray)
    s = float(np.median(cap[np.isfinite(cap)]))
    if isinstance(rts, Box):
        return Box(np.asarray(rts.lo) * s, np.asarray(rts.hi) * s)
    return Zonotope(np.asarray(rts.center) * s, np.asarray(rts.generators) * s)


def _acvs_polytope(m: int, rng: np.random.Generator) -> HPolytope:
    """A box of cable velocities cut by random coupling rows (contains 0)."""
    rows = rng.normal(size=(3, m))
    A = np.vstack([np.eye(m), -np.eye(m), rows])
    b = np.concatenate([np.full(m, 1.5), np.full(m, 1.0), 1.2 * np.abs(rows).sum(axis=1) / 2])
    return HPolytope(A, b)


def _rts_sets(n: int, rng: np.random.Generator) -> list[Any]:
    h = rng.uniform(0.2, 1.0, n)
    c = rng.uniform(-0.1, 0.1, n)
    return [Box(-h, h), Box(c - h, c + h), Zonotope(c, rng.normal(size=(n, n + 2)) * 0.3)]


# --------------------------------------------------------------------------- twist


@pytest.mark.parametrize("name", list_robots())
@pytest.mark.parametrize("batched", [False, True])
def test_twist_kernel_matches_numpy_on_bundled_robots(name: str, batched: bool,
                                                      random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(1)
    P, orient = random_poses(robot, 400, rng, batched)
    lim = np.asarray(robot.velocity_limits)
    for acvs in (Box(lim[:, 0], lim[:, 1]), _acvs_polytope(robot.m, rng)):
        for rts in _rts_sets(robot.n, rng):
            rts = _scaled_rts(robot, P, orient, rts, acvs)
            _check_twist(robot, P, orient, rts, acvs)


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("seed", range(3))
def test_twist_kernel_matches_numpy_on_random_robots(pattern: str, seed: int,
                                                     random_poses: Callable[..., Any]) -> None:
    rng = np.random.default_rng(100 + seed)
    robot = _random_robot(pattern, int(rng.integers(robot_min(pattern), 9)), rng)
    P, orient = random_poses(robot, 300, rng, batched=True)
    P *= 0.5  # inside the frame
    lim = np.asarray(robot.velocity_limits)
    for acvs in (Box(lim[:, 0], lim[:, 1]), _acvs_polytope(robot.m, rng)):
        for rts in _rts_sets(robot.n, rng):
            _check_twist(robot, P, orient, _scaled_rts(robot, P, orient, rts, acvs), acvs)


def robot_min(pattern: str) -> int:
    return {"2T": 3, "1R2T": 4, "3T": 4, "3R3T": 7}[pattern]


def test_twist_kernel_on_a_face_of_the_frame_and_collinear_cables() -> None:
    # CoGiRo's platform in the plane of its exit points (every cable nearly
    # horizontal), and a planar robot whose cables are collinear at the pose
    robot = load_robot("cogiro")
    a = np.asarray(robot.exit_points)
    P = np.column_stack(
        [np.linspace(-5, 5, 50), np.linspace(-3, 3, 50), np.full(50, a[:, 2].mean())]
    )
    lim = np.asarray(robot.velocity_limits)
    acvs = Box(lim[:, 0], lim[:, 1])
    rts = _scaled_rts(robot, P, None, Box(-np.ones(6), np.ones(6)), acvs)
    _check_twist(robot, P, None, rts, acvs)
    line = CableRobot([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]], np.zeros((3, 2)), "2T",
                      velocity_limits=np.tile([-1.0, 1.0], (3, 1)))
    P2 = np.column_stack([np.linspace(0.5, 3.5, 40), np.zeros(40)])
    fb = _check_twist(line, P2, None, Box(-np.ones(2), np.ones(2)),
                      Box(-np.ones(3), np.ones(3)), mixed=False)
    assert not fb.any()


def test_twist_kernel_agrees_or_flags_at_the_threshold(random_poses: Callable[..., Any]) -> None:
    # an RTS scaled to the twist capacity of pose 0: its margin there is 0 up to
    # rounding, where only an exact verdict or a flag is acceptable
    robot = load_robot("cogiro")
    rng = np.random.default_rng(5)
    P, orient = random_poses(robot, 64, rng, batched=True)
    lim = np.asarray(robot.velocity_limits)
    acvs = Box(lim[:, 0], lim[:, 1])
    base = Box(-np.ones(6), np.ones(6))
    for k in range(8):
        s = float(twist.twist_capacity(robot.jacobian(P[k], orient[k]), base, acvs))
        rts = Box(-np.full(6, s), np.full(6, s))
        J = robot.jacobian(P, orient)
        ref = as_batch(twist.twist_feasible(J, rts, acvs))
        _, ok, _, fb = _twist_kernel(robot, P, orient, rts, acvs)
        assert abs(ref.margin[k]) <= 1e-12 * lim.max()
        assert fb[k] or ok[k] == ref.feasible[k]
        np.testing.assert_array_equal(ok[~fb], ref.feasible[~fb])


def test_twist_kernel_flags_zero_length_cables_and_overflow() -> None:
    robot = load_robot("paper-planar")
    a = np.asarray(robot.exit_points)
    b = np.asarray(robot.attachment_points)
    P = np.vstack([[0.1, 0.1], a[1] - b[1], [0.2, 0.0]])
    lim = np.asarray(robot.velocity_limits)
    acvs = Box(lim[:, 0], lim[:, 1])
    rts = Box(-np.full(2, 0.1), np.full(2, 0.1))
    _, _, _, fb = _twist_kernel(robot, P, None, rts, acvs)
    np.testing.assert_array_equal(fb, [False, True, False])
    with pytest.raises(ZeroLengthCableError):
        robot.jacobian(P)
    huge = Box(-np.full(2, 1e308), np.full(2, 1e308))
    with np.errstate(over="ignore", invalid="ignore"):
        _, _, _, fb = _twist_kernel(robot, P[[0, 2]], None, huge, acvs)
        assert fb.all()
        with pytest.raises(NumericalError):
            twist.twist_feasible(robot.jacobian(P[[0, 2]]), huge, acvs)


def test_twist_kernel_without_mrcv_and_bad_arguments() -> None:
    robot = load_robot("kntu-planar")
    lim = np.asarray(robot.velocity_limits)
    args = (robot.exit_points, robot.attachment_points, "1R2T", np.zeros((3, 2)), 0.0, np.zeros(3))
    mg, ok, mrcv, fb = K.twist_margins(*args, rts_half_widths=np.full(3, 0.01),
                                       acvs_box=(lim[:, 0], lim[:, 1]), rt=RT, min_length=1e-9)
    assert mrcv is None and mg.shape == ok.shape == fb.shape == (3,)
    with pytest.raises(InvalidInputError, match="rts_half_widths"):
        K.twist_margins(*args, acvs_box=(lim[:, 0], lim[:, 1]), rt=RT, min_length=1e-9)
    with pytest.raises(InvalidInputError, match="acvs_box"):
        K.twist_margins(*args, rts_half_widths=np.ones(3), rt=RT, min_length=1e-9)
    with pytest.raises(InvalidInputError, match="pattern"):
        K.twist_margins(args[0], args[1], "4T", np.zeros((3, 2)), 0.0, np.zeros(3),
                        rts_half_widths=np.ones(3), acvs_box=(lim[:, 0], lim[:, 1]), rt=RT,
                        min_length=1e-9)
    with pytest.raises(InvalidInputError, match="violations_out"):
        K.twist_margins(*args, rts_generators=np.eye(3), acvs_box=(lim[:, 0], lim[:, 1]),
                        rt=RT, min_length=1e-9, violations_out=np.empty((3, 3), dtype=bool))
    with pytest.raises(InvalidInputError, match="violations_out"):
        K.twist_margins(*args, rts_half_widths=np.ones(3), acvs_box=(lim[:, 0], lim[:, 1]),
                        rt=RT, min_length=1e-9, violations_out=np.empty((2, 3), dtype=bool))


def _hot_call(robot: CableRobot, P: Any, orient: Any, **kw: Any) -> Any:
    lim = np.asarray(robot.velocity_limits)
    return K.twist_margins(robot.exit_points, robot.attachment_points, robot.motion_pattern, P,
                           orient, np.zeros(robot.n), rts_half_widths=np.full(robot.n, 0.9),
                           acvs_box=(lim[:, 0], lim[:, 1]), rt=RT,
                           min_length=_min_length(robot), **kw)


@pytest.mark.parametrize("general", [False, True])
def test_twist_kernel_writes_results_of_any_layout(general: bool,
                                                   random_poses: Callable[..., Any]) -> None:
    # the MRCV and the mask are the same in a fresh (cable-major) array, a caller's
    # cable-major one (written in place, also a row range of a bigger one), a
    # C-ordered one (through a copy) and a strided one
    robot = load_robot("cogiro")
    P, R = random_poses(robot, 700, np.random.default_rng(41), True)
    N, m = P.shape[0], robot.m
    kw: dict[str, Any] = {"want_mrcv": True}
    if general:  # the per-pose kernel (a zonotope RTS): the MRCV only
        ref = K.twist_margins(robot.exit_points, robot.attachment_points, "3R3T", P, R,
                              np.zeros(6), rts_generators=np.eye(6) * 0.3,
                              acvs_box=tuple(np.asarray(robot.velocity_limits).T), rt=RT,
                              min_length=_min_length(robot), **kw)
    else:
        kw["violations_out"] = np.empty((N, m), dtype=bool)
        ref = _hot_call(robot, P, R, **kw)
        assert ref[2] is not None
        assert ref[2].strides[0] == 8 and not ref[2].flags.c_contiguous  # cable-major
        ref_viol = kw["violations_out"].copy()
        assert ref_viol.any() and not ref_viol.all(), "a test that can fail"
    assert ref[2] is not None
    big_m = np.full((m, N + 50), np.nan)
    big_v = np.ones((m, N + 50), dtype=bool)
    layouts = [
        (np.full((m, N), np.nan).T, np.ones((m, N), dtype=bool).T, True),
        (big_m[:, 20:20 + N].T, big_v[:, 20:20 + N].T, True),
        (np.full((N, m), np.nan), np.ones((N, m), dtype=bool), False),
        (np.full((N, 2 * m), np.nan)[:, ::2], np.ones((N, 2 * m), dtype=bool)[:, ::2], False),
    ]
    for mo, vo, in_place in layouts:
        extra = {} if general else {"violations_out": vo}
        got = K.twist_margins(robot.exit_points, robot.attachment_points, "3R3T", P, R,
                              np.zeros(6), rts_generators=np.eye(6) * 0.3,
                              acvs_box=tuple(np.asarray(robot.velocity_limits).T), rt=RT,
                              min_length=_min_length(robot), want_mrcv=True, mrcv_out=mo) \
            if general else _hot_call(robot, P, R, want_mrcv=True, mrcv_out=mo, **extra)
        assert got[2] is mo
        np.testing.assert_array_equal(mo, ref[2])
        np.testing.assert_array_equal(got[0], ref[0])
        if not general:
            np.testing.assert_array_equal(vo, ref_viol)
        # written through a flat view of the caller's memory, or through a copy
        assert (K._CableMajor(mo, N, m, np.float64, "mrcv_out", True).target is None) \
            == in_place
    # the columns of the bigger arrays beside the row range are untouched
    assert np.isnan(big_m[:, :20]).all() and np.isnan(big_m[:, 20 + N:]).all()
    if not general:
        assert big_v[:, :20].all() and big_v[:, 20 + N:].all()


def test_twist_kernel_refuses_bad_output_arrays(random_poses: Callable[..., Any]) -> None:
    robot = load_robot("cogiro")
    P, R = random_poses(robot, 5, np.random.default_rng(2), False)
    ro = np.empty((8, 5)).T
    ro.flags.writeable = False
    for bad in (np.empty((5, 7)), np.empty((5, 8), dtype=np.float32), ro, [[0.0] * 8] * 5):
        with pytest.raises(InvalidInputError, match="mrcv_out"):
            _hot_call(robot, P, R, want_mrcv=True, mrcv_out=bad)
    for badv in (np.empty((5, 8), dtype=np.int8), np.empty((8, 5), dtype=bool)):
        with pytest.raises(InvalidInputError, match="violations_out"):
            _hot_call(robot, P, R, violations_out=badv)


# --------------------------------------------------------------------------- wrench


def _wrench_kernel(robot: CableRobot, P: Any, orient: Any, rws: Any, tens: Box,
                   we: Any, viol: Any = None) -> tuple[Any, Any, Any, Any]:
    req = feasibility.required_form("rws", rws, robot.n, "the wrench")
    assert isinstance(req, ZonotopeForm)  # a box form is a zonotope form
    box = isinstance(req, BoxForm)
    return KW.wrench_margins(
        robot.exit_points, robot.attachment_points, robot.motion_pattern, P, orient,
        (np.asarray(tens.lo), np.asarray(tens.hi)), req.c, req.G, rws_box=box,
        rws_size=req.size(), external_wrench=we, rt=RT, min_length=_min_length(robot),
        violations_out=viol,
    )


def _check_wrench(robot: CableRobot, P: Any, orient: Any, rws: Any, tens: Box, we: Any,
                  mixed: bool = True, max_flagged: int | None = None) -> np.ndarray:
    W = robot.wrench_matrix(P, orient)
    ref = as_batch(wrench.wrench_feasible(W, rws, tens, method="wrench-space",
                                          external_wrench=we))
    margin = ref.margin
    np.testing.assert_allclose(wrench.capacity_margin(W, rws, tens, we), margin)
    scale = _wrench_scale(W, rws, tens, we)
    assert isinstance(ref.violations, np.ndarray)
    viol = np.ones(ref.violations.shape, dtype=bool)
    mg, ok, _, fb = _wrench_kernel(robot, P, orient, rws, tens, we, viol)
    mg2, ok2, _, fb2 = _wrench_kernel(robot, P, orient, rws, tens, we)
    # asking for the mask changes no margin or verdict, and flags only more poses
    np.testing.assert_array_equal(mg2, mg)
    np.testing.assert_array_equal(ok2, ok)
    assert not (fb2 & ~fb).any()
    good = ~fb
    limit = max(2, fb.size // 50) if max_flagged is None else max_flagged
    assert fb.sum() <= limit, f"{fb.sum()} poses left to the numpy path"
    np.testing.assert_array_less(np.abs(mg - margin)[good], AGREE * scale[good])
    np.testing.assert_array_equal(ok[good], ref.feasible[good])
    # the per-facet mask (both signs of every facet, the oracle's orientation)
    np.testing.assert_array_equal(viol[good], ref.violations[good])
    np.testing.assert_array_equal(viol[good].any(axis=1), ~ok[good])
    if mixed:
        assert ref.feasible[good].any() and not ref.feasible[good].all(), "a test that can fail"
    return fb


def _wrench_scale(W: np.ndarray, rws: Any, tens: Box, we: Any) -> np.ndarray:
    """The magnitude of what a pose's capacity margin compares (N,): the size of the
    available wrench set (``|W c_T| + Σ_j |W_j| h_j``) and of ``RWS + w_e``."""
    lo, hi = np.asarray(tens.lo, dtype=float), np.asarray(tens.hi, dtype=float)
    aws = (np.linalg.norm(W @ ((lo + hi) / 2), axis=1)
           + (np.linalg.norm(W, axis=1) * (hi - lo) / 2).sum(axis=1))
    req = feasibility.required_form("rws", rws, W.shape[1], "the wrench")
    we_n = np.zeros(W.shape[:2]) if we is None else np.broadcast_to(we, W.shape[:2])
    q = req.size() + np.linalg.norm(we_n, axis=1)
    return np.maximum(np.maximum(aws, q), tolerance.TINY)


def _wrench_sets(robot: CableRobot, rng: np.random.Generator) -> tuple[list[Any], Box]:
    tl = np.asarray(robot.tension_limits)
    tens = Box(tl[:, 0], tl[:, 1])
    mag = 0.05 * float(tl[:, 1].max())
    h = np.full(robot.n, mag)
    h[robot.dp:] *= 0.2
    c = rng.normal(size=robot.n) * 0.1 * mag
    return [Box(-h, h), Zonotope(c, rng.normal(size=(robot.n, robot.n + 1)) * 0.3 * mag)], tens


@pytest.mark.parametrize("name", list_robots())
@pytest.mark.parametrize("batched", [False, True])
def test_wrench_kernel_matches_numpy_on_bundled_robots(name: str, batched: bool,
                                                       random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(2)
    P, orient = random_poses(robot, 300, rng, batched)
    rws_sets, tens = _wrench_sets(robot, rng)
    we = robot.gravity_wrench(P, orient) if robot.mass is not None else None
    for rws in rws_sets:
        # the bundled limits do not always give a mixed workspace: scale the RWS
        # to the median capacity so that the verdicts can fail
        mg, _, _, _ = _wrench_kernel(robot, P, orient, rws, tens, we)
        _check_wrench(robot, P, orient, rws, tens, we, mixed=False)
        shift = float(np.median(mg))
        tl = np.asarray(robot.tension_limits)
        tens2 = Box(tl[:, 0], tl[:, 1] - 0.2 * shift if shift > 0 else tl[:, 1] - 1.5 * shift)
        _check_wrench(robot, P, orient, rws, tens2, we, mixed=False)
    # CoGiRo with gravity, the benchmark's case, has both verdicts
    if name == "cogiro":
        half = np.array([100.0, 100.0, 100.0, 20.0, 20.0, 20.0])
        _check_wrench(robot, P, orient, Box(-half, half), tens, we)


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("seed", range(3))
def test_wrench_kernel_matches_numpy_on_random_robots(pattern: str, seed: int,
                                                      random_poses: Callable[..., Any]) -> None:
    rng = np.random.default_rng(200 + seed)
    m = {"2T": 4, "1R2T": 5, "3T": 5, "3R3T": (7, 8, 9)[seed]}[pattern]
    robot = _random_robot(pattern, m, rng)
    P, orient = random_poses(robot, 200, rng, batched=True)
    P *= 0.4
    rws_sets, tens = _wrench_sets(robot, rng)
    we = rng.normal(size=robot.n) * 20.0
    for rws in rws_sets:
        _check_wrench(robot, P, orient, rws, tens, we, mixed=False, max_flagged=10)


def test_wrench_kernel_flags_rank_deficient_poses() -> None:
    # a point mass in the plane of its four exit points: W has rank 2 (3T); a 3R3T
    # platform whose attachments coincide (no moment rows); collinear planar cables
    flat = CableRobot([[0, 0, 1], [2, 0, 1], [2, 2, 1], [0, 2, 1]], np.zeros((4, 3)), "3T",
                      tension_limits=np.tile([1.0, 100.0], (4, 1)))
    P = np.array([[0.5, 0.7, 1.0], [1.2, 1.1, 1.0], [1.0, 1.0, 0.5]])
    fb = _check_wrench(flat, P, None, Box(-np.ones(3), np.ones(3)),
                       Box(np.ones(4), np.full(4, 100.0)), None, mixed=False, max_flagged=3)
    np.testing.assert_array_equal(fb, [True, True, False])
    point = CableRobot(load_robot("cogiro").exit_points, np.zeros((8, 3)), "3R3T",
                       tension_limits=np.tile([1.0, 100.0], (8, 1)))
    Pp = np.array([[0.0, 0.0, 2.0], [1.0, -1.0, 3.0]])
    fb = _check_wrench(point, Pp, None, Box(-np.ones(6), np.ones(6)),
                       Box(np.ones(8), np.full(8, 100.0)), None, mixed=False, max_flagged=2)
    assert fb.all()
    line = CableRobot([[0.0, 0.0], [4.0, 0.0], [8.0, 0.0]], np.zeros((3, 2)), "2T",
                      tension_limits=np.tile([1.0, 10.0], (3, 1)))
    P2 = np.array([[1.0, 0.0], [1.0, 1.0], [6.0, 0.0]])
    fb = _check_wrench(line, P2, None, Box(-np.ones(2), np.ones(2)),
                       Box(np.ones(3), np.full(3, 10.0)), None, mixed=False, max_flagged=2)
    np.testing.assert_array_equal(fb, [True, False, True])


def test_wrench_kernel_flags_zero_length_cables() -> None:
    robot = load_robot("kntu-planar")
    a = np.asarray(robot.exit_points)
    b = np.asarray(robot.attachment_points)
    P = np.vstack([[0.0, 0.0], a[2] - b[2]])
    tl = np.asarray(robot.tension_limits)
    _, _, _, fb = _wrench_kernel(robot, P, 0.0, Box(-np.ones(3), np.ones(3)),
                                 Box(tl[:, 0], tl[:, 1]), None)
    np.testing.assert_array_equal(fb, [False, True])


def test_wrench_kernel_bad_arguments() -> None:
    robot = load_robot("cogiro")
    tl = np.asarray(robot.tension_limits)
    with pytest.raises(InvalidInputError, match="external_wrench"):
        KW.wrench_margins(robot.exit_points, robot.attachment_points, "3R3T", np.zeros((3, 3)),
                          None, (tl[:, 0], tl[:, 1]), np.zeros(6), np.eye(6), rws_box=True,
                          rws_size=6.0, external_wrench=np.zeros((2, 6)), rt=RT, min_length=1e-9)
    bads: list[np.ndarray] = [np.empty((3, 112), dtype=bool), np.empty((3, 113), dtype=np.int8),
                              np.empty((113, 3), dtype=bool).T]
    for bad in bads:
        with pytest.raises(InvalidInputError, match="violations_out"):
            KW.wrench_margins(robot.exit_points, robot.attachment_points, "3R3T",
                              np.zeros((3, 3)), None, (tl[:, 0], tl[:, 1]), np.zeros(6),
                              np.eye(6), rws_box=True, rws_size=6.0, rt=RT, min_length=1e-9,
                              violations_out=bad)


def test_wrench_kernel_with_a_fixed_tension_and_a_flat_rws(
        random_poses: Callable[..., Any]) -> None:
    # a cable whose tension is fixed (lo == hi) is no generator of the AWS (it only
    # shifts its centre); an RWS box with a zero half-width has fewer generators
    # than DOF (the kernel's general RWS sum, not its box shortcut)
    robot = load_robot("cogiro")
    rng = np.random.default_rng(7)
    P, orient = random_poses(robot, 200, rng, batched=True)
    lo = np.full(8, 100.0)
    hi = np.full(8, 5000.0)
    hi[3] = lo[3] = 800.0
    half = np.array([100.0, 0.0, 100.0, 20.0, 20.0, 0.0])
    we = robot.gravity_wrench(P, orient)
    fb = _check_wrench(robot, P, orient, Box(-half, half), Box(np.full(8, 100.0),
                       np.full(8, 5000.0)), we, mixed=False)
    assert not fb.all()
    # 7 generators in R^6: the primal route (the Gale dual needs 8)
    _check_wrench(robot, P, orient, Box(-half, half), Box(lo, hi), we, mixed=False)


def test_kernels_flag_overflow_in_the_general_paths() -> None:
    # products that overflow float64 give inf - inf = NaN, which a min would drop
    # silently: the pose must be flagged (the numpy path raises NumericalError)
    robot = load_robot("kntu-planar")
    P = np.array([[0.0, 0.0], [0.1, -0.1]])
    G = np.array([[1e308, -1e308, 0.0], [1e308, 1e308, 1e308], [0.0, 1e308, -1e308]])
    rts = Zonotope(np.array([1e308, -1e308, 0.0]), G)
    lim = np.asarray(robot.velocity_limits)
    with np.errstate(over="ignore", invalid="ignore"):
        for acvs in (Box(lim[:, 0], lim[:, 1]), _acvs_polytope(robot.m, np.random.default_rng(3))):
            _, _, _, fb = _twist_kernel(robot, P, 0.0, rts, acvs)
            assert fb.all()
            with pytest.raises(NumericalError):
                twist.twist_feasible(robot.jacobian(P, 0.0), rts, acvs)
        tens = Box(np.zeros(robot.m), np.full(robot.m, 1.7e308))
        _, _, _, fb = _wrench_kernel(robot, P, 0.0, Box(-np.ones(3), np.ones(3)), tens, None)
        assert fb.all()


def _not_rotations(R: np.ndarray, t: float) -> np.ndarray:
    """R (N, 3, 3) with pose 3 scaled, pose 5 a reflection, pose 7 with a NaN entry and
    pose 9 off a rotation by 0.9 t (inside the model's tolerance t, outside t / 2)."""
    R = R.copy()
    R[3] *= 1.0 + 1e-3
    R[5] = -R[5]
    R[7, 1, 2] = np.nan
    R[9, 0, 0] += 0.9 * t / 2.0  # |c0.c0 - 1| = about 0.9 t
    return R


@pytest.mark.parametrize("which", ["hot", "general", "wrench"])
def test_kernels_check_per_pose_rotations_when_asked(which: str,
                                                     random_poses: Callable[..., Any]) -> None:
    robot = load_robot("cogiro")
    P, R = random_poses(robot, 40, np.random.default_rng(17), True)
    t = float(tolerance.threshold(tolerance.rtol(), 1.0))
    bad = _not_rotations(R, t)
    lim = np.asarray(robot.velocity_limits)
    tl = np.asarray(robot.tension_limits)

    def run(orient: Any, rot_tol: Any) -> Any:
        if which == "wrench":
            return KW.wrench_margins(robot.exit_points, robot.attachment_points, "3R3T", P,
                                     orient, (tl[:, 0], tl[:, 1]), np.zeros(6), np.eye(6),
                                     rws_box=True, rws_size=6.0, rt=RT,
                                     min_length=_min_length(robot), rotation_tol=rot_tol)
        rts = {"rts_half_widths": np.full(6, 0.3)} if which == "hot" \
            else {"rts_generators": np.eye(6) * 0.3}
        return K.twist_margins(robot.exit_points, robot.attachment_points, "3R3T", P, orient,
                               np.zeros(6), acvs_box=(lim[:, 0], lim[:, 1]), rt=RT,
                               min_length=_min_length(robot), rotation_tol=rot_tol, **rts)

    ref = run(R, 0.5 * t)
    unchecked = run(bad, None)
    got = run(bad, 0.5 * t)
    assert not ref[3].any() and not unchecked[3][[3, 5, 9]].any()
    np.testing.assert_array_equal(np.flatnonzero(got[3]), [3, 5, 7, 9])
    keep = np.setdiff1d(np.arange(40), [3, 5, 7, 9])
    np.testing.assert_array_equal(got[0][keep], ref[0][keep])
    with pytest.raises(InvalidInputError, match="rotation_tol"):
        run(R, -1.0)
