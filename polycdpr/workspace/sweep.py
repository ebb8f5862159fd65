"""One sweep over poses for any list of conditions, and the classic workspaces built on it.

:func:`sweep` chunks the pose set, evaluates every condition on each chunk (the
conditions are vectorised over the poses of a chunk) and assembles a
:class:`~polycdpr.workspace.result.WorkspaceResult` that records its setting.
:func:`twist_feasible_workspace`, :func:`wrench_feasible_workspace` and
:func:`feasible_workspace` are that sweep with the twist and/or wrench condition.

(The module is over 600 lines: the four classic functions, with docstrings that each
state their problem, parameters and examples, are a third of it; the sweep itself, its
chunk reduction and its assembly stay together so that the local and the Dask paths
share one definition of a chunk's result.)
"""

from __future__ import annotations

import inspect
import numbers
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import polycdpr
from polycdpr import dynamics
from polycdpr._validation import as_finite, check_flag
from polycdpr.errors import InvalidInputError, ZeroLengthCableError
from polycdpr.feasibility import BatchFeasibility
from polycdpr.robot.protocol import Robot
from polycdpr.sets.base import ConvexSet
from polycdpr.workspace import conditions as _condition_module
from polycdpr.workspace.conditions import Condition, twist_condition, wrench_condition
from polycdpr.workspace.poses import LazyGrid, PoseGrid, _LazyPoses, _Poses, _poses
from polycdpr.workspace.result import WorkspaceResult

__all__ = [
    "CHUNK_SIZE",
    "feasible_workspace",
    "sweep",
    "twist_feasible_workspace",
    "wrench_feasible_workspace",
]

Array = NDArray[np.float64]
Progress = Callable[[int, int], Any]

#: default number of poses evaluated at once (bounds the memory of a sweep)
CHUNK_SIZE = 65536

#: the fewest poses per chunk of a local sweep whose every condition runs a fused
#: kernel that writes its results in place (its memory per chunk is that of the
#: results): fewer, larger chunks spare the per-chunk cost (thread launch, Python)
KERNEL_CHUNK = 1 << 20


def _check_chunk_size(chunk_size: Any) -> int:
    if isinstance(chunk_size, (bool, np.bool_)) or not isinstance(chunk_size, numbers.Integral) \
            or chunk_size < 1:
        raise InvalidInputError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    return int(chunk_size)


def _progress(progress: Any) -> tuple[Progress | None, Any]:
    """``progress`` as a callback ``(done, total)`` and the tqdm bar to close, if any."""
    if progress is None or progress is False:
        return None, None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=0, unit="pose", unit_scale=True, file=sys.stderr, leave=False)

        def update(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        return update, bar
    if not callable(progress):
        raise InvalidInputError(
            f"progress must be a bool or callable(done, total), got {progress!r}"
        )
    return progress, None


def _conditions(conditions: Any) -> list[Condition]:
    items = [conditions] if hasattr(conditions, "evaluate") else conditions
    try:
        items = list(items)
    except TypeError:
        raise InvalidInputError(
            f"conditions must be a condition or a list of them (workspace.twist_condition, "
            f"workspace.wrench_condition), got {type(conditions).__name__}"
        ) from None
    if not items:
        raise InvalidInputError("conditions is empty: give at least one condition")
    for c in items:
        if not isinstance(c, Condition):
            raise InvalidInputError(
                f"conditions: {type(c).__name__} is not a condition (it needs name, units, "
                "method, metric_names, constraint, evaluate, margin_scale, describe)"
            )
    return items


def _unique_names(conds: Sequence[Condition]) -> list[str]:
    names: list[str] = []
    for c in conds:
        name, k = str(c.name), 2
        while name in names:
            name, k = f"{c.name}_{k}", k + 1
        names.append(name)
    return names


def _orientation_text(ps: _Poses | _LazyPoses) -> Any:
    g = ps.grid
    if g is not None and g.orientations is not None:
        return {"axis": np.asarray(g.orientations, dtype=np.float64).tolist()}
    if ps.orientation is None:
        return None
    if ps.batched_orientation:
        return f"one per pose, shape {list(np.shape(ps.orientation))}"
    return np.asarray(ps.orientation, dtype=np.float64).tolist()


def _metadata(robot: Robot, ps: _Poses | _LazyPoses, conds: Sequence[Condition],
              names: Sequence[str]) -> dict[str, Any]:
    def limits(attr: str) -> Any:
        v = getattr(robot, attr, None)
        return None if v is None else np.asarray(v, dtype=np.float64).tolist()

    described = []
    for c, name in zip(conds, names, strict=True):
        d = dict(c.describe(robot))
        d["name"] = name
        d.setdefault("constraint", str(c.constraint))
        described.append(d)
    return {
        "polycdpr_version": polycdpr.__version__,
        "robot": {"name": str(getattr(robot, "name", "")),
                  "source": str(getattr(robot, "source", "")),
                  "motion_pattern": str(getattr(robot, "motion_pattern", "")),
                  "m": int(robot.m), "n": int(robot.n), "dp": int(robot.dp),
                  "velocity_limits": limits("velocity_limits"),
                  "tension_limits": limits("tension_limits"),
                  "mass": getattr(robot, "mass", None)},
        "orientation": _orientation_text(ps),
        "conditions": described,
    }


def _stack_violations(parts: list[NDArray[np.bool_] | None]) -> NDArray[np.bool_] | None:
    if not parts or any(v is None for v in parts):
        return None
    arrays = [v for v in parts if v is not None]
    if len({v.shape[1:] for v in arrays}) != 1:
        return None
    if len(arrays) == 1:
        return arrays[0]
    return np.concatenate(arrays, axis=0)


def _same(a: Any, b: Any) -> bool:
    """Whether two arrays are the same memory (a condition wrote into the sweep's own)."""
    return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
            and a.strides == b.strides and a.dtype == b.dtype
            and a.__array_interface__["data"][0] == b.__array_interface__["data"][0])


def _empty_like_rows(value: NDArray[Any], n: int) -> NDArray[Any]:
    """An uninitialised array of ``n`` rows shaped and laid out as ``value``'s rows: a
    cable-major (N, m) chunk (columns contiguous, as the fused kernels write it)
    gets a cable-major whole, so that later chunks are written into it in place."""
    if value.ndim == 2 and value.shape[0] > 1 and value.shape[1] > 1 \
            and value.strides[0] == value.itemsize:
        return np.empty((value.shape[1], n), dtype=value.dtype).T
    return np.empty((n, *value.shape[1:]), dtype=value.dtype)


def _owns(value: NDArray[Any]) -> bool:
    """Whether ``value`` is the whole of its memory: its own array, or the transpose of
    one (the (N, m) view of a cable-major (m, N) array, as the fused kernels return
    it).  Any other view (a slice of a condition's per-pose input, say) is not: the
    result would share memory with what it was sliced from."""
    base = value.base
    return base is None or (
        isinstance(base, np.ndarray) and base.base is None and value.ndim == 2
        and base.shape == value.shape[::-1] and base.strides == value.strides[::-1]
        and base.__array_interface__["data"][0] == value.__array_interface__["data"][0])


def _put(target: NDArray[Any], rows: slice, value: Any) -> None:
    view = target[rows]
    if not _same(view, value):
        view[...] = value


@dataclass
class _Out:
    """The arrays of one condition over the sweep (positions only, when reduced)."""

    feasible: NDArray[np.bool_]
    margin: Array
    method: str
    metrics: dict[str, Array] = field(default_factory=dict)
    violations: list[NDArray[np.bool_] | None] = field(default_factory=list)

    #: the whole sweep's violations mask, once its width is known (local sweeps)
    violation_rows: NDArray[np.bool_] | None = None

    def put_metrics(self, rows: slice, extra: Any, n: int) -> None:
        for key, value in (extra or {}).items():
            value = np.asarray(value)
            if key not in self.metrics:
                if rows.start == 0 and value.shape[:1] == (n,) and _owns(value):
                    self.metrics[key] = value  # one chunk for all: its own array, no copy
                    continue
                self.metrics[key] = _empty_like_rows(value, n)
            _put(self.metrics[key], rows, value)

    def sink(self, rows: slice) -> dict[str, NDArray[Any]]:
        """Views of this condition's arrays at ``rows``, for a condition that writes
        its results in place (``evaluate(..., out=...)``): no copy per chunk."""
        out: dict[str, NDArray[Any]] = {"feasible": self.feasible[rows],
                                        "margin": self.margin[rows]}
        out.update((key, v[rows]) for key, v in self.metrics.items())
        if self.violation_rows is not None:
            out["violations"] = self.violation_rows[rows]
        return out

    def put(self, rows: slice, res: Any, n: int) -> None:
        """One chunk's result at ``rows`` of a sweep of ``n`` poses (not reduced)."""
        _put(self.feasible, rows, res.feasible)
        _put(self.margin, rows, res.margin)
        v = res.violations
        if v is not None and self.violation_rows is None and rows.start == 0 \
                and n > rows.stop and not self.violations:
            # a local sweep keeps one mask for all chunks (no concatenation at the end)
            self.violation_rows = _empty_like_rows(np.asarray(v, dtype=bool), n)
        buf = self.violation_rows
        if buf is not None and v is not None and np.shape(v) == buf[rows].shape:
            _put(buf, rows, v)
            self.violations.append(buf[rows])
        else:
            self.violations.append(v)
        self.put_metrics(rows, getattr(res, "metrics", None), n)

    def finish(self) -> None:
        """Replace the chunks' views of the one mask by the mask itself."""
        buf = self.violation_rows
        owner = None if buf is None else buf if buf.base is None else buf.base
        parts = [v for v in self.violations if v is not None and v.base is owner]
        if buf is not None and parts and len(parts) == len(self.violations) \
                and sum(v.shape[0] for v in parts) == buf.shape[0]:
            self.violations = [buf]


def _decide(feasible: NDArray[np.bool_], margin: Array, for_all: bool
            ) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """Over the last axis (the K orientations of each position): the quantified verdict
    and the orientation that decides it, the worst infeasible one (for all) or the best
    feasible one (for some), by margin; the verdicts themselves, not the margins' signs,
    decide (a margin within tolerance of 0 may go either way)."""
    if for_all:
        verdict = feasible.all(axis=1)
        score = np.where(feasible, np.inf, margin)  # an infeasible orientation decides
        k = np.where(verdict, np.argmin(margin, axis=1), np.argmin(score, axis=1))
    else:
        verdict = feasible.any(axis=1)
        score = np.where(feasible, margin, -np.inf)
        k = np.where(verdict, np.argmax(score, axis=1), np.argmax(margin, axis=1))
    return np.asarray(verdict, dtype=bool), k.astype(np.int64)


def sweep(
    robot: Robot,
    poses: Any,
    conditions: Condition | Sequence[Condition],
    *,
    orientation: Any = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool | Progress | None = False,
    for_all_orientations: bool = False,
    for_some_orientation: bool = False,
    scheduler: Any = None,
    store: Any = None,
    store_dtype: Any = "float64",
) -> WorkspaceResult:
    """Evaluate conditions at every pose of a pose set: the feasible workspace.

    Parameters
    ----------
    robot : CableRobot
    poses : PoseGrid, LazyGrid, positions (N, dp), or (positions, orientation)
    conditions : condition or sequence of conditions
        E.g. ``[workspace.twist_condition(rts), workspace.wrench_condition(rws)]``; a
        pose is feasible when every condition holds.  Any object with the members of
        :class:`~polycdpr.workspace.conditions.Condition` will do.
    orientation : optional
        With positions (N, dp): one orientation for every pose, or one per pose.
    chunk_size : int
        Poses per chunk: the sweep's memory is ``O(chunk_size · m · n)`` besides its
        results.  When every condition runs a fused kernel that writes its results
        in place (``kernel_applies``), a local sweep takes chunks of at least
        :data:`KERNEL_CHUNK` poses (their memory is that of the results; with
        ``progress``, of at most a hundredth of the poses).
    progress : bool or callable
        True: a progress bar (tqdm, on stderr); a callable: ``progress(done, total)``
        after each condition on each chunk (``total`` = poses × conditions).
    for_all_orientations, for_some_orientation : bool
        With a grid that has an orientation axis (``orientations=``): the result is
        over the positions, a position feasible when the conditions hold at every
        orientation (the total orientation workspace) or at some orientation (the
        orientation workspace in the wide sense).  ``margin`` and the metrics are
        those of the deciding orientation (the worst, or the best feasible one),
        ``metrics["orientation_index"]`` says which; ``per_condition`` quantifies
        each condition alone the same way.
    scheduler : None, "threads", dask.distributed.Client or str
        None: in this process.  Otherwise the chunks are Dask tasks (the threaded
        scheduler, a client, or a scheduler's address); each task generates its poses
        from the pose set's description and reduces them to verdicts, margins and
        metrics.  Same results, bit for bit, as without.  Needs the ``dask`` extra.
    store : None or path
        A zarr store the results are written to chunk by chunk, with a marker per
        finished chunk: a sweep run again with the same store (and the same setting)
        computes only the chunks without a marker.  Verdicts and violation masks are
        stored bit-packed; see :func:`polycdpr.workspace.distributed.run_chunks`.
    store_dtype : "float64" or "float32"
        With ``store``: the dtype of the stored margins and float metrics (float32
        halves the store; they are read back widened to float64, within float32
        rounding of the local sweep's).  The verdicts are stored apart, bit for bit
        those of the local sweep, so the rounding never changes one.

    Returns
    -------
    WorkspaceResult
        One condition: its margin, units, violations and metrics.  Several: the
        conjunction, a dimensionless margin (each margin over its condition's
        :meth:`~polycdpr.workspace.conditions.Condition.margin_scale`, the smallest),
        and ``metrics`` with ``"<name>_margin"`` and ``"<name>_feasible"`` of each
        condition besides the conditions' own.  ``metadata`` records the setting.

    Algorithm
    ---------
    Chunks of ``chunk_size`` consecutive poses (a multiple of the orientation axis'
    length when quantifying over orientations); on each, every condition's
    ``evaluate`` (batched over the chunk's poses), then a logical and (and the
    quantifier over each position's orientations).  A
    :class:`~polycdpr.errors.ZeroLengthCableError` names the pose's index among all
    the poses.

    Examples
    --------
    >>> from polycdpr import load_robot, workspace
    >>> from polycdpr.sets import Box
    >>> robot = load_robot("kntu-planar")
    >>> g = workspace.grid(robot.workspace_bounds, [8, 6])
    >>> ws = workspace.sweep(robot, g, [workspace.twist_condition(Box([-1, -1, -1], [1, 1, 1])),
    ...                                 workspace.wrench_condition(Box([-5, -5, -1], [5, 5, 1]))])
    >>> ws.kind, sorted(ws.per_condition)
    ('twist+wrench', ['twist', 'wrench'])
    """
    chunk = _check_chunk_size(chunk_size)
    from polycdpr.workspace.distributed import check_store_dtype

    check_store_dtype(store_dtype, store)
    for_all = check_flag("for_all_orientations", for_all_orientations)
    for_some = check_flag("for_some_orientation", for_some_orientation)
    if for_all and for_some:
        raise InvalidInputError("give for_all_orientations or for_some_orientation, not both")
    conds = _conditions(conditions)
    if orientation is not None:
        if isinstance(poses, (PoseGrid, LazyGrid, tuple)):
            raise InvalidInputError(
                "orientation: the poses carry their orientation already (a grid or a "
                "(positions, orientation) tuple); give it once"
            )
        poses = (poses, orientation)
    ps = _poses(robot, poses)
    K = 1
    if for_all or for_some:
        if ps.grid is None or ps.grid.orientations is None:
            raise InvalidInputError(
                "for_all_orientations / for_some_orientation need a grid with an "
                "orientation axis (workspace.grid or lazy_grid with orientations=...)"
            )
        K = int(ps.grid.orientations.shape[0])
        chunk = max(chunk // K, 1) * K  # whole positions in every chunk
    names = _unique_names(conds)
    for c in conds:
        n_c = getattr(c, "n_poses", None)
        if n_c is not None and n_c != len(ps):
            raise InvalidInputError(
                f"external_wrench has {n_c} rows but the sweep has {len(ps)} poses "
                f"(give shape (n,) or ({len(ps)}, n))"
            )
    N = len(ps)
    n_out = N // K
    try:
        outs = {name: _Out(np.empty(n_out, dtype=bool), np.empty(n_out), str(c.method))
                for c, name in zip(conds, names, strict=True)}
    except MemoryError:
        raise InvalidInputError(
            f"poses: {N:.3g} poses give {n_out:.3g} results per condition, more than memory "
            "holds; sweep the pose set in parts (lazy grids of fewer positions)"
        ) from None
    scales = [float(c.margin_scale(robot)) for c in conds] if len(conds) > 1 else [1.0]
    reduced = (np.empty(n_out, dtype=bool), np.empty(n_out), np.empty(n_out, dtype=np.int64),
               ) if for_all or for_some else None
    # an empty pose set still runs the conditions once, so that bad sets are refused
    chunks = [slice(s, min(s + chunk, N)) for s in range(0, N, chunk)] or [slice(0, 0)]
    total = N * len(conds)
    done = 0
    update, bar = _progress(progress)
    if scheduler is not None or store is not None:
        from polycdpr.workspace.distributed import run_chunks

        try:
            run_chunks(robot, ps, conds, names, outs, scales, reduced, chunks, K, for_all,
                       scheduler=scheduler, store=store, store_dtype=store_dtype,
                       update=update)
        finally:
            if bar is not None:
                bar.close()
        return _assemble(robot, ps, conds, names, outs, scales, reduced, K, for_all)
    in_place = [_writes_in_place(c) for c in conds]
    if reduced is None and N > chunk and all(
            w and c.kernel_applies(robot)  # type: ignore[attr-defined]
            for c, w in zip(conds, in_place, strict=True)):
        # with a progress report, still about 100 steps
        big = max(chunk, KERNEL_CHUNK if update is None else min(KERNEL_CHUNK, -(-N // 100)))
        # a first chunk of the usual size when more than one big one follows: the
        # sweep takes its arrays' shapes and layout from it, and the big chunks are
        # then written into them in place (only the small one is copied)
        # (at least KERNEL_MIN_POSES, so that the kernel, not the numpy path, lays out
        # the arrays)
        first = min(max(chunk, _condition_module.KERNEL_MIN_POSES), N) if N > big else N
        chunks = [slice(0, first)] + [slice(s, min(s + big, N)) for s in range(first, N, big)]
    try:
        for rows in chunks:
            P, ori = ps.chunk(rows)
            results = []
            for c, name, w in zip(conds, names, in_place, strict=True):
                # a condition that can write its results into the sweep's arrays
                sink = outs[name].sink(rows) if reduced is None and w else None
                res = _evaluate(c, robot, P, ori, rows, sink)
                if res.method:
                    outs[name].method = res.method
                results.append(res)
                done += rows.stop - rows.start
                if update is not None:
                    update(done, total)
            if reduced is None:
                for res, name in zip(results, names, strict=True):
                    outs[name].put(rows, res, N)
                continue
            _reduce_chunk(results, names, outs, scales, reduced, rows, K, for_all, n_out)
    finally:
        if bar is not None:
            bar.close()
    for out in outs.values():
        out.finish()
    return _assemble(robot, ps, conds, names, outs, scales, reduced, K, for_all)


def _writes_in_place(c: Condition) -> bool:
    """Whether a condition writes into the sweep's arrays: it says so
    (``writes_in_place``) and its ``evaluate`` takes ``out=`` (a wrapper that forwards
    the attributes of a condition but not that argument does not)."""
    if not getattr(c, "writes_in_place", False):
        return False
    try:
        return "out" in inspect.signature(c.evaluate).parameters
    except (TypeError, ValueError):
        return False


def _evaluate(c: Condition, robot: Robot, P: Array, ori: Any, rows: slice,
              sink: dict[str, NDArray[Any]] | None = None) -> Any:
    """One condition on the poses ``rows`` (positions ``P``, orientation ``ori``);
    ``sink``: the arrays a condition that writes in place may write its results to."""
    cond = c.for_rows(rows) if hasattr(c, "for_rows") else c
    try:
        if sink is not None:
            return cond.evaluate(robot, P, ori, out=sink)  # type: ignore[call-arg]
        return cond.evaluate(robot, P, ori)
    except ZeroLengthCableError as exc:
        raise ZeroLengthCableError("poses", exc.pose + int(rows.start or 0),
                                   exc.cable) from None


def _reduce_chunk(results: list[BatchFeasibility], names: list[str], outs: dict[str, _Out],
                  scales: list[float], reduced: tuple[Any, ...], rows: slice, K: int,
                  for_all: bool, n_out: int) -> None:
    """Quantify one chunk over the orientations of each of its positions."""
    p = (rows.stop - rows.start) // K
    prow = slice(rows.start // K, rows.start // K + p)
    feas = np.logical_and.reduce([r.feasible for r in results]).reshape(p, K)
    marg = np.minimum.reduce([r.margin / s for r, s in zip(results, scales, strict=True)]
                             ).reshape(p, K)
    verdict, k = _decide(feas, marg, for_all)
    pick = np.arange(p) * K + k  # the deciding pose of each position, in the chunk
    reduced[0][prow], reduced[1][prow], reduced[2][prow] = verdict, marg[np.arange(p), k], k
    for res, name in zip(results, names, strict=True):
        out = outs[name]
        v, kc = _decide(res.feasible.reshape(p, K), res.margin.reshape(p, K), for_all)
        out.feasible[prow] = v
        out.margin[prow] = res.margin.reshape(p, K)[np.arange(p), kc]
        out.violations.append(None if res.violations is None else res.violations[pick])
        extra = getattr(res, "metrics", None) or {}
        out.put_metrics(prow, {key: np.asarray(val)[pick] for key, val in extra.items()},
                        n_out)


def _assemble(robot: Robot, ps: Any, conds: list[Condition], names: list[str],
              outs: dict[str, _Out], scales: list[float], reduced: tuple[Any, ...] | None,
              K: int, for_all: bool) -> WorkspaceResult:
    per = {name: BatchFeasibility(o.feasible, o.margin, _stack_violations(o.violations),
                                  o.method) for name, o in outs.items()}
    meta = _metadata(robot, ps, conds, names)
    grid, positions, orientation = ps.grid, ps.positions, ps.orientation
    extra: dict[str, Array] = {}
    if reduced is not None:
        g = ps.grid
        meta["orientation"] = {
            "quantifier": "for all" if for_all else "for some",
            "orientations": np.asarray(g.orientations).tolist()}
        grid = LazyGrid(tuple(g.axes), tuple(g.shape[:-1]))
        positions = None if ps.positions is None else ps.positions[::K]
        orientation = None
        extra["orientation_index"] = reduced[2]
    common = {"positions": positions, "orientation": orientation, "grid": grid,
              "per_condition": per, "metadata": meta}
    if len(conds) == 1:
        (name,) = names
        o = outs[name]
        return WorkspaceResult(
            feasible=o.feasible if reduced is None else reduced[0],
            margin=o.margin, metrics={**o.metrics, **extra},
            violations=per[name].violations, kind=name, method=o.method,
            units=str(conds[0].units), **common,
        )
    if reduced is None:
        feasible = np.logical_and.reduce([outs[name].feasible for name in names])
        margin = np.minimum.reduce([outs[name].margin / s
                                    for name, s in zip(names, scales, strict=True)])
    else:
        feasible, margin = reduced[0], reduced[1]
    out: dict[str, Array] = {}
    for name in names:
        out[f"{name}_margin"] = outs[name].margin
    for name in names:
        out[f"{name}_feasible"] = outs[name].feasible.astype(np.float64)
    for name in names:
        for key, value in outs[name].metrics.items():
            out[key if key not in out else f"{name}_{key}"] = value
    out.update(extra)
    units = "dimensionless (min of " + ", ".join(
        f"{name} margin / {s:.6g}" for name, s in zip(names, scales, strict=True)) + \
        ": each margin over the largest limit of its condition)"
    return WorkspaceResult(
        feasible=feasible, margin=margin, metrics=out, violations=None, kind="+".join(names),
        method="+".join(outs[name].method for name in names), units=units, **common,
    )


def _legacy_progress(progress: Any) -> Progress | None:
    """The callable-or-None ``progress`` of the classic workspace functions."""
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be callable(done, total), got {progress!r}")
    return progress


def _external(robot: Robot, poses: Any, external_wrench: ArrayLike | None) -> Array | None:
    if external_wrench is None:
        return None
    n = int(robot.n)
    we = as_finite("external_wrench", external_wrench)
    N = len(_poses(robot, poses))
    if we.shape not in ((n,), (N, n)):
        raise InvalidInputError(
            f"external_wrench must have shape ({n},) or ({N}, {n}), got {we.shape}"
        )
    return we


def twist_feasible_workspace(
    robot: Robot,
    poses: Any,
    rts: ConvexSet,
    acvs: ConvexSet | None = None,
    method: str = "cable-space",
    tol: float | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: Progress | None = None,
    *,
    scheduler: Any = None,
    store: Any = None,
    store_dtype: Any = "float64",
) -> WorkspaceResult:
    """The twist feasible workspace (TFW): twist feasibility at every pose.

    Parameters
    ----------
    robot : CableRobot
    poses : PoseGrid, positions (N, dp), or (positions, orientation)
    rts : ConvexSet in R^n
        The required twist set.
    acvs : ConvexSet in R^m, optional
        The available cable velocity set; by default the box of
        ``robot.velocity_limits``.
    method : str
        A twist backend (:data:`polycdpr.twist.BACKENDS`).
    tol : float, optional
    chunk_size : int
        Poses per chunk: the sweep's memory is ``O(chunk_size · m · n)``.
    progress : callable, optional
        ``progress(done, total)`` after each chunk (e.g. to drive a progress bar).
    scheduler, store, store_dtype :
        As in :func:`sweep` (Dask, a resumable zarr store, its margins' dtype).

    Returns
    -------
    WorkspaceResult
        ``kind="twist"``, ``units="m/s"``, ``metrics={"mrcv": (N, m)}``.

    Algorithm
    ---------
    :func:`sweep` with :func:`~polycdpr.workspace.twist_condition`: per chunk the
    Jacobians of all its poses, the backend's margin ``min_{i, j} (d_i - c_i·J t_j)``
    and the MRCV from the support function of the RTS (``|J| h`` for a centred box;
    seed paper, eqs. (7), (13), (14) and Fig. 6).
    """
    cond = twist_condition(rts, acvs, method=method, tol=tol)
    return sweep(robot, poses, [cond], chunk_size=chunk_size,
                 progress=_legacy_progress(progress), scheduler=scheduler, store=store,
                 store_dtype=store_dtype)


def wrench_feasible_workspace(
    robot: Robot,
    poses: Any,
    rws: ConvexSet,
    tensions: ConvexSet | None = None,
    external_wrench: ArrayLike | None = None,
    gravity: bool = False,
    method: str = "wrench-space",
    tol: float | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: Progress | None = None,
    *,
    scheduler: Any = None,
    store: Any = None,
    store_dtype: Any = "float64",
) -> WorkspaceResult:
    """The wrench feasible workspace (WFW): wrench feasibility at every pose.

    Parameters
    ----------
    robot : CableRobot
    poses : PoseGrid, positions (N, dp), or (positions, orientation)
    rws : ConvexSet in R^n
        The required wrench set: external wrenches the platform must withstand
        (sign convention of :mod:`polycdpr.wrench`: the cables produce ``-(w + w_e)``).
    tensions : ConvexSet in R^m, optional
        The tension set; by default the box of ``robot.tension_limits``.
    external_wrench : array (n,) or (N, n), optional
        A constant external wrench ``w_e`` added to every required wrench.
    gravity : bool
        Add the platform's weight ``robot.gravity_wrench(pose)`` to ``w_e`` (its
        moment depends on the orientation); needs ``robot.mass``.
    method : str
        A wrench backend (:data:`polycdpr.wrench.BACKENDS`).  ``"wrench-space"`` runs
        vectorised over the poses of a chunk; ``"tension-space"`` solves LPs (slow).
    tol : float, optional
    chunk_size : int
        Poses per chunk.
    progress : callable, optional
        ``progress(done, total)`` after each chunk.
    scheduler, store, store_dtype :
        As in :func:`sweep` (Dask, a resumable zarr store, its margins' dtype).

    Returns
    -------
    WorkspaceResult
        ``kind="wrench"``; ``margin`` the backend's margin (``units`` says which);
        ``violations`` the backend's (N, C) mask (see
        :func:`polycdpr.wrench.wrench_feasible`).

    Algorithm
    ---------
    :func:`sweep` with :func:`~polycdpr.workspace.wrench_condition`: per chunk the
    wrench matrices of all its poses, then :func:`polycdpr.wrench.wrench_feasible`,
    whose wrench-space backend is the hyperplane-shifting closed form batched over
    poses and facets (Gouttefarde and Krut 2010; Bouchard et al. 2010).
    """
    _check_chunk_size(chunk_size)
    we = _external(robot, poses, external_wrench)
    cond = wrench_condition(rws, tensions, gravity=gravity, external_wrench=we, method=method,
                            tol=tol)
    return sweep(robot, poses, [cond], chunk_size=chunk_size,
                 progress=_legacy_progress(progress), scheduler=scheduler, store=store,
                 store_dtype=store_dtype)


def feasible_workspace(
    robot: Robot,
    poses: Any,
    rts: ConvexSet,
    rws: ConvexSet,
    acvs: ConvexSet | None = None,
    tensions: ConvexSet | None = None,
    external_wrench: ArrayLike | None = None,
    gravity: bool = False,
    twist_method: str = "cable-space",
    wrench_method: str = "wrench-space",
    tol: float | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: Progress | None = None,
    *,
    lengths: bool = False,
    scheduler: Any = None,
    store: Any = None,
    store_dtype: Any = "float64",
) -> WorkspaceResult:
    """Poses that are both twist feasible and wrench feasible.

    A designer sizes the winches for torque and speed together (seed paper,
    Introduction): this intersects :func:`twist_feasible_workspace` (RTS within the
    cable velocity limits) and :func:`wrench_feasible_workspace` (RWS within the
    tension limits) pose by pose.

    Parameters
    ----------
    robot, poses :
        As in :func:`twist_feasible_workspace`.
    rts, acvs :
        Required twist set and available cable velocity set (default: the robot's
        velocity limits).
    rws, tensions, external_wrench, gravity :
        As in :func:`wrench_feasible_workspace`.
    twist_method, wrench_method : str
        The backends of the two tests.
    tol, chunk_size, progress :
        As above (progress counts both tests: ``2 N`` steps).
    lengths : bool
        Also the cable lengths within ``robot.length_limits``
        (:func:`~polycdpr.workspace.length_condition`, the third condition, ``"length"``).
    scheduler, store, store_dtype :
        As in :func:`sweep` (Dask, a resumable zarr store, its margins' dtype).

    Returns
    -------
    WorkspaceResult
        ``kind="twist+wrench"``, ``feasible`` the conjunction.  The two margins have
        different units, so ``margin`` is dimensionless: the smaller of the twist
        margin divided by the largest cable velocity limit and the wrench margin
        divided by the largest tension limit (its sign is the verdict).  ``metrics``
        holds ``"twist_margin"`` (m/s), ``"wrench_margin"`` (the wrench backend's
        units), ``"twist_feasible"``, ``"wrench_feasible"`` (N,) as 1.0 / 0.0 and
        ``"mrcv"`` (N, m).

    Algorithm
    ---------
    :func:`sweep` with the twist and the wrench condition, then a logical and.
    """
    _check_chunk_size(chunk_size)
    we = _external(robot, poses, external_wrench)
    conds: list[Condition] = [twist_condition(rts, acvs, method=twist_method, tol=tol),
             wrench_condition(rws, tensions, gravity=gravity, external_wrench=we,
                              method=wrench_method, tol=tol)]
    if check_flag("lengths", lengths):
        from polycdpr.workspace.length import length_condition

        conds.append(length_condition(tol=tol))
    return sweep(robot, poses, conds, chunk_size=chunk_size,
                 progress=_legacy_progress(progress), scheduler=scheduler, store=store,
                 store_dtype=store_dtype)


def dynamic_feasible_workspace(
    robot: Robot,
    poses: Any,
    accelerations: ConvexSet,
    twists: ConvexSet | None = None,
    tensions: ConvexSet | None = None,
    gravity: bool = True,
    external: ArrayLike | None = None,
    method: str = "wrench-space",
    tol: float | None = None,
    **sweep_options: Any,
) -> WorkspaceResult:
    """The dynamic feasible workspace: :func:`polycdpr.dynamics.dynamic_feasible` at every pose.

    Parameters
    ----------
    robot : CableRobot
    poses : PoseGrid, LazyGrid, positions (N, dp), or (positions, orientation)
    accelerations, twists, tensions, gravity, external, method, tol :
        As in :func:`polycdpr.dynamics.dynamic_feasible`.
    **sweep_options :
        Passed to :func:`sweep` (``chunk_size``, ``progress``, ...).

    Returns
    -------
    WorkspaceResult

    Algorithm
    ---------
    :func:`sweep` with :func:`polycdpr.dynamics.dynamic_condition` (the required
    wrench set once per orientation; the wrench matrices and the closed-form
    inclusion test batched over the poses of each chunk).

    References
    ----------
    G. Gagliardini, M. Gouttefarde, S. Caro, "Determination of a dynamic feasible
    workspace for cable-driven parallel robots", Advances in Robot Kinematics 2016.
    """
    cond = dynamics.dynamic_condition(accelerations, twists, tensions, gravity, external,
                                      method, tol)
    return sweep(robot, poses, [cond], **sweep_options)
