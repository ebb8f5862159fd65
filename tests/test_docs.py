"""The Python examples of the user docs run as written (and say what they print)."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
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
    assert len(res.violations) == 8
    twist, J, rts, acvs = ns["twist"], ns["J"], ns["rts"], ns["acvs"]
    np.testing.assert_allclose(twist.max_required_cable_velocity(J, rts), 1.4, rtol=1e-12)
    assert twist.twist_capacity(J, rts, acvs) == pytest.approx(0.986, abs=5e-4)
    assert ns["feasible_map"].shape == (180, 130)
    assert (tmp_path / "ws.png").stat().st_size > 5000


def _plain_blocks(page: str) -> list[str]:
    """Bodies of the fenced blocks without a language (fences paired line by line)."""
    out: list[str] = []
    lang: str | None = None
    body: list[str] = []
    for line in (DOCS / page).read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            if lang is None:
                lang, body = line[3:].strip(), []
            else:
                if not lang:
                    out.append("\n".join(body))
                lang = None
        elif lang is not None:
            body.append(line)
    return out


def _console_sessions(page: str) -> list[tuple[str, list[str]]]:
    """(command, lines it is shown to print) for every ``$ polycdpr ...`` of a page."""
    sessions: list[tuple[str, list[str]]] = []
    for block in _plain_blocks(page):
        shown: list[str] | None = None  # a session ends with its block
        for line in block.splitlines():
            if line.startswith("$ "):
                shown = []
                sessions.append((line[2:], shown))
            elif shown is not None:
                shown.append(line)
    return [(cmd, out) for cmd, out in sessions if cmd.startswith("polycdpr ")]


def test_tutorial_console_output_is_what_the_commands_print(tmp_path: Path) -> None:
    (toml,) = _blocks("tutorial.md", "toml")
    (tmp_path / "my-robot.toml").write_text(toml)
    blocks = _plain_blocks("tutorial.md")
    (hexagon,) = [b for b in blocks if b.startswith("$ cat hexagon.json")]
    (tmp_path / "hexagon.json").write_text(hexagon.splitlines()[1])
    sessions = _console_sessions("tutorial.md")
    # the `show` listing is printed without a prompt line
    (show,) = [b for b in blocks if b.startswith("my-planar: 2T")]
    sessions.append(("polycdpr show my-robot.toml", show.splitlines()))
    assert len(sessions) >= 5
    for cmd, shown in sessions:
        argv = [sys.executable, "-m", "polycdpr", *shlex.split(cmd)[1:]]
        if cmd.startswith("polycdpr workspace"):
            argv.append("--quiet")
        proc = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=120)
        # the documented exit status: 1 when a pose is shown not feasible, 0 otherwise
        infeasible = re.search(r"NOT (\w+ )?feasible", "\n".join(shown)) is not None
        assert proc.returncode == (1 if infeasible else 0), (cmd, proc.stderr)
        printed = [line.rstrip() for line in proc.stdout.splitlines()]
        # every line shown is printed, in that order; "..." stands for lines left out
        pos = 0
        for line in (ln.rstrip() for ln in shown):
            if line == "..." or line.lstrip() == "...":
                continue
            assert line in printed[pos:], f"{cmd!r} does not print {line!r}:\n{proc.stdout}"
            pos = printed.index(line, pos) + 1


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


def test_readme_python_runs_and_prints_what_it_says(capsys: pytest.CaptureFixture[str]) -> None:
    text = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    ns: dict[str, Any] = {}
    exec(compile(code, "README.md", "exec"), ns)
    first = capsys.readouterr().out.splitlines()[0].split()
    # "print(bool(res), res.margin)  # True, +0.064 m/s of slack"
    assert first[0] == "True" and float(first[1]) == pytest.approx(0.064, abs=5e-4)
    assert ns["J"].shape == (3, 2)


def test_wrench_page_python_runs() -> None:
    (code,) = _blocks("wrench.md", "python")
    ns: dict[str, Any] = {}
    exec(compile(code, "wrench.md", "exec"), ns)
    # the values quoted in the comments of the page
    assert ns["holds_itself"].tolist() == [True]
    assert bool(ns["res"]) and ns["res"].margin == pytest.approx(224.42, abs=0.01)
    assert ns["cap"] == ns["res"].margin
    assert ns["both"]["tension-space"].margin == pytest.approx(159.56, abs=0.01)
    assert ns["facets"].subsets.shape == (56, 5) and ns["facets"].valid.sum() == 56
    tau = ns["dist"].tensions
    assert tau.min() == pytest.approx(268, abs=0.5) and tau.max() == pytest.approx(452, abs=0.5)
    np.testing.assert_allclose(ns["W"] @ tau + ns["w_e"], 0.0, atol=1e-6)
    no = ns["no"]
    assert no.margin == pytest.approx(-3389.23, abs=0.01) and len(no.violations) == 36
    assert ns["worst"].constraint == 6 and ns["cables"].tolist() == [1, 2, 3, 4, 8]
    assert ns["wfw"].fraction == pytest.approx(0.179, abs=5e-4)
    assert len(ns["wfw"].components()) == 1
    both = ns["both_ws"]
    assert both.fraction == pytest.approx(0.174, abs=5e-4)
    assert both.metrics["twist_feasible"].mean() == pytest.approx(0.356, abs=5e-4)
    assert both.metrics["wrench_feasible"].mean() == pytest.approx(0.179, abs=5e-4)


def _shell_examples(page: str) -> list[tuple[list[str], list[str]]]:
    """``$ polycdpr ...`` commands of a page's plain code blocks and the lines shown."""
    out = []
    block: list[str] | None = None  # the lines of the open fenced block
    for line in (DOCS / page).read_text(encoding="utf-8").splitlines():
        if not line.startswith("```"):
            if block is not None:
                block.append(line)
        elif block is None:
            block = [line[3:]]  # its first line is the fence's language ("" for none)
        else:
            lang, *body = block
            if lang == "" and body and body[0].startswith("$ polycdpr "):
                out.append((shlex.split(body[0])[2:], body[1:]))
            block = None
    return out


@pytest.mark.parametrize(
    ("page", "commands", "count"),
    # the tutorial's other examples need its robot file: only its wrench example here
    [("wrench.md", ("wrench", "workspace"), 6), ("tutorial.md", ("wrench",), 1)],
)
def test_wrench_command_lines_print_what_they_say(
    page: str, commands: tuple[str, ...], count: int, tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
) -> None:
    from polycdpr import cli

    monkeypatch.chdir(tmp_path)
    examples = [(a, s) for a, s in _shell_examples(page) if a[0] in commands]
    assert len(examples) == count
    for argv, shown in examples:
        status = cli.main(argv)
        got = capsys.readouterr().out.splitlines()
        want_status = 1 if any("NOT wrench feasible" in ln for ln in shown) else 0
        assert status == want_status, argv
        if all(ln.strip() != "..." for ln in shown):
            assert got == shown, argv
            continue
        # an abridged output: the lines shown appear in this order
        rest = iter(got)
        for line in (ln for ln in shown if ln.strip() != "..."):
            assert any(line == g for g in rest), (argv, line)
