"""Reproduction of the seed paper's case study (Section 4, Figs. 3 to 6).

:func:`reproduce` computes everything the case study shows on the bundled
``paper-planar`` robot (a 2-DOF point mass driven by 3 cables in a 3.5 m x
2.5 m frame), writes ``fig3.png`` ... ``fig6.png`` and returns one
:class:`StatementResult` per numerical statement of the paper: the statement,
the value computed here, and whether it holds.

Both twist-feasibility methods run on every pose used and must agree: the
three backends of :func:`polycdpr.twist.cross_check` (cable space, twist space,
LP) at the single poses of Figs. 3 and 5; on the grids of Figs. 4 and 6 the
batched cable-space and twist-space paths on every pose, compared pose by
pose, and :func:`~polycdpr.twist.cross_check` (LP included) on a subsample.
A disagreement makes the last statement of the table fail.

The paper gives neither the exit point coordinates nor the poses of Figs. 3
and 5 nor the four limits of Fig. 6; the choices made here are the module
constants below (the statements do not depend on them; see
``docs/paper.md``).

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist Feasibility
Analysis of Cable-Driven Parallel Robots", CableCon 2017, Mechanisms and
Machine Science 53, pp. 128-139, Springer (HAL hal-01757798).
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MultipleLocator
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import BackendDisagreement, InvalidInputError
from polycdpr.plot_spatial import DEFAULT_DPI, save_figure
from polycdpr.robot.protocol import Robot

__all__ = [
    "FIG3_POSE",
    "FIG5_POSES",
    "FIG6_LIMITS",
    "ROBOT",
    "RTS_HALF_WIDTH",
    "STEPS",
    "StatementResult",
    "format_table",
    "reproduce",
]

Float = NDArray[np.float64]

#: the bundled robot of the case study
ROBOT = "paper-planar"
#: the RTS of eqs. (16)-(17): |x_dot|, |y_dot| <= 1 m/s
RTS_HALF_WIDTH = 1.0
#: the robot configuration of Fig. 3a (m); not given in the paper
FIG3_POSE = (1.2, 0.8)
#: the configurations of Fig. 5a (feasible) and 5c (not feasible) for 1.3 m/s (m)
FIG5_POSES = ((1.75, 0.5), (1.0, 1.25))
#: the ACVS of eq. (18) for Fig. 5 (m/s)
FIG5_LIMIT = 1.3
#: the four cable velocity limits of Fig. 6 (m/s), the largest sqrt(2)
FIG6_LIMITS = (1.1, 1.2, 1.3, float(np.sqrt(2.0)))
#: the limit sqrt(2) (1 - BELOW_SQRT2) must leave some grid pose infeasible (Fig. 6)
BELOW_SQRT2 = 1e-3
#: poses of each Fig. 6 grid cross-checked by every backend (LP included), one by one
SUBSAMPLE = 8
#: the steps :func:`reproduce` reports to its ``progress`` callback: Figs. 3, 4, 5, each
#: limit of Fig. 6, Fig. 6 itself and the closing cross-check statement
STEPS = 3 + len(FIG6_LIMITS) + 2

SQRT2 = float(np.sqrt(2.0))
#: contour levels of Fig. 4 (m/s): round values, and the largest MRCV sqrt(2) on top
FIG4_LEVELS = (*np.round(np.arange(1.0, 1.4 + 1e-9, 0.05), 2).tolist(), SQRT2)
_RTS_TEXT = r"$|\dot x|, |\dot y| \leq 1$ m/s"


@dataclass(frozen=True)
class StatementResult:
    """One numerical statement of the paper and how it came out.

    Attributes
    ----------
    statement : str
        The statement, with where the paper makes it.
    computed : str
        The value(s) computed here.
    holds : bool
    figure : str
        The figure that shows it (``"fig3"`` ... ``"fig6"``).
    """

    statement: str
    computed: str
    holds: bool
    figure: str = ""


@dataclass
class _Tally:
    """What the cross-checks of one reproduction saw."""

    grid_evaluations: int = 0
    grid_disagreements: int = 0
    max_margin_difference: float = 0.0
    poses_all_backends: int = 0
    disagreements_all_backends: int = 0
    progress: Callable[[int, int, str], None] | None = None
    done: int = 0

    def step(self, label: str) -> None:
        """One step of :data:`STEPS` done: tell the progress callback."""
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, STEPS, label)

    def sweep(self, robot: Robot, poses: Any, rts: Any, acvs: Any) -> Any:
        ws, diff, bad = _cross_checked_sweep(robot, poses, rts, acvs)
        self.grid_evaluations += len(ws)
        self.grid_disagreements += bad
        self.max_margin_difference = max(self.max_margin_difference, diff)
        return ws

    def single(self, J: Float, rts: Any, acvs: Any) -> dict[str, Any]:
        res, bad = _single_cross_check(J, rts, acvs)
        self.poses_all_backends += 1
        self.disagreements_all_backends += bad
        return res


def _box(half: float, dim: int) -> Any:
    from polycdpr.sets import Box

    return Box(np.full(dim, -half), np.full(dim, half))


def _grid(robot: Robot, shape: tuple[int, int]) -> Any:
    """Cell centres of ``shape`` cells over the frame (off the exit points at corners)."""
    from polycdpr import workspace

    nx, ny = shape
    if int(nx) != nx or int(ny) != ny or nx < 2 or ny < 2:
        raise InvalidInputError(f"grid must be two integers >= 2, got {shape!r}")
    fb = robot.frame_bounds
    spec = []
    for k, n in enumerate((int(nx), int(ny))):
        h = (fb[k, 1] - fb[k, 0]) / n
        spec.append([fb[k, 0] + h / 2, fb[k, 1] - h / 2, n])
    return workspace.grid(np.array(spec))


def _cross_checked_sweep(robot: Robot, poses: Any, rts: Any, acvs: Any) -> tuple[Any, float, int]:
    """The workspace by both batched backends, compared at every pose.

    Returns the cable-space result, the largest margin difference and the
    number of poses where the two disagree (verdicts outside the boundary band,
    or margins beyond the tolerance).
    """
    from polycdpr import workspace

    wc = workspace.twist_feasible_workspace(robot, poses, rts, acvs, method="cable-space")
    wt = workspace.twist_feasible_workspace(robot, poses, rts, acvs, method="twist-space")
    scale = tolerance.scale_of(wc.margin, wc.mrcv.max(axis=1), acvs.hi.max())
    band = tolerance.threshold(tolerance.rtol(), scale)
    diff = np.abs(wc.margin - wt.margin)
    near = (np.abs(wc.margin) <= band) & (np.abs(wt.margin) <= band)
    clash = (diff > band) | ((wc.feasible != wt.feasible) & ~near)
    return wc, float(diff.max()), int(np.count_nonzero(clash))


def _subsample_cross_check(robot: Robot, ws: Any, rts: Any, acvs: Any, k: int) -> tuple[int, int]:
    """Every backend (LP included) on ``k`` poses: the worst, the best, the rest random.

    Returns (poses checked, disagreements): a disagreement is
    :func:`polycdpr.twist.cross_check` raising, or its verdict or margin differing
    from the batched sweep's.
    """
    from polycdpr import twist

    rng = np.random.default_rng(2017)
    idx = {int(np.argmin(ws.margin)), int(np.argmax(ws.margin))}
    idx |= {int(i) for i in rng.choice(len(ws), size=min(k, len(ws)), replace=False)}
    picked = np.array(sorted(idx))
    J = robot.jacobian(ws.positions[picked])
    bad = 0
    for j, i in enumerate(picked):
        try:
            ref = twist.cross_check(J[j], rts, acvs)["cable-space"]
        except BackendDisagreement:
            bad += 1
            continue
        band = tolerance.threshold(tolerance.rtol(), ws.margin[i], acvs.hi.max())
        if bool(ref) != bool(ws.feasible[i]) or abs(ref.margin - ws.margin[i]) > band:
            bad += 1
    return int(picked.size), bad


def _single_cross_check(J: Float, rts: Any, acvs: Any) -> tuple[dict[str, Any], int]:
    """``twist.cross_check`` at one pose: (results, 1 if the backends disagree else 0)."""
    from polycdpr import twist

    try:
        return twist.cross_check(J, rts, acvs), 0
    except BackendDisagreement as exc:
        return dict(exc.results), 1


def _mrcv_closed_form(robot: Robot, positions: Float) -> Float:
    """MRCV of a point-mass 2T robot for the box RTS: ``h (|d_x| + |d_y|)`` per cable.

    The support function of the box ``[-h, h]^2`` along ``±J_i = ∓d_i`` (an
    oracle independent of the twist module: only unit vectors).
    """
    d = robot.exit_points[None, :, :] - positions[:, None, :]
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    return np.asarray(RTS_HALF_WIDTH * np.abs(d).sum(axis=2), dtype=np.float64)


def _fmt(values: Any, digits: int = 6) -> str:
    return ", ".join(f"{float(v):.{digits}g}" for v in np.ravel(values))


# --------------------------------------------------------------------------- figures


def _fig3(robot: Robot, rts: Any, acvs: Any, dpi: int, out: Path, tally: _Tally
          ) -> list[StatementResult]:
    from polycdpr import plot, twist

    J = robot.jacobian(np.array(FIG3_POSE))
    tally.single(J, rts, acvs)
    rcvs = twist.required_cable_velocity_set(J, rts)
    V = np.asarray(rcvs.to_v().vertices)
    labels = [rf"$\dot l_{i}$ (m/s)" for i in (1, 2, 3)]
    fig = Figure(figsize=(13.0, 7.6), layout="constrained")
    import mpl_toolkits.mplot3d  # noqa: F401

    ax = fig.add_subplot(2, 3, 1)
    plot.plot_robot(robot, FIG3_POSE, ax=ax, title="(a) robot configuration")
    ax = fig.add_subplot(2, 3, 2)
    plot.plot_polytope(rts, ax, labels=[r"$\dot x_P$ (m/s)", r"$\dot y_P$ (m/s)"])
    ax.set_title(f"(b) RTS {_RTS_TEXT}")
    ax = fig.add_subplot(2, 3, 3, projection="3d")
    plot.plot_polytope(V, ax, labels=labels, color="C1")
    ax.set_title("(c) RCVS = J RTS (cable velocities)")
    # at full size with dense ticks the third axis label is cut off
    ax.set_box_aspect(None, zoom=0.88)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MultipleLocator(1.0))
    for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        ax = fig.add_subplot(2, 3, 4 + k)
        plot.plot_polytope(V, ax, dims=(i, j), labels=[labels[i], labels[j]], color="C1")
        ax.set_title(f"({'def'[k]}) RCVS in the $(\\dot l_{i + 1}, \\dot l_{j + 1})$ plane")
    fig.suptitle(f"Fig. 3: RTS {_RTS_TEXT} and its RCVS, paper-planar at P = {FIG3_POSE} m "
                 "(a point mass: no orientation)")
    save_figure(fig, out / "fig3.png", dpi=dpi, compact=True)

    # the range of J is a plane of R^3: distances of the RCVS vertices to it
    Q, _ = np.linalg.qr(J)
    resid = np.linalg.norm(V - (V @ Q) @ Q.T, axis=1).max()
    H = rcvs.to_h()
    normal = np.cross(J[:, 0], J[:, 1])
    eq_ok = H.Aeq.shape[0] == 1 and abs(
        abs(H.Aeq[0] @ normal) / (np.linalg.norm(H.Aeq[0]) * np.linalg.norm(normal)) - 1.0
    ) <= 1e-12
    images = rts.vertices @ J.T
    same = {tuple(np.round(v, 12)) for v in images} == {tuple(np.round(v, 12)) for v in V}
    is_zono = type(rcvs).__name__ == "Zonotope"
    return [
        StatementResult(
            "Sec. 3.1, Fig. 3c: for a box RTS the RCVS J[t]_r is a zonotope of dimension "
            "n = 2 in R^3 (the image of a square under a rank-2 3x2 map: a parallelogram)",
            f"{type(rcvs).__name__}, dim {rcvs.dim()} in R^{rcvs.ambient_dim}, "
            f"{V.shape[0]} vertices",
            bool(is_zono and rcvs.dim() == 2 and rcvs.ambient_dim == 3 and V.shape[0] == 4),
            "fig3",
        ),
        StatementResult(
            "Sec. 3.1: the RCVS lies in the 2-D range space of J",
            f"max distance of its vertices to range(J) {resid:.1e} m/s; equality normal "
            f"parallel to J1 x J2: {eq_ok}",
            bool(resid <= tolerance.threshold(tolerance.rtol(), np.abs(V).max()) and eq_ok),
            "fig3",
        ),
        StatementResult(
            "Sec. 3.1: the RCVS is the convex hull of the images of the RTS vertices",
            f"{images.shape[0]} images, {V.shape[0]} RCVS vertices, same set: {same}",
            bool(same),
            "fig3",
        ),
    ]


def _fig4(robot: Robot, poses: Any, rts: Any, dpi: int, out: Path, tally: _Tally
          ) -> list[StatementResult]:
    from polycdpr import plot

    ws = tally.sweep(robot, poses, rts, _box(SQRT2, robot.m))
    mrcv = ws.mrcv
    oracle = _mrcv_closed_form(robot, ws.positions)
    err = float(np.abs(mrcv - oracle).max())
    x, y = poses.axes
    fields = np.stack([ws.reshape(mrcv[:, i]).T for i in range(robot.m)])
    fig = plot.plot_scalar_fields(
        x, y, fields, titles=[f"cable {i + 1}: MRCV for the RTS {_RTS_TEXT}"
                              for i in range(robot.m)],
        label="MRCV (m/s)", levels=FIG4_LEVELS, exit_points=robot.exit_points,
    )
    fig.suptitle(f"Fig. 4: maximum required cable velocity (MRCV) of paper-planar for the RTS "
                 f"{_RTS_TEXT} (no cable speed limits involved)")
    save_figure(fig, out / "fig4.png", dpi=dpi, compact=True)

    top = mrcv.max(axis=0)
    ok_le = bool(np.all(top <= SQRT2 * (1 + tolerance.rtol())))
    return [
        StatementResult(
            "Sec. 4, Fig. 4: the MRCV of each cable is at most sqrt(2) m/s over the "
            "workspace for the RTS of eqs. (16)-(17)",
            f"max over {len(ws)} poses: {_fmt(top)} m/s (sqrt(2) = {SQRT2:.6g})",
            ok_le,
            "fig4",
        ),
        _mrcv_peak_statement(robot, ws, rts),
        StatementResult(
            "Sec. 3.1 (check): the MRCV is the support of the RTS along the Jacobian rows, "
            "|d_ix| + |d_iy| for this box",
            f"max deviation from the closed form over the grid {err:.1e} m/s",
            bool(err <= tolerance.threshold(tolerance.rtol(), SQRT2)),
            "fig4",
        ),
    ]


#: a cable's direction at the maximiser of its MRCV must be this close to 45 degrees (rad);
#: near the peak MRCV = sqrt(2) (1 - delta^2 / 2), so an MRCV found to a relative 1e-9
#: pins the angle delta only to about sqrt(2e-9) = 4.5e-5 rad
ANGLE_TOL = 1e-4


def _mrcv_peaks(robot: Robot, ws: Any, rts: Any) -> tuple[Float, Float, Float, Float]:
    """Where each cable's MRCV peaks, found by search, and the cable's angle there.

    For each cable: its largest MRCV on the grid of ``ws``, then a local
    maximisation of the library's MRCV (:func:`polycdpr.twist.max_required_cable_velocity`
    at ``robot.jacobian(p)``) from that grid pose, inside the grid's bounding box.
    Nothing here knows where the peak should be: the 45 degrees are measured
    afterwards, from the geometry.

    Returns
    -------
    grid_max, peak : (m,) MRCV on the grid and at the refined maximiser (m/s)
    peak_at : (m, 2) the refined maximisers (m)
    deviation : (m,) angle of the cable at ``peak_at`` from the nearest diagonal (rad)
    """
    from scipy.optimize import minimize

    from polycdpr import twist

    lo, hi = ws.positions.min(axis=0), ws.positions.max(axis=0)
    m = robot.m
    grid_max, peak = np.empty(m), np.empty(m)
    peak_at = np.empty((m, 2))
    for i in range(m):
        start = ws.positions[int(np.argmax(ws.mrcv[:, i]))]

        def neg(p: Float, i: int = i) -> float:
            J = robot.jacobian(np.clip(p, lo, hi))
            return -float(twist.max_required_cable_velocity(J, rts)[i])

        found = minimize(neg, start, method="Nelder-Mead", bounds=list(zip(lo, hi, strict=True)),
                         options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000})
        best = found.x if found.fun <= neg(start) else start
        grid_max[i] = float(ws.mrcv[:, i].max())
        peak[i] = -neg(best)
        peak_at[i] = np.clip(best, lo, hi)
    d = robot.exit_points - peak_at
    ang = np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi / 2)
    return grid_max, peak, peak_at, np.abs(ang - np.pi / 4)


def _mrcv_peak_statement(robot: Robot, ws: Any, rts: Any) -> StatementResult:
    grid_max, peak, at, dev = _mrcv_peaks(robot, ws, rts)
    ok = bool(np.all(np.abs(peak - SQRT2) <= tolerance.threshold(tolerance.rtol(), SQRT2))
              and np.all(dev <= ANGLE_TOL))
    return StatementResult(
        "Fig. 4: the MRCV of a cable reaches sqrt(2) m/s where that cable is at 45 degrees "
        "(maximum searched over the workspace: grid, then a local maximisation)",
        "; ".join(f"cable {i + 1}: grid max {grid_max[i]:.6f}, peak {peak[i]:.15g} at P = "
                  f"({at[i, 0]:.4f}, {at[i, 1]:.4f}), {np.degrees(dev[i]):.1e} deg from 45"
                  for i in range(robot.m)) + " m/s",
        ok,
        "fig4",
    )


def _fig5(robot: Robot, rts: Any, dpi: int, out: Path, tally: _Tally) -> list[StatementResult]:
    from polycdpr import plot, twist
    from polycdpr.sets import contains

    acvs = _box(FIG5_LIMIT, robot.m)
    fig = Figure(figsize=(9.0, 8.2), layout="constrained")
    verdicts, margins, edges, normal_err, contained = [], [], [], [], []
    for k, pose in enumerate(FIG5_POSES):
        J = robot.jacobian(np.array(pose))
        res = tally.single(J, rts, acvs)
        verdicts.append(bool(res["cable-space"]))
        margins.append({n: r.margin for n, r in res.items()})
        ats = twist.available_twist_set(J, acvs)
        edges.append(int(ats.minimal().A.shape[0]))
        contained.append(bool(contains(ats, rts)))
        # each row of the ATS is ±(a cable's unit vector): its line is normal to that cable
        u = ats.A / np.linalg.norm(ats.A, axis=1, keepdims=True)
        d = -J  # rows d_i (eq. (15)), unit vectors towards the exit points
        cos = np.abs(u @ d.T)  # (rows, cables)
        normal_err.append(float(np.abs(cos.max(axis=1) - 1.0).max()))
        pairs = sorted(int(i) for i in cos.argmax(axis=1))
        normal_err[-1] = normal_err[-1] if pairs == sorted(list(range(robot.m)) * 2) else np.inf
        sub = "ac"[k]
        ax = fig.add_subplot(2, 2, 2 * k + 1)
        plot.plot_robot(robot, pose, ax=ax, title=f"({sub}) configuration P = {pose} m")
        ax = fig.add_subplot(2, 2, 2 * k + 2)
        names = [f"cable {i + 1} {s}" for s in ("max", "min") for i in range(robot.m)]
        plot.plot_rts_in_ats(ats, rts, ax, line_labels=names, feasible=verdicts[-1],
                             window=[-2.4, 2.4, -2.4, 2.4])
        ax.set_title(f"({'bd'[k]}) ATS (ACVS ±{FIG5_LIMIT} m/s) and RTS: "
                     + ("twist feasible" if verdicts[-1] else "not twist feasible"),
                     fontsize="medium")
    fig.suptitle(f"Fig. 5: ATS of paper-planar for cable velocity limits (ACVS) ±{FIG5_LIMIT} "
                 f"m/s and the RTS {_RTS_TEXT}")
    save_figure(fig, out / "fig5.png", dpi=dpi, compact=True)

    def mtext(k: int) -> str:
        return ", ".join(f"{n} {m:+.6g}" for n, m in margins[k].items()) + " m/s"

    return [
        StatementResult(
            f"Sec. 4, Fig. 5b: with limits {FIG5_LIMIT} m/s (eq. (18)) the configuration of "
            "Fig. 5a is twist feasible (RTS inside the ATS)",
            f"P = {FIG5_POSES[0]}: margin {mtext(0)}; contains(ATS, RTS) = {contained[0]}",
            bool(verdicts[0] and contained[0]),
            "fig5",
        ),
        StatementResult(
            f"Sec. 4, Fig. 5d: with limits {FIG5_LIMIT} m/s the configuration of Fig. 5c is "
            "not twist feasible (RTS partly outside the ATS)",
            f"P = {FIG5_POSES[1]}: margin {mtext(1)}; contains(ATS, RTS) = {contained[1]}",
            bool(not verdicts[1] and not contained[1]),
            "fig5",
        ),
        StatementResult(
            "Sec. 4, Fig. 5: the ATS is delimited by three pairs of lines normal to the "
            "three cables (eq. (13))",
            f"irredundant edges {edges[0]} and {edges[1]}; each edge normal along one cable, "
            f"two per cable (max |cos - 1| {max(normal_err):.1e})",
            bool(all(e == 2 * robot.m for e in edges) and max(normal_err) <= 1e-12),
            "fig5",
        ),
    ]


def _fig6(robot: Robot, poses: Any, rts: Any, dpi: int, out: Path, tally: _Tally
          ) -> list[StatementResult]:
    from polycdpr import plot, twist

    masks: dict[str, NDArray[np.bool_]] = {}
    margins: dict[str, NDArray[np.float64]] = {}
    conditions: dict[str, Any] = {}
    fractions, flat = [], []
    for lim in FIG6_LIMITS:
        acvs = _box(lim, robot.m)
        ws = tally.sweep(robot, poses, rts, acvs)
        n, bad = _subsample_cross_check(robot, ws, rts, acvs, SUBSAMPLE)
        tally.poses_all_backends += n
        tally.disagreements_all_backends += bad
        name = r"$\sqrt{2}$" if lim == SQRT2 else f"{lim:g}"
        key = f"RTS ±1 m/s, ACVS ±{name} m/s"
        masks[key] = ws.reshape().T
        margins[key] = ws.reshape(ws.margin).T
        conditions[key] = twist.tfw_conditions(robot, rts, acvs)
        fractions.append(ws.fraction)
        flat.append(ws.feasible)
        tally.step(f"Fig. 6, limit {lim:.4g} m/s")
    # sqrt(2) is the threshold, not merely enough: just below it some pose fails
    below_lim = SQRT2 * (1.0 - BELOW_SQRT2)
    below = tally.sweep(robot, poses, rts, _box(below_lim, robot.m))
    x, y = poses.axes
    fig = plot.plot_workspace_masks(x, y, masks, margins=margins, exit_points=robot.exit_points,
                                    feasible_label="twist feasible",
                                    infeasible_label="not twist feasible",
                                    conditions=conditions)
    fig.suptitle(f"Fig. 6: twist feasible workspace of paper-planar for the RTS {_RTS_TEXT} "
                 "and four cable velocity limits (ACVS); boundaries from the closed-form "
                 "conditions of Sec. 3.2")
    save_figure(fig, out / "fig6.png", dpi=dpi, compact=True)
    nested = all(bool(np.all(flat[k] <= flat[k + 1])) for k in range(len(flat) - 1))
    increasing = all(fractions[k] < fractions[k + 1] for k in range(len(fractions) - 1))
    ftext = ", ".join(f"{lim:.4g}: {f:.4f}" for lim, f in zip(FIG6_LIMITS, fractions,
                                                             strict=True))
    return [
        StatementResult(
            "Sec. 4, Figs. 4 and 6: with limits sqrt(2) m/s on every cable all poses are "
            "twist feasible, and sqrt(2) m/s is the threshold",
            f"feasible fraction {fractions[-1]:.6f} of {len(flat[-1])} poses; at "
            f"{below_lim:.6g} m/s (sqrt(2) less {BELOW_SQRT2:g} of it) {below.fraction:.6f}, "
            f"{np.count_nonzero(~below.feasible)} poses not feasible",
            bool(fractions[-1] == 1.0 and below.fraction < 1.0),
            "fig6",
        ),
        StatementResult(
            "Fig. 6: the TFW grows with the cable velocity limit and is a proper part of the "
            "workspace below sqrt(2) m/s",
            f"feasible fractions {ftext}; nested: {nested}",
            bool(nested and increasing and all(f < 1.0 for f in fractions[:-1])),
            "fig6",
        ),
    ]


def reproduce(
    out_dir: str | Path,
    grid: tuple[int, int] = (150, 110),
    dpi: int = DEFAULT_DPI,
    progress: Callable[[int, int, str], None] | None = None,
) -> list[StatementResult]:
    """Reproduce Figs. 3 to 6 of the seed paper and check its statements.

    Parameters
    ----------
    out_dir : path
        Folder for ``fig3.png`` ... ``fig6.png`` (created if missing).
    grid : (nx, ny)
        Cells of the workspace grid of Figs. 4 and 6 over the 3.5 m x 2.5 m
        frame (one pose per cell centre).
    dpi : int
        Resolution of the PNG files.
    progress : callable, optional
        Called as ``progress(done, STEPS, step)`` after each of the :data:`STEPS`
        steps (the figures, each limit of Fig. 6, the last statement), ``step``
        naming the one just done; the default is silent (``polycdpr paper`` draws a
        bar with it on a terminal).

    Returns
    -------
    list of StatementResult
        One per statement, in the order of the paper, then the cross-check of
        the two methods.

    Algorithm
    ---------
    Problem 1 (RCVS = J [t]_r, a zonotope for a box RTS) and Problem 2 (ATS =
    {t : l_min <= J t <= l_max}, eq. (13)) of Lessanibahri et al. (2017),
    through :mod:`polycdpr.twist` and :mod:`polycdpr.workspace`.
    """
    from polycdpr import twist
    from polycdpr.robot import load_robot

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = load_robot(ROBOT)
    rts = _box(RTS_HALF_WIDTH, robot.n)
    poses = _grid(robot, grid)
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be callable or None, got {progress!r}")
    tally = _Tally(progress=progress)
    results = _fig3(robot, rts, _box(FIG5_LIMIT, robot.m), dpi, out, tally)
    tally.step("Fig. 3")
    results += _fig4(robot, poses, rts, dpi, out, tally)
    tally.step("Fig. 4")
    results += _fig5(robot, rts, dpi, out, tally)
    tally.step("Fig. 5")
    results += _fig6(robot, poses, rts, dpi, out, tally)
    tally.step("Fig. 6")
    t = tally
    results.append(StatementResult(
        "Sec. 3: feasibility tested in the cable velocity space (Problem 1) and in the twist "
        "space (Problem 2) gives the same answer",
        f"{t.grid_disagreements} disagreements in {t.grid_evaluations} grid evaluations (max "
        f"|margin difference| {t.max_margin_difference:.1e} m/s); {t.disagreements_all_backends}"
        f" in {t.poses_all_backends} poses checked by all backends "
        f"({', '.join(twist.BACKENDS.names())})",
        t.grid_disagreements == 0 and t.disagreements_all_backends == 0,
        "all",
    ))
    tally.step("statements")
    return results


def format_table(results: list[StatementResult], width: int = 100) -> str:
    """A plain-text table: number, holds, statement and computed value, wrapped."""
    lines = []
    col = width - 12
    head = f"{'#':>2}  {'holds':5}  statement / computed value"
    lines += [head, "-" * width]
    for k, r in enumerate(results, 1):
        st = textwrap.wrap(r.statement, col)
        cv = textwrap.wrap("-> " + r.computed, col)
        mark = "yes" if r.holds else "NO"
        for j, text in enumerate(st + cv):
            lines.append(f"{k:>2}  {mark:5}  {text}" if j == 0 else f"{'':>2}  {'':5}  {text}")
    n_ok = sum(r.holds for r in results)
    lines += ["-" * width, f"{n_ok} of {len(results)} statements hold"]
    return "\n".join(lines)
