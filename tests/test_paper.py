"""The reproduction of the paper's case study: figures written, every statement holds."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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
def reproduction(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    out = tmp_path_factory.mktemp("paper")
    return out, paper.reproduce(out, grid=(60, 44), dpi=50)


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
    assert r45.computed.count("1.41421356237") == 3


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
