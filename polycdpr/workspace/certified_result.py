"""The result of :func:`~polycdpr.workspace.certify`: :class:`CertifiedWorkspace`.

Boxes of positions that tile the region, each proved feasible, proved infeasible or
left undetermined; their volumes, connected components (networkx), point location
through the bisection tree, a plot, and an ``.npz`` file.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError

__all__ = ["STATUSES", "CertifiedWorkspace"]

Bool = NDArray[np.bool_]

STATUSES = ("feasible", "infeasible", "undetermined")

_COLOURS = {"feasible": "#4daf4a", "infeasible": "#e41a1c", "undetermined": "#bdbdbd"}


class CertifiedWorkspace:
    """Boxes of positions, each proved feasible, proved infeasible or undetermined.

    Attributes
    ----------
    lo, hi : ndarray (K, d)
        The boxes (rows); together they tile ``region``.
    status : ndarray (K,) of str
        ``"feasible"``, ``"infeasible"`` or ``"undetermined"``.
    region : (lo, hi)
    truncated : bool
        True when ``max_boxes`` stopped the bisection early.
    min_width : float

    Examples
    --------
    :func:`~polycdpr.workspace.certify` builds it; by hand, two boxes tiling a square:

    >>> cw = CertifiedWorkspace([[0, 0], [1, 0]], [[1, 2], [2, 2]],
    ...                         ["feasible", "undetermined"], ([0, 0], [2, 2]))
    >>> cw.fraction("feasible"), cw.contains([[0.5, 1.0], [3.0, 1.0]]).tolist()
    (0.5, [0, -1])
    """

    def __init__(self, lo: ArrayLike, hi: ArrayLike, status: ArrayLike, region: Any, *,
                 tree: dict[str, NDArray[Any]] | None = None, truncated: bool = False,
                 min_width: float = float("nan")) -> None:
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        self.status = np.asarray(status).astype("<U12")
        bad = ~np.isin(self.status, STATUSES)
        if bad.any():
            raise InvalidInputError(
                f"status must be one of {STATUSES}, got {self.status[bad][0]!r}"
            )
        self.region = (np.asarray(region[0], dtype=np.float64), np.asarray(region[1], np.float64))
        self.truncated = bool(truncated)
        self.min_width = float(min_width)
        self._tree = tree
        for arr in (self.lo, self.hi, self.status):
            arr.setflags(write=False)

    @property
    def dim(self) -> int:
        return int(self.lo.shape[1])

    def _mask(self, status: str | None) -> Bool:
        if status is None:
            return np.ones(self.status.shape, dtype=bool)
        if status not in STATUSES:
            raise InvalidInputError(f"status must be one of {STATUSES} or None, got {status!r}")
        return np.asarray(self.status == status)

    def volume(self, status: str | None = None) -> float:
        """Total volume (area in 2-D) of the boxes with ``status`` (all boxes for None)."""
        m = self._mask(status)
        return float(np.prod(self.hi[m] - self.lo[m], axis=1).sum())

    def fraction(self, status: str | None = None) -> float:
        """``volume(status)`` over the region's volume."""
        return self.volume(status) / float(np.prod(self.region[1] - self.region[0]))

    def graph(self, status: str = "feasible") -> Any:
        """A :class:`networkx.Graph` of the boxes with ``status``; edges join boxes that
        share a face (a (d-1)-dimensional piece of boundary)."""
        import networkx as nx

        idx = np.flatnonzero(self._mask(status))
        G = nx.Graph()
        G.add_nodes_from(idx.tolist())
        lo, hi = self.lo[idx], self.hi[idx]
        d = self.dim
        for ax in range(d):
            others = [o for o in range(d) if o != ax]
            o_hi = np.argsort(hi[:, ax], kind="stable")
            o_lo = np.argsort(lo[:, ax], kind="stable")
            vh, vl = hi[o_hi, ax], lo[o_lo, ax]
            for v in np.intersect1d(vh, vl):
                Ib = o_hi[np.searchsorted(vh, v, "left"):np.searchsorted(vh, v, "right")]
                Jb = o_lo[np.searchsorted(vl, v, "left"):np.searchsorted(vl, v, "right")]
                ok = np.ones((Ib.size, Jb.size), dtype=bool)
                for o in others:
                    ok &= (lo[Ib, None, o] < hi[None, Jb, o]) & (lo[None, Jb, o] < hi[Ib, None, o])
                a, b = np.nonzero(ok)
                G.add_edges_from(zip(idx[Ib[a]].tolist(), idx[Jb[b]].tolist(), strict=True))
        return G

    def components(self, status: str = "feasible") -> list[NDArray[np.int64]]:
        """Connected sets of boxes with ``status`` (box indices), largest volume first."""
        import networkx as nx

        comps = [np.array(sorted(c), dtype=np.int64)
                 for c in nx.connected_components(self.graph(status))]
        vol = np.prod(self.hi - self.lo, axis=1)
        return sorted(comps, key=lambda c: -float(vol[c].sum()))

    def contains(self, poses: ArrayLike) -> NDArray[np.int64]:
        """The index of the certified box holding each position (N, d); -1 outside.

        A position on a face shared by two boxes gets one of them.
        """
        X = as_finite("poses", poses)
        if X.ndim == 1:
            X = X[None]
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise InvalidInputError(f"poses must have shape (N, {self.dim}), got {X.shape}")
        inside = ((X >= self.region[0]) & (X <= self.region[1])).all(axis=1)
        if self._tree is None:
            out = np.full(X.shape[0], -1, dtype=np.int64)
            for k in range(0, X.shape[0], 256):
                blk = X[k:k + 256]
                inb = (blk[:, None] >= self.lo) & (blk[:, None] <= self.hi)
                hit = np.asarray(inb.all(axis=2))
                out[k:k + 256] = np.where(hit.any(axis=1), hit.argmax(axis=1), -1)
            return out
        t = self._tree
        node = np.zeros(X.shape[0], dtype=np.int64)
        rows = np.arange(X.shape[0])
        while True:
            inner = np.asarray(t["left"][node] >= 0)
            if not inner.any():
                break
            r, nd = rows[inner], node[inner]
            go_right = X[r, t["axis"][nd]] > t["value"][nd]
            node[r] = t["left"][nd] + go_right
        return np.where(inside, t["leaf"][node], -1).astype(np.int64)

    def plot(self, ax: Any = None, *, at: float | None = None, dims: Sequence[int] = (0, 1)) -> Any:
        """Draw the boxes coloured by status (2-D), or the slice ``x[other] = at`` (3-D).

        ``at`` defaults to the middle of the region along the coordinate not in
        ``dims``.  Returns the matplotlib Axes.
        """
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection
        from matplotlib.patches import Patch

        i, j = (int(dims[0]), int(dims[1]))
        keep = np.ones(self.status.shape, dtype=bool)
        if self.dim == 3:
            k = ({0, 1, 2} - {i, j}).pop()
            z = float(self.region[0][k] / 2 + self.region[1][k] / 2) if at is None else float(at)
            keep = (self.lo[:, k] <= z) & (z <= self.hi[:, k])
        if ax is None:
            _, ax = plt.subplots()
        for st in STATUSES:
            m = keep & (self.status == st)
            lo, hi = self.lo[m], self.hi[m]
            quads = np.stack([np.stack([lo[:, i], lo[:, j]], 1), np.stack([hi[:, i], lo[:, j]], 1),
                              np.stack([hi[:, i], hi[:, j]], 1), np.stack([lo[:, i], hi[:, j]], 1)],
                             axis=1)
            ax.add_collection(
                PolyCollection(list(quads), facecolors=_COLOURS[st], edgecolors="none")
            )
        ax.set_xlim(self.region[0][i], self.region[1][i])
        ax.set_ylim(self.region[0][j], self.region[1][j])
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[i]} (m)")
        ax.set_ylabel(f"{'xyz'[j]} (m)")
        # below the axes: inside them the legend would cover boxes
        ax.legend(handles=[Patch(color=_COLOURS[s], label=f"{s} ({100 * self.fraction(s):.1f} %)")
                           for s in STATUSES], loc="upper center", bbox_to_anchor=(0.5, -0.14),
                  ncol=len(STATUSES), fontsize="small", frameon=False)
        return ax

    def save(self, path: str | Path) -> None:
        """Write the boxes, statuses, region and bisection tree to an ``.npz`` file."""
        tree: dict[str, Any] = dict(self._tree or {})
        np.savez_compressed(
            path, lo=self.lo, hi=self.hi,
            status=np.searchsorted(np.asarray(STATUSES), self.status).astype(np.int8),
            region_lo=self.region[0], region_hi=self.region[1],
            truncated=self.truncated, min_width=self.min_width,
            **{f"tree_{k}": v for k, v in tree.items()},
        )

    @classmethod
    def load(cls, path: str | Path) -> CertifiedWorkspace:
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as f:
            keys = set(f.files)
            tree = ({k[5:]: f[k] for k in keys if k.startswith("tree_")}
                    if "tree_leaf" in keys else None)
            return cls(f["lo"], f["hi"], np.asarray(STATUSES)[f["status"]],
                       (f["region_lo"], f["region_hi"]), tree=tree,
                       truncated=bool(f["truncated"]), min_width=float(f["min_width"]))

    def __repr__(self) -> str:
        parts = ", ".join(f"{s} {100 * self.fraction(s):.1f} %" for s in STATUSES)
        trunc = ", truncated" if self.truncated else ""
        return f"CertifiedWorkspace({self.status.size} boxes in {self.dim}-D: {parts}{trunc})"
