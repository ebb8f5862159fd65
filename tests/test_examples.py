"""Every script in ``examples/`` runs to completion (exit status 0).

Each script runs in a fresh interpreter, as a user would run it; a script
that writes files (it accepts ``--out DIR``) writes them into ``tmp_path``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


def test_examples_exist() -> None:
    assert any(p.name == "demo_sets.py" for p in EXAMPLES)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script: Path, tmp_path: Path) -> None:
    args = [sys.executable, str(script)]
    if "--out" in script.read_text(encoding="utf-8"):
        args += ["--out", str(tmp_path / "out")]
    proc = subprocess.run(
        args, cwd=tmp_path, capture_output=True, text=True, timeout=600,
        env=None,
    )
    assert proc.returncode == 0, (
        f"{script.name} exited with {proc.returncode}\n"
        f"--- stdout ---\n{proc.stdout[-3000:]}\n--- stderr ---\n{proc.stderr[-3000:]}"
    )
    assert proc.stdout.strip(), f"{script.name} printed nothing"
