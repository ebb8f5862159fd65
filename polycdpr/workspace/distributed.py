"""The chunks of a sweep as Dask tasks, with results in a zarr store that a sweep can resume.

:func:`polycdpr.workspace.sweep` comes here when it is given ``scheduler=`` or
``store=``.  Each task receives the pose set's *description* (a
:class:`~polycdpr.workspace.poses.LazyGrid` is its axes and shape, so its poses are
generated on the worker, never shipped) and a run of consecutive chunks; it evaluates
the sweep's conditions on each chunk with the code of the local sweep and reduces them
to the chunk's verdicts, margins, metrics and violations.  With a store, the task
writes those rows into the store's arrays (verdicts and masks bit-packed, floats in the
store's dtype) and then a marker per chunk, and returns no arrays; a sweep run again
with the same store reads the marked chunks and computes only the others.
:func:`local_cluster` sets up a ``LocalCluster``'s workers for sweeps.

dask, distributed and zarr are the optional extra ``dask``
(``pip install 'polycdpr[dask]'``); they are imported only here, when needed.  (Some
630 lines: the store's format, its reader and writer, the tasks and the workers' setup
share their layout and stay together.)
"""

from __future__ import annotations

import hashlib
import itertools
import json
import numbers
import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from polycdpr.errors import InvalidInputError
from polycdpr.robot.protocol import Robot
from polycdpr.workspace.conditions import Condition

__all__ = ["TASKS_PER_THREAD", "TASK_POSES", "WORKER_ENV", "WORKER_PRE_SPAWN_ENV",
           "check_store_dtype", "local_cluster", "read_store_arrays", "run_chunks"]

_DONE = "_done"
_QUANT = "_quantified"


def _require(module: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(
            f"polycdpr: a sweep with scheduler= or store= needs {module!r}, part of the "
            "optional extra 'dask': pip install 'polycdpr[dask]' (dask[distributed], zarr)"
        ) from exc


@dataclass(frozen=True)
class _Context:
    """What every task of one sweep shares (sent to each worker once)."""

    robot: Robot
    ps: Any
    conds: list[Condition]
    names: list[str]
    scales: list[float]
    K: int
    for_all: bool
    reducing: bool


def _out_rows(ctx: _Context, rows: slice) -> slice:
    return slice(rows.start // ctx.K, rows.stop // ctx.K) if ctx.reducing else rows


def _chunk_arrays(ctx: _Context, rows: slice) -> tuple[dict[str, NDArray[Any]], list[str],
                                                        list[bool]]:
    """The result rows of one chunk: arrays by key, each condition's method, and
    whether it gave violations.

    The same evaluation and reduction as the local sweep
    (:func:`polycdpr.workspace.sweep._evaluate`, :func:`~polycdpr.workspace.sweep._reduce_chunk`)
    into arrays of the chunk's size, hence the same bits.
    """
    from polycdpr.workspace.sweep import _evaluate, _Out, _reduce_chunk

    P, ori = ctx.ps.chunk(rows)
    results = [_evaluate(c, ctx.robot, P, ori, rows) for c in ctx.conds]
    n_rows = rows.stop - rows.start
    n_o = n_rows // ctx.K
    local = slice(0, n_rows)
    outs = {name: _Out(np.empty(n_o, dtype=bool), np.empty(n_o), "") for name in ctx.names}
    arrays: dict[str, NDArray[Any]] = {}
    if ctx.reducing:
        red = (np.empty(n_o, dtype=bool), np.empty(n_o), np.empty(n_o, dtype=np.int64))
        _reduce_chunk(results, ctx.names, outs, ctx.scales, red, local, ctx.K, ctx.for_all,
                      n_o)
        for key, value in zip(("feasible", "margin", "orientation_index"), red, strict=True):
            arrays[f"{_QUANT}.{key}"] = value
    else:
        for res, name in zip(results, ctx.names, strict=True):
            out = outs[name]
            out.feasible[local] = res.feasible
            out.margin[local] = res.margin
            out.violations.append(res.violations)
            out.put_metrics(local, getattr(res, "metrics", None), n_rows)
    has_violations = []
    for name in ctx.names:
        out = outs[name]
        arrays[f"{name}.feasible"] = out.feasible
        arrays[f"{name}.margin"] = out.margin
        for key, value in out.metrics.items():
            arrays[f"{name}.metric.{key}"] = value
        v = out.violations[0]
        has_violations.append(v is not None)
        if v is not None:
            arrays[f"{name}.violations"] = np.asarray(v)
    return arrays, [str(r.method or "") for r in results], has_violations


# --- the zarr store ------------------------------------------------------------------------
#
# Layout (format 2): one array per result key.  Boolean arrays (verdicts, violation masks)
# are bit-packed: row ``i`` of a ``(n_chunks, n_bytes)`` uint8 array is ``np.packbits`` of
# chunk ``i``'s rows, unpacked with the chunk's row count.  Float arrays (margins,
# metrics) are ``(n_out, ...)`` in the store's dtype (float64 or float32), integer ones
# in the narrowest dtype that holds them; zarr chunks = sweep chunks, so every task
# writes whole zarr chunks of its own.  ``attrs["polycdpr_sweep"]["layout"]`` says which.

_FORMAT = 2


def check_store_dtype(store_dtype: Any, store: Any) -> np.dtype[Any]:
    """``store_dtype`` as float64 or float32, or an error naming it."""
    try:
        dt = None if store_dtype is None or isinstance(store_dtype, bool) \
            else np.dtype(store_dtype)
    except TypeError:
        dt = None
    if dt is None or dt.name not in ("float64", "float32"):
        raise InvalidInputError(
            f"store_dtype must be 'float64' or 'float32', got {store_dtype!r}")
    if store is None and dt != np.dtype(np.float64):
        raise InvalidInputError(
            "store_dtype is the dtype of a store's margins: give store= too (results in "
            "memory are float64)")
    return dt


def _fingerprint(ctx: _Context, chunks: Sequence[slice], store_dtype: np.dtype[Any]) -> str:
    """A digest of everything that decides a sweep's results, so that a store is
    resumed only by the sweep that wrote it."""
    from polycdpr.workspace.sweep import _metadata

    h = hashlib.sha256()

    def add(part: Any) -> None:
        if part is None or isinstance(part, (tuple, str, bool, int, float)):
            h.update(repr(part).encode())
            return
        if hasattr(part, "as_matrix"):
            part = part.as_matrix()
        a = np.ascontiguousarray(np.asarray(part, dtype=np.float64))
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())

    meta = _metadata(ctx.robot, ctx.ps, ctx.conds, ctx.names)
    meta.pop("polycdpr_version", None)
    h.update(json.dumps(meta, sort_keys=True,
                        default=lambda o: o.tolist() if hasattr(o, "tolist") else repr(o)
                        ).encode())
    h.update(json.dumps([_FORMAT, store_dtype.name, ctx.K, ctx.for_all, ctx.reducing,
                         ctx.scales, [(r.start, r.stop) for r in chunks]]).encode())
    g = ctx.ps.grid
    if ctx.ps.positions is None:
        for part in (*g.axes, g.shape, g.orientation, g.orientations):
            add(part)
    else:
        add(ctx.ps.positions)
        add(ctx.ps.orientation)
    # the geometry, which the metadata does not hold
    add(ctx.robot.exit_points)
    add(ctx.robot.attachment_points)
    for extra in ("com", "inertia", "length_limits"):
        add(getattr(ctx.robot, extra, None))
    # per-pose inputs the descriptions only summarise (e.g. external wrenches (N, n))
    for c in ctx.conds:
        for value in (vars(c) if hasattr(c, "__dict__") else {}).values():
            if isinstance(value, np.ndarray):
                add(value)
    return h.hexdigest()


def _chunk_rows(ctx: _Context, chunks: Sequence[slice]) -> int:
    """Result rows of a full chunk (every chunk but the last is full)."""
    first = chunks[0]
    return max((first.stop - first.start) // (ctx.K if ctx.reducing else 1), 1)


def _layout(ctx: _Context, arrays: dict[str, NDArray[Any]], store_dtype: np.dtype[Any]
            ) -> dict[str, dict[str, Any]]:
    """How each result array is stored: bits, or values in which dtype."""
    layout = {}
    for key, value in arrays.items():
        kind, dt = "values", value.dtype
        if value.dtype == np.bool_:
            kind, dt = "bits", np.dtype(np.uint8)
        elif value.dtype.kind == "f":
            dt = store_dtype
        elif key == f"{_QUANT}.orientation_index":
            dt = np.min_scalar_type(max(ctx.K - 1, 0))
        layout[key] = {"kind": kind, "dtype": dt.name, "read": value.dtype.name,
                       "shape": list(value.shape[1:])}
    return layout


def _open_store(store: Any, ctx: _Context, chunks: Sequence[slice],
                store_dtype: np.dtype[Any]) -> tuple[str, set[int]]:
    """Create (or reopen) the store's arrays; the indices of the chunks already done."""
    zarr = _require("zarr")
    if not isinstance(store, (str, os.PathLike)):
        raise InvalidInputError(f"store must be a path (str or os.PathLike), got {store!r}")
    path = os.fspath(store)
    digest = _fingerprint(ctx, chunks, store_dtype)
    root = zarr.open_group(path, mode="a")
    attrs = dict(root.attrs)
    if "polycdpr_sweep" in attrs:
        if attrs["polycdpr_sweep"].get("fingerprint") != digest:
            raise InvalidInputError(
                f"store: {path!r} holds the results of another sweep (another robot, pose "
                "set, conditions, chunk_size or store_dtype); give a new path or delete it"
            )
        done = {int(k) for k in root[_DONE].array_keys()}
        return path, done
    # the layout: the arrays of a probe on the first position's poses
    first = chunks[0]
    arrays, _, _ = _chunk_arrays(ctx, slice(first.start, min(first.start + ctx.K, first.stop)))
    n_out = chunks[-1].stop // ctx.K if ctx.reducing else chunks[-1].stop
    rows = _chunk_rows(ctx, chunks)
    layout = _layout(ctx, arrays, store_dtype)
    for key, spec in layout.items():
        shape = tuple(spec["shape"])
        if spec["kind"] == "bits":
            n_bytes = max(-(-rows * int(np.prod(shape, dtype=np.int64)) // 8), 1)
            root.create_array(key, shape=(len(chunks), n_bytes), dtype="uint8",
                              chunks=(1, n_bytes), fill_value=0)
        else:
            root.create_array(key, shape=(n_out, *shape), dtype=spec["dtype"],
                              chunks=(rows, *shape), fill_value=0)
    root.create_group(_DONE)
    root.attrs["polycdpr_sweep"] = {"format": _FORMAT, "fingerprint": digest,
                                    "n_chunks": len(chunks), "chunk_rows": rows,
                                    "n_out": n_out, "store_dtype": store_dtype.name,
                                    "layout": layout}
    return path, set()


def _encode(key: str, value: NDArray[Any], spec: dict[str, Any]) -> NDArray[Any]:
    """A chunk's rows as stored: packed bits, or values in the store's dtype."""
    if spec["kind"] == "bits":
        return np.packbits(value.reshape(-1))
    dt = np.dtype(spec["dtype"])
    if dt == value.dtype:
        return value
    if dt.kind == "f":
        with np.errstate(over="ignore"):
            narrow = value.astype(dt)
        lost = np.isinf(narrow) & np.isfinite(value)
        if lost.any():
            raise InvalidInputError(
                f"store_dtype: {dt.name} cannot hold the value {value[lost].flat[0]:g} of "
                f"{key!r} (it would become infinite); use store_dtype='float64'")
        return narrow
    return value.astype(dt)


class _Writer:
    """The chunks one task writes to a store, all at once when the task ends.

    zarr's synchronous calls each wait on its event loop (a few milliseconds each
    here, as much as a chunk's evaluation when every chunk wrote its arrays and marker
    one by one): the task's rows go out in one batch of concurrent writes, then its
    markers in another.
    """

    def __init__(self, path: str) -> None:
        _require("zarr")
        from zarr.api import asynchronous as zarr_async
        from zarr.core.sync import sync

        self.sync = sync
        self.root = sync(zarr_async.open_group(path, mode="r+"))
        self.layout: dict[str, dict[str, Any]] = self.root.attrs["polycdpr_sweep"]["layout"]
        self.pending: list[tuple[int, slice, dict[str, NDArray[Any]], list[str],
                                 list[bool]]] = []

    def add(self, i: int, orows: slice, arrays: dict[str, NDArray[Any]],
            methods: list[str], has_violations: list[bool]) -> None:
        # encoded now: a value float32 cannot hold stops the task before anything is
        # written
        encoded = {key: _encode(key, value, self.layout[key]) for key, value in arrays.items()
                   if key in self.layout and orows.stop > orows.start}
        self.pending.append((i, orows, encoded, methods, has_violations))

    def flush(self) -> None:
        if self.pending:
            self.sync(self._flush())
            self.pending.clear()

    async def _flush(self) -> None:
        import asyncio

        targets: dict[str, Any] = {key: await self.root.getitem(key) for key in self.layout}
        writes = []
        for i, orows, encoded, _, _ in self.pending:
            for key, data in encoded.items():
                target = targets[key]
                if self.layout[key]["kind"] == "bits":
                    row = np.zeros((1, target.shape[1]), dtype=np.uint8)
                    row[0, :data.size] = data
                    writes.append(target.setitem(slice(i, i + 1), row))
                else:
                    writes.append(target.setitem(orows, data))
        await asyncio.gather(*writes)
        # the markers after all the rows: a marked chunk has all its rows written.  A
        # task of a stopped sweep that was still running may mark a chunk while a
        # restart computes it again: the same rows, so either marker will do
        done: Any = await self.root.getitem(_DONE)
        await asyncio.gather(*(
            done.create_array(str(i), shape=(0,), dtype="bool", overwrite=True,
                              attributes={"methods": methods, "violations": has_v})
            for i, _, _, methods, has_v in self.pending))


def read_store_arrays(path: str | os.PathLike[str]) -> dict[str, NDArray[Any]]:
    """Every result array of a store, unpacked: verdicts and masks as bool, margins and
    metrics as float64 (the float32 of a ``store_dtype="float32"`` store widened
    exactly), the orientation index as int64.

    Algorithm
    ---------
    ``np.unpackbits`` of each chunk's bytes with the chunk's bit count
    (rows x columns), every chunk but the last being full, then the rows past the
    last pose dropped; values read and cast back to the dtype they were computed in.
    """
    zarr = _require("zarr")
    try:
        root = zarr.open_group(os.fspath(path), mode="r")
    except (FileNotFoundError, ValueError):  # zarr's errors for no group there
        root = None
    info = None if root is None else root.attrs.get("polycdpr_sweep")
    if not info or info.get("format") != _FORMAT:
        raise InvalidInputError(f"store: {os.fspath(path)!r} is not a polycdpr sweep store "
                                f"(format {_FORMAT})")
    rows, n_out = int(info["chunk_rows"]), int(info["n_out"])
    arrays = {}
    for key, spec in info["layout"].items():
        shape = tuple(spec["shape"])
        data = np.asarray(root[key][...])
        if spec["kind"] == "bits":
            width = int(np.prod(shape, dtype=np.int64))
            bits = np.unpackbits(data, axis=1, count=rows * width)
            arrays[key] = bits.reshape(-1, *shape)[:n_out].astype(bool)
        else:
            arrays[key] = data.astype(np.dtype(spec["read"]), copy=False)
    return arrays


# --- the tasks -------------------------------------------------------------------------------

#: poses a Dask task evaluates (several chunks of a sweep when its chunks are smaller),
#: so that the scheduler's cost per task is small beside the task's work
TASK_POSES = 1 << 20
#: fewest tasks per worker thread, when there are chunks enough, to balance the load
TASKS_PER_THREAD = 4


def _blocks(todo: list[int], chunks: Sequence[slice], threads: int | None) -> list[list[int]]:
    """The chunks to run, grouped into tasks of consecutive entries of ``todo``: about
    :data:`TASK_POSES` poses each, at least :data:`TASKS_PER_THREAD` per thread, their
    count a multiple of the threads when it can be (no thread idle at the end), their
    sizes within one chunk of each other."""
    if not todo:
        return []
    if threads is None:
        return [[i] for i in todo]
    size = max(chunks[todo[0]].stop - chunks[todo[0]].start, 1)
    n = len(todo)
    tasks = max(-(-n // max(TASK_POSES // size, 1)), TASKS_PER_THREAD * threads)
    tasks = min(-(-tasks // threads) * threads, n)
    cuts = (np.arange(tasks + 1) * n) // tasks
    return [todo[a:b] for a, b in itertools.pairwise(cuts.tolist())]


def _task(ctx: _Context, block: list[tuple[int, slice]], path: str | None) -> list[Any]:
    """Evaluate the chunks of ``block`` one after the other; with a store, write them
    there and return only their methods (no arrays travel back)."""
    writer = None if path is None else _Writer(path)
    out: list[Any] = []
    try:
        for i, rows in block:
            arrays, methods, has_v = _chunk_arrays(ctx, rows)
            if writer is None:
                out.append((i, arrays, methods, has_v))
                continue
            writer.add(i, _out_rows(ctx, rows), arrays, methods, has_v)
            out.append((i, None, methods, has_v))
    finally:
        if writer is not None:
            writer.flush()  # also the chunks done before an error: a restart keeps them
    return out


def _gather(ctx: _Context, outs: dict[str, Any], reduced: tuple[Any, ...] | None,
            orows: slice, arrays: dict[str, NDArray[Any]], n_out: int) -> None:
    for name in ctx.names:
        out = outs[name]
        out.feasible[orows] = arrays[f"{name}.feasible"]
        out.margin[orows] = arrays[f"{name}.margin"]
        prefix = f"{name}.metric."
        out.put_metrics(orows, {k[len(prefix):]: v for k, v in arrays.items()
                                if k.startswith(prefix)}, n_out)
    if reduced is not None:
        for j, key in enumerate(("feasible", "margin", "orientation_index")):
            reduced[j][orows] = arrays[f"{_QUANT}.{key}"]


def _client(scheduler: Any) -> tuple[Any, bool]:
    """The distributed client for ``scheduler`` and whether it is ours to close."""
    if isinstance(scheduler, str) and scheduler != "threads":
        distributed = _require("distributed")
        return distributed.Client(scheduler), True
    distributed = _require("distributed")
    if not isinstance(scheduler, distributed.Client):
        raise InvalidInputError(
            'scheduler must be None, "threads", a dask.distributed.Client or a scheduler '
            f"address, got {scheduler!r}"
        )
    return scheduler, False


#: environment of a sweep's worker processes: one numba and one BLAS thread each (the
#: workers are the parallelism, threads of their own would compete with them)
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
#: glibc's malloc settings for the workers, which dask's nanny must set before it starts
#: a worker (``distributed.nanny.pre-spawn-environ``).  Dask's default trim threshold
#: (64 KiB) returns every freed chunk-sized temporary to the system, so the next chunk
#: faults its pages in again: that doubled the CPU time of a task.  Here temporaries
#: below 32 MiB come from the heap, and up to 256 MiB of freed memory is kept for reuse
WORKER_PRE_SPAWN_ENV = {"MALLOC_TRIM_THRESHOLD_": str(1 << 28),
                        "MALLOC_MMAP_THRESHOLD_": str(1 << 25)}


def local_cluster(n_workers: int, **kwargs: Any) -> Any:
    """A ``distributed.LocalCluster`` set up for sweeps.

    Parameters
    ----------
    n_workers : int
        Worker processes (one thread each): as many as the cores to use.
    **kwargs
        Passed to ``LocalCluster`` (e.g. ``memory_limit``).

    Returns
    -------
    distributed.LocalCluster
        Workers with :data:`WORKER_ENV` and :data:`WORKER_PRE_SPAWN_ENV`; close it
        (or use it in a ``with`` block) when done.

    Algorithm
    ---------
    ``LocalCluster(n_workers, threads_per_worker=1, processes=True)`` created inside
    ``dask.config.set`` of the nanny's pre-spawn environment, so that the settings
    reach each worker process before its first allocation.

    Examples
    --------
    >>> from polycdpr.workspace.distributed import local_cluster
    >>> with local_cluster(2, dashboard_address=":0") as cluster:  # doctest: +SKIP
    ...     ws = workspace.sweep(robot, poses, cond, scheduler=cluster.scheduler_address)
    """
    dask = _require("dask")
    distributed = _require("distributed")
    if isinstance(n_workers, bool) or not isinstance(n_workers, numbers.Integral) \
            or n_workers < 1:
        raise InvalidInputError(f"n_workers must be a positive integer, got {n_workers!r}")
    pre = {f"distributed.nanny.pre-spawn-environ.{k}": v
           for k, v in WORKER_PRE_SPAWN_ENV.items()}
    options: dict[str, Any] = {"threads_per_worker": 1, "processes": True,
                               "env": dict(WORKER_ENV), **kwargs}
    with dask.config.set(pre):
        return distributed.LocalCluster(n_workers=int(n_workers), **options)


def run_chunks(robot: Robot, ps: Any, conds: list[Condition], names: list[str],
               outs: dict[str, Any], scales: list[float], reduced: tuple[Any, ...] | None,
               chunks: list[slice], K: int, for_all: bool, *, scheduler: Any = None,
               store: Any = None, store_dtype: Any = "float64",
               update: Callable[[int, int], Any] | None = None) -> int:
    """Evaluate the chunks of a sweep on Dask and/or through a zarr store.

    Fills ``outs`` and ``reduced`` as :func:`polycdpr.workspace.sweep` does locally.

    Parameters
    ----------
    robot, ps, conds, names, outs, scales, reduced, chunks, K, for_all
        The sweep's checked setting and its output arrays.
    scheduler : None, "threads", dask.distributed.Client or str
        Where the chunks run: in this process, Dask's threaded scheduler, a client,
        or the address of a scheduler (a client is opened and closed here).
    store : None or path
        A zarr store (a directory) for the results, one marker per finished chunk.
    store_dtype : "float64" or "float32"
        The dtype of the store's margins and float metrics (verdicts and violation
        masks are stored as bits whatever it is).
    update : callable, optional
        ``update(done, total)`` as the tasks finish (fed by Dask's completions).

    Returns
    -------
    int
        The number of chunks evaluated (those without a marker in the store).

    Algorithm
    ---------
    The chunks without a marker, grouped into tasks of consecutive chunks (about
    :data:`TASK_POSES` poses each, at least :data:`TASKS_PER_THREAD` tasks per worker
    thread when there are chunks enough), submitted at once.  A task runs the pose
    generation, the conditions and the quantifier of the local sweep on each of its
    chunks in turn (the memory of one chunk); with a store it writes each chunk's rows
    (whole zarr chunks, so that concurrent tasks never share one: verdicts and masks
    ``np.packbits``-ed, floats in ``store_dtype``) and then its marker, and returns
    only the methods.  The client reads the store at the end, or gathers the tasks'
    arrays without one.  A store records a SHA-256 digest of the setting (robot,
    poses, conditions, chunks, dtype) and refuses another sweep.

    Examples
    --------
    >>> import tempfile, os
    >>> from polycdpr import load_robot, workspace
    >>> from polycdpr.sets import Box
    >>> robot = load_robot("kntu-planar")
    >>> g = workspace.lazy_grid(robot.workspace_bounds, [8, 6])
    >>> cond = workspace.twist_condition(Box([-1, -1, -1], [1, 1, 1]))
    >>> path = os.path.join(tempfile.mkdtemp(), "ws.zarr")
    >>> a = workspace.sweep(robot, g, cond, chunk_size=16, store=path)
    >>> b = workspace.sweep(robot, g, cond, chunk_size=16, store=path)  # read back
    >>> bool((a.margin == b.margin).all())
    True
    """
    dtype = check_store_dtype(store_dtype, store)
    ctx = _Context(robot, ps, list(conds), list(names), list(scales), int(K), bool(for_all),
                   reduced is not None)
    n_out = len(ps) // ctx.K
    path, done = (None, set()) if store is None else _open_store(store, ctx, chunks, dtype)
    todo = [i for i in range(len(chunks)) if i not in done]
    total = len(ps) * len(conds)
    lock = threading.Lock()
    count = [sum(chunks[i].stop - chunks[i].start for i in done) * len(conds)]
    methods: dict[int, tuple[list[str], list[bool]]] = {}
    violations: dict[int, dict[str, Any]] = {}

    def finish(results: list[Any]) -> None:
        with lock:
            for i, arrays, meth, has_v in results:
                methods[i] = (meth, has_v)
                if arrays is not None:
                    orows = _out_rows(ctx, chunks[i])
                    _gather(ctx, outs, reduced, orows, arrays, n_out)
                    violations[i] = {name: arrays.get(f"{name}.violations") for name in names}
                count[0] += (chunks[i].stop - chunks[i].start) * len(conds)
            if update is not None:
                update(count[0], total)

    def work(block: list[int]) -> list[tuple[int, slice]]:
        return [(i, chunks[i]) for i in block]

    if scheduler is None:
        for block in _blocks(todo, chunks, None):
            finish(_task(ctx, work(block), path))
    elif isinstance(scheduler, str) and scheduler == "threads":
        dask = _require("dask")
        shared = dask.delayed(ctx, pure=False)
        tasks = [dask.delayed(_task, pure=False)(shared, work(block), path)
                 for block in _blocks(todo, chunks, os.cpu_count() or 1)]
        # a pool of our own, shut down before this returns or raises: after a failed
        # task no other is still writing to the store (a rerun then finds it settled)
        pool = ThreadPoolExecutor(os.cpu_count() or 1)
        try:
            results = dask.compute(*tasks, scheduler="threads", pool=pool)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        for result in results:
            finish(result)
    else:
        client, own = _client(scheduler)
        distributed = _require("distributed")
        try:
            # no workers yet (a cluster still scaling up): a task per chunk, so that
            # the workers that join find work
            blocks = _blocks(todo, chunks, sum(client.nthreads().values()) or None)
            shared = client.scatter(ctx, broadcast=True) if todo else None
            futures = [client.submit(_task, shared, work(block), path, pure=False)
                       for block in blocks]
            try:
                for fut in distributed.as_completed(futures):
                    finish(fut.result())
                    fut.release()  # its results are in ``outs`` now
            except BaseException:
                client.cancel(futures)
                raise
        finally:
            if own:
                client.close()
    if path is not None:
        _read_store(ctx, path, outs, reduced, n_out, len(chunks), methods)
        return len(todo)
    for name_i, name in enumerate(names):
        for i in range(len(chunks)):
            meth = methods[i][0][name_i]
            if meth:
                outs[name].method = meth
            outs[name].violations.append(violations[i][name])
    return len(todo)


def _read_store(ctx: _Context, path: str, outs: dict[str, Any],
                reduced: tuple[Any, ...] | None, n_out: int, n_chunks: int,
                methods: dict[int, tuple[list[str], list[bool]]]) -> None:
    zarr = _require("zarr")
    arrays = read_store_arrays(path)
    _gather(ctx, outs, reduced, slice(0, n_out), arrays, n_out)
    marks = zarr.open_group(path, mode="r")[_DONE]
    for i in range(n_chunks):
        if i not in methods:
            attrs = marks[str(i)].attrs
            methods[i] = (list(attrs["methods"]), list(attrs["violations"]))
    for name_i, name in enumerate(ctx.names):
        for i in range(n_chunks):
            if methods[i][0][name_i]:
                outs[name].method = methods[i][0][name_i]
        complete = all(methods[i][1][name_i] for i in range(n_chunks))
        key = f"{name}.violations"
        outs[name].violations.append(arrays[key] if complete and key in arrays else None)
