"""The shared feasibility result types and backend registry."""

from __future__ import annotations

import numpy as np
import pytest

from polycdpr.errors import BackendDisagreement, InvalidInputError
from polycdpr.feasibility import (
    BackendRegistry,
    BatchFeasibility,
    Feasibility,
    Violation,
    batch_of,
)


def test_result_truthiness() -> None:
    ok = Feasibility(True, 0.25, (), "a")
    bad = Feasibility(False, -0.1, (Violation(1, "max", 0, np.array([1.0, 2.0]), 0.1),), "a")
    assert ok and not bad
    assert "cable 2 max limit" in str(bad.violations[0])  # constraint 1, numbered from 1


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


def test_registry_metadata_and_unregister() -> None:
    shared = BackendRegistry("twist")
    shared.register("a", lambda *a: None, batched=True)
    shared.register("b", lambda *a: None)
    assert shared.is_batched("a") and not shared.is_batched("b")
    assert shared.margin_kind("a") == shared.margin_kind("b")
    own = BackendRegistry("wrench", margins_shared=False)
    own.register("a", lambda *a: None, margin_kind="tension")
    own.register("b", lambda *a: None)
    own.register("c", lambda *a: None, margin_kind="tension")
    assert own.margin_kind("a") == own.margin_kind("c") == "tension"
    assert own.margin_kind("b") not in ("tension", own.margin_kind("zzz"))
    # re-registering replaces the metadata too
    own.register("a", lambda *a: None, replace=True, batched=True)
    assert own.is_batched("a") and own.margin_kind("a") != "tension"
    own.unregister("a")
    assert own.names() == ["b", "c"] and not own.is_batched("a")
    with pytest.raises(KeyError):
        own.unregister("a")


def test_batch_of_and_run_fallback() -> None:
    calls: list[tuple[float, object]] = []

    def per_pose(M: np.ndarray, extra: object) -> Feasibility:
        calls.append((float(M[0, 0]), extra))
        k = int(M[0, 0])
        viol = (Violation(2 * k, "max", 0, np.zeros(1), 1.0), Violation(-1, "facet", -1,
                                                                          np.zeros(1), 1.0))
        return Feasibility(k == 0, 1.0 - k, viol if k else (), "p")

    reg = BackendRegistry("twist")
    reg.register("p", per_pose)
    mats = np.arange(3.0)[:, None, None] * np.ones((3, 2, 2))
    out = reg.run("p", mats, False, per_pose=lambda k: (f"pose {k}",))
    assert isinstance(out, BatchFeasibility) and out.method == "p"
    assert out.feasible.tolist() == [True, False, False]
    assert out.margin.tolist() == [1.0, 0.0, -1.0]
    assert out.violations is not None and out.violations.shape == (3, 5)
    assert np.flatnonzero(out.violations.ravel()).tolist() == [5 + 2, 10 + 4]  # -1 sets nothing
    assert calls == [(0.0, "pose 0"), (1.0, "pose 1"), (2.0, "pose 2")]
    one = reg.run("p", mats[:1], True, "shared")
    assert isinstance(one, Feasibility) and calls[-1] == (0.0, "shared")
    reg.register("b", lambda M, *a: ("batch", M.shape), batched=True)
    assert reg.run("b", mats, False, "x") == ("batch", (3, 2, 2))
    wide = batch_of([Feasibility(True, 1.0)], "p", width=4)
    assert wide.violations is not None and wide.violations.shape == (1, 4)


def _batch(feasible: list[bool], margin: list[float]) -> BatchFeasibility:
    return BatchFeasibility(np.array(feasible), np.array(margin))


def test_cross_check_batched() -> None:
    reg = BackendRegistry("twist")
    agree = {"x": _batch([True, False], [0.5, -0.2]), "y": _batch([True, False], [0.5, -0.2])}
    assert reg.cross_check(agree, 1e-9, np.array([1.0, 1.0])) is agree
    with pytest.raises(BackendDisagreement, match="'x' and 'y' disagree at pose 1"):
        reg.cross_check({"x": _batch([True, True], [0.5, 0.2]),
                         "y": _batch([True, False], [0.5, -0.2])}, 1e-9, 1.0)
    # the band is per pose: pose 1 is on the boundary at its own scale only
    edge = {"x": _batch([True, True], [0.5, 1e-6]), "y": _batch([True, False], [0.5, -1e-6])}
    reg.cross_check(edge, 1e-9, np.array([1.0, 1e4]), compare_margins=False)
    with pytest.raises(BackendDisagreement, match="at pose 1"):
        reg.cross_check(edge, 1e-9, np.array([1e4, 1.0]), compare_margins=False)


def test_cross_check_compares_margins_within_a_kind() -> None:
    reg = BackendRegistry("wrench", margins_shared=False)
    for name, kind in (("cap", "wrench"), ("ten", "tension"), ("ten2", "tension")):
        reg.register(name, lambda *a: None, margin_kind=kind)
    ok = {"cap": Feasibility(True, 3.0), "ten": Feasibility(True, 40.0),
          "ten2": Feasibility(True, 40.0)}
    reg.cross_check(ok, 1e-9, 1.0)
    # ten2 differs from ten (same kind, not the reference): caught, naming that pair
    bad = dict(ok, ten2=Feasibility(True, 41.0))
    with pytest.raises(BackendDisagreement, match="'ten' and 'ten2' disagree"):
        reg.cross_check(bad, 1e-9, 1.0)
    batched = {n: BatchFeasibility(np.array([True]), np.array([r.margin]))
               for n, r in bad.items()}
    with pytest.raises(BackendDisagreement, match="'ten' and 'ten2' disagree at pose 0"):
        reg.cross_check(batched, 1e-9, 1.0)
    # an unregistered backend's margin is its own: verdicts only
    reg.cross_check(dict(ok, other=Feasibility(True, -5.0 + 10.0)), 1e-9, 1.0)


def test_check_runs_every_backend_then_cross_checks() -> None:
    reg = BackendRegistry("twist")
    reg.register("a", lambda *a: None)
    reg.register("b", lambda *a: None)
    ran: list[str] = []

    def call(name: str) -> Feasibility:
        ran.append(name)
        return Feasibility(True, 0.5)

    out = reg.check(call, None, 1e-9, np.array([1.0]))
    assert list(out) == ["a", "b"] and ran == ["a", "b"]
    with pytest.raises(InvalidInputError, match="method must be one of"):
        reg.check(call, ["b", "nope"], 1e-9, 1.0)
    assert ran == ["a", "b"]  # nothing ran for the bad list
    with pytest.raises(InvalidInputError, match="at least one"):
        reg.check(call, [], 1e-9, 1.0)
    with pytest.raises(BackendDisagreement, match="'a' and 'b'"):
        reg.check(lambda n: Feasibility(n == "a", 0.5 if n == "a" else -0.5), None, 1e-9, 1.0)
