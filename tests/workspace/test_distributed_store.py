"""Compact zarr stores of sweeps: bit-packed verdicts and masks, float64 or float32
margins.  The oracle is the local sweep without a store: verdicts bit for bit, float64
margins bit for bit, float32 margins its exact float32 rounding."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("dask")
zarr = pytest.importorskip("zarr")

from polycdpr import workspace  # noqa: E402
from polycdpr.errors import InvalidInputError  # noqa: E402
from polycdpr.robot import CableRobot, load_robot  # noqa: E402
from polycdpr.sets import Box  # noqa: E402
from polycdpr.workspace.distributed import _blocks, read_store_arrays  # noqa: E402

RTS3 = Box([-0.5, -0.5, -1.2], [0.5, 0.5, 1.2])
RTS_MIXED = Box([-0.6, -0.6, -1.44], [0.6, 0.6, 1.44])  # 30% of the poses feasible
RWS3 = Box([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5])
CONDS: list[workspace.Condition] = [workspace.twist_condition(RTS3),
                                    workspace.wrench_condition(RWS3)]
#: float32 rounds to nearest: a relative error of at most half its epsilon
HALF_ULP32 = float(np.finfo(np.float32).eps) / 2


@pytest.fixture(scope="module")
def robot() -> CableRobot:
    return load_robot("kntu-planar")


def _grid(robot: CableRobot, shape: list[int], **kw: Any) -> workspace.LazyGrid:
    assert robot.workspace_bounds is not None
    return workspace.lazy_grid(robot.workspace_bounds, shape, **kw)


def _f32(a: np.ndarray) -> np.ndarray:
    return a.astype(np.float32).astype(np.float64)


def test_verdicts_and_masks_are_bit_packed_and_read_back_exactly(
        robot: CableRobot, tmp_path: Path) -> None:
    g = _grid(robot, [13, 7])  # 91 poses: chunks of 16, a short last one of 11
    local = workspace.sweep(robot, g, CONDS, chunk_size=16)
    assert 0 < np.count_nonzero(local.feasible) < len(g)  # both verdicts occur
    path = tmp_path / "ws.zarr"
    ws = workspace.sweep(robot, g, CONDS, chunk_size=16, store=path)
    root = zarr.open_group(path, mode="r")
    n_chunks = -(-91 // 16)
    # one row of packed bytes per chunk: 16 verdicts in 2 bytes, 16 x 8 mask bits in 16
    assert root["twist.feasible"].dtype == np.uint8
    assert root["twist.feasible"].shape == (n_chunks, 2)
    mask = local.per_condition["twist"].violations
    assert mask is not None
    width = mask.shape[1]
    assert root["twist.violations"].shape == (n_chunks, -(-16 * width // 8))
    assert root["twist.margin"].dtype == np.float64
    got = read_store_arrays(path)
    for name in ("twist", "wrench"):
        ref = local.per_condition[name]
        assert got[f"{name}.feasible"].dtype == np.bool_
        assert np.array_equal(got[f"{name}.feasible"], ref.feasible)
        assert np.array_equal(got[f"{name}.margin"], ref.margin)
        assert ref.violations is not None
        assert np.array_equal(got[f"{name}.violations"], ref.violations)
    assert np.array_equal(got["twist.metric.mrcv"], local.metrics["mrcv"])
    assert np.array_equal(ws.feasible, local.feasible)
    assert np.array_equal(ws.margin, local.margin)
    # the bits themselves: the packed bytes of the first chunk are numpy's packbits
    first = np.asarray(root["twist.feasible"][0])
    assert np.array_equal(first, np.packbits(local.per_condition["twist"].feasible[:16]))


@pytest.mark.parametrize("scheduler", [None, "threads"])
def test_float32_store_keeps_the_verdicts_and_rounds_the_margins(
        robot: CableRobot, tmp_path: Path, scheduler: str | None) -> None:
    g = _grid(robot, [12, 9])
    local = workspace.sweep(robot, g, CONDS, chunk_size=20)
    path = tmp_path / "ws.zarr"
    for run in range(2):  # written, then read back from the complete store
        ws = workspace.sweep(robot, g, CONDS, chunk_size=20, store=path,
                             store_dtype="float32", scheduler=scheduler)
        assert zarr.open_group(path, mode="r")["twist.margin"].dtype == np.float32
        assert np.array_equal(ws.feasible, local.feasible), run
        for name in ("twist", "wrench"):
            a, b = local.per_condition[name], ws.per_condition[name]
            assert np.array_equal(a.feasible, b.feasible)
            assert b.margin.dtype == np.float64
            assert np.array_equal(b.margin, _f32(a.margin))
            assert np.all(np.abs(b.margin - a.margin) <= HALF_ULP32 * np.abs(a.margin))
        assert np.array_equal(ws.metrics["mrcv"], _f32(local.metrics["mrcv"]))
        # the conjunction's margin: float32 per condition, then the exact float64 division
        err = np.abs(ws.margin - local.margin)
        assert np.all(err <= 2 * HALF_ULP32 * np.abs(local.margin))
        assert np.any(ws.margin != local.margin)  # float32 did round something


def test_float32_store_quantified_over_orientations(robot: CableRobot,
                                                    tmp_path: Path) -> None:
    g = _grid(robot, [7, 5], orientations=[-0.3, 0.0, 0.3])
    local = workspace.sweep(robot, g, CONDS, chunk_size=21, for_all_orientations=True)
    ws = workspace.sweep(robot, g, CONDS, chunk_size=21, for_all_orientations=True,
                         store=tmp_path / "q.zarr", store_dtype=np.float32)
    assert np.array_equal(ws.feasible, local.feasible)
    assert np.array_equal(ws.margin, _f32(local.margin))
    assert np.array_equal(ws.metrics["orientation_index"], local.metrics["orientation_index"])
    assert ws.metrics["orientation_index"].dtype == np.int64
    # K = 3 orientations: the index is stored in one byte
    root = zarr.open_group(tmp_path / "q.zarr", mode="r")
    assert root["_quantified.orientation_index"].dtype == np.uint8


class _Tiny:
    """The twist condition with margins squeezed to ±1e-50 (both below float32's
    smallest subnormal) and 1e-50 · 10^k: float32 rounds the smallest to ±0."""

    def __init__(self, inner: Any, scale: float = 1e-50) -> None:
        self.inner, self.scale = inner, scale

    def __getattr__(self, name: str) -> Any:
        if name in ("inner", "scale") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def evaluate(self, robot: Any, P: Any, ori: Any) -> Any:
        res = self.inner.evaluate(robot, P, ori)
        sign = np.where(res.feasible, 1.0, -1.0)
        res.margin[:] = sign * self.scale * 10.0 ** (np.arange(res.margin.size) % 5)
        return res


def test_float32_rounding_never_flips_a_verdict(robot: CableRobot, tmp_path: Path) -> None:
    g = _grid(robot, [10, 8])
    cond = _Tiny(workspace.twist_condition(RTS_MIXED))
    local = workspace.sweep(robot, g, cond, chunk_size=16)
    assert 0 < np.count_nonzero(local.feasible) < len(g)
    ws = workspace.sweep(robot, g, cond, chunk_size=16, store=tmp_path / "t.zarr",
                         store_dtype="float32")
    assert np.count_nonzero(ws.margin == 0.0) > 0  # rounded to zero, sign lost or not
    assert np.array_equal(ws.feasible, local.feasible)
    # a margin float32 cannot hold is refused, not stored as infinite
    big = _Tiny(workspace.twist_condition(RTS_MIXED), scale=1e39)
    with pytest.raises(InvalidInputError, match=r"store_dtype: float32 cannot hold"):
        workspace.sweep(robot, g, big, chunk_size=16, store=tmp_path / "b.zarr",
                        store_dtype="float32")
    ws = workspace.sweep(robot, g, big, chunk_size=16, store=tmp_path / "b64.zarr")
    assert np.array_equal(ws.margin, workspace.sweep(robot, g, big, chunk_size=16).margin)


def test_store_dtype_is_checked(robot: CableRobot, tmp_path: Path) -> None:
    g = _grid(robot, [4, 3])
    for bad in ("int8", "float16", None, True, "nonsense", 3):
        with pytest.raises(InvalidInputError, match="store_dtype"):
            workspace.sweep(robot, g, CONDS, store=tmp_path / "x.zarr", store_dtype=bad)
    with pytest.raises(InvalidInputError, match=r"store_dtype .* give store="):
        workspace.sweep(robot, g, CONDS, store_dtype="float32")
    with pytest.raises(InvalidInputError, match="store_dtype"):
        workspace.twist_feasible_workspace(robot, g, RTS3, store_dtype="float32")
    path = tmp_path / "ws.zarr"
    workspace.sweep(robot, g, CONDS, store=path)
    with pytest.raises(InvalidInputError, match="another sweep"):
        workspace.sweep(robot, g, CONDS, store=path, store_dtype="float32")
    with pytest.raises(InvalidInputError, match="not a polycdpr sweep store"):
        read_store_arrays(tmp_path / "nothing.zarr")


def test_tasks_partition_the_chunks() -> None:
    chunks = [slice(k * 1000, (k + 1) * 1000) for k in range(1000)]
    for n, threads in ((1000, 2), (1000, 7), (10, 2), (3, 4), (1, 1)):
        todo = list(range(0, 2 * n, 2))[:n]  # a resumed sweep: not contiguous
        blocks = _blocks(todo, chunks, threads)
        assert [i for b in blocks for i in b] == todo
        sizes = {len(b) for b in blocks}
        assert max(sizes) - min(sizes) <= 1
        assert len(blocks) == min(n, max(len(blocks), 4 * threads))
        if n >= 4 * threads:
            assert len(blocks) % threads == 0
    assert _blocks([], chunks, 2) == []
    assert _blocks([4, 5], chunks, None) == [[4], [5]]


def test_cli_float32_store(tmp_path: Path) -> None:
    from polycdpr import cli

    def run(name: str, *extra: str) -> dict[str, np.ndarray]:
        out = tmp_path / f"{name}.npz"
        assert cli.main(["workspace", "kntu-planar", "--rts=-0.5:0.5,-0.5:0.5,-1:1",
                         "--grid", "9x7", "--quiet", "--out", str(out), *extra]) == 0
        with np.load(out) as f:
            return {k: f[k] for k in f.files if k != "header"}

    plain = run("plain")
    got = run("f32", "--store", str(tmp_path / "ws.zarr"), "--store-dtype", "float32")
    assert np.array_equal(got["feasible"], plain["feasible"])
    assert np.array_equal(got["margin"], _f32(plain["margin"]))
    assert np.array_equal(got["mrcv"], _f32(plain["mrcv"]))
    assert cli.main(["workspace", "kntu-planar", "--rts", "1", "--grid", "3x3",
                     "--store-dtype", "float32"]) == 2
