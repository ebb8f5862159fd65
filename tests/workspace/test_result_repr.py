"""Results and sets read in a notebook: short reprs (counts and ranges, never the arrays),
``_repr_html_`` tables, and ``WorkspaceResult.to_dataframe`` (pandas optional)."""

from __future__ import annotations

import sys
import types
from typing import Any

import numpy as np
import pytest

from polycdpr import load_robot, twist, workspace, wrench
from polycdpr.feasibility import as_batch
from polycdpr.interval import Interval
from polycdpr.sets import Ball, Box, CartesianProduct

#: a repr is one line a person reads at a glance
SHORT = 300


def _short(obj: Any) -> str:
    text = repr(obj)
    assert len(text) < SHORT and "\n" not in text and "array(" not in text, text
    return text


@pytest.fixture(scope="module")
def big() -> dict[str, Any]:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(0)
    P = rng.uniform([-3.0, -2.0, 1.0], [3.0, 2.0, 3.0], (3000, 3))
    rts = Box([-1.0] * 3 + [-0.2] * 3, [1.0] * 3 + [0.2] * 3)
    T = Box([100.0] * 8, [5000.0] * 8)
    rws = Box([-100.0] * 3 + [-20.0] * 3, [100.0] * 3 + [20.0] * 3)
    g = workspace.grid([[-3.0, 3.0], [-2.0, 2.0], [1.0, 3.0]], [12, 10, 6])
    ws = workspace.sweep(robot, g, [workspace.twist_condition(rts, capacity=True),
                                    workspace.wrench_condition(rws, gravity=True)])
    return {"robot": robot, "P": P, "rts": rts, "T": T, "rws": rws, "g": g, "ws": ws}


def test_reprs_of_large_results_are_short(big: dict[str, Any]) -> None:
    robot, P = big["robot"], big["P"]
    J, W = robot.jacobian(P), robot.wrench_matrix(P)
    acvs = Box([-2.0] * 8, [2.0] * 8)
    b = as_batch(twist.twist_feasible(J, big["rts"], acvs))
    text = _short(b)
    assert f"feasible={int(b.feasible.sum())}/3000" in text and "violations=(3000, 8)" in text
    assert f"margin=[{b.margin.min():.4g}, {b.margin.max():.4g}]" in text
    cond = workspace.twist_condition(big["rts"]).evaluate(robot, P, None)
    assert "metrics={mrcv: (3000, 8)}" in _short(cond)
    fac = wrench.aws_facets(W, big["T"])
    text = _short(fac)
    F = fac.subsets.shape[0]
    assert text.startswith(f"AWSFacets(poses=3000, n=6, subsets={F}, valid=")
    html = fac._repr_html_()
    assert html.startswith("<table>") and "array" not in html and len(html) < 2000
    _short(wrench.wrench_feasible(W, big["rws"], big["T"]))
    ws = big["ws"]
    _short(ws)
    _short(big["g"])
    lazy = workspace.lazy_grid([[-3.0, 3.0], [-2.0, 2.0], [1.0, 3.0]], [300, 200, 100])
    assert "poses=6000000" in _short(lazy)
    cw = workspace.certify(robot, ([-1.0, -1.0, 1.5], [1.0, 1.0, 2.5]),
                           [workspace.twist_condition(big["rts"])], min_width=0.6)
    _short(cw)


def test_a_condition_with_a_wrench_per_pose_has_a_short_repr() -> None:
    rws = Box([-1.0] * 6, [1.0] * 6)
    per_pose = _short(workspace.wrench_condition(rws, external_wrench=np.zeros((3000, 6))))
    assert "external_wrench=per pose (3000, 6)" in per_pose
    one = _short(workspace.wrench_condition(rws, external_wrench=[0.0, 0.0, -9.81, 0, 0, 0]))
    assert "-9.81" in one and "gravity=False" in one


def test_reprs_of_large_sets_are_short() -> None:
    box = Box(-np.arange(1.0, 301.0), np.ones(300))
    assert _short(box) == "Box(ambient_dim=300, lo in [-300, -1], hi in [1, 1])"
    assert repr(Box([-1.0, 0.0], [1.0, 2.0])) == "Box(lo=[-1.0, 0.0], hi=[1.0, 2.0])"
    assert _short(Ball(np.zeros(60), 2.0)) == "Ball(ambient_dim=60, radius=2.0)"
    _short(CartesianProduct(Box(-np.ones(100), np.ones(100)), Ball(np.zeros(50), 1.0)))
    iv = Interval(-np.ones((50, 50)), np.ones((50, 50)))
    assert _short(iv) == "Interval(shape=(50, 50), lo in [-1, -1], hi in [1, 1])"


def test_workspace_result_html_table(big: dict[str, Any]) -> None:
    ws = big["ws"]
    html = ws._repr_html_()
    assert html.startswith("<table>") and html.endswith("</table>")
    assert "array" not in html and len(html) < 3000
    assert f"{int(ws.feasible.sum())} ({100 * ws.fraction:.1f}%)" in html
    assert "cogiro" in html and "12 x 10 x 6 grid" in html
    for name, r in ws.per_condition.items():
        assert f"{name} feasible</th><td style='text-align:left'>{int(r.feasible.sum())}<" in html
    assert "capacity (720,)" in html
    # text from the metadata is escaped, not markup
    import dataclasses

    odd = dataclasses.replace(ws, metadata={"robot": {"name": "<b>x</b>"}})
    assert "&lt;b&gt;x&lt;/b&gt;" in odd._repr_html_()


def test_to_dataframe_without_pandas_names_the_install(monkeypatch: pytest.MonkeyPatch,
                                                       big: dict[str, Any]) -> None:
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas then fails
    with pytest.raises(ImportError, match="pip install pandas"):
        big["ws"].to_dataframe()


class _FakeFrame:
    """The part of pandas.DataFrame that to_dataframe uses: columns from a dict."""

    def __init__(self, data: dict[str, Any]) -> None:
        self.data = data
        self.attrs: dict[str, Any] = {}


def test_to_dataframe_columns(monkeypatch: pytest.MonkeyPatch, big: dict[str, Any]) -> None:
    # pandas is no dependency (and not installed here): a stand-in module takes its place
    monkeypatch.setitem(sys.modules, "pandas", types.SimpleNamespace(DataFrame=_FakeFrame))
    ws = big["ws"]
    df = ws.to_dataframe()
    cols = df.data
    N = len(ws)
    assert list(cols)[:5] == ["x", "y", "z", "feasible", "margin"]
    assert all(np.shape(v) == (N,) for v in cols.values())
    np.testing.assert_array_equal(np.column_stack([cols["x"], cols["y"], cols["z"]]),
                                  ws.positions)
    np.testing.assert_array_equal(cols["feasible"], ws.feasible)
    np.testing.assert_array_equal(cols["twist_feasible"], ws.per_condition["twist"].feasible)
    np.testing.assert_array_equal(cols["wrench_margin"], ws.per_condition["wrench"].margin)
    assert cols["twist_feasible"].dtype == bool
    np.testing.assert_array_equal(cols["component"], ws.labels())
    np.testing.assert_array_equal(cols["capacity"], ws.metrics["capacity"])
    # the MRCV of cable k is column mrcv_k, counted from 1
    for k in range(8):
        np.testing.assert_array_equal(cols[f"mrcv_{k + 1}"], ws.mrcv[:, k])
    assert "mrcv_0" not in cols and "mrcv_9" not in cols
    assert df.attrs["metadata"]["robot"]["name"] == "cogiro"
    # an orientation: one column for an angle, nine for a rotation matrix
    planar = load_robot("kntu-planar")
    assert planar.workspace_bounds is not None
    wp = workspace.twist_feasible_workspace(
        planar, workspace.grid(planar.workspace_bounds, [4, 3], orientation=0.2),
        Box([-0.5, -0.5, -0.3], [0.5, 0.5, 0.3]))
    assert np.all(wp.to_dataframe().data["orientation"] == 0.2)
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    ws3 = workspace.twist_feasible_workspace(
        big["robot"], (big["P"][:5], R), big["rts"])
    c3 = ws3.to_dataframe().data
    assert "component" not in c3  # no grid
    np.testing.assert_array_equal(np.column_stack([c3[f"orientation_{k + 1}"]
                                                   for k in range(9)]),
                                  np.tile(R.reshape(1, 9), (5, 1)))


def test_violation_text_counts_from_one() -> None:
    robot = load_robot("paper-planar")
    J = robot.jacobian([1.75, 2.0])
    res = twist.twist_feasible(J, Box([-1.0, -1.0], [1.0, 1.0]), Box([-1.3] * 3, [1.3] * 3))
    assert res.violations
    for v in res.violations:
        assert str(v).startswith(f"cable {v.constraint + 1} {v.limit} limit broken by "
                                 f"required point {v.point_index + 1} ")
    W = robot.wrench_matrix([1.75, 2.0])
    bad = wrench.wrench_feasible(W, Box([-500.0, -500.0], [500.0, 500.0]),
                                 Box([0.0] * 3, [100.0] * 3))
    assert isinstance(bad.violations, tuple)
    facets = [v for v in bad.violations if v.limit == "facet"]
    assert facets and all(str(v).startswith(f"facet {v.constraint + 1} broken")
                          for v in facets)


def test_sizing_results_have_short_reprs(big: dict[str, Any]) -> None:
    from polycdpr import sizing

    req = sizing.winch_requirements(big["robot"], big["P"][:400], rts=big["rts"],
                                    rws=Box([-10.0] * 6, [10.0] * 6))
    text = _short(req)
    assert "poses=400" in text and f"tension_limit={req.tension_limit:.6g} N" in text
    planar = load_robot("paper-planar")
    peak = sizing.certified_peak_speed(planar, ([1.0, 0.5], [2.5, 2.0]),
                                       Box([-1.0, -1.0], [1.0, 1.0]))
    assert f"max bound={float(peak.bound.max()):.6g} m/s" in _short(peak)
