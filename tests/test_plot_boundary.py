"""Closed-form TFW boundaries on planar maps, titles in math text, compact PNGs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from PIL import Image

from polycdpr import load_robot, plot, plot_spatial, twist, workspace
from polycdpr.errors import InvalidInputError
from polycdpr.sets import Box

LIMIT = 1.3
RTS = Box([-1.0, -1.0], [1.0, 1.0])
WINDOW = ([0.05, 3.45], [0.05, 2.45])


@pytest.fixture(scope="module")
def paper_robot() -> Any:
    return load_robot("paper-planar")


@pytest.fixture(scope="module")
def lines(paper_robot: Any) -> list[np.ndarray]:
    conds = twist.tfw_conditions(paper_robot, RTS, Box([-LIMIT] * 3, [LIMIT] * 3))
    return plot.tfw_boundary(conds, *WINDOW)


def _mrcv_oracle(robot: Any, P: np.ndarray) -> np.ndarray:
    """The largest MRCV of the unit box RTS, |d_x| + |d_y| over the cables (unit
    vectors only: independent of the twist module)."""
    d = robot.exit_points[None, :, :] - P[:, None, :]
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    return np.abs(d).sum(axis=2).max(axis=1)


def test_boundary_points_are_where_the_largest_mrcv_equals_the_limit(
    paper_robot: Any, lines: list[np.ndarray]
) -> None:
    pts = np.vstack(lines)
    assert pts.shape[0] > 100
    # on the boundary of the TFW: the largest required cable speed is the limit
    np.testing.assert_allclose(_mrcv_oracle(paper_robot, pts), LIMIT, rtol=0, atol=1e-12)
    # and the library's sweep puts them on margin 0 too
    ws = workspace.twist_feasible_workspace(paper_robot, pts, RTS, Box([-LIMIT] * 3, [LIMIT] * 3))
    assert np.abs(ws.margin).max() < 1e-12


def test_boundary_pieces_are_straight_not_a_staircase(lines: list[np.ndarray]) -> None:
    # the MRCV of a point mass depends on the cable's angle only: the TFW of this robot
    # is bounded by rays from the exit points, so each traced piece is a segment
    assert len(lines) >= 2
    for line in lines:
        centred = line - line.mean(axis=0)
        s = np.linalg.svd(centred, compute_uv=False)
        assert s[1] <= 1e-9 * s[0], s


def test_boundary_is_complete(paper_robot: Any, lines: list[np.ndarray]) -> None:
    # every sign change of the (oracle) margin between neighbouring samples of a grid has
    # a boundary point within a sample spacing plus the tracing grid's spacing
    x = np.linspace(WINDOW[0][0], WINDOW[0][1], 120)
    y = np.linspace(WINDOW[1][0], WINDOW[1][1], 90)
    X, Y = np.meshgrid(x, y)
    F = (LIMIT - _mrcv_oracle(paper_robot, np.column_stack([X.ravel(), Y.ravel()]))
         ).reshape(X.shape)
    mids = [np.column_stack([(X[:, 1:] + X[:, :-1])[F[:, 1:] * F[:, :-1] < 0] / 2,
                             Y[:, 1:][F[:, 1:] * F[:, :-1] < 0]]),
            np.column_stack([X[1:, :][F[1:, :] * F[:-1, :] < 0],
                             (Y[1:, :] + Y[:-1, :])[F[1:, :] * F[:-1, :] < 0] / 2])]
    crossings = np.vstack(mids)
    assert crossings.shape[0] > 50
    pts = np.vstack(lines)
    dist = np.linalg.norm(crossings[:, None, :] - pts[None, :, :], axis=2).min(axis=1)
    h_sample = max(x[1] - x[0], y[1] - y[0])
    h_trace = 3.4 / (plot.BOUNDARY_RESOLUTION - 1)
    assert dist.max() <= h_sample + h_trace


def test_boundary_corners_are_where_two_conditions_vanish(
    paper_robot: Any, lines: list[np.ndarray]
) -> None:
    # the top of the 1.3 m/s region: cables 1 and 2 both at the limit, on x = 1.75
    conds = twist.tfw_conditions(paper_robot, RTS, Box([-LIMIT] * 3, [LIMIT] * 3))
    ends = np.vstack([line[[0, -1]] for line in lines])
    top = ends[np.argmax(ends[:, 1])]
    assert abs(top[0] - 1.75) < 1e-9
    vals = twist.tfw_values(conds, top)
    assert np.sort(np.abs(vals))[:2].max() < 1e-9  # two conditions (up to twins) vanish


def test_masks_drawn_from_conditions_and_checked_against_them(paper_robot: Any) -> None:
    x = np.linspace(0.1, 3.4, 34)
    y = np.linspace(0.1, 2.4, 24)
    P = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    acvs = Box([-LIMIT] * 3, [LIMIT] * 3)
    ws = workspace.twist_feasible_workspace(paper_robot, P, RTS, acvs)
    mask = ws.feasible.reshape(y.size, x.size)
    conds = twist.tfw_conditions(paper_robot, RTS, acvs)
    fig = plot.plot_workspace_masks(x, y, {"k": mask}, conditions={"k": conds},
                                    exit_points=paper_robot.exit_points)
    ax = fig.axes[0]
    drawn = [ln for ln in ax.lines if isinstance(ln, Line2D) and ln.get_linestyle() != "None"]
    assert drawn
    on = np.vstack([ln.get_xydata() for ln in drawn])
    np.testing.assert_allclose(_mrcv_oracle(paper_robot, on), LIMIT, atol=1e-12)
    # conditions of other limits contradict the mask: an error, not a wrong picture
    wrong = twist.tfw_conditions(paper_robot, RTS, Box([-1.2] * 3, [1.2] * 3))
    with pytest.raises(InvalidInputError, match="contradict"):
        plot.plot_workspace_masks(x, y, {"k": mask}, conditions={"k": wrong})
    with pytest.raises(InvalidInputError, match="not one of masks"):
        plot.plot_workspace_masks(x, y, {"k": mask}, conditions={"other": conds})


def test_tfw_boundary_bad_input(paper_robot: Any) -> None:
    conds = twist.tfw_conditions(paper_robot, RTS)
    with pytest.raises(InvalidInputError, match="conditions"):
        plot.tfw_boundary([], *WINDOW)
    with pytest.raises(InvalidInputError, match="increasing"):
        plot.tfw_boundary(conds, [1.0, 0.5], [0.1, 2.0])
    with pytest.raises(InvalidInputError, match="resolution"):
        plot.tfw_boundary(conds, *WINDOW, resolution=3)
    assert plot.closed_form_conditions(load_robot("cogiro"), None, None) is None


def test_planar_result_plot_draws_the_closed_form_boundary(paper_robot: Any) -> None:
    poses = workspace.grid([[0.2, 3.3], [0.2, 2.3]], count=[20, 15])
    ws = workspace.twist_feasible_workspace(paper_robot, poses, RTS)  # 1.3 m/s from the file
    fig = ws.plot(paper_robot)
    lines = [ln.get_xydata() for ln in fig.axes[0].lines if ln.get_xydata().shape[0] > 10
             and ln.get_linestyle() != "None"]
    assert lines, "no boundary polyline"
    np.testing.assert_allclose(_mrcv_oracle(paper_robot, np.vstack(lines)), LIMIT, atol=1e-12)
    # without the robot (no Jacobian) the boundary is the margin's own zero contour
    fig2 = ws.plot()
    assert not [ln for ln in fig2.axes[0].lines if ln.get_xydata().shape[0] > 10]


def test_default_titles_name_the_orientation() -> None:
    robot = load_robot("cogiro")
    assert robot.workspace_bounds is not None
    poses = workspace.grid(robot.workspace_bounds, count=[5, 4, 3])
    rts = Box([-0.5] * 3 + [-0.2] * 3, [0.5] * 3 + [0.2] * 3)
    ws = workspace.twist_feasible_workspace(robot, poses, rts, Box([-1.2] * 8, [1.2] * 8))
    assert plot_spatial.describe_result(ws).endswith("orientation identity")
    from polycdpr.robot.rotations import rotation_from_rpy

    R = rotation_from_rpy(0.1, -0.2, 0.3)
    assert plot_spatial._orientation_text(R.tolist(), {}) == "roll, pitch, yaw 0.1, -0.2, 0.3 rad"


def test_math_text_and_wrapping() -> None:
    assert plot_spatial.math_text("RTS box [-1, 1]^2 x [-0.2, 0.2]^3, ACVS box [0, 1]^4 m/s") \
        == r"RTS box [-1, 1]$^{2}$ $\times$ [-0.2, 0.2]$^{3}$, ACVS box [0, 1]$^{4}$ m/s"
    # a multiplication sign only between intervals
    assert plot_spatial.math_text("a 3 x 4 grid") == "a 3 x 4 grid"
    text = "head\n" + ", ".join([r"RTS $|\dot x|, |\dot y| \leq 1$ m/s", "[-1.38, 1.38]"] * 8)
    wrapped = plot._wrap_title(text, 4.0)
    for line in wrapped.split("\n"):
        assert line.count("$") % 2 == 0, line  # no math span broken across lines
        assert line.count("[") == line.count("]"), line
    assert wrapped.replace("\n", " ").split() == text.replace("\n", " ").split()


def test_compact_png_is_a_palette_image_with_white_kept(tmp_path: Path) -> None:
    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    xs = np.linspace(0, 1, 50)
    ax.contourf(xs, xs, np.add.outer(xs, xs), levels=8)
    full = plot_spatial.save_figure(fig, tmp_path / "full.png", dpi=100)
    small = plot_spatial.save_figure(fig, tmp_path / "small.png", dpi=100, compact=True)
    with Image.open(small) as img, Image.open(full) as ref:
        assert img.mode == "P" and img.size == ref.size
        rgb = np.asarray(img.convert("RGB"), dtype=float)
        ref_rgb = np.asarray(ref.convert("RGB"), dtype=float)
    assert tuple(rgb[1, 1]) == (255.0, 255.0, 255.0)
    # a palette of 256 colours keeps the picture: small mean error per channel
    assert np.abs(rgb - ref_rgb).mean() < 2.0
    assert small.stat().st_size < full.stat().st_size
