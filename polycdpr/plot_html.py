"""An interactive 3-D view of a spatial workspace, written as a self-contained HTML file.

The picture is the one of :func:`polycdpr.plot_spatial.plot_isosurface` — the
surface ``margin = level`` of a margin field on a grid (marching cubes), the
frame and exit points of the robot, its platform and cables at a reference
pose — but one that turns, zooms and shows coordinates under the mouse in any
web browser.

plotly draws it: a well-kept, BSD-licensed library whose ``write_html``
produces one file that opens offline (plotly.js embedded) and needs no
running server or notebook, and whose wheel is pure Python.  It is an optional
extra, ``pip install polycdpr[interactive]``; :func:`figure_dict` builds the
figure as plain dicts and lists without it, and only :func:`write_html` needs
plotly.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_finite, as_matrix, as_vector
from polycdpr.errors import InvalidInputError

__all__ = ["INSTALL_HINT", "figure_dict", "html_text", "require_plotly", "write_html"]

Float = NDArray[np.float64]

#: what to run when plotly is missing
INSTALL_HINT = "pip install polycdpr[interactive]"


def require_plotly() -> Any:
    """The ``plotly.graph_objects`` module, or ImportError naming the extra to install."""
    try:
        import plotly.graph_objects as go
    except ImportError as exc:
        raise ImportError(
            f"the interactive HTML view needs plotly ({INSTALL_HINT}, or pip install plotly)"
        ) from exc
    return go


#: matplotlib math text of the titles polycdpr writes, and its HTML
_MATH_HTML = ((r"$\times$", "×"), (r"$\geq$", "≥"), (r"$\leq$", "≤"), (r"$\sqrt{2}$", "√2"),
              (r"$|\dot x|, |\dot y| \leq 1$", "|ẋ|, |ẏ| ≤ 1"))


def html_text(text: str) -> str:
    """A title in matplotlib math text (``[-1, 1]$^{3}$ $\\times$ ...``) as plotly HTML
    (``[-1, 1]<sup>3</sup> × ...``); lines joined by ``<br>``."""
    import re

    out = text
    for tex, html in _MATH_HTML:
        out = out.replace(tex, html)
    out = re.sub(r"\$\^\{([^}$]*)\}\$", r"<sup>\1</sup>", out)
    return out.replace("\n", "<br>")


def _box_lines(lo: Float, hi: Float) -> tuple[list[float | None], ...]:
    """The 12 edges of a box as one polyline broken by None (plotly's gaps)."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(corners[i] != corners[j]) == 1:
                for c in (corners[i], corners[j]):
                    xs.append(float(c[0]))
                    ys.append(float(c[1]))
                    zs.append(float(c[2]))
                xs.append(None)
                ys.append(None)
                zs.append(None)
    return xs, ys, zs


def _segments(a: Float, b: Float) -> tuple[list[float | None], ...]:
    """Segments a[i] -> b[i] as one polyline broken by None."""
    out: tuple[list[float | None], ...] = ([], [], [])
    for p, q in zip(a, b, strict=True):
        for k in range(3):
            out[k].extend([float(p[k]), float(q[k]), None])
    return out


def _reference_position(ax3: list[Float], M: Float, level: float, lo: Float, hi: Float
                        ) -> Float:
    """The feasible grid position nearest the centre (the centre if none is feasible)."""
    mesh = np.stack(np.meshgrid(*ax3, indexing="ij"), axis=-1)
    dist = np.linalg.norm((mesh - 0.5 * (lo + hi)) / np.maximum(hi - lo, 1e-300), axis=-1)
    dist[M < level] = np.inf
    best = np.unravel_index(int(np.argmin(dist)), M.shape)
    if not np.isfinite(dist[best]):
        return np.asarray(0.5 * (lo + hi), dtype=np.float64)
    return np.array([ax3[i][best[i]] for i in range(3)], dtype=np.float64)


def figure_dict(
    axes: Sequence[ArrayLike],
    margin: ArrayLike,
    *,
    level: float = 0.0,
    robot: Any = None,
    position: ArrayLike | None = None,
    orientation: Any = None,
    title: str | None = None,
    units: str = "",
) -> dict[str, Any]:
    """The interactive view as a plotly figure specification (plain dicts and lists).

    Parameters
    ----------
    axes : three strictly increasing grid coordinate arrays (m)
    margin : (nx, ny, nz) the margin per grid position (positive: feasible)
    level : the level drawn (0: the boundary of the feasible region)
    robot : optional; with ``exit_points`` (m, 3) the frame (their bounding box)
        and the exit points are drawn, with ``attachment_points`` too the
        platform and its cables at ``position``
    position : (3,), optional; default the feasible grid position nearest the
        centre of the grid
    orientation : (3, 3) rotation of the platform, optional (identity)
    title : str, optional; name the sets and limits the view is for
    units : the margin's unit, for the hover text

    Returns
    -------
    dict
        ``{"data": [trace, ...], "layout": {...}}``: a ``mesh3d`` trace of the
        feasible region (closed on the grid's box), ``scatter3d`` traces of the
        grid's box, the frame, the exit points, the cables and the platform's
        attachment points, and a ``mesh3d`` of the platform; ``plotly.graph_objects
        .Figure(figure_dict(...))`` is the figure.

    Algorithm
    ---------
    :func:`polycdpr.plot_spatial.isosurface` with ``closed=True`` (marching cubes,
    Lorensen & Cline 1987, in Lewiner et al.'s form from scikit-image), its
    vertices on the grid edges where the margin's linear interpolation equals
    ``level``; the platform as the convex hull of ``p + R b_i`` (Qhull).

    Examples
    --------
    >>> import numpy as np
    >>> ax = [np.linspace(-1.0, 1.0, 9)] * 3
    >>> X, Y, Z = np.meshgrid(*ax, indexing="ij")
    >>> spec = figure_dict(ax, 0.7 - np.sqrt(X**2 + Y**2 + Z**2), title="a ball")
    >>> [t["type"] for t in spec["data"]]
    ['mesh3d', 'scatter3d']
    """
    from polycdpr.plot_spatial import _exit_points, _field, isosurface

    ax3, M = _field(axes, margin, 3, "margin")
    lv = float(as_finite("level", level))
    V, F = isosurface(ax3, M, level=lv, closed=True)
    frac = float(np.mean(M >= lv))
    unit = f" {units}" if units else ""
    data: list[dict[str, Any]] = []
    if F.shape[0]:
        data.append({
            "type": "mesh3d", "name": f"feasible region (margin ≥ {lv:g}{unit})",
            "x": V[:, 0].tolist(), "y": V[:, 1].tolist(), "z": V[:, 2].tolist(),
            "i": F[:, 0].tolist(), "j": F[:, 1].tolist(), "k": F[:, 2].tolist(),
            "color": "#2ca02c", "opacity": 0.55, "flatshading": False,
            "showlegend": True, "hovertemplate": "x %{x:.3f} m<br>y %{y:.3f} m<br>"
            "z %{z:.3f} m<extra>feasible region</extra>",
        })
    lo = np.array([a[0] for a in ax3])
    hi = np.array([a[-1] for a in ax3])
    bx, by, bz = _box_lines(lo, hi)
    data.append({"type": "scatter3d", "mode": "lines", "name": "grid's box",
                 "x": bx, "y": by, "z": bz, "hoverinfo": "skip",
                 "line": {"color": "#2ca02c", "width": 2, "dash": "dash"}})
    ex = _exit_points(robot, 3)
    if ex is not None:
        fx, fy, fz = _box_lines(ex.min(axis=0), ex.max(axis=0))
        data.append({"type": "scatter3d", "mode": "lines", "name": "frame",
                     "x": fx, "y": fy, "z": fz, "hoverinfo": "skip",
                     "line": {"color": "#8c8c8c", "width": 3}})
        data.append({"type": "scatter3d", "mode": "markers+text", "name": "exit points",
                     "x": ex[:, 0].tolist(), "y": ex[:, 1].tolist(), "z": ex[:, 2].tolist(),
                     "text": [f"A{i + 1}" for i in range(ex.shape[0])],
                     "textposition": "top center",
                     "marker": {"symbol": "square", "size": 4, "color": "black"}})
        b_raw = getattr(robot, "attachment_points", None)
        if b_raw is not None:
            p = (_reference_position(ax3, M, lv, lo, hi) if position is None
                 else as_vector("position", position, size=3))
            R = np.eye(3) if orientation is None else as_matrix("orientation", orientation, 3, 3)
            B = p + as_matrix("robot.attachment_points", b_raw, ex.shape[0], 3) @ R.T
            cx, cy, cz = _segments(ex, B)
            data.append({"type": "scatter3d", "mode": "lines", "name": "cables",
                         "x": cx, "y": cy, "z": cz, "hoverinfo": "skip",
                         "line": {"color": "#ff7f0e", "width": 3}})
            data.append(_platform_trace(B, p))
    title_text = (f"{title}<br>" if title else "") + \
        f"feasible at {frac:.0%} of the grid poses (dashed: the grid's box)"
    layout = {
        "title": {"text": html_text(title_text)},
        "scene": {"xaxis": {"title": {"text": "x (m)"}},
                  "yaxis": {"title": {"text": "y (m)"}},
                  "zaxis": {"title": {"text": "z (m)"}},
                  # true proportions: a CDPR frame is often flat
                  "aspectmode": "data"},
        "legend": {"orientation": "h", "y": -0.05},
        "margin": {"l": 0, "r": 0, "t": 80, "b": 0},
    }
    return {"data": data, "layout": layout}


def _platform_trace(B: Float, p: Float) -> dict[str, Any]:
    """The platform: the hull of its attachment points (a mesh), or the points."""
    from scipy.spatial import ConvexHull, QhullError

    label = f"platform at ({p[0]:.3g}, {p[1]:.3g}, {p[2]:.3g}) m"
    if np.ptp(B, axis=0).min() > 0:
        try:
            hull = ConvexHull(B)
        except QhullError:  # coplanar attachment points
            hull = None
        if hull is not None:
            s = hull.simplices
            return {"type": "mesh3d", "name": label, "showlegend": True,
                    "x": B[:, 0].tolist(), "y": B[:, 1].tolist(), "z": B[:, 2].tolist(),
                    "i": s[:, 0].tolist(), "j": s[:, 1].tolist(), "k": s[:, 2].tolist(),
                    "color": "#1f77b4", "opacity": 0.9, "flatshading": True}
    return {"type": "scatter3d", "mode": "markers", "name": label,
            "x": B[:, 0].tolist(), "y": B[:, 1].tolist(), "z": B[:, 2].tolist(),
            "marker": {"size": 3, "color": "#1f77b4"}}


def write_html(spec: dict[str, Any], path: str | Path, *, include_plotlyjs: bool | str = True
               ) -> Any:
    """Write a :func:`figure_dict` specification to ``path`` (``.html``) with plotly.

    ``include_plotlyjs=True`` embeds plotly.js (a file of about 5 MB that opens
    offline); ``"cdn"`` links it instead (a small file that needs the internet).
    Returns the ``plotly.graph_objects.Figure``.
    """
    p = Path(path)
    if p.suffix.lower() != ".html":
        raise InvalidInputError(f"path must end in .html, got {str(path)!r}")
    if include_plotlyjs not in (True, "cdn"):
        raise InvalidInputError(
            f"include_plotlyjs must be True or 'cdn', got {include_plotlyjs!r}"
        )
    go = require_plotly()
    fig = go.Figure(spec)
    fig.write_html(str(p), include_plotlyjs=include_plotlyjs, full_html=True)
    return fig
