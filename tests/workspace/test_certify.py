"""Certified workspaces: every proved box agrees with the pointwise tests everywhere.

Oracles: ``robot.jacobian`` at sampled poses (enclosures), ``twist.twist_feasible`` and
``wrench.wrench_feasible`` at 10^4+ poses drawn inside the proved boxes, on their
corners and on their faces; the seed paper's sqrt(2) statement; a grid sweep.
"""

from __future__ import annotations

import itertools
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from polycdpr import Box, CableRobot, HPolytope, VPolytope, Zonotope, load_robot, twist, wrench
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import as_batch
from polycdpr.sets.base import ConvexSet
from polycdpr.workspace.certified import (
    CertifiedWorkspace,
    certify,
    jacobian_enclosure,
    twist_box_status,
    wrench_box_status,
)

PAPER_REGION = ([0.0, 0.0], [3.5, 2.5])


def tc(rts: Any, acvs: Any = None) -> SimpleNamespace:
    return SimpleNamespace(rts=rts, acvs=acvs)


def wc(rws: Any, tensions: Any = None, gravity: bool = False) -> SimpleNamespace:
    return SimpleNamespace(rws=rws, tensions=tensions, gravity=gravity)


def sample_boxes(lo: np.ndarray, hi: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """n points in the boxes (lo, hi): a third inside, a third on corners, a third on faces."""
    k = rng.integers(0, lo.shape[0], n)
    t = rng.uniform(size=(n, lo.shape[1]))
    third = n // 3
    t[third:2 * third] = rng.integers(0, 2, (third, lo.shape[1]))  # corners
    face = rng.integers(0, lo.shape[1], n - 2 * third)
    t[2 * third + np.arange(n - 2 * third), face] = rng.integers(0, 2, n - 2 * third)
    return lo[k] + t * (hi[k] - lo[k])


def check_sound(cw: CertifiedWorkspace, verdict: Any, n: int = 10_000, seed: int = 0) -> dict:
    """Pointwise verdicts inside proved boxes; returns how many poses each status got."""
    rng = np.random.default_rng(seed)
    counts = {}
    for status, expect in (("feasible", True), ("infeasible", False)):
        m = cw.status == status
        if not m.any():
            counts[status] = 0
            continue
        X = sample_boxes(cw.lo[m], cw.hi[m], n, rng)
        got = verdict(X)
        assert (got == expect).all(), (status, X[got != expect][:5])
        counts[status] = n
    return counts


def twist_verdict(robot: CableRobot, rts: Any, acvs: Any, orientation: Any = None) -> Any:
    if acvs is None:
        assert robot.velocity_limits is not None
        acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])

    def f(X: np.ndarray) -> np.ndarray:
        return as_batch(twist.twist_feasible(robot.jacobian(X, orientation), rts, acvs)).feasible
    return f


def wrench_verdict(robot: CableRobot, rws: Any, gravity: bool = False) -> Any:
    assert robot.tension_limits is not None
    ten = Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])

    def f(X: np.ndarray) -> np.ndarray:
        we = robot.gravity_wrench(X) if gravity else None
        return as_batch(
            wrench.wrench_feasible(robot.wrench_matrix(X), rws, ten, external_wrench=we)
        ).feasible
    return f


def random_robot(pattern: str, seed: int) -> CableRobot:
    rng = np.random.default_rng(seed)
    dp = 2 if pattern.startswith(("2T", "1R2T")) else 3
    translating = pattern.endswith("+b")  # a platform that translates, b_i != 0
    pattern = pattern.removesuffix("+b")
    m = {"2T": 3, "1R2T": 4, "3T": 5, "3R3T": 8}[pattern] + int(rng.integers(0, 2))
    a = rng.uniform(0.0, 3.0, (m, dp))
    point = pattern in ("2T", "3T") and not translating
    b = None if point else rng.uniform(-0.2, 0.2, (m, dp))
    lim = rng.uniform(0.8, 1.5)
    return CableRobot(a, b, pattern, velocity_limits=np.tile([-lim, lim], (m, 1)),
                      tension_limits=np.tile([1.0, 100.0], (m, 1)), mass=1.0,
                      name=f"random-{pattern}-{seed}")


def frame_region(robot: CableRobot, shrink: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    fb = robot.frame_bounds
    pad = shrink * (fb[:, 1] - fb[:, 0])
    return fb[:, 0] + pad, fb[:, 1] - pad


# ------------------------------------------------------------------ enclosures


@pytest.mark.parametrize("pattern", ["2T", "2T+b", "1R2T", "3T", "3T+b", "3R3T"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_jacobian_enclosure_holds_every_sampled_row(pattern: str, seed: int) -> None:
    robot = random_robot(pattern, seed)
    rng = np.random.default_rng(seed)
    K = 40
    dp = robot.dp
    lo = rng.uniform(0.0, 3.0, (K, dp))
    hi = lo + rng.uniform(0.0, 0.3, (K, dp))
    orientation: Any = None
    if pattern == "1R2T":
        orientation = (-0.3, 0.4)
    elif pattern == "3R3T":
        from scipy.spatial.transform import Rotation

        orientation = Rotation.from_rotvec([0.1, -0.2, 0.3]).as_matrix()
    J, singular = jacobian_enclosure(robot, lo, hi, orientation)
    assert J.shape == (K, robot.m, robot.n)
    X = sample_boxes(lo, hi, 3000, rng)
    k = np.array([np.flatnonzero(((x >= lo) & (x <= hi)).all(axis=1))[0] for x in X])
    if pattern == "1R2T":
        th = rng.uniform(-0.3, 0.4, len(X))
        th[:10] = -0.3
        th[10:20] = 0.4
        Jx = robot.jacobian(X, th)
    else:
        Jx = robot.jacobian(X, orientation)
    ok = ~singular[k]
    assert ok.sum() > 1000
    assert (J.lo[k][ok] <= Jx[ok]).all() and (Jx[ok] <= J.hi[k][ok]).all()


def test_enclosure_of_a_point_is_a_few_ulps_wide() -> None:
    robot = load_robot("cogiro")
    p = np.array([[0.3, -0.2, 2.0]])
    J, _ = jacobian_enclosure(robot, p, p)
    assert (J.hi - J.lo).max() < 1e-13
    Jp = robot.jacobian(p[0])
    assert (J.lo[0] <= Jp).all() and (Jp <= J.hi[0]).all()


def test_boxes_holding_an_exit_point_are_singular_and_never_decided() -> None:
    robot = load_robot("paper-planar")
    lo = np.array([[-0.0, -0.0], [1.7, 2.4]])
    hi = np.array([[0.1, 0.1], [1.8, 2.5]])
    _, singular = jacobian_enclosure(robot, lo, hi)
    assert singular.all()
    f, i = twist_box_status(robot, lo, hi, Box([-1, -1], [1, 1]))
    assert not f.any() and not i.any()


# ------------------------------------------------------------------ twist soundness


def test_paper_case_at_1_3_is_sound_and_brackets_the_grid_fraction() -> None:
    robot = load_robot("paper-planar")
    rts = Box([-1, -1], [1, 1])
    cw = certify(robot, PAPER_REGION, [tc(rts)], min_width=0.005)
    counts = check_sound(cw, twist_verdict(robot, rts, None), n=12_000)
    assert counts == {"feasible": 12_000, "infeasible": 12_000}
    f = cw.fraction("feasible")
    assert f <= 0.1097 <= f + cw.fraction("undetermined")
    assert cw.fraction("undetermined") < 0.01
    assert abs(cw.volume() - 3.5 * 2.5) < 1e-12


def test_sqrt2_statement_whole_frame_feasible_except_near_exit_points() -> None:
    robot = load_robot("paper-planar")
    lim = 1.01 * np.sqrt(2.0)
    cw = certify(robot, PAPER_REGION, [tc(Box([-1, -1], [1, 1]), Box([-lim] * 3, [lim] * 3))],
                 min_width=0.001)
    assert cw.volume("infeasible") == 0.0
    bad = cw.status != "feasible"
    # every box not proved feasible lies within 0.1 m of an exit point
    a = robot.exit_points
    far = np.maximum(np.abs(cw.lo[bad][:, None] - a), np.abs(cw.hi[bad][:, None] - a))
    reach = np.sqrt((far**2).sum(axis=-1)).min(axis=1)
    assert (reach <= 0.1).all(), reach.max()
    assert cw.fraction("feasible") > 0.99


def test_grid_misses_a_thin_infeasible_sliver_that_certification_finds() -> None:
    # limits a hair below sqrt(2): only thin wedges around the 45° rays from the exit
    # points are infeasible (|u_x| + |u_y| = sqrt(2) cos(angle off the diagonal))
    robot = load_robot("paper-planar")
    lim = np.sqrt(2.0) * (1.0 - 2e-6)
    rts, acvs = Box([-1, -1], [1, 1]), Box([-lim] * 3, [lim] * 3)
    # a 101 x 73 grid over the frame (3.5 cm steps; exit points left out) sees nothing
    xs, ys = np.linspace(0.0, 3.5, 101), np.linspace(0.0, 2.5, 73)
    G = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    G = G[(np.abs(G[:, None] - robot.exit_points).sum(axis=-1) > 1e-6).all(axis=1)]
    assert as_batch(twist.twist_feasible(robot.jacobian(G), rts, acvs)).feasible.all()
    # certification of a piece of the frame crossed by the diagonal from A1 finds it
    region = ([0.8, 0.8], [1.3, 1.2])
    cw = certify(robot, region, [tc(rts, acvs)], min_width=0.0005)
    assert cw.volume("infeasible") > 0.0
    check_sound(cw, twist_verdict(robot, rts, acvs), n=10_000)


def test_undetermined_volume_shrinks_as_min_width_halves() -> None:
    robot = load_robot("paper-planar")
    cond = tc(Box([-1, -1], [1, 1]))
    und = [certify(robot, PAPER_REGION, [cond], min_width=w).volume("undetermined")
           for w in (0.08, 0.04, 0.02, 0.01)]
    assert all(b < a for a, b in itertools.pairwise(und)), und


@pytest.mark.parametrize("pattern", ["2T", "3T", "2T+b", "3T+b"])
@pytest.mark.parametrize("seed", [3, 4])
def test_random_point_mass_robots_twist(pattern: str, seed: int) -> None:
    robot = random_robot(pattern, seed)
    n = robot.n
    rts = Box(-0.5 * np.ones(n), 0.6 * np.ones(n))
    cw = certify(robot, frame_region(robot, 0.05), [tc(rts)],
                 min_width=0.05 if pattern.startswith("2T") else 0.15)
    counts = check_sound(cw, twist_verdict(robot, rts, None))
    assert counts["feasible"] or counts["infeasible"]


def test_random_1r2t_robot_over_an_angle_range() -> None:
    robot = random_robot("1R2T", 5)
    rts = Box([-0.7, -0.7, -0.5], [0.7, 0.7, 0.5])
    cw = certify(robot, frame_region(robot, 0.05), [tc(rts)], orientation=(-0.2, 0.2),
                 min_width=0.04)
    assert cw.fraction("feasible") > 0.0 and cw.fraction("infeasible") > 0.0
    rng = np.random.default_rng(5)
    for status, expect in (("feasible", True), ("infeasible", False)):
        m = cw.status == status
        X = sample_boxes(cw.lo[m], cw.hi[m], 10_000, rng)
        th = rng.uniform(-0.2, 0.2, len(X))
        th[::7] = 0.2
        th[1::7] = -0.2
        assert robot.velocity_limits is not None
        acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])
        res = as_batch(twist.twist_feasible(robot.jacobian(X, th), rts, acvs))
        assert (res.feasible == expect).all()


def test_cogiro_3r3t_twist_at_a_fixed_orientation() -> None:
    robot = load_robot("cogiro")
    rts = Box([-1.3, -1.3, -0.5, -0.1, -0.1, -0.1], [1.3, 1.3, 0.5, 0.1, 0.1, 0.1])
    wb = robot.workspace_bounds
    assert wb is not None
    cw = certify(robot, (wb[:, 0], wb[:, 1]), [tc(rts)], min_width=0.8)
    counts = check_sound(cw, twist_verdict(robot, rts, None))
    assert counts["feasible"] and counts["infeasible"]


@pytest.mark.parametrize("name", [
    "paper-planar", "kntu-planar", "birglen-planar",
    *(pytest.param(n, marks=pytest.mark.slow) for n in ("ipanema1", "ipanema3", "cogiro")),
])
def test_bundled_robots_twist_soundness(name: str) -> None:
    robot = load_robot(name)
    n = robot.n
    region = (robot.workspace_bounds[:, 0], robot.workspace_bounds[:, 1]) \
        if robot.workspace_bounds is not None else frame_region(robot, 0.02)
    # scale a box RTS so that about half of the region is feasible
    h = np.ones(n) if n < 6 else np.array([1.0, 1.0, 0.5, 0.1, 0.1, 0.1])
    rng = np.random.default_rng(1)
    X = region[0] + rng.uniform(size=(2000, robot.dp)) * (region[1] - region[0])
    X = X[(np.linalg.norm(X[:, None] - robot.exit_points, axis=-1) > 0.05).all(axis=1)]
    J = robot.jacobian(X, np.zeros(X.shape[0]) if robot.motion_pattern == "1R2T" else None)
    assert robot.velocity_limits is not None
    ratio = ((np.abs(J) @ h) / robot.velocity_limits[:, 1]).max(axis=1)
    rts = Box(-h / np.median(ratio), h / np.median(ratio))
    width = float((region[1] - region[0]).max()) / (64 if robot.dp == 2 else 8)
    cw = certify(robot, region, [tc(rts)], min_width=width)
    counts = check_sound(cw, twist_verdict(robot, rts, None))
    assert counts["feasible"] and counts["infeasible"], cw


# ------------------------------------------------------------------ other set types


def test_zonotope_and_vertex_rts_and_polytope_acvs() -> None:
    robot = load_robot("paper-planar")
    Z = Zonotope([0.1, 0.0], [[0.6, 0.3, 0.0], [0.0, 0.4, 0.5]])
    V = VPolytope([[1.0, 0.0], [-0.5, 0.8], [-0.4, -0.9], [0.2, 0.1]])
    # cable velocities coupled: |l1| + |l2| <= 2, |l3| <= 1.2
    A = np.array([[1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0], [0, 0, 1], [0, 0, -1.0]])
    P = HPolytope(A, [2.0, 2.0, 2.0, 2.0, 1.2, 1.2])
    V2 = V.linear_map(1.25 * np.eye(2))
    for rts, acvs in ((Z, None), (V.linear_map(1.35 * np.eye(2)), None), (Z, P), (V2, P)):
        cw = certify(robot, PAPER_REGION, [tc(rts, acvs)], min_width=0.02)
        counts = check_sound(cw, twist_verdict(robot, rts, acvs), n=3000)
        assert counts["feasible"] and counts["infeasible"]


class _Ball(ConvexSet):
    """A minimal ellipsoid {c + L u : |u| <= 1} (only what certification reads)."""

    def __init__(self, c: Any, L: Any) -> None:
        self.c, self.L = np.asarray(c, float), np.asarray(L, float)

    @property
    def ambient_dim(self) -> int:
        return int(self.c.size)

    def as_ellipsoid(self) -> tuple[np.ndarray, np.ndarray]:
        return self.c, self.L

    def support(self, D: Any) -> Any:
        D = np.atleast_2d(D)
        return D @ self.c + np.linalg.norm(D @ self.L, axis=1)

    def dim(self) -> int:
        return self.ambient_dim

    def is_empty(self) -> bool:
        return False

    def is_bounded(self) -> bool:
        return True

    def contains_points(self, X: Any, tol: float | None = None) -> Any:
        raise NotImplementedError

    def to_h(self) -> Any:
        raise NotImplementedError

    def to_v(self) -> Any:
        raise NotImplementedError

    def linear_map(self, M: Any) -> Any:
        raise NotImplementedError


def test_ellipsoid_rts_through_as_ellipsoid() -> None:
    robot = load_robot("paper-planar")
    B = _Ball([0.0, 0.1], [[1.1, 0.3], [0.0, 1.1]])
    cw = certify(robot, PAPER_REGION, [tc(B)], min_width=0.01)

    def verdict(X: np.ndarray) -> np.ndarray:
        J = robot.jacobian(X)  # (N, 3, 2); support along ±rows against ±1.3
        s_hi = J @ B.c + np.linalg.norm(J @ B.L, axis=-1)
        s_lo = J @ B.c - np.linalg.norm(J @ B.L, axis=-1)
        return ((s_hi <= 1.3 * (1 + 1e-9)) & (s_lo >= -1.3 * (1 + 1e-9))).all(axis=1)

    counts = check_sound(cw, verdict)
    assert counts["feasible"] and counts["infeasible"]


# ------------------------------------------------------------------ wrench soundness


@pytest.mark.parametrize("pattern,gravity", [
    ("2T", False), ("2T", True), ("3T", False),
    pytest.param("3T", True, marks=pytest.mark.slow),
])
def test_wrench_point_mass_robots(pattern: str, gravity: bool) -> None:
    seed = 7 if pattern == "2T" else 8
    rng = np.random.default_rng(seed)
    if pattern == "2T":
        a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    else:
        a = np.array([[0, 0, 0], [3, 0, 0], [3, 3, 0], [0, 3, 0],
                      [0, 0, 3], [3, 0, 3], [3, 3, 3], [0, 3, 3.0]])
    a = a + rng.uniform(-0.1, 0.1, a.shape)
    m = a.shape[0]
    robot = CableRobot(a, tension_limits=np.tile([5.0, 60.0], (m, 1)), mass=1.0, name="w")
    n = robot.n
    rws = Box(-4.0 * np.ones(n), 4.0 * np.ones(n)) if n == 2 else Box(-8.0 * np.ones(n),
                                                                       8.0 * np.ones(n))
    cw = certify(robot, frame_region(robot, 0.04), [wc(rws, gravity=gravity)],
                 min_width=0.05 if n == 2 else 0.25)
    counts = check_sound(cw, wrench_verdict(robot, rws, gravity))
    assert counts["feasible"] and counts["infeasible"]


def test_wrench_1r2t_and_twist_together() -> None:
    a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    b = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    robot = CableRobot(a, b, "1R2T", velocity_limits=np.tile([-1.2, 1.2], (4, 1)),
                       tension_limits=np.tile([2.0, 50.0], (4, 1)), mass=0.5, name="w3")
    rws = Box([-2.0, -2.0, -0.1], [2.0, 2.0, 0.1])
    rts = Box([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5])
    cw = certify(robot, ([0.2, 0.2], [2.8, 1.8]), [wc(rws, gravity=True), tc(rts)],
                 orientation=0.1, min_width=0.03)
    tv = twist_verdict(robot, rts, None, orientation=0.1)
    assert robot.tension_limits is not None
    ten = Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])

    def both(X: np.ndarray) -> np.ndarray:
        W = robot.wrench_matrix(X, 0.1)
        we = robot.gravity_wrench(X, 0.1)
        return tv(X) & wrench.wrench_feasible(W, rws, ten, external_wrench=we).feasible

    counts = check_sound(cw, both)
    assert counts["feasible"] and counts["infeasible"]
    f, i = wrench_box_status(robot, cw.lo, cw.hi, rws, gravity=True, orientation=0.1)
    assert not (f & i).any()
    assert (f[cw.status == "feasible"]).all()


def test_wrench_3r3t_cogiro_with_gravity() -> None:
    # 6-D wrenches: feasibility by the existence test, infeasibility by the AWS facet
    # normals at each box centre (both small boxes: CoGiRo's tensions span 100-5000 N)
    robot = load_robot("cogiro")
    r = 100.0
    rws = Box(-np.array([r, r, r, r / 10, r / 10, r / 10]), [r, r, r, r / 10, r / 10, r / 10])
    verdict = wrench_verdict(robot, rws, gravity=True)
    centre = certify(robot, ([-0.3, -0.3, 1.8], [0.3, 0.3, 2.2]), [wc(rws, gravity=True)],
                     min_width=0.05)
    corner = certify(robot, ([-6.0, -4.0, 1.0], [-5.7, -3.7, 1.3]), [wc(rws, gravity=True)],
                     min_width=0.05)
    assert check_sound(centre, verdict)["feasible"] == 10_000
    assert check_sound(corner, verdict)["infeasible"] == 10_000


# ------------------------------------------------------------------ the result object


def test_contains_volume_components_save_load_plot(tmp_path: Any) -> None:
    robot = load_robot("paper-planar")
    cw = certify(robot, PAPER_REGION, [tc(Box([-1, -1], [1, 1]))], min_width=0.02)
    assert set(np.unique(cw.status)) <= {"feasible", "infeasible", "undetermined"}
    total = sum(cw.fraction(s) for s in ("feasible", "infeasible", "undetermined"))
    assert abs(total - 1.0) < 1e-12
    rng = np.random.default_rng(0)
    X = rng.uniform([-0.5, -0.5], [4.0, 3.0], (3000, 2))
    k = cw.contains(X)
    inside = ((X >= 0) & (X <= [3.5, 2.5])).all(axis=1)
    assert (k[~inside] == -1).all() and (k[inside] >= 0).all()
    assert ((X[inside] >= cw.lo[k[inside]]) & (X[inside] <= cw.hi[k[inside]])).all()
    # components: the graph joins boxes of different sizes that share a face
    comps = cw.components()
    assert sum(c.size for c in comps) == int((cw.status == "feasible").sum())
    G = cw.graph()
    for u, v in list(G.edges)[:200]:
        touch = (np.minimum(cw.hi[u], cw.hi[v]) - np.maximum(cw.lo[u], cw.lo[v]))
        assert (touch >= 0).all() and (touch == 0).sum() == 1
    # save / load round trip keeps everything, including point location
    path = tmp_path / "cw.npz"
    cw.save(path)
    back = CertifiedWorkspace.load(path)
    assert (back.lo == cw.lo).all() and (back.status == cw.status).all()
    assert (back.contains(X) == k).all()
    assert repr(back) == repr(cw) and "boxes in 2-D" in repr(cw)
    ax = cw.plot()
    assert len(ax.collections) == 3


def test_components_of_a_handmade_tiling() -> None:
    # [0,2]x[0,2] split: a big box, two small ones touching it, one isolated
    lo: list[list[float]] = [[0, 0], [1, 0], [1, 0.5], [1, 1]]
    hi: list[list[float]] = [[1, 1], [2, 0.5], [2, 1], [2, 2]]
    cw = CertifiedWorkspace(lo, hi, ["feasible", "feasible", "infeasible", "feasible"],
                            ([0, 0], [2, 2]))
    comps = cw.components()
    assert [c.tolist() for c in comps] == [[0, 1], [3]]
    X: list[list[float]] = [[1.5, 0.7], [0.5, 0.5], [3, 3]]
    assert cw.contains(X).tolist() == [2, 0, -1]


def test_3d_plot_shows_a_slice() -> None:
    robot = random_robot("3T", 3)
    cw = certify(robot, frame_region(robot, 0.1), [tc(Box(-0.3 * np.ones(3), 0.3 * np.ones(3)))],
                 min_width=0.5)
    ax = cw.plot(at=1.5)
    assert ax.get_xlabel() == "x (m)"


def test_max_boxes_truncates_and_says_so() -> None:
    robot = load_robot("paper-planar")
    cw = certify(robot, PAPER_REGION, [tc(Box([-1, -1], [1, 1]))], min_width=1e-4, max_boxes=300)
    assert cw.truncated and cw.status.size <= 300 and "truncated" in repr(cw)


def test_progress_reports_the_proved_fraction_growing() -> None:
    robot = load_robot("paper-planar")
    seen: list[tuple[int, float, float]] = []
    certify(robot, PAPER_REGION, [tc(Box([-1, -1], [1, 1]))], min_width=0.05,
            progress=lambda *a: seen.append(a))
    proved = [s[1] for s in seen]
    assert proved == sorted(proved) and seen[-1][0] == len(seen)
    assert abs(seen[-1][1] + seen[-1][2] - 1.0) < 1e-12


# ------------------------------------------------------------------ bad input


def test_bad_input_names_the_argument() -> None:
    robot = load_robot("paper-planar")
    cond = [tc(Box([-1, -1], [1, 1]))]
    with pytest.raises(InvalidInputError, match="region is empty"):
        certify(robot, ([1.0, 1.0], [1.0, 2.0]), cond)
    with pytest.raises(InvalidInputError, match="region is empty"):
        certify(robot, ([2.0, 1.0], [1.0, 2.0]), cond)
    with pytest.raises(InvalidInputError, match="region must lie inside the frame"):
        certify(robot, ([0.0, 0.0], [4.0, 2.0]), cond)
    with pytest.raises(InvalidInputError, match="region must be"):
        certify(robot, [0.0, 0.0, 1.0], cond)
    for w in (0.0, -1.0):
        with pytest.raises(InvalidInputError, match="min_width must be positive"):
            certify(robot, PAPER_REGION, cond, min_width=w)
    with pytest.raises(InvalidInputError, match="max_boxes"):
        certify(robot, PAPER_REGION, cond, max_boxes=0)
    with pytest.raises(InvalidInputError, match="conditions"):
        certify(robot, PAPER_REGION, [object()])
    with pytest.raises(InvalidInputError, match="conditions"):
        certify(robot, PAPER_REGION, [])
    with pytest.raises(InvalidInputError, match="rts"):
        certify(robot, PAPER_REGION, [tc(Box([-1, -1, -1], [1, 1, 1]))])
    with pytest.raises(InvalidInputError, match="orientation"):
        certify(robot, PAPER_REGION, cond, orientation=0.3)
    with pytest.raises(InvalidInputError, match="no mass"):
        certify(robot, PAPER_REGION, [wc(Box([-1, -1], [1, 1]), gravity=True)])
    with pytest.raises(InvalidInputError, match="lo and hi"):
        jacobian_enclosure(robot, [[0.0, 0.0]], [[1.0, 1.0, 1.0]])


def test_docs_page_numbers_are_what_certify_computes(capsys: pytest.CaptureFixture[str]) -> None:
    import re
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "certify.md").read_text("utf-8")
    code = re.findall(r"```python\n(.*?)```", page, flags=re.S)[0]
    ns: dict[str, Any] = {}
    exec(compile(code, "certify.md", "exec"), ns)
    printed = capsys.readouterr().out.strip()
    assert f"# {printed}" in code
    cw = ns["cw"]
    for status in ("feasible", "infeasible", "undetermined"):
        row = re.search(rf"\| {status}\s*\| ([0-9.]+)\s*\| ([0-9.]+)", page)
        assert row is not None
        assert float(row.group(1)) == pytest.approx(cw.volume(status), abs=5e-5)
        assert float(row.group(2)) == pytest.approx(cw.fraction(status), abs=5e-5)
    assert "](images/certify-paper-1.3.png)" in page


def test_docstring_examples_run() -> None:
    import doctest

    from polycdpr import interval as interval_module
    from polycdpr.workspace import _box_enclosures, _box_twist, _box_wrench, certified_result
    from polycdpr.workspace import certified as certify_module

    for mod in (certify_module, _box_enclosures, _box_twist, _box_wrench, certified_result,
                interval_module):
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert res.failed == 0 and res.attempted > 0, mod.__name__


def test_external_wrench_of_a_condition_is_not_ignored() -> None:
    from polycdpr import workspace

    a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    robot = CableRobot(a, tension_limits=np.tile([5.0, 60.0], (4, 1)), name="w")
    we = np.array([0.0, -20.0])
    rws = Box([-4.0, -4.0], [4.0, 4.0])
    region = frame_region(robot, 0.04)
    shifted = certify(robot, region, [wc(Box(rws.lo + we, rws.hi + we))], min_width=0.1)
    given = certify(robot, region, [workspace.wrench_condition(rws, external_wrench=we)],
                    min_width=0.1)
    plain = certify(robot, region, [wc(rws)], min_width=0.1)
    np.testing.assert_array_equal(given.status, shifted.status)
    assert given.volume("feasible") != plain.volume("feasible")
    with pytest.raises(InvalidInputError, match="external_wrench"):
        certify(robot, region, [workspace.wrench_condition(rws, external_wrench=np.ones((3, 2)))])


class _GearedRobot:
    """A user's robot (the Robot protocol) with a 2:1 block and tackle on every cable:
    its cable speeds are twice the point-exit model's, its wrench matrix too."""

    def __init__(self, base: CableRobot) -> None:
        self._base = base

    def __getattr__(self, name: str) -> Any:
        return getattr(self._base, name)

    def jacobian(self, position: Any, orientation: Any = None, *, tol: Any = None) -> Any:
        return 2.0 * self._base.jacobian(position, orientation, tol=tol)

    def wrench_matrix(self, position: Any, orientation: Any = None, *, tol: Any = None) -> Any:
        return 2.0 * self._base.wrench_matrix(position, orientation, tol=tol)


def test_a_robot_of_another_kinematic_model_is_refused() -> None:
    # the enclosures are of the point-exit cable model of CableRobot; a robot whose own
    # jacobian differs would get proofs about another robot
    base = load_robot("paper-planar")
    robot = _GearedRobot(base)
    rts = Box([-1.0, -1.0], [1.0, 1.0])
    p = np.array([[1.75, 0.3]])
    assert base.velocity_limits is not None
    acvs = Box(base.velocity_limits[:, 0], base.velocity_limits[:, 1])
    # the premise: at the centre the two models disagree
    assert twist_verdict(base, rts, acvs)(p)[0]
    assert not as_batch(twist.twist_feasible(robot.jacobian(p), rts, acvs)).feasible[0]
    region = ([1.6, 0.2], [1.9, 0.4])
    assert certify(base, region, [tc(rts)]).fraction("feasible") == 1.0
    with pytest.raises(InvalidInputError, match="robot"):
        certify(robot, region, [tc(rts)])
    with pytest.raises(InvalidInputError, match="robot"):
        twist_box_status(robot, [[1.6, 0.2]], [[1.9, 0.4]], rts)
    with pytest.raises(InvalidInputError, match="robot"):
        wrench_box_status(robot, [[1.6, 0.2]], [[1.9, 0.4]], rts)
    with pytest.raises(InvalidInputError, match="robot"):
        jacobian_enclosure(robot, [[1.6, 0.2]], [[1.9, 0.4]])


@pytest.mark.parametrize("pattern,m", [("3R3T", 4), ("3T", 1)])
def test_under_constrained_robots_get_proofs_not_a_crash(pattern: str, m: int) -> None:
    # fewer cables than n - 1: no facet normals from (n - 1)-subsets; the AWS lies in
    # the span of the cables, and a full-dimensional RWS is refuted along its normals
    rng = np.random.default_rng(5)
    a = rng.uniform(0.0, 3.0, (m, 3))
    b = rng.uniform(-0.2, 0.2, (m, 3)) if pattern == "3R3T" else None
    robot = CableRobot(a, b, pattern, tension_limits=np.tile([0.5, 5.0], (m, 1)),
                       under_constrained=True, workspace_bounds=np.tile([0.0, 3.0], (3, 1)),
                       name="few")
    rws = Box(-20.0 * np.ones(robot.n), 20.0 * np.ones(robot.n))
    cw = certify(robot, ([0.0, 0.0, 0.0], [3.0, 3.0, 3.0]), [wc(rws)], min_width=0.4)
    assert cw.fraction("feasible") == 0.0
    assert cw.fraction("infeasible") > 0.5
    assert check_sound(cw, wrench_verdict(robot, rws), n=300)["infeasible"] == 300


def test_a_required_twist_set_of_one_point_zero() -> None:
    # {0} is symmetric about 0 with no point of positive first coordinate
    a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    region = ([0.5, 0.5], [2.5, 1.5])
    still = Box([0.0, 0.0], [0.0, 0.0])
    both = CableRobot(a, velocity_limits=np.tile([-1.0, 1.0], (4, 1)), name="both")
    assert certify(both, region, [tc(still)]).fraction("feasible") == 1.0
    # a robot whose winches only pay out cannot hold still
    out = CableRobot(a, velocity_limits=np.tile([0.1, 1.0], (4, 1)), name="out")
    assert certify(out, region, [tc(still)]).fraction("infeasible") == 1.0
    f, i = twist_box_status(out, [[1.0, 1.0]], [[1.2, 1.2]], still)
    assert not f[0] and i[0]


def test_a_condition_of_two_kinds_is_refused_not_half_read() -> None:
    # a twist-and-wrench object would otherwise be read as its twist part only
    robot = load_robot("paper-planar")
    both = SimpleNamespace(rts=Box([-1.0, -1.0], [1.0, 1.0]), acvs=None,
                           rws=Box([-1e6, -1e6], [1e6, 1e6]), tensions=None, gravity=False)
    with pytest.raises(InvalidInputError, match="rts, rws"):
        certify(robot, ([1.6, 0.2], [1.9, 0.4]), [both])
    with pytest.raises(InvalidInputError, match="rts, rws"):
        certify(robot, ([1.6, 0.2], [1.9, 0.4]), both)


def test_external_wrench_and_gravity_agree_with_the_pointwise_condition() -> None:
    # the oracle is the sweep's own condition (W tau + w_e + w_g + w = 0 pointwise)
    from polycdpr import workspace

    a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    robot = CableRobot(a, tension_limits=np.tile([5.0, 60.0], (4, 1)), mass=2.0, name="we")
    rws = Zonotope([0.5, 0.0], [[2.0, 1.0], [0.0, 1.5]])
    cond = workspace.wrench_condition(rws, external_wrench=[3.0, -20.0], gravity=True)
    cw = certify(robot, ([0.1, 0.1], [2.9, 1.9]), [cond], min_width=0.08)
    counts = check_sound(cw, lambda X: cond.evaluate(robot, X, None).feasible, n=3000)
    assert counts["feasible"] and counts["infeasible"]


@pytest.mark.parametrize("pattern", ["2T", "3T"])
def test_cables_of_fixed_tension(pattern: str) -> None:
    # tau_lo = tau_hi: those cables are no generators of the AWS, only its offset
    if pattern == "2T":
        a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    else:
        a = np.array([[0, 0, 0], [3, 0, 0], [3, 3, 0], [0, 3, 0],
                      [0, 0, 3], [3, 0, 3], [3, 3, 3], [0, 3, 3.0]])
    m, dp = a.shape
    limits = np.tile([5.0, 60.0], (m, 1))
    limits[0] = [20.0, 20.0]
    limits[2] = [10.0, 10.0]
    robot = CableRobot(a, tension_limits=limits, name="fixed")
    rws = Box(-np.ones(dp), np.ones(dp))
    cw = certify(robot, frame_region(robot, 0.04), [wc(rws)],
                 min_width=0.08 if dp == 2 else 0.4)
    counts = check_sound(cw, wrench_verdict(robot, rws), n=3000)
    assert counts["infeasible"] and (counts["feasible"] or dp == 3)
