"""Benchmark: a 6-D sweep on a Dask LocalCluster against the local sweep; memory; resume.

Run ``python benchmarks/bench_dask.py [--positions 40] [--orientations 5] [--chunk 65536]
[--workers 2] [--repeat 3]``, or ``--huge`` for the >= 10^8-pose sweep
(``--positions 93 --orientations 5 --chunk 262144``: 93^3 positions x 5^3 orientations
= 1.005e8 poses; the bigger chunks make the store's files fewer).

CoGiRo (3R3T, 8 cables), a lazy grid of ``positions^3`` positions in x in [-5, 5],
y in [-3.5, 3.5], z in [0.5, 4.5] m times ``orientations^3`` roll/pitch/yaw in
[-0.2, 0.2] rad, the box RTS ``|v_k| <= 0.5 m/s, |ω_k| <= 0.5 rad/s`` against the box
ACVS ``±1.75 m/s`` (the fused twist kernel), quantified for all orientations (the
total orientation workspace: one verdict, margin, orientation index and MRCV per
position).

* local: ``workspace.sweep`` in this process (its kernels on every core);
* dask: the same on ``polycdpr.workspace.distributed.local_cluster(--workers)``
  (worker processes of one thread and one numba thread each), without a store (the
  tasks' arrays come back) and with a float32 zarr store (the workers write it and
  return no arrays; the client reads it back at the end);
  both settings are warmed up (kernels loaded) before timing, and the local and the
  Dask runs alternate ``--repeat`` times, each ratio printed and their median;
* memory (``--huge``): the peak resident set (``VmHWM``, reset before each run) of
  each worker process and of the client (which hosts the scheduler and holds the
  results), for a tenth of the poses and for all of them;
* resume: a sweep into a new store stopped after about half of its chunks (a
  condition that raises from the middle row on, as a lost job would stop it), then
  run again: the chunks the restart computes are counted from the store's markers.

Verdicts are compared with the local ones bit for bit; margins bit for bit (float64)
or as the float32 rounding of the local ones (float32 store).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np


class _Stop:
    """The twist condition, failing on the chunks from row ``cut`` on."""

    def __init__(self, inner: Any, cut: int, rows: slice | None = None) -> None:
        self.inner, self.cut, self.rows = inner, cut, rows

    def __getattr__(self, name: str) -> Any:
        if name in ("inner", "cut", "rows") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def for_rows(self, rows: slice) -> _Stop:
        return _Stop(self.inner, self.cut, rows)

    def evaluate(self, robot: Any, P: Any, ori: Any) -> Any:
        if self.rows is not None and self.rows.start >= self.cut:
            raise RuntimeError("stopped")
        return self.inner.evaluate(robot, P, ori)


def _status(key: str) -> int:
    """A field of /proc/self/status in bytes (Linux)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    return -1


def _reset_peak() -> None:
    """Reset this process' VmHWM to its current resident set (Linux >= 4.0)."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def _peak() -> int:
    return _status("VmHWM")


def _mib(b: float) -> str:
    return f"{b / 2**20:.0f} MiB"


def _same(a: Any, b: Any, f32: bool = False) -> bool:
    if not np.array_equal(a.feasible, b.feasible):
        return False
    if f32:
        return bool(np.array_equal(b.margin, a.margin.astype(np.float32).astype(np.float64)))
    return bool(np.array_equal(a.margin, b.margin))


def _store_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main() -> None:
    import zarr
    from distributed import Client

    from polycdpr import load_robot, workspace
    from polycdpr.workspace.distributed import local_cluster

    ap = argparse.ArgumentParser()
    ap.add_argument("--positions", type=int, default=None)
    ap.add_argument("--orientations", type=int, default=5)
    ap.add_argument("--chunk", type=int, default=None, help="65536, or 262144 with --huge")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--huge", action="store_true",
                    help="the >= 1e8-pose sweep with memory and resume (one timed run each)")
    a = ap.parse_args()
    positions = a.positions or (93 if a.huge else 40)
    a.chunk = a.chunk or (262144 if a.huge else 65536)
    repeat = 1 if a.huge else a.repeat

    from polycdpr.sets import Box

    robot = load_robot("cogiro")
    rot = workspace.orientation_grid([[-0.2, 0.2, a.orientations]] * 3)
    box = [[-5, 5], [-3.5, 3.5], [0.5, 4.5]]

    def grid(p: int) -> Any:
        return workspace.lazy_grid(box, [p] * 3, orientations=rot)

    g = grid(positions)
    cond = workspace.twist_condition(Box([-0.5] * 6, [0.5] * 6),
                                     Box([-1.75] * 8, [1.75] * 8))
    opts = {"chunk_size": a.chunk, "for_all_orientations": True}
    n = len(g)
    print(f"{n:.4g} poses ({positions}^3 positions x {a.orientations}^3 orientations), "
          f"chunk {a.chunk}, {a.workers} workers, twist TFW (box RTS, box ACVS, fused "
          f"kernel), for all orientations; {os.cpu_count()} cores")
    warm = grid(4)
    workspace.sweep(robot, warm, cond, **opts)  # the kernels loaded, as in the workers
    with local_cluster(a.workers, dashboard_address=":0") as cluster, \
            Client(cluster) as client, tempfile.TemporaryDirectory() as tmp:
        workspace.sweep(robot, warm, cond, scheduler=client, for_all_orientations=True,
                        chunk_size=max(len(warm) // (4 * a.workers), 1))

        rest: dict[str, Any] = {}

        def reset() -> None:
            _reset_peak()
            client.run(_reset_peak)
            # what the processes hold before the run (interpreter, numba, dask, memory
            # malloc keeps for reuse)
            rest["workers"] = list(client.run(_status, "VmRSS").values())
            rest["client"] = _status("VmRSS")

        def peaks() -> tuple[list[int], int]:
            return list(client.run(_peak).values()), _peak()

        ratios, ratios_store = [], []
        local = None
        for r in range(repeat):
            reset()
            t = time.perf_counter()
            local = workspace.sweep(robot, g, cond, **opts)
            t_local = time.perf_counter() - t
            local_peak = _peak()
            line = f"[{r + 1}] local {t_local:.2f} s ({n / t_local:.3g} poses/s)"
            if not a.huge:
                t = time.perf_counter()
                ws = workspace.sweep(robot, g, cond, scheduler=client, **opts)
                t_dask = time.perf_counter() - t
                ratios.append(t_local / t_dask)
                line += (f" | dask {t_dask:.2f} s ({n / t_dask:.3g}/s, local/dask "
                         f"{ratios[-1]:.2f}, identical {_same(local, ws)})")
            store = Path(tmp) / f"run{r}.zarr"
            reset()
            t = time.perf_counter()
            ws = workspace.sweep(robot, g, cond, scheduler=client, store=store,
                                 store_dtype="float32", **opts)
            t_store = time.perf_counter() - t
            w_peak, c_peak = peaks()
            ratios_store.append(t_local / t_store)
            line += (f" | dask+store {t_store:.2f} s ({n / t_store:.3g}/s, local/dask "
                     f"{ratios_store[-1]:.2f}, verdicts identical, margins the float32 "
                     f"rounding: {_same(local, ws, f32=True)})")
            print(line, flush=True)
        if ratios:
            print(f"median time ratio local/dask: {statistics.median(ratios):.2f} "
                  f"(without a store), {statistics.median(ratios_store):.2f} (float32 store)")
        assert local is not None
        n_pos = n // a.orientations ** 3
        held = local.feasible.nbytes + local.margin.nbytes + sum(
            v.nbytes for v in local.metrics.values())
        print(f"store: {_mib(_store_bytes(store))} on disk for {n_pos} positions (float32 "
              f"margins and MRCV, bit-packed verdicts); results in memory {_mib(held)}")
        if a.huge:
            print(f"local peak RSS {_mib(local_peak)} ({local_peak / n:.2f} B/pose)")
            small = grid(max(round(positions / 10 ** (1 / 3)), 2))
            big_rest = dict(rest)
            reset()
            workspace.sweep(robot, small, cond, scheduler=client,
                            store=Path(tmp) / "small.zarr", store_dtype="float32", **opts)
            s_w, s_c = peaks()
            for label, N, wp, cp, r0 in (("N/10", len(small), s_w, s_c, rest),
                                         ("N", n, w_peak, c_peak, big_rest)):
                grow = [p - b for p, b in zip(wp, r0["workers"], strict=True)]
                print(f"peak RSS at {label} = {N:.4g} poses: workers "
                      f"{', '.join(_mib(x) for x in wp)} ({max(wp) / N:.3g} B/pose; "
                      f"{', '.join(_mib(x) for x in grow)} over their resident set before "
                      f"the run), client with scheduler and results {_mib(cp)} "
                      f"({cp / N:.3g} B/pose; {_mib(cp - r0['client'])} over its set before)")
        path = Path(tmp) / "resume.zarr"
        chunk = max(a.chunk // a.orientations ** 3, 1) * a.orientations ** 3
        n_chunks = -(-n // chunk)
        t = time.perf_counter()
        try:
            workspace.sweep(robot, g, _Stop(cond, (n_chunks // 2) * chunk), scheduler=client,
                            store=path, **opts)
        except RuntimeError:
            pass
        t_stop = time.perf_counter() - t

        def marked() -> int:
            return len(list(zarr.open_group(path, mode="r")["_done"].array_keys()))

        before = marked()
        t = time.perf_counter()
        ws = workspace.sweep(robot, g, cond, scheduler=client, store=path, **opts)
        t_resume = time.perf_counter() - t
        print(f"resume: {n_chunks} chunks, {before} done when stopped ({t_stop:.1f} s), "
              f"the restart computed {marked() - before} ({t_resume:.1f} s); identical: "
              f"{_same(local, ws)}")


if __name__ == "__main__":
    main()
