"""Tests of polycdpr.paper_future: the disc-RTS statements against independent
oracles (unit cable vectors from the exit points, dense polygons, cvxpy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from polycdpr import paper_future as pf
from polycdpr.robot import load_robot


def _unit_cables(P: np.ndarray) -> np.ndarray:
    robot = load_robot("paper-planar")
    d = robot.exit_points[None, :, :] - P[:, None, :]
    return d / np.linalg.norm(d, axis=2, keepdims=True)


def test_disc_mrcv_is_one_and_box_mrcv_is_the_l1_norm() -> None:
    P = np.random.default_rng(0).uniform([0.1, 0.1], [3.4, 2.4], size=(200, 2))
    disc, box = pf.disc_mrcv(P)
    np.testing.assert_allclose(disc, 1.0, rtol=1e-14)
    np.testing.assert_allclose(box, np.abs(_unit_cables(P)).sum(axis=2), rtol=1e-14)


def test_tfw_fractions_switch_at_one_and_sqrt2() -> None:
    s2 = float(np.sqrt(2.0))
    fd, fb = pf.tfw_fractions(np.array([0.999, 1.0, s2 * 0.999, s2]), grid=(15, 11))
    assert fd.tolist() == [0.0, 1.0, 1.0, 1.0]
    assert fb[-1] == 1.0 and fb[-2] < 1.0 and fb[1] == 0.0


def test_polygons_bracket_the_disc_margin() -> None:
    exact, brackets = pf.polygon_brackets()
    assert exact == pytest.approx(pf.FIG5_LIMIT - pf.DISC_RADIUS, abs=1e-12)
    for b in brackets:
        assert b.circumscribed <= exact + 1e-12 <= b.inscribed + 1e-12
        assert b.conditions == 6 * b.sides
        # the gap of the regular k-gons: at most (sec(π/k) - cos(π/k)) · max ||J_i|| = ...
        k = b.sides
        assert b.inscribed - b.circumscribed <= 1 / np.cos(np.pi / k) - np.cos(np.pi / k) + 1e-12
    # k = 4 circumscribed is the paper's box: infeasible at Fig. 5c
    assert brackets[0].sides == 4 and brackets[0].circumscribed < 0


def test_statements_hold() -> None:
    results = pf.statements(grid=(15, 11))
    assert len(results) == 4
    assert all(r.holds for r in results), [r.computed for r in results if not r.holds]


@pytest.mark.slow
def test_reproduce_writes_the_figure_and_the_statements_hold(tmp_path: Path) -> None:
    results = pf.reproduce(tmp_path, grid=(12, 9), dpi=40)
    assert (tmp_path / "future-disc-rts.png").stat().st_size > 10_000
    assert [r.holds for r in results] == [True] * 4


def test_future_work_page_example_prints_what_it_says(capsys: pytest.CaptureFixture[str]) -> None:
    import re

    page = Path(__file__).resolve().parents[1] / "docs" / "future-work.md"
    (code,) = re.findall(r"```python\n(.*?)```", page.read_text(encoding="utf-8"), flags=re.S)
    exec(compile(code, "future-work.md", "exec"), {})
    printed = [float(x) for x in capsys.readouterr().out.split()]
    quoted = [float(m) for m in re.findall(r"# (-?[\d.]+)", code)]
    np.testing.assert_allclose(printed, quoted, atol=1e-6)


@pytest.mark.slow
def test_paper_command_with_future_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from polycdpr.cli import main

    assert main(["paper", "--out", str(tmp_path), "--grid", "20x15", "--dpi", "40",
                 "--future-work"]) == 0
    captured = capsys.readouterr()
    out = captured.out
    assert "Future work" in out and "of 16 statements hold" in out
    assert captured.err == ""  # not a terminal: no progress bar
    assert (tmp_path / "future-disc-rts.png").stat().st_size > 1000
