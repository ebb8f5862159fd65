"""The interactive HTML view of a spatial workspace (plotly, the 'interactive' extra)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from polycdpr import cli, load_robot, plot_html, plot_spatial, workspace
from polycdpr.errors import InvalidInputError
from polycdpr.sets import Box


def _margin(ws: Any) -> np.ndarray:
    return np.asarray(ws.margin).reshape(ws.grid.shape)


def test_figure_dict_holds_region_frame_exit_points_and_platform(cogiro_tfw: tuple[Any, Any]
                                                                 ) -> None:
    robot, ws = cogiro_tfw
    M = _margin(ws)
    spec = plot_html.figure_dict(ws.grid.axes, M, robot=robot, title="t", units="m/s")
    json.dumps(spec)  # plain data: what plotly writes is exactly this
    by_name = {t["name"]: t for t in spec["data"]}
    region = by_name["feasible region (margin ≥ 0 m/s)"]
    V = np.column_stack([region["x"], region["y"], region["z"]])
    F = np.column_stack([region["i"], region["j"], region["k"]])
    assert F.shape[0] > 100 and F.max() < V.shape[0]
    # each vertex is on the zero level of the interpolated margin, or on a cap on the
    # grid's box (the region is closed there)
    lo = np.array([a[0] for a in ws.grid.axes])
    hi = np.array([a[-1] for a in ws.grid.axes])
    on_box = (np.isclose(V, lo, rtol=0, atol=1e-9) | np.isclose(V, hi, rtol=0, atol=1e-9)
              ).any(axis=1)
    value = RegularGridInterpolator(ws.grid.axes, M)(np.clip(V, lo, hi))
    assert np.abs(value[~on_box]).max() < 1e-12
    assert (value[on_box] >= -1e-12).all()  # caps only where the region meets the box
    ex = by_name["exit points"]
    np.testing.assert_array_equal(np.column_stack([ex["x"], ex["y"], ex["z"]]),
                                  robot.exit_points)
    assert ex["text"][0] == "A1"
    assert "cables" in by_name and any(n.startswith("platform at") for n in by_name)
    assert "feasible at" in spec["layout"]["title"]["text"]
    assert spec["layout"]["scene"]["aspectmode"] == "data"


def test_html_text_turns_math_text_into_html() -> None:
    text = "cogiro\nRTS box [-0.5, 0.5]$^{3}$ $\\times$ [-0.2, 0.2]$^{3}$"
    assert plot_html.html_text(text) == \
        "cogiro<br>RTS box [-0.5, 0.5]<sup>3</sup> × [-0.2, 0.2]<sup>3</sup>"


def test_workspace_html_is_written_by_plotly(cogiro_tfw: tuple[Any, Any], tmp_path: Path) -> None:
    pytest.importorskip("plotly")  # in the 'test' extra: runs in CI
    robot, ws = cogiro_tfw
    fig = ws.plot(robot, save=tmp_path / "ws.html")
    text = (tmp_path / "ws.html").read_text(encoding="utf-8")
    assert text.lstrip().lower().startswith("<!doctype html>") and '"mesh3d"' in text
    assert {t.type for t in fig.data} >= {"mesh3d", "scatter3d"}
    # a file name in the robot's place is the file (no robot drawn)
    fig2 = ws.plot(str(tmp_path / "bare.html"))
    assert (tmp_path / "bare.html").is_file()
    assert "exit points" not in {t.name for t in fig2.data}
    small = plot_spatial.workspace_html(ws, tmp_path / "cdn.html", robot,
                                        include_plotlyjs="cdn")
    assert (tmp_path / "cdn.html").stat().st_size < 1_000_000 < len(text)
    assert small.layout.title.text.startswith("cogiro: twist feasible workspace<br>")


def test_html_view_refuses_what_it_cannot_draw(cogiro_tfw: tuple[Any, Any], tmp_path: Path) -> None:
    robot, ws = cogiro_tfw
    with pytest.raises(InvalidInputError, match="interactive 3-D view"):
        ws.plot(robot, kind="slices", save=tmp_path / "x.html")
    with pytest.raises(InvalidInputError, match=r"\.html"):
        plot_html.write_html({"data": []}, tmp_path / "x.png")
    with pytest.raises(InvalidInputError, match="include_plotlyjs"):
        plot_html.write_html({"data": []}, tmp_path / "x.html", include_plotlyjs="inline")
    planar = load_robot("paper-planar")
    pws = workspace.twist_feasible_workspace(
        planar, workspace.grid([[0.2, 3.3], [0.2, 2.3]], count=[6, 5]), Box([-1, -1], [1, 1]))
    with pytest.raises(InvalidInputError, match="spatial"):
        pws.plot(planar, save=tmp_path / "p.html")


def test_missing_plotly_names_the_extra(monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    # None in sys.modules makes "import plotly" raise ImportError
    for name in [m for m in sys.modules if m == "plotly" or m.startswith("plotly.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.setitem(sys.modules, "plotly.graph_objects", None)
    with pytest.raises(ImportError, match=r"pip install polycdpr\[interactive\]"):
        plot_html.require_plotly()
    # the command line says so before the sweep, and writes nothing
    target = tmp_path / "w.html"
    code = cli.main(["workspace", "cogiro", "--rts", "0.5,0.2", "--limits", "1.2",
                     "--grid", "4x3x3", "--plot", str(target)])
    err = capsys.readouterr()
    assert code == 2 and "polycdpr[interactive]" in err.err
    assert "feasible fraction" not in err.out and not target.exists()


def test_cli_writes_the_html_view(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("plotly")
    target = tmp_path / "w.html"
    assert cli.main(["workspace", "cogiro", "--rts", "0.5,0.2", "--limits", "1.2",
                     "--grid", "8x6x5", "--plot", str(target)]) == 0
    assert f"wrote {target}" in capsys.readouterr().out
    text = target.read_text(encoding="utf-8")
    assert '"mesh3d"' in text and "orientation identity" in text
    assert cli.main(["workspace", "paper-planar", "--rts", "1", "--grid", "6x5",
                     "--plot", str(tmp_path / "p.html")]) == 2
    assert "planar" in capsys.readouterr().err
