"""Sweeps on Dask and through a resumable zarr store, and design sweeps: the oracle is
the local sweep (bit for bit) and a loop of local sweeps."""

from __future__ import annotations

import itertools
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")
pytest.importorskip("zarr")

from polycdpr import workspace  # noqa: E402
from polycdpr.errors import InvalidInputError  # noqa: E402
from polycdpr.robot import CableRobot, load_robot  # noqa: E402
from polycdpr.sets import Box  # noqa: E402

RTS3 = Box([-0.5, -0.5, -1.2], [0.5, 0.5, 1.2])
RWS3 = Box([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5])
CONDS: list[workspace.Condition] = [workspace.twist_condition(RTS3),
                                    workspace.wrench_condition(RWS3)]


def _bounds(robot: CableRobot) -> np.ndarray:
    assert robot.workspace_bounds is not None
    return robot.workspace_bounds


@pytest.fixture(scope="module")
def robot() -> CableRobot:
    return load_robot("kntu-planar")


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as c:
        yield c


def _same(a: workspace.WorkspaceResult, b: workspace.WorkspaceResult) -> None:
    """Bit for bit: verdicts, margins, metrics, violations, methods."""
    assert np.array_equal(a.feasible, b.feasible)
    assert a.margin.dtype == b.margin.dtype == np.float64
    assert np.array_equal(a.margin, b.margin)
    assert a.metrics.keys() == b.metrics.keys()
    for key in a.metrics:
        assert np.array_equal(a.metrics[key], b.metrics[key]), key
    assert a.per_condition.keys() == b.per_condition.keys()
    for key, pa in a.per_condition.items():
        pb = b.per_condition[key]
        assert pa.method == pb.method
        assert np.array_equal(pa.feasible, pb.feasible)
        assert np.array_equal(pa.margin, pb.margin)
        if pa.violations is None:
            assert pb.violations is None
        else:
            assert pb.violations is not None
            assert np.array_equal(pa.violations, pb.violations)
    assert a.kind == b.kind and a.units == b.units and a.method == b.method


class Counting:
    """A condition that counts the chunks it evaluates, and fails from row ``fail_from``
    on (an interrupted sweep)."""

    lock = threading.Lock()

    def __init__(self, inner: Any, counter: list[int], fail_from: int | None = None,
                 rows: slice | None = None) -> None:
        self.inner, self.counter, self.fail_from, self.rows = inner, counter, fail_from, rows

    def __getattr__(self, name: str) -> Any:
        if name in ("inner", "counter", "fail_from", "rows") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def for_rows(self, rows: slice) -> Counting:
        inner = self.inner.for_rows(rows) if hasattr(self.inner, "for_rows") else self.inner
        return Counting(inner, self.counter, self.fail_from, rows)

    def evaluate(self, robot: Any, P: Any, ori: Any) -> Any:
        assert self.rows is not None
        if self.fail_from is not None and self.rows.start >= self.fail_from:
            time.sleep(0.05)  # let the chunks before the cut finish first, usually
            raise RuntimeError("worker lost")
        with self.lock:
            self.counter[0] += 1
        return self.inner.evaluate(robot, P, ori)


@pytest.mark.parametrize("scheduler", ["threads", "client"])
def test_dask_sweep_is_the_local_sweep(robot: CableRobot, client: Any,
                                       scheduler: str) -> None:
    sch = client if scheduler == "client" else scheduler
    g = workspace.lazy_grid(_bounds(robot), [11, 7])  # 77 poses, a short last chunk
    _same(workspace.sweep(robot, g, CONDS, chunk_size=16),
          workspace.sweep(robot, g, CONDS, chunk_size=16, scheduler=sch))
    one = workspace.twist_condition(RTS3)
    _same(workspace.sweep(robot, g, one, chunk_size=10),
          workspace.sweep(robot, g, one, chunk_size=10, scheduler=sch))


def test_dask_quantified_sweep_and_per_pose_inputs(robot: CableRobot, client: Any,
                                                   tmp_path: Path) -> None:
    g = workspace.lazy_grid(_bounds(robot), [6, 5], orientations=[-0.3, 0.0, 0.3])
    for flag in ("for_all_orientations", "for_some_orientation"):
        local = workspace.sweep(robot, g, CONDS, chunk_size=20, **{flag: True})
        _same(local, workspace.sweep(robot, g, CONDS, chunk_size=20, scheduler=client,
                                     **{flag: True}))
        _same(local, workspace.sweep(robot, g, CONDS, chunk_size=20, scheduler=client,
                                     store=tmp_path / f"{flag}.zarr", **{flag: True}))
    # positions (N, dp) with one external wrench per pose: each task gets its rows
    P = workspace.grid(_bounds(robot), [5, 4]).positions
    we = np.random.default_rng(3).uniform(-1.0, 1.0, (P.shape[0], 3))
    cond: list[workspace.Condition] = [
        workspace.twist_condition(RTS3), workspace.wrench_condition(RWS3, external_wrench=we)]
    _same(workspace.sweep(robot, P, cond, chunk_size=6, orientation=0.1),
          workspace.sweep(robot, P, cond, chunk_size=6, orientation=0.1, scheduler=client))


@pytest.mark.parametrize("scheduler", [None, "threads", "client"])
def test_interrupted_sweep_resumes_with_the_missing_chunks(
        robot: CableRobot, client: Any, tmp_path: Path, scheduler: str | None) -> None:
    sch = client if scheduler == "client" else scheduler
    g = workspace.lazy_grid(_bounds(robot), [10, 8])  # 80 poses, 10 chunks of 8
    store = tmp_path / "ws.zarr"
    local = workspace.sweep(robot, g, CONDS, chunk_size=8)
    first = [0]
    with pytest.raises(RuntimeError, match="worker lost"):
        workspace.sweep(robot, g, [Counting(CONDS[0], first, fail_from=32), CONDS[1]],
                        chunk_size=8, store=store, scheduler=sch)
    import zarr

    done = zarr.open_group(store, mode="r")["_done"]
    assert isinstance(done, zarr.Group)
    marked = sorted(int(k) for k in done.array_keys())
    # none at or past the cut is marked; the sequential run marks every chunk before it
    # (a Dask run stops at its first failure, with some of them done)
    assert set(marked) <= {0, 1, 2, 3}
    if scheduler is None:
        # 4 chunks and the probe of the first position that lays out a new store
        assert marked == [0, 1, 2, 3] and first[0] == 4 + 1
    again = [0]
    seen: list[tuple[int, int]] = []
    resumed = workspace.sweep(robot, g, [Counting(CONDS[0], again), CONDS[1]], chunk_size=8,
                              store=store, scheduler=sch,
                              progress=lambda d, t: seen.append((d, t)))
    assert again[0] == 10 - len(marked)  # only the missing chunks
    # fed as the tasks finish: from the chunks already done, a task (1 or 2 chunks of
    # 8 poses x 2 conditions) at a time, to all of them
    steps = [d for d, _ in seen]
    assert seen[-1] == (160, 160) and all(t == 160 for _, t in seen)
    assert steps[0] - len(marked) * 16 in (16, 32)
    assert all(b - a in (16, 32) for a, b in itertools.pairwise(steps))
    _same(local, resumed)
    # a complete store: nothing computed, the results read back
    third = [0]
    _same(local, workspace.sweep(robot, g, [Counting(CONDS[0], third), CONDS[1]],
                                 chunk_size=8, store=store, scheduler=sch))
    assert third[0] == 0


def test_a_store_refuses_another_sweep(robot: CableRobot, tmp_path: Path) -> None:
    g = workspace.lazy_grid(_bounds(robot), [6, 4])
    store = tmp_path / "ws.zarr"
    workspace.sweep(robot, g, CONDS, chunk_size=8, store=store)
    for size, poses in ((6, g), (8, workspace.lazy_grid(_bounds(robot), [6, 5]))):
        with pytest.raises(InvalidInputError, match=r"store: .* another sweep"):
            workspace.sweep(robot, poses, CONDS, chunk_size=size, store=store)
    moved = CableRobot(robot.exit_points * 1.01, robot.attachment_points,
                       velocity_limits=robot.velocity_limits,
                       tension_limits=robot.tension_limits, name=robot.name)
    with pytest.raises(InvalidInputError, match="store"):
        workspace.sweep(moved, g, CONDS, chunk_size=8, store=store)
    P = workspace.grid(_bounds(robot), [6, 4]).positions
    for k, we in enumerate((np.zeros((24, 3)), np.full((24, 3), 0.5))):
        cond = [workspace.wrench_condition(RWS3, external_wrench=we)]
        if k == 0:
            workspace.sweep(robot, P, cond, chunk_size=8, store=tmp_path / "we.zarr")
        else:  # the same description ("per pose (24, 3)"), other wrenches
            with pytest.raises(InvalidInputError, match="another sweep"):
                workspace.sweep(robot, P, cond, chunk_size=8, store=tmp_path / "we.zarr")
    with pytest.raises(InvalidInputError, match="store"):
        workspace.sweep(robot, g, CONDS, store=3)


def test_bad_scheduler_and_missing_extra(robot: CableRobot,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    g = workspace.lazy_grid(_bounds(robot), [3, 3])
    with pytest.raises(InvalidInputError, match="scheduler"):
        workspace.sweep(robot, g, CONDS, scheduler=42)
    monkeypatch.setitem(sys.modules, "dask", None)
    with pytest.raises(ImportError, match=r"polycdpr\[dask\]"):
        workspace.sweep(robot, g, CONDS, scheduler="threads")


def _make(base: CableRobot, scale: float) -> CableRobot:
    return CableRobot(base.exit_points * scale, base.attachment_points,
                      velocity_limits=base.velocity_limits, tension_limits=base.tension_limits)


@pytest.mark.parametrize("scheduler", [None, "threads", "client"])
def test_design_sweep_is_a_loop_of_sweeps(robot: CableRobot, client: Any,
                                          scheduler: str | None) -> None:
    sch = client if scheduler == "client" else scheduler
    scales = [0.8, 1.0, 1.25]
    g = workspace.grid(_bounds(robot), [7, 6])

    def make(s: float) -> CableRobot:
        return _make(robot, s)

    table = workspace.design_sweep(make, scales, g, CONDS, scheduler=sch, chunk_size=10)
    assert len(table) == 3 and table.n_poses == 42 and table.parameters == scales
    for j, s in enumerate(scales):
        ws = workspace.sweep(make(s), g, CONDS)
        assert table.feasible_fraction[j] == np.count_nonzero(ws.feasible) / 42
        assert table.min_margin[j] == ws.margin.min()
        assert table.median_margin[j] == np.median(ws.margin)
    assert table.units == ws.units
    assert len(set(table.feasible_fraction.tolist())) > 1  # the candidates differ
    assert table.best() == int(np.lexsort((table.median_margin, table.feasible_fraction))[-1])
    with pytest.raises(InvalidInputError, match="make_robot"):
        workspace.design_sweep(3, scales, g, CONDS)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="store"):
        workspace.design_sweep(make, scales, g, CONDS, store="x.zarr")


@pytest.mark.slow
def test_process_workers_by_address_write_the_store(robot: CableRobot, tmp_path: Path) -> None:
    """Worker processes: the context is pickled, the poses generated and the store
    written in other processes; the client is opened from the scheduler's address."""
    g = workspace.lazy_grid(_bounds(robot), [12, 9], orientations=[-0.2, 0.0, 0.2])
    local = workspace.sweep(robot, g, CONDS, chunk_size=60, for_all_orientations=True)
    from polycdpr.workspace.distributed import WORKER_ENV, WORKER_PRE_SPAWN_ENV, local_cluster

    with local_cluster(2, dashboard_address=":0") as cluster:
        for store in (None, tmp_path / "ws.zarr"):
            _same(local, workspace.sweep(robot, g, CONDS, chunk_size=60,
                                         for_all_orientations=True, store=store,
                                         scheduler=cluster.scheduler_address))
        with distributed.Client(cluster) as c:
            # the malloc settings reached the workers before they started
            keys = [*WORKER_ENV, *WORKER_PRE_SPAWN_ENV]
            env = c.run(lambda: {k: __import__("os").environ.get(k) for k in keys})
        assert len(env) == 2
        for got in env.values():
            assert got == {**WORKER_ENV, **WORKER_PRE_SPAWN_ENV}
    with pytest.raises(InvalidInputError, match="n_workers"):
        local_cluster(0)


def _cli_results(tmp_path: Path, name: str, *extra: str) -> dict[str, Any]:
    from polycdpr import cli

    out = tmp_path / f"{name}.npz"
    assert cli.main(["workspace", "kntu-planar", "--twist", "--wrench",
                     "--rts=-0.5:0.5,-0.5:0.5,-1:1", "--rws", "2,2", "--grid", "9x7",
                     "--quiet", "--out", str(out), *extra]) == 0
    with np.load(out) as f:
        return {k: f[k] for k in f.files if k != "header"}


def test_cli_store_resumes_to_the_same_results(tmp_path: Path) -> None:
    plain = _cli_results(tmp_path, "plain")
    store = str(tmp_path / "ws.zarr")
    for run in ("first", "again"):
        got = _cli_results(tmp_path, run, "--store", store)
        assert got.keys() == plain.keys()
        for key, value in plain.items():
            assert np.array_equal(value, got[key]), key
    from polycdpr import cli

    assert cli.main(["workspace", "kntu-planar", "--rts", "1", "--grid", "3x3",
                     "--workers", "0"]) == 2


@pytest.mark.slow
def test_cli_local_cluster(tmp_path: Path) -> None:
    plain = _cli_results(tmp_path, "plain")
    got = _cli_results(tmp_path, "workers", "--workers", "2")
    for key, value in plain.items():
        assert np.array_equal(value, got[key]), key


def test_an_empty_pose_set_through_a_store(robot: CableRobot, tmp_path: Path) -> None:
    P = np.empty((0, 2))
    cond = workspace.twist_condition(RTS3)
    local = workspace.sweep(robot, P, cond, orientation=0.0)
    for k, sch in enumerate((None, "threads")):
        _same(local, workspace.sweep(robot, P, cond, orientation=0.0, scheduler=sch,
                                     store=tmp_path / f"e{k}.zarr"))
