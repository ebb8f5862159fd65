"""Pictures of workspaces over pose grids: planar maps, slice grids and 3-D views.

(About 850 lines: the three views, the interactive view's entry and the titles
from result metadata share their validation, colour scale and panel code, and
:func:`plot_workspace` dispatches between them.)

Every function takes plain arrays (grid axes and a margin field) and, where a
robot is drawn, anything with ``exit_points`` (and optionally
``attachment_points``); :func:`plot_workspace` reads a
:class:`~polycdpr.workspace.WorkspaceResult` and picks the view.  As in
:mod:`polycdpr.plot`, figures are built as :class:`matplotlib.figure.Figure`
objects, never through :mod:`matplotlib.pyplot`, and render headless.

The margin is the continuous, signed slack of a feasibility test (positive:
feasible).  The boundary of the feasible region is drawn as its zero level
set, interpolated inside grid cells (marching squares in 2-D, marching cubes
in 3-D), not as the staircase of the cells' verdicts.

The 3-D view needs scikit-image (``skimage.measure.marching_cubes``): it is
the well-kept implementation of Lewiner's marching cubes, and matplotlib
(``mpl_toolkits.mplot3d``) then draws the triangles.  It is imported only when
a 3-D view is asked for; without it that call raises ImportError naming the
package, and everything else works.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import Normalize, TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_finite, as_matrix, as_vector
from polycdpr.errors import InvalidInputError
from polycdpr.plot import _wrap_title
from polycdpr.robot.protocol import Robot

__all__ = [
    "DEFAULT_DPI",
    "SAVE_SUFFIXES",
    "describe_result",
    "isosurface",
    "math_text",
    "plot_isosurface",
    "plot_margin_map",
    "plot_slices",
    "plot_workspace",
    "save_figure",
    "workspace_html",
]

Float = NDArray[np.float64]

#: resolution of saved raster figures (dots per inch)
DEFAULT_DPI = 150
#: file types :func:`save_figure` writes (by suffix)
SAVE_SUFFIXES = (".png", ".pdf", ".svg")
_AXIS_NAMES = ("x", "y", "z")
#: negative margin (infeasible) red, positive (feasible) blue
_CMAP = "RdBu"


def save_figure(fig: Figure, path: str | Path, dpi: int = DEFAULT_DPI, *,
                compact: bool = False) -> Path:
    """Write ``fig`` to ``path`` as PNG, PDF or SVG (chosen by the suffix).

    ``compact=True`` writes a PNG with a palette of 256 colours (no dithering):
    line and contour figures look the same at about a third of the size (the
    paper's figures in the documentation); smooth shading may band.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(); _ = fig.add_subplot().plot([0, 1])
    >>> p = save_figure(fig, pathlib.Path(tempfile.mkdtemp()) / "a.svg")
    >>> p.read_text()[:5]
    '<?xml'
    """
    p = Path(path)
    if p.suffix.lower() not in SAVE_SUFFIXES:
        raise InvalidInputError(
            f"path must end in one of {', '.join(SAVE_SUFFIXES)}, got {str(path)!r}"
        )
    if isinstance(dpi, bool) or not isinstance(dpi, (int, np.integer)) or not 20 <= dpi <= 1200:
        raise InvalidInputError(f"dpi must be an integer in [20, 1200], got {dpi!r}")
    fmt = p.suffix.lower()[1:]
    if not (compact and fmt == "png"):
        fig.savefig(p, dpi=int(dpi), format=fmt)
        return p
    import io

    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, dpi=int(dpi), format="png")
    buf.seek(0)
    with Image.open(buf) as img:
        pal = img.convert("RGB").quantize(256, method=Image.Quantize.FASTOCTREE,
                                          dither=Image.Dither.NONE)
    # the octree averages its cells: pure white and black come out a shade off
    rgb = np.asarray(pal.getpalette() or [], dtype=np.int64).reshape(-1, 3)
    rgb[(rgb >= 250).all(axis=1)] = 255
    rgb[(rgb <= 5).all(axis=1)] = 0
    pal.putpalette(rgb.ravel().tolist())
    pal.save(p, format="PNG", optimize=True)
    return p


# --------------------------------------------------------------------------- validation


def _grid_axes(axes: Sequence[ArrayLike], dims: int, name: str = "axes") -> list[Float]:
    if len(axes) != dims:
        raise InvalidInputError(f"{name} must hold {dims} coordinate arrays, got {len(axes)}")
    out = []
    for i, a in enumerate(axes):
        v = as_vector(f"{name}[{i}]", a)
        if v.size < 2 or not np.all(np.diff(v) > 0):
            raise InvalidInputError(
                f"{name}[{i}] must be at least 2 strictly increasing values, got {v.size} values"
            )
        out.append(v)
    return out


def _field(axes: Sequence[ArrayLike], values: ArrayLike, dims: int, name: str
           ) -> tuple[list[Float], Float]:
    ax = _grid_axes(axes, dims)
    arr = as_finite(name, values)
    want = tuple(a.size for a in ax)
    if arr.shape != want:
        raise InvalidInputError(
            f"{name} must have shape {want} (one value per grid pose, axis i along axes[i]), "
            f"got {arr.shape}"
        )
    return ax, arr


def _exit_points(robot: Any, dp: int) -> Float | None:
    """The exit points of a robot, or the (m, dp) array given in its place."""
    if robot is None:
        return None
    pts = robot.exit_points if hasattr(robot, "exit_points") else robot
    return as_matrix("robot.exit_points", pts, cols=dp)


def _scale(M: Float) -> tuple[Normalize, float, float]:
    """The colour norm of a margin field (centred at 0 when it changes sign) and its range."""
    lo, hi = float(M.min()), float(M.max())
    if lo < 0.0 < hi:
        return TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi), lo, hi
    if lo == hi:
        lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    return Normalize(vmin=lo, vmax=hi), lo, hi


def _levels(lo: float, hi: float) -> Float:
    """Round filled-contour levels spanning [lo, hi], with 0 among them when crossed."""
    lv = np.asarray(MaxNLocator(nbins=12, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi),
                    dtype=np.float64)
    return np.union1d(lv, [0.0]) if lo < 0.0 < hi else lv


# --------------------------------------------------------------------------- planar panels


def _panel(ax: Any, xa: Float, xb: Float, F: Float, norm: Normalize, levels: Float,
           frame: Float | None, labels: tuple[str, str],
           boundary: list[Float] | None = None) -> Any:
    """One map of a field ``F`` (len(xa), len(xb)) with its zero contour (or the given
    boundary polylines); returns the mappable."""
    cf = ax.contourf(xa, xb, F.T, levels=levels, cmap=_CMAP, norm=norm, extend="neither")
    if boundary is not None:
        for line in boundary:
            ax.plot(line[:, 0], line[:, 1], color="k", lw=1.4)
    elif F.min() < 0.0 < F.max():
        ax.contour(xa, xb, F.T, levels=[0.0], colors="k", linewidths=1.4)
    lo = np.array([xa[0], xb[0]])
    hi = np.array([xa[-1], xb[-1]])
    if frame is not None:
        flo, fhi = frame.min(axis=0), frame.max(axis=0)
        ax.plot([flo[0], fhi[0], fhi[0], flo[0], flo[0]], [flo[1], flo[1], fhi[1], fhi[1], flo[1]],
                color="0.45", lw=0.9)
        ax.plot(frame[:, 0], frame[:, 1], "ks", ms=4, clip_on=False)
        lo, hi = np.minimum(lo, flo), np.maximum(hi, fhi)
    pad = 0.04 * float((hi - lo).max())
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    return cf


def _colorbar(fig: Figure, mappable: Any, axs: Any, units: str, lo: float, hi: float) -> None:
    label = f"margin ({units})" if units else "margin"
    cb = fig.colorbar(mappable, ax=axs, label=label + r"; black line: margin $= 0$")
    ticks = MaxNLocator(nbins=7, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    cb.set_ticks([t for t in ticks if lo <= t <= hi])


def plot_margin_map(
    x: ArrayLike,
    y: ArrayLike,
    margin: ArrayLike,
    *,
    robot: Robot | ArrayLike | None = None,
    units: str = "",
    title: str | None = None,
    conditions: Sequence[Any] | None = None,
    orientation: Any = None,
) -> Figure:
    """A planar workspace map: the margin in colour and the feasible region outlined.

    Parameters
    ----------
    x, y : (nx,), (ny,) grid coordinates (m), strictly increasing
    margin : (nx, ny) the margin at pose ``(x[i], y[j])`` (positive: feasible), as
        ``WorkspaceResult.reshape(ws.margin)`` gives it
    robot : optional, anything with ``exit_points`` (m, 2), or the (m, 2) points
    units : unit of the margin for the colour bar, e.g. ``"m/s"``
    title : str, optional; name the sets and limits the map is for
    conditions : list of TFWCondition, optional
        The closed-form conditions of the twist feasible workspace the margin is
        of (:func:`polycdpr.twist.tfw_conditions`): the boundary is then drawn
        from them (:func:`polycdpr.plot.tfw_boundary`), after checking that they
        give the margin's verdict at every grid pose (a contradiction is an
        :class:`~polycdpr.errors.InvalidInputError`).
    orientation : optional, the constant orientation the conditions are taken at

    Returns
    -------
    Figure

    Algorithm
    ---------
    Filled contours of the margin at round levels and its zero level set by
    marching squares (matplotlib ``contour``; Lorensen & Cline, 1987, in 2-D),
    linear inside each cell, so the boundary is placed between grid poses; with
    ``conditions``, the boundary is the zero set of the closed-form conditions
    of the seed paper's Sec. 3.2 instead.

    Examples
    --------
    >>> import numpy as np
    >>> x = y = np.linspace(-1.0, 1.0, 21)
    >>> M = 0.5 - np.hypot(*np.meshgrid(x, y, indexing="ij"))
    >>> fig = plot_margin_map(x, y, M, units="m/s", title="a disc")
    >>> len(fig.axes)  # the map and its colour bar
    2
    """
    (xs, ys), M = _field((x, y), margin, 2, "margin")
    frame = _exit_points(robot, 2)
    fig = Figure(figsize=(5.6, 4.4), layout="constrained")
    ax = fig.add_subplot()
    norm, lo, hi = _scale(M)
    lines = None
    if conditions is not None:
        from polycdpr.plot_boundary import _closed_form_region

        lines = _closed_form_region("conditions", conditions, xs, ys, (M >= 0.0).T,
                                    orientation)[3]
    cf = _panel(ax, xs, ys, M, norm, _levels(lo, hi), frame, ("x (m)", "y (m)"),
                boundary=lines)
    _colorbar(fig, cf, ax, units, lo, hi)
    frac = float(np.mean(M >= 0.0))
    ax.set_title((f"{_wrap_title(title, fig.get_figwidth() * 0.8)}\n" if title else "")
                 + f"margin $\\geq 0$ at {frac:.0%} of the poses", fontsize="medium")
    return fig


def plot_slices(
    axes: Sequence[ArrayLike],
    margin: ArrayLike,
    *,
    axis: int = 2,
    slices: int | Sequence[int] = 6,
    robot: Robot | ArrayLike | None = None,
    units: str = "",
    title: str | None = None,
    cols: int | None = None,
) -> Figure:
    """Slices of a spatial workspace: a grid of maps at constant ``x``, ``y`` or ``z``.

    Parameters
    ----------
    axes : three arrays (nx,), (ny,), (nz,), strictly increasing grid coordinates (m)
    margin : (nx, ny, nz) the margin per grid position (positive: feasible)
    axis : int
        The coordinate held constant in each panel (0: x, 1: y, 2: z, default).
    slices : int or sequence of int
        How many slices, spread evenly over the grid (default 6), or their indices
        along ``axis``.
    robot : optional, anything with ``exit_points`` (m, 3), or the (m, 3) points;
        exit points and their bounding box (the frame) are projected on each panel
    units : unit of the margin, e.g. ``"m/s"``
    title : str, optional; name the sets and limits the figure is for
    cols : panels per row (default: up to 3)

    Returns
    -------
    Figure
        One panel per slice and one colour bar shared by all of them (one norm).

    Algorithm
    ---------
    Per slice, the margin's filled contours at round levels and its zero level
    set by marching squares (Lorensen & Cline, 1987, in 2-D), from the
    continuous margin field; one :class:`~matplotlib.colors.TwoSlopeNorm`
    centred at 0 for the whole figure.

    Examples
    --------
    >>> import numpy as np
    >>> ax = [np.linspace(-1.0, 1.0, 11)] * 3
    >>> X, Y, Z = np.meshgrid(*ax, indexing="ij")
    >>> fig = plot_slices(ax, 0.8 - np.sqrt(X**2 + Y**2 + Z**2), slices=4)
    >>> len(fig.axes)  # four panels and one colour bar
    5
    """
    ax3, M = _field(axes, margin, 3, "margin")
    if isinstance(axis, bool) or axis not in (0, 1, 2):
        raise InvalidInputError(f"axis must be 0, 1 or 2 (x, y or z), got {axis!r}")
    n_along = ax3[axis].size
    if isinstance(slices, (int, np.integer)) and not isinstance(slices, bool):
        if not 1 <= slices <= n_along:
            raise InvalidInputError(
                f"slices must be between 1 and the {n_along} grid values along axis {axis}, "
                f"got {slices}"
            )
        idx = np.unique(np.round(np.linspace(0, n_along - 1, int(slices))).astype(int))
    else:
        idx = np.asarray(slices)
        if idx.ndim != 1 or idx.size == 0 or idx.dtype.kind not in "iu" or \
                np.any(idx < 0) or np.any(idx >= n_along):
            raise InvalidInputError(
                f"slices must be a count or indices in [0, {n_along}), got {slices!r}"
            )
    others = [i for i in range(3) if i != axis]
    ex = _exit_points(robot, 3)
    frame = None if ex is None else ex[:, others]
    k = idx.size
    ncol = min(k, 3) if cols is None else int(cols)
    if ncol < 1:
        raise InvalidInputError(f"cols must be a positive integer, got {cols!r}")
    nrow = int(np.ceil(k / ncol))
    fig = Figure(figsize=(3.3 * ncol + 1.2, 2.9 * nrow + 0.7), layout="constrained")
    norm, lo, hi = _scale(M)
    levels = _levels(lo, hi)
    labels = (f"{_AXIS_NAMES[others[0]]} (m)", f"{_AXIS_NAMES[others[1]]} (m)")
    panels, cf = [], None
    for j, i in enumerate(idx):
        ax = fig.add_subplot(nrow, ncol, j + 1)
        F = np.take(M, int(i), axis=axis)
        cf = _panel(ax, ax3[others[0]], ax3[others[1]], F, norm, levels, frame, labels)
        ax.set_title(f"${_AXIS_NAMES[axis]} = {ax3[axis][i]:.3g}$ m: "
                     f"{np.mean(F >= 0.0):.0%} feasible", fontsize="small")
        panels.append(ax)
    _colorbar(fig, cf, panels, units, lo, hi)
    if title:
        fig.suptitle(_wrap_title(title, fig.get_figwidth()), fontsize="medium")
    return fig


# --------------------------------------------------------------------------- 3-D


def _on_edges(M: Float, verts: Float, level: float) -> Float:
    """Vertices (index space) recomputed in float64 on their grid edges.

    scikit-image works in float32 (vertices good to about 1e-7 of the grid);
    each vertex lies on an edge between two grid nodes (two integer
    coordinates), where the field's linear interpolation equals ``level``.
    """
    near = np.round(verts)
    off = np.abs(verts - near)
    axis = np.argmax(off, axis=1)
    edge = off[np.arange(verts.shape[0]), axis] > 0.0  # else the vertex is a grid node
    rows, a = np.flatnonzero(edge), axis[edge]
    k = np.arange(rows.size)
    lo = near[rows].astype(np.int64)
    lo[k, a] = np.floor(verts[rows, a]).astype(np.int64)
    hi = lo.copy()
    hi[k, a] += 1
    m0, m1 = M[tuple(lo.T)], M[tuple(hi.T)]
    # an edge carries a vertex only where the field crosses the level: m1 != m0
    out = near.copy()
    out[rows, a] = lo[k, a] + np.clip((level - m0) / (m1 - m0), 0.0, 1.0)
    return out


def isosurface(axes: Sequence[ArrayLike], values: ArrayLike, level: float = 0.0,
               closed: bool = False) -> tuple[Float, NDArray[np.int64]]:
    """The level set ``values = level`` of a field on a 3-D grid, as triangles.

    Parameters
    ----------
    axes : three strictly increasing coordinate arrays (nx,), (ny,), (nz,)
    values : (nx, ny, nz) the field (e.g. a workspace margin)
    level : float
    closed : bool
        Close the surface where the region ``values >= level`` meets the grid's
        boundary (so a 3-D view shows a solid, not an open shell); those cap
        vertices lie on the grid's bounding box.

    Returns
    -------
    vertices : (K, 3) points in the grid's coordinates (m); K = 0 if the field
        does not cross ``level`` (and, when closed, no pose reaches it)
    faces : (F, 3) indices into ``vertices``

    Algorithm
    ---------
    Marching cubes (Lorensen & Cline, 1987) in Lewiner et al.'s topologically
    consistent form (``skimage.measure.marching_cubes``) in index space; each
    vertex lies on a grid edge where the linear interpolation of the field
    equals ``level`` (recomputed there in float64: scikit-image works in
    float32), and is mapped to coordinates by the same linear
    interpolation of the axes (exact for non-uniform axes too).  ``closed``
    pads the grid with one layer far below ``level`` placed a hair outside the
    box (a relative 1e-9 of the extent), and clips the caps onto the box.

    Examples
    --------
    >>> import numpy as np
    >>> ax = [np.linspace(-1.0, 1.0, 17)] * 3
    >>> X, Y, Z = np.meshgrid(*ax, indexing="ij")
    >>> V, F = isosurface(ax, 0.5 - np.sqrt(X**2 + Y**2 + Z**2))
    >>> bool(np.allclose(np.linalg.norm(V, axis=1), 0.5, atol=0.02))
    True
    """
    try:
        from skimage.measure import marching_cubes
    except ImportError as exc:  # pragma: no cover - scikit-image is installed in CI
        raise ImportError(
            "the 3-D workspace view needs scikit-image (pip install scikit-image)"
        ) from exc
    ax3, M = _field(axes, values, 3, "values")
    lv = float(as_finite("level", level))
    if closed:
        below = float(min(M.min(), lv)) - 1.0 - float(np.ptp(M))
        M = np.pad(M, 1, constant_values=below)
        ax3 = [np.concatenate([[a[0] - 1e-9 * np.ptp(a)], a, [a[-1] + 1e-9 * np.ptp(a)]])
               for a in ax3]
    empty = (np.empty((0, 3)), np.empty((0, 3), dtype=np.int64))
    if not M.min() < lv < M.max():
        return empty
    verts, faces, _, _ = marching_cubes(M, level=lv, allow_degenerate=False)
    idx = _on_edges(M, np.asarray(verts, dtype=np.float64), lv)
    V = np.column_stack([np.interp(idx[:, i], np.arange(a.size), a)
                         for i, a in enumerate(ax3)])
    if closed:
        V = np.clip(V, [a[1] for a in ax3], [a[-2] for a in ax3])
    return V.astype(np.float64), np.asarray(faces, dtype=np.int64)


def _shade(tris: Float, rgb: Float) -> Float:
    """Lambert shading of triangles (T, 3, 3) under a light from the upper left."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = np.array([-0.4, -0.5, 0.77])
    k = 0.45 + 0.55 * np.abs(n @ (light / np.linalg.norm(light)))
    return np.column_stack([np.clip(rgb[None, :] * k[:, None], 0.0, 1.0),
                            np.full(k.size, 0.55)])


def _box_edges(ax: Any, lo: Float, hi: Float, **style: Any) -> None:
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(corners[i] != corners[j]) == 1:
                ax.plot(*corners[[i, j]].T, **style)


def plot_isosurface(
    axes: Sequence[ArrayLike],
    margin: ArrayLike,
    *,
    level: float = 0.0,
    robot: Robot | None = None,
    position: ArrayLike | None = None,
    orientation: Any = None,
    title: str | None = None,
    closed: bool = False,
    view: tuple[float, float] = (28.0, -60.0),
) -> Figure:
    """A 3-D view of a spatial workspace: the surface ``margin = level`` and the robot.

    Parameters
    ----------
    axes : three strictly increasing grid coordinate arrays (m)
    margin : (nx, ny, nz) the margin per grid position (positive: feasible)
    level : float, the level drawn (0: the boundary of the feasible region)
    robot : optional; with ``exit_points`` (m, 3) the frame (their bounding box)
        and exit points are drawn, with ``attachment_points`` (m, 3) too the
        platform and its cables at ``position``
    position : (3,), optional
        Reference pose of the platform (m); default the feasible grid position
        nearest the centre of the grid (the centre if none is feasible).
    orientation : (3, 3) rotation of the platform, optional (default: the identity)
    title : str, optional; name the sets and limits the figure is for
    closed : bool
        Draw the feasible region as a closed solid (capped on the grid's box)
        instead of only its boundary inside the grid (default), which shows
        where feasibility is lost; the grid's box is drawn dashed either way.
    view : (elevation, azimuth) of the camera (degrees)

    Returns
    -------
    Figure

    Algorithm
    ---------
    :func:`isosurface` (marching cubes), drawn as a
    :class:`~mpl_toolkits.mplot3d.art3d.Poly3DCollection` with Lambert shading;
    the platform as the convex hull of its attachment points ``p + R b_i``.

    Examples
    --------
    >>> import numpy as np
    >>> ax = [np.linspace(-1.0, 1.0, 9)] * 3
    >>> X, Y, Z = np.meshgrid(*ax, indexing="ij")
    >>> fig = plot_isosurface(ax, 0.7 - np.sqrt(X**2 + Y**2 + Z**2), title="a ball")
    >>> fig.axes[0].name
    '3d'
    """
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the '3d' projection)
    from matplotlib.colors import to_rgb
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from polycdpr.plot import polytope_faces

    ax3, M = _field(axes, margin, 3, "margin")
    V, F = isosurface(ax3, M, level=level, closed=closed)
    fig = Figure(figsize=(7.0, 4.8), layout="constrained")
    ax: Any = fig.add_subplot(projection="3d")
    if F.shape[0]:
        tris = V[F]
        ax.add_collection3d(Poly3DCollection(
            tris, facecolors=_shade(tris, np.array(to_rgb("C2"))), edgecolors="none"))
    lo = np.array([a[0] for a in ax3])
    hi = np.array([a[-1] for a in ax3])
    _box_edges(ax, lo, hi, color="C2", lw=0.8, ls="--")
    ex = _exit_points(robot, 3)
    if ex is not None:
        flo, fhi = ex.min(axis=0), ex.max(axis=0)
        _box_edges(ax, flo, fhi, color="0.55", lw=0.8)
        ax.scatter(*ex.T, color="k", marker="s", s=14, label="exit points")
        lo, hi = np.minimum(lo, flo), np.maximum(hi, fhi)
        b_raw = getattr(robot, "attachment_points", None)
        if b_raw is not None:
            if position is None:
                mesh = np.stack(np.meshgrid(*ax3, indexing="ij"), axis=-1)
                dist = np.linalg.norm((mesh - 0.5 * (lo + hi)) / (hi - lo), axis=-1)
                dist[M < level] = np.inf
                best = np.unravel_index(int(np.argmin(dist)), M.shape)
                p = (np.array([ax3[i][best[i]] for i in range(3)]) if np.isfinite(dist[best])
                     else 0.5 * (lo + hi))
            else:
                p = as_vector("position", position, size=3)
            R = np.eye(3) if orientation is None else as_matrix("orientation", orientation, 3, 3)
            B = p + as_matrix("robot.attachment_points", b_raw, ex.shape[0], 3) @ R.T
            for i in range(ex.shape[0]):
                ax.plot(*np.vstack([ex[i], B[i]]).T, color="C1", lw=0.9)
            if np.ptp(B, axis=0).min() > 0:
                ax.add_collection3d(Poly3DCollection(polytope_faces(B), facecolors="C0",
                                                     edgecolors="k", linewidths=0.4, alpha=0.8))
            ax.scatter(*p, color="C0", s=10,
                       label=f"platform at ({p[0]:.2g}, {p[1]:.2g}, {p[2]:.2g}) m")
    from matplotlib.patches import Patch

    what = "feasible region" if closed else "boundary of the feasible region"
    handles = [Patch(facecolor="C2", alpha=0.6, label=f"{what} (margin $= {level:g}$)")]
    handles += ax.get_legend_handles_labels()[0]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize="small")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    for a in (ax.xaxis, ax.yaxis, ax.zaxis):
        a.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=view[0], azim=view[1])
    # true proportions (a CDPR frame is often flat); a degenerate side kept visible
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9 * float((hi - lo).max()))))
    frac = float(np.mean(M >= level))
    ax.set_title(f"feasible at {frac:.0%} of the grid poses (dashed: the grid's box)",
                 fontsize="small")
    if title:
        fig.suptitle(_wrap_title(title, fig.get_figwidth()), fontsize="medium")
    return fig


# --------------------------------------------------------------------------- results


def _set_text(d: Any) -> str:
    """A set as recorded in result metadata (a text, or a dict with ``lo``/``hi`` for a box)."""
    if not isinstance(d, dict):
        return str(d)
    if "lo" in d and "hi" in d:
        runs: list[list[Any]] = []
        for iv in zip(np.ravel(d["lo"]).tolist(), np.ravel(d["hi"]).tolist(), strict=True):
            if runs and runs[-1][0] == iv:
                runs[-1][1] += 1
            else:
                runs.append([iv, 1])
        return "box " + r" $\times$ ".join(f"[{lo:g}, {hi:g}]" + (f"$^{{{k}}}$" if k > 1 else "")
                                           for (lo, hi), k in runs)
    return str(d.get("type", "set"))


def math_text(text: str) -> str:
    """The set descriptions of the command line (``box [-1, 1]^3 x [-2, 2]^3``) in
    matplotlib math text (``box [-1, 1]$^{3}$ $\\times$ [-2, 2]$^{3}$``), for titles."""
    import re

    out = re.sub(r"\]\^(\d+)", r"]$^{\1}$", text)
    return re.sub(r"([\])$]) x (?=[\[(])", r"\1 $\\times$ ", out)


def describe_result(ws: Any) -> str:
    """The sets and limits a workspace result is for, from its metadata (may be empty),
    as matplotlib math text (``box [-1, 1]$^{2}$``) for titles."""
    meta = getattr(ws, "metadata", None) or {}
    parts = []
    for c in meta.get("conditions", ()):
        for key, name in (("rts", "RTS"), ("acvs", "ACVS"), ("rws", "RWS"),
                          ("tensions", "tensions")):
            if c.get(key):
                parts.append(f"{name} {_set_text(c[key])}")
    ori = _orientation_text(meta.get("orientation"), meta.get("robot") or {})
    if ori:
        parts.append(f"orientation {ori}")
    return ", ".join(parts)


def _orientation_text(o: Any, robot: Any) -> str:
    """A recorded orientation in words: an angle, roll-pitch-yaw of a rotation matrix
    (``Rz(yaw) Ry(pitch) Rx(roll)``), the count of an orientation axis, or identity."""
    if o is None:
        n, dp = robot.get("n"), robot.get("dp")
        rotates = isinstance(n, int) and isinstance(dp, int) and n > dp
        return "identity" if rotates else ""
    if isinstance(o, str):
        return o
    if isinstance(o, dict) and "axis" in o:
        return f"worst of {len(o['axis'])} orientations"
    a = np.asarray(o, dtype=float) if not isinstance(o, dict) else np.empty(0)
    if a.size == 1:
        return f"{float(a.ravel()[0]) + 0.0:.3g} rad"
    if a.shape == (3, 3) and np.all(np.isfinite(a)):
        if np.allclose(a, np.eye(3), rtol=0.0, atol=1e-12):
            return "identity"
        roll = np.arctan2(a[2, 1], a[2, 2])
        pitch = np.arctan2(-a[2, 0], np.hypot(a[0, 0], a[1, 0]))
        yaw = np.arctan2(a[1, 0], a[0, 0])
        return "roll, pitch, yaw " + ", ".join(f"{v + 0.0:.3g}" for v in (roll, pitch, yaw)) \
            + " rad"
    return str(o)


def _closed_form_conditions(ws: Any, robot: Any) -> list[Any] | None:
    """The TFW conditions of a planar twist sweep with box RTS and ACVS at no
    orientation, rebuilt from its metadata and the robot; None when not that."""
    meta = getattr(ws, "metadata", None) or {}
    conds: Any = meta.get("conditions") or ()
    if robot is None or not hasattr(robot, "jacobian") or len(conds) != 1 \
            or meta.get("orientation") is not None:
        return None
    c = conds[0]
    if not isinstance(c, dict):
        return None
    rts, acvs = c.get("rts") or {}, c.get("acvs") or {}
    if c.get("kind") != "twist" or not isinstance(rts, dict) or not isinstance(acvs, dict) \
            or not all(k in d for d in (rts, acvs) for k in ("lo", "hi")):
        return None
    from polycdpr import twist
    from polycdpr.sets import Box

    try:
        return twist.tfw_conditions(robot, Box(rts["lo"], rts["hi"]),
                                    Box(acvs["lo"], acvs["hi"]))
    except InvalidInputError:
        return None


def _prepared(ws: Any, robot: Any, title: str | None) -> tuple[Any, tuple[int, ...], int, Float,
                                                            str, str]:
    """(grid, shape, dp, margin on the position grid, title, units) of a result."""
    grid = getattr(ws, "grid", None)
    if grid is None or not hasattr(grid, "axes"):
        raise InvalidInputError("ws must come from a sweep over a grid (ws.grid is None)")
    shape = tuple(int(s) for s in grid.shape)
    dp = len(grid.axes)
    margin = as_finite("ws.margin", getattr(ws, "margin", None))
    if margin.shape != (int(np.prod(shape)),):
        raise InvalidInputError(
            f"ws.margin must have one value per grid pose ({int(np.prod(shape))}), "
            f"got shape {margin.shape}"
        )
    M = margin.reshape(shape)
    if len(shape) > dp:  # an orientation axis: feasible for every orientation
        M = M.min(axis=tuple(range(dp, len(shape))))
    if dp not in (2, 3):
        raise InvalidInputError(f"ws.grid must be 2-D or 3-D in position, got {dp}-D")
    if title is None:
        name = getattr(robot, "name", "") or (getattr(ws, "metadata", None) or {}).get(
            "robot", {}).get("name", "")
        what = str(getattr(ws, "kind", "") or "")
        what = what if "feasible" in what else f"{what} feasible".strip()
        sets = describe_result(ws)
        title = (f"{name}: {what} workspace" if name else f"{what} workspace") + (
            f"\n{sets}" if sets else "")
    return grid, shape, dp, M, title, str(getattr(ws, "units", "") or "")


def workspace_html(
    ws: Any,
    path: str | Path,
    robot: Robot | None = None,
    *,
    title: str | None = None,
    level: float = 0.0,
    include_plotlyjs: bool | str = True,
) -> Any:
    """An interactive 3-D view of a spatial workspace result, written to ``path`` (.html).

    The feasible region (closed on the grid's box) as a surface, the frame, exit
    points, cables and platform, turned and zoomed in a web browser.  Needs plotly
    (``pip install polycdpr[interactive]``); without it, ImportError naming that.

    Parameters
    ----------
    ws : WorkspaceResult over a 3-D position grid (an orientation axis is shown by
        its worst orientation)
    path : file name ending in ``.html``
    robot : CableRobot, optional (draws the frame, exit points and platform)
    title : str, optional; default the robot and the sets and limits of
        ``ws.metadata``
    level : float, the margin level drawn (0: the feasible region)
    include_plotlyjs : True (embed plotly.js: about 5 MB, opens offline) or ``"cdn"``

    Returns
    -------
    plotly.graph_objects.Figure

    Algorithm
    ---------
    :func:`polycdpr.plot_html.figure_dict` (marching cubes of the margin,
    :func:`isosurface`), written by plotly's ``write_html``.
    """
    from polycdpr import plot_html

    grid, _, dp, M, title, units = _prepared(ws, robot, title)
    if dp != 3:
        raise InvalidInputError("the interactive HTML view draws spatial (3-D) workspaces; "
                                "this grid is planar (save a .png, .pdf or .svg map)")
    spec = plot_html.figure_dict(grid.axes, M, level=level, robot=robot, title=title,
                                 units=units)
    return plot_html.write_html(spec, path, include_plotlyjs=include_plotlyjs)


def plot_workspace(
    ws: Any,
    robot: Robot | str | Path | None = None,
    kind: str = "auto",
    *,
    axis: int = 2,
    slices: int | Sequence[int] = 6,
    title: str | None = None,
    save: str | Path | None = None,
    dpi: int = DEFAULT_DPI,
) -> Any:
    """The picture of a workspace result: a planar map, a slice grid or a 3-D view.

    Parameters
    ----------
    ws : WorkspaceResult
        Read: ``margin`` (N,), ``grid`` (``shape``, ``axes``), ``units``, and
        ``metadata`` when present.  A grid with an orientation axis is shown by
        the smallest margin over its orientations (feasible at all of them).
    robot : CableRobot or path, optional
        Draws the exit points, frame and (3-D view) the platform.  A file name in
        its place is ``save`` (``ws.plot("x.html")``), with no robot drawn.
    kind : ``"auto"``, ``"map"``, ``"slices"`` or ``"3d"``
        ``"auto"``: a map for a planar robot, slices for a spatial one.
    axis, slices : the slices (see :func:`plot_slices`)
    title : str, optional
        Default: the robot's name and the sets and limits from ``ws.metadata``.
    save : path ending in .png, .pdf or .svg (written at ``dpi``), or .html, optional
        A ``.html`` file is the interactive 3-D view of :func:`workspace_html`
        (spatial grids; needs plotly, ``pip install polycdpr[interactive]``).

    Returns
    -------
    matplotlib.figure.Figure, or plotly.graph_objects.Figure for a ``.html`` file

    Algorithm
    ---------
    The margin reshaped to the grid (C order, as ``numpy.meshgrid(...,
    indexing="ij")``), then :func:`plot_margin_map`, :func:`plot_slices` or
    :func:`plot_isosurface`.  A planar twist workspace with box RTS and ACVS
    (from ``ws.metadata``) and a robot given has its boundary drawn from the
    closed-form conditions (:func:`polycdpr.twist.tfw_conditions`, seed paper
    Sec. 3.2) when they agree with the sweep's verdicts.

    Examples
    --------
    >>> from polycdpr import Box, load_robot, workspace
    >>> robot = load_robot("paper-planar")
    >>> poses = workspace.grid([[0.2, 3.3], [0.2, 2.3]], count=[20, 15])
    >>> ws = workspace.twist_feasible_workspace(robot, poses, Box([-1, -1], [1, 1]))
    >>> fig = plot_workspace(ws, robot)
    >>> len(fig.axes)  # a map and its colour bar
    2
    """
    if isinstance(robot, (str, Path)):  # ws.plot("x.html"): the file, no robot
        robot, save = None, robot if save is None else save
    if kind not in ("auto", "map", "slices", "3d"):
        raise InvalidInputError(f"kind must be 'auto', 'map', 'slices' or '3d', got {kind!r}")
    if save is not None and Path(save).suffix.lower() == ".html":
        if kind not in ("auto", "3d"):
            raise InvalidInputError(f"a .html file is the interactive 3-D view, not kind={kind!r}")
        return workspace_html(ws, save, robot, title=title)
    grid, shape, dp, M, title, units = _prepared(ws, robot, title)
    if kind == "auto":
        kind = "map" if dp == 2 else "slices"
    if dp == 2 and kind != "map":
        raise InvalidInputError(f"kind={kind!r} needs a spatial (3-D) grid; this one is planar")
    if dp == 3 and kind == "map":
        raise InvalidInputError("kind='map' needs a planar grid; use 'slices' or '3d'")
    if kind == "map":
        conds = _closed_form_conditions(ws, robot) if len(shape) == dp else None
        try:
            fig = plot_margin_map(grid.axes[0], grid.axes[1], M, robot=robot, units=units,
                                  title=title, conditions=conds)
        except InvalidInputError:
            if conds is None:
                raise
            # the sweep measured its margin otherwise (a tolerance, another
            # backend's margin): its own zero contour, not a contradicting curve
            fig = plot_margin_map(grid.axes[0], grid.axes[1], M, robot=robot, units=units,
                                  title=title)
    elif kind == "slices":
        if isinstance(slices, (int, np.integer)) and not isinstance(slices, bool) \
                and 0 < slices:
            slices = min(int(slices), len(grid.axes[axis]) if axis in (0, 1, 2) else 1)
        fig = plot_slices(grid.axes, M, axis=axis, slices=slices, robot=robot, units=units,
                          title=title)
    else:
        fig = plot_isosurface(grid.axes, M, robot=robot, title=title)
    if save is not None:
        save_figure(fig, save, dpi=dpi)
    return fig
