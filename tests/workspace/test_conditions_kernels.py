"""Condition sweeps through the fused kernels against the numpy path alone.

The oracle is the same sweep with ``use_kernels=False`` (the public
:mod:`polycdpr.twist` calls on the robot's batched Jacobians).  Ball and
product-of-balls RTS take the kernels; a sweep whose chunks the kernel writes in
place (:meth:`TwistCondition.evaluate` with ``out=``), whose last chunk is too
small for the kernel, and whose every chunk is evaluated again must give the same
verdicts and violations, and margins and MRCVs equal to 1e-12 of the pose's scale.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

from polycdpr import twist, workspace, wrench
from polycdpr.feasibility import _kernels, _kernels_wrench
from polycdpr.robot import CableRobot, list_robots, load_robot
from polycdpr.sets import Ball, CartesianProduct
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.zonotope import Box
from polycdpr.workspace import conditions

# the module (``polycdpr.workspace.sweep`` is also the function's name)
sweep_module = importlib.import_module("polycdpr.workspace.sweep")

AGREE = 1e-12
N = 1100  # above conditions.KERNEL_MIN_POSES


@pytest.fixture
def counts(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, int]]:
    """Poses the twist kernel evaluated (and flagged) during a test."""
    seen = {"twist": 0, "flagged": 0}
    fn = _kernels.twist_margins

    def wrapped(*args: Any, **kw: Any) -> Any:
        out = fn(*args, **kw)
        seen["twist"] += out[0].shape[0]
        seen["flagged"] += int(out[3].sum())
        return out

    monkeypatch.setattr(_kernels, "twist_margins", wrapped)
    yield seen


def _balls(robot: CableRobot) -> list[Any]:
    """Unit-size ball RTS: one ball, and the product of a linear and an angular ball."""
    n = robot.n
    nt = 2 if robot.dp == 2 else 3
    out: list[Any] = [Ball.origin(n, 1.0), Ball(np.full(n, 0.03), 1.0)]
    if nt < n:
        out.append(CartesianProduct(Ball.origin(nt, 1.0), Ball.origin(n - nt, 0.5)))
    return out


def _scaled(robot: CableRobot, P: Any, orient: Any, rts: Any, acvs: Any) -> Any:
    """``rts`` scaled about the origin to the median twist capacity (mixed verdicts)."""
    cap = twist.twist_capacity(robot.jacobian(P, orient), rts, acvs)
    assert isinstance(cap, np.ndarray)
    s = float(np.median(cap[np.isfinite(cap)]))
    if isinstance(rts, Ball):
        return Ball(np.asarray(rts.center) * s, float(rts.radius) * s)
    return CartesianProduct(*(Ball(np.asarray(B.center) * s, float(B.radius) * s)
                              for B in rts.sets))


def _same(fast: Any, slow: Any, lim: float) -> None:
    scale = np.maximum(slow.metrics["mrcv"].max(axis=1), lim)
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    assert fast.violations is not None and slow.violations is not None
    np.testing.assert_array_equal(fast.violations, slow.violations)
    np.testing.assert_array_less(np.abs(fast.margin - slow.margin), AGREE * scale)
    np.testing.assert_array_less(
        np.abs(fast.metrics["mrcv"] - slow.metrics["mrcv"]).max(axis=1), AGREE * scale)


@pytest.mark.parametrize("name", list_robots())
def test_ball_rts_conditions_take_the_kernel(name: str, counts: dict[str, int],
                                             random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(7)
    lim = np.asarray(robot.velocity_limits)
    box = Box(lim[:, 0], lim[:, 1])
    rows = rng.normal(size=(2, robot.m))
    poly = HPolytope(np.vstack([np.eye(robot.m), -np.eye(robot.m), rows]),
                     np.concatenate([lim[:, 1], -lim[:, 0], 0.6 * np.abs(rows).sum(axis=1)]))
    evaluated = 0
    mixed = 0
    for batched in (False, True):
        P, orient = random_poses(robot, N, rng, batched)
        for acvs in (None, poly):
            for base in _balls(robot):
                rts = _scaled(robot, P, orient, base, box if acvs is None else acvs)
                fast = workspace.twist_condition(rts, acvs).evaluate(robot, P, orient)
                slow = workspace.twist_condition(rts, acvs, use_kernels=False).evaluate(
                    robot, P, orient)
                mixed += bool(slow.feasible.any() and not slow.feasible.all())
                _same(fast, slow, float(np.abs(lim).max()))
                evaluated += N
    assert mixed >= evaluated // N // 2  # most settings can fail (some robots have one capacity)
    assert counts["twist"] == evaluated
    assert counts["flagged"] <= evaluated // 100


@pytest.mark.parametrize("rts", ["box", "ball", "product"])
def test_a_chunked_sweep_written_in_place_is_the_numpy_sweep(rts: str, counts: dict[str, int],
                                                             monkeypatch: pytest.MonkeyPatch,
                                                             random_poses: Callable[..., Any]
                                                             ) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(3)
    P, orient = random_poses(robot, 2 * N + 300, rng, batched=True)
    lim = np.asarray(robot.velocity_limits)
    acvs = Box(lim[:, 0], lim[:, 1])
    base = {"box": Box(-np.ones(6), np.ones(6)), "ball": Ball.origin(6, 1.0),
            "product": CartesianProduct(Ball.origin(3, 1.0), Ball.origin(3, 0.5))}[rts]
    if isinstance(base, Box):
        s = float(np.median(twist.twist_capacity(robot.jacobian(P, orient), base, acvs)))
        R: Any = Box(-np.full(6, s), np.full(6, s))
    else:
        R = _scaled(robot, P, orient, base, acvs)
    cond = workspace.twist_condition(R)
    # chunks of N, N and 300 poses: two written in place by the kernel, the last
    # one (below KERNEL_MIN_POSES) by the numpy path into the same arrays
    monkeypatch.setattr(sweep_module, "KERNEL_CHUNK", 1)
    fast = workspace.sweep(robot, (P, orient), [cond], chunk_size=N)
    assert counts["twist"] == 2 * N
    monkeypatch.setattr(conditions, "USE_KERNELS", False)
    slow = workspace.sweep(robot, (P, orient), [cond], chunk_size=N)
    assert counts["twist"] == 2 * N
    assert slow.feasible.any() and not slow.feasible.all()
    _same(fast, slow, float(np.abs(lim).max()))
    # a chunk of the sweep evaluated alone is the same (nothing kept from the sweep)
    monkeypatch.setattr(conditions, "USE_KERNELS", True)
    alone = cond.evaluate(robot, P[N:2 * N], orient[N:2 * N])
    np.testing.assert_array_equal(alone.feasible, fast.feasible[N:2 * N])
    np.testing.assert_array_equal(alone.margin, fast.margin[N:2 * N])
    np.testing.assert_array_equal(alone.metrics["mrcv"], fast.metrics["mrcv"][N:2 * N])


def test_out_arrays_are_written_and_returned(counts: dict[str, int],
                                             random_poses: Callable[..., Any]) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(9)
    P, orient = random_poses(robot, N, rng, batched=True)
    R = Ball.origin(6, 0.3)
    cond = workspace.twist_condition(R)
    ref = cond.evaluate(robot, P, orient)
    out: dict[str, np.ndarray] = {"feasible": np.zeros(N, dtype=bool), "margin": np.full(N, np.nan),
           "mrcv": np.full((N, robot.m), np.nan), "violations": np.ones((N, robot.m), bool)}
    res = cond.evaluate(robot, P, orient, out=out)
    assert res.margin is out["margin"] and res.feasible is out["feasible"]
    assert res.metrics["mrcv"] is out["mrcv"] and res.violations is out["violations"]
    np.testing.assert_array_equal(out["margin"], ref.margin)
    np.testing.assert_array_equal(out["feasible"], ref.feasible)
    np.testing.assert_array_equal(out["mrcv"], ref.metrics["mrcv"])
    np.testing.assert_array_equal(out["violations"], ref.violations)
    # arrays of the wrong shape are not written: the result has its own
    bad: dict[str, np.ndarray] = {"margin": np.zeros(N - 1), "feasible": np.zeros(N, dtype=np.int8)}
    res = cond.evaluate(robot, P, orient, out=bad)
    assert not bad["margin"].any() and not bad["feasible"].any()
    np.testing.assert_array_equal(res.margin, ref.margin)
    assert counts["twist"] == 3 * N


def test_kernel_sweeps_take_large_chunks(counts: dict[str, int],
                                         monkeypatch: pytest.MonkeyPatch,
                                         random_poses: Callable[..., Any]) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(5)
    P, _ = random_poses(robot, 3 * N, rng, batched=False)
    calls = []
    fn = _kernels.twist_margins

    def spy(*args: Any, **kw: Any) -> Any:
        calls.append(np.shape(args[3])[0])
        return fn(*args, **kw)

    monkeypatch.setattr(_kernels, "twist_margins", spy)
    cond = workspace.twist_condition(Ball.origin(6, 0.2))
    ref = workspace.sweep(robot, P, [cond], chunk_size=500)
    assert calls == [3 * N]  # one chunk: the kernel writes the whole sweep in place
    monkeypatch.setattr(sweep_module, "KERNEL_CHUNK", 1400)
    got = workspace.sweep(robot, P, [cond], chunk_size=500)
    # a first chunk of KERNEL_MIN_POSES (not of chunk_size: the kernel, not the numpy
    # path, lays out the sweep's arrays), one of KERNEL_CHUNK, and the last 876 poses
    # below KERNEL_MIN_POSES (the numpy path)
    assert calls == [3 * N, conditions.KERNEL_MIN_POSES, 1400]
    np.testing.assert_array_equal(got.feasible, ref.feasible)
    np.testing.assert_array_equal(got.violations, ref.violations)
    np.testing.assert_allclose(got.margin, ref.margin, rtol=0, atol=AGREE * 2.0)
    # a progress report keeps about a hundred steps (here the chunks asked for)
    steps: list[int] = []
    monkeypatch.setattr(sweep_module, "KERNEL_CHUNK", 1 << 20)
    workspace.sweep(robot, P, [cond], chunk_size=1200, progress=lambda d, t: steps.append(d))
    assert steps == [1200, 2400, 3 * N]
    # a condition the kernel does not take keeps the chunks asked for
    calls.clear()
    slow = workspace.twist_condition(Ball.origin(6, 0.2), use_kernels=False)
    assert not slow.kernel_applies(robot)
    workspace.sweep(robot, P, [slow], chunk_size=500)
    assert calls == []


# --------------------------------------------------------------------------- wrench


@pytest.fixture
def wrench_counts(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, int]]:
    """Poses the wrench kernel evaluated and flagged, and the rows the numpy path
    completed, while the kernels are on."""
    seen = {"kernel": 0, "flagged": 0, "numpy": 0, "count": 1}
    fn = _kernels_wrench.wrench_margins
    by_numpy = conditions.WrenchCondition._by_numpy

    def kernel(*args: Any, **kw: Any) -> Any:
        out = fn(*args, **kw)
        seen["kernel"] += out[0].shape[0]
        seen["flagged"] += int(out[3].sum())
        return out

    def numpy_path(self: Any, W: Any, tensions: Any, we: Any) -> Any:
        if seen["count"]:
            seen["numpy"] += np.shape(W)[0]
        return by_numpy(self, W, tensions, we)

    monkeypatch.setattr(_kernels_wrench, "wrench_margins", kernel)
    monkeypatch.setattr(conditions.WrenchCondition, "_by_numpy", numpy_path)
    yield seen


def _wrench_same(robot: CableRobot, P: Any, orient: Any, cond: Any, seen: dict[str, int]
                 ) -> Any:
    """The kernel condition against ``use_kernels=False``: verdicts and masks equal,
    margins to 1e-12 of the pose's scale; the numpy path completed the flagged poses only."""
    before = dict(seen)
    fast = cond.evaluate(robot, P, orient)
    seen["count"] = 0
    slow = conditions.WrenchCondition(cond.rws, cond.tensions, cond.gravity,
                                      cond.external_wrench, use_kernels=False).evaluate(
        robot, P, orient)
    seen["count"] = 1
    assert seen["kernel"] - before["kernel"] == P.shape[0]  # the kernel took the chunk
    flagged = seen["flagged"] - before["flagged"]
    assert seen["numpy"] - before["numpy"] == flagged  # infeasible poses need no numpy path
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    assert fast.violations is not None and slow.violations is not None
    np.testing.assert_array_equal(fast.violations, slow.violations)
    W = robot.wrench_matrix(P, orient)
    T = cond.limits(robot)
    lo, hi = np.asarray(T.lo), np.asarray(T.hi)
    we = np.zeros(W.shape[:2]) if cond.external_wrench is None else \
        np.broadcast_to(cond.external_wrench, W.shape[:2])
    if cond.gravity:
        we = we + robot.gravity_wrench(P, orient)
    rlo, rhi = np.asarray(cond.rws.lo), np.asarray(cond.rws.hi)
    c, h = (rlo + rhi) / 2, (rhi - rlo) / 2
    scale = (np.linalg.norm(W @ ((lo + hi) / 2), axis=1)
             + (np.linalg.norm(W, axis=1) * (hi - lo) / 2).sum(axis=1)
             + np.abs(c).sum() + h.sum() + np.linalg.norm(we, axis=1))
    np.testing.assert_array_less(np.abs(fast.margin - slow.margin), AGREE * scale)
    return slow


@pytest.mark.parametrize("name", list_robots())
def test_wrench_condition_masks_are_the_numpy_paths(name: str,
                                                     wrench_counts: dict[str, int],
                                                    random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(11)
    tl = np.asarray(robot.tension_limits)
    mixed = 0
    for batched in (False, True):
        P, orient = random_poses(robot, N, rng, batched)
        W = robot.wrench_matrix(P, orient)
        # an RWS at the median capacity so that the verdicts are mixed
        base = np.full(robot.n, 1.0)
        base[robot.dp:] *= 0.2
        cap = wrench.capacity_margin(W, Box(-base, base), Box(tl[:, 0], tl[:, 1]))
        s = max(float(np.median(cap)), 1e-3) + 1.0
        rws = Box(-s * base, s * base)
        ext = rng.normal(size=robot.n) * 0.05 * s
        for gravity in (False, True) if robot.mass is not None else (False,):
            for we in (None, ext, rng.normal(size=(N, robot.n)) * 0.05 * s):
                cond = workspace.wrench_condition(rws, gravity=gravity, external_wrench=we)
                slow = _wrench_same(robot, P, orient, cond, wrench_counts)
                mixed += bool(slow.feasible.any() and not slow.feasible.all())
                assert slow.violations[~slow.feasible].any(axis=1).all()
    assert mixed >= 2


def test_wrench_condition_masks_at_near_singular_poses(wrench_counts: dict[str, int],
                                                       random_poses: Callable[..., Any]) -> None:
    # a point mass a little off the plane of its four exit points (W of rank 2 in
    # the limit) and a CoGiRo whose attachments shrink to a point (no moment rows):
    # the kernel flags what it cannot certify, the numpy path decides it
    rng = np.random.default_rng(4)
    flat = CableRobot([[0, 0, 1], [2, 0, 1], [2, 2, 1], [0, 2, 1]], np.zeros((4, 3)), "3T",
                      tension_limits=np.tile([1.0, 100.0], (4, 1)))
    P = np.column_stack([0.2 + 1.6 * rng.random((N, 2)),
                         1.0 - np.logspace(-12, -1, N)])
    # below the plane every cable lifts: a small load, balanced only where z is far enough
    half = np.array([0.05, 0.05, 0.0])
    cond = workspace.wrench_condition(Box(-half, half), external_wrench=[0.0, 0.0, -1e-2])
    slow = _wrench_same(flat, P, None, cond, wrench_counts)
    assert slow.feasible.any() and not slow.feasible.all()
    assert 0 < wrench_counts["flagged"] < N  # both paths decide some of these poses
    cog = load_robot("cogiro")
    for s in (1e-7, 1e-4):
        small = CableRobot(cog.exit_points, np.asarray(cog.attachment_points) * s, "3R3T",
                           tension_limits=np.tile([1.0, 100.0], (8, 1)))
        Pc, orient = random_poses(cog, N, rng, batched=True)
        rws = Box(-np.array([5.0, 5.0, 5.0, 1e-3 * s, 1e-3 * s, 1e-3 * s]),
                  np.array([5.0, 5.0, 5.0, 1e-3 * s, 1e-3 * s, 1e-3 * s]))
        slow = _wrench_same(small, Pc, orient, workspace.wrench_condition(rws), wrench_counts)
        assert not slow.feasible.all()
