"""Workspace pictures: files written and non-trivial, boundaries where the margin vanishes."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import matplotlib.image
import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from polycdpr import Box, load_robot, plot_spatial, workspace
from polycdpr.errors import InvalidInputError

#: variance of the RGB values (0..1) of a PNG read back; a blank (white) image has 0
#: and a single line on white about 1e-3
MIN_VARIANCE = 5e-3
#: a drawn figure at the default size is tens of kB even at 60 dpi; a blank one about 2 kB
MIN_BYTES = 8_000

# non-uniform axes: a vertex mapped from index space to coordinates with the wrong
# spacing would be off the zero level set
AXES = [np.linspace(-1.0, 1.0, 9), -1.0 + 2.0 * np.linspace(0.0, 1.0, 8) ** 1.5,
        np.linspace(-0.8, 1.2, 7)]
MESH = np.meshgrid(*AXES, indexing="ij")
#: margin of a ball of radius 0.7 (positive inside); it crosses the grid's top z = 1.2
BALL = 0.7 - np.sqrt(MESH[0] ** 2 + MESH[1] ** 2 + (MESH[2] - 0.6) ** 2)


def png_variance(path: Path) -> float:
    img = matplotlib.image.imread(str(path))
    return float(np.asarray(img)[..., :3].var())


def assert_png(path: Path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > MIN_BYTES
    assert png_variance(path) > MIN_VARIANCE


@pytest.fixture(scope="module")
def planar() -> tuple[Any, Any]:
    robot = load_robot("paper-planar")
    poses = workspace.grid([[0.2, 3.3], [0.1, 2.3]], count=[14, 10])
    ws = workspace.twist_feasible_workspace(robot, poses, Box([-1, -1], [1, 1]),
                                            Box([-1.3] * 3, [1.3] * 3))
    assert 0.0 < ws.fraction < 1.0
    return robot, ws


def test_isosurface_vertices_lie_on_the_zero_level_of_the_interpolated_margin() -> None:
    V, F = plot_spatial.isosurface(AXES, BALL)
    assert V.shape[0] > 50 and F.shape[1] == 3 and F.max() < V.shape[0]
    # marching cubes puts each vertex on a grid edge where the linear interpolation
    # is 0; trilinear interpolation agrees with it on the edges: 0 up to rounding
    value = RegularGridInterpolator(AXES, BALL)(V)
    np.testing.assert_allclose(value, 0.0, atol=1e-12)
    # and the vertices are near the true sphere (to the grid's resolution)
    r = np.linalg.norm(V - [0.0, 0.0, 0.6], axis=1)
    assert np.abs(r - 0.7).max() < 0.1


def test_closed_isosurface_is_watertight_and_capped_on_the_grid_box() -> None:
    V, F = plot_spatial.isosurface(AXES, BALL, closed=True)
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)  # every edge between two triangles: a closed surface
    lo, hi = np.array([a[0] for a in AXES]), np.array([a[-1] for a in AXES])
    assert np.all(V >= lo) and np.all(V <= hi)
    on_box = np.any(np.isclose(V, lo, atol=1e-12) | np.isclose(V, hi, atol=1e-12), axis=1)
    assert on_box.any()  # the ball is cut by z = 1.2: a cap
    value = RegularGridInterpolator(AXES, BALL)(V[~on_box])
    np.testing.assert_allclose(value, 0.0, atol=1e-12)


def test_isosurface_of_a_field_that_does_not_cross_the_level() -> None:
    V, F = plot_spatial.isosurface(AXES, BALL + 5.0)
    assert V.shape == (0, 3) and F.shape == (0, 3)
    # closed, a region that fills the grid is the grid's box
    V, F = plot_spatial.isosurface(AXES, BALL + 5.0, closed=True)
    assert F.shape[0] >= 12
    lo, hi = np.array([a[0] for a in AXES]), np.array([a[-1] for a in AXES])
    on_box = np.any(np.isclose(V, lo, atol=1e-12) | np.isclose(V, hi, atol=1e-12), axis=1)
    assert np.all(on_box)
    np.testing.assert_allclose(V.min(axis=0), lo, atol=1e-12)
    np.testing.assert_allclose(V.max(axis=0), hi, atol=1e-12)


def test_slice_boundary_is_the_zero_contour_between_grid_poses() -> None:
    fig = plot_spatial.plot_slices(AXES, BALL, slices=[3], units="m/s", title="ball")
    ax = fig.axes[0]
    zero = [c for c in ax.collections if list(getattr(c, "levels", [])) == [0.0]]
    assert len(zero) == 1
    pts = np.vstack([p.vertices for p in zero[0].get_paths()])
    field = RegularGridInterpolator(AXES[:2], BALL[:, :, 3])(pts)
    np.testing.assert_allclose(field, 0.0, atol=1e-12)
    # sub-cell: the boundary passes between grid poses, not along cell edges
    on_grid_x = np.isclose(pts[:, 0][:, None], AXES[0][None]).any(axis=1)
    on_grid_y = np.isclose(pts[:, 1][:, None], AXES[1][None]).any(axis=1)
    assert not np.all(on_grid_x & on_grid_y)


def test_slices_share_one_colour_bar_and_name_their_slice(tmp_path: Path) -> None:
    fig = plot_spatial.plot_slices(AXES, BALL, slices=4, robot=np.eye(3) * 1.5,
                                   units="m/s", title="RTS and ACVS")
    bars = [a for a in fig.axes if a.get_label() == "<colorbar>"]
    panels = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(bars) == 1 and len(panels) == 4
    assert "m/s" in bars[0].get_ylabel()
    assert all(p.get_title().startswith("$z = ") for p in panels)
    ticks = bars[0].get_yticks()
    np.testing.assert_allclose(ticks, np.round(ticks, 2))  # round values
    path = plot_spatial.save_figure(fig, tmp_path / "s.png")
    assert_png(path)
    fig = plot_spatial.plot_slices(AXES, BALL, axis=0, slices=2)
    assert fig.axes[0].get_title().startswith("$x = ") and fig.axes[0].get_xlabel() == "y (m)"


@pytest.mark.parametrize("suffix, head", [(".png", b"\x89PNG"), (".pdf", b"%PDF"),
                                          (".svg", b"<?xml")])
def test_workspace_pictures_are_written_by_suffix(tmp_path: Path, cogiro_tfw: tuple[Any, Any],
                                                 suffix: str, head: bytes) -> None:
    robot, ws = cogiro_tfw
    path = tmp_path / f"w{suffix}"
    plot_spatial.plot_workspace(ws, robot, slices=2, save=path, dpi=60)
    assert path.read_bytes()[:len(head)] == head
    assert path.stat().st_size > MIN_BYTES
    if suffix == ".svg":
        assert "<svg" in path.read_text(encoding="utf-8")[:2000]


def test_spatial_views(tmp_path: Path, cogiro_tfw: tuple[Any, Any]) -> None:
    robot, ws = cogiro_tfw
    fig = plot_spatial.plot_workspace(ws, robot, save=tmp_path / "s.png", title="t", dpi=60)
    assert len([a for a in fig.axes if a.get_label() != "<colorbar>"]) == 6
    assert_png(tmp_path / "s.png")
    fig = plot_spatial.plot_workspace(ws, robot, "3d", save=tmp_path / "3d.png", dpi=60)
    (ax,) = fig.axes
    assert ax.name == "3d"
    # the surface, the platform; exit points in the legend
    assert len(ax.collections) >= 3
    assert "exit points" in [t.get_text() for t in fig.legends[0].get_texts()]
    assert_png(tmp_path / "3d.png")


def test_orientation_axis_is_the_worst_orientation(cogiro_tfw: tuple[Any, Any]) -> None:
    robot, _ = cogiro_tfw
    from scipy.spatial.transform import Rotation

    rots = Rotation.from_euler("z", [[0.0], [0.3]]).as_matrix()
    poses = workspace.grid(robot.workspace_bounds, count=[5, 4, 3], orientations=rots)
    rts = Box([-0.5] * 3 + [-0.2] * 3, [0.5] * 3 + [0.2] * 3)
    ws = workspace.twist_feasible_workspace(robot, poses, rts, Box([-1.2] * 8, [1.2] * 8))
    fig = plot_spatial.plot_workspace(ws, robot, slices=[1])
    zero_or_fill = fig.axes[0].collections[0]
    worst = ws.margin.reshape(poses.shape).min(axis=3)
    assert zero_or_fill.norm.vmin == pytest.approx(worst.min())


def test_planar_map(tmp_path: Path, planar: tuple[Any, Any]) -> None:
    robot, ws = planar
    fig = plot_spatial.plot_workspace(ws, robot, save=tmp_path / "m.png")
    assert len(fig.axes) == 2
    assert_png(tmp_path / "m.png")


def test_bad_input(planar: tuple[Any, Any], cogiro_tfw: tuple[Any, Any], tmp_path: Path) -> None:
    robot, ws = planar
    with pytest.raises(InvalidInputError, match=r"kind='3d'.*planar"):
        plot_spatial.plot_workspace(ws, robot, "3d")
    with pytest.raises(InvalidInputError, match=r"kind='slices'.*planar"):
        plot_spatial.plot_workspace(ws, robot, "slices")
    with pytest.raises(InvalidInputError, match="kind must be"):
        plot_spatial.plot_workspace(ws, robot, "voxels")
    with pytest.raises(InvalidInputError, match="kind='map'"):
        plot_spatial.plot_workspace(cogiro_tfw[1], cogiro_tfw[0], "map")
    with pytest.raises(InvalidInputError, match="ws must come from a sweep over a grid"):
        plot_spatial.plot_workspace(SimpleNamespace(grid=None, margin=np.zeros(3)))
    fake = SimpleNamespace(grid=ws.grid, margin=np.zeros(5))
    with pytest.raises(InvalidInputError, match=r"ws\.margin"):
        plot_spatial.plot_workspace(fake)
    with pytest.raises(InvalidInputError, match="path must end in"):
        plot_spatial.plot_workspace(ws, robot, save=tmp_path / "m.jpg")
    with pytest.raises(InvalidInputError, match="margin must have shape"):
        plot_spatial.plot_slices(AXES, BALL[:, :, :-1])
    with pytest.raises(InvalidInputError, match="values must have shape"):
        plot_spatial.isosurface(AXES, BALL.T)
    with pytest.raises(InvalidInputError, match="axes must hold 3"):
        plot_spatial.plot_isosurface(AXES[:2], BALL[:, :, 0])
    with pytest.raises(InvalidInputError, match=r"axes\[1\]"):
        plot_spatial.plot_slices([AXES[0], AXES[1][::-1], AXES[2]], BALL)
    with pytest.raises(InvalidInputError, match="margin"):
        plot_spatial.plot_slices(AXES, np.where(BALL > 0, np.nan, BALL))
    with pytest.raises(InvalidInputError, match="axis must be"):
        plot_spatial.plot_slices(AXES, BALL, axis=3)
    with pytest.raises(InvalidInputError, match="slices must"):
        plot_spatial.plot_slices(AXES, BALL, slices=99)
    with pytest.raises(InvalidInputError, match="slices must"):
        plot_spatial.plot_slices(AXES, BALL, slices=[0, 7])
    with pytest.raises(InvalidInputError, match="exit_points"):
        plot_spatial.plot_slices(AXES, BALL, robot=np.zeros((4, 2)))
    with pytest.raises(InvalidInputError, match="position"):
        plot_spatial.plot_isosurface(AXES, BALL, robot=cogiro_tfw[0], position=[0.0, 1.0])
    with pytest.raises(InvalidInputError, match="dpi"):
        plot_spatial.save_figure(plot_spatial.plot_margin_map(AXES[0], AXES[1], BALL[:, :, 3]),
                                 tmp_path / "a.png", dpi=0)


def test_cli_writes_spatial_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    from polycdpr import cli

    base = ["workspace", "cogiro", "--rts", "0.5,0.2", "--limits", "1.2", "--grid", "6x5x4"]
    assert cli.main([*base, "--plot", str(tmp_path / "s.svg")]) == 0
    assert cli.main([*base, "--plot", str(tmp_path / "v.png"), "--plot-3d"]) == 0
    planar = ["workspace", "paper-planar", "--rts", "1", "--limits", "1.3", "--grid", "8x6"]
    assert cli.main([*planar, "--plot", str(tmp_path / "m.pdf")]) == 0
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 's.svg'}" in out
    assert (tmp_path / "s.svg").read_bytes()[:5] == b"<?xml"
    assert_png(tmp_path / "v.png")
    assert (tmp_path / "m.pdf").read_bytes()[:4] == b"%PDF"
    assert cli.main([*base, "--plot", str(tmp_path / "s.jpg")]) != 0
    assert cli.main([*base, "--plot-3d"]) != 0
    err = capsys.readouterr().err
    assert ".png, .pdf, .svg" in err and "--plot-3d" in err


def test_default_title_names_the_sets_from_the_metadata(cogiro_tfw: tuple[Any, Any]) -> None:
    ws = cogiro_tfw[1]
    meta = {"robot": {"name": "cogiro"}, "orientation": "roll, pitch, yaw 0, 0, 0.1 rad",
            "conditions": [{"kind": "twist",
                            "rts": {"type": "Box", "lo": [-0.5] * 3 + [-0.2] * 3,
                                    "hi": [0.5] * 3 + [0.2] * 3},
                            "acvs": "box [-1.2, 1.2]^8"}]}
    fake = SimpleNamespace(grid=ws.grid, margin=ws.margin, units="m/s", kind="twist",
                           metadata=meta)
    fig = plot_spatial.plot_workspace(fake, slices=1)
    title = fig.get_suptitle()
    assert title.startswith("cogiro: twist feasible workspace\n"), title
    flat = " ".join(title.split())  # wrapped to the figure's width
    assert (r"RTS box [-0.5, 0.5]$^{3}$ $\times$ [-0.2, 0.2]$^{3}$, ACVS box [-1.2, 1.2]^8"
            in flat)
    assert "orientation roll, pitch, yaw 0, 0, 0.1 rad" in flat


def test_workspace_result_plot_picks_the_view(tmp_path: Path) -> None:
    from polycdpr import load_robot, workspace
    from polycdpr.sets import Box

    planar = load_robot("paper-planar")
    ws = workspace.twist_feasible_workspace(
        planar, workspace.grid([[0.1, 3.4], [0.1, 2.4]], [12, 9]), Box([-1, -1], [1, 1]),
        Box([-1.3] * 3, [1.3] * 3))
    fig = ws.plot(planar, save=tmp_path / "map.png")
    assert len(fig.axes) >= 1 and (tmp_path / "map.png").stat().st_size > 5000
    with pytest.raises(InvalidInputError, match="kind"):
        ws.plot(planar, kind="3d")
