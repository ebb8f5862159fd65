"""Test-suite configuration shared by every test module."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

# Subprocess tests (CLI, examples, docs) run ``python -m polycdpr`` and scripts: they must
# import the code under test, whether or not it is installed.
_ROOT = str(Path(__file__).resolve().parents[1])
os.environ["PYTHONPATH"] = os.pathsep.join(
    p for p in (_ROOT, os.environ.get("PYTHONPATH", "")) if p
)

from hypothesis import HealthCheck, settings  # noqa: E402

# Every run draws the same examples, so the README's test command gives the same result on
# every machine and every run.  ``HYPOTHESIS_PROFILE=explore`` draws new random examples
# (and remembers failures in .hypothesis/) for developers hunting for bugs.
settings.register_profile(
    "default",
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "explore", deadline=None, max_examples=500, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

# Integration tests: subprocesses, the paper run, documentation and examples.  They run in
# CI and in the README's test command; ``pytest -m "not slow"`` leaves them out.
_INTEGRATION = {"test_cli.py", "test_docs.py", "test_examples.py", "test_paper.py"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.name in _INTEGRATION:
            item.add_marker(pytest.mark.slow)


def _random_poses(robot: Any, n: int, rng: np.random.Generator, batched: bool
                  ) -> tuple[np.ndarray, Any]:
    """``n`` positions uniform in the robot's workspace (or frame) box and an
    orientation for its motion pattern: one per pose (``batched``) or one for all;
    angles within ±0.5 rad, rotation vectors of about 0.25 rad per axis."""
    bounds = robot.workspace_bounds if robot.workspace_bounds is not None else robot.frame_bounds
    lo, hi = np.asarray(bounds, dtype=float).T
    P = lo + (hi - lo) * rng.random((n, robot.dp))
    kind = robot.pattern.orientation
    if kind == "angle":
        return P, (rng.uniform(-0.5, 0.5, n) if batched else 0.3)
    if kind == "rotation":
        from scipy.spatial.transform import Rotation

        if batched:
            return P, Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.25).as_matrix()
        return P, Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    return P, None


@pytest.fixture
def random_poses() -> Callable[..., tuple[np.ndarray, Any]]:
    """:func:`_random_poses`: random poses of a robot, as the kernel tests draw them."""
    return _random_poses


@pytest.fixture(scope="module")
def cogiro_tfw() -> tuple[Any, Any]:
    """CoGiRo and its twist feasible workspace on a 9 x 7 x 6 grid (a boundary to draw)."""
    from polycdpr import workspace
    from polycdpr.robot import load_robot
    from polycdpr.sets import Box

    robot = load_robot("cogiro")
    assert robot.workspace_bounds is not None
    poses = workspace.grid(robot.workspace_bounds, count=[9, 7, 6])
    rts = Box([-0.5] * 3 + [-0.2] * 3, [0.5] * 3 + [0.2] * 3)
    ws = workspace.twist_feasible_workspace(robot, poses, rts, Box([-1.2] * 8, [1.2] * 8))
    assert 0.0 < ws.fraction < 1.0
    return robot, ws


@pytest.fixture
def kernel_poses(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[int]]:
    """The poses the fused twist kernel evaluated during a test (one entry per call)."""
    from polycdpr.feasibility import _kernels

    seen: list[int] = []
    real = _kernels.twist_margins

    def spy(*args: Any, **kw: Any) -> Any:
        out = real(*args, **kw)
        seen.append(int(out[0].shape[0]))
        return out

    monkeypatch.setattr(_kernels, "twist_margins", spy)
    yield seen
