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
from typing import Any

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import polycdpr
from polycdpr import twist, workspace, wrench
from polycdpr.feasibility import Feasibility
from polycdpr.robot import list_robots, load_robot
from polycdpr.sets import Box, VPolytope

BAD_ROBOT = 'format = "polycdpr-robot-1"\nname = "x"\nexit_points = [[0.0, 0.0]]\nbogus = 1\n'
HEXAGON = [[float(np.cos(t)), float(np.sin(t))]
           for t in np.linspace(0, 2 * np.pi, 6, endpoint=False)]
# a point mass in a square frame, without tension limits or mass
NO_TENSIONS = ('format = "polycdpr-robot-1"\nname = "bare"\nmotion_pattern = "2T"\n'
               'exit_points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n'
               '[units]\nlength = "m"\nvelocity = "m/s"\nforce = "N"\nmass = "kg"\n')
# a point mass hung from four exit points all at one height, with no workspace_bounds
CEILING = ('format = "polycdpr-robot-1"\nname = "ceiling"\nmotion_pattern = "3T"\n'
           'exit_points = [[0.0, 0.0, 3.0], [4.0, 0.0, 3.0], [4.0, 4.0, 3.0], [0.0, 4.0, 3.0]]\n'
           'velocity_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]\n'
           '[units]\nlength = "m"\nvelocity = "m/s"\nforce = "N"\nmass = "kg"\n')
# required wrenches (N) of a planar point mass: up to 20 N up, 10 N sideways
QUAD = [[-10.0, 0.0], [10.0, 0.0], [10.0, 20.0], [-10.0, 20.0]]
#: the wrench cases: cogiro at its centre, 2 m high, with its weight
COG = ["wrench", "cogiro", "--pose", "0,0,2,0,0,0", "--gravity"]
KNTU_WS = ["workspace", "kntu-planar", "--grid", "12x10", "--rws", "5,0.5", "--gravity"]


def _cases(tmp: Path) -> dict[str, list[str]]:
    (tmp / "bad.toml").write_text(BAD_ROBOT)
    (tmp / "hex.json").write_text(json.dumps({"vertices": HEXAGON}))
    (tmp / "afile").write_text("not a folder")
    (tmp / "bare.toml").write_text(NO_TENSIONS)
    (tmp / "ceiling.toml").write_text(CEILING)
    (tmp / "binary.toml").write_bytes(b"\xff\xfe\x00robot")
    (tmp / "folder.npz").mkdir()
    (tmp / "quad.json").write_text(json.dumps({"vertices": QUAD}))
    # x <= 1 and x >= 2: no point; |x| <= 1 alone: a slab
    (tmp / "empty.json").write_text(json.dumps({"A": [[1, 0], [-1, 0]], "b": [1, -2]}))
    (tmp / "slab.json").write_text(json.dumps({"A": [[1, 0], [-1, 0]], "b": [1, 1]}))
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
        "check_spatial": ["check", "cogiro", "--pose", "0,0,1,0,0,0.1", "--rts", "0.01,0.01",
                          "--limits", "1"],
        "check_angle": ["check", "kntu-planar", "--pose", "0,0,0.1", "--rts", "0.1,0.1"],
        "check_zero_limits": [*chk, "--pose", "1.75,0.5", "--limits", "0"],
        "wr_zero": ["wrench", "paper-planar", "--pose", "1.75,0.5", "--rws", "0",
                    "--tensions", "0:0"],
        "ws_orientation": ["workspace", "kntu-planar", "--rts", "0.1,0.1", "--grid", "3x3",
                           "--orientation", "0.2"],
        "ws_upper_npz": [*ws, "--grid", "3x3", "--out", str(tmp / "UP.NPZ")],
        "ws_npz": [*ws, "--grid", "30x20", "--out", str(tmp / "ws.npz"),
                   "--plot", str(tmp / "ws.png")],
        "ws_csv": [*ws, "--grid", "0.5:3:6,0.2:1:5", "--out", str(tmp / "ws.csv"),
                   "--method", "twist-space"],
        "paper": ["paper", "--out", str(tmp / "figs"), "--grid", "6x4", "--dpi", "30"],
        "wr_ok": [*COG, "--rws", "100,20", "--distribution", "lp"],
        "wr_cross": [*COG, "--rws", "100,20", "--cross-check", "--distribution", "qp"],
        "wr_no": ["wrench", "cogiro", "--pose", "0,0,2", "--orientation", "0,0,0.1",
                  "--rws", "3000,20", "--gravity"],
        "wr_tension_no": [*COG, "--rws", "3000,20", "--method", "tension-space"],
        "wr_planar": ["wrench", "paper-planar", "--pose", "1.75,0.5", "--rws",
                      str(tmp / "quad.json"), "--tensions", "0:100,0:50,0:80",
                      "--distribution", "qp"],
        "wr_planar_no": ["wrench", "paper-planar", "--pose", "1.75,0.5", "--rws", "80",
                         "--distribution", "lp"],
        "ws_wrench": [*KNTU_WS, "--wrench", "--out", str(tmp / "wr.csv"),
                      "--plot", str(tmp / "wr.png")],
        "ws_wrench_spatial": ["workspace", "cogiro", "--wrench", "--rws", "100,20", "--gravity",
                              "--grid=-3:3:4,-2:2:3,1:3:3", "--out", str(tmp / "cg.npz")],
        "ws_combined": [*KNTU_WS, "--wrench", "--twist", "--rts", "0.5,0.5,1.5",
                        "--out", str(tmp / "both.npz"), "--plot", str(tmp / "both.png")],
        "ws_combined_csv": [*KNTU_WS, "--twist", "--wrench", "--rts", "0.5,0.5,1.5",
                            "--wrench-method", "tension-space", "--out", str(tmp / "both.csv")],
        # errors: exit status 2, one line on stderr
        "e_no_command": [],
        "e_unknown_command": ["frobnicate"],
        "e_unknown_robot": ["show", "no-such-robot"],
        "e_bad_robot_file": ["show", str(tmp / "bad.toml")],
        "e_missing_option": ["check", "paper-planar", "--rts", "1"],
        "e_unknown_option": ["robots", "--colour"],
        "e_bad_method": [*chk, "--pose", "1,1", "--method", "magic"],
        "e_tol_negative": [*chk, "--pose", "1,1", "--tol=-1e-9"],
        "e_tol_nan": ["wrench", "paper-planar", "--pose", "1,1", "--rws", "1", "--tol", "nan"],
        "e_rts_empty": [*chk, "--pose", "1,1", "--rts", str(tmp / "empty.json")],
        "e_rts_unbounded": [*chk, "--pose", "1,1", "--rts", str(tmp / "slab.json")],
        "e_rws_empty": ["wrench", "paper-planar", "--pose", "1,1", "--rws",
                        str(tmp / "empty.json")],
        "e_rws_unbounded": ["workspace", "paper-planar", "--wrench", "--grid", "3x3", "--rws",
                            str(tmp / "slab.json")],
        "e_binary_robot_file": ["show", str(tmp / "binary.toml")],
        "e_out_is_folder": [*ws, "--grid", "3x3", "--out", str(tmp / "folder.npz")],
        "e_method_typo": [*chk, "--pose", "1,1", "--method", "cable-spase"],
        "e_ws_method_typo": [*ws, "--grid", "4x4", "--method", "twist-spce"],
        "e_bad_set": [*chk, "--pose", "1,1", "--limits", "1:0,0:1,0:1"],
        "e_set_count": [*chk, "--pose", "1,1", "--limits", "1,2"],
        "e_set_text": ["check", "paper-planar", "--rts", "fast", "--pose", "1,1"],
        "e_set_file": ["check", "paper-planar", "--rts", str(tmp / "none.json"),
                       "--pose", "1,1"],
        "e_pose_text": [*chk, "--pose", "1,b"],
        "e_pose_count": [*chk, "--pose", "1"],
        "e_pose_on_exit_point": [*chk, "--pose", "0,0"],
        "e_wr_pose_on_exit_point": ["wrench", "paper-planar", "--pose", "3.5,0", "--rws", "1"],
        "e_orientation": [*ws, "--grid", "4x4", "--orientation", "0.1"],
        "e_grid": [*ws, "--grid", "5xq"],
        "e_grid_exit_point": [*ws, "--grid", "0:3.5:5,0:2.5:5"],
        # a few digits too many: was a MemoryError traceback (7 TiB asked of linspace)
        # a robot whose exit points all lie at one height: 4x4x4 cells over them
        # swept the ceiling (every pose infeasible, no error)
        "e_grid_flat_frame": ["workspace", str(tmp / "ceiling.toml"), "--rts", "0.1",
                              "--grid", "4x4x4"],
        "e_grid_huge": [*ws, "--grid", "0:1:1000000000000,0:1:2"],
        "e_out_suffix": [*ws, "--grid", "4x4", "--out", str(tmp / "ws.txt")],
        "e_out_dir": [*ws, "--grid", "4x4", "--out", str(tmp / "no" / "dir" / "ws.npz")],
        "e_plot_3d_planar": [*ws, "--grid", "4x4", "--plot-3d", "--plot", str(tmp / "c.png")],
        "e_paper_out": ["paper", "--out", str(tmp / "afile")],
        "e_paper_grid": ["paper", "--out", str(tmp / "g"), "--grid", "1x5"],
        "e_paper_dpi": ["paper", "--out", str(tmp / "g"), "--dpi", "5"],
        "e_wr_no_mass": ["wrench", "paper-planar", "--pose", "1,1", "--rws", "1", "--gravity"],
        "e_wr_rws_dim": [*COG, "--rws", "1,2,3"],
        "e_wr_rws_file_dim": ["wrench", "kntu-planar", "--pose", "0,0,0",
                              "--rws", str(tmp / "hex.json")],
        "e_wr_method": [*COG, "--rws", "1", "--method", "magic"],
        "e_wr_method_and_cross": [*COG, "--rws", "1", "--method", "tension-space",
                                  "--cross-check"],
        "e_wr_tensions_number": [*COG, "--rws", "1,1", "--tensions", "500"],
        "e_wr_tensions_negative": [*COG, "--rws", "1,1", "--tensions=-1:500"],
        "e_wr_tensions_count": [*COG, "--rws", "1,1", "--tensions", "0:1,0:2"],
        "e_wr_no_tension_limits": ["wrench", str(tmp / "bare.toml"), "--pose", "0.5,0.5",
                                   "--rws", "1"],
        "e_wr_distribution": [*COG, "--rws", "1,1", "--distribution", "l1"],
        "e_wr_pose_and_orientation": [*COG, "--rws", "1,1", "--orientation", "0,0,0"],
        "e_wr_orientation_planar": ["wrench", "paper-planar", "--pose", "1,1",
                                    "--orientation", "0.1", "--rws", "1"],
        "e_wr_no_rws": ["wrench", "cogiro", "--pose", "0,0,2,0,0,0"],
        "e_ws_wrench_no_rws": ["workspace", "kntu-planar", "--wrench", "--grid", "4x4"],
        "e_ws_rws_without_wrench": [*ws, "--grid", "4x4", "--rws", "1"],
        "e_ws_gravity_without_wrench": [*ws, "--grid", "4x4", "--gravity"],
        "e_ws_rts_without_twist": ["workspace", "kntu-planar", "--wrench", "--rws", "1",
                                   "--rts", "1", "--grid", "4x4"],
        "e_ws_no_rts": ["workspace", "paper-planar", "--grid", "4x4"],
        "e_ws_gravity_no_mass": ["workspace", "paper-planar", "--wrench", "--rws", "1",
                                 "--gravity", "--grid", "4x4"],
        "e_ws_wrench_method": [*KNTU_WS, "--wrench", "--wrench-method", "magic"],
        "e_ws_rws_dim": ["workspace", "kntu-planar", "--wrench", "--rws", "1,2,3,4",
                         "--grid", "4x4"],
        # help on every subcommand
        "h_main": ["--help"],
        **{f"h_{c}": [c, "--help"]
           for c in ("paper", "robots", "show", "check", "wrench", "workspace")},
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
        ("e_tol_negative", ["argument --tol", "'-1e-9' must be a finite number >= 0"]),
        ("e_tol_nan", ["argument --tol", "'nan'"]),
        ("e_rts_empty", ["--rts: the set", "empty.json", "is empty"]),
        ("e_rts_unbounded", ["--rts: the set", "slab.json", "is unbounded"]),
        ("e_rws_empty", ["--rws: the set", "empty.json", "is empty"]),
        ("e_rws_unbounded", ["--rws: the set", "slab.json", "is unbounded"]),
        ("e_binary_robot_file", ["binary.toml", "not a robot file", "UTF-8"]),
        ("e_out_is_folder", ["--out", "folder.npz", "is a folder"]),
        ("e_method_typo", ["--method: 'cable-spase'", "twist feasibility backend",
                           "did you mean 'cable-space'?"]),
        ("e_ws_method_typo", ["--method: 'twist-spce'", "did you mean 'twist-space'?"]),
        ("e_wr_method", ["--method: 'magic'", "wrench feasibility backend"]),
        ("e_ws_wrench_method", ["--wrench-method: 'magic'"]),
        ("e_bad_set", ["--limits", "lo > hi"]),
        ("e_set_count", ["--limits", "expected 3"]),
        ("e_set_text", ["--rts", "'fast'"]),
        ("e_set_file", ["none.json"]),
        ("e_pose_text", ["--pose", "'b'"]),
        ("e_pose_count", ["--pose", "expected 2"]),
        ("e_pose_on_exit_point", ["--pose: cable 1 has zero length at (0, 0)"]),
        ("e_wr_pose_on_exit_point", ["--pose: cable 2 has zero length at (3.5, 0)"]),
        ("e_orientation", ["orientation"]),
        ("e_grid", ["--grid"]),
        ("e_grid_exit_point", ["--grid: the pose (0, 0) puts", "cable 1 on its exit point"]),
        ("e_grid_flat_frame", ["--grid", "'ceiling'", "workspace_bounds", "along z",
                               "lo:hi:n"]),
        ("e_grid_huge", ["--grid", "poses, more than 100,000,000"]),
        ("e_out_suffix", [".npz or .csv"]),
        ("e_out_dir", ["no such folder"]),
        ("e_plot_3d_planar", ["--plot-3d", "planar"]),
        ("e_paper_out", ["afile", "not a folder"]),
        ("e_paper_dpi", ["--dpi"]),
        ("e_paper_grid", ["--grid", "NXxNY"]),
        ("e_wr_no_mass", ["--gravity", "paper-planar", "no mass"]),
        ("e_wr_rws_dim", ["--rws", "'1,2,3'", "expected 6", "forces N, moments N·m"]),
        ("e_wr_rws_file_dim", ["--rws", "hex.json", "2-D, expected 3-D"]),
        ("e_wr_method", ["magic", "wrench-space", "tension-space"]),
        ("e_wr_method_and_cross", ["--cross-check", "not allowed with", "--method"]),
        ("e_wr_tensions_number", ["--tensions", "'500' is not a range", "0:500"]),
        ("e_wr_tensions_negative", ["--tensions", "negative tension"]),
        ("e_wr_tensions_count", ["--tensions", "expected 8"]),
        ("e_wr_no_tension_limits", ["'bare'", "no tension limits", "--tensions"]),
        ("e_wr_distribution", ["--distribution", "'l1'", "lp", "qp"]),
        ("e_wr_pose_and_orientation", ["--pose", "expected 3 (x,y,z)"]),
        ("e_wr_orientation_planar", ["paper-planar", "no orientation"]),
        ("e_wr_no_rws", ["--rws"]),
        ("e_ws_wrench_no_rws", ["--wrench needs --rws"]),
        ("e_ws_rws_without_wrench", ["--rws", "add --wrench"]),
        ("e_ws_gravity_without_wrench", ["--gravity", "add --wrench"]),
        ("e_ws_rts_without_twist", ["--rts", "add --twist"]),
        ("e_ws_no_rts", ["--rts is required", "--wrench"]),
        ("e_ws_gravity_no_mass", ["--gravity", "no mass"]),
        ("e_ws_wrench_method", ["magic", "wrench-space"]),
        ("e_ws_rws_dim", ["--rws", "expected 3"]),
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
    for opt in ("--rws", "--tensions", "--gravity", "--cross-check", "--distribution",
                "N·m"):
        assert opt in r["h_wrench"].stdout, opt
    for opt in ("--wrench", "--twist", "--rws", "--wrench-method", "combined"):
        assert opt in r["h_workspace"].stdout, opt
    for c in ("paper", "robots", "show", "check", "wrench", "workspace"):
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
    # the default checks of a polytope RTS: two closed forms and the LP
    assert set(m) == set(twist.DEFAULT_CHECKS[True])
    assert len(set(np.round(list(m.values()), 5))) == 1
    assert "backends agree" in cross.stdout
    assert set(_margins(r["check_twist_space"].stdout)) == {"twist-space"}
    hexa = r["check_hexagon"]
    assert hexa.returncode == 0 and "VPolytope" in hexa.stdout
    spatial = r["check_spatial"]
    assert spatial.returncode == 0, spatial.stderr
    # the orientation as 'wrench' prints it: no '-0.' entries (R[2, 0] = -sin(pitch) = -0)
    assert "orientation [[0.995004, -0.0998334, 0], [0.0998334, 0.995004, 0], " \
        "[0, 0, 1]]\n" in spatial.stdout, spatial.stdout
    angle = r["check_angle"]
    assert "at (0, 0), orientation 0.1 rad\n" in angle.stdout, angle.stdout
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
    # the file carries its setting: robot, sets, limits, method, version, the command
    back = workspace.WorkspaceResult.load(tmp / "ws.npz")
    meta = back.metadata
    assert meta["robot"]["name"] == "paper-planar" and meta["robot"]["source"]
    assert meta["polycdpr_version"] == polycdpr.__version__
    (cond,) = meta["conditions"]
    assert cond["method"] == "cable-space" and cond["kind"] == "twist"
    assert cond["rts"]["type"] == "Box" and cond["rts"]["hi"] == [1.0, 1.0]
    assert cond["acvs"]["hi"] == [1.3] * len(cond["acvs"]["lo"])  # --limits 1.3
    assert meta["command"]["options"]["grid"] == "30x20"
    np.testing.assert_array_equal(back.feasible, data["feasible"])
    assert back.grid is not None and back.grid.shape == (30, 20)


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
    assert lines[1] == '# format: "polycdpr-workspace-result/1"'  # then the metadata
    back = workspace.WorkspaceResult.load(tmp / "ws.csv")
    assert back.method == "twist-space" and back.metadata["robot"]["name"] == "paper-planar"
    np.testing.assert_array_equal(back.feasible, rows[:, 2] == 1)
    np.testing.assert_array_equal(back.mrcv, rows[:, 5:])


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


# --------------------------------------------------------------------------- wrench


def _value(stdout: str, prefix: str) -> float:
    (line,) = [ln for ln in stdout.splitlines() if ln.startswith(prefix)]
    return float(line[len(prefix):].split()[0])


def _numbers(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.strip().strip("()").split(",")])


def _cogiro(orientation: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, Box]:
    robot = load_robot("cogiro")
    R = np.eye(3) if orientation is None else orientation
    W = robot.wrench_matrix([0.0, 0.0, 2.0], R)
    g = robot.gravity_wrench([0.0, 0.0, 2.0], R)
    assert robot.tension_limits is not None
    return W, g, Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])


def _tau(dist: wrench.TensionDistribution) -> np.ndarray:
    assert dist.tensions is not None, dist.reason
    return dist.tensions


def _tensions_printed(stdout: str) -> np.ndarray:
    lines = stdout.splitlines()
    (k,) = [i for i, ln in enumerate(lines) if ln.startswith("tension distribution")]
    items = lines[k + 1].strip().removesuffix(" N").split(", ")
    return np.array([float(it.split(": ")[1]) for it in items])


def test_wrench_feasible_margins_and_lp_distribution(runs) -> None:  # type: ignore[no-untyped-def]
    p = runs[1]["wr_ok"]
    assert p.returncode == 0, p.stderr
    W, g, T = _cogiro()
    rws = Box([-100.0] * 3 + [-20.0] * 3, [100.0] * 3 + [20.0] * 3)
    assert "RWS:      [-100, 100]^3 (forces, N) x [-20, 20]^3 (moments, N·m)" in p.stdout
    assert "tensions: box [100, 5000]^8 N" in p.stdout
    assert "external: weight of 91.058 kg, w_e = (0, 0, -893.279," in p.stdout
    cap = wrench.capacity_margin(W, rws, T, external_wrench=g)
    assert cap > 0
    assert _value(p.stdout, "capacity margin: ") == pytest.approx(cap, rel=1e-5)
    assert "(N along force directions, N·m along moment directions)" in p.stdout
    assert _margins(p.stdout) == {"wrench-space": pytest.approx(cap, rel=1e-5)}
    assert "violation" not in p.stdout
    # one tension vector for the weight (the RWS is centred on 0): in bounds, balancing
    # the weight, and of the minimum 1-norm the library finds (the LP optimum need not be
    # unique, its value is)
    tau = _tensions_printed(p.stdout)
    assert np.all(tau >= 100 * (1 - 1e-5)) and np.all(tau <= 5000)
    np.testing.assert_allclose(W @ tau + g, 0.0, atol=1e-5 * 5000 * 8)
    best = wrench.tension_distribution(W, g, T, method="lp")
    assert tau.sum() == pytest.approx(_tau(best).sum(), rel=1e-5)


def test_wrench_cross_check_and_qp_distribution(runs) -> None:  # type: ignore[no-untyped-def]
    p = runs[1]["wr_cross"]
    assert p.returncode == 0, p.stderr
    W, g, T = _cogiro()
    rws = Box([-100.0] * 3 + [-20.0] * 3, [100.0] * 3 + [20.0] * 3)
    want = {n: wrench.wrench_feasible(W, rws, T, method=n, external_wrench=g).margin
            for n in wrench.DEFAULT_CHECKS[True]}
    got = _margins(p.stdout)
    assert set(got) == set(want)
    for name in want:
        assert got[name] == pytest.approx(want[name], rel=1e-5), name
    assert "(N, tension margin)" in p.stdout and "(capacity margin)" in p.stdout
    assert f"cross-check: {len(want)} backends agree" in p.stdout
    qp = wrench.tension_distribution(W, g, T, method="qp")  # unique: a strictly convex QP
    np.testing.assert_allclose(_tensions_printed(p.stdout), _tau(qp), rtol=1e-5)


def _facet_excess(W: np.ndarray, T: Box, cables: list[int], q: np.ndarray) -> float:
    """Independent oracle: how far q (a wrench the cables must produce) lies beyond the
    AWS facet spanned by the wrenches of ``cables`` (the larger of its two sides)."""
    Ws = W[:, np.array(cables) - 1]
    nrm = np.linalg.svd(Ws.T)[2][-1]  # unit normal to the cable wrenches of the subset
    c = W @ (T.lo + T.hi) / 2
    half = np.abs(nrm @ W @ np.diag((T.hi - T.lo) / 2)).sum()
    return max(s * nrm @ (q - c) - half for s in (1.0, -1.0))


def test_wrench_not_feasible_names_facets_and_wrenches(runs) -> None:  # type: ignore[no-untyped-def]
    from polycdpr.robot.rotations import rotation_from_rpy

    p = runs[1]["wr_no"]
    assert p.returncode == 1, p.stderr
    assert "NOT wrench feasible" in p.stdout
    R = rotation_from_rpy(0.0, 0.0, 0.1)
    W, g, T = _cogiro(R)
    rws = Box([-3000.0] * 3 + [-20.0] * 3, [3000.0] * 3 + [20.0] * 3)
    res = wrench.wrench_feasible(W, rws, T, external_wrench=g)
    assert isinstance(res, Feasibility)
    assert _margins(p.stdout)["wrench-space"] == pytest.approx(res.margin, rel=1e-5)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("  violation (wrench-space)")]
    assert len(lines) == 10
    assert f"... and {len(res.violations) - 10} more violations" in p.stdout
    for line, v in zip(lines, res.violations, strict=False):
        head, at = line.split(" at required wrench ")
        cables = [int(c) for c in head.split("{")[1].split("}")[0].split(",")]
        assert len(cables) == 5 and head.split("AWS facet ")[1][0] in "+-"
        w = _numbers(at)
        np.testing.assert_allclose(w, v.point, rtol=1e-5)
        excess = float(head.split("exceeded by ")[1].split()[0])
        assert excess == pytest.approx(v.excess, rel=1e-5)
        # the printed facet and wrench, checked without the library's facet code
        assert _facet_excess(W, T, cables, -(w + g)) == pytest.approx(excess, rel=1e-4)


def test_wrench_tension_space_violations(runs) -> None:  # type: ignore[no-untyped-def]
    p = runs[1]["wr_tension_no"]
    assert p.returncode == 1, p.stderr
    W, g, T = _cogiro()
    rws = Box([-3000.0] * 3 + [-20.0] * 3, [3000.0] * 3 + [20.0] * 3)
    res = wrench.wrench_feasible(W, rws, T, method="tension-space", external_wrench=g)
    assert isinstance(res, Feasibility)
    assert _margins(p.stdout) == {"tension-space": pytest.approx(res.margin, rel=1e-5)}
    v = res.violations[0]
    first = next(ln for ln in p.stdout.splitlines() if ln.startswith("  violation"))
    assert f"cable {v.constraint + 1} {v.limit} tension limit exceeded by " in first
    assert _value(first, f"  violation (tension-space): cable {v.constraint + 1} {v.limit} "
                  "tension limit exceeded by ") == pytest.approx(v.excess, rel=1e-5)
    # the capacity margin is printed whatever the backend, and agrees in sign
    cap = _value(p.stdout, "capacity margin: ")
    assert cap < 0 and cap == pytest.approx(wrench.capacity_margin(W, rws, T, g), rel=1e-5)


def test_wrench_planar_file_rws_and_per_cable_tensions(runs) -> None:  # type: ignore[no-untyped-def]
    r = runs[1]
    p = r["wr_planar"]
    assert p.returncode == 0, p.stderr
    robot = load_robot("paper-planar")
    W = robot.wrench_matrix([1.75, 0.5])
    T = Box([0.0] * 3, [100.0, 50.0, 80.0])
    rws = VPolytope(QUAD)
    cap = wrench.capacity_margin(W, rws, T)
    # independent oracle: the AWS as the hull of the images of the 8 tension box corners
    corners = np.array(np.meshgrid(*[[0.0, h] for h in (100.0, 50.0, 80.0)])).reshape(3, -1).T
    hull = ConvexHull(corners @ W.T)
    q = -np.array(QUAD)  # the wrenches the cables must produce
    by_hull = (-hull.equations[:, 2] - (hull.equations[:, :2] @ q.T).max(axis=1)).min()
    assert cap == pytest.approx(by_hull, rel=1e-9) and cap > 0
    assert "RWS:      VPolytope in R^2 (N)" in p.stdout
    assert "tensions: box [0, 100] x [0, 50] x [0, 80] N" in p.stdout
    assert "external: none" in p.stdout
    assert _value(p.stdout, "capacity margin: ") == pytest.approx(cap, rel=1e-5)
    assert " (N)\n" in p.stdout  # no moments: newtons
    # the nominal wrench is the vertex mean (0, 10); its QP tensions balance it
    assert "for w = (0, 10):" in p.stdout
    tau = _tensions_printed(p.stdout)
    np.testing.assert_allclose(W @ tau + [0.0, 10.0], 0.0, atol=1e-3)
    np.testing.assert_allclose(tau, _tau(wrench.tension_distribution(W, [0.0, 10.0], T, "qp")),
                               rtol=1e-5, atol=1e-6)
    # 80 N in every direction is too much for 100 N cables at (1.75, 0.5)
    no = r["wr_planar_no"]
    assert no.returncode == 1 and "NOT wrench feasible" in no.stdout
    cap_no = wrench.capacity_margin(W, Box([-80.0] * 2, [80.0] * 2),
                                    Box([0.0] * 3, [100.0] * 3))
    assert _value(no.stdout, "capacity margin: ") == pytest.approx(cap_no, rel=1e-5)
    assert "AWS facet +n of cables {" in no.stdout or "AWS facet -n of cables {" in no.stdout


def _kntu_wrench() -> tuple[Any, Any, Box, Box]:
    robot = load_robot("kntu-planar")
    assert robot.tension_limits is not None
    bounds = robot.workspace_bounds if robot.workspace_bounds is not None else robot.frame_bounds
    axes = [bounds[k, 0] + (bounds[k, 1] - bounds[k, 0]) / c * (np.arange(c) + 0.5)
            for k, c in enumerate((12, 10))]
    poses = workspace.grid([(a[0], a[-1], a.size) for a in axes])
    rws = Box([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5])
    T = Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])
    return robot, poses, rws, T


def test_workspace_wrench_csv_and_plot(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["ws_wrench"]
    assert p.returncode == 0, p.stderr
    robot, poses, rws, T = _kntu_wrench()
    want = workspace.wrench_feasible_workspace(robot, poses, rws, T, gravity=True)
    assert 0.05 < want.fraction < 0.95  # a map with both kinds of pose
    assert f"feasible fraction: {want.fraction:.4f}" in p.stdout
    assert f"connected components: {len(want.components())}" in p.stdout
    assert "wrench method wrench-space" in p.stdout and "max MRCV" not in p.stdout
    lines = (tmp / "wr.csv").read_text().splitlines()
    assert lines[0] == "x,y,feasible,margin,component"
    rows = np.loadtxt(tmp / "wr.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(rows[:, :2], np.asarray(want.positions), rtol=1e-9)
    np.testing.assert_array_equal(rows[:, 2] == 1, want.feasible)
    np.testing.assert_allclose(rows[:, 3], want.margin, rtol=1e-8, atol=1e-9)
    np.testing.assert_array_equal(rows[:, 4], want.labels())
    assert f"wrench margin: min {want.margin.min():.6g}, max {want.margin.max():.6g}" in p.stdout
    assert (tmp / "wr.png").stat().st_size > 5000


def test_workspace_wrench_spatial_npz(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["ws_wrench_spatial"]
    assert p.returncode == 0, p.stderr
    data = np.load(tmp / "cg.npz")
    robot = load_robot("cogiro")
    poses = workspace.grid([(-3, 3, 4), (-2, 2, 3), (1, 3, 3)])
    rws = Box([-100.0] * 3 + [-20.0] * 3, [100.0] * 3 + [20.0] * 3)
    want = workspace.wrench_feasible_workspace(robot, poses, rws, gravity=True)
    assert tuple(data["shape"]) == (4, 3, 3)
    np.testing.assert_allclose(data["positions"], np.asarray(want.positions))
    np.testing.assert_array_equal(data["feasible"], want.feasible)
    np.testing.assert_allclose(data["margin"], want.margin, rtol=1e-9)
    assert "capacity margin" in str(data["margin_units"])
    assert "mrcv" not in data.files
    assert f"feasible fraction: {want.fraction:.4f}" in p.stdout


def test_workspace_combined(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["ws_combined"]
    assert p.returncode == 0, p.stderr
    robot, poses, rws, _ = _kntu_wrench()
    rts = Box([-0.5, -0.5, -1.5], [0.5, 0.5, 1.5])
    want = workspace.feasible_workspace(robot, poses, rts, rws, gravity=True)
    tw = want.metrics["twist_feasible"] > 0.5
    ww = want.metrics["wrench_feasible"] > 0.5
    # the two tests disagree somewhere, so the intersection is a real test of the flags
    assert (tw != ww).any()
    np.testing.assert_array_equal(want.feasible, tw & ww)
    assert f"twist feasible: {tw.mean():.4f} ({int(tw.sum())} of 120)" in p.stdout
    assert f"wrench feasible: {ww.mean():.4f} ({int(ww.sum())} of 120)" in p.stdout
    assert f"feasible fraction: {want.fraction:.4f}" in p.stdout
    assert f"connected components: {len(want.components())}" in p.stdout
    assert "method cable-space, wrench method wrench-space" in p.stdout
    data = np.load(tmp / "both.npz")
    np.testing.assert_array_equal(data["feasible"], want.feasible)
    for key in ("twist_margin", "wrench_margin", "twist_feasible", "wrench_feasible", "mrcv"):
        np.testing.assert_allclose(data[key], want.metrics[key], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(data["margin"], want.margin, rtol=1e-9, atol=1e-12)
    assert "dimensionless" in str(data["margin_units"])
    assert (tmp / "both.png").stat().st_size > 5000
    # the same sweep with the LP wrench backend, written as text: the same verdicts
    q = r["ws_combined_csv"]
    assert q.returncode == 0, q.stderr
    lines = (tmp / "both.csv").read_text().splitlines()
    assert lines[0] == ("x,y,feasible,margin,component,twist_margin,wrench_margin,"
                        "twist_feasible,wrench_feasible,mrcv_1,mrcv_2,mrcv_3,mrcv_4")
    rows = np.loadtxt(tmp / "both.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(rows[:, 2] == 1, want.feasible)
    np.testing.assert_array_equal(rows[:, 8] == 1, ww)
    assert "wrench margin: min " in q.stdout and "(tension margin, N)" in q.stdout


def test_a_closed_pipe_ends_the_output_quietly() -> None:
    # 'polycdpr show cogiro | head -1': the reader is gone before the first write
    p = subprocess.Popen([sys.executable, "-m", "polycdpr", "show", "cogiro"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=60) == 141
    assert err == "", err


def test_no_negative_zero_is_printed(runs) -> None:  # type: ignore[no-untyped-def]
    r = runs[1]
    zero = r["check_zero_limits"]
    assert zero.returncode == 1 and "ACVS:   box [0, 0]^3\n" in zero.stdout, zero.stdout
    wr = r["wr_zero"]
    assert "RWS:      box [0, 0]^2 (N)\n" in wr.stdout, wr.stdout
    assert "capacity margin: 0 (N)\n" in wr.stdout, wr.stdout
    assert "wrench-space  wrench feasible, margin 0 " in wr.stdout, wr.stdout
    for out in (zero.stdout, wr.stdout):
        assert "-0 " not in out and "-0," not in out and "-0]" not in out, out


def test_workspace_plot_panels_say_their_units(monkeypatch: pytest.MonkeyPatch,
                                               tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr import cli, plot

    seen: list[list[str]] = []

    class _Figure:
        def savefig(self, *args: Any, **kwargs: Any) -> None:
            pass

    def record(x: Any, y: Any, masks: dict[str, Any], **kwargs: Any) -> _Figure:
        seen.append(list(masks))
        return _Figure()

    monkeypatch.setattr(plot, "plot_workspace_masks", record)
    png = str(tmp_path / "m.png")
    assert cli.main(["workspace", "paper-planar", "--rts", "1", "--grid", "4x4",
                     "--plot", png]) == 0
    assert cli.main(["workspace", "paper-planar", "--wrench", "--rws", "1", "--grid", "4x4",
                     "--plot", png]) == 0
    # per-cable limits: a description too long for the panel's title
    assert cli.main(["workspace", "paper-planar", "--rts", "1", "--grid", "4x4",
                     "--limits", "1.5,1.4,1.3", "--plot", png]) == 0
    capsys.readouterr()
    assert seen == [["box [-1.3, 1.3]^3 m/s"], ["box [0, 100]^3 N"],
                    ["cable speed limits (m/s)"]]


def test_workspace_says_the_orientation_it_sweeps_at(runs) -> None:  # type: ignore[no-untyped-def]
    out = runs[1]["ws_orientation"].stdout
    assert out.startswith("robot:  kntu-planar, 9 poses on a 3 x 3 grid at orientation 0.2 rad, "
                          "method cable-space\n"), out


def test_workspace_npz_is_written_where_it_says(runs) -> None:  # type: ignore[no-untyped-def]
    tmp, r = runs
    p = r["ws_upper_npz"]
    assert p.returncode == 0 and f"wrote {tmp / 'UP.NPZ'}\n" in p.stdout, p.stderr
    # numpy appends '.npz' to a name that does not end in it (case-sensitively)
    assert not (tmp / "UP.NPZ.npz").exists()
    with np.load(tmp / "UP.NPZ") as data:
        assert data["feasible"].shape == (9,)


def test_output_on_an_ascii_stream_is_escaped_not_a_traceback() -> None:
    import os

    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    p = subprocess.run([sys.executable, "-m", "polycdpr", "show", "cogiro"],
                       capture_output=True, env=env, timeout=60)
    assert p.returncode == 0 and p.stderr == b"", p.stderr.decode()
    assert b"l\\u0307 (m/s)" in p.stdout


# --------------------------------------------------------------------------- progress by time

_SMALL_LP_SWEEP = ["workspace", "paper-planar", "--rts", "0.5", "--grid", "6x5",
                   "--method", "lp"]


def test_progress_bar_by_time_on_a_small_slow_sweep(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr import cli

    # 30 poses with the LP backend: far below any pose count, still a bar on a terminal
    # once the delay has passed (0 here, so that the test does not wait a second)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    # poses that take 0.1 s each: chunks of CHUNK_SECONDS / 0.1 s = 2 poses
    monkeypatch.setattr(cli, "_seconds_per_pose", lambda *a: 0.1)
    seen: list[int] = []
    make = cli._progress

    def spy(total: int, quiet: bool):  # type: ignore[no-untyped-def]
        update, bar = make(total, quiet)

        def record(done: int, total_: int) -> None:
            seen.append(done)
            assert update is not None
            update(done, total_)

        return record, bar

    monkeypatch.setattr(cli, "_progress", spy)
    assert cli.main(_SMALL_LP_SWEEP) == 0
    err = capsys.readouterr().err
    assert "/30.0" in err and "pose/s" in err
    # an LP sweep moves the bar in chunks sized by the time per pose
    assert seen == list(range(2, 31, 2))


def test_progress_bar_waits_for_its_delay_and_a_terminal(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr import cli

    # not a terminal: no bar, even without a delay
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    assert cli.main(_SMALL_LP_SWEEP) == 0
    assert capsys.readouterr().err == ""
    # a terminal, but --quiet
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert cli.main([*_SMALL_LP_SWEEP, "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    # a terminal and a sweep far shorter than the default delay: nothing drawn
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 60.0)
    assert cli.main(["workspace", "paper-planar", "--rts", "0.5", "--grid", "6x5"]) == 0
    assert capsys.readouterr().err == ""


def test_library_sweeps_draw_no_bar(capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from polycdpr import workspace
    from polycdpr.robot import load_robot
    from polycdpr.sets import Box

    r = load_robot("paper-planar")
    workspace.twist_feasible_workspace(r, workspace.grid(np.array([[-0.3, 0.3, 4],
                                                                   [-0.2, 0.2, 3]])),
                                       Box([-0.5, -0.5], [0.5, 0.5]), method="lp")
    assert capsys.readouterr().err == ""


# ------------------------------------------------------------------ workspace --cross-check


def test_workspace_cross_check_reports_agreement(capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from polycdpr import cli, workspace
    from polycdpr.robot import load_robot
    from polycdpr.sets import Box

    argv = ["workspace", "paper-planar", "--twist", "--wrench", "--rts", "0.5", "--rws", "5",
            "--tensions", "0:60", "--grid", "6x5", "--cross-check", "--quiet"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert ("cross-check twist: 3 backends (cable-space, twist-space, lp) over 30 poses: "
            "0 verdict disagreements") in out
    assert ("cross-check wrench: 2 backends (wrench-space, tension-space) over 30 poses: "
            "0 verdict disagreements") in out
    # the reported margin difference is the largest one between the sweeps
    r = load_robot("paper-planar")
    m = [workspace.twist_feasible_workspace(
        r, workspace.grid(np.array([[a[0], a[-1], a.size] for a in _axes(r)])),
        Box([-0.5, -0.5], [0.5, 0.5]), method=k).margin for k in ("cable-space", "lp")]
    line = next(ln for ln in out.splitlines() if "largest margin difference" in ln)
    assert float(line.split(":")[1].split()[0]) == pytest.approx(
        np.abs(m[0] - m[1]).max(), abs=1e-12)


def _axes(robot):  # type: ignore[no-untyped-def]
    from polycdpr.cli_parse import parse_grid

    return parse_grid("6x5", 2, robot.workspace_bounds if robot.workspace_bounds is not None
                      else robot.frame_bounds, "--grid")


def test_workspace_cross_check_exits_1_on_a_disagreement(
        capsys: pytest.CaptureFixture[str]) -> None:
    import dataclasses

    from polycdpr import cli, twist

    def contrary(J, rts, acvs, tol):  # type: ignore[no-untyped-def]
        # a backend that gets every verdict wrong (its margin with it)
        res = twist.twist_feasible(J, rts, acvs, method="cable-space", tol=tol)
        assert isinstance(res, Feasibility)  # one pose at a time (not batched)
        return dataclasses.replace(res, feasible=not res.feasible, margin=-res.margin)

    twist.register_backend("test-contrary", contrary)
    try:
        status = cli.main(["workspace", "paper-planar", "--rts", "0.5", "--grid", "4x3",
                           "--cross-check", "--quiet"])
    finally:
        twist.BACKENDS.unregister("test-contrary")
    out = capsys.readouterr().out
    assert status == 1
    assert "4 backends (cable-space, twist-space, lp, test-contrary) over 12 poses: " \
           "12 verdict disagreements" in out
    assert "first disagreement at pose 0" in out
    assert "DISAGREE" in out


def test_workspace_cross_check_refuses_a_large_slow_sweep(
        capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr import cli

    argv = ["workspace", "paper-planar", "--rts", "0.5", "--grid", "50x50", "--cross-check"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "2500 poses with lp" in err and "--max-poses" in err
    assert cli.main([*argv[:4], "--grid", "5x4", "--cross-check", "--max-poses", "10"]) == 2
    assert "20 poses" in capsys.readouterr().err
    assert cli.main([*argv, "--method", "lp"]) == 2
    assert "drop --method" in capsys.readouterr().err
