"""The result of a workspace sweep and the connected components of its feasible region.

:class:`WorkspaceResult` is generic over the conditions a sweep evaluated: a verdict and
a signed margin per pose, the verdict and margin of each condition, named per-pose
metric arrays (for a twist condition the maximum required cable velocity of each
cable), the setting it was computed in (``metadata``), and the connected components of
the feasible region on the grid graph (a workspace that falls apart into disjoint
pieces is a design fact a user must see).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import BatchFeasibility
from polycdpr.robot.protocol import Robot
from polycdpr.workspace.poses import LazyGrid, PoseGrid, _grid_shape

__all__ = ["WorkspaceResult", "feasible_components"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class WorkspaceResult:
    """Feasibility conditions evaluated over a set of poses.

    Attributes
    ----------
    feasible : (N,) bool array
        True where every condition holds.
    margin : (N,) float array
        Signed slack of the tightest constraint at each pose, in ``units``.  With
        several conditions (whose margins have different units) it is dimensionless:
        the smallest margin divided by the scale of its condition's limits.
    metrics : dict of str to array
        Named per-pose arrays: the conditions' own (for twists ``"mrcv"``, the maximum
        required cable velocity of each cable (N, m), in m/s) and, with several
        conditions, ``"<name>_margin"`` and ``"<name>_feasible"`` (1.0 / 0.0) of each.
    violations : (N, C) bool array or None
        Which constraints break at each pose (one condition only); column ``i`` is
        constraint ``i`` counted from 0, which text for a person (``str(ws)``, the CLI)
        calls number ``i + 1`` (cable ``i + 1`` for box limits).
    kind : str
        ``"twist"``, ``"wrench"``, ``"twist+wrench"``, ...: the conditions' names.
    method : str
        The backend(s) used.
    units : str
        Units of ``margin``.
    positions : (N, dp) array or None
        None for a :class:`LazyGrid` (``grid.positions`` builds them).
    orientation : None, one orientation or (N, ...) array
    grid : PoseGrid, LazyGrid or None
        The grid the poses come from (needed by :meth:`components` and :meth:`reshape`);
        for a sweep quantified over orientations, the grid of the positions.
    per_condition : dict of str to BatchFeasibility
        Verdict, margin (in the condition's units) and violations of each condition.
    metadata : dict
        The setting: robot (name, source, limits), the conditions with their sets and
        methods, the orientation and the polycdpr version; :meth:`save` writes it into
        the file.
    """

    feasible: NDArray[np.bool_]
    margin: Array
    metrics: Mapping[str, Array] = field(default_factory=dict)
    violations: NDArray[np.bool_] | None = None
    kind: str = ""
    method: str = ""
    units: str = ""
    positions: Array | None = None
    orientation: Any = None
    grid: PoseGrid | LazyGrid | None = None
    per_condition: Mapping[str, BatchFeasibility] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.feasible.shape[0])

    @property
    def fraction(self) -> float:
        """The fraction of feasible poses (0 to 1)."""
        return float(np.count_nonzero(self.feasible)) / max(len(self), 1)

    @property
    def mrcv(self) -> Array:
        """The maximum required cable velocity (N, m) of a twist workspace."""
        if "mrcv" not in self.metrics:
            raise AttributeError(f"a {self.kind or 'generic'} workspace result has no 'mrcv'")
        return self.metrics["mrcv"]

    def reshape(self, values: ArrayLike | None = None) -> NDArray[Any]:
        """A per-pose array (``feasible`` by default) reshaped to the grid."""
        g = self._grid("reshape")
        return g.reshape(self.feasible if values is None else values)

    def _grid(self, what: str) -> PoseGrid | LazyGrid:
        if self.grid is None:
            raise InvalidInputError(
                f"{what} needs the grid structure: evaluate the workspace on a PoseGrid "
                "(polycdpr.workspace.grid)"
            )
        return self.grid

    def labels(self) -> NDArray[np.int64]:
        """Component label of every pose: ``-1`` infeasible, ``0`` the largest component,
        ``1`` the next, ... (ties broken by the smallest pose index)."""
        out = np.full(len(self), -1, dtype=np.int64)
        for k, comp in enumerate(self.components()):
            out[comp] = k
        return out

    def components(self) -> list[NDArray[np.int64]]:
        """The connected components of the feasible poses on the grid graph.

        Returns a list of sorted pose-index arrays, largest component first.
        Neighbours are grid points one step apart along one axis (:func:`grid_edges`).

        Algorithm
        ---------
        :func:`feasible_components`: the grid graph restricted to feasible poses,
        with each run of consecutive feasible poses along the last axis contracted
        to one node, split by :func:`networkx.connected_components`.
        """
        return feasible_components(self._grid("components").shape, self.feasible)

    # ---- reading by a person ---------------------------------------------------------

    def _margin_range(self) -> str:
        if len(self) == 0:
            return "none"
        return f"[{self.margin.min() + 0.0:.4g}, {self.margin.max() + 0.0:.4g}]"

    def __repr__(self) -> str:
        where = f"grid={self.grid.shape}" if self.grid is not None else f"poses={len(self)}"
        parts = [
            f"kind={self.kind!r}", where,
            f"feasible={int(np.count_nonzero(self.feasible))}/{len(self)} "
            f"({100.0 * self.fraction:.1f}%)",
            f"margin={self._margin_range()}" + (f" {self.units.split(' (')[0]}"
                                                if self.units else ""),
        ]
        if len(self.per_condition) > 1:
            parts.append("by condition: " + ", ".join(
                f"{name} {int(np.count_nonzero(r.feasible))}"
                for name, r in self.per_condition.items()))
        parts.append(f"method={self.method!r}")
        return f"WorkspaceResult({', '.join(parts)})"

    def _repr_html_(self) -> str:
        """A small table for a notebook: counts, fraction, margin range, setting."""
        import html

        robot = self.metadata.get("robot", {}) if isinstance(self.metadata, Mapping) else {}
        rows = [("kind", self.kind or "workspace"),
                ("robot", robot.get("name", "") if isinstance(robot, Mapping) else ""),
                ("poses", f"{len(self)}" + (f" on a {' x '.join(map(str, self.grid.shape))} grid"
                                            if self.grid is not None else "")),
                ("feasible", f"{int(np.count_nonzero(self.feasible))} "
                             f"({100.0 * self.fraction:.1f}%)"),
                ("margin", f"{self._margin_range()} {self.units}".rstrip())]
        if len(self.per_condition) > 1:
            rows += [(f"{name} feasible", str(int(np.count_nonzero(r.feasible))))
                     for name, r in self.per_condition.items()]
        if self.metrics:
            rows.append(("metrics", ", ".join(f"{k} {tuple(np.shape(v))}"
                                              for k, v in self.metrics.items())))
        rows.append(("method", self.method))
        if isinstance(self.metadata, Mapping) and "polycdpr_version" in self.metadata:
            rows.append(("polycdpr", str(self.metadata["polycdpr_version"])))
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>"
                       for k, v in rows if v != "")
        return f"<table><caption>WorkspaceResult</caption>{body}</table>"

    def to_dataframe(self) -> Any:
        """The per-pose results as a :class:`pandas.DataFrame` (pandas is optional).

        One row per pose; columns: the positions (``x``, ``y``, ``z``, or ``p1`` ...
        beyond three), the orientation (``orientation``, or ``orientation_1`` ... for
        a rotation matrix, row by row), ``feasible``, ``margin``, with several conditions
        each condition's ``<name>_feasible`` (bool) and ``<name>_margin``, the component
        label ``component`` (``-1`` infeasible, ``0`` the largest) on a grid, and every
        metric (one of C columns as ``name_1 .. name_C``, counted from 1 as the cables
        are).  The setting is in ``df.attrs["metadata"]``.

        Raises ImportError, naming ``pip install pandas``, when pandas is not installed.

        Examples
        --------
        >>> from polycdpr import load_robot, workspace
        >>> from polycdpr.sets import Box
        >>> ws = workspace.twist_feasible_workspace(
        ...     load_robot("paper-planar"), workspace.grid([[0.5, 3.0], [0.5, 2.0]], [6, 4]),
        ...     Box([-1, -1], [1, 1]))
        >>> df = ws.to_dataframe()  # doctest: +SKIP
        >>> list(df.columns)[:4]  # doctest: +SKIP
        ['x', 'y', 'feasible', 'margin']
        """
        try:
            import pandas as pd  # type: ignore[import-untyped,import-not-found,unused-ignore]
        except ImportError as exc:
            raise ImportError(
                "WorkspaceResult.to_dataframe needs pandas, which polycdpr does not depend "
                "on: pip install pandas (or write the result with ws.save('ws.csv'))"
            ) from exc
        N = len(self)
        positions, orientation = self.positions, self.orientation
        if positions is None:
            if not isinstance(self.grid, LazyGrid):
                raise InvalidInputError("to_dataframe needs the positions of the poses "
                                        "(positions is None and there is no grid)")
            positions, orientation = self.grid.chunk(slice(0, len(self.grid)))
        P = np.asarray(positions, dtype=np.float64)
        names = ["x", "y", "z"] if P.shape[1] <= 3 else [f"p{k + 1}" for k in range(P.shape[1])]
        cols: dict[str, Any] = {names[k]: P[:, k] for k in range(P.shape[1])}
        if orientation is not None:
            ori = np.asarray(orientation, dtype=np.float64)
            if not (ori.ndim in (1, 3) and ori.shape[0] == N):
                ori = np.broadcast_to(ori, (N, *ori.shape))
            flat = ori.reshape(N, -1)
            if flat.shape[1] == 1:
                cols["orientation"] = flat[:, 0]
            else:
                cols.update({f"orientation_{k + 1}": flat[:, k] for k in range(flat.shape[1])})
        cols["feasible"] = np.asarray(self.feasible, dtype=bool)
        cols["margin"] = np.asarray(self.margin, dtype=np.float64)
        if len(self.per_condition) > 1:
            for name, r in self.per_condition.items():
                cols[f"{name}_feasible"] = np.asarray(r.feasible, dtype=bool)
                cols[f"{name}_margin"] = np.asarray(r.margin, dtype=np.float64)
        if self.grid is not None:
            cols["component"] = self.labels()
        for key, value in self.metrics.items():
            if key in cols:
                continue  # a condition's verdict and margin, already a column
            v = np.asarray(value)
            if v.ndim == 1:
                cols[key] = v
            else:
                flat = v.reshape(N, -1)
                cols.update({f"{key}_{k + 1}": flat[:, k] for k in range(flat.shape[1])})
        df = pd.DataFrame(cols)
        df.attrs["metadata"] = dict(self.metadata)
        return df

    def __str__(self) -> str:
        """A summary for a person: counts, margins, and the constraints that break most
        often, numbered from 1 (cable 1, facet 1, ...: column ``i`` of ``violations``
        is number ``i + 1``)."""
        robot = self.metadata.get("robot", {}) if isinstance(self.metadata, Mapping) else {}
        shape = "poses on a " + " x ".join(str(k) for k in self.grid.shape) + " grid" \
            if self.grid is not None else "poses"
        lines = [f"{self.kind or 'workspace'} workspace"
                 + (f" of {robot['name']}" if robot.get("name") else "")
                 + f": {len(self)} {shape}, method {self.method or '?'}",
                 f"feasible: {int(np.count_nonzero(self.feasible))} of {len(self)} "
                 f"({self.fraction:.4f})",
                 f"margin: {self._margin_range()} {self.units}".rstrip()]
        if len(self.per_condition) > 1:
            for name, r in self.per_condition.items():
                lines.append(f"{name} feasible: {int(np.count_nonzero(r.feasible))} of {len(self)}")
        labels = {c.get("name"): c.get("constraint", "constraint")
                  for c in self.metadata.get("conditions", ()) if isinstance(c, Mapping)}
        for name, r in self.per_condition.items():
            if r.violations is None or r.violations.size == 0:
                continue
            counts = np.count_nonzero(r.violations, axis=0)
            worst = [int(i) for i in np.argsort(-counts, kind="stable")[:3] if counts[i] > 0]
            if worst:
                what = labels.get(name, "constraint")
                # numbered from 1 for a person, as the cables on the robot
                lines.append(f"{name}: most often broken " + ", ".join(
                    f"{what} {i + 1} ({int(counts[i])} poses)" for i in worst))
        if "capacity" in self.metrics and len(self):
            cap = np.asarray(self.metrics["capacity"], dtype=np.float64)
            finite = cap[np.isfinite(cap)]
            lines.append("twist capacity: " + (
                f"[{finite.min() + 0.0:.4g}, {finite.max() + 0.0:.4g}] x RTS" if finite.size
                else "no finite value")
                + "".join(f", {what} at {int(np.count_nonzero(cap == v))} poses"
                          for v, what in ((np.inf, "unbounded"), (-np.inf, "no feasible scale"))
                          if np.any(cap == v)))
        if "mrcv" in self.metrics and len(self):
            lines.append("max MRCV: " + ", ".join(
                f"cable {i + 1}: {v:.4g}" for i, v in enumerate(self.mrcv.max(axis=0)))
                + " m/s")
        return "\n".join(lines)

    def plot(self, robot: Robot | None = None, kind: str = "auto", **options: Any) -> Any:
        """The picture of this workspace: a planar map, a slice grid or a 3-D view.

        :func:`polycdpr.plot_spatial.plot_workspace` (``kind`` ``"auto"``, ``"map"``,
        ``"slices"`` or ``"3d"``; ``save="ws.png"``, ``axis``, ``slices``, ...);
        returns the matplotlib Figure.
        """
        # matplotlib loads only when a picture is asked for (as DataFrame.plot does)
        from polycdpr.plot_spatial import plot_workspace

        return plot_workspace(self, robot, kind, **options)

    # ---- files -------------------------------------------------------------------------

    def save(self, path: str | Path) -> Path:
        """Write the result with its setting to ``path`` (``.npz`` or ``.csv``).

        The ``.npz`` holds every array (positions, feasible, margin, metrics,
        violations, grid shape and axes, component labels) and the metadata as JSON;
        the ``.csv`` a line of column names, the metadata as comments (``# key:
        JSON``), then one row per pose (positions, feasible, margin, component,
        metrics; a metric (N, C) as columns ``name_1 .. name_C``), readable with
        ``numpy.loadtxt(path, delimiter=",", skiprows=1)``,
        ``numpy.genfromtxt(path, delimiter=",", names=True)`` or
        ``pandas.read_csv(path, comment="#")``.  Returns the path written.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from polycdpr import load_robot, workspace
        >>> from polycdpr.sets import Box
        >>> robot = load_robot("paper-planar")
        >>> ws = workspace.twist_feasible_workspace(
        ...     robot, workspace.grid([[0.5, 3.0], [0.5, 2.0]], [6, 4]), Box([-1, -1], [1, 1]))
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "ws.npz"
        >>> back = workspace.WorkspaceResult.load(ws.save(path))
        >>> bool((back.feasible == ws.feasible).all()), back.metadata["robot"]["name"]
        (True, 'paper-planar')
        """
        from polycdpr.workspace import _files

        return _files.save(self, Path(path))

    @classmethod
    def load(cls, path: str | Path) -> WorkspaceResult:
        """A result written by :meth:`save` (``.npz`` or ``.csv``), with its metadata."""
        from polycdpr.workspace import _files

        return _files.load(Path(path))


def feasible_components(shape: Sequence[int], feasible: ArrayLike) -> list[NDArray[np.int64]]:
    """Connected components of the True cells of a grid mask (axis neighbourhood).

    Parameters
    ----------
    shape : tuple of int
        The grid shape (C order).
    feasible : (N,) bool array, N = prod(shape)

    Returns
    -------
    list of (k,) int arrays
        Sorted flat indices of each component, largest first (ties: smallest index).

    Algorithm
    ---------
    Run-length contraction, then breadth-first search: along the last axis,
    consecutive True cells form a run (labelled by a cumulative sum of run starts);
    two runs are adjacent when some cell of one is a grid neighbour (along another
    axis, index arithmetic with the axis stride) of a cell of the other; the graph
    of runs (duplicate run pairs removed by ``numpy.unique`` on one int64 key) goes to
    :func:`networkx.connected_components`.  A grid of N cells with smooth regions
    has about N / (last axis length) runs, so the Python-level graph stays small.

    Examples
    --------
    >>> from polycdpr import workspace
    >>> [c.tolist() for c in workspace.feasible_components((2, 3), [1, 0, 1, 1, 0, 1])]
    [[0, 3], [2, 5]]
    """
    shp = _grid_shape(shape)
    raw = np.asarray(feasible)
    N = int(np.prod(shp))
    if raw.shape not in ((N,), shp):
        raise InvalidInputError(
            f"feasible must have {N} entries, shape ({N},) or {shp}, for a grid {shp}, "
            f"got shape {raw.shape}"
        )
    if raw.dtype.kind != "b" and not (
        raw.dtype.kind in "iuf" and bool(np.all((raw == 0) | (raw == 1)))
    ):
        # a NaN or a margin would otherwise read as True
        raise InvalidInputError(
            f"feasible must be a boolean mask (or 0/1 values), got dtype {raw.dtype}"
        )
    f = raw.astype(bool).reshape(-1)
    if not f.any():
        return []
    F = f.reshape(shp)
    start = F.copy()
    start[..., 1:] &= ~F[..., :-1]
    run = np.cumsum(start.reshape(-1)) - 1  # run label of every cell (valid where f)
    n_runs = int(run[-1]) + 1
    pairs = []
    stride = 1
    strides = []
    for size in reversed(shp):
        strides.append(stride)
        stride *= size
    strides.reverse()
    idx = np.arange(N, dtype=np.int64).reshape(shp)
    for ax in range(len(shp) - 1):
        a = np.take(idx, np.arange(shp[ax] - 1), axis=ax).reshape(-1)
        both = f[a] & f[a + strides[ax]]
        a = a[both]
        pairs.append(np.stack([run[a], run[a + strides[ax]]], axis=1))
    G = nx.Graph()
    G.add_nodes_from(range(n_runs))
    if pairs:
        P = np.concatenate(pairs, axis=0)
        if P.shape[0]:
            # one int64 key per run pair: numpy.unique on a 1-D array sorts fast
            key = np.unique(P[:, 0] * n_runs + P[:, 1])
            G.add_edges_from(np.stack([key // n_runs, key % n_runs], axis=1).tolist())
    label = np.empty(n_runs, dtype=np.int64)
    for k, comp in enumerate(nx.connected_components(G)):
        label[list(comp)] = k
    cells = np.flatnonzero(f)
    lab = label[run[cells]]
    order = np.argsort(lab, kind="stable")  # cells stay sorted within a component
    bounds = np.flatnonzero(np.diff(lab[order])) + 1
    comps = [np.asarray(c, dtype=np.int64) for c in np.split(cells[order], bounds)]
    comps.sort(key=lambda c: (-c.size, int(c[0])))
    return comps
