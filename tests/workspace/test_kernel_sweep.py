"""Sweeps through the fused kernels against the same sweeps on the numpy path alone.

The oracle is ``use_kernels=False`` (the public :mod:`polycdpr.twist` /
:mod:`polycdpr.wrench` calls on the robot's batched Jacobians and wrench
matrices).  A kernel sweep must give the same verdicts and the same violations
masks, and margins and MRCVs equal to 1e-12 of the pose's scale (the magnitude of
what a margin compares: two correct float64 evaluations of one closed form differ
by rounding only).  Each test also counts the poses the kernels evaluated, so a
sweep that quietly took the numpy path fails.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

from polycdpr import twist, workspace, wrench
from polycdpr.errors import ZeroLengthCableError
from polycdpr.feasibility import _kernels, _kernels_wrench
from polycdpr.robot import CableRobot, list_robots, load_robot
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.zonotope import Box, Zonotope
from polycdpr.workspace import conditions

AGREE = 1e-12
N = 1100  # above conditions.KERNEL_MIN_POSES: the kernels apply to the whole sweep


@pytest.fixture
def counts(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, int]]:
    """Poses evaluated by each kernel (and flagged for the numpy path) during a test."""
    seen = {"twist": 0, "wrench": 0, "flagged": 0}

    def counting(name: str, fn: Any) -> Any:
        def wrapped(*args: Any, **kw: Any) -> Any:
            out = fn(*args, **kw)
            seen[name] += out[0].shape[0]
            seen["flagged"] += int(out[3].sum())
            return out
        return wrapped

    monkeypatch.setattr(_kernels, "twist_margins", counting("twist", _kernels.twist_margins))
    monkeypatch.setattr(_kernels_wrench, "wrench_margins",
                        counting("wrench", _kernels_wrench.wrench_margins))
    yield seen


def _twist_scale(robot: CableRobot, ref: Any) -> np.ndarray:
    """Per pose: the largest required cable velocity and the largest limit."""
    lim = np.abs(np.asarray(robot.velocity_limits)).max()
    return np.maximum(ref.metrics["mrcv"].max(axis=1), lim)


def _wrench_scale(robot: CableRobot, P: Any, orient: Any, rws: Any, we: Any) -> np.ndarray:
    """Per pose: the size of the available wrench set and of ``RWS + w_e``."""
    W = robot.wrench_matrix(P, orient)
    tl = np.asarray(robot.tension_limits)
    aws = (np.linalg.norm(W @ tl.mean(axis=1), axis=1)
           + (np.linalg.norm(W, axis=1) * (tl[:, 1] - tl[:, 0]) / 2).sum(axis=1))
    c, G = rws.as_zonotope()
    size = np.linalg.norm(c) + np.linalg.norm(G, axis=0).sum()
    we_n = np.zeros(W.shape[:2]) if we is None else np.broadcast_to(we, W.shape[:2])
    return np.maximum(aws, size + np.linalg.norm(we_n, axis=1))


def _same(got: Any, ref: Any, scale: np.ndarray) -> None:
    np.testing.assert_array_equal(got.feasible, ref.feasible)
    assert got.violations is not None and ref.violations is not None
    np.testing.assert_array_equal(got.violations, ref.violations)
    np.testing.assert_array_less(np.abs(got.margin - ref.margin), AGREE * scale)
    assert got.method == ref.method


def _both(cond: Any, robot: CableRobot, P: Any, orient: Any) -> tuple[Any, Any]:
    fast = cond.evaluate(robot, P, orient)
    slow = type(cond)(**{**cond.__dict__, "use_kernels": False}).evaluate(robot, P, orient)
    return fast, slow


def _rts_for(robot: CableRobot, P: Any, orient: Any, base: Any, acvs: Any) -> Any:
    """``base`` scaled to the median twist capacity, so that verdicts are mixed."""
    cap = twist.twist_capacity(robot.jacobian(P, orient), base, acvs)
    assert isinstance(cap, np.ndarray)
    s = float(np.median(cap[np.isfinite(cap)]))
    if isinstance(base, Box):
        return Box(np.asarray(base.lo) * s, np.asarray(base.hi) * s)
    return Zonotope(np.asarray(base.center) * s, np.asarray(base.generators) * s)


@pytest.mark.parametrize("name", list_robots())
@pytest.mark.parametrize("batched", [False, True])
def test_twist_condition_kernel_is_the_numpy_path(name: str, batched: bool,
                                                  counts: dict[str, int],
                                                  random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(11)
    P, orient = random_poses(robot, N, rng, batched)
    lim = np.asarray(robot.velocity_limits)
    box = Box(lim[:, 0], lim[:, 1])
    rows = rng.normal(size=(2, robot.m))
    poly = HPolytope(np.vstack([np.eye(robot.m), -np.eye(robot.m), rows]),
                     np.concatenate([lim[:, 1], -lim[:, 0], 0.6 * np.abs(rows).sum(axis=1)]))
    n = robot.n
    bases = [Box(-np.ones(n), np.ones(n)),
             Zonotope(rng.uniform(-0.1, 0.1, n), rng.normal(size=(n, n + 1)) * 0.5)]
    evaluated = 0
    for acvs in (None, poly):
        for base in bases:
            rts = _rts_for(robot, P, orient, base, box if acvs is None else acvs)
            fast, slow = _both(workspace.twist_condition(rts, acvs), robot, P, orient)
            assert slow.feasible.any() and not slow.feasible.all()  # a test that can fail
            scale = _twist_scale(robot, slow)
            _same(fast, slow, scale)
            np.testing.assert_array_less(
                np.abs(fast.metrics["mrcv"] - slow.metrics["mrcv"]).max(axis=1), AGREE * scale)
            evaluated += N
    assert counts["twist"] == evaluated
    assert counts["flagged"] <= evaluated // 100


@pytest.mark.parametrize("name", list_robots())
@pytest.mark.parametrize("batched", [False, True])
def test_wrench_condition_kernel_is_the_numpy_path(name: str, batched: bool,
                                                   counts: dict[str, int],
                                                   random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(12)
    P, orient = random_poses(robot, N, rng, batched)
    gravity = robot.mass is not None
    we = robot.gravity_wrench(P, orient) if gravity else None
    tl = np.asarray(robot.tension_limits)
    h = np.full(robot.n, 0.05 * tl[:, 1].max())
    h[robot.dp:] *= 0.2
    sets = [Box(-h, h), Zonotope(0.1 * h * rng.normal(size=robot.n),
                                 rng.normal(size=(robot.n, robot.n + 1)) * 0.3 * h[:, None])]
    for rws in sets:
        fast, slow = _both(workspace.wrench_condition(rws, gravity=gravity), robot, P, orient)
        _same(fast, slow, _wrench_scale(robot, P, orient, rws, we))
    assert counts["wrench"] == 2 * N
    assert counts["flagged"] <= 2 * N // 50


def test_sweeps_with_gravity_and_orientations_are_the_numpy_sweeps(
        counts: dict[str, int], random_poses: Callable[..., Any]) -> None:
    # the public sweep (twist and wrench with gravity together), constant and
    # per-pose orientations, a chunk size that splits the poses unevenly
    cog = load_robot("cogiro")
    rng = np.random.default_rng(13)
    half = np.array([100.0, 100.0, 100.0, 20.0, 20.0, 20.0])
    rws = Box(-half, half)
    for batched in (False, True):
        P, R = random_poses(cog, 2500, rng, batched)
        rts = _rts_for(cog, P, R, Box(-np.ones(6), np.ones(6)),
                       Box(*np.asarray(cog.velocity_limits).T))
        out = []
        for kernels in (True, False):
            conds: list[workspace.Condition] = [
                workspace.twist_condition(rts, use_kernels=kernels),
                workspace.wrench_condition(rws, gravity=True, use_kernels=kernels)]
            out.append(workspace.sweep(cog, (P, R), conds, chunk_size=1200))
        fast, slow = out
        for name in ("twist", "wrench"):
            f, s = fast.per_condition[name], slow.per_condition[name]
            np.testing.assert_array_equal(f.feasible, s.feasible)
            assert s.feasible.any() and not s.feasible.all()
        np.testing.assert_array_equal(fast.feasible, slow.feasible)
        np.testing.assert_allclose(fast.margin, slow.margin, rtol=0.0, atol=AGREE)
        np.testing.assert_array_equal(fast.violations, slow.violations)
        np.testing.assert_allclose(fast.mrcv, slow.mrcv, rtol=0.0, atol=AGREE)
    # the last chunk of each sweep (100 poses) is below KERNEL_MIN_POSES
    assert counts["twist"] == counts["wrench"] == 2 * 2400


def test_module_switch_and_per_pose_external_wrench(monkeypatch: pytest.MonkeyPatch,
                                                    counts: dict[str, int],
                                                    random_poses: Callable[..., Any]) -> None:
    cog = load_robot("cogiro")
    rng = np.random.default_rng(14)
    P, R = random_poses(cog, 1500, rng, batched=True)
    we = rng.normal(scale=[300.0] * 3 + [50.0] * 3, size=(1500, 6))
    half = np.array([100.0, 100.0, 100.0, 20.0, 20.0, 20.0])
    rws = Box(-half, half)
    wc = workspace.wrench_condition(rws, external_wrench=we, gravity=True)
    fast = workspace.sweep(cog, (P, R), wc, chunk_size=1100)
    assert counts["wrench"] == 1100  # 400 poses in the second chunk: the numpy path
    monkeypatch.setattr(conditions, "USE_KERNELS", False)
    slow = workspace.sweep(cog, (P, R), wc, chunk_size=1100)
    assert counts["wrench"] == 1100
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    assert slow.feasible.any() and not slow.feasible.all()
    scale = _wrench_scale(cog, P, R, rws, we + cog.gravity_wrench(P, R))
    np.testing.assert_array_less(np.abs(fast.margin - slow.margin), AGREE * scale)
    np.testing.assert_array_equal(fast.violations, slow.violations)


def test_rank_deficient_and_zero_length_poses(monkeypatch: pytest.MonkeyPatch,
                                              counts: dict[str, int]) -> None:
    # a point mass in the plane of its four exit points (W of rank 2 there), and
    # collinear planar cables: the kernel flags those poses, the numpy path decides
    monkeypatch.setattr(conditions, "KERNEL_MIN_POSES", 1)
    flat = CableRobot([[0, 0, 1], [2, 0, 1], [2, 2, 1], [0, 2, 1]], np.zeros((4, 3)), "3T",
                      velocity_limits=np.tile([-1.0, 1.0], (4, 1)),
                      tension_limits=np.tile([1.0, 100.0], (4, 1)))
    rng = np.random.default_rng(15)
    z = np.r_[np.ones(10), rng.uniform(0.0, 0.9, 30)]
    P = np.column_stack([rng.uniform(0.2, 1.8, (40, 2)), z])
    wc = workspace.wrench_condition(Box(-np.full(3, 5.0), np.full(3, 5.0)))
    tc = workspace.twist_condition(Box(-np.full(3, 0.4), np.full(3, 0.4)))
    for cond in (wc, tc):
        fast, slow = _both(cond, flat, P, None)
        np.testing.assert_array_equal(fast.feasible, slow.feasible)
        np.testing.assert_array_equal(fast.violations, slow.violations)
        np.testing.assert_allclose(fast.margin, slow.margin, rtol=0.0, atol=AGREE * 100)
    assert counts["wrench"] == counts["twist"] == 40
    assert counts["flagged"] >= 10  # the poses in the plane
    line = CableRobot([[0.0, 0.0], [4.0, 0.0], [8.0, 0.0]], np.zeros((3, 2)), "2T",
                      tension_limits=np.tile([1.0, 10.0], (3, 1)))
    P2 = np.array([[1.0, 0.0], [1.0, 1.0], [6.0, 0.0], [3.0, -2.0]])
    fast, slow = _both(workspace.wrench_condition(Box(-np.ones(2), np.ones(2))), line, P2, None)
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_allclose(fast.margin, slow.margin, rtol=0.0, atol=AGREE * 10)
    # a zero-length cable: the same error, naming the same pose of the chunk
    kntu = load_robot("kntu-planar")
    a, b = np.asarray(kntu.exit_points), np.asarray(kntu.attachment_points)
    P3 = np.vstack([[0.0, 0.0], [0.1, 0.1], a[2] - b[2]])
    msgs = []
    for kernels in (True, False):
        with pytest.raises(ZeroLengthCableError) as err:
            workspace.twist_condition(Box(-np.full(3, .1), np.full(3, .1)),
                                      use_kernels=kernels).evaluate(kntu, P3, 0.0)
        msgs.append(str(err.value))
    assert msgs[0] == msgs[1] and "2" in msgs[0]


def test_wrench_kernel_agrees_with_capacity_margin_on_a_sweep(
        counts: dict[str, int], random_poses: Callable[..., Any]) -> None:
    # the sweep's wrench margin is the public capacity margin at every pose
    cog = load_robot("cogiro")
    P, _ = random_poses(cog, N, np.random.default_rng(16), batched=False)
    half = np.array([100.0, 100.0, 100.0, 20.0, 20.0, 20.0])
    rws = Box(-half, half)
    ws = workspace.wrench_feasible_workspace(cog, P, rws, gravity=True)
    assert counts["wrench"] == N
    tl = np.asarray(cog.tension_limits)
    ref = wrench.capacity_margin(cog.wrench_matrix(P), rws, Box(tl[:, 0], tl[:, 1]),
                                 cog.gravity_wrench(P))
    np.testing.assert_array_less(np.abs(ws.margin - ref),
                                 AGREE * _wrench_scale(cog, P, None, rws, cog.gravity_wrench(P)))


def test_chunks_are_written_into_the_sweeps_own_arrays(monkeypatch: pytest.MonkeyPatch,
                                                       random_poses: Callable[..., Any]) -> None:
    # a first chunk of chunk_size poses, then big ones (KERNEL_CHUNK), each written
    # straight into the sweep's (cable-major) arrays; the whole is the numpy sweep
    cog = load_robot("cogiro")
    P, R = random_poses(cog, 3 * N, np.random.default_rng(8), True)
    rts = _rts_for(cog, P, R, Box(-np.ones(6), np.ones(6)),
                   Box(*np.asarray(cog.velocity_limits).T))
    given: list[tuple[Any, Any]] = []
    sizes: list[int] = []
    real = _kernels.twist_margins

    def spy(*args: Any, **kw: Any) -> Any:
        given.append((kw.get("mrcv_out"), kw.get("violations_out")))
        sizes.append(len(args[3]))
        return real(*args, **kw)

    monkeypatch.setattr(_kernels, "twist_margins", spy)
    monkeypatch.setattr(importlib.import_module("polycdpr.workspace.sweep"), "KERNEL_CHUNK", 2 * N)
    fast = workspace.sweep(cog, (P, R), workspace.twist_condition(rts), chunk_size=N)
    slow = workspace.sweep(cog, (P, R), workspace.twist_condition(rts, use_kernels=False),
                           chunk_size=N)
    assert sizes == [N, 2 * N]
    assert given[0][0] is None  # the first chunk's own arrays become the sweep's
    assert fast.mrcv is not None and fast.violations is not None
    for mo, vo in given[1:]:
        assert mo is not None and vo is not None
        assert np.shares_memory(mo, fast.mrcv) and np.shares_memory(vo, fast.violations)
        assert mo.strides[0] == mo.itemsize and vo.strides[0] == vo.itemsize
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    assert slow.feasible.any() and not slow.feasible.all()
    np.testing.assert_array_equal(fast.violations, slow.violations)
    assert slow.mrcv is not None
    np.testing.assert_allclose(fast.mrcv, slow.mrcv, rtol=0.0, atol=AGREE)
    np.testing.assert_allclose(fast.margin, slow.margin, rtol=0.0, atol=AGREE)


def test_sweeps_refuse_non_rotations_as_the_numpy_path_does(
        counts: dict[str, int], random_poses: Callable[..., Any]) -> None:
    # the kernels check per-pose rotations themselves: a matrix the robot model refuses
    # is refused with the same error, one it accepts (just inside its tolerance) gives
    # the numpy sweep's answer
    from polycdpr import tolerance
    from polycdpr.errors import InvalidInputError

    cog = load_robot("cogiro")
    P, R = random_poses(cog, N, np.random.default_rng(23), True)
    rts = _rts_for(cog, P, R, Box(-np.ones(6), np.ones(6)),
                   Box(*np.asarray(cog.velocity_limits).T))
    t = float(tolerance.threshold(tolerance.rtol(), 1.0))
    near = R.copy()
    near[100, 0, 0] += 0.45 * t  # |c0.c0 - 1| = 0.9 t: accepted, checked by numpy
    conds: list[Any] = [workspace.twist_condition(rts),
                        workspace.wrench_condition(Box(-np.full(6, 10.0), np.full(6, 10.0)))]
    fast = workspace.sweep(cog, (P, near), conds)
    slow = workspace.sweep(cog, (P, near), [type(c)(**{**c.__dict__, "use_kernels": False})
                                            for c in conds])
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_array_equal(fast.violations, slow.violations)
    assert counts["twist"] == counts["wrench"] == N and counts["flagged"] == 2
    for damage in ("scale", "reflect"):
        bad = R.copy()
        bad[700] = bad[700] * (1.0 + 1e-6) if damage == "scale" else -bad[700]
        msgs = []
        for c in conds:
            for kernels in (True, False):
                with pytest.raises(InvalidInputError, match="rotation") as err:
                    workspace.sweep(cog, (P, bad),
                                    type(c)(**{**c.__dict__, "use_kernels": kernels}))
                msgs.append(str(err.value))
        assert len(set(msgs)) == 1 and "pose 700" in msgs[0], msgs


def test_a_small_chunk_size_still_lets_the_kernel_lay_out_the_arrays(
        monkeypatch: pytest.MonkeyPatch, random_poses: Callable[..., Any]) -> None:
    # chunk_size below KERNEL_MIN_POSES: the first chunk is KERNEL_MIN_POSES poses, so
    # the kernel (not the numpy path) decides the arrays' layout, and the big chunk
    # after it is written in place
    cog = load_robot("cogiro")
    P, R = random_poses(cog, 3 * N, np.random.default_rng(31), True)
    rts = _rts_for(cog, P, R, Box(-np.ones(6), np.ones(6)),
                   Box(*np.asarray(cog.velocity_limits).T))
    given: list[Any] = []
    real = _kernels.twist_margins

    def spy(*args: Any, **kw: Any) -> Any:
        given.append((len(args[3]), kw.get("mrcv_out")))
        return real(*args, **kw)

    monkeypatch.setattr(_kernels, "twist_margins", spy)
    monkeypatch.setattr(importlib.import_module("polycdpr.workspace.sweep"), "KERNEL_CHUNK", 2 * N)
    fast = workspace.sweep(cog, (P, R), workspace.twist_condition(rts), chunk_size=300)
    assert [g[0] for g in given] == [conditions.KERNEL_MIN_POSES, 2 * N]
    assert given[0][1] is None and fast.mrcv is not None
    assert np.shares_memory(given[1][1], fast.mrcv) and fast.mrcv.strides[0] == 8
    slow = workspace.sweep(cog, (P, R), workspace.twist_condition(rts, use_kernels=False))
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_array_equal(fast.violations, slow.violations)
    assert slow.mrcv is not None
    np.testing.assert_allclose(fast.mrcv, slow.mrcv, rtol=0.0, atol=AGREE)
