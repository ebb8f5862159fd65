"""Tests of the cable length condition: verdicts, margins and violations against brute-force
norms of a_i - p - R b_i, sweeps with other conditions, certification, bad input."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from polycdpr import tolerance, workspace
from polycdpr.errors import InvalidInputError
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets import Box
from polycdpr.workspace.length import length_reasons

RTS2 = Box([-0.5, -0.5], [0.5, 0.5])
RWS2 = Box([-5.0, -5.0], [5.0, 5.0])
REGION2 = np.array([[0.1, 3.4], [0.1, 2.4]])


def with_limits(robot: CableRobot, limits: Any) -> CableRobot:
    return CableRobot(robot.exit_points, robot.attachment_points, robot.motion_pattern,
                      robot.velocity_limits, robot.tension_limits, name=robot.name,
                      mass=robot.mass, com=robot.com, inertia=robot.inertia,
                      workspace_bounds=robot.workspace_bounds,
                      length_limits=limits)


@pytest.fixture(scope="module")
def planar() -> CableRobot:
    r = load_robot("paper-planar")
    return CableRobot(r.exit_points, r.attachment_points, r.motion_pattern, r.velocity_limits,
                      [[0.0, 60.0]] * r.m, name="paper-planar", length_limits=[[0.6, 2.6]] * 3)


@pytest.fixture(scope="module")
def cogiro() -> CableRobot:
    r = load_robot("cogiro")
    lim = np.column_stack([np.linspace(4.5, 5.5, r.m), np.linspace(12.5, 13.5, r.m)])
    return with_limits(r, lim)


def lim_of(robot: CableRobot) -> np.ndarray:
    assert robot.length_limits is not None
    return robot.length_limits


def brute_lengths(robot: CableRobot, P: Any, R: np.ndarray | None) -> np.ndarray:
    """||a_i - p - R b_i|| cable by cable, pose by pose, with plain numpy."""
    a, b = robot.exit_points, robot.attachment_points
    out = np.empty((P.shape[0], robot.m))
    for k in range(P.shape[0]):
        for i in range(robot.m):
            Rb = b[i] if R is None else R[k] @ b[i]
            out[k, i] = np.sqrt(np.sum((a[i] - P[k] - Rb) ** 2))
    return out


def brute_verdict(L: np.ndarray, lim: np.ndarray, slack: float) -> tuple[Any, Any, Any]:
    margin = np.array([min(min(L[k, i] - lim[i, 0], lim[i, 1] - L[k, i])
                           for i in range(L.shape[1])) for k in range(L.shape[0])])
    viol = (L < lim[:, 0] - slack) | (L > lim[:, 1] + slack)
    return margin, viol, ~viol.any(axis=1)


def robot_slack(robot: CableRobot, tol: float | None = None) -> float:
    scale = max(np.abs(robot.exit_points).max(), np.abs(robot.attachment_points).max())
    return tolerance.rtol(tol) * float(scale)


def test_spatial_lengths_margins_and_violations_are_the_brute_force_ones(
        cogiro: CableRobot) -> None:
    rng = np.random.default_rng(3)
    P = rng.uniform([-5.0, -3.5, 0.5], [5.0, 3.5, 4.0], size=(400, 3))
    R = Rotation.from_euler("xyz", rng.uniform(-0.3, 0.3, size=(400, 3))).as_matrix()
    res = workspace.length_condition().evaluate(cogiro, P, R)
    L = brute_lengths(cogiro, P, R)
    margin, viol, feas = brute_verdict(L, lim_of(cogiro), robot_slack(cogiro))
    assert 0 < feas.sum() < feas.size  # both verdicts occur
    np.testing.assert_allclose(res.metrics["cable_lengths"], L, rtol=1e-13, atol=0.0)
    np.testing.assert_allclose(res.margin, margin, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(res.violations, viol)
    np.testing.assert_array_equal(res.feasible, feas)
    # the robot's own pose-by-pose check agrees
    np.testing.assert_array_equal(cogiro.length_feasible(P, R)[0], feas)


def test_one_orientation_for_all_poses_and_a_single_pose(cogiro: CableRobot) -> None:
    R = Rotation.from_euler("xyz", [0.1, -0.2, 0.3]).as_matrix()
    P = np.array([[0.0, 0.0, 2.0], [4.0, 3.0, 1.0]])
    res = workspace.length_condition().evaluate(cogiro, P, R)
    L = brute_lengths(cogiro, P, np.stack([R, R]))
    np.testing.assert_allclose(res.metrics["cable_lengths"], L, rtol=1e-13)
    one = workspace.length_condition().evaluate(cogiro, P[0], R)
    assert one.feasible.shape == (1,) and one.metrics["cable_lengths"].shape == (1, cogiro.m)
    assert one.margin[0] == res.margin[0]


def test_planar_robot_with_an_angle_per_pose() -> None:
    r = load_robot("kntu-planar")
    lim = np.column_stack([np.full(r.m, 0.3), np.full(r.m, 2.0)])
    robot = with_limits(r, lim)
    rng = np.random.default_rng(5)
    bounds = np.asarray(r.workspace_bounds)
    P = rng.uniform(bounds[:, 0], bounds[:, 1], size=(200, 2))
    th = rng.uniform(-0.5, 0.5, size=200)
    c, s = np.cos(th), np.sin(th)
    R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], axis=1)
    res = workspace.length_condition().evaluate(robot, P, th)
    margin, viol, feas = brute_verdict(brute_lengths(robot, P, R), lim, robot_slack(robot))
    assert 0 < feas.sum() < feas.size
    np.testing.assert_allclose(res.margin, margin, atol=1e-12)
    np.testing.assert_array_equal(res.violations, viol)


def test_a_length_on_its_limit_is_inside_and_beyond_the_slack_is_outside() -> None:
    # one cable from (0, 0) to a point mass at (x, 0): the length is x exactly
    robot = CableRobot([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]],
                       length_limits=[[1.0, 3.0], [0.5, 4.0], [0.5, 4.0]])
    slack = robot_slack(robot)
    lc = workspace.length_condition(lengths=False)
    P = np.array([[3.0, 0.0], [3.0 + 0.5 * slack, 0.0], [3.0 + 4 * slack, 0.0]])
    res = lc.evaluate(robot, P, None)
    assert res.feasible.tolist() == [True, True, False]
    assert res.violations is not None and res.violations[2].tolist() == [True, False, False]
    assert res.margin[0] == 0.0 and res.margin[2] < 0.0
    assert res.metrics == {} and lc.metric_names == ()
    # a looser tolerance accepts the third pose
    assert workspace.length_condition(tol=1e-6).evaluate(robot, P, None).feasible.all()


def test_reasons_name_the_cable_too_short_or_too_long(planar: CableRobot) -> None:
    lc = workspace.length_condition([[0.6, 3.5]] * 3)
    # near exit point 1 (0, 0): cable 1 too short; at (3.4, 2.4): cable 1 too long (4.16 m)
    P = np.array([[1.75, 1.0], [0.2, 0.2], [3.4, 2.4]])
    res = lc.evaluate(planar, P, None)
    why = lc.reasons(planar, res)
    L = res.metrics["cable_lengths"]
    assert why[0] == "" and res.feasible[0]
    assert why[1] == f"cable 1 too short: {L[1, 0]:.4g} m < 0.6 m"
    assert why[2].startswith("cable 1 too long: ") and why[2].endswith(" m > 3.5 m")
    assert float(why[2].split(": ")[1].split(" m")[0]) == pytest.approx(L[2, 0], rel=1e-3)


def test_reason_digits_tell_a_length_from_its_limit() -> None:
    assert length_reasons([[6.00002]], [[0.5, 6.0]], [True]) == \
        ["cable 1 too long: 6.00002 m > 6 m"]
    assert length_reasons([[0.2]], [[0.5, 6.0]], [False]) == [""]
    assert length_reasons([[0.2, 7.0]], [[0.5, 6.0], [0.5, 6.0]], [True]) == \
        ["cable 2 too long: 7 m > 6 m"]  # the cable furthest outside


def test_limits_given_to_the_condition_override_the_robots(planar: CableRobot) -> None:
    P = np.array([[1.75, 1.0]])
    L = brute_lengths(planar, P, None)
    lim = np.column_stack([L[0] - 0.1, L[0] + 0.2])
    res = workspace.length_condition(lim).evaluate(planar, P, None)
    np.testing.assert_allclose(res.margin, [0.1], atol=1e-12)
    bare = load_robot("paper-planar")  # no length limits of its own
    assert workspace.length_condition(lim).evaluate(bare, P, None).feasible[0]


def test_sweep_with_the_twist_condition_is_the_conjunction(planar: CableRobot) -> None:
    g = workspace.grid(REGION2, [20, 15])
    tc, lc = workspace.twist_condition(RTS2), workspace.length_condition()
    ws = workspace.sweep(planar, g, [tc, lc], chunk_size=37)
    alone = workspace.sweep(planar, g, lc)
    twist_ws = workspace.sweep(planar, g, tc)
    assert ws.kind == "twist+length" and alone.kind == "length" and alone.units == "m"
    assert 0.0 < alone.fraction < 1.0
    np.testing.assert_array_equal(ws.feasible, alone.feasible & twist_ws.feasible)
    np.testing.assert_array_equal(ws.metrics["length_margin"], alone.margin)
    np.testing.assert_allclose(ws.margin, np.minimum(twist_ws.margin / 1.3, alone.margin / 2.6))
    L = brute_lengths(planar, g.positions, None)
    margin, viol, feas = brute_verdict(L, lim_of(planar), robot_slack(planar))
    np.testing.assert_array_equal(alone.feasible, feas)
    np.testing.assert_array_equal(alone.violations, viol)
    np.testing.assert_allclose(alone.margin, margin, atol=1e-12)
    assert "length: most often broken cable" in str(alone)
    meta = {c["name"]: c for c in ws.metadata["conditions"]}
    assert meta["length"]["length_limits"] == lim_of(planar).tolist()
    assert meta["length"]["length_limits_from"] == "robot.length_limits"


def test_feasible_workspace_with_lengths(planar: CableRobot) -> None:
    g = workspace.grid(REGION2, [12, 9])
    ws = workspace.feasible_workspace(planar, g, RTS2, RWS2, lengths=True)
    ref = workspace.sweep(planar, g, [workspace.twist_condition(RTS2),
                                      workspace.wrench_condition(RWS2),
                                      workspace.length_condition()])
    assert ws.kind == "twist+wrench+length"
    np.testing.assert_array_equal(ws.feasible, ref.feasible)
    np.testing.assert_array_equal(ws.margin, ref.margin)
    without = workspace.feasible_workspace(planar, g, RTS2, RWS2)
    assert without.kind == "twist+wrench"
    lengths_ok = ref.per_condition["length"].feasible
    np.testing.assert_array_equal(ws.feasible, without.feasible & lengths_ok)
    with pytest.raises(InvalidInputError, match="lengths"):
        workspace.feasible_workspace(planar, g, RTS2, RWS2, lengths="yes")  # type: ignore[arg-type]


def test_results_with_lengths_round_trip(planar: CableRobot, tmp_path: object) -> None:
    from pathlib import Path

    g = workspace.grid(REGION2, [6, 5])
    ws = workspace.sweep(planar, g, workspace.length_condition())
    path = Path(str(tmp_path)) / "ws.npz"
    ws.save(path)
    back = workspace.WorkspaceResult.load(path)
    np.testing.assert_array_equal(back.feasible, ws.feasible)
    np.testing.assert_array_equal(back.metrics["cable_lengths"], ws.metrics["cable_lengths"])
    assert back.metadata["conditions"][0]["kind"] == "length"


def _sample(lo: np.ndarray, hi: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    return lo + rng.uniform(size=(n, *lo.shape)) * (hi - lo)


def test_certify_is_sound_for_lengths(planar: CableRobot) -> None:
    lc = workspace.length_condition()
    cw = workspace.certify(planar, (REGION2[:, 0], REGION2[:, 1]), [lc], min_width=0.05)
    assert cw.fraction("feasible") > 0.2 and cw.fraction("infeasible") > 0.5
    assert cw.fraction("undetermined") < 0.05
    rng = np.random.default_rng(0)
    for status, expect in (("feasible", True), ("infeasible", False)):
        k = np.flatnonzero(cw.status == status)
        X = _sample(cw.lo[k], cw.hi[k], 8, rng).reshape(-1, 2)  # 8 points in each box
        got = lc.evaluate(planar, X, None).feasible
        assert (got == expect).all(), status
    # a lone condition, not in a list, and with the twist condition
    one = workspace.certify(planar, (REGION2[:, 0], REGION2[:, 1]), lc, min_width=0.05)
    np.testing.assert_array_equal(one.status, cw.status)
    both = workspace.certify(planar, (REGION2[:, 0], REGION2[:, 1]),
                             [workspace.twist_condition(RTS2), lc], min_width=0.05)
    assert both.fraction("feasible") <= cw.fraction("feasible") + 1e-12


def test_certify_lengths_of_a_rotating_platform(cogiro: CableRobot) -> None:
    R = Rotation.from_euler("xyz", [0.05, -0.1, 0.2]).as_matrix()
    lc = workspace.length_condition()
    region = ([-4.0, -3.0, 0.5], [4.0, 3.0, 4.0])
    cw = workspace.certify(cogiro, region, [lc], orientation=R, min_width=0.5)
    assert cw.fraction("feasible") > 0.0 and cw.fraction("infeasible") > 0.0
    rng = np.random.default_rng(1)
    for status, expect in (("feasible", True), ("infeasible", False)):
        k = np.flatnonzero(cw.status == status)
        X = _sample(cw.lo[k], cw.hi[k], 4, rng).reshape(-1, 3)
        assert (lc.evaluate(cogiro, X, R).feasible == expect).all(), status


@given(st.lists(st.tuples(st.floats(0.05, 3.45), st.floats(0.05, 2.45)), min_size=1,
                max_size=20))
def test_margin_sign_and_verdict_agree(points: list[tuple[float, float]]) -> None:
    robot = CableRobot([[0.0, 0.0], [3.5, 0.0], [1.75, 2.5]], length_limits=[[0.6, 2.6]] * 3)
    res = workspace.length_condition().evaluate(robot, np.array(points), None)
    slack = robot_slack(robot)
    assert ((res.margin >= -slack) == res.feasible).all()
    assert res.violations is not None and (res.violations.any(axis=1) == ~res.feasible).all()


def test_bad_input(planar: CableRobot) -> None:
    bare = load_robot("paper-planar")
    P = np.array([[1.0, 1.0]])
    with pytest.raises(InvalidInputError, match="length_limits"):
        workspace.length_condition().evaluate(bare, P, None)
    with pytest.raises(InvalidInputError, match="length_limits"):
        workspace.length_condition().margin_scale(bare)
    with pytest.raises(InvalidInputError, match=r"length_limits must have shape \(m, 2\)"):
        workspace.length_condition([1.0, 2.0])
    with pytest.raises(InvalidInputError, match="cable 2"):
        workspace.length_condition([[0.5, 2.0], [3.0, 2.0]])
    with pytest.raises(InvalidInputError, match="cable 1"):
        workspace.length_condition([[-0.5, 2.0]])
    with pytest.raises(InvalidInputError, match="length_limits"):
        workspace.length_condition([[0.5, np.nan]])
    with pytest.raises(InvalidInputError, match=r"length_limits must have shape \(3, 2\)"):
        workspace.length_condition([[0.5, 2.0]] * 4).evaluate(planar, P, None)
    with pytest.raises(InvalidInputError, match="tol"):
        workspace.length_condition(tol=-1.0)
    with pytest.raises(InvalidInputError, match="lengths"):
        workspace.length_condition(lengths=1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="length_limits"):
        workspace.certify(bare, (REGION2[:, 0], REGION2[:, 1]), [workspace.length_condition()])


def test_the_condition_follows_the_protocol() -> None:
    lc = workspace.length_condition()
    assert isinstance(lc, workspace.Condition)
    assert (lc.name, lc.units, lc.constraint, lc.metric_names) == \
        ("length", "m", "cable", ("cable_lengths",))


def test_dask_sweep_with_lengths_is_the_local_one(planar: CableRobot) -> None:
    pytest.importorskip("dask")
    g = workspace.grid(REGION2, [10, 8])
    lc = workspace.length_condition()
    a = workspace.sweep(planar, g, lc, chunk_size=25)
    b = workspace.sweep(planar, g, lc, chunk_size=25, scheduler="threads")
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_array_equal(a.margin, b.margin)
    np.testing.assert_array_equal(a.metrics["cable_lengths"], b.metrics["cable_lengths"])


# --------------------------------------------------------------------------- command line


@pytest.fixture(scope="module")
def cogiro_file(cogiro: CableRobot, tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("robots") / "cogiro-limited.toml"
    path.write_text(cogiro.to_toml(), encoding="utf-8")
    return str(path)


@pytest.fixture(scope="module")
def planar_file(planar: CableRobot, tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("robots") / "planar-limited.toml"
    path.write_text(planar.to_toml(), encoding="utf-8")
    return str(path)


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    from polycdpr import cli

    status = cli.main(argv)
    out, err = capsys.readouterr()
    assert err == ""
    return status, out


def test_check_reports_the_lengths_and_the_cable_too_long(
        cogiro: CableRobot, cogiro_file: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert lim_of(load_robot(cogiro_file)).tolist() == lim_of(cogiro).tolist()
    status, out = _run(["check", cogiro_file, "--pose", "0,0,2,0,0,0", "--rts", "0.1,0.05"],
                       capsys)
    assert status == 0, out
    assert "length limits: within" in out
    L = brute_lengths(cogiro, np.array([[0.0, 0.0, 2.0]]), None)[0]
    (line,) = [ln for ln in out.splitlines() if ln.startswith("lengths: ")]
    assert [float(v.split(": ")[1].split(" ")[0]) for v in line[9:].split(", ")] == \
        pytest.approx(L, rel=1e-6)
    # at (3, 2, 1) cable 1 is 13.47 m long, over its 12.5 m
    status, out = _run(["check", cogiro_file, "--pose", "3,2,1,0,0,0", "--rts", "0.1,0.05"],
                       capsys)
    L = brute_lengths(cogiro, np.array([[3.0, 2.0, 1.0]]), None)[0]
    lim = lim_of(cogiro)
    broken = np.flatnonzero(L > lim[:, 1])
    assert status == 1 and broken.size
    assert "length limits: NOT within" in out
    for i in broken:
        assert f"  violation: cable {i + 1} too long: {L[i]:.4g} m > {lim[i, 1]:.4g} m" in out
    assert "twist feasible, margin" in out  # the twist verdict itself is still reported


def test_wrench_command_marks_the_pose_infeasible(
        cogiro_file: str, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["wrench", cogiro_file, "--rws", "0", "--gravity"]
    status, out = _run([*argv, "--pose", "0,0,2,0,0,0"], capsys)
    assert status == 0 and "length limits: within" in out
    status, out = _run([*argv, "--pose", "3,2,1,0,0,0"], capsys)
    assert status == 1 and "too long" in out and "wrench feasible" in out


def test_workspace_includes_the_length_limits(
        planar: CableRobot, planar_file: str, tmp_path: object,
        capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    npz = Path(str(tmp_path)) / "ws.npz"
    status, out = _run(["workspace", planar_file, "--rts", "0.5", "--grid", "12x9",
                        "--out", str(npz)], capsys)
    assert status == 0, out
    ws = workspace.WorkspaceResult.load(npz)
    assert ws.kind == "twist+length"
    assert ws.positions is not None
    L = brute_lengths(planar, ws.positions, None)
    _, viol, feas = brute_verdict(L, lim_of(planar), robot_slack(planar))
    assert 0 < feas.sum() < feas.size
    J = planar.jacobian(ws.positions)
    from polycdpr import twist

    tw = twist.twist_feasible(J, RTS2, Box([-1.3] * 3, [1.3] * 3)).feasible
    np.testing.assert_array_equal(ws.feasible, feas & tw)
    assert f"length feasible: {feas.mean():.4f} ({int(feas.sum())} of {feas.size})" in out
    assert f"feasible fraction: {(feas & tw).mean():.4f}" in out
    short = int(np.count_nonzero(viol[:, 0] & (L[:, 0] < 0.6)))
    long_ = int(np.count_nonzero(viol[:, 0] & (L[:, 0] > 2.6)))
    assert "length limits: [0.6, 2.6], [0.6, 2.6], [0.6, 2.6] m" in out
    assert (f"cable 1 too short ({short} poses)" in out) == (short > 0)
    assert f"cable 1 too long ({long_} poses)" in out
    # the bundled robot, without length limits: no length condition, no length lines
    status, out = _run(["workspace", "paper-planar", "--rts", "0.5", "--grid", "12x9"], capsys)
    assert status == 0 and "length" not in out


@pytest.mark.slow
def test_workspace_plot_with_lengths(planar_file: str, tmp_path: object,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    png = Path(str(tmp_path)) / "ws.png"
    status, out = _run(["workspace", planar_file, "--twist", "--wrench", "--rts", "0.5",
                        "--rws", "5", "--grid", "12x9", "--plot", str(png)], capsys)
    assert status == 0, out
    assert png.stat().st_size > 10_000
    assert "twist feasible:" in out and "wrench feasible:" in out and "length feasible:" in out


def test_certify_command_takes_the_robot_files_length_limits(
        planar: CableRobot, planar_file: str, capsys: pytest.CaptureFixture[str]) -> None:
    region = "0.1:3.4,0.1:2.4"
    status, out = _run(["certify", planar_file, "--region", region, "--rts", "0.5",
                        "--min-width", "0.05"], capsys)
    assert status == 0 and "twist and cable length feasibility" in out
    rts = Box([-0.5, -0.5], [0.5, 0.5])
    expected = workspace.certify(planar, (REGION2[:, 0], REGION2[:, 1]),
                                 [workspace.twist_condition(rts), workspace.length_condition()],
                                 min_width=0.05)
    without = workspace.certify(planar, (REGION2[:, 0], REGION2[:, 1]),
                                [workspace.twist_condition(rts)], min_width=0.05)
    # the lengths make a difference here, and the command is the library call with them
    assert expected.fraction("feasible") < without.fraction("feasible")
    assert f"feasible      {expected.fraction('feasible'):8.4%}" in out
