"""``polycdpr workspace --capacity`` and ``polycdpr show-result``, run in-process: the
capacity against :func:`polycdpr.twist.twist_capacity` pose by pose and against a
bisection on the scale of the RTS with :func:`polycdpr.twist.twist_feasible`."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from polycdpr import twist, workspace, wrench
from polycdpr.cli import main
from polycdpr.cli_result import _drawn_capacity, capacity_figure, capacity_text
from polycdpr.robot import load_robot
from polycdpr.sets import Box


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


def _scaled(rts: Box, s: float) -> Box:
    return Box(s * np.asarray(rts.lo), s * np.asarray(rts.hi))


def _bisect_capacity(J: np.ndarray, rts: Box, acvs: Box) -> float:
    """The largest s with s·RTS twist feasible, by bisection on twist_feasible alone
    (an ACVS containing 0: the feasible scales are an interval [0, s_max])."""
    lo, hi = 0.0, 1.0
    while twist.twist_feasible(J, _scaled(rts, hi), acvs):
        lo, hi = hi, 2.0 * hi
        assert hi < 1e6
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if twist.twist_feasible(J, _scaled(rts, mid), acvs):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------- the condition


@pytest.mark.parametrize("method", ["cable-space", "twist-space"])
def test_capacity_metric_against_twist_capacity_and_bisection(method: str) -> None:
    robot = load_robot("cogiro")
    rng = np.random.default_rng(3)
    P = rng.uniform([-5.0, -3.5, 0.5], [5.0, 3.5, 4.0], (1500, 3))
    # not centred: the RTS is scaled about the zero twist, not about its centre
    rts = Box([-1.0, -0.5, -1.0, -0.2, -0.1, -0.2], [1.5, 0.5, 0.8, 0.2, 0.2, 0.1])
    acvs = Box(np.full(8, -2.0), np.linspace(1.5, 2.5, 8))
    with_cap = workspace.twist_condition(rts, acvs, method=method, capacity=True)
    without = workspace.twist_condition(rts, acvs, method=method)
    assert with_cap.metric_names == ("mrcv", "capacity")
    res = with_cap.evaluate(robot, P, None)
    ref = without.evaluate(robot, P, None)  # the kernel path for cable-space (1500 poses)
    np.testing.assert_array_equal(res.feasible, ref.feasible)
    np.testing.assert_allclose(res.margin, ref.margin, rtol=0, atol=1e-12 * 4.0)
    cap = res.metrics["capacity"]
    assert cap.shape == (1500,)
    J = robot.jacobian(P)
    per_pose = np.array([twist.twist_capacity(J[i], rts, acvs) for i in range(0, 1500, 50)])
    np.testing.assert_allclose(cap[::50], per_pose, rtol=1e-12)
    # an ACVS containing 0: feasible exactly where the capacity reaches 1 (off the boundary)
    clear = np.abs(cap - 1.0) > 1e-9
    np.testing.assert_array_equal(res.feasible[clear], cap[clear] >= 1.0)
    assert 0 < res.feasible.sum() < 1500
    for i in range(0, 1500, 150):
        # bisection resolves s to 2^-60 of its bracket; twist_feasible decides at rtol
        assert cap[i] == pytest.approx(_bisect_capacity(J[i], rts, acvs), rel=1e-7)


def test_capacity_metric_in_a_sweep_is_saved_and_described(tmp_path: Path) -> None:
    robot = load_robot("kntu-planar")
    assert robot.workspace_bounds is not None and robot.velocity_limits is not None
    g = workspace.grid(robot.workspace_bounds, [9, 7], orientation=0.1)
    rts = Box([-0.5, -0.5, -0.3], [0.5, 0.5, 0.3])
    ws = workspace.sweep(robot, g, [workspace.twist_condition(rts, capacity=True),
                                    workspace.wrench_condition(Box([-5.0] * 3, [5.0] * 3))])
    cap = ws.metrics["capacity"]
    J = robot.jacobian(g.positions, 0.1)
    acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])
    np.testing.assert_allclose(cap, twist.twist_capacity(J, rts, acvs), rtol=1e-12)
    assert ws.metadata["conditions"][0]["capacity"] is True
    assert "twist capacity: [" in str(ws)
    for suffix in (".npz", ".csv"):
        back = workspace.WorkspaceResult.load(ws.save(tmp_path / f"ws{suffix}"))
        np.testing.assert_array_equal(back.metrics["capacity"], cap)


def test_capacity_needs_a_polyhedral_acvs_and_a_flag() -> None:
    from polycdpr.errors import InvalidInputError
    from polycdpr.sets import Ball

    robot = load_robot("paper-planar")
    rts = Box([-1.0, -1.0], [1.0, 1.0])
    with pytest.raises(InvalidInputError, match="capacity"):
        workspace.twist_condition(rts, capacity="yes")  # type: ignore[arg-type]
    cond = workspace.twist_condition(rts, Ball(np.zeros(3), 1.3), capacity=True)
    with pytest.raises(InvalidInputError, match="polyhedral acvs"):
        cond.evaluate(robot, np.array([[1.75, 1.0]]), None)


# --------------------------------------------------------------------------- the CLI


def test_workspace_capacity_cli_against_the_library(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    out, png = tmp_path / "cap.npz", tmp_path / "cap.png"
    status, text, err = _run(["workspace", "paper-planar", "--rts", "1", "--grid", "16x12",
                              "--capacity", "--out", str(out), "--plot", str(png)], capsys)
    assert status == 0, err
    ws = workspace.WorkspaceResult.load(out)
    robot = load_robot("paper-planar")
    assert ws.positions is not None and robot.velocity_limits is not None
    J = robot.jacobian(ws.positions)
    acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])
    expected = np.asarray(twist.twist_capacity(J, Box([-1.0, -1.0], [1.0, 1.0]), acvs))
    np.testing.assert_allclose(ws.metrics["capacity"], expected, rtol=1e-12)
    m = re.search(r"twist capacity: min (\S+), max (\S+) ", text)
    assert m, text
    assert float(m.group(1)) == pytest.approx(expected.min(), rel=1e-5)
    assert float(m.group(2).rstrip(",")) == pytest.approx(expected.max(), rel=1e-5)
    assert png.stat().st_size > 10_000
    # without --capacity the result has no capacity metric (nothing computed silently)
    status, text, err = _run(["workspace", "paper-planar", "--rts", "1", "--grid", "16x12",
                              "--out", str(tmp_path / "plain.npz")], capsys)
    assert status == 0 and "twist capacity" not in text
    assert "capacity" not in workspace.WorkspaceResult.load(tmp_path / "plain.npz").metrics


def test_workspace_capacity_cli_wrench_is_the_capacity_margin(
        capsys: pytest.CaptureFixture[str]) -> None:
    status, text, err = _run(["workspace", "paper-planar", "--wrench", "--rws", "5", "--grid",
                              "8x6", "--capacity"], capsys)
    assert status == 0, err
    robot = load_robot("paper-planar")
    g = workspace.grid([[a[0], a[-1], a.size] for a in _grid_axes(robot, 8, 6)])
    W = robot.wrench_matrix(g.positions)
    assert robot.tension_limits is not None
    T = Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])
    cap = np.asarray(wrench.capacity_margin(W, Box([-5.0, -5.0], [5.0, 5.0]), T))
    m = re.search(r"wrench capacity margin: min (\S+), max (\S+) \(capacity margin", text)
    assert m, text
    assert float(m.group(1).rstrip(",")) == pytest.approx(cap.min(), rel=1e-6, abs=1e-9)
    assert float(m.group(2)) == pytest.approx(cap.max(), rel=1e-6)
    assert "twist capacity" not in text


def _grid_axes(robot: object, nx: int, ny: int) -> list[np.ndarray]:
    """The cell centres of an NXxNY grid over the robot's frame (the CLI's grid form)."""
    from polycdpr.cli_parse import parse_grid

    return parse_grid(f"{nx}x{ny}", 2, np.asarray(robot.frame_bounds), "--grid")  # type: ignore[attr-defined]


def test_workspace_capacity_cli_refusals(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = _run(["workspace", "paper-planar", "--wrench", "--rws", "5", "--grid",
                           "4x3", "--capacity", "--wrench-method", "tension-space"], capsys)
    assert status == 2 and "wrench-space" in err and "--capacity" in err
    status, _, err = _run(["workspace", "cogiro", "--rts", "1,0.2", "--grid=-1:1:3,-1:1:3,1:2:2",
                           "--capacity", "--plot", str(tmp_path / "a.png"), "--plot-3d"], capsys)
    assert status == 2 and "--plot-3d" in err
    status, _, err = _run(["workspace", "cogiro", "--rts", "1,0.2", "--grid=-1:1:3,-1:1:3,1:2:2",
                           "--capacity", "--plot", str(tmp_path / "a.html")], capsys)
    assert status == 2 and ".html" in err and not (tmp_path / "a.html").exists()


def test_capacity_text_and_drawing_of_unbounded_and_empty_scales() -> None:
    cap = np.array([0.5, 2.0, np.inf, -np.inf, np.inf])
    text = capacity_text(cap)
    assert "min 0.5, max 2" in text and "unbounded at 2 poses" in text
    assert "no feasible scale at 1 poses" in text
    drawn, notes = _drawn_capacity(cap)
    assert np.isfinite(drawn).all()
    # unbounded: above 1 and every finite value (feasible at every scale); empty: 0
    assert drawn[2] == drawn[4] >= 2.0 and drawn[3] == 0.0 and len(notes) == 2
    only_inf, _ = _drawn_capacity(np.array([np.inf, 0.4]))
    assert only_inf[0] > 1.0
    assert "no finite value" in capacity_text(np.array([np.inf]))


def test_capacity_figure_is_labelled_in_capacity(capsys: pytest.CaptureFixture[str]) -> None:
    robot = load_robot("paper-planar")
    ws = workspace.sweep(robot, workspace.grid([[0.3, 3.2], [0.2, 2.3]], [14, 10]),
                         [workspace.twist_condition(Box([-1.0, -1.0], [1.0, 1.0]),
                                                    capacity=True)])
    fig = capacity_figure(ws, robot, True, "t", "N")
    bar = fig.axes[-1]
    assert "twist capacity" in bar.get_ylabel()
    fig.canvas.draw()
    # ticks sit at capacity - 1; their labels read the capacity itself
    locs = bar.yaxis.get_ticklocs()
    labels = [t.get_text() for t in bar.yaxis.get_ticklabels()]
    assert labels and all(float(lbl) == pytest.approx(loc + 1.0, abs=1e-9)
                          for loc, lbl in zip(locs, labels, strict=True) if lbl)
    share = float(np.mean(ws.metrics["capacity"] >= 1.0))
    assert f"{share:.0%}" in fig.axes[0].get_title()


# --------------------------------------------------------------------------- show-result


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_show_result_prints_the_setting_and_the_summary(
        suffix: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / f"ws{suffix}"
    status, _, err = _run(["workspace", "kntu-planar", "--twist", "--wrench", "--rts", "0.5,0.3",
                           "--rws", "5,1", "--grid", "7x5", "--orientation", "0.1",
                           "--capacity", "--out", str(path)], capsys)
    assert status == 0, err
    status, text, err = _run(["show-result", str(path)], capsys)
    assert status == 0, err
    ws = workspace.WorkspaceResult.load(path)
    robot = load_robot("kntu-planar")
    assert f"robot:       kntu-planar ({robot.motion_pattern}" in text
    assert f"source:      {robot.source}" in text
    assert "orientation: 0.1 rad" in text
    assert "condition twist: method cable-space, RTS box [-0.5, 0.5]^2 x [-0.3, 0.3]" in text
    assert "condition wrench: method wrench-space, RWS box [-5, 5]^2 x [-1, 1]" in text
    assert robot.velocity_limits is not None
    lo, hi = robot.velocity_limits[0]
    assert f"velocity limits: [{lo:g}, {hi:g}] m/s" in text
    from polycdpr import __version__

    assert f"polycdpr:    {__version__}" in text
    assert "command:     polycdpr workspace kntu-planar" in text and "--capacity" in text
    assert "capacity (35,)" in text
    assert str(ws) in text


def test_show_result_refuses_what_is_not_a_result(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    other = tmp_path / "other.npz"
    np.savez(other, x=np.arange(3))
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not a zip file at all")
    table = tmp_path / "table.csv"
    table.write_text("a,b\n1,2\n")
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    for path, words in ((other, "not a polycdpr workspace result"),
                        (broken, "not a polycdpr workspace result"),
                        (table, "not a polycdpr workspace result"),
                        (text, ".npz or .csv"),
                        (tmp_path / "missing.npz", "no such file")):
        status, out, err = _run(["show-result", str(path)], capsys)
        assert status == 2 and out == "", (path, err)
        assert words in err and err.count("\n") == 1, (path, err)


# --------------------------------------------------------------------------- --strict


def _frame_text(robot: object) -> str:
    """The frame box the way OutsideFrameWarning defines it: the exit points' box, down
    to the ground, joined with the workspace bounds."""
    a = np.asarray(robot.exit_points)  # type: ignore[attr-defined]
    lo, hi = a.min(axis=0), a.max(axis=0)
    lo[-1] = min(lo[-1], 0.0)
    wb = robot.workspace_bounds  # type: ignore[attr-defined]
    if wb is not None:
        lo, hi = np.minimum(lo, wb[:, 0]), np.maximum(hi, wb[:, 1])
    return " x ".join(f"[{x:g}, {y:g}]" for x, y in zip(lo, hi, strict=True))


def test_strict_refuses_a_pose_outside_the_frame(capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr.errors import OutsideFrameWarning

    cogiro = load_robot("cogiro")
    box = _frame_text(cogiro)
    for cmd in (["check", "cogiro", "--rts", "1,0.2"], ["capacity", "cogiro", "--rts", "1,0.2"]):
        status, out, err = _run([*cmd, "--pose", "0,0,20,0,0,0", "--strict"], capsys)
        assert status == 2 and out == "", err
        assert f"--pose: the pose (0, 0, 20) is outside the frame {box} m of robot 'cogiro'" \
            in err, err
        with pytest.warns(OutsideFrameWarning, match="outside the frame"):
            status, out, err = _run([*cmd, "--pose", "0,0,20,0,0,0"], capsys)
        assert status == 0 and out
    # on the frame's top face: inside
    top = float(cogiro.frame_bounds[2, 1])
    status, _, err = _run(["check", "cogiro", "--rts", "1,0.2", "--pose",
                           f"0,0,{top!r},0,0,0", "--strict"], capsys)
    assert status in (0, 1), err
    status, out, err = _run(["workspace", "cogiro", "--rts", "1,0.2", "--strict",
                             "--grid=-1:1:3,-8:1:4,1:2:2"], capsys)
    assert status == 2 and out == ""
    assert f"--grid: the pose (-1, -8, 1) is outside the frame {box} m" in err, err
    status, out, err = _run(["workspace", "cogiro", "--rts", "1,0.2", "--strict",
                             "--grid=-1:1:3,-1:1:3,1:2:2"], capsys)
    assert status == 0, err


def test_capacity_map_of_an_all_feasible_grid_is_blue() -> None:
    # every pose feasible: no colour of the map may sit on the red (infeasible) side
    robot = load_robot("paper-planar")
    ws = workspace.sweep(robot, workspace.grid([[0.3, 3.2], [0.2, 2.3]], [14, 10]),
                         [workspace.twist_condition(Box([-0.5, -0.5], [0.5, 0.5]),
                                                    capacity=True)])
    assert ws.feasible.all()
    fig = capacity_figure(ws, robot, True, "t", "N")
    (cf,) = [c for c in fig.axes[0].collections if getattr(c, "filled", False)]
    assert np.all(cf.norm(np.asarray(cf.levels)) >= 0.5)
    fig.canvas.draw()
    labels = [float(t.get_text()) for t in fig.axes[-1].yaxis.get_ticklabels() if t.get_text()]
    cap = ws.metrics["capacity"]
    assert labels and min(labels) >= cap.min() - 0.1 and max(labels) <= cap.max() + 0.1


def test_capacity_map_of_an_acvs_excluding_zero_speed_is_not_blue_where_infeasible() -> None:
    # a cable that must reel out at 0.05 m/s or more: the feasible scales of the RTS are
    # [s_min, s_max] with s_min > 0, so s_max >= 1 (the capacity) does not make the pose
    # feasible; every pose of this grid is infeasible (twist_feasible at scale 1), while
    # the capacity reaches 1 at some, which a map centred at capacity 1 drew blue
    robot = load_robot("paper-planar")
    rts = Box([0.05, 0.05], [0.1, 0.1])
    acvs = Box([-1.0, 0.05, -1.0], [1.0, 1.0, 1.0])
    ws = workspace.sweep(robot, workspace.grid([[0.3, 3.2], [0.2, 2.3]], [14, 10]),
                         [workspace.twist_condition(rts, acvs, capacity=True)])
    assert ws.positions is not None
    J = robot.jacobian(ws.positions)
    assert not np.asarray(twist.twist_feasible(J, rts, acvs)).any()
    assert not ws.feasible.any()
    cap = ws.metrics["capacity"]
    s_min, s_max = twist.twist_capacity(J, rts, acvs, return_interval=True)
    np.testing.assert_array_equal(cap, s_max)
    assert ((cap >= 1.0) & (np.asarray(s_min) > 1.0)).any()  # the case drawn wrongly
    fig = capacity_figure(ws, robot, True, "t", "N")
    (cf,) = [c for c in fig.axes[0].collections if getattr(c, "filled", False)]
    # no colour of the map may sit on the blue (feasible) side
    assert np.all(cf.norm(np.asarray(cf.levels)) <= 0.5)
    # the title still tells the capacity itself, and why those poses are drawn at 0
    title = fig.axes[0].get_title()
    assert f"capacity $\\geq 1$ at {float(np.mean(cap >= 1.0)):.0%} of the poses" in title
    assert f"at {int(np.count_nonzero(cap >= 1.0))} poses" in title and "drawn at 0" in title
