"""The Python examples of the user docs run as written (and say what they print)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _blocks(page: str, lang: str) -> list[str]:
    text = (DOCS / page).read_text(encoding="utf-8")
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_tutorial_python_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (toml,) = _blocks("tutorial.md", "toml")
    (tmp_path / "my-robot.toml").write_text(toml)
    monkeypatch.chdir(tmp_path)
    (code,) = _blocks("tutorial.md", "python")
    ns: dict[str, Any] = {}
    exec(compile(code, "tutorial.md", "exec"), ns)
    ws = ns["ws"]
    res = ns["res"]
    # the values quoted in the comments of the tutorial
    assert ws.fraction == pytest.approx(0.175, abs=5e-4)
    assert len(ws.components()) == 2
    assert res.margin == pytest.approx(-0.02, abs=1e-9)
    assert (tmp_path / "ws.png").stat().st_size > 5000


def test_sets_reference_example_runs() -> None:
    code = _blocks("sets.md", "python")[-1]
    ns: dict[str, Any] = {}
    exec(compile(code, "sets.md", "exec"), ns)
    rcvs = ns["rcvs"]
    assert (rcvs.ambient_dim, rcvs.dim()) == (3, 2)
    np.testing.assert_allclose(rcvs.support(np.eye(3)), [1.38, 1.23, 1.30])
    res = ns["res"]
    assert not res and res.margin == pytest.approx(-1.0)
    # the witness quoted: a point of the square outside the triangle
    np.testing.assert_allclose(res.witness, [0.0, -1.0], atol=1e-9)
    assert ns["square"].contains_points(res.witness[None])[0]
    assert not ns["tri"].contains_points(res.witness[None])[0]


def test_paper_page_shows_every_figure() -> None:
    text = (DOCS / "paper.md").read_text(encoding="utf-8")
    for k in (3, 4, 5, 6):
        assert f"](images/fig{k}.png)" in text
        assert (DOCS / "images" / f"fig{k}.png").stat().st_size > 10_000
    total = sum(p.stat().st_size for p in (DOCS / "images").glob("*.png"))
    assert total < 600_000
