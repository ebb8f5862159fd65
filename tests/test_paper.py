"""The reproduction of the paper's case study: figures written, every statement holds."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from polycdpr import paper

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("fig3.png", "fig4.png", "fig5.png", "fig6.png")
#: a blank (uniform) image has pixel variance 0; RGB values are in [0, 1] here
MIN_VARIANCE = 1e-3


def _assert_figures(folder: Path) -> None:
    for name in FIGURES:
        path = folder / name
        assert path.is_file(), name
        img = imread(path)[..., :3]
        assert img.shape[0] > 150 and img.shape[1] > 150, name
        assert float(img.var()) > MIN_VARIANCE, f"{name} looks blank"


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list, list]:
    out = tmp_path_factory.mktemp("paper")
    calls: list[tuple[int, int, str]] = []
    results = paper.reproduce(out, grid=(60, 44), dpi=50,
                              progress=lambda *a: calls.append(a))
    return out, results, calls


def test_progress_is_reported_after_every_step(reproduction: tuple[Path, list, list]) -> None:
    calls = reproduction[2]
    assert [c[0] for c in calls] == list(range(1, paper.STEPS + 1))
    assert {c[1] for c in calls} == {paper.STEPS}
    assert calls[0][2] == "Fig. 3" and calls[-1][2] == "statements"
    assert all(isinstance(c[2], str) and c[2] for c in calls)


def test_paper_bar_only_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    import io

    from polycdpr import cli

    class Tty(io.StringIO):
        def __init__(self, tty: bool) -> None:
            super().__init__()
            self.tty = tty

        def isatty(self) -> bool:
            return self.tty

    pipe = Tty(False)
    monkeypatch.setattr(sys, "stderr", pipe)
    assert cli._paper_progress(paper.STEPS, quiet=False) == (None, None)
    term = Tty(True)
    monkeypatch.setattr(sys, "stderr", term)
    assert cli._paper_progress(paper.STEPS, quiet=True) == (None, None)
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    update, bar = cli._paper_progress(paper.STEPS, quiet=False)
    assert update is not None
    update(3, paper.STEPS, "Fig. 5")
    bar.close()
    shown = term.getvalue()
    assert f"3/{paper.STEPS}" in shown and "Fig. 5" in shown and pipe.getvalue() == ""


def test_progress_must_be_callable(tmp_path: Path) -> None:
    from polycdpr.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="progress"):
        paper.reproduce(tmp_path, grid=(4, 3), progress="yes")  # type: ignore[arg-type]


def test_writes_four_non_blank_figures(reproduction: tuple[Path, list]) -> None:
    _assert_figures(reproduction[0])


def test_every_statement_holds(reproduction: tuple[Path, list]) -> None:
    results = reproduction[1]
    failing = [r for r in results if not r.holds]
    assert not failing, "\n".join(f"{r.statement}: {r.computed}" for r in failing)
    figures = {r.figure for r in results}
    assert {"fig3", "fig4", "fig5", "fig6", "all"} <= figures
    assert len(results) >= 10


def test_table_lists_every_statement(reproduction: tuple[Path, list]) -> None:
    results = reproduction[1]
    table = paper.format_table(results)
    assert f"{len(results)} of {len(results)} statements hold" in table
    assert "sqrt(2)" in table and "1.3 m/s" in table


def test_mrcv_statement_values_are_the_paper_numbers(reproduction: tuple[Path, list]) -> None:
    (r45,) = [r for r in reproduction[1] if "45 degrees" in r.statement]
    assert r45.computed.count("peak 1.41421356237") == 3


def _strip_workspace(x: tuple[float, float], y: tuple[float, float]) -> tuple:
    from polycdpr import workspace
    from polycdpr.robot import load_robot

    robot = load_robot(paper.ROBOT)
    rts = paper._box(1.0, 2)
    poses = workspace.grid([(x[0], x[1], 9), (y[0], y[1], 5)])
    ws = workspace.twist_feasible_workspace(robot, poses, rts, paper._box(2.0, 3))
    return robot, ws, rts


def test_mrcv_peak_is_searched_not_placed() -> None:
    # the peak search starts nowhere near 45 degrees and must still find it
    robot, ws, rts = _strip_workspace((0.5, 3.0), (0.3, 2.2))
    grid_max, peak, at, dev = paper._mrcv_peaks(robot, ws, rts)
    np.testing.assert_allclose(peak, np.sqrt(2.0), rtol=1e-12)
    assert (grid_max < peak).all() and (dev < paper.ANGLE_TOL).all()
    # its maximisers are where the closed form |d_x| + |d_y| peaks
    np.testing.assert_allclose(paper._mrcv_closed_form(robot, at).diagonal(), np.sqrt(2.0),
                               rtol=1e-12)


def test_mrcv_statement_fails_where_no_cable_reaches_45_degrees() -> None:
    # a thin strip along the bottom edge: cables 1 and 2 stay within ~2 degrees of horizontal
    robot, ws, rts = _strip_workspace((1.5, 2.0), (0.01, 0.05))
    result = paper._mrcv_peak_statement(robot, ws, rts)
    assert not result.holds
    _, peak, _, dev = paper._mrcv_peaks(robot, ws, rts)
    assert peak[0] < 1.1 and dev[0] > 0.5


def test_fig6_threshold_is_checked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from polycdpr.robot import load_robot

    robot = load_robot(paper.ROBOT)
    poses = paper._grid(robot, (24, 16))
    rts = paper._box(1.0, 2)
    first = paper._fig6(robot, poses, rts, 30, tmp_path, paper._Tally())[0]
    assert first.holds and "poses not feasible" in first.computed
    # a "limit below sqrt(2)" that is in fact above it finds no infeasible pose: fails
    monkeypatch.setattr(paper, "BELOW_SQRT2", -1e-3)
    assert not paper._fig6(robot, poses, rts, 30, tmp_path, paper._Tally())[0].holds


def test_a_false_statement_is_reported_not_hidden(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # swap the two configurations of Fig. 5: both of its verdict statements must fail
    from polycdpr.robot import load_robot

    monkeypatch.setattr(paper, "FIG5_POSES", paper.FIG5_POSES[::-1])
    robot = load_robot(paper.ROBOT)
    tally = paper._Tally()
    results = paper._fig5(robot, paper._box(1.0, 2), 30, tmp_path, tally)
    assert [r.holds for r in results] == [False, False, True]
    assert tally.poses_all_backends == 2 and tally.disagreements_all_backends == 0
    assert paper.format_table(results).splitlines()[-1] == "1 of 3 statements hold"


def test_grid_is_validated(tmp_path: Path) -> None:
    from polycdpr.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="grid"):
        paper.reproduce(tmp_path, grid=(1, 5))


def test_example_script_runs(tmp_path: Path) -> None:
    out = tmp_path / "figs"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_case_study.py"), "--out", str(out),
         "--grid", "12", "8"],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "statements hold" in proc.stdout and " NO " not in proc.stdout
    _assert_figures(out)
