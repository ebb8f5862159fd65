"""Certified peak speeds over a box of positions.

Oracle: ``twist.max_required_cable_velocity`` at 10^4 random poses of the region and
on its corners (the bound must hold at every one); the sampled lower bound is
attained where reported; the bound is within the requested gap of it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from polycdpr import (
    Box,
    CableRobot,
    VPolytope,
    Zonotope,
    dynamics,
    load_robot,
    sizing,
    twist,
    wrench,
)
from polycdpr.errors import InvalidInputError, NumericalError, ZeroLengthCableError
from polycdpr.robot.rotations import rotation_from_rpy
from polycdpr.sets import Ball


def peak_check(robot: Any, region: Any, rts: Any, orientation: Any = None,
               gap: float = 0.01) -> sizing.CertifiedPeakSpeed:
    res = sizing.certified_peak_speed(robot, region, rts, orientation=orientation, gap=gap)
    lo, hi = (np.asarray(r, dtype=float) for r in region)
    rng = np.random.default_rng(7)
    X = lo + (hi - lo) * rng.random((10_000, lo.size))
    v = np.asarray(twist.max_required_cable_velocity(robot.jacobian(X, orientation), rts))
    # every sampled pose: below the bound (up to the float rounding of the oracle itself)
    assert (v <= res.bound * (1.0 + 1e-12)).all()
    # the lower bound is attained where reported
    at = np.asarray(twist.max_required_cable_velocity(
        robot.jacobian(res.sampled_pose, orientation), rts))
    np.testing.assert_allclose(at[np.arange(robot.m), np.arange(robot.m)], res.sampled,
                               rtol=1e-12)
    assert res.converged
    assert (res.bound <= res.sampled * (1.0 + gap)).all()
    assert (res.achieved_gap <= gap).all()
    # the true peak is at least the best of all samples: the bound is within the gap of it
    assert (res.bound <= np.maximum(res.sampled, v.max(axis=0)) * (1.0 + gap)).all()
    return res


def test_paper_planar_box() -> None:
    robot = load_robot("paper-planar")
    res = peak_check(robot, ([1.0, 0.5], [2.5, 2.0]), Box([-1, -1], [1, 1]), gap=1e-3)
    assert res.boxes > 1  # the tight gap needed refinement
    text = repr(res)
    assert text.startswith(f"CertifiedPeakSpeed(cables={robot.m},") and len(text) < 300


def test_planar_rigid_body_zonotope_rts() -> None:
    a = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]])
    b = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    robot = CableRobot(a, b, "1R2T")
    rts = Zonotope([0.1, 0.0, 0.2], [[0.5, 0.1], [0.0, 0.4], [0.3, 1.0]])
    peak_check(robot, ([0.3, 0.3], [2.7, 1.7]), rts, orientation=0.3, gap=0.005)


def test_cogiro_rotated_box_and_polytope() -> None:
    robot = load_robot("cogiro")
    R = rotation_from_rpy(0.1, -0.05, 0.2)
    region = ([-3.0, -2.0, 0.5], [3.0, 2.0, 3.5])
    peak_check(robot, region, Box(-np.ones(6), np.ones(6)), orientation=R)
    rng = np.random.default_rng(1)
    V = VPolytope(rng.uniform(-1.0, 1.0, (12, 6)))
    peak_check(robot, region, V, orientation=R, gap=0.02)


def test_ellipsoidal_rts() -> None:
    from polycdpr.sets.ellipsoid import Ball

    robot = load_robot("paper-planar")
    peak_check(robot, ([0.5, 0.3], [3.0, 2.2]), Ball([0.2, 0.0], 1.0), gap=0.005)


def test_bad_input_and_singular_region() -> None:
    robot = load_robot("paper-planar")
    rts = Box([-1, -1], [1, 1])
    for kw in ({"gap": 0.0}, {"gap": 2.0}, {"min_width": -1.0}, {"max_boxes": 0}):
        with pytest.raises(InvalidInputError):
            sizing.certified_peak_speed(robot, ([1.0, 0.5], [2.5, 2.0]), rts, **kw)
    with pytest.raises(InvalidInputError, match="rts"):
        sizing.certified_peak_speed(robot, ([1.0, 0.5], [2.5, 2.0]), Box(-np.ones(3), np.ones(3)))
    with pytest.raises(InvalidInputError, match="region"):
        sizing.certified_peak_speed(robot, ([1.0, 0.5], [0.5, 2.0]), rts)
    with pytest.raises(InvalidInputError, match="range"):
        sizing.certified_peak_speed(load_robot("kntu-planar"), ([-0.1, -0.1], [0.1, 0.1]),
                                    Box(-np.ones(3), np.ones(3)), orientation=(0.0, 0.1))
    # a region holding an exit point: no bound rather than a made-up one
    a = np.asarray(robot.exit_points, dtype=float)
    with pytest.raises(InvalidInputError, match="zero length"):
        sizing.certified_peak_speed(robot, (a.min(axis=0), a.min(axis=0) + 0.5), rts)
    # a region within the length tolerance of an exit point: refused by the model
    corner = a[np.argmin(a.sum(axis=1))]
    with pytest.raises(ZeroLengthCableError):
        sizing.certified_peak_speed(robot, (corner + 1e-9, corner + 0.5), rts, min_width=0.1)
    # just beside it: the exact unit-vector ranges keep every box regular, the bound holds
    peak_check(robot, (corner + 1e-3, corner + 0.5), rts)


# --------------------------------------------------------------------------------------
# Certified tension limits
# --------------------------------------------------------------------------------------

POINT_MASS_EXITS = np.array([[-2.0, -2.0, 3.0], [2.0, -2.0, 3.0], [2.0, 2.0, 3.0],
                             [-2.0, 2.0, 3.0], [0.0, 0.0, -1.0]])
G = 9.81


def _point_mass() -> CableRobot:
    return CableRobot(POINT_MASS_EXITS, None, "3T", tension_limits=np.tile([10.0, 800.0], (5, 1)),
                      mass=10.0)


def _lp_limit(W: np.ndarray, w: np.ndarray, lo: np.ndarray) -> float:
    """Brute-force oracle (one sparse LP, scipy's HiGHS): the smallest ``t`` such that
    ``W_k τ_kj = w_j, lo <= τ_kj <= t`` for every pose ``k`` and wrench ``j``
    (``t`` shared, the ``τ_kj`` free: the largest of the pointwise requirements)."""
    from scipy import sparse
    from scipy.optimize import linprog

    K, n, m = W.shape
    J = w.shape[0]
    blocks = K * J
    A_eq = sparse.hstack([sparse.block_diag([W[k] for k in range(K) for _ in range(J)]),
                          sparse.csr_matrix((blocks * n, 1))])
    b_eq = np.tile(w, (K, 1)).reshape(-1)
    A_ub = sparse.hstack([sparse.eye(blocks * m), -np.ones((blocks * m, 1))])
    cost = np.zeros(blocks * m + 1)
    cost[-1] = 1.0
    res = linprog(cost, A_ub=A_ub.tocsr(), b_ub=np.zeros(blocks * m), A_eq=A_eq.tocsr(),
                  b_eq=b_eq, bounds=[(float(x), None) for x in np.tile(lo, blocks)]
                  + [(None, None)], method="highs")
    assert res.status == 0, res.message
    return float(res.x[-1])


def _certified_point_mass(**kw: Any) -> tuple[CableRobot, Any, sizing.CertifiedWinchRequirements]:
    robot = _point_mass()
    region = (np.array([-0.4, -0.3, 1.0]), np.array([0.4, 0.3, 1.6]))
    acc = Box(-1.5 * np.ones(3), 1.5 * np.ones(3))
    req = sizing.certified_winch_requirements(
        robot, region, rts=Box(-np.ones(3), np.ones(3)), accelerations=acc,
        min_width=0.05, resolution=0.02, **kw)
    return robot, region, req


def test_point_mass_certified_limit_against_brute_force() -> None:
    runs: list[tuple[str, float, bool]] = []
    robot, (lo, hi), req = _certified_point_mass(
        per_cable=False, progress=lambda *a: runs.append(a))
    # every certify run reported; the bound is the smallest limit proved, the largest
    # unproved one lies below it
    assert len(runs) == req.certify_calls >= 2
    assert min(t for _, t, ok in runs if ok) == req.tension_bound
    assert req.tension_unproved is not None
    assert max(t for _, t, ok in runs if not ok) == req.tension_unproved < req.tension_bound
    assert req.tension_bound - req.tension_unproved <= 0.02 * req.tension_bound
    assert req.kind == "dynamic" and req.exact and req.enclosure == ""
    assert (np.asarray(req.proof.status) == "feasible").all() and not req.proof.truncated
    assert req.tension_sampled <= req.tension_bound <= 1.1 * req.tension_sampled
    # brute force: for a point mass the required set is m (A - g) exactly, the LP value is
    # convex in the wrench, so its maximum over the acceleration box is at a vertex
    rng = np.random.default_rng(3)
    corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi, strict=True)]))
    corners = corners.reshape(3, -1).T
    P = np.vstack([corners, lo + (hi - lo) * rng.random((200, 3))])
    V = np.array(np.meshgrid(*[[-1.5, 1.5]] * 3)).reshape(3, -1).T
    need = _lp_limit(robot.wrench_matrix(P), 10.0 * (V + np.array([0.0, 0.0, G])), req.lower)
    assert need <= req.tension_bound
    # the bracket is tight: within 10 % at this min_width (the sampled lower end is
    # winch_requirements on the 5 x 5 x 5 grid, tested against LPs in test_sizing.py)
    assert req.samples == 125
    assert req.tension_bound <= 1.1 * max(need, req.tension_sampled)
    # tension-space verdicts at random poses with the certified limit: all feasible
    res = dynamics.dynamic_feasible(robot, P, Box(-1.5 * np.ones(3), 1.5 * np.ones(3)),
                                    tensions=Box(req.lower, np.full(5, req.tension_bound)),
                                    method="tension-space")
    assert np.asarray(res.feasible).all()
    # speeds: proved bounds over the region, power = speed bound x tension bound
    assert req.speed_bound is not None and req.speed_sampled is not None
    v = np.asarray(twist.max_required_cable_velocity(robot.jacobian(P), Box(-np.ones(3),
                                                                            np.ones(3))))
    assert (v <= req.speed_bound * (1 + 1e-12)).all()
    assert (req.speed_sampled <= req.speed_bound).all()
    assert req.power_bound is not None
    np.testing.assert_allclose(req.power_bound, req.speed_bound * req.tension_bound, rtol=1e-15)
    assert "certified winch requirements" in str(req) and "cable" in req.table()


@pytest.mark.slow
def test_point_mass_per_cable_limits_are_proved() -> None:
    robot, (lo, hi), req = _certified_point_mass(per_cable=True)
    cab, cab_s = req.cable_tension_bound, req.cable_tension_sampled
    assert cab is not None and cab_s is not None
    assert (cab_s <= cab + 1e-9).all() and (cab <= req.tension_bound).all()
    rng = np.random.default_rng(4)
    P = lo + (hi - lo) * rng.random((300, 3))
    acc = Box(-1.5 * np.ones(3), 1.5 * np.ones(3))
    for i in range(robot.m):
        top = np.full(robot.m, req.tension_bound)
        top[i] = cab[i]
        ok = dynamics.dynamic_feasible(robot, P, acc, tensions=Box(req.lower, top))
        assert np.asarray(ok.feasible).all()


def test_static_planar_certified_limit() -> None:
    robot = load_robot("paper-planar")
    region = ([1.2, 0.8], [2.2, 1.4])
    rws = Box([-5.0, -5.0], [5.0, 5.0])
    req = sizing.certified_winch_requirements(robot, region, rws=rws, lower=0.0, gravity=False,
                                              min_width=0.02, resolution=0.02)
    assert req.kind == "static" and req.speed_bound is None and req.power_bound is None
    assert req.tension_sampled <= req.tension_bound
    rng = np.random.default_rng(2)
    P = np.asarray(region[0]) + np.ptp(np.asarray(region), axis=0) * rng.random((500, 2))
    m = robot.m
    res = wrench.wrench_feasible(robot.wrench_matrix(P), rws,
                                 Box(np.zeros(m), np.full(m, req.tension_bound)),
                                 method="tension-space")
    assert np.asarray(res.feasible).all()
    text = repr(req)  # one short line: the bounds, never the proof's boxes
    assert text.startswith("CertifiedWinchRequirements(robot='paper-planar'")
    assert len(text) < 300 and "array(" not in text and f"{req.tension_bound:.6g} N" in text


def test_no_proof_is_an_error_not_a_bound() -> None:
    robot = _point_mass()
    region = ([-0.4, -0.3, 1.0], [0.4, 0.3, 1.6])
    # one box only: certify cannot bisect, nothing is proved up to max_tension
    with pytest.raises(NumericalError, match="no certified bound"):
        sizing.certified_winch_requirements(
            robot, region, accelerations=Box(-np.ones(3), np.ones(3)), max_boxes=1,
            max_tension=200.0, per_cable=False)


def test_certified_requirements_bad_input() -> None:
    robot = _point_mass()
    region = ([-0.4, -0.3, 1.0], [0.4, 0.3, 1.6])
    acc = Box(-np.ones(3), np.ones(3))
    for kw in ({"resolution": 0.0}, {"resolution": 0.5}, {"samples": 1},
               {"samples": 2.5}, {"rws": acc}, {"orientation": 0.1}):
        with pytest.raises(InvalidInputError):
            sizing.certified_winch_requirements(robot, region, accelerations=acc, **kw)
    with pytest.raises(InvalidInputError, match="region"):
        sizing.certified_winch_requirements(robot, ([0, 0, 1], [1, 1]), accelerations=acc)
    with pytest.raises(InvalidInputError, match="region"):
        sizing.certified_winch_requirements(robot, ([0, 0, 1], [1, -1, 2]), accelerations=acc)
    with pytest.raises(InvalidInputError, match="range"):
        sizing.certified_winch_requirements(load_robot("kntu-planar"), ([-0.1, -0.1], [0.1, 0.1]),
                                            rws=Box(-np.ones(3), np.ones(3)),
                                            orientation=(0.0, 0.1))


# --------------------------------------------------------------------------------------
# Polytope enclosures of balls (the 6-D proofs need vertices)
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("count", [32, 64])
def test_fibonacci_inradius_bounds(count: int) -> None:
    from scipy.spatial import ConvexHull

    from polycdpr.sizing_certified import _FIB_INRADIUS, fibonacci_sphere

    F = fibonacci_sphere(count)
    qhull = float((-ConvexHull(F).equations[:, 3]).min())
    H = VPolytope(F).to_h()
    A, b = np.asarray(H.A), np.asarray(H.b)
    cdd = float((b / np.linalg.norm(A, axis=1)).min())
    assert _FIB_INRADIUS[count] <= min(qhull, cdd)
    assert qhull == pytest.approx(cdd, rel=1e-9)
    assert _FIB_INRADIUS[count] >= qhull - 1e-4  # a tight bound, not an arbitrary one


@pytest.mark.parametrize("case", ["ball6", "linear-ball", "two-balls", "ellipsoid2"])
def test_polytope_enclosure_contains_the_set(case: str) -> None:
    from polycdpr.sets import Ball, CartesianProduct, Ellipsoid
    from polycdpr.sizing_certified import polytope_enclosure

    rng = np.random.default_rng(6)
    S: Any = {
        "ball6": Ball(rng.normal(size=6), 2.0),
        "linear-ball": CartesianProduct(Ball.origin(3, 2.0), Ball.origin(3, 0.0)),
        "two-balls": CartesianProduct(Ball.origin(3, 2.0), Ball.origin(3, 0.5)),
        "ellipsoid2": Ellipsoid(rng.normal(size=6), rng.normal(size=(6, 2))),
    }[case]
    E, how = polytope_enclosure(S)
    assert how
    D = rng.normal(size=(4000, 6))
    hE, hS = np.asarray(E.support(D)), np.asarray(S.support(D))
    # support functions: E contains S iff h_E >= h_S in every direction
    assert (hE >= hS - 1e-12 * np.abs(hS).max()).all()
    # and not much larger: the enclosures' stated overestimates
    worst = {"ball6": np.sqrt(6.0), "linear-ball": 1.0 / 0.9423, "two-balls": np.sqrt(3.0),
             "ellipsoid2": 1.0 / 0.9987}[case]
    c = hS + np.asarray(S.support(-D))  # widths along D
    wE = hE + np.asarray(E.support(-D))
    assert (wE <= worst * c * (1 + 1e-6) + 1e-12).all()
    V = np.asarray(E.to_v().vertices) if not hasattr(E, "generators") else None
    assert V is None or V.shape[0] <= 64


@pytest.mark.slow
def test_cogiro_ball_sets_certified_through_the_enclosure() -> None:
    from scipy.optimize import linprog

    from polycdpr.sets import Ball, CartesianProduct

    robot = dynamics.with_payload(load_robot("cogiro"), 100.0)
    lin = CartesianProduct(Ball.origin(3, 1.0), Ball.origin(3, 0.0))
    acc = CartesianProduct(Ball.origin(3, 2.0), Ball.origin(3, 0.0))
    lo, hi = np.array([-0.2, -0.2, 1.8]), np.array([0.2, 0.2, 2.0])
    req = sizing.certified_winch_requirements(robot, (lo, hi), rts=lin, accelerations=acc,
                                              per_cable=False, resolution=0.05,
                                              max_boxes=2000)
    assert "64-vertex" in req.enclosure
    assert req.tension_sampled <= req.tension_bound <= 1.3 * req.tension_sampled
    # oracle: at random poses and accelerations on the sphere |a| = 2, the LP
    # W τ = M a - w_g has a solution with τ in [lower, bound] (scipy's HiGHS)
    rng = np.random.default_rng(8)
    P = lo + (hi - lo) * rng.random((20, 3))
    a = rng.normal(size=(20, 3))
    a = 2.0 * a / np.linalg.norm(a, axis=1, keepdims=True)
    M = np.asarray(robot.mass_matrix(None))
    wg = np.asarray(robot.gravity_wrench(None))
    for W, ak in zip(robot.wrench_matrix(P), a, strict=True):
        w = M @ np.r_[ak, 0.0, 0.0, 0.0] - wg
        res = linprog(np.zeros(robot.m), A_eq=W, b_eq=w,
                      bounds=[(float(x), req.tension_bound) for x in req.lower], method="highs")
        assert res.status == 0, res.message


def test_speed_bound_of_a_product_of_balls() -> None:
    from polycdpr.sets import Ball, CartesianProduct

    robot = _point_mass()
    lo, hi = np.array([-0.4, -0.3, 1.0]), np.array([0.4, 0.3, 1.6])
    rts = CartesianProduct(Ball.origin(2, 1.0), Ball.origin(1, 0.5))  # |v_xy| <= 1, |v_z| <= .5
    req = sizing.certified_winch_requirements(robot, (lo, hi), rts=rts, rws=Box(-np.ones(3),
                                              np.ones(3)), per_cable=False, resolution=0.05,
                                              min_width=0.05)
    assert req.speed_bound is not None and req.speed_sampled is not None
    rng = np.random.default_rng(9)
    P = lo + (hi - lo) * rng.random((2000, 3))
    v = np.asarray(twist.max_required_cable_velocity(robot.jacobian(P), rts))
    assert (v <= req.speed_bound).all()
    # the sampled values are the exact set's (the grid), below the true peak
    grid = np.array(np.meshgrid(*[np.linspace(a, b, 5) for a, b in zip(lo, hi, strict=True)]))
    vg = np.asarray(twist.max_required_cable_velocity(robot.jacobian(grid.reshape(3, -1).T),
                                                      rts))
    np.testing.assert_allclose(req.speed_sampled, vg.max(axis=0), rtol=1e-13)


def test_peak_speed_of_the_zero_twist_set_is_zero_at_once() -> None:
    # the MRCV of RTS = {0} is 0 at every pose: exactly, without refining boxes
    robot = load_robot("cogiro")
    region = ([-1.0, -1.0, 1.5], [1.0, 1.0, 2.5])
    for rts in (Box(np.zeros(6), np.zeros(6)), Ball.origin(6, 0.0)):
        res = sizing.certified_peak_speed(robot, region, rts)
        assert res.converged and res.boxes == 0
        assert (res.bound == 0.0).all() and (res.sampled == 0.0).all()
