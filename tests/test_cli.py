"""The ``polycdpr`` command line, through subprocesses (``python -m polycdpr``).

The commands run concurrently in one module fixture (each is a separate Python
process), then every test inspects its own run.
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from polycdpr import twist
from polycdpr.robot import list_robots, load_robot
from polycdpr.sets import Box

BAD_ROBOT = 'format = "polycdpr-robot-1"\nname = "x"\nexit_points = [[0.0, 0.0]]\nbogus = 1\n'
HEXAGON = [[float(np.cos(t)), float(np.sin(t))]
           for t in np.linspace(0, 2 * np.pi, 6, endpoint=False)]


def _cases(tmp: Path) -> dict[str, list[str]]:
    (tmp / "bad.toml").write_text(BAD_ROBOT)
    (tmp / "hex.json").write_text(json.dumps({"vertices": HEXAGON}))
    (tmp / "afile").write_text("not a folder")
    ws = ["workspace", "paper-planar", "--rts", "1", "--limits", "1.3"]
    chk = ["check", "paper-planar", "--rts", "1"]
    return {
        # successes
        "robots": ["robots"],
        "show": ["show", "paper-planar"],
        "show_toml": ["show", "paper-planar", "--toml"],
        "check_ok": [*chk, "--pose", "1.75,0.5", "--limits", "1.3"],
        "check_no": [*chk, "--pose", "1,1"],
        "check_cross": [*chk, "--pose", "1.75,0.5", "--cross-check"],
        "check_twist_space": [*chk, "--pose", "1.75,0.5", "--method", "twist-space"],
        "check_hexagon": ["check", "paper-planar", "--rts", str(tmp / "hex.json"),
                          "--pose", "1.75,0.5", "--limits", "1.3"],
        "check_spatial": ["check", "cogiro", "--pose", "0,0,1,0,0,0.1", "--rts", "0.01",
                          "--limits", "1"],
        "ws_npz": [*ws, "--grid", "30x20", "--out", str(tmp / "ws.npz"),
                   "--plot", str(tmp / "ws.png")],
        "ws_csv": [*ws, "--grid", "0.5:3:6,0.2:1:5", "--out", str(tmp / "ws.csv"),
                   "--method", "twist-space"],
        "paper": ["paper", "--out", str(tmp / "figs"), "--grid", "6x4", "--dpi", "30"],
        # errors: exit status 2, one line on stderr
        "e_no_command": [],
        "e_unknown_command": ["frobnicate"],
        "e_unknown_robot": ["show", "no-such-robot"],
        "e_bad_robot_file": ["show", str(tmp / "bad.toml")],
        "e_missing_option": ["check", "paper-planar", "--rts", "1"],
        "e_unknown_option": ["robots", "--colour"],
        "e_bad_method": [*chk, "--pose", "1,1", "--method", "magic"],
        "e_bad_set": [*chk, "--pose", "1,1", "--limits", "1:0,0:1,0:1"],
        "e_set_count": [*chk, "--pose", "1,1", "--limits", "1,2"],
        "e_set_text": ["check", "paper-planar", "--rts", "fast", "--pose", "1,1"],
        "e_set_file": ["check", "paper-planar", "--rts", str(tmp / "none.json"),
                       "--pose", "1,1"],
        "e_pose_text": [*chk, "--pose", "1,b"],
        "e_pose_count": [*chk, "--pose", "1"],
        "e_pose_on_exit_point": [*chk, "--pose", "0,0"],
        "e_orientation": [*ws, "--grid", "4x4", "--orientation", "0.1"],
        "e_grid": [*ws, "--grid", "5xq"],
        "e_grid_exit_point": [*ws, "--grid", "0:3.5:5,0:2.5:5"],
        "e_out_suffix": [*ws, "--grid", "4x4", "--out", str(tmp / "ws.txt")],
        "e_out_dir": [*ws, "--grid", "4x4", "--out", str(tmp / "no" / "dir" / "ws.npz")],
        "e_plot_spatial": ["workspace", "cogiro", "--rts", "0.1", "--limits", "1",
                           "--grid", "2x2x2", "--plot", str(tmp / "c.png")],
        "e_paper_out": ["paper", "--out", str(tmp / "afile")],
        "e_paper_grid": ["paper", "--out", str(tmp / "g"), "--grid", "1x5"],
        "e_paper_dpi": ["paper", "--out", str(tmp / "g"), "--dpi", "5"],
        # help on every subcommand
        "h_main": ["--help"],
        **{f"h_{c}": [c, "--help"] for c in ("paper", "robots", "show", "check", "workspace")},
    }


def _run(argv: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "polycdpr", *argv], capture_output=True,
                          text=True, timeout=180)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory
         ) -> tuple[Path, dict[str, subprocess.CompletedProcess[str]]]:
    tmp = tmp_path_factory.mktemp("cli")
    cases = _cases(tmp)
    with ThreadPoolExecutor(max_workers=4) as pool:
        done = dict(zip(cases, pool.map(_run, cases.values()), strict=True))
    return tmp, done


def _errors(runs_: dict[str, subprocess.CompletedProcess[str]]) -> list[str]:
    return [k for k in runs_ if k.startswith("e_")]


def test_every_error_is_one_line_with_status_2(runs) -> None:  # type: ignore[no-untyped-def]
    _, r = runs
    names = _errors(r)
    assert len(names) >= 20
    for name in names:
        p = r[name]
        lines = p.stderr.splitlines()
        assert p.returncode == 2, (name, p.returncode, p.stderr)
        assert len(lines) == 1, (name, p.stderr)
        assert lines[0].startswith("polycdpr: error: "), (name, p.stderr)
        assert "Traceback" not in p.stderr and p.stdout == "", name


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("e_unknown_robot", ["no-such-robot", "paper-planar"]),
        ("e_bad_robot_file", ["bad.toml"]),
        ("e_missing_option", ["--pose"]),
        ("e_bad_method", ["magic"]),
        ("e_bad_set", ["--limits", "lo > hi"]),
        ("e_set_count", ["--limits", "expected 3"]),
        ("e_set_text", ["--rts", "'fast'"]),
        ("e_set_file", ["none.json"]),
        ("e_pose_text", ["--pose", "'b'"]),
        ("e_pose_count", ["--pose", "expected 2"]),
        ("e_pose_on_exit_point", ["zero length"]),
        ("e_orientation", ["orientation"]),
        ("e_grid", ["--grid"]),
        ("e_out_suffix", [".npz or .csv"]),
        ("e_out_dir", ["no such folder"]),
        ("e_plot_spatial", ["planar"]),
        ("e_paper_out", ["afile", "not a folder"]),
        ("e_paper_dpi", ["--dpi"]),
        ("e_paper_grid", ["--grid", "NXxNY"]),
    ],
)
def test_error_messages_say_what_is_wrong(runs, name: str, words: list[str]) -> None:  # type: ignore[no-untyped-def]
    msg = runs[1][name].stderr
    for w in words:
        assert w in msg, (name, msg)


def test_help_on_every_subcommand(runs) -> None:  # type: ignore[no-untyped-def]
    r = runs[1]
    for name in [k for k in r if k.startswith("h_")]:
        assert r[name].returncode == 0, name
        assert r[name].stdout.startswith("usage: polycdpr"), name
    assert "--rts" in r["h_check"].stdout and "--grid" in r["h_workspace"].stdout
    for c in ("paper", "robots", "show", "check", "workspace"):
        assert c in r["h_main"].stdout


def test_robots_lists_the_bundled_robots(runs) -> None:  # type: ignore[no-untyped-def]
    p = runs[1]["robots"]
    assert p.returncode == 0 and p.stderr == ""
    assert [line.split()[0] for line in p.stdout.splitlines()] == list_robots()


def test_show_and_show_toml_round_trip(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    assert r["show"].returncode == 0
    assert "paper-planar" in r["show"].stdout and "assumption" in r["show"].stdout
    path = tmp / "round.toml"
    path.write_text(r["show_toml"].stdout)
    again = load_robot(str(path))
    np.testing.assert_array_equal(again.exit_points, load_robot("paper-planar").exit_points)


def _margins(stdout: str) -> dict[str, float]:
    out = {}
    for line in stdout.splitlines():
        if " margin " in line and not line.startswith(" "):
            out[line.split()[0]] = float(line.split(" margin ")[1].split()[0])
    return out


def test_check_feasible_and_not(runs) -> None:  # type: ignore[no-untyped-def]
    r = runs[1]
    robot = load_robot("paper-planar")
    rts = Box([-1.0, -1.0], [1.0, 1.0])
    acvs = Box([-1.3] * 3, [1.3] * 3)
    ok, no = r["check_ok"], r["check_no"]
    assert ok.returncode == 0 and "twist feasible" in ok.stdout and "violation" not in ok.stdout
    want = twist.twist_feasible(robot.jacobian([1.75, 0.5]), rts, acvs).margin
    assert _margins(ok.stdout)["cable-space"] == pytest.approx(want, rel=1e-5)
    assert no.returncode == 1 and "NOT twist feasible" in no.stdout
    # at (1, 1) cable 1 is at 45 degrees: it needs sqrt(2) m/s, 1.3 is available
    assert "violation: cable 1 max limit exceeded by 0.114214" in no.stdout
    assert _margins(no.stdout)["cable-space"] == pytest.approx(1.3 - np.sqrt(2), rel=1e-5)


def test_check_cross_check_and_methods(runs) -> None:  # type: ignore[no-untyped-def]
    r = runs[1]
    cross = r["check_cross"]
    assert cross.returncode == 0
    m = _margins(cross.stdout)
    assert set(m) == set(twist.BACKENDS.names())
    assert len(set(np.round(list(m.values()), 5))) == 1
    assert "backends agree" in cross.stdout
    assert set(_margins(r["check_twist_space"].stdout)) == {"twist-space"}
    hexa = r["check_hexagon"]
    assert hexa.returncode == 0 and "VPolytope" in hexa.stdout
    spatial = r["check_spatial"]
    assert spatial.returncode == 0, spatial.stderr
    assert "box [-1, 1]^8" in spatial.stdout


def test_workspace_npz_plot_and_summary(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["ws_npz"]
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""  # no progress bar when stderr is not a terminal
    data = np.load(tmp / "ws.npz")
    assert data["positions"].shape == (600, 2) and tuple(data["shape"]) == (30, 20)
    frac = float(data["feasible"].mean())
    assert f"feasible fraction: {frac:.4f}" in p.stdout
    n_comp = len(set(data["labels"][data["labels"] >= 0].tolist()))
    assert f"connected components: {n_comp}" in p.stdout
    # the MRCV file column against the closed form |d_x| + |d_y| of a point mass
    a = load_robot("paper-planar").exit_points
    d = a[None] - data["positions"][:, None]
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    np.testing.assert_allclose(data["mrcv"], np.abs(d).sum(axis=2), rtol=1e-12)
    assert (tmp / "ws.png").stat().st_size > 5000


def test_workspace_csv(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    assert r["ws_csv"].returncode == 0, r["ws_csv"].stderr
    lines = (tmp / "ws.csv").read_text().splitlines()
    assert lines[0] == "x,y,feasible,margin,component,mrcv_1,mrcv_2,mrcv_3"
    rows = np.loadtxt(tmp / "ws.csv", delimiter=",", skiprows=1)
    assert rows.shape == (30, 8)
    np.testing.assert_allclose(np.unique(rows[:, 0]), np.linspace(0.5, 3, 6))
    assert set(np.unique(rows[:, 2])) <= {0.0, 1.0}
    np.testing.assert_array_equal(rows[:, 2] == 1, rows[:, 3] >= 0)


def test_paper_command(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["paper"]
    assert p.returncode == 0, p.stderr
    assert "statements hold" in p.stdout
    for k in (3, 4, 5, 6):
        assert (tmp / "figs" / f"fig{k}.png").stat().st_size > 3000


def test_main_in_process_and_progress(monkeypatch: pytest.MonkeyPatch, capsys) -> None:  # type: ignore[no-untyped-def]
    from polycdpr import cli

    assert cli.main(["robots"]) == 0
    assert "paper-planar" in capsys.readouterr().out
    assert cli.main(["show", "nope"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    # the progress bar: off when quiet or small or not a terminal, a callback otherwise
    assert cli._progress(10**6, quiet=True) == (None, None)
    assert cli._progress(10, quiet=False) == (None, None)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    update, bar = cli._progress(10**6, quiet=False)
    assert update is not None
    update(5000, 10**6)
    assert bar.n == 5000
    bar.close()
