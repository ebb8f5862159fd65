"""The shared feasibility result types and backend registry."""

from __future__ import annotations

import numpy as np
import pytest

from polycdpr._feasibility import BackendRegistry, BatchFeasibility, Feasibility, Violation
from polycdpr.errors import BackendDisagreement, InvalidInputError


def test_result_truthiness() -> None:
    ok = Feasibility(True, 0.25, (), "a")
    bad = Feasibility(False, -0.1, (Violation(1, "max", 0, np.array([1.0, 2.0]), 0.1),), "a")
    assert ok and not bad
    assert "constraint 1 (max)" in str(bad.violations[0])


def test_batch_is_not_a_bool() -> None:
    batch = BatchFeasibility(np.array([True, False]), np.array([0.1, -0.2]))
    assert len(batch) == 2 and bool(batch[0]) and not bool(batch[1])
    assert [bool(r) for r in batch] == [True, False]
    with pytest.raises(TypeError, match="ambiguous"):
        bool(batch)


def test_registry() -> None:
    reg = BackendRegistry("twist")
    reg.register("a", lambda *a: None)
    with pytest.raises(InvalidInputError, match="exists already"):
        reg.register("a", lambda *a: None)
    reg.register("a", lambda *a: 1, replace=True)
    assert reg.get("a")() == 1
    with pytest.raises(InvalidInputError, match=r"method must be one of \['a'\]"):
        reg.get("nope")
    with pytest.raises(InvalidInputError, match="callable"):
        reg.register("b", 3)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="non-empty string"):
        reg.register("", lambda: None)


def test_cross_check() -> None:
    reg = BackendRegistry("twist")
    same = {"x": Feasibility(True, 0.5), "y": Feasibility(True, 0.5 + 1e-12)}
    assert reg.cross_check(same, 1e-9, 1.0) is same
    with pytest.raises(BackendDisagreement, match="'x' and 'y' disagree") as info:
        reg.cross_check({"x": Feasibility(True, 0.5), "y": Feasibility(False, -0.5)}, 1e-9, 1.0)
    assert set(info.value.results) == {"x", "y"}
    with pytest.raises(BackendDisagreement):
        reg.cross_check({"x": Feasibility(True, 0.5), "y": Feasibility(True, 0.4)}, 1e-9, 1.0)
    # on the boundary either verdict is acceptable
    edge = {"x": Feasibility(True, 1e-12), "y": Feasibility(False, -1e-12)}
    reg.cross_check(edge, 1e-9, 1.0, compare_margins=False)
    # margins in different units: verdicts only
    reg.cross_check(
        {"x": Feasibility(True, 0.5), "y": Feasibility(True, 30.0)}, 1e-9, 1.0,
        compare_margins=False,
    )
