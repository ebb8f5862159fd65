"""The boundary of a planar twist feasible workspace, traced from its closed-form
conditions (seed paper, Sec. 3.2) for the maps of :mod:`polycdpr.plot`.

Each condition's zero line is traced on a fine grid, cut where another condition
fails, and its corners are placed by bisection; the maps check the conditions
against the sweep's verdicts before they draw them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr._validation import as_vector
from polycdpr.errors import InvalidInputError

__all__ = ["BOUNDARY_RESOLUTION", "closed_form_conditions", "tfw_boundary"]

Float = NDArray[np.float64]


#: closed-form boundaries are traced on a grid of this many points along the longer side
BOUNDARY_RESOLUTION = 400
#: bisection steps placing a corner of a traced boundary (2^-50 of a grid step)
_BISECTIONS = 50


def _condition_grid(conditions: Any, x: ArrayLike, y: ArrayLike, orientation: Any,
                    resolution: int) -> tuple[Float, Float, Float]:
    """The conditions' values on a fine grid over ``[x0, x1] x [y0, y1]``: (ny, nx, K)."""
    from polycdpr import twist

    xw = as_vector("x", x)
    yw = as_vector("y", y)
    if xw.size < 2 or yw.size < 2 or not (xw[0] < xw[-1] and yw[0] < yw[-1]):
        raise InvalidInputError("x and y must span increasing ranges [lo, ..., hi]")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) \
            or resolution < 8:
        raise InvalidInputError(f"resolution must be an integer >= 8, got {resolution!r}")
    wx, wy = float(xw[-1] - xw[0]), float(yw[-1] - yw[0])
    h = max(wx, wy) / (int(resolution) - 1)
    xs = np.linspace(xw[0], xw[-1], max(int(np.ceil(wx / h)) + 1, 8))
    ys = np.linspace(yw[0], yw[-1], max(int(np.ceil(wy / h)) + 1, 8))
    P = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    G = twist.tfw_values(conditions, P, orientation)
    return xs, ys, G.reshape(ys.size, xs.size, -1)


def closed_form_conditions(robot: Any, rts: Any, acvs: Any) -> list[Any] | None:
    """The TFW conditions of :func:`polycdpr.twist.tfw_conditions` for a planar map,
    or None where they do not exist (a non-polyhedral RTS or ACVS, a spatial robot)."""
    from polycdpr import twist

    if getattr(robot, "dp", None) != 2:
        return None
    try:
        return twist.tfw_conditions(robot, rts, acvs)
    except InvalidInputError:
        return None


def tfw_boundary(
    conditions: Sequence[Any],
    x: ArrayLike,
    y: ArrayLike,
    *,
    orientation: Any = None,
    resolution: int = BOUNDARY_RESOLUTION,
    tol: float | None = None,
) -> list[Float]:
    """The boundary of the twist feasible workspace of a planar robot, from its conditions.

    Parameters
    ----------
    conditions : list of TFWCondition
        From :func:`polycdpr.twist.tfw_conditions` (a robot whose positions are 2-D).
    x, y : array_like
        The window: its first and last values are its limits (m), e.g. the axes of
        the sweep's grid.
    orientation : optional, the platform's constant orientation
    resolution : int
        Points of the tracing grid along the window's longer side.
    tol : float, optional
        Relative tolerance: a condition counts as satisfied down to ``-rtol(tol)``
        times the largest limit.

    Returns
    -------
    list of (P, 2) arrays
        Polylines (points as rows) along the part of each condition's zero set where
        every other condition holds: together, the boundary ``margin = 0`` inside
        the window.

    Algorithm
    ---------
    Seed paper, Sec. 3.2: the TFW is ``{p : g_k(p) >= 0 for all k}`` with one smooth
    condition ``g_k`` per (ACVS row, RTS vertex).  Each ``g_k`` is traced at 0 on
    its own (marching squares, ``contourpy``; the zero set of one smooth function,
    not of their minimum, so the lines carry no staircase and no rounding of the
    corners); coincident conditions are traced once.  The pieces where another
    condition is negative are cut off, and each cut is placed by bisection on the
    exact conditions along the traced segment, so the corners of the workspace
    are where two conditions vanish together.

    Examples
    --------
    >>> from polycdpr import Box, load_robot, twist
    >>> robot = load_robot("paper-planar")
    >>> conds = twist.tfw_conditions(robot, Box([-1, -1], [1, 1]), Box([-1.3] * 3, [1.3] * 3))
    >>> lines = tfw_boundary(conds, [0.05, 3.45], [0.05, 2.45])
    >>> margin = twist.tfw_values(conds, np.vstack(lines)).min(axis=1)
    >>> bool(np.abs(margin).max() < 1e-5)
    True
    """
    if isinstance(conditions, (str, bytes)) or not isinstance(conditions, Sequence) \
            or len(conditions) == 0:
        raise InvalidInputError("conditions must be a non-empty list of TFWCondition")
    xs, ys, G = _condition_grid(conditions, x, y, orientation, resolution)
    return _trace(conditions, xs, ys, G, orientation, tol)


def _trace(conditions: Sequence[Any], xs: Float, ys: Float, G: Float, orientation: Any,
           tol: float | None) -> list[Float]:
    """:func:`tfw_boundary` on the conditions' values ``G`` (ny, nx, K) over a grid."""
    from contourpy import contour_generator

    from polycdpr import twist

    K = G.shape[2]
    scale = max(float(np.max([abs(getattr(c, "bound", 0.0)) for c in conditions])),
                float(np.abs(G).max()), tolerance.TINY)
    band = tolerance.rtol(tol) * scale
    # the same function twice (a symmetric RTS and ACVS: max at t, min at -t); two
    # different analytic conditions do not agree at a thousand scattered grid points
    sample = G.reshape(-1, K)[:: max(1, G.shape[0] * G.shape[1] // 1000)]
    twin = np.abs(sample[:, :, None] - sample[:, None, :]).max(axis=0) <= band
    lines: list[Float] = []
    done = np.zeros(K, dtype=bool)
    for k in range(K):
        if done[k]:
            continue
        done |= twin[k]
        Gk = G[:, :, k]
        if not Gk.min() < 0.0 < Gk.max():
            continue
        others = ~twin[k]
        for path in contour_generator(xs, ys, Gk).lines(0.0):
            pts = np.asarray(path, dtype=np.float64)
            if pts.shape[0] < 2:
                continue
            pts = _on_grid_edges(pts, xs, ys, Gk, conditions[k], orientation)
            slack = (twist.tfw_values(conditions, pts, orientation)[:, others].min(axis=1)
                     if others.any() else np.zeros(pts.shape[0]))
            lines += _keep_where(pts, slack >= -band, conditions, others, orientation)
    return lines


def _on_grid_edges(pts: Float, xs: Float, ys: Float, Gk: Float, condition: Any,
                   orientation: Any) -> Float:
    """Traced vertices moved onto the exact zero of their condition on their grid edge.

    Marching squares puts each vertex on an edge between two grid nodes, where the
    condition's linear interpolation vanishes; the condition itself vanishes nearby
    on the same edge (it changes sign there), found by bisection.
    """
    ix = np.clip(np.searchsorted(xs, pts[:, 0]) - 1, 0, xs.size - 2)
    iy = np.clip(np.searchsorted(ys, pts[:, 1]) - 1, 0, ys.size - 2)
    hx, hy = xs[1] - xs[0], ys[1] - ys[0]
    on_x = np.minimum(np.abs(pts[:, 0] - xs[ix]), np.abs(pts[:, 0] - xs[ix + 1])) \
        <= 1e-6 * hx  # a vertical edge: x is a grid value
    on_y = np.minimum(np.abs(pts[:, 1] - ys[iy]), np.abs(pts[:, 1] - ys[iy + 1])) \
        <= 1e-6 * hy
    vert = on_x & ~on_y
    horiz = on_y & ~on_x
    a, b = pts.copy(), pts.copy()
    cx = np.where(np.abs(pts[:, 0] - xs[ix]) <= np.abs(pts[:, 0] - xs[ix + 1]), ix, ix + 1)
    cy = np.where(np.abs(pts[:, 1] - ys[iy]) <= np.abs(pts[:, 1] - ys[iy + 1]), iy, iy + 1)
    a[vert] = np.column_stack([xs[cx[vert]], ys[iy[vert]]])
    b[vert] = np.column_stack([xs[cx[vert]], ys[iy[vert] + 1]])
    a[horiz] = np.column_stack([xs[ix[horiz]], ys[cy[horiz]]])
    b[horiz] = np.column_stack([xs[ix[horiz] + 1], ys[cy[horiz]]])
    ga = np.where(vert, Gk[iy, cx], Gk[cy, ix])
    gb = np.where(vert, Gk[iy + 1, cx], Gk[cy, ix + 1])
    sel = (vert | horiz) & (np.sign(ga) * np.sign(gb) < 0)
    if not sel.any():
        return pts
    a, b, neg_a = a[sel], b[sel], ga[sel] < 0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (a + b)
        same = (np.asarray(condition(mid, orientation)) < 0) == neg_a
        a[same], b[~same] = mid[same], mid[~same]
    out = pts.copy()
    out[sel] = 0.5 * (a + b)
    return out


def _keep_where(pts: Float, inside: NDArray[np.bool_], conditions: Sequence[Any],
                others: NDArray[np.bool_], orientation: Any) -> list[Float]:
    """The runs of a polyline where ``inside`` holds, each cut at the exact crossing."""
    from polycdpr import twist

    if inside.all():
        return [pts]
    cuts = np.flatnonzero(inside[:-1] != inside[1:])  # the segment (i, i + 1) crosses
    a, b = pts[cuts].copy(), pts[cuts + 1].copy()
    a_in = inside[cuts]
    for _ in range(_BISECTIONS):
        mid = 0.5 * (a + b)
        ok = twist.tfw_values(conditions, mid, orientation)[:, others].min(axis=1) >= 0.0
        move_a = ok == a_in
        a[move_a], b[~move_a] = mid[move_a], mid[~move_a]
    cross = dict(zip(cuts.tolist(), 0.5 * (a + b), strict=True))
    out: list[Float] = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(np.int8), [0]])))
    for s, e in zip(edges[::2], edges[1::2] - 1, strict=True):  # runs [s, e] inside
        run = [pts[s:e + 1]]
        if s > 0:
            run.insert(0, cross[s - 1][None, :])
        if e < pts.shape[0] - 1:
            run.append(cross[e][None, :])
        out.append(np.vstack(run))
    return [p for p in out if p.shape[0] >= 2]


def _closed_form_region(key: str, conds: Sequence[Any], xs: Float, ys: Float,
                        mask: NDArray[np.bool_], orientation: Any
                        ) -> tuple[Float, Float, Float, list[Float]]:
    """The fine-grid margin and the boundary lines of a TFW from its conditions, after
    checking them against the mask at the grid poses."""
    from polycdpr import twist

    P = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    at_grid = twist.tfw_values(conds, P, orientation).min(axis=1).reshape(mask.shape)
    scale = max(float(np.abs(at_grid).max()), tolerance.TINY)
    # the mask may come from an LP backend: verdicts within its accuracy may differ
    band = tolerance.threshold(tolerance.lp_rtol(), scale)
    wrong = ((at_grid >= 0.0) != mask) & (np.abs(at_grid) > band)
    if wrong.any():
        raise InvalidInputError(
            f"conditions[{key!r}] contradict masks[{key!r}] at {int(wrong.sum())} of "
            f"{mask.size} grid poses (are they for the same robot, sets and grid?)"
        )
    fx, fy, G = _condition_grid(conds, xs, ys, orientation, BOUNDARY_RESOLUTION)
    return fx, fy, G.min(axis=2), _trace(conds, fx, fy, G, orientation, None)
