"""Progress by time: the command line's bar appears after about a second on a terminal,
moves about every second whatever the backend, and library calls draw nothing unless
asked (``progress=True``)."""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
import pytest

from polycdpr import cli, twist, workspace
from polycdpr.robot import load_robot
from polycdpr.sets import Box

RTS2 = Box([-0.5, -0.5], [0.5, 0.5])
REGION2 = np.array([[0.3, 3.2, 8], [0.3, 2.2, 5]])  # 40 positions of paper-planar

#: seconds a pose takes with the "sleepy" test backend
SLEEP = 0.02


@pytest.fixture
def sleepy() -> Any:
    """A registered twist backend that takes one pose at a time, SLEEP s each."""
    base = twist.BACKENDS.get("cable-space")

    def slow(J: Any, rts: Any, acvs: Any, tol: Any = None) -> Any:
        time.sleep(SLEEP)
        return base(J, rts, acvs, tol)

    twist.BACKENDS.register("sleepy", slow)
    yield "sleepy"
    twist.BACKENDS.unregister("sleepy")


def _spy(monkeypatch: pytest.MonkeyPatch) -> list[tuple[float, int]]:
    """Record (time, done) of every update of the command line's bar."""
    seen: list[tuple[float, int]] = []
    make = cli._progress

    def spy(total: int, quiet: bool) -> Any:
        update, bar = make(total, quiet)
        if update is None:
            return None, bar

        def record(done: int, total_: int) -> None:
            seen.append((time.perf_counter(), done))
            update(done, total_)

        return record, bar

    monkeypatch.setattr(cli, "_progress", spy)
    return seen


def test_chunks_follow_the_time_per_pose_of_the_method(monkeypatch: pytest.MonkeyPatch) -> None:
    r = load_robot("paper-planar")
    poses = workspace.grid(REGION2)
    conds = [workspace.twist_condition(RTS2, method="lp")]
    # vectorised backends: large chunks, whatever a pose takes
    assert cli._chunk_size(r, poses, conds, slow=False) == cli.FAST_CHUNK
    big = workspace.lazy_grid(np.array([[0.3, 3.2, 1000], [0.3, 2.2, 1000]]))
    assert cli._chunk_size(r, big, conds, slow=False) == 10**6 // 100
    # a backend that solves a problem per pose: CHUNK_SECONDS of poses
    for per_pose, chunk in ((0.1, 2), (0.01, 25), (1.0, 1), (1e-7, cli.FAST_CHUNK)):
        monkeypatch.setattr(cli, "_seconds_per_pose", lambda *a, t=per_pose: t)
        assert cli._chunk_size(r, poses, conds, slow=True) == chunk


def test_the_time_per_pose_is_measured_on_poses_spread_over_the_sweep(
        monkeypatch: pytest.MonkeyPatch) -> None:
    r = load_robot("paper-planar")
    poses = workspace.grid(REGION2)
    probed: list[np.ndarray] = []
    real = cli._seconds_per_pose

    def spy(robot: Any, positions: Any, orientation: Any, conds: Any) -> float:
        probed.append(np.asarray(positions))
        return real(robot, positions, orientation, conds)

    monkeypatch.setattr(cli, "_seconds_per_pose", spy)
    chunk = cli._chunk_size(r, poses, [workspace.twist_condition(RTS2, method="lp")], True)
    assert 1 <= chunk <= cli.FAST_CHUNK
    (P,) = probed
    np.testing.assert_array_equal(P, poses.positions[[0, 13, 26, 39]])


def test_which_backends_are_slow(sleepy: str) -> None:
    assert cli._slow("lp", False) and cli._slow(False, "tension-space")
    assert cli._slow("conic", "wrench-space") and cli._slow(sleepy, False)
    assert not cli._slow("cable-space", "wrench-space") and not cli._slow("twist-space", False)


def test_a_slow_sweep_moves_the_bar_about_every_second(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], sleepy: str
) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    seen = _spy(monkeypatch)
    started: list[float] = []
    chunk_size = cli._chunk_size

    def sized(*args: Any) -> int:
        chunk = chunk_size(*args)
        started.append(time.perf_counter())  # the sweep starts
        return chunk

    monkeypatch.setattr(cli, "_chunk_size", sized)
    # 40 poses of 0.02 s: 0.8 s in all; one chunk would move the bar once, at the end
    argv = ["workspace", "paper-planar", "--rts", "0.5", "--grid", "8x5", "--method", sleepy]
    assert cli.main(argv) == 0
    assert "/40" in capsys.readouterr().err
    times = np.array(started + [t for t, _ in seen])
    assert seen[-1][1] == 40 and len(seen) >= 3
    # chunks sized to CHUNK_SECONDS (0.25 s): a gap of a second leaves room for a busy machine
    assert np.diff(times).max() < 1.0


def test_the_bar_waits_for_its_delay(monkeypatch: pytest.MonkeyPatch,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.3)
    update, bar = cli._progress(100, quiet=False)
    assert update is not None
    update(10, 100)
    assert capsys.readouterr().err == ""  # before the delay: nothing drawn
    time.sleep(0.35)
    update(20, 100)
    assert "20.0/100" in capsys.readouterr().err  # after it, whatever the pose count
    bar.close()
    capsys.readouterr()  # the drawn bar cleans its line on closing
    # a short sweep closes its bar before the delay: it never draws
    update, bar = cli._progress(100, quiet=False)
    assert update is not None
    update(100, 100)
    bar.close()
    assert capsys.readouterr().err == ""


def test_no_bar_off_a_terminal_even_for_a_slow_sweep(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], sleepy: str
) -> None:
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert cli._progress(10**6, quiet=False) == (None, None)
    argv = ["workspace", "paper-planar", "--rts", "0.5", "--grid", "4x3", "--method", sleepy]
    assert cli.main(argv) == 0
    assert capsys.readouterr().err == ""


def test_library_calls_draw_nothing_unless_asked(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    # even on a terminal: a library prints only when asked to
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    r = load_robot("paper-planar")
    g = workspace.grid(REGION2)
    rws = Box([-5.0, -5.0], [5.0, 5.0])
    workspace.twist_feasible_workspace(r, g, RTS2, method="lp")
    workspace.wrench_feasible_workspace(r, g, rws, method="tension-space")
    workspace.feasible_workspace(r, g, RTS2, rws)
    workspace.sweep(r, g, [workspace.twist_condition(RTS2)], chunk_size=7)
    workspace.sweep(r, g, workspace.twist_condition(RTS2), chunk_size=7, progress=False)
    workspace.certify(r, ([0.3, 0.3], [3.2, 2.2]), [workspace.twist_condition(RTS2)],
                      min_width=0.2)
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    # asked: the bar on stderr, nothing on stdout
    workspace.sweep(r, g, workspace.twist_condition(RTS2), chunk_size=7, progress=True)
    captured = capsys.readouterr()
    assert captured.out == "" and "pose" in captured.err
