"""Tests of workspace.sweep over conditions: the conditions' verdicts against the
feasibility functions pose by pose, user-defined conditions, progress, errors."""

from __future__ import annotations

import doctest
import importlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from polycdpr import twist, workspace, wrench
from polycdpr.errors import InvalidInputError, ZeroLengthCableError
from polycdpr.feasibility import BatchFeasibility
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets import Box, HPolytope

RTS3 = Box([-0.5, -0.5, -1.5], [0.5, 0.5, 1.5])
RTS_FAST = Box([-0.6, -0.6, -1.8], [0.6, 0.6, 1.8])
RWS3 = Box([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5])

def _bounds(robot: CableRobot) -> np.ndarray:
    """The robot's workspace bounds (the bundled planar robots have them)."""
    assert robot.workspace_bounds is not None
    return np.asarray(robot.workspace_bounds)



@pytest.fixture(scope="module")
def kntu() -> CableRobot:
    return load_robot("kntu-planar")


@pytest.fixture(scope="module")
def kgrid(kntu: CableRobot) -> workspace.PoseGrid:
    return workspace.grid(_bounds(kntu), [12, 10])


def _limits(robot: CableRobot, attr: str) -> Box:
    lim = getattr(robot, attr)
    return Box(lim[:, 0], lim[:, 1])


def test_one_twist_condition_is_twist_feasibility_at_every_pose(
    kntu: CableRobot, kgrid: workspace.PoseGrid
) -> None:
    ws = workspace.sweep(kntu, kgrid, workspace.twist_condition(RTS_FAST), chunk_size=17)
    J = kntu.jacobian(kgrid.positions)
    ref = twist.twist_feasible(J, RTS_FAST, _limits(kntu, "velocity_limits"))
    assert 0.0 < ws.fraction < 1.0
    np.testing.assert_array_equal(ws.feasible, ref.feasible)
    np.testing.assert_array_equal(ws.margin, ref.margin)
    np.testing.assert_array_equal(ws.mrcv, twist.max_required_cable_velocity(J, RTS_FAST))
    assert ws.kind == "twist" and ws.units == "m/s" and ws.method == "cable-space"
    assert ws.violations is not None and ws.violations.shape == (len(kgrid), kntu.m)
    assert list(ws.per_condition) == ["twist"]
    classic = workspace.twist_feasible_workspace(kntu, kgrid, RTS_FAST)
    np.testing.assert_array_equal(classic.margin, ws.margin)
    lean = workspace.sweep(kntu, kgrid, workspace.twist_condition(RTS_FAST, mrcv=False))
    np.testing.assert_array_equal(lean.margin, ws.margin)
    assert "mrcv" not in lean.metrics


def test_two_conditions_intersect_and_keep_each_verdict(
    kntu: CableRobot, kgrid: workspace.PoseGrid
) -> None:
    tc = workspace.twist_condition(RTS3, method="twist-space")
    wc = workspace.wrench_condition(RWS3, gravity=True)
    ws = workspace.sweep(kntu, kgrid, [tc, wc], chunk_size=25)
    J = kntu.jacobian(kgrid.positions)
    W = kntu.wrench_matrix(kgrid.positions)
    rt = twist.twist_feasible(J, RTS3, _limits(kntu, "velocity_limits"), method="twist-space")
    rw = wrench.wrench_feasible(W, RWS3, _limits(kntu, "tension_limits"),
                                external_wrench=kntu.gravity_wrench(kgrid.positions))
    assert isinstance(rt, BatchFeasibility) and isinstance(rw, BatchFeasibility)
    np.testing.assert_array_equal(ws.per_condition["twist"].feasible, rt.feasible)
    np.testing.assert_array_equal(ws.per_condition["wrench"].feasible, rw.feasible)
    np.testing.assert_allclose(ws.per_condition["wrench"].margin, rw.margin, rtol=1e-12)
    np.testing.assert_array_equal(ws.feasible, rt.feasible & rw.feasible)
    # each condition bites somewhere, so the intersection is a real test
    assert (rt.feasible != rw.feasible).any()
    # the dimensionless margin: each margin over the largest limit of its condition
    v_max = np.abs(_limits(kntu, "velocity_limits").hi).max()
    t_max = np.abs(_limits(kntu, "tension_limits").hi).max()
    np.testing.assert_allclose(ws.margin, np.minimum(rt.margin / v_max, rw.margin / t_max),
                               rtol=1e-12)
    assert ws.kind == "twist+wrench" and ws.method == "twist-space+wrench-space"
    assert set(ws.metrics) == {"twist_margin", "wrench_margin", "twist_feasible",
                               "wrench_feasible", "mrcv"}
    classic = workspace.feasible_workspace(kntu, kgrid, RTS3, RWS3, gravity=True,
                                           twist_method="twist-space")
    np.testing.assert_array_equal(classic.feasible, ws.feasible)
    np.testing.assert_array_equal(classic.margin, ws.margin)


def test_two_conditions_of_one_kind_get_distinct_names(
    kntu: CableRobot, kgrid: workspace.PoseGrid
) -> None:
    slow = workspace.twist_condition(RTS3)
    fast = workspace.twist_condition(Box(2 * RTS3.lo, 2 * RTS3.hi))
    ws = workspace.sweep(kntu, kgrid, [slow, fast])
    assert list(ws.per_condition) == ["twist", "twist_2"]
    assert "mrcv" in ws.metrics and "twist_2_mrcv" in ws.metrics
    np.testing.assert_allclose(ws.metrics["twist_2_mrcv"], 2 * ws.metrics["mrcv"], rtol=1e-12)
    # the faster motion is feasible on a subset of the poses of the slower one
    assert not (ws.per_condition["twist_2"].feasible & ~ws.per_condition["twist"].feasible).any()


@dataclass(frozen=True)
class CableLength:
    """A user condition: every cable no longer than ``max_length`` (an independent
    oracle is the distance between attachment and exit points)."""

    max_length: float
    name: str = "length"
    units: str = "m"
    method: str = "distance"
    metric_names: tuple[str, ...] = ("lengths",)
    constraint: str = "cable"

    def evaluate(self, robot: Any, positions: np.ndarray, orientation: Any) -> BatchFeasibility:
        lengths = robot.cable_lengths(positions, orientation)
        slack = self.max_length - lengths
        return workspace.ConditionResult(slack.min(axis=1) >= 0, slack.min(axis=1), slack < 0,
                                         self.method, metrics={"lengths": lengths})

    def margin_scale(self, robot: Any) -> float:
        return self.max_length

    def describe(self, robot: Any) -> dict[str, Any]:
        return {"name": self.name, "max_length": self.max_length}


def test_a_user_condition_joins_the_sweep(kntu: CableRobot, kgrid: workspace.PoseGrid) -> None:
    cond = CableLength(1.6)
    assert isinstance(cond, workspace.Condition)
    ws = workspace.sweep(kntu, kgrid, [cond, workspace.twist_condition(RTS3)], chunk_size=7)
    d = np.linalg.norm(kntu.exit_points[None] - kgrid.positions[:, None], axis=2)
    # the platform's attachment points are not at its origin: lengths differ from d
    lengths = ws.metrics["lengths"]
    assert lengths.shape == (len(kgrid), kntu.m)
    assert np.abs(lengths - d).max() < np.abs(kntu.attachment_points).sum()
    np.testing.assert_array_equal(ws.per_condition["length"].feasible,
                                  (lengths <= 1.6).all(axis=1))
    assert 0 < ws.per_condition["length"].feasible.sum() < len(kgrid)
    assert ws.metadata["conditions"][0] == {"name": "length", "max_length": 1.6,
                                            "constraint": "cable"}
    s = str(ws)
    assert "length: most often broken cable " in s  # 1-based cable numbers
    broken = ws.per_condition["length"].violations
    assert broken is not None
    worst = int(np.argmax(broken.sum(axis=0)))
    assert f"cable {worst + 1} (" in s


def test_sweep_orientation_and_per_pose_orientations() -> None:
    cog = load_robot("cogiro")
    P = np.array([[0.0, 0.0, 2.0], [1.0, -1.0, 2.5], [2.0, 1.0, 3.0]])
    R = Rotation.from_euler("xyz", [[0, 0, 0], [0.3, 0, 0], [0, -0.4, 0.2]]).as_matrix()
    rts = Box(np.full(6, -0.2), np.full(6, 0.2))
    tc = workspace.twist_condition(rts)
    a = workspace.sweep(cog, P, tc, orientation=R)
    b = workspace.sweep(cog, (P, R), tc)
    ref = twist.twist_feasible(cog.jacobian(P, R), rts, _limits(cog, "velocity_limits"))
    np.testing.assert_array_equal(a.margin, ref.margin)
    np.testing.assert_array_equal(b.margin, ref.margin)
    one = workspace.sweep(cog, P, tc, orientation=R[1])
    np.testing.assert_array_equal(
        one.margin,
        twist.twist_feasible(cog.jacobian(P, R[1]), rts, _limits(cog, "velocity_limits")).margin)
    with pytest.raises(InvalidInputError, match="give it once"):
        workspace.sweep(cog, (P, R), tc, orientation=R)


def test_per_pose_external_wrench_follows_the_chunks(kntu: CableRobot) -> None:
    rng = np.random.default_rng(3)
    P = workspace.grid(_bounds(kntu), [6, 5]).positions
    we = rng.normal(scale=[4.0, 4.0, 0.3], size=(len(P), 3))
    wc = workspace.wrench_condition(RWS3, external_wrench=we)
    ws = workspace.sweep(kntu, P, wc, chunk_size=4)
    ref = wrench.wrench_feasible(kntu.wrench_matrix(P), RWS3, _limits(kntu, "tension_limits"),
                                 external_wrench=we)
    np.testing.assert_array_equal(ws.feasible, ref.feasible)
    np.testing.assert_allclose(ws.margin, ref.margin, rtol=1e-12)
    without = workspace.sweep(kntu, P, workspace.wrench_condition(RWS3))
    assert np.abs(without.margin - ws.margin).max() > 0.1
    with pytest.raises(InvalidInputError, match="30 poses"):
        workspace.sweep(kntu, P, workspace.wrench_condition(RWS3, external_wrench=we[:7]))


def test_progress_counts_every_condition_on_every_chunk(
    kntu: CableRobot, kgrid: workspace.PoseGrid, capsys: pytest.CaptureFixture[str]
) -> None:
    calls: list[tuple[int, int]] = []
    conds: list[workspace.Condition] = [
        workspace.twist_condition(RTS3), workspace.wrench_condition(RWS3)]
    workspace.sweep(kntu, kgrid, conds, chunk_size=50, progress=lambda d, t: calls.append((d, t)))
    N = len(kgrid)
    assert calls[-1] == (2 * N, 2 * N) and len(calls) == 2 * -(-N // 50)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    workspace.sweep(kntu, kgrid, conds, chunk_size=50, progress=False)
    assert capsys.readouterr().err == ""
    workspace.sweep(kntu, kgrid, conds, chunk_size=50, progress=True)
    assert "pose" in capsys.readouterr().err  # tqdm's bar, on stderr


def test_sweep_bad_input(kntu: CableRobot, kgrid: workspace.PoseGrid) -> None:
    tc = workspace.twist_condition(RTS3)
    with pytest.raises(InvalidInputError, match="conditions is empty"):
        workspace.sweep(kntu, kgrid, [])
    with pytest.raises(InvalidInputError, match="not a condition"):
        workspace.sweep(kntu, kgrid, [tc, "wrench"])  # type: ignore[list-item]
    with pytest.raises(InvalidInputError, match="conditions must be"):
        workspace.sweep(kntu, kgrid, 3)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="chunk_size"):
        workspace.sweep(kntu, kgrid, tc, chunk_size=0)
    with pytest.raises(InvalidInputError, match="progress"):
        workspace.sweep(kntu, kgrid, tc, progress="yes")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="method must be one of"):
        workspace.twist_condition(RTS3, method="magic")
    with pytest.raises(InvalidInputError, match="method must be one of"):
        workspace.wrench_condition(RWS3, method="magic")
    with pytest.raises(InvalidInputError, match="rts must be a polycdpr set"):
        workspace.twist_condition(np.ones(3))  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="gravity"):
        workspace.wrench_condition(RWS3, gravity="yes")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="rts lives in"):
        workspace.sweep(kntu, kgrid, workspace.twist_condition(Box([-1, -1], [1, 1])))


def test_an_empty_pose_set_gives_empty_results_and_still_checks_the_sets(
    kntu: CableRobot
) -> None:
    P = np.zeros((0, 2))
    ws = workspace.sweep(kntu, P, [workspace.twist_condition(RTS3),
                                   workspace.wrench_condition(RWS3)])
    assert len(ws) == 0 and ws.feasible.shape == (0,) and ws.metrics["mrcv"].shape == (0, 4)
    assert "feasible=0/0" in repr(ws)
    with pytest.raises(InvalidInputError, match="rws lives in"):
        workspace.sweep(kntu, P, workspace.wrench_condition(Box([0.0] * 6, [1.0] * 6)))


def test_a_zero_length_cable_is_named_at_its_pose_among_all_poses(kntu: CableRobot) -> None:
    P = np.tile([[0.1, 0.1]], (30, 1))
    # the attachment point of cable 3 on its exit point: the platform origin is offset
    P[23] = kntu.exit_points[2] - kntu.attachment_points[2]
    conds: list[workspace.Condition] = [
        workspace.wrench_condition(RWS3), workspace.twist_condition(RTS3)]
    with pytest.raises(ZeroLengthCableError, match="cable 3 has zero length at pose 23"):
        workspace.sweep(kntu, P, conds, chunk_size=8)


def test_general_acvs_names_rows_not_cables(kntu: CableRobot, kgrid: workspace.PoseGrid) -> None:
    m = kntu.m
    rows = np.vstack([np.eye(m), -np.eye(m), np.ones((1, m))])
    acvs = HPolytope(rows, np.concatenate([np.ones(2 * m), [1.5]]))
    ws = workspace.sweep(kntu, kgrid, workspace.twist_condition(RTS3, acvs))
    assert ws.metadata["conditions"][0]["constraint"] == "ACVS row"
    assert ws.metadata["conditions"][0]["acvs"]["b"][-1] == 1.5
    assert f"ACVS row {rows.shape[0]} (" in str(ws)  # the sum row, numbered from 1


@pytest.mark.parametrize("module", ["conditions", "poses", "result", "sweep"])
def test_docstring_examples_run(module: str) -> None:
    mod = importlib.import_module(f"polycdpr.workspace.{module}")
    failures, tried = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert tried > 0 and failures == 0
