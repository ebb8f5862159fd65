"""Matplotlib figures of polytopes, robots and workspace maps.

(Over 600 lines: the figures of sets, robots and planar maps that
:mod:`polycdpr.paper` and the CLI compose, which share their axes, labels and colour
bars; the closed-form boundary of the twist feasible workspace they draw is traced in
:mod:`polycdpr.plot_boundary`, the pictures over pose grids from the margin field are
in :mod:`polycdpr.plot_spatial`.)

Every function builds :class:`matplotlib.figure.Figure` objects directly and
never touches :mod:`matplotlib.pyplot`: no global state is created, the user's
interactive backend is left alone, and the figures render headless (PNG output
goes through Agg whatever the backend is).  Functions return the Figure or the
Axes they drew on; saving is the caller's (``fig.savefig("out.png")``).

Conventions follow the rest of polycdpr: points are rows, a scalar field over a
planar grid has shape ``(len(y), len(x))`` (rows follow ``y``, as
``numpy.meshgrid(x, y)``), SI units, and axes are labelled with them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull

from polycdpr import tolerance
from polycdpr._validation import as_finite, as_matrix, as_vector
from polycdpr.errors import InvalidInputError
from polycdpr.plot_boundary import (
    BOUNDARY_RESOLUTION,
    _closed_form_region,
    closed_form_conditions,
    tfw_boundary,
)
from polycdpr.robot.protocol import Robot

__all__ = [
    "BOUNDARY_RESOLUTION",
    "affine_dimension",
    "closed_form_conditions",
    "order_polygon",
    "plot_polytope",
    "plot_projections",
    "plot_robot",
    "plot_rts_in_ats",
    "plot_scalar_field",
    "plot_scalar_fields",
    "plot_workspace_masks",
    "polytope_faces",
    "tfw_boundary",
]

Float = NDArray[np.float64]


# --------------------------------------------------------------------------- geometry


def _vertices_of(name: str, polytope: Any) -> Float:
    """The vertices (rows) of a bounded set or an (N, d) array of points."""
    if hasattr(polytope, "vertices") and not isinstance(polytope, np.ndarray):
        pts = np.asarray(polytope.vertices, dtype=float)
    else:
        pts = as_finite(name, polytope)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] == 0:
        raise InvalidInputError(
            f"{name} must be a non-empty bounded set or an (N, d) array of points, "
            f"got shape {pts.shape}"
        )
    return as_matrix(name, pts)


def _affine_frame(points: Float, tol: float | None) -> tuple[Float, Float, int]:
    """Centroid, orthonormal basis (rows) of the affine hull, and its dimension."""
    center = points.mean(axis=0)
    centered = points - center
    if points.shape[0] == 1:
        return center, np.zeros((0, points.shape[1])), 0
    _, s, vt = np.linalg.svd(centered, full_matrices=False)
    scale = max(float(np.abs(points).max()), float(s[0]) if s.size else 0.0, tolerance.TINY)
    rank = int(np.sum(s > tolerance.rtol(tol) * scale))
    return center, vt[:rank], rank


def affine_dimension(points: ArrayLike, tol: float | None = None) -> int:
    """Dimension of the affine hull of ``points`` (rows).

    Algorithm
    ---------
    Numerical rank of the centred points by SVD: singular values above
    ``rtol(tol)`` times the size of the points count (Golub & Van Loan,
    *Matrix Computations*, 4th ed., Sec. 5.4.1).
    """
    pts = _vertices_of("points", points)
    return _affine_frame(pts, tol)[2]


def order_polygon(points: ArrayLike, tol: float | None = None) -> Float:
    """The extreme points of a planar convex polygon, ordered around it.

    ``points`` (N, d) must span an affine plane (or a line or a point) in R^d,
    e.g. the vertices of a zonotope that is the image of a square under a
    rank-2 map R^2 -> R^3.  The result is the convex hull's vertex cycle
    (counter-clockwise in the plane's SVD basis), interior points dropped.

    Algorithm
    ---------
    Coordinates in an orthonormal basis of the affine hull (SVD), then the
    2-D convex hull by Qhull (Barber, Dobkin & Huhdanpaa, ACM TOMS 22(4), 1996),
    whose 2-D vertex list is already in cyclic order.
    """
    pts = _vertices_of("points", points)
    center, basis, rank = _affine_frame(pts, tol)
    if rank > 2:
        raise InvalidInputError(
            f"points must lie in an affine plane to form a polygon, their affine "
            f"dimension is {rank}"
        )
    if rank < 2:
        return _degenerate_hull(pts, center, basis, rank)
    local = (pts - center) @ basis.T
    hull = ConvexHull(local)
    return pts[hull.vertices]


def _degenerate_hull(pts: Float, center: Float, basis: Float, rank: int) -> Float:
    """A point (rank 0) or the two end points of a segment (rank 1)."""
    if rank == 0:
        return center.reshape(1, -1)
    t = (pts - center) @ basis[0]
    return pts[[int(np.argmin(t)), int(np.argmax(t))]]


def polytope_faces(points: ArrayLike, tol: float | None = None) -> list[Float]:
    """The 2-D faces of a polytope in R^3 as ordered vertex cycles.

    A full-dimensional polytope gives its facets (coplanar Qhull triangles
    merged, so that a cube has 6 square faces, not 12 triangles); a planar
    polytope gives one face; a segment or a point gives one (2, 3) or (1, 3)
    array.

    Algorithm
    ---------
    Qhull facets (Barber et al., 1996) grouped by their normalised plane
    equation, each group's vertices ordered with :func:`order_polygon`.
    """
    pts = _vertices_of("points", points)
    if pts.shape[1] != 3:
        raise InvalidInputError(f"points must be 3-D (N, 3), got shape {pts.shape}")
    center, basis, rank = _affine_frame(pts, tol)
    if rank < 2:
        return [_degenerate_hull(pts, center, basis, rank)]
    if rank == 2:
        return [order_polygon(pts, tol)]
    hull = ConvexHull(pts)
    eq = hull.equations  # unit normals, offsets; rows of coplanar triangles coincide
    size = max(float(np.abs(pts).max()), tolerance.TINY)
    thr = max(tolerance.rtol(tol), tolerance.RTOL) * size
    faces: list[Float] = []
    used = np.zeros(eq.shape[0], dtype=bool)
    for i in range(eq.shape[0]):
        if used[i]:
            continue
        same = (np.abs(eq[:, :3] - eq[i, :3]).max(axis=1) <= thr / size) & (
            np.abs(eq[:, 3] - eq[i, 3]) <= thr
        )
        used |= same
        idx = np.unique(hull.simplices[same].ravel())
        faces.append(order_polygon(pts[idx], tol))
    return faces


# --------------------------------------------------------------------------- helpers


def _new_axes(ax: Axes | None, three_d: bool = False) -> Any:
    # Any: a 3-D axes has methods (set_zlabel, ...) the Axes stubs lack
    if ax is not None:
        if three_d and getattr(ax, "name", "") != "3d":
            raise InvalidInputError("ax must be a 3-D axes (projection='3d') for a 3-D polytope")
        return ax
    fig = Figure(figsize=(5.0, 4.2), layout="constrained")
    if three_d:
        import mpl_toolkits.mplot3d  # noqa: F401  (registers the '3d' projection)

        return fig.add_subplot(projection="3d")
    return fig.add_subplot()


def _axis_labels(labels: Sequence[str] | None, dims: Sequence[int], unit: str) -> list[str]:
    if labels is None:
        return [f"$x_{{{d + 1}}}$ ({unit})" if unit else f"$x_{{{d + 1}}}$" for d in dims]
    if len(labels) != len(dims):
        raise InvalidInputError(
            f"labels must have one entry per plotted dimension ({len(dims)}), got {len(labels)}"
        )
    return list(labels)


def _dims(name: str, dims: Sequence[int] | None, d: int) -> list[int]:
    if dims is None:
        if d > 3:
            raise InvalidInputError(
                f"{name} is {d}-D; pass dims (2 or 3 coordinate indices) to plot a projection"
            )
        return list(range(d))
    out = [int(i) for i in dims]
    if len(out) not in (2, 3) or len(set(out)) != len(out) or not all(0 <= i < d for i in out):
        raise InvalidInputError(
            f"dims must be 2 or 3 distinct indices in [0, {d}), got {list(dims)}"
        )
    return out


def _cable_label(i: int) -> str:
    return rf"$\dot l_{{{i + 1}}}$ (m/s)"


# --------------------------------------------------------------------------- polytopes


def plot_polytope(
    polytope: Any,
    ax: Axes | None = None,
    *,
    dims: Sequence[int] | None = None,
    labels: Sequence[str] | None = None,
    unit: str = "",
    color: str = "C0",
    alpha: float = 0.35,
    label: str | None = None,
    show_vertices: bool = True,
    tol: float | None = None,
) -> Axes:
    """Draw a bounded polytope (or a coordinate projection of it) in 2-D or 3-D.

    Parameters
    ----------
    polytope : set with ``.vertices`` or (N, d) array of points
        The polytope is the convex hull of the points.  It may be
        lower-dimensional: a polygon in R^3 (the RCVS of a 2-DOF robot with
        three cables) is drawn as one filled face, a segment as a line.
    ax : Axes, optional
        Where to draw (a 3-D axes for three dims); a new figure otherwise.
    dims : sequence of 2 or 3 ints, optional
        Coordinates to plot; the image of the polytope under that coordinate
        projection is drawn.  Default: all (the polytope must be 2- or 3-D).
    labels, unit : axis labels, or a unit appended to default labels.
    color, alpha, label : style and legend entry of the filled region.
    show_vertices : bool
        Mark the vertices.

    Returns
    -------
    Axes

    Algorithm
    ---------
    The projection of a polytope is the convex hull of its projected vertices
    (Ziegler, *Lectures on Polytopes*, 1995, Lemma 7.10); faces from
    :func:`polytope_faces` / :func:`order_polygon`.
    """
    pts = _vertices_of("polytope", polytope)
    sel = _dims("polytope", dims, pts.shape[1])
    if pts.shape[1] < 2:
        raise InvalidInputError(f"polytope must be at least 2-D to plot, got {pts.shape[1]}-D")
    proj = pts[:, sel]
    names = _axis_labels(labels, sel, unit)
    if len(sel) == 2:
        axes = _new_axes(ax)
        poly = order_polygon(proj, tol)
        if poly.shape[0] >= 3:
            axes.fill(poly[:, 0], poly[:, 1], color=color, alpha=alpha, label=label)
            closed = np.vstack([poly, poly[:1]])
            axes.plot(closed[:, 0], closed[:, 1], color=color, lw=1.5)
        else:
            axes.plot(poly[:, 0], poly[:, 1], color=color, lw=2.0, label=label)
        if show_vertices:
            axes.plot(poly[:, 0], poly[:, 1], "o", color=color, ms=4)
        axes.set_xlabel(names[0])
        axes.set_ylabel(names[1])
        axes.set_aspect("equal", adjustable="datalim")
        axes.grid(True, alpha=0.3)
        return axes
    axes = _new_axes(ax, three_d=True)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = polytope_faces(proj, tol)
    polys = [f for f in faces if f.shape[0] >= 3]
    if polys:
        coll = Poly3DCollection(
            polys, facecolors=color, edgecolors="k", linewidths=0.8, alpha=alpha, label=label
        )
        axes.add_collection3d(coll)
    for f in faces:
        if f.shape[0] < 3:
            axes.plot(f[:, 0], f[:, 1], f[:, 2], color=color, lw=2.0, label=label)
    if show_vertices:
        axes.scatter(proj[:, 0], proj[:, 1], proj[:, 2], color=color, s=12, depthshade=False)
    lo, hi = proj.min(axis=0), proj.max(axis=0)
    pad = 0.1 * max(float((hi - lo).max()), 1e-12)
    axes.set_xlim(lo[0] - pad, hi[0] + pad)
    axes.set_ylim(lo[1] - pad, hi[1] + pad)
    axes.set_zlim(lo[2] - pad, hi[2] + pad)
    axes.set_xlabel(names[0])
    axes.set_ylabel(names[1])
    axes.set_zlabel(names[2])
    return axes


def plot_projections(
    polytope: Any,
    pairs: Sequence[tuple[int, int]] | None = None,
    *,
    labels: Sequence[str] | None = None,
    unit: str = "",
    color: str = "C0",
    with_3d: bool = True,
    tol: float | None = None,
) -> Figure:
    """A polytope in R^3 (or R^d) and its 2-D coordinate projections, one panel each.

    Parameters
    ----------
    polytope : set with ``.vertices`` or (N, d) points
    pairs : sequence of (i, j), optional
        Coordinate pairs to project on; default all pairs ``i < j``.
    labels : one label per coordinate of the ambient space (e.g. cable velocities).
    with_3d : bool
        Add a first panel with the polytope itself (ambient dimension 3 only).

    Returns
    -------
    Figure
        Axes in ``fig.axes``: the 3-D panel first (when drawn), then the pairs.

    Algorithm
    ---------
    As :func:`plot_polytope`: each projection is the hull of projected vertices.
    """
    pts = _vertices_of("polytope", polytope)
    d = pts.shape[1]
    if pairs is None:
        pairs = [(i, j) for i in range(d) for j in range(i + 1, d)]
    all_labels = _axis_labels(labels, list(range(d)), unit)
    draw_3d = with_3d and d == 3
    n_panels = len(pairs) + int(draw_3d)
    if n_panels == 0:
        raise InvalidInputError("pairs must name at least one coordinate pair")
    fig = Figure(figsize=(4.0 * n_panels, 3.8), layout="constrained")
    k = 1
    if draw_3d:
        import mpl_toolkits.mplot3d  # noqa: F401

        ax3 = fig.add_subplot(1, n_panels, k, projection="3d")
        plot_polytope(pts, ax3, labels=all_labels, color=color, tol=tol)
        k += 1
    for i, j in pairs:
        ax = fig.add_subplot(1, n_panels, k)
        plot_polytope(
            pts, ax, dims=(i, j), labels=[all_labels[i], all_labels[j]], color=color, tol=tol
        )
        k += 1
    return fig


# --------------------------------------------------------------------------- RTS in ATS


def _clip_halfplanes(A: Float, b: Float, window: Float) -> Float:
    """The polygon ``{t : A t <= b}`` within the window ``[xlo, xhi, ylo, yhi]``.

    Sutherland-Hodgman clipping of the window rectangle by each half-plane
    (Sutherland & Hodgman, CACM 17(1), 1974); an empty result has 0 rows.
    """
    xlo, xhi, ylo, yhi = window
    poly = np.array([[xlo, ylo], [xhi, ylo], [xhi, yhi], [xlo, yhi]], dtype=float)
    for a, beta in zip(A, b, strict=True):
        if poly.shape[0] == 0:
            break
        s = poly @ a - beta
        out: list[Float] = []
        for k in range(poly.shape[0]):
            p, q = poly[k], poly[(k + 1) % poly.shape[0]]
            sp, sq = s[k], s[(k + 1) % poly.shape[0]]
            if sp <= 0:
                out.append(p)
            if (sp < 0 < sq) or (sq < 0 < sp):
                out.append(p + (q - p) * (sp / (sp - sq)))
        poly = np.array(out, dtype=float).reshape(-1, 2)
    return poly


def plot_rts_in_ats(
    ats: Any,
    rts: Any,
    ax: Axes | None = None,
    *,
    window: ArrayLike | None = None,
    labels: Sequence[str] = (r"$\dot x_P$ (m/s)", r"$\dot y_P$ (m/s)"),
    line_labels: Sequence[str] | None = None,
    feasible: bool | None = None,
) -> Axes:
    """A planar required twist set drawn inside an available twist set.

    Parameters
    ----------
    ats : object with ``A`` (k, 2) and ``b`` (k,)
        The ATS ``{t : A t <= b}`` (e.g. ``twist.available_twist_set(J, acvs)``);
        it may be unbounded (a singular J): it is clipped to the window.
    rts : set with ``.vertices`` or (N, 2) points
    window : [xlo, xhi, ylo, yhi], optional
        The plotted region; default 1.6 times the extent of the RTS and of the
        bounded part of the ATS.
    line_labels : one legend entry per row of ``ats.A`` (default: none for
        the lines, only ATS/RTS in the legend).
    feasible : bool, optional
        When given, appended to the title ("twist feasible" / "not twist feasible").

    Returns
    -------
    Axes

    Algorithm
    ---------
    Each row ``a_i t = b_i`` of the ATS is drawn as a line (for a box ACVS the
    rows are ``±J_i``, i.e. lines normal to cable i, eq. (13) of Lessanibahri
    et al., CableCon 2017); the ATS polygon is the window clipped by every
    half-plane (Sutherland-Hodgman).
    """
    A = as_matrix("ats.A", getattr(ats, "A", None), cols=2)
    b = as_vector("ats.b", getattr(ats, "b", None), size=A.shape[0])
    rv = _vertices_of("rts", rts)
    if rv.shape[1] != 2:
        raise InvalidInputError(f"rts must be 2-D, got {rv.shape[1]}-D")
    if line_labels is not None and len(line_labels) != A.shape[0]:
        raise InvalidInputError(
            f"line_labels must have one entry per ATS row ({A.shape[0]}), got {len(line_labels)}"
        )
    if window is None:
        extent = float(np.abs(rv).max())
        poly0 = _clip_halfplanes(A, b, np.array([-1e6, 1e6, -1e6, 1e6]))
        finite = poly0[np.abs(poly0).max(axis=1) < 1e5] if poly0.size else poly0
        if finite.size:
            extent = max(extent, float(np.abs(finite).max()))
        half = 1.25 * max(extent, 1e-12)
        win = np.array([-half, half, -half, half])
    else:
        win = as_vector("window", window, size=4)
        if not (win[0] < win[1] and win[2] < win[3]):
            raise InvalidInputError(f"window must be [xlo, xhi, ylo, yhi] with lo < hi, got {win}")
    axes = _new_axes(ax)
    poly = _clip_halfplanes(A, b, win)
    if poly.shape[0] >= 3:
        axes.fill(poly[:, 0], poly[:, 1], color="C2", alpha=0.25, label="ATS")
    xs = np.array([win[0], win[1]])
    ys = np.array([win[2], win[3]])
    norms = np.linalg.norm(A, axis=1)
    unit = A / np.maximum(norms, tolerance.TINY)[:, None]
    # rows with (anti-)parallel normals (the two limits of one cable) share a colour
    parallel = np.abs(np.abs(unit @ unit.T) - 1.0) <= tolerance.RTOL
    group = np.argmax(parallel, axis=1)
    colour_of = {int(g): i for i, g in enumerate(dict.fromkeys(group.tolist()))}
    # within a colour, each line its own dash pattern, so that legend entries differ
    seen: dict[int, int] = {}
    for k, (a, beta) in enumerate(zip(A, b, strict=True)):
        if norms[k] <= tolerance.TINY:
            continue
        g = int(group[k])
        seen[g] = seen.get(g, -1) + 1
        style: dict[str, Any] = {"color": f"C{3 + colour_of[g] % 7}", "lw": 1.2,
                                 "ls": ("--", ":", "-.", (0, (5, 1, 1, 1)))[seen[g] % 4]}
        if line_labels is not None:
            style["label"] = line_labels[k]
        if abs(a[1]) >= abs(a[0]):
            axes.plot(xs, (beta - a[0] * xs) / a[1], **style)
        else:
            axes.plot((beta - a[1] * ys) / a[0], ys, **style)
    rpoly = order_polygon(rv)
    if rpoly.shape[0] >= 3:
        # hatched, not a translucent fill: over the ATS a blend of the two would match
        # neither legend swatch, a hatch looks the same over any background
        axes.fill(rpoly[:, 0], rpoly[:, 1], facecolor="none", edgecolor="C0", hatch="///",
                  lw=1.8, label="RTS")
    else:
        axes.plot(rpoly[:, 0], rpoly[:, 1], color="C0", lw=2.0, label="RTS")
    axes.set_xlim(win[0], win[1])
    axes.set_ylim(win[2], win[3])
    axes.set_aspect("equal")
    axes.set_xlabel(labels[0])
    axes.set_ylabel(labels[1])
    axes.grid(True, alpha=0.3)
    # below the axes, off the sets and lines; ATS and RTS first, then the lines
    handles, texts = axes.get_legend_handles_labels()
    order = sorted(range(len(texts)), key=lambda i: (texts[i] not in ("ATS", "RTS"), texts[i]))
    axes.legend([handles[i] for i in order], [texts[i] for i in order], loc="upper center",
                bbox_to_anchor=(0.5, -0.16), fontsize="x-small", ncol=4)
    if feasible is not None:
        axes.set_title("twist feasible" if feasible else "not twist feasible")
    return axes


# --------------------------------------------------------------------------- robot


def _rotation(orientation: Any, dp: int) -> Float:
    if orientation is None:
        return np.eye(dp)
    o = as_finite("orientation", orientation)
    if dp == 2:
        if o.size != 1:
            raise InvalidInputError(
                f"orientation must be an angle (rad) for a planar robot, got {o}"
            )
        c, s = np.cos(float(o.ravel()[0])), np.sin(float(o.ravel()[0]))
        return np.array([[c, -s], [s, c]])
    if o.shape != (3, 3):
        raise InvalidInputError(f"orientation must be a (3, 3) rotation matrix, got {o.shape}")
    return o


def plot_robot(
    robot: Robot | ArrayLike,
    position: ArrayLike,
    orientation: Any = None,
    ax: Axes | None = None,
    *,
    title: str | None = None,
) -> Axes:
    """A cable robot drawn at one pose: frame, exit points, cables and platform.

    Parameters
    ----------
    robot : CableRobot or (m, dp) array of exit points
        Anything with ``exit_points`` (m, dp) and optionally
        ``attachment_points`` (m, dp) in the platform frame (zero: a point mass).
    position : (dp,) platform position (m)
    orientation : angle (rad) for a planar robot, (3, 3) rotation for a spatial
        one, or None (identity).
    ax : Axes, optional (3-D for a spatial robot)

    Returns
    -------
    Axes

    Algorithm
    ---------
    Attachment points in the base frame ``p + R b_i`` (eq. (1) of Lessanibahri
    et al., 2017); the frame is the bounding box of the exit points.
    """
    if hasattr(robot, "exit_points"):
        a = as_matrix("robot.exit_points", robot.exit_points)
        b_raw = getattr(robot, "attachment_points", None)
    else:
        a = as_matrix("robot", robot)
        b_raw = None
    m, dp = a.shape
    if dp not in (2, 3):
        raise InvalidInputError(f"exit points must be 2-D or 3-D, got {dp}-D")
    b = np.zeros_like(a) if b_raw is None else as_matrix("attachment_points", b_raw, m, dp)
    p = as_vector("position", position, size=dp)
    B = p + b @ _rotation(orientation, dp).T
    axes = _new_axes(ax, three_d=dp == 3)
    lo, hi = a.min(axis=0), a.max(axis=0)
    if dp == 2:
        axes.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]],
                  color="0.5", lw=1.0, label="frame")
        for i in range(m):
            axes.plot([a[i, 0], B[i, 0]], [a[i, 1], B[i, 1]], color="C1", lw=1.2)
        axes.plot(a[:, 0], a[:, 1], "ks", ms=6, label="exit points")
        _name_exit_points(axes, a)
        if np.ptp(B, axis=0).max() > 0:
            cyc = order_polygon(B) if affine_dimension(B) == 2 else B
            closed = np.vstack([cyc, cyc[:1]])
            axes.fill(closed[:, 0], closed[:, 1], color="C0", alpha=0.5, label="platform")
        axes.plot([p[0]], [p[1]], "o", color="C0", ms=7, label="P")
        axes.margins(0.09, 0.14)  # room for the exit points' labels outside the frame
        axes.set_aspect("equal", adjustable="datalim")
        axes.set_xlabel("x (m)")
        axes.set_ylabel("y (m)")
        axes.grid(True, alpha=0.3)
    else:
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        for i in range(8):
            for j in range(i + 1, 8):
                if np.sum(corners[i] != corners[j]) == 1:
                    axes.plot(*corners[[i, j]].T, color="0.6", lw=0.8)
        for i in range(m):
            axes.plot(*np.vstack([a[i], B[i]]).T, color="C1", lw=1.2)
        axes.scatter(*a.T, color="k", marker="s", s=20, label="exit points")
        axes.scatter(*B.T, color="C0", s=14, label="attachment points")
        axes.set_xlabel("x (m)")
        axes.set_ylabel("y (m)")
        axes.set_zlabel("z (m)")
    # outside the axes: inside, "best" still lands on a cable in some poses
    axes.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize="small", ncol=4)
    if title:
        axes.set_title(title)
    return axes


# --------------------------------------------------------------------------- workspace maps


def _grid_field(
    x: ArrayLike, y: ArrayLike, values: ArrayLike, name: str
) -> tuple[Float, Float, Any]:
    xs = as_vector("x", x)
    ys = as_vector("y", y)
    if xs.size < 2 or ys.size < 2:
        raise InvalidInputError(
            f"x and y must have at least 2 grid values, got {xs.size}, {ys.size}"
        )
    arr = np.asarray(values)
    if arr.shape != (ys.size, xs.size):
        raise InvalidInputError(
            f"{name} must have shape (len(y), len(x)) = ({ys.size}, {xs.size}), got {arr.shape}"
        )
    return xs, ys, arr


def _name_exit_points(axes: Axes, a: Float) -> None:
    """Label ``A_i`` beside each exit point, on the side away from the frame's centre
    (off the frame, the cables and the map)."""
    c = 0.5 * (a.min(axis=0) + a.max(axis=0))
    for i in range(a.shape[0]):
        right, up = a[i, 0] >= c[0], a[i, 1] >= c[1]
        axes.annotate(rf"$A_{{{i + 1}}}$", a[i], textcoords="offset points",
                      xytext=(5 if right else -5, 4 if up else -4),
                      ha="left" if right else "right", va="bottom" if up else "top")


def _frame_outline(axes: Axes, exit_points: ArrayLike | None, xs: Float, ys: Float) -> None:
    """Mark the exit points and fit the view to the grid and the exit points."""
    lo = np.array([xs[0], ys[0]])
    hi = np.array([xs[-1], ys[-1]])
    if exit_points is not None:
        a = as_matrix("exit_points", exit_points, cols=2)
        axes.plot(a[:, 0], a[:, 1], "ks", ms=5, clip_on=False)
        _name_exit_points(axes, a)
        lo, hi = np.minimum(lo, a.min(axis=0)), np.maximum(hi, a.max(axis=0))
    # room for the exit points' labels, which sit outside the frame
    pad = (0.08 if exit_points is not None else 0.04) * float((hi - lo).max())
    axes.set_xlim(lo[0] - pad, hi[0] + pad)
    axes.set_ylim(lo[1] - pad, hi[1] + pad)


def _round_colorbar(fig: Any, mappable: Any, axes: Any, label: str) -> None:
    """A colour bar with ticks at round values (not at the contour levels)."""
    from matplotlib.ticker import MaxNLocator

    cb = fig.colorbar(mappable, ax=axes, label=label)
    lo, hi = mappable.norm.vmin, mappable.norm.vmax
    ticks = MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    cb.set_ticks([t for t in ticks if lo - 1e-12 * abs(hi - lo) <= t <= hi + 1e-12 * abs(hi - lo)])


def plot_scalar_field(
    x: ArrayLike,
    y: ArrayLike,
    values: ArrayLike,
    ax: Axes | None = None,
    *,
    levels: int | ArrayLike = 10,
    label: str = "",
    exit_points: ArrayLike | None = None,
    filled: bool = True,
    colorbar: bool = True,
) -> Axes:
    """Isocontours of a per-pose scalar over a planar workspace grid (Fig. 4).

    Parameters
    ----------
    x, y : (nx,), (ny,) grid coordinates (m)
    values : (ny, nx) the scalar at each grid pose (e.g. one cable's MRCV);
        masked or NaN entries (poses outside the workspace) are left blank.
    levels : number of levels or their values
    label : colour-bar label with units, e.g. ``"MRCV of cable 1 (m/s)"``
    exit_points : (m, 2), optional, marked on the map
    colorbar : bool
        Draw the panel's colour bar (ticks at round values); off when several
        panels share one (:func:`plot_scalar_fields`).

    Returns
    -------
    Axes

    Algorithm
    ---------
    Marching squares (matplotlib ``contour``, Lorensen & Cline 1987 in 2-D).
    """
    xs, ys, arr = _grid_field(x, y, values, "values")
    field: Any = np.ma.masked_invalid(np.ma.asarray(arr, dtype=float))
    if field.count() == 0:
        raise InvalidInputError("values must have at least one finite entry")
    axes = _new_axes(ax)
    lv: Any = levels if isinstance(levels, int) else as_vector("levels", levels)
    if filled:
        cf = axes.contourf(xs, ys, field, levels=lv, cmap="viridis")
        if colorbar:
            _round_colorbar(axes.get_figure(), cf, axes, label)
    cs = axes.contour(xs, ys, field, levels=lv, colors="k", linewidths=0.6)
    axes.clabel(cs, inline=True, fontsize=7, fmt="%.2f")
    _frame_outline(axes, exit_points, xs, ys)
    axes.set_aspect("equal", adjustable="box")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    return axes


def plot_scalar_fields(
    x: ArrayLike,
    y: ArrayLike,
    fields: ArrayLike,
    *,
    titles: Sequence[str] | None = None,
    label: str = "",
    levels: int | ArrayLike = 10,
    exit_points: ArrayLike | None = None,
) -> Figure:
    """Several scalar fields over the same grid side by side (e.g. the MRCV of each cable).

    ``fields`` has shape (k, ny, nx); one panel per field with
    :func:`plot_scalar_field`, all on one colour scale (the same levels; by
    default 10 levels over the range of all the fields) with one colour bar for
    the figure.  Returns the Figure.
    """
    arr = np.asarray(fields)
    if arr.ndim != 3:
        raise InvalidInputError(f"fields must have shape (k, len(y), len(x)), got {arr.shape}")
    k = arr.shape[0]
    if titles is not None and len(titles) != k:
        raise InvalidInputError(f"titles must have {k} entries, got {len(titles)}")
    if isinstance(levels, int):
        finite = np.asarray(arr, dtype=float)[np.isfinite(np.asarray(arr, dtype=float))]
        if finite.size == 0:
            raise InvalidInputError("fields must have at least one finite entry")
        from matplotlib.ticker import MaxNLocator

        levels = MaxNLocator(nbins=levels).tick_values(finite.min(), finite.max())
    fig = Figure(figsize=(4.2 * k + 0.8, 3.6), layout="constrained")
    panels = []
    for i in range(k):
        ax = fig.add_subplot(1, k, i + 1)
        plot_scalar_field(x, y, arr[i], ax, levels=levels, label=label, exit_points=exit_points,
                          colorbar=False)
        if titles is not None:
            ax.set_title(titles[i])
        panels.append(ax)
    mappable = next(c for c in panels[0].collections if hasattr(c, "levels"))
    _round_colorbar(fig, mappable, panels, label)
    return fig


def plot_workspace_masks(
    x: ArrayLike,
    y: ArrayLike,
    masks: Mapping[str, ArrayLike],
    *,
    margins: Mapping[str, ArrayLike] | None = None,
    overlay: bool = False,
    exit_points: ArrayLike | None = None,
    title: str | None = None,
    feasible_label: str = "feasible",
    infeasible_label: str = "not feasible",
    conditions: Mapping[str, Sequence[Any]] | None = None,
    orientation: Any = None,
) -> Figure:
    """Feasible-workspace masks for several limits in one figure (Fig. 6).

    Parameters
    ----------
    x, y : grid coordinates (m)
    masks : {label: (ny, nx) bool}
        e.g. ``{"1.0 m/s": ws1, ..., "1.414 m/s": ws4}``.
    margins : {label: (ny, nx) float}, optional
        The signed margin behind each mask (same keys): the regions are then
        drawn as the level sets ``margin >= 0`` interpolated inside the cells,
        with the boundary ``margin = 0`` as a contour line, instead of cell by
        cell.
    overlay : bool
        One axes with every mask filled translucently and outlined (clear when
        the masks are nested, as for increasing limits); otherwise one panel
        per mask (default).
    exit_points : (m, 2), optional, marked on the map
    title : str, optional
    feasible_label, infeasible_label : str
        Legend entries of the two colours of the per-panel maps (e.g.
        ``"twist feasible"``); the overlay's legend names each mask.
    conditions : {label: list of TFWCondition}, optional
        The closed-form conditions of a twist feasible workspace
        (:func:`polycdpr.twist.tfw_conditions`) behind some of the masks: those
        regions are drawn from the conditions themselves (filled on a grid of
        :data:`BOUNDARY_RESOLUTION` points across, outlined by
        :func:`tfw_boundary`), after checking that they give the mask's verdict
        at every grid pose (outside a band of ``rtol`` around 0); a
        contradiction is an :class:`~polycdpr.errors.InvalidInputError`; the
        band is ``lp_rtol`` of the largest condition value, as the mask may come
        from an LP backend.
    orientation : optional, the constant orientation the conditions are taken at

    Returns
    -------
    Figure

    Algorithm
    ---------
    Per panel, the indicator drawn cell by cell (``pcolormesh``) in two
    colours explained by one legend for the figure; in the overlay, each mask
    as the filled 0.5-level set of its indicator (``contourf``).  With
    ``margins``, the regions and their boundaries come from the continuous
    margin by marching squares (``contourf``/``contour`` at level 0): a
    boundary between two grid poses is placed where the margin, linear along
    the cell edge, vanishes.  With ``conditions``, the boundary is the zero
    set of the closed-form conditions (:func:`tfw_boundary`; seed paper,
    Sec. 3.2).  The feasible fraction (of the grid poses) is in each
    title/legend entry.
    """
    if not masks:
        raise InvalidInputError("masks must hold at least one mask")
    items: list[tuple[str, NDArray[np.bool_]]] = []
    for key, m in masks.items():
        xs, ys, arr = _grid_field(x, y, m, f"masks[{key!r}]")
        if arr.dtype != np.bool_:
            raise InvalidInputError(f"masks[{key!r}] must be a bool array, got dtype {arr.dtype}")
        items.append((str(key), arr))
    fields: dict[str, Any] = {}
    if margins is not None:
        if set(map(str, margins)) != {k for k, _ in items}:
            raise InvalidInputError(
                f"margins must have the keys of masks {[k for k, _ in items]}, "
                f"got {[str(k) for k in margins]}"
            )
        for key, mg in margins.items():
            fields[str(key)] = as_finite(f"margins[{key!r}]",
                                         _grid_field(x, y, mg, f"margins[{key!r}]")[2])
    exact: dict[str, tuple[Float, Float, Float, list[Float]]] = {}
    for key, conds in (conditions or {}).items():
        if str(key) not in dict(items):
            raise InvalidInputError(
                f"conditions has the key {key!r}, which is not one of masks "
                f"{[k for k, _ in items]}"
            )
        exact[str(key)] = _closed_form_region(str(key), conds, xs, ys, dict(items)[str(key)],
                                              orientation)
    from polycdpr.plot_spatial import math_text

    n = len(items)
    if overlay:
        fig = Figure(figsize=(5.6, 4.2), layout="constrained")
        ax = fig.add_subplot()
        handles = []
        from matplotlib.patches import Patch

        for k, (key, arr) in enumerate(items):
            color = f"C{k % 10}"
            F = fields.get(key)
            if key in exact:
                fx, fy, fF, lines = exact[key]
                if fF.max() >= 0.0:
                    ax.contourf(fx, fy, fF, levels=[0.0, np.inf], colors=[color], alpha=0.3)
                for line in lines:
                    ax.plot(line[:, 0], line[:, 1], color=color, lw=1.5)
            elif F is not None and F.min() < 0.0 < F.max():
                ax.contourf(xs, ys, F, levels=[0.0, np.inf], colors=[color], alpha=0.3)
                ax.contour(xs, ys, F, levels=[0.0], colors=[color])
            elif arr.any() and not arr.all():
                ax.contourf(xs, ys, arr.astype(float), levels=[0.5, 1.5], colors=[color],
                            alpha=0.3)
                ax.contour(xs, ys, arr.astype(float), levels=[0.5], colors=[color])
            elif arr.all():
                ax.fill([xs[0], xs[-1], xs[-1], xs[0]], [ys[0], ys[0], ys[-1], ys[-1]],
                        color=color, alpha=0.3)
            handles.append(Patch(color=color, alpha=0.5, label=f"{key} ({arr.mean():.0%})"))
        fig.legend(handles=handles, loc="outside right upper", fontsize="small")
        _frame_outline(ax, exit_points, xs, ys)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        if title:
            ax.set_title(_wrap_title(math_text(title), fig.get_figwidth()))
        return fig
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    cols = min(n, 4)
    rows = int(np.ceil(n / cols))
    width = max(3.6 * cols, 5.2)
    head = _wrap_title(math_text(title), width) if title else ""
    # tall enough for the constrained layout to fit titles and legend beside
    # equal-aspect panels (a tight figure lets them overlap)
    fig = Figure(figsize=(width, (3.1 if cols > 1 else 3.6) * rows + 1.0
                          + 0.3 * head.count("\n")), layout="constrained")
    # two unrelated colours (not two shades of one) so that a reader cannot take
    # the background for the feasible region
    colors = {False: "#d9d9d9", True: "#1b7837"}
    cmap = ListedColormap([colors[False], colors[True]])
    for k, (key, arr) in enumerate(items):
        ax = fig.add_subplot(rows, cols, k + 1)
        F = fields.get(key)
        if key in exact:
            fx, fy, fF, lines = exact[key]
            ax.contourf(fx, fy, fF, levels=[-np.inf, 0.0, np.inf],
                        colors=[colors[False], colors[True]])
            for line in lines:
                ax.plot(line[:, 0], line[:, 1], color="k", lw=0.9)
        elif F is None:
            ax.pcolormesh(xs, ys, arr.astype(float), cmap=cmap, vmin=0.0, vmax=1.0,
                          shading="nearest")
        else:
            ax.contourf(xs, ys, F, levels=[-np.inf, 0.0, np.inf],
                        colors=[colors[False], colors[True]])
            if F.min() < 0.0 < F.max():
                ax.contour(xs, ys, F, levels=[0.0], colors="k", linewidths=0.9)
        _frame_outline(ax, exit_points, xs, ys)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{math_text(key)}\n{arr.mean():.1%} of the grid poses feasible",
                     fontsize="medium")
    handles = [Patch(facecolor=colors[True], label=feasible_label),
               Patch(facecolor=colors[False], label=infeasible_label)]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize="small")
    if title:
        fig.suptitle(head)
    return fig


def _wrap_title(text: str, width_in: float) -> str:
    """Each line of ``text`` wrapped to about the figure's width, never inside ``$...$``
    or an interval ``[lo, hi]``."""
    import re
    import textwrap

    chars = max(int(width_in * 10.5), 30)
    keep = "\u2060"  # stands for a space inside math text while wrapping
    out = []
    for line in text.split("\n"):
        protected = re.sub(r"\$[^$]*\$|\[[^\]]*\]", lambda m: m.group(0).replace(" ", keep),
                           line)
        out += [w.replace(keep, " ") for w in textwrap.wrap(protected, chars) or [""]]
    return "\n".join(out)
