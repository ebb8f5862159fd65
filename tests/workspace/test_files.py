"""Tests of WorkspaceResult.save / load (.npz and .csv with their metadata) and of the
short repr of a result."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import polycdpr
from polycdpr import workspace
from polycdpr.errors import InvalidInputError
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets import Box, HPolytope, Zonotope

RTS3 = Box([-0.5, -0.5, -1.5], [0.5, 0.5, 1.5])
RTS_FAST = Box([-0.6, -0.6, -1.8], [0.6, 0.6, 1.8])  # infeasible at some poses of kntu
RWS3 = Box([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5])

def _bounds(robot: CableRobot) -> np.ndarray:
    """The robot's workspace bounds (the bundled planar robots have them)."""
    assert robot.workspace_bounds is not None
    return np.asarray(robot.workspace_bounds)



def _same(a: workspace.WorkspaceResult, b: workspace.WorkspaceResult, violations: bool) -> None:
    """Every field of ``b`` equal to ``a``'s, bit for bit."""
    np.testing.assert_array_equal(a.feasible, b.feasible)
    assert b.feasible.dtype == np.bool_
    np.testing.assert_array_equal(a.margin, b.margin)
    assert a.positions is not None and b.positions is not None
    np.testing.assert_array_equal(a.positions, b.positions)
    assert set(a.metrics) == set(b.metrics)
    for key in a.metrics:
        np.testing.assert_array_equal(a.metrics[key], b.metrics[key])
    assert (a.kind, a.method, a.units) == (b.kind, b.method, b.units)
    assert b.metadata == json.loads(json.dumps(a.metadata))
    assert list(a.per_condition) == list(b.per_condition)
    for name, r in a.per_condition.items():
        np.testing.assert_array_equal(r.feasible, b.per_condition[name].feasible)
        np.testing.assert_array_equal(r.margin, b.per_condition[name].margin)
        assert r.method == b.per_condition[name].method
        if violations:
            assert r.violations is not None
            np.testing.assert_array_equal(r.violations, b.per_condition[name].violations)
    if violations and a.violations is not None:
        np.testing.assert_array_equal(a.violations, b.violations)
    if a.orientation is None:
        assert b.orientation is None
    else:
        np.testing.assert_array_equal(np.asarray(a.orientation), np.asarray(b.orientation))
    if a.grid is None:
        assert b.grid is None
    else:
        assert b.grid is not None and b.grid.shape == a.grid.shape
        for x, y in zip(a.grid.axes, b.grid.axes, strict=True):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(a.labels(), b.labels())
        assert [c.tolist() for c in a.components()] == [c.tolist() for c in b.components()]


def _results() -> dict[str, workspace.WorkspaceResult]:
    kntu = load_robot("kntu-planar")
    g = workspace.grid(_bounds(kntu), [9, 7])
    cog = load_robot("cogiro")
    P = np.array([[0.0, 0.0, 2.0], [1.0, -1.0, 2.5], [2.0, 1.0, 3.0]])
    R = Rotation.from_euler("xyz", [[0, 0, 0], [0.3, 0, 0], [0, -0.4, 0.2]]).as_matrix()
    zono = Zonotope([0.0, 0.0, 0.0], [[0.3, 0.1], [0.0, 0.3], [0.2, 1.0]])
    acvs = HPolytope(np.vstack([np.eye(4), -np.eye(4), np.ones((1, 4))]),
                     np.concatenate([np.ones(8), [1.5]]))
    return {
        "twist_grid": workspace.twist_feasible_workspace(kntu, g, RTS_FAST),
        "combined": workspace.feasible_workspace(kntu, g, RTS3, RWS3, gravity=True),
        "orientation_axis": workspace.sweep(
            kntu, workspace.grid(_bounds(kntu), [4, 3],
                                 orientations=np.linspace(-0.2, 0.2, 3)),
            workspace.twist_condition(zono, acvs)),
        "constant_angle": workspace.sweep(
            kntu, workspace.grid(_bounds(kntu), [4, 3], orientation=0.15),
            workspace.wrench_condition(RWS3, external_wrench=[0.0, -20.0, 0.0])),
        "spatial_per_pose": workspace.sweep(
            cog, (P, R), workspace.twist_condition(Box(np.full(6, -0.2), np.full(6, 0.2)))),
        "no_grid": workspace.twist_feasible_workspace(kntu, g.positions[:10], RTS3),
        "empty": workspace.twist_feasible_workspace(kntu, np.zeros((0, 2)), RTS3),
    }


RESULTS = _results()


@pytest.mark.parametrize("suffix", [".npz", ".csv", ".NPZ"])
@pytest.mark.parametrize("name", sorted(RESULTS))
def test_save_and_load_round_trip(tmp_path: Path, name: str, suffix: str) -> None:
    ws = RESULTS[name]
    path = tmp_path / f"result{suffix}"
    assert ws.save(path) == path and path.is_file()
    assert not Path(str(path) + ".npz").exists()
    back = workspace.WorkspaceResult.load(path)
    _same(ws, back, violations=suffix.lower() == ".npz")


def test_the_file_says_what_was_computed(tmp_path: Path) -> None:
    ws = RESULTS["combined"]
    meta = workspace.WorkspaceResult.load(ws.save(tmp_path / "a.npz")).metadata
    assert meta["polycdpr_version"] == polycdpr.__version__
    robot = meta["robot"]
    assert robot["name"] == "kntu-planar" and "CASPR" in robot["source"]
    assert robot["tension_limits"] == np.asarray(load_robot("kntu-planar").tension_limits).tolist()
    tw, wr = meta["conditions"]
    assert tw["method"] == "cable-space" and tw["rts"]["lo"] == RTS3.lo.tolist()
    assert tw["acvs_from"] == "robot.velocity_limits"
    assert wr["method"] == "wrench-space" and wr["gravity"] is True and wr["mass"] == 5.0
    assert wr["rws"]["hi"] == [5.0, 5.0, 0.5] and wr["tensions_from"] == "robot.tension_limits"
    ori = RESULTS["orientation_axis"].metadata
    assert ori["conditions"][0]["rts"]["generators"] == [[0.3, 0.1], [0.0, 0.3], [0.2, 1.0]]
    assert ori["conditions"][0]["acvs"]["b"][-1] == 1.5
    assert RESULTS["constant_angle"].metadata["orientation"] == 0.15
    assert ori["orientation"] == {"axis": [-0.2, 0.0, 0.2]}
    assert RESULTS["spatial_per_pose"].metadata["orientation"] == "one per pose, shape [3, 3, 3]"
    # the csv's header is plain text a person reads
    text = RESULTS["combined"].save(tmp_path / "a.csv").read_text().splitlines()
    assert text[0].split(",")[:5] == ["x", "y", "feasible", "margin", "component"]
    assert text[1] == '# format: "polycdpr-workspace-result/1"'
    assert any(line.startswith("# metadata: ") and "kntu-planar" in line for line in text)
    rec = np.genfromtxt(tmp_path / "a.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(rec["margin"], ws.margin)


def test_load_refuses_what_is_not_a_result(tmp_path: Path) -> None:
    np.savez(tmp_path / "other.npz", feasible=np.ones(3, dtype=bool))
    with pytest.raises(InvalidInputError, match="not a polycdpr workspace result"):
        workspace.WorkspaceResult.load(tmp_path / "other.npz")
    (tmp_path / "other.csv").write_text("x,y\n1,2\n")
    with pytest.raises(InvalidInputError, match="not a polycdpr workspace result"):
        workspace.WorkspaceResult.load(tmp_path / "other.csv")
    with pytest.raises(InvalidInputError, match="no such file"):
        workspace.WorkspaceResult.load(tmp_path / "missing.npz")
    with pytest.raises(InvalidInputError, match=r"\.npz or \.csv"):
        RESULTS["twist_grid"].save(tmp_path / "a.txt")
    bad = RESULTS["twist_grid"].save(tmp_path / "cut.csv").read_text().splitlines()
    (tmp_path / "cut.csv").write_text("\n".join([*bad[:-1], "1,2"]) + "\n")
    with pytest.raises(InvalidInputError, match=r"cut\.csv"):
        workspace.WorkspaceResult.load(tmp_path / "cut.csv")


def test_repr_is_short_and_str_counts_cables_from_one() -> None:
    for ws in RESULTS.values():
        text = repr(ws)
        assert "\n" not in text and len(text) < 250 and "array" not in text
        assert f"/{len(ws)} " in text
    ws = RESULTS["twist_grid"]
    assert repr(ws).startswith("WorkspaceResult(kind='twist', grid=(9, 7), feasible=")
    assert f"margin=[{ws.margin.min():.4g}, {ws.margin.max():.4g}] m/s" in repr(ws)
    s = str(ws)
    assert f"feasible: {int(ws.feasible.sum())} of {len(ws)}" in s
    assert ws.violations is not None
    counts = ws.violations.sum(axis=0)
    assert counts.any()
    assert f"cable {int(np.argmax(counts)) + 1} ({int(counts.max())} poses)" in s
    assert s.splitlines()[-1].startswith("max MRCV: cable 1: ")
    wr = RESULTS["combined"].per_condition["wrench"].violations
    assert wr is not None  # facets numbered from 1, as cables: column i is facet i + 1
    assert f"facet {int(np.argmax(wr.sum(axis=0))) + 1} (" in str(RESULTS["combined"])
