"""The seed paper's future work, computed: a disc of required twists.

The paper ends on "the required twist set becomes a ball or an ellipsoid, and
thus is no longer polyhedral ... part of our future work".  With the sets of
:mod:`polycdpr.sets` the planar case study (robot ``paper-planar``) is run with
the disc ``||t||_2 <= 1 m/s`` in place of the box ``|ẋ|, |ẏ| <= 1 m/s``:

* the MRCV of every cable is exactly 1 m/s at every pose: the support of the
  unit disc along the unit cable direction ``J_i`` is ``||J_i|| = 1``, against
  ``|J_i|_1 <= sqrt(2)`` for the box (which encloses the disc);
* so the twist feasible workspace (TFW) is the whole workspace iff the limits
  are >= 1 m/s (>= sqrt(2) for the box);
* the pose of Fig. 5c, infeasible with the box at 1.3 m/s, is feasible with the
  disc (margin 0.3 m/s);
* inscribed and circumscribed regular k-gons (k = 4 ... 64) bracket the disc's
  closed-form margin from both sides, with ``2 m k`` vertex conditions each
  against ``2 m`` for the closed form: the paper's accuracy-versus-conditions
  trade-off, measured.

:func:`statements` returns the numbers as :class:`polycdpr.paper.StatementResult`
rows, :func:`figure` draws them, :func:`reproduce` does both (for ``polycdpr paper``).

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist Feasibility
Analysis of Cable-Driven Parallel Robots", CableCon 2017, Mechanisms and
Machine Science 53, pp. 128-139 (conclusion: ellipsoidal required twist sets).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import InvalidInputError
from polycdpr.plot_spatial import DEFAULT_DPI, save_figure
from polycdpr.robot.protocol import Robot

__all__ = [
    "DISC_RADIUS",
    "FIG5C_POSE",
    "FIG5_LIMIT",
    "POLYGON_SIDES",
    "PolygonBracket",
    "disc_mrcv",
    "figure",
    "polygon_brackets",
    "reproduce",
    "statements",
    "tfw_fractions",
]

Float = NDArray[np.float64]

#: the radius of the disc RTS (m/s)
DISC_RADIUS = 1.0
#: the pose of Fig. 5c (m), infeasible for the box RTS at 1.3 m/s
FIG5C_POSE = (1.0, 1.25)
#: the cable velocity limit of Fig. 5 (m/s)
FIG5_LIMIT = 1.3
#: the numbers of sides of the approximating polygons
POLYGON_SIDES = (4, 5, 6, 8, 12, 16, 24, 32, 48, 64)
#: limits of the TFW statements (m/s): just below and at 1, between, just below and at sqrt(2)
BELOW = 1e-3


@functools.lru_cache(maxsize=1)
def _robot() -> Any:
    from polycdpr.robot import load_robot

    return load_robot("paper-planar")


def _grid(robot: Robot, shape: tuple[int, int]) -> Float:
    """Cell centres of ``shape`` cells over the robot's frame, rows (N, 2)."""
    nx, ny = shape
    if int(nx) != nx or int(ny) != ny or nx < 2 or ny < 2:
        raise InvalidInputError(f"grid must be two integers >= 2, got {shape!r}")
    fb = np.asarray(robot.frame_bounds, dtype=float)
    axes = [
        np.linspace(lo + (hi - lo) / (2 * n), hi - (hi - lo) / (2 * n), int(n))
        for (lo, hi), n in zip(fb, (nx, ny), strict=True)
    ]
    X, Y = np.meshgrid(*axes, indexing="ij")
    return np.stack((X.ravel(), Y.ravel()), axis=1)


def _disc() -> Any:
    from polycdpr.sets import Ball

    return Ball.origin(2, DISC_RADIUS)


def _square() -> Any:
    from polycdpr.sets import Box

    return Box([-DISC_RADIUS] * 2, [DISC_RADIUS] * 2)


def _mrcv(rts: Any, J: Float) -> Float:
    """MRCV (N, m) of an RTS for Jacobians (N, m, n): ``max(h(J_i), h(-J_i))``,
    all poses and cables in one support call."""
    N, m, n = J.shape
    rows = J.reshape(N * m, n)
    h = np.maximum(rts.support(rows), rts.support(-rows))
    return np.asarray(h, dtype=float).reshape(N, m)


def disc_mrcv(positions: Float | None = None, grid: tuple[int, int] = (71, 51)
              ) -> tuple[Float, Float]:
    """MRCV of every cable for the disc and for the box RTS: two (N, m) arrays.

    Algorithm
    ---------
    The RCVS is ``J·RTS``; its extent along cable i is the support function of
    the RTS along ``±J_i``: ``||J_i||_2`` for the unit disc (closed form of
    :class:`~polycdpr.sets.Ball`), ``||J_i||_1`` for the box.

    Examples
    --------
    >>> disc, box = disc_mrcv([[1.0, 1.25]])
    >>> disc.round(12).tolist(), bool(box.max() > 1.3)
    ([[1.0, 1.0, 1.0]], True)
    """
    robot = _robot()
    P = _grid(robot, grid) if positions is None else np.asarray(positions, dtype=float)
    J = robot.jacobian(P)
    return _mrcv(_disc(), J), _mrcv(_square(), J)


def tfw_fractions(limits: Float, grid: tuple[int, int] = (71, 51)) -> tuple[Float, Float]:
    """The fraction of grid poses in the TFW for each limit: (disc, box), each (L,).

    The ACVS is ``[-limit, limit]^m``, so a pose is feasible iff its largest MRCV
    is at most the limit, within the closed-form tolerance of
    :mod:`polycdpr.tolerance` (``||J_i||`` of a unit vector is 1 to a few ulps).
    """
    disc, box = disc_mrcv(grid=grid)
    lim = np.asarray(limits, dtype=float).reshape(-1)
    t = tolerance.rtol()

    def fraction(mrcv: Float) -> Float:
        peak = mrcv.max(axis=1)[None, :]
        ok = peak - lim[:, None] <= t * np.maximum(peak, lim[:, None])
        return np.asarray(ok.mean(axis=1), dtype=float)

    return fraction(disc), fraction(box)


@dataclass(frozen=True)
class PolygonBracket:
    """Margins of one polygon approximation of the disc at one pose.

    Attributes
    ----------
    sides : int
    inscribed, circumscribed : float
        Twist-feasibility margins (m/s) with the inscribed and circumscribed
        regular polygons as RTS; ``circumscribed <= exact <= inscribed``.
    conditions : int
        Vertex conditions each polygon needs in the cable-space test (2 m k).
    """

    sides: int
    inscribed: float
    circumscribed: float
    conditions: int


def _regular_polygon(k: int, radius: float) -> Any:
    """The regular k-gon with vertices at ``radius`` and angles ``π/k + 2πj/k``
    (k = 4 circumscribed about the unit disc is the paper's box)."""
    from polycdpr.sets import VPolytope

    t = np.pi / k + 2.0 * np.pi * np.arange(k) / k
    return VPolytope(radius * np.stack((np.cos(t), np.sin(t)), axis=1))


def _margin(rts: Any, J: Float, limit: float) -> float:
    """Cable-space margin ``min_i (limit - MRCV_i)`` for the ACVS ``[-limit, limit]^m``."""
    return float(limit - _mrcv(rts, J[None]).max())


def polygon_brackets(pose: tuple[float, float] = FIG5C_POSE, limit: float = FIG5_LIMIT,
                     sides: tuple[int, ...] = POLYGON_SIDES) -> tuple[float, list[PolygonBracket]]:
    """The disc's closed-form margin at ``pose`` and the polygon brackets for each k.

    Algorithm
    ---------
    A polygon inscribed in the disc asks for less than the disc (margin at least
    the disc's), a circumscribed one for more (margin at most); the gap is at most
    ``(1/cos(π/k) - cos(π/k)) max_i ||J_i||``, O(1/k²).  Margins by the support
    function of each set along ``±J_i`` (closed form for the disc, vertex maximum
    for the polygons).
    """
    robot = _robot()
    J = robot.jacobian(np.asarray(pose, dtype=float))
    exact = _margin(_disc(), J, limit)
    out = []
    for k in sides:
        inner = _regular_polygon(k, DISC_RADIUS)
        outer = _regular_polygon(k, DISC_RADIUS / np.cos(np.pi / k))
        out.append(PolygonBracket(int(k), _margin(inner, J, limit), _margin(outer, J, limit),
                                  2 * robot.m * int(k)))
    return exact, out


def _fig5c_check(limit: float = FIG5_LIMIT) -> dict[str, Any]:
    """Containment of the disc and of the box in the ATS at the pose of Fig. 5c, by
    :func:`polycdpr.sets.contains` and by the conic backend."""
    from polycdpr.sets import Box, contains
    from polycdpr.sets._conic import conic_twist

    robot = _robot()
    J = robot.jacobian(np.asarray(FIG5C_POSE, dtype=float))
    acvs = Box([-limit] * robot.m, [limit] * robot.m)
    ats = acvs.to_h().preimage(J)
    disc, box = _disc(), _square()
    return {
        "J": J, "ats": ats,
        "disc": contains(ats, disc), "box": contains(ats, box),
        "conic_disc": conic_twist(J, disc, acvs), "conic_box": conic_twist(J, box, acvs),
    }


def statements(grid: tuple[int, int] = (71, 51)) -> list[Any]:
    """The future-work statements, computed and checked: StatementResult rows."""
    from polycdpr.paper import StatementResult

    sqrt2 = float(np.sqrt(2.0))
    disc, box = disc_mrcv(grid=grid)
    dev = float(np.abs(disc - DISC_RADIUS).max())
    limits = np.array([1.0 - BELOW, 1.0, 1.2, FIG5_LIMIT, sqrt2 * (1 - BELOW), sqrt2])
    fd, fb = tfw_fractions(limits, grid=grid)
    f5 = _fig5c_check()
    exact, brackets = polygon_brackets()
    bracket_ok = all(b.circumscribed <= exact + 1e-12 <= b.inscribed + 2e-12 for b in brackets)
    gaps = [b.inscribed - b.circumscribed for b in brackets]
    converges = all(g2 <= g1 + 1e-12 for g1, g2 in itertools.pairwise(gaps)) and (
        gaps[-1] < 2e-3
    )
    npose = disc.shape[0]
    lim_text = ", ".join(f"{v:.4g}" for v in limits)
    return [
        StatementResult(
            "Future work (disc RTS ||t|| <= 1 m/s): the MRCV of every cable is exactly 1 m/s "
            "at every pose (support of the unit disc along a unit cable direction)",
            f"{npose} poses x {disc.shape[1]} cables: max |MRCV - 1| = {dev:.1e} m/s; box RTS "
            f"MRCV in [{box.min():.4f}, {box.max():.4f}] m/s",
            dev <= 1e-12 and box.max() <= sqrt2 + 1e-12,
            "future",
        ),
        StatementResult(
            "Future work: the TFW is the whole workspace iff the limits are >= 1 m/s for the "
            "disc, against sqrt(2) m/s for the box that encloses it",
            f"limits {lim_text} m/s: TFW fraction disc "
            + ", ".join(f"{v:.3f}" for v in fd) + "; box " + ", ".join(f"{v:.3f}" for v in fb),
            bool(fd[0] == 0.0 and np.all(fd[1:] == 1.0) and fb[-1] == 1.0 and fb[-2] < 1.0
                 and fb[1] < 1.0),
            "future",
        ),
        StatementResult(
            f"Future work: the configuration of Fig. 5c, not feasible for the box RTS at "
            f"{FIG5_LIMIT} m/s, is feasible for the disc",
            f"P = {FIG5C_POSE}: contains(ATS, disc) margin {f5['disc'].margin:+.6g} m/s "
            f"(conic backend {f5['conic_disc'][1]:+.6g}); box margin {f5['box'].margin:+.6g} "
            f"(conic {f5['conic_box'][1]:+.6g})",
            bool(f5["disc"] and not f5["box"] and f5["conic_disc"][0] and not f5["conic_box"][0]
                 and abs(f5["disc"].margin - (FIG5_LIMIT - DISC_RADIUS)) <= 1e-12),
            "future",
        ),
        StatementResult(
            "Future work: inscribed and circumscribed regular k-gons (k = 4 ... 64) bracket the "
            "disc's closed-form margin, converging as the number of conditions grows",
            f"exact {exact:.6f} m/s (2m = 6 conditions); "
            + "; ".join(f"k={b.sides}: [{b.circumscribed:.5f}, {b.inscribed:.5f}] "
                        f"({b.conditions} cond.)" for b in brackets[:: max(1, len(brackets) // 4)])
            + f"; k={brackets[-1].sides}: gap {gaps[-1]:.1e}",
            bool(bracket_ok and converges),
            "future",
        ),
    ]


def figure(out: str | Path, grid: tuple[int, int] = (71, 51), dpi: int = DEFAULT_DPI) -> Path:
    """Draw the future-work figure to ``out`` (a PNG path) and return the path.

    Left: the ATS at the pose of Fig. 5c for limits 1.3 m/s with the disc inside
    and the box RTS crossing it.  Middle: the largest MRCV over the workspace,
    disc (1 m/s everywhere) and box.  Right: polygon margins against k, from
    both sides of the closed-form margin, with the number of conditions.
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon

    f5 = _fig5c_check()
    exact, brackets = polygon_brackets()
    disc, box = disc_mrcv(grid=grid)
    fig = Figure(figsize=(14.0, 4.6), layout="constrained")
    ax = fig.add_subplot(1, 3, 1)
    V = f5["ats"].vertices
    order = np.argsort(np.arctan2(V[:, 1] - V[:, 1].mean(), V[:, 0] - V[:, 0].mean()))
    ax.add_patch(Polygon(V[order], closed=True, fc="tab:green", alpha=0.25, ec="tab:green",
                         label=f"ATS (ACVS ±{FIG5_LIMIT} m/s)"))
    ax.add_patch(Circle((0.0, 0.0), DISC_RADIUS, fc="tab:blue", alpha=0.35, ec="tab:blue",
                        label=r"disc RTS $\|(\dot x, \dot y)\|_2 \leq 1$ m/s (feasible)"))
    ax.add_patch(Polygon([[-1, -1], [1, -1], [1, 1], [-1, 1]], closed=True, fill=False,
                         ec="tab:red", ls="--",
                         label=r"box RTS $|\dot x|, |\dot y| \leq 1$ m/s (not feasible)"))
    ax.set_xlim(-2.0, 2.0)
    ax.set_ylim(-2.0, 2.0)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\dot x_P$ (m/s)")
    ax.set_ylabel(r"$\dot y_P$ (m/s)")
    ax.set_title(f"ATS and RTS at P = {FIG5C_POSE} m (Fig. 5c)", fontsize="medium")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize="x-small")
    robot = _robot()
    P = _grid(robot, grid)
    ax = fig.add_subplot(1, 3, 2)
    nx, ny = grid
    levels = np.append(np.round(np.arange(1.0, 1.4 + 1e-9, 0.05), 2), np.sqrt(2.0))
    sc = ax.contourf(P[:, 0].reshape(nx, ny), P[:, 1].reshape(nx, ny),
                     box.max(axis=1).reshape(nx, ny), levels=levels, cmap="viridis")
    cb = fig.colorbar(sc, ax=ax, label="largest MRCV, box RTS (m/s)")
    cb.set_ticks([1.0, 1.1, 1.2, 1.3, 1.4])
    ax.set_aspect("equal")
    ax.set_title(r"largest MRCV of the box RTS $|\dot x|, |\dot y| \leq 1$ m/s:"
                 f"\nup to {box.max():.3f} m/s; the disc's is {disc.max():.3f} m/s everywhere",
                 fontsize="medium")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax = fig.add_subplot(1, 3, 3)
    k = np.array([b.sides for b in brackets])
    ax.plot(k, [b.inscribed for b in brackets], "o-", label="inscribed k-gon")
    ax.plot(k, [b.circumscribed for b in brackets], "s-", label="circumscribed k-gon")
    ax.axhline(exact, color="k", lw=1, label=f"disc, closed form ({exact:.3f} m/s)")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("k (sides); conditions = 2 m k")
    ax.set_ylabel("margin (m/s)")
    for b in brackets[::3]:
        ax.annotate(f"{b.conditions}", (b.sides, b.circumscribed), textcoords="offset points",
                    xytext=(0, 6), fontsize="x-small", ha="center")
    ax.set_title(f"k-gon RTS bracketing the disc at Fig. 5c,\nACVS ±{FIG5_LIMIT} m/s "
                 "(labels: number of conditions)", fontsize="medium")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize="x-small", ncol=2)
    fig.suptitle("Future work of the seed paper: a disc of required twists (paper-planar)")
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=dpi, compact=True)
    return path


#: the steps :func:`reproduce` reports to its ``progress`` callback
STEPS = 2


def reproduce(out_dir: str | Path, grid: tuple[int, int] = (71, 51), dpi: int = DEFAULT_DPI,
              progress: Callable[[int, int, str], None] | None = None) -> list[Any]:
    """The future-work statements and ``future-disc-rts.png`` in ``out_dir``, in the
    shape of :func:`polycdpr.paper.reproduce` (a list of StatementResult), for
    ``polycdpr paper``; ``progress(done, STEPS, step)`` is called after the figure and
    after the statements."""
    figure(Path(out_dir) / "future-disc-rts.png", grid=grid, dpi=dpi)
    if progress is not None:
        progress(1, STEPS, "future work: figure")
    out = statements(grid=grid)
    if progress is not None:
        progress(2, STEPS, "future work: statements")
    return out
