"""Everything downstream of a cable-major (Fortran-ordered) MRCV and violations mask.

A kernel sweep's ``mrcv`` and ``violations`` are the (N, m) views of (m, N) arrays.
The oracle is the same sweep on the numpy path (``use_kernels=False``: C-ordered
arrays): verdicts and masks equal, margins and MRCVs to 1e-12 of the pose's scale
(two correct float64 evaluations of one closed form); files, stores, Dask and the
reductions over orientations must give back the values of the local sweep, whatever
the layout.  The spies count the poses the kernel evaluated, so that a test whose
sweep quietly took the numpy path fails.
"""

from __future__ import annotations

import importlib
import io
from contextlib import redirect_stdout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from polycdpr import cli, workspace
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets.zonotope import Box
from polycdpr.workspace import WorkspaceResult, conditions

AGREE = 1e-12
SWEEP = importlib.import_module("polycdpr.workspace.sweep")


@pytest.fixture(scope="module")
def cog() -> CableRobot:
    return load_robot("cogiro")


def _poses(robot: CableRobot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.workspace_bounds, dtype=float).T
    P = lo + (hi - lo) * rng.random((n, 3))
    return P, Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.2).as_matrix()


RTS = Box(-np.full(6, 0.55), np.full(6, 0.55))  # mixed verdicts on CoGiRo


def _conds(kernels: bool, multi: bool) -> list[Any]:
    tc = workspace.twist_condition(RTS, use_kernels=kernels)
    if not multi:
        return [tc]
    return [tc, workspace.wrench_condition(Box(-np.full(6, 50.0), np.full(6, 50.0)),
                                           gravity=True, use_kernels=kernels),
            workspace.length_condition(np.tile([0.5, 13.2], (8, 1)))]


def _tol(key: str) -> float:
    """1e-12 of the scale of what ``key`` holds: m/s (CoGiRo's MRCVs and limits are
    below 10 m/s), N and N·m (an available wrench set of 8 cables of up to 5000 N,
    columns of norm below 2), or a margin over its condition's scale."""
    if key.startswith("wrench"):
        return AGREE * 2 * 8 * 5000.0
    return AGREE * (10.0 if key in ("mrcv", "twist_margin", "margin") else 100.0)


def _same(fast: WorkspaceResult, slow: WorkspaceResult, exact: bool = False,
          masks: bool = True) -> None:
    def tol(key: str) -> float:
        return 0.0 if exact else _tol(key)

    multi = len(slow.per_condition) > 1
    np.testing.assert_array_equal(fast.feasible, slow.feasible)
    np.testing.assert_allclose(fast.margin, slow.margin, rtol=0.0,
                               atol=tol("combined" if multi else slow.kind))
    assert sorted(fast.metrics) == sorted(slow.metrics)
    for key, value in slow.metrics.items():
        np.testing.assert_allclose(fast.metrics[key], value, rtol=0.0, atol=tol(key),
                                   err_msg=key)
    assert sorted(fast.per_condition) == sorted(slow.per_condition)
    for name, r in slow.per_condition.items():
        f = fast.per_condition[name]
        np.testing.assert_array_equal(f.feasible, r.feasible)
        if not masks:
            continue
        assert (f.violations is None) == (r.violations is None)
        if r.violations is not None:
            np.testing.assert_array_equal(f.violations, r.violations, err_msg=name)
    if masks and slow.violations is not None:
        np.testing.assert_array_equal(fast.violations, slow.violations)


@pytest.mark.parametrize("n,chunk", [(1, 7), (1023, 1025), (1024, 1025), (1025, 1025),
                                     (1025, 1024), (2049, 1025), (1030, 7)])
@pytest.mark.parametrize("multi", [False, True])
def test_sweeps_around_the_kernel_threshold_are_the_numpy_sweeps(
        cog: CableRobot, n: int, chunk: int, multi: bool, kernel_poses: list[int]) -> None:
    P, R = _poses(cog, n, seed=n + chunk)
    fast = workspace.sweep(cog, (P, R), _conds(True, multi), chunk_size=chunk)
    slow = workspace.sweep(cog, (P, R), _conds(False, multi), chunk_size=chunk)
    _same(fast, slow)
    if n >= conditions.KERNEL_MIN_POSES:
        assert slow.feasible.any() and not slow.feasible.all()  # a test that can fail
    # one condition takes big chunks; with others, chunks of chunk_size
    if n >= conditions.KERNEL_MIN_POSES and (not multi or chunk >= conditions.KERNEL_MIN_POSES):
        assert sum(kernel_poses) >= conditions.KERNEL_MIN_POSES
        assert fast.mrcv.flags.f_contiguous
    else:
        assert kernel_poses == []


def test_big_chunks_with_a_progress_report_and_an_odd_chunk_size(
        cog: CableRobot, monkeypatch: pytest.MonkeyPatch, kernel_poses: list[int]) -> None:
    # a first chunk of chunk_size poses, then KERNEL_CHUNK-sized ones (smaller with a
    # progress report): in place into cable-major arrays, the numpy sweep's values
    monkeypatch.setattr(SWEEP, "KERNEL_CHUNK", 3000)
    P, R = _poses(cog, 7001, seed=4)
    slow = workspace.sweep(cog, (P, R), _conds(False, False), chunk_size=1111)
    progress: list[Any] | None
    for progress in (None, []):
        calls: list[tuple[int, int]] | None = progress

        def report(done: int, total: int, calls: Any = calls) -> None:
            assert calls is not None
            calls.append((done, total))

        kernel_poses.clear()
        fast = workspace.sweep(cog, (P, R), _conds(True, False), chunk_size=1111,
                               progress=None if calls is None else report)
        _same(fast, slow)
        assert fast.mrcv.flags.f_contiguous and fast.violations is not None \
            and fast.violations.flags.f_contiguous
        if calls is None:
            assert kernel_poses == [1111, 3000, 2890]
        else:  # about 100 steps: chunks of chunk_size, the last one (335) numpy's
            assert kernel_poses == [1111] * 6
            assert calls[-1] == (7001, 7001)
    assert slow.feasible.any() and not slow.feasible.all()


def test_result_arrays_are_writeable_and_the_sweeps_own(cog: CableRobot,
                                                        kernel_poses: list[int]) -> None:
    P, R = _poses(cog, 1500, seed=5)
    one = workspace.sweep(cog, (P, R), _conds(True, False))
    two = workspace.sweep(cog, (P, R), _conds(True, False))
    ref_mrcv, ref_v = one.mrcv.copy(), np.array(one.violations)
    one.mrcv[:] = -1.0
    one.mrcv[3, 2] = 7.0
    assert one.violations is not None
    one.violations[:] = True
    assert one.mrcv[3, 2] == 7.0 and (np.delete(one.mrcv.ravel(), 3 * 8 + 2) == -1.0).all()
    np.testing.assert_array_equal(two.mrcv, ref_mrcv)
    np.testing.assert_array_equal(two.violations, ref_v)
    c = np.ascontiguousarray(two.mrcv)
    assert c.flags.c_contiguous and np.array_equal(c, ref_mrcv)
    assert kernel_poses == [1500, 1500]


def test_quantified_sweeps_over_orientations(cog: CableRobot, kernel_poses: list[int]) -> None:
    Os = Rotation.from_rotvec([[0, 0, 0], [0.15, 0, 0], [0, -0.15, 0.1]]).as_matrix()
    assert cog.workspace_bounds is not None
    g = workspace.grid(cog.workspace_bounds, [12, 10, 9], orientations=Os)  # 3240 poses
    for flag in ("for_all_orientations", "for_some_orientation"):
        fast = workspace.sweep(cog, g, _conds(True, True), chunk_size=1200, **{flag: True})
        slow = workspace.sweep(cog, g, _conds(False, True), chunk_size=1200, **{flag: True})
        _same(fast, slow)
        assert slow.feasible.any() and not slow.feasible.all()
    assert kernel_poses == [1200] * 4  # the last chunk of 840 poses is numpy's


@pytest.mark.parametrize("suffix", ["npz", "csv", "NPZ"])
def test_files_of_a_cable_major_result_read_back_exactly(cog: CableRobot, tmp_path: Path,
                                                         suffix: str) -> None:
    P, R = _poses(cog, 2100, seed=6)
    ws = workspace.sweep(cog, (P, R), _conds(True, True), chunk_size=1050)
    tw = ws.per_condition["twist"].violations
    assert ws.mrcv.flags.f_contiguous and tw is not None and tw.flags.f_contiguous
    path = ws.save(tmp_path / f"ws.{suffix}")
    back = WorkspaceResult.load(path)
    _same(back, ws, exact=True, masks=suffix != "csv")  # CSV has no masks
    buf = io.StringIO()
    with redirect_stdout(buf):
        assert cli.main(["show-result", str(path)]) == 0
    text = buf.getvalue()
    assert "max MRCV: " + ", ".join(
        f"cable {i + 1}: {v:.4g}" for i, v in enumerate(np.ascontiguousarray(ws.mrcv)
                                                       .max(axis=0))) in text
    if suffix != "csv":
        counts = np.count_nonzero(np.ascontiguousarray(tw), axis=0)
        worst = int(np.argmax(counts))
        assert f"cable {worst + 1} ({int(counts[worst])} poses)" in text


def test_dask_and_store_sweeps_of_kernel_chunks(cog: CableRobot, tmp_path: Path,
                                                kernel_poses: list[int]) -> None:
    pytest.importorskip("dask")
    pytest.importorskip("zarr")
    from polycdpr.workspace.distributed import read_store_arrays

    P, R = _poses(cog, 4100, seed=7)
    conds = _conds(True, True)
    # every chunk of 1025 poses through the kernel, locally as in the tasks
    local = workspace.sweep(cog, (P, R), conds, chunk_size=1025)
    slow = workspace.sweep(cog, (P, R), _conds(False, True), chunk_size=1025)
    _same(local, slow)
    threads = workspace.sweep(cog, (P, R), conds, chunk_size=1025, scheduler="threads")
    _same(threads, local)
    store = tmp_path / "s.zarr"
    stored = workspace.sweep(cog, (P, R), conds, chunk_size=1025, store=store)
    _same(stored, local)
    arrays = read_store_arrays(store)
    np.testing.assert_allclose(arrays["twist.metric.mrcv"], local.mrcv, rtol=0.0,
                               atol=AGREE * 10)
    np.testing.assert_array_equal(arrays["twist.violations"],
                                  local.per_condition["twist"].violations)
    assert sum(kernel_poses) >= 3 * 4100 - 3 * 1025
    assert slow.feasible.any() and not slow.feasible.all()


def test_grid_reshape_of_a_cable_major_mrcv(kernel_poses: list[int]) -> None:
    robot = load_robot("kntu-planar")
    assert robot.workspace_bounds is not None
    g = workspace.grid(robot.workspace_bounds, [41, 31], orientation=0.1)  # 1271 poses
    rts = Box(-np.full(3, 0.4), np.full(3, 0.4))
    fast = workspace.sweep(robot, g, workspace.twist_condition(rts))
    slow = workspace.sweep(robot, g, workspace.twist_condition(rts, use_kernels=False))
    assert fast.mrcv.flags.f_contiguous and kernel_poses == [1271]
    np.testing.assert_allclose(fast.reshape(fast.mrcv), slow.reshape(slow.mrcv), rtol=0.0,
                               atol=AGREE * 10)
    assert fast.reshape(fast.mrcv).shape == (41, 31, 4)
    np.testing.assert_array_equal(fast.reshape(fast.mrcv)[..., 2],
                                  fast.reshape(fast.mrcv[:, 2]))
    np.testing.assert_array_equal(fast.labels(), slow.labels())


@dataclass(frozen=True)
class _Below:
    """A condition with a per-pose input (a height limit per pose) it also reports as a
    metric: the documented ``n_poses`` / ``for_rows`` pattern."""

    limit: np.ndarray
    rows: Any = None  # set by for_rows (a sweep calls it before each chunk)
    name: str = "below"
    units: str = "m"
    method: str = "height"
    metric_names: tuple[str, ...] = ("limit",)
    constraint: str = "height"

    @property
    def n_poses(self) -> int:
        return len(self.limit)

    def for_rows(self, rows: slice) -> _Below:
        return _Below(self.limit, rows)

    def evaluate(self, robot: Any, positions: Any, orientation: Any) -> Any:
        assert self.rows is not None
        lim = self.limit[self.rows]
        margin = lim - np.asarray(positions)[:, 2]
        return conditions.ConditionResult(margin >= 0, margin, None, self.method,
                                          metrics={"limit": lim})

    def margin_scale(self, robot: Any) -> float:
        return 1.0

    def describe(self, robot: Any) -> dict[str, Any]:
        return {"name": self.name}


@pytest.mark.parametrize("scheduler", [None, "threads"])
def test_writing_into_a_result_leaves_the_conditions_inputs_alone(
        cog: CableRobot, scheduler: str | None) -> None:
    # a one-chunk sweep adopts a chunk's own arrays without a copy; a view of a
    # condition's per-pose input is not its own (writing into the result would
    # change the condition, and the next sweep's verdicts)
    if scheduler is not None:
        pytest.importorskip("dask")
    P = np.column_stack([np.zeros(50), np.zeros(50), np.linspace(1.0, 3.0, 50)])
    cond = _Below(np.full(50, 2.0))
    first = workspace.sweep(cog, (P, np.eye(3)), cond, scheduler=scheduler)
    assert 0 < first.feasible.sum() < 50
    assert not np.shares_memory(first.metrics["limit"], cond.limit)
    first.metrics["limit"][:] = -1.0
    again = workspace.sweep(cog, (P, np.eye(3)), cond, scheduler=scheduler)
    np.testing.assert_array_equal(again.feasible, first.feasible)
    np.testing.assert_array_equal(cond.limit, 2.0)


def test_a_one_chunk_kernel_sweep_keeps_the_kernels_arrays(cog: CableRobot,
                                                           kernel_poses: list[int]) -> None:
    # the kernel's fresh cable-major MRCV is the sweep's own: adopted, not copied
    seen: list[Any] = []
    real = conditions.TwistCondition._by_kernel

    def spy(self: Any, *args: Any, **kw: Any) -> Any:
        res = real(self, *args, **kw)
        assert res is not None
        seen.append(res.metrics["mrcv"])
        return res

    P, R = _poses(cog, 1500, seed=8)
    mp = pytest.MonkeyPatch()
    with mp.context() as m:
        m.setattr(conditions.TwistCondition, "_by_kernel", spy)
        ws = workspace.sweep(cog, (P, R), _conds(True, False))
    assert kernel_poses == [1500] and ws.mrcv is seen[0] and ws.mrcv.flags.f_contiguous
