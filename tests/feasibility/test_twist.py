"""Tests of polycdpr.twist against independent oracles and the seed paper's statements."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from polycdpr import twist
from polycdpr.errors import BackendDisagreement, InvalidInputError
from polycdpr.feasibility import BatchFeasibility, Feasibility
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.vpolytope import VPolytope
from polycdpr.sets.zonotope import Box, Zonotope

SQRT2 = float(np.sqrt(2.0))
UNIT_RTS = Box(-np.ones(2), np.ones(2))  # eqs. (16)-(17)


def box_acvs(m: int, lim: float) -> Box:
    return Box(np.full(m, -lim), np.full(m, lim))


# ------------------------------------------------------------------ oracles


def brute_vertices(S: object) -> np.ndarray:
    """Vertices (or a superset of points whose hull is the set) by brute force."""
    if isinstance(S, Zonotope):
        k = S.generators.shape[1]
        U = np.array(list(itertools.product([-1.0, 1.0], repeat=k))).reshape(-1, k)
        return S.center + U @ S.generators.T
    if isinstance(S, VPolytope):
        return np.asarray(S.vertices)
    raise TypeError(type(S))


def brute_rows(S: object) -> tuple[np.ndarray, np.ndarray]:
    """Unit-norm rows ``C l <= d`` of a full-dimensional ACVS by Qhull (or the user's rows)."""
    if isinstance(S, HPolytope):
        A, b = np.asarray(S.A), np.asarray(S.b)
        if S.Aeq.shape[0]:
            A = np.vstack([A, S.Aeq, -S.Aeq])
            b = np.concatenate([b, S.beq, -S.beq])
    else:
        eq = ConvexHull(brute_vertices(S)).equations
        A, b = eq[:, :-1], -eq[:, -1]
    nrm = np.linalg.norm(A, axis=1)
    return A / nrm[:, None], b / nrm


def oracle_margin(J: np.ndarray, T: np.ndarray, C: np.ndarray, d: np.ndarray) -> float:
    return float((d[:, None] - C @ J @ T.T).min())


# ------------------------------------------------------------------ random instances


def random_robot(rng: np.random.Generator, pattern: str) -> tuple[CableRobot, np.ndarray, object]:
    """A random robot of ``pattern`` and a random pose (position, orientation) inside."""
    dp = 2 if pattern in ("2T", "1R2T") else 3
    n = {"2T": 2, "1R2T": 3, "3T": 3, "3R3T": 6}[pattern]
    m = n + int(rng.integers(1, 3))
    a = rng.uniform(-3, 3, size=(m, dp))
    b = None if pattern in ("2T", "3T") else rng.uniform(-0.3, 0.3, size=(m, dp))
    robot = CableRobot(a, b, motion_pattern=pattern, velocity_limits=np.tile([-1.5, 1.5], (m, 1)))
    p = rng.uniform(-0.5, 0.5, size=dp)
    ori: object = None
    if pattern == "1R2T":
        ori = float(rng.uniform(-1, 1))
    elif pattern == "3R3T":
        ori = Rotation.random(random_state=int(rng.integers(1 << 31))).as_matrix()
    return robot, p, ori


def random_rts(rng: np.random.Generator, n: int, kind: str) -> Any:
    # a random size, so that both verdicts occur
    size = rng.uniform(0.05, 1.0)
    c = rng.uniform(-0.3, 0.3, size=n) * size
    if kind == "box":
        h = rng.uniform(0.1, 1.0, size=n) * size
        return Box(c - h, c + h)
    if kind == "zonotope":
        k = int(rng.integers(1, n + 3))
        return Zonotope(c, rng.normal(size=(n, k)) * 0.5 * size)
    pts = c + rng.normal(size=(n + 1 + int(rng.integers(0, 5)), n)) * size
    if kind == "vpolytope":
        return VPolytope(pts)
    return VPolytope(pts).to_h()  # "hpolytope": an H-polytope RTS (cdd)


def random_acvs(rng: np.random.Generator, m: int, kind: str) -> Any:
    lim = rng.uniform(0.5, 2.0, size=m)
    if kind == "box":
        return Box(-lim * rng.uniform(0.5, 1.0, size=m), lim)
    if kind == "coupled":
        # box limits plus |l1 + l2| <= c: cables sharing a power budget
        eye = np.eye(m)
        rows = [eye, -eye]
        rhs = [lim, lim]
        if m >= 2:
            s = np.zeros(m)
            s[:2] = 1.0
            rows += [s[None], -s[None]]
            cc = 0.8 * (lim[0] + lim[1]) / 2
            rhs += [np.array([cc]), np.array([cc])]
        return HPolytope(np.vstack(rows), np.concatenate(rhs))
    if kind == "zonotope":
        return Zonotope(rng.uniform(-0.1, 0.1, m), rng.normal(size=(m, m + 1)))
    return VPolytope(rng.normal(size=(m + 4, m)) + 0.0)  # "vpolytope"


def rank_deficient_J(rng: np.random.Generator, m: int, n: int, r: int) -> np.ndarray:
    return rng.normal(size=(m, r)) @ rng.normal(size=(r, n))


# ------------------------------------------------------------------ backends agree


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    pattern=st.sampled_from(["2T", "1R2T", "3T", "3R3T"]),
    rts_kind=st.sampled_from(["box", "zonotope", "vpolytope", "hpolytope"]),
    acvs_kind=st.sampled_from(["box", "coupled", "zonotope", "vpolytope"]),
)
def test_backends_agree_on_random_robots(seed: int, pattern: str, rts_kind: str, acvs_kind: str
                                         ) -> None:
    rng = np.random.default_rng(seed)
    robot, p, ori = random_robot(rng, pattern)
    if acvs_kind in ("zonotope", "vpolytope") and robot.m > 4:
        acvs_kind = "coupled"  # keep Qhull/cdd in small dimension
    J = robot.jacobian(p, ori)
    rts = random_rts(rng, robot.n, rts_kind if robot.n <= 3 or rts_kind == "box" else "box")
    acvs = random_acvs(rng, robot.m, acvs_kind)
    results = twist.cross_check(J, rts, acvs)
    assert set(results) >= {"cable-space", "twist-space", "lp"}
    T = brute_vertices(rts) if not isinstance(rts, HPolytope) else rts.vertices
    C, d = brute_rows(acvs)
    want = oracle_margin(J, T, C, d)
    scale = max(np.abs(d).max(), np.abs(C @ J @ T.T).max())
    for name, res in results.items():
        assert isinstance(res, Feasibility)
        tol = 1e-7 if name == "lp" else 1e-9
        assert res.margin == pytest.approx(want, abs=tol * scale), name
        if abs(want) > 1e-6 * scale:
            assert bool(res) == (want >= 0), name


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    rts_kind=st.sampled_from(["box", "zonotope", "vpolytope", "hpolytope"]),
    acvs_kind=st.sampled_from(["box", "coupled", "zonotope", "vpolytope"]),
    rank=st.integers(0, 2),
)
def test_backends_agree_for_rank_deficient_J(seed: int, rts_kind: str, acvs_kind: str, rank: int
                                            ) -> None:
    _check_rank_deficient(seed, rts_kind, acvs_kind, rank)


# cases other hypothesis versions draw (the derandomised draws change with the version):
# the available twist set is empty for rows parallel to rounding (no exact Farkas vector:
# the exact data keep points ~1e16 away), or unbounded along ker J where the exact data
# close it; each raised NumericalError or called the set bounded before
@pytest.mark.parametrize("seed, rts_kind, acvs_kind, rank", [
    (0, "zonotope", "vpolytope", 1), (4, "box", "vpolytope", 1),
    (48, "vpolytope", "vpolytope", 1), (49, "zonotope", "vpolytope", 1),
    (1, "vpolytope", "zonotope", 1), (1, "hpolytope", "zonotope", 1),
])
def test_rank_deficient_J_cases_near_rounding(seed: int, rts_kind: str, acvs_kind: str,
                                              rank: int) -> None:
    _check_rank_deficient(seed, rts_kind, acvs_kind, rank)


def _check_rank_deficient(seed: int, rts_kind: str, acvs_kind: str, rank: int) -> None:
    rng = np.random.default_rng(seed)
    m, n = 4, 3
    J = rank_deficient_J(rng, m, n, rank)
    rts = random_rts(rng, n, rts_kind)
    acvs = random_acvs(rng, m, acvs_kind)
    results = twist.cross_check(J, rts, acvs)
    T = brute_vertices(rts) if not isinstance(rts, HPolytope) else rts.vertices
    C, d = brute_rows(acvs)
    want = oracle_margin(J, T, C, d)
    for res in results.values():
        assert res.margin == pytest.approx(want, abs=1e-7 * max(1.0, np.abs(d).max()))
    ats = twist.available_twist_set(J, acvs)
    assert ats.is_empty() or not ats.is_bounded()  # unbounded along ker J (or empty: 0 ∉ ACVS)


def test_collinear_cables_give_rank_one_rcvs() -> None:
    # three exit points on the x axis, the point mass on it: all cables along ±x
    robot = CableRobot([[-2.0, 0.0], [3.0, 0.0], [5.0, 0.0]], motion_pattern="2T")
    J = robot.jacobian([1.0, 0.0])
    assert np.linalg.matrix_rank(J) == 1
    rcvs = twist.required_cable_velocity_set(J, UNIT_RTS)
    assert rcvs.dim() == 1
    H = rcvs.to_h()
    assert H.Aeq.shape[0] == 2  # range(J) is a line in R^3: two equalities
    # the images of the RTS vertices are in, a point off range(J) is not
    T = UNIT_RTS.vertices
    assert np.all(rcvs.contains_points(T @ J.T))
    off = J @ np.array([0.5, 0.0]) + np.array([0.0, 0.0, 0.1]) - np.array([0.0, 0.1, 0.0])
    assert not rcvs.contains_points(off)
    ats = twist.available_twist_set(J, box_acvs(3, 1.0))
    assert not ats.is_bounded()
    assert ats.contains_points([0.5, 100.0])  # any velocity along y needs no cable motion
    res = twist.cross_check(J, UNIT_RTS, box_acvs(3, 1.0))
    assert all(r.feasible for r in res.values())
    assert res["cable-space"].margin == pytest.approx(0.0, abs=1e-12)


# ------------------------------------------------------------------ the seed paper


@pytest.fixture(scope="module")
def paper() -> CableRobot:
    return load_robot("paper-planar")


def interior_grid(k: int = 60) -> np.ndarray:
    xs = np.linspace(0.02, 3.48, k)
    ys = np.linspace(0.02, 2.48, k)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([X.ravel(), Y.ravel()], axis=1)


def test_paper_mrcv_at_most_sqrt2_and_reaches_it_at_45_degrees(paper: CableRobot) -> None:
    P = interior_grid()
    mrcv = twist.max_required_cable_velocity(paper.jacobian(P), UNIT_RTS)
    assert mrcv.shape == (P.shape[0], 3)
    assert mrcv.max() <= SQRT2 * (1 + 1e-12)
    # P = (1, 1): cable 1 at 45°; P = (2.5, 1): cable 2 at 45°
    assert twist.max_required_cable_velocity(paper.jacobian([1.0, 1.0]), UNIT_RTS)[0] == \
        pytest.approx(SQRT2, rel=1e-12)
    assert twist.max_required_cable_velocity(paper.jacobian([2.5, 1.0]), UNIT_RTS)[1] == \
        pytest.approx(SQRT2, rel=1e-12)
    # a vertical cable needs only 1 m/s
    assert twist.max_required_cable_velocity(paper.jacobian([1.75, 1.0]), UNIT_RTS)[2] == \
        pytest.approx(1.0, rel=1e-12)


def test_paper_whole_workspace_feasible_at_sqrt2(paper: CableRobot) -> None:
    J = paper.jacobian(interior_grid())
    for method in ("cable-space", "twist-space"):
        res = twist.twist_feasible(J, UNIT_RTS, box_acvs(3, SQRT2), method=method)
        assert isinstance(res, BatchFeasibility)
        assert res.feasible.all()
    # just below sqrt(2) the 45° poses fail
    res = twist.twist_feasible(J, UNIT_RTS, box_acvs(3, 1.4))
    assert isinstance(res, BatchFeasibility)
    assert not res.feasible.all()


def test_paper_fig5_configurations(paper: CableRobot) -> None:
    acvs = box_acvs(3, 1.3)  # eq. (18)
    ok = twist.cross_check(paper.jacobian([1.75, 0.3]), UNIT_RTS, acvs)
    bad = twist.cross_check(paper.jacobian([1.75, 1.0]), UNIT_RTS, acvs)
    for name in ("cable-space", "twist-space", "lp"):
        assert ok[name].feasible and ok[name].margin > 0
        assert not bad[name].feasible and bad[name].margin < 0
    # at (1.75, 1) cables 1 and 2 need 1.364 m/s (cos + sin of 29.7°), cable 3 only 1
    v = bad["twist-space"].violations
    assert {x.constraint for x in v} == {0, 1}
    assert {x.limit for x in v} == {"max", "min"}
    worst = v[0]
    assert worst.excess == pytest.approx(-bad["twist-space"].margin)
    J = paper.jacobian([1.75, 1.0])
    lim = 1.3 if worst.limit == "max" else -1.3
    assert J[worst.constraint] @ worst.point - lim == pytest.approx(
        worst.excess if worst.limit == "max" else -worst.excess
    )
    assert any(np.allclose(worst.point, t) for t in UNIT_RTS.vertices)
    for name in ("cable-space", "twist-space"):
        for x in bad[name].violations:
            np.testing.assert_allclose(UNIT_RTS.vertices[x.point_index], x.point)
    assert {(x.constraint, x.limit) for x in bad["cable-space"].violations} == {
        (x.constraint, x.limit) for x in bad["twist-space"].violations
    }
    # some poses of the workspace are feasible at 1.3 m/s, some are not
    res = twist.twist_feasible(paper.jacobian(interior_grid()), UNIT_RTS, acvs)
    assert isinstance(res, BatchFeasibility)
    assert res.feasible.any() and not res.feasible.all()


# ------------------------------------------------------------------ batches


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    rts_kind=st.sampled_from(["box", "zonotope", "vpolytope"]),
    acvs_kind=st.sampled_from(["box", "coupled", "zonotope"]),
)
def test_batch_equals_pose_by_pose(seed: int, rts_kind: str, acvs_kind: str) -> None:
    rng = np.random.default_rng(seed)
    m, n, N = 4, 3, 6
    J = rng.normal(size=(N, m, n))
    J[0] = rank_deficient_J(rng, m, n, 1)
    rts = random_rts(rng, n, rts_kind)
    acvs = random_acvs(rng, m, acvs_kind)
    for method in ("cable-space", "twist-space"):
        batch = twist.twist_feasible(J, rts, acvs, method=method)
        assert isinstance(batch, BatchFeasibility) and len(batch) == N
        for k in range(N):
            one = twist.twist_feasible(J[k], rts, acvs, method=method)
            assert isinstance(one, Feasibility)
            assert bool(batch.feasible[k]) == bool(one)
            assert batch.margin[k] == pytest.approx(one.margin, rel=1e-12, abs=1e-12)
            assert batch.violations is not None
            assert set(np.flatnonzero(batch.violations[k])) == {v.constraint
                                                                 for v in one.violations}
    lo, hi = twist.required_cable_velocity_range(J, rts)
    for k in range(N):
        lo1, hi1 = twist.required_cable_velocity_range(J[k], rts)
        np.testing.assert_allclose(lo[k], lo1, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(hi[k], hi1, rtol=1e-12, atol=1e-12)
    twist.cross_check(J, rts, acvs)


def test_lp_backend_batched_and_cross_check_batched() -> None:
    rng = np.random.default_rng(3)
    J = rng.normal(size=(4, 3, 2))
    rts = VPolytope(rng.normal(size=(6, 2)))  # a random (hexagon-like) polygon
    acvs = random_acvs(rng, 3, "coupled")
    out = twist.cross_check(J, rts, acvs)
    np.testing.assert_allclose(out["lp"].margin, out["cable-space"].margin, atol=1e-7)


# ------------------------------------------------------------------ MRCV, sets, capacity


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(["box", "zonotope", "vpolytope"]))
def test_mrcv_and_range_match_brute_force(seed: int, kind: str) -> None:
    rng = np.random.default_rng(seed)
    m, n = int(rng.integers(1, 6)), int(rng.integers(1, 4))
    J = rng.normal(size=(m, n))
    rts = random_rts(rng, n, kind)
    L = brute_vertices(rts) @ J.T
    lo, hi = twist.required_cable_velocity_range(J, rts)
    np.testing.assert_allclose(lo, L.min(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(hi, L.max(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        twist.max_required_cable_velocity(J, rts), np.abs(L).max(axis=0), rtol=1e-12, atol=1e-12
    )


def test_rcvs_and_ats_types_and_membership() -> None:
    rng = np.random.default_rng(7)
    J = rng.normal(size=(4, 2))
    rcvs = twist.required_cable_velocity_set(J, UNIT_RTS)
    assert isinstance(rcvs, Zonotope) and rcvs.dim() == 2 and rcvs.ambient_dim == 4
    assert rcvs.to_h().Aeq.shape[0] == 2  # a plane in R^4
    hexagon = VPolytope(np.array([[np.cos(a), np.sin(a)] for a in np.arange(6) * np.pi / 3]))
    rv = twist.required_cable_velocity_set(J, hexagon)
    assert isinstance(rv, VPolytope) and rv.dim() == 2
    rh = twist.required_cable_velocity_set(J, hexagon.to_h())
    assert isinstance(rh, VPolytope) and rh.dim() == 2
    acvs = box_acvs(4, 1.0)
    ats = twist.available_twist_set(J, acvs)
    np.testing.assert_allclose(ats.A, np.vstack([J, -J]))  # eq. (13)
    np.testing.assert_allclose(ats.b, np.ones(8))
    t = rng.uniform(-2, 2, size=(200, 2))
    np.testing.assert_array_equal(ats.contains_points(t), acvs.contains_points(t @ J.T))
    coupled = random_acvs(rng, 4, "coupled")
    ats2 = twist.available_twist_set(J, coupled)  # eq. (10)
    np.testing.assert_array_equal(ats2.contains_points(t), coupled.contains_points(t @ J.T))


def test_twist_capacity_closed_form_and_bisection() -> None:
    rng = np.random.default_rng(11)
    for _ in range(10):
        J = rng.normal(size=(4, 3))
        rts = Box(rng.uniform(-1, -0.2, 3), rng.uniform(0.1, 1.0, 3))  # not centred
        acvs = random_acvs(rng, 4, "coupled")
        s = twist.twist_capacity(J, rts, acvs)
        assert 0 < s < np.inf
        scaled = Box(s * rts.lo, s * rts.hi)
        res = twist.twist_feasible(J, scaled, acvs)
        assert res.margin == pytest.approx(0.0, abs=1e-9)
        assert twist.twist_feasible(J, Box(0.99 * s * rts.lo, 0.99 * s * rts.hi), acvs)
        assert not twist.twist_feasible(J, Box(1.01 * s * rts.lo, 1.01 * s * rts.hi), acvs)
        assert bool(twist.twist_feasible(J, rts, acvs)) == (s >= 1)
    # batched equals single
    Jb = rng.normal(size=(5, 4, 3))
    sb = twist.twist_capacity(Jb, Box(-np.ones(3), np.ones(3)), box_acvs(4, 1.0))
    assert isinstance(sb, np.ndarray)
    for k in range(5):
        assert sb[k] == pytest.approx(
            twist.twist_capacity(Jb[k], Box(-np.ones(3), np.ones(3)), box_acvs(4, 1.0))
        )
    # the box closed form: min_i l_max / MRCV_i
    J = rng.normal(size=(4, 3))
    s = twist.twist_capacity(J, Box(-np.ones(3), np.ones(3)), box_acvs(4, 2.0))
    mr = twist.max_required_cable_velocity(J, Box(-np.ones(3), np.ones(3)))
    assert s == pytest.approx((2.0 / mr).min())


def test_twist_capacity_special_cases() -> None:
    J = np.array([[1.0, 0.0], [0.0, 0.0]])
    # RTS along ker J: every scaling works
    assert twist.twist_capacity(J, Box([0.0, -1.0], [0.0, 1.0]), box_acvs(2, 1.0)) == np.inf
    # cable 1 must move forward at 0.5 to 1 m/s: the RTS [1, 2] x {0} scales in [0.5, 0.5]
    acvs = Box([0.5, -1.0], [1.0, 1.0])
    lo, hi = twist.twist_capacity(J, Box([1.0, 0.0], [2.0, 0.0]), acvs, return_interval=True)
    assert lo == pytest.approx(0.5) and hi == pytest.approx(0.5)
    # a symmetric RTS cannot satisfy l̇_1 >= 0.5: no s >= 0 works
    lo, hi = twist.twist_capacity(J, UNIT_RTS, acvs, return_interval=True)
    assert hi == -np.inf and lo == np.inf


# ------------------------------------------------------------------ TFW conditions


def test_tfw_conditions_bound_the_feasible_workspace(paper: CableRobot) -> None:
    conds = twist.tfw_conditions(paper, UNIT_RTS, box_acvs(3, 1.3))
    assert len(conds) == 2 * 3 * 4
    assert {c.limit for c in conds} == {"max", "min"}
    P = interior_grid(30)
    values = np.stack([c(P) for c in conds], axis=1)
    res = twist.twist_feasible(paper.jacobian(P), UNIT_RTS, box_acvs(3, 1.3))
    np.testing.assert_allclose(values.min(axis=1), res.margin, atol=1e-12)
    np.testing.assert_array_equal(values.min(axis=1) >= 0, res.feasible)
    c = conds[0]
    J = paper.jacobian([1.0, 1.0])
    want = c.bound - c.row @ J @ c.twist
    assert float(c(np.array([1.0, 1.0]))) == pytest.approx(want)
    # a coupled ACVS row involves two cables; default ACVS comes from the robot's limits
    coupled = random_acvs(np.random.default_rng(0), 3, "coupled")
    cc = twist.tfw_conditions(paper, UNIT_RTS, coupled)
    assert any(len(x.cables) == 2 for x in cc)
    assert len(twist.tfw_conditions(paper, UNIT_RTS)) == 24


def test_tfw_conditions_rotating_robot() -> None:
    robot = load_robot("cogiro")
    rts = Box(np.full(6, -0.5), np.full(6, 0.5))
    conds = twist.tfw_conditions(robot, rts, box_acvs(8, 1.75))
    assert len(conds) == 2 * 8 * 64
    P = np.array([[0.0, 0.0, 2.0], [1.0, -1.0, 3.0]])
    R = Rotation.from_euler("z", [[0.1], [-0.2]]).as_matrix()
    vals = np.stack([c(P, R) for c in conds[:: 37]], axis=1)
    assert vals.shape == (2, len(conds[::37]))


# ------------------------------------------------------------------ backends, errors


def test_register_backend_and_disagreement_is_raised() -> None:
    J = np.array([[1.0, 0.5], [-0.3, 1.0], [0.2, -1.0]])
    acvs = box_acvs(3, 1.0)

    def wrong(J: np.ndarray, rts: object, acvs: object, tol: object) -> Feasibility:
        return Feasibility(True, 123.0, (), "wrong")

    twist.register_backend("test-wrong", wrong)
    try:
        with pytest.raises(InvalidInputError):
            twist.register_backend("test-wrong", wrong)
        batch = twist.twist_feasible(np.stack([J, J]), UNIT_RTS, acvs, method="test-wrong")
        assert isinstance(batch, BatchFeasibility) and batch.margin.tolist() == [123.0, 123.0]
        with pytest.raises(BackendDisagreement, match="test-wrong") as info:
            twist.cross_check(J, UNIT_RTS, acvs)
        assert "123" in str(info.value) and "cable-space" in str(info.value)
        with pytest.raises(BackendDisagreement, match="pose 0"):
            twist.cross_check(np.stack([J, J]), UNIT_RTS, acvs)
    finally:
        twist.BACKENDS.unregister("test-wrong")
    assert "test-wrong" not in twist.BACKENDS.names()


def test_bad_input_gets_clear_errors() -> None:
    J = np.ones((3, 2))
    acvs = box_acvs(3, 1.0)
    with pytest.raises(InvalidInputError, match="rts lives in R\\^3"):
        twist.twist_feasible(J, Box(-np.ones(3), np.ones(3)), acvs)
    with pytest.raises(InvalidInputError, match="acvs lives in R\\^2"):
        twist.twist_feasible(J, UNIT_RTS, box_acvs(2, 1.0))
    with pytest.raises(InvalidInputError, match="rts is empty"):
        twist.twist_feasible(J, VPolytope(np.zeros((0, 2))), acvs)
    empty_acvs = HPolytope(np.array([[1.0, 0, 0], [-1.0, 0, 0]]), np.array([-1.0, -1.0]))
    with pytest.raises(InvalidInputError, match="acvs is empty"):
        twist.twist_feasible(J, UNIT_RTS, empty_acvs)
    Jn = J.copy()
    Jn[1, 1] = np.nan
    with pytest.raises(InvalidInputError, match="J must be finite"):
        twist.twist_feasible(Jn, UNIT_RTS, acvs)
    with pytest.raises(InvalidInputError, match="J must be finite"):
        twist.max_required_cable_velocity(Jn, UNIT_RTS)
    with pytest.raises(InvalidInputError, match="J must be a matrix"):
        twist.twist_feasible(np.ones(3), UNIT_RTS, acvs)
    with pytest.raises(InvalidInputError, match="method must be one of"):
        twist.twist_feasible(J, UNIT_RTS, acvs, method="nope")
    with pytest.raises(InvalidInputError, match="rts must be bounded"):
        twist.twist_feasible(J, HPolytope(np.array([[1.0, 0.0]]), np.array([1.0])), acvs)
    with pytest.raises(InvalidInputError, match="polycdpr set"):
        twist.twist_feasible(J, np.ones(2), acvs)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="one Jacobian"):
        twist.required_cable_velocity_set(np.ones((2, 3, 2)), UNIT_RTS)
    with pytest.raises(InvalidInputError, match="tol"):
        twist.twist_feasible(J, UNIT_RTS, acvs, tol=-1.0)


def test_tfw_values_equal_each_condition(paper: CableRobot) -> None:
    conds = twist.tfw_conditions(paper, UNIT_RTS, box_acvs(3, 1.3))
    P = interior_grid(10)
    V = twist.tfw_values(conds, P)
    assert V.shape == (P.shape[0], len(conds))
    for k in (0, 5, len(conds) - 1):
        np.testing.assert_allclose(V[:, k], conds[k](P), atol=1e-15)
    with pytest.raises(InvalidInputError, match="empty"):
        twist.tfw_values([], P)


@pytest.mark.parametrize("unit", [1e-3, 1.0, 1e3])
def test_verdicts_do_not_depend_on_units(unit: float) -> None:
    rng = np.random.default_rng(21)
    J = rng.normal(size=(20, 4, 3))
    rts = Zonotope(np.full(3, 0.1), rng.normal(size=(3, 4)) * 0.4)
    acvs = random_acvs(rng, 4, "coupled")
    base = twist.twist_feasible(J, rts, acvs)
    s_rts = Zonotope(unit * rts.center, unit * rts.generators)
    s_acvs = HPolytope(acvs.A, unit * acvs.b)
    scaled = twist.twist_feasible(J, s_rts, s_acvs)
    np.testing.assert_array_equal(base.feasible, scaled.feasible)
    np.testing.assert_allclose(scaled.margin, unit * base.margin, rtol=1e-12)
    twist.cross_check(J[:3], s_rts, s_acvs)


def test_acvs_with_an_equality_locked_cable() -> None:
    # cable 3 must not move (l̇_3 = 0), cables 1, 2 within ±1 m/s
    A = np.vstack([np.eye(3)[:2], -np.eye(3)[:2]])
    acvs = HPolytope(A, np.ones(4), Aeq=np.eye(3)[2:], beq=np.zeros(1))
    J = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, -1.0]])
    seg = VPolytope(np.array([[0.5, 0.5], [-0.5, -0.5]]))  # along ker J_3
    res = twist.cross_check(J, seg, acvs)
    assert all(r.feasible for r in res.values())
    bad = twist.cross_check(J, UNIT_RTS, acvs)
    assert not any(r.feasible for r in bad.values())
    v = bad["twist-space"].violations
    assert {x.limit for x in v} == {"equality"} and {x.constraint for x in v} == {4}
    assert bad["cable-space"].margin == pytest.approx(-2.0)  # |l̇_3| = |1 - (-1)| at (1, -1)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    rts_kind=st.sampled_from(["box", "zonotope", "vpolytope"]),
    acvs_kind=st.sampled_from(["box", "coupled", "vpolytope"]),
)
def test_singular_pose_of_a_spatial_robot(seed: int, rts_kind: str, acvs_kind: str) -> None:
    # a 3T robot whose exit points and point mass all lie in the plane z = 0: every
    # cable is horizontal, J has rank 2 and vertical velocities need no cable motion
    rng = np.random.default_rng(seed)
    a = np.column_stack([rng.uniform(-3, 3, size=(4, 2)), np.zeros(4)])
    robot = CableRobot(a, motion_pattern="3T")
    J = robot.jacobian(np.array([*rng.uniform(-0.5, 0.5, 2), 0.0]))
    assert np.linalg.matrix_rank(J) == 2
    rts = random_rts(rng, 3, rts_kind)
    acvs = random_acvs(rng, 4, acvs_kind)
    results = twist.cross_check(J, rts, acvs)
    T = brute_vertices(rts)
    C, d = brute_rows(acvs)
    want = oracle_margin(J, T, C, d)
    for res in results.values():
        assert res.margin == pytest.approx(want, abs=1e-7 * max(1.0, np.abs(d).max()))
    assert twist.required_cable_velocity_set(J, Box(-np.ones(3), np.ones(3))).dim() == 2
    ats = twist.available_twist_set(J, acvs)
    if not ats.is_empty():
        assert not ats.is_bounded()
        t0 = ats.chebyshev_center()[0]
        assert ats.contains_points(t0 + np.array([0.0, 0.0, 1e6]))
