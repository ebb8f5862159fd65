"""The design subcommands (``polycdpr size``), run in-process."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from polycdpr import sizing, workspace
from polycdpr.cli import main
from polycdpr.cli_common import CommandError
from polycdpr.cli_design import parse_payload
from polycdpr.robot import load_robot
from polycdpr.sets import Box


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


def test_size_prints_the_library_table(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["size", "ipanema3", "--grid", "2x2x2", "--rts", "0.5,0.5", "--rws", "0",
            "--uniform-only"]
    status, out, err = _run(argv, capsys)
    assert status == 0 and err == "", err  # no bar off a terminal
    r = load_robot("ipanema3")
    bounds = r.frame_bounds  # no workspace_bounds: NXxNYxNZ cells over the exit points' frame
    # two cells per axis: poses at the cells' centres, a quarter in from each side
    spec = [[lo + (hi - lo) / 4, hi - (hi - lo) / 4, 2] for lo, hi in bounds]
    poses = workspace.grid(np.array(spec))
    expected = sizing.winch_requirements(r, poses, rts=Box([-0.5] * 6, [0.5] * 6),
                                         rws=Box(np.zeros(6), np.zeros(6)), per_cable=False)
    assert out.strip() == str(expected).strip()
    assert out.count("\n") >= r.m + 2


def test_size_dynamic_with_payload(capsys: pytest.CaptureFixture[str]) -> None:
    base = ["size", "cogiro", "--grid=-2:2:2,-1:1:2,1.5:2.5:2", "--rts", "0.5,0.5",
            "--accel", "1,0.2", "--uniform-only"]
    status, light, err = _run(base, capsys)
    assert status == 0, err
    status, heavy, err = _run([*base, "--payload", "100@0,0,-0.3"], capsys)
    assert status == 0, err

    def limit(text: str) -> float:
        line = next(s for s in text.splitlines() if s.startswith("uniform upper tension limit"))
        return float(line.split(":")[1].split("N")[0])

    assert limit(heavy) > limit(light)


def test_size_errors_name_the_option(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = _run(["size", "paper-planar", "--grid", "3x3", "--rts", "1",
                           "--rws", "0", "--payload", "5"], capsys)
    assert status == 2 and "--payload" in err and "no mass" in err
    status, _, err = _run(["size", "cogiro", "--grid", "2x2x2", "--rts", "1"], capsys)
    assert status == 2 and "--rws" in err and "--accel" in err


def test_size_region_prints_the_certified_table(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["size", "paper-planar", "--region", "1.2:2.2,0.8:1.4", "--rts", "1", "--rws", "5",
            "--no-gravity", "--lower", "0", "--uniform-only", "--min-width", "0.02",
            "--resolution", "0.05"]
    status, out, err = _run(argv, capsys)
    assert status == 0, err
    r = load_robot("paper-planar")
    expected = sizing.certified_winch_requirements(
        r, ([1.2, 0.8], [2.2, 1.4]), rts=Box([-1.0, -1.0], [1.0, 1.0]),
        rws=Box([-5.0, -5.0], [5.0, 5.0]), lower=0.0, gravity=False, per_cable=False,
        min_width=0.02, resolution=0.05, max_boxes=5000)
    assert out.strip() == str(expected).strip()
    assert "certified winch requirements" in out and "speed bound" in out
    # the certified bound is at least the grid requirement of the same region
    status, grid_out, err = _run(["size", "paper-planar", "--grid", "1.2:2.2:5,0.8:1.4:5",
                                  "--rts", "1", "--rws", "5", "--no-gravity", "--lower", "0",
                                  "--uniform-only"], capsys)
    assert status == 0, err
    line = next(x for x in grid_out.splitlines() if x.startswith("uniform upper tension"))
    assert float(line.split(":")[1].split("N")[0]) <= expected.tension_bound


def test_size_region_errors(capsys: pytest.CaptureFixture[str]) -> None:
    base = ["size", "paper-planar", "--rts", "1", "--rws", "5", "--no-gravity", "--lower", "0"]
    status, _, err = _run([*base, "--grid", "3x3", "--region", "1:2,1:2"], capsys)
    assert status == 2 and "--region" in err
    status, _, err = _run([*base, "--grid", "3x3", "--min-width", "0.1"], capsys)
    assert status == 2 and "--min-width" in err and "--region" in err
    status, _, err = _run([*base, "--region", "1:2"], capsys)
    assert status == 2 and "--region" in err
    status, _, err = _run([*base, "--region", "1:2,1:1.5", "--max-boxes", "0"], capsys)
    assert status == 2 and "--max-boxes" in err


@pytest.mark.parametrize(
    ("text", "mass", "where"),
    [("12.5", 12.5, None), ("100@0,0,-0.5", 100.0, [0.0, 0.0, -0.5])],
)
def test_parse_payload(text: str, mass: float, where: list[float] | None) -> None:
    m, w = parse_payload(text, 3)
    assert m == mass
    if where is None:
        assert w is None
    else:
        np.testing.assert_array_equal(w, where)


@pytest.mark.parametrize("text", ["0", "-1", "5@1,2", "x", "5@a,b,c"])
def test_parse_payload_refuses(text: str) -> None:
    with pytest.raises((CommandError, ValueError), match="--payload"):
        parse_payload(text, 3)


def test_size_help_lists_the_command() -> None:
    out = io.StringIO()
    from polycdpr.cli import build_parser

    build_parser().print_help(out)
    assert "size" in out.getvalue()


def test_certify_prints_the_fractions_and_writes_files(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from polycdpr.workspace import CertifiedWorkspace

    out_npz, plot = tmp_path / "c.npz", tmp_path / "c.png"
    status, out, err = _run(["certify", "paper-planar", "--region", "0:3.5,0:2.5", "--rts", "1",
                             "--limits", "1.3", "--min-width", "0.02", "--out", str(out_npz),
                             "--plot", str(plot)], capsys)
    assert status == 0, err
    cw = CertifiedWorkspace.load(out_npz)
    for s in ("feasible", "infeasible", "undetermined"):
        assert f"{100 * cw.fraction(s):.4f}%" in out
    # the paper's grid fraction 0.1097 lies between the proved bounds (Fig. 6 at 1.3 m/s)
    assert cw.fraction("feasible") <= 0.1097 <= cw.fraction("feasible") + cw.fraction(
        "undetermined")
    assert plot.stat().st_size > 5000


def test_certify_wrench_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _run(["certify", "paper-planar", "--region", "0.5:3,0.5:2", "--wrench",
                             "--rws", "2", "--tensions", "0:50", "--min-width", "0.1"], capsys)
    assert status == 0, err
    assert "certified wrench feasibility" in out
    for argv, words in (
        (["--rts", "1", "--region", "0:1"], ["--region", "2 lo:hi"]),
        (["--region", "0:1,0:1"], ["--rts is required"]),
        (["--rts", "1", "--region", "0:1,0:1", "--min-width", "0"], ["--min-width"]),
        (["--rts", "1", "--region", "0:1,0:1", "--plot", "x.gif"], ["--plot", ".png"]),
    ):
        status, _, err = _run(["certify", "paper-planar", *argv], capsys)
        assert status == 2 and all(w in err for w in words), err
