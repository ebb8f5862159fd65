"""The twist kernels on ball and product-of-balls RTS against the numpy closed forms.

The oracle is the public numpy path: ``twist.twist_feasible`` on
``robot.jacobian(...)`` and ``twist.max_required_cable_velocity``, whose
support function over a sum of ellipsoids is ``J_i c + Σ_b ||J_i L_b||``
(:class:`polycdpr.feasibility.forms.EllipsoidForm`).  On every pose a kernel
does not flag, its margin and MRCV must agree with the numpy path's to 1e-12 of
the pose's scale (the largest quantity the margin is a difference of) and its
verdict must be identical; flagged poses must be rare.  A ball, an offset ball
and the product of a linear and an angular ball (the CLI's ``ball:A,B``) take the
hot kernel (:func:`polycdpr.feasibility._kernels.coordinate_ellipsoids`); a
rotated ellipsoid takes the general one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from polycdpr import feasibility, tolerance, twist
from polycdpr.feasibility import _kernels as K
from polycdpr.feasibility import as_batch
from polycdpr.feasibility.forms import EllipsoidForm
from polycdpr.robot import CableRobot, list_robots, load_robot
from polycdpr.sets import Ball, CartesianProduct, Ellipsoid
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.zonotope import Box

AGREE = 1e-12
RT = tolerance.rtol()
PATTERNS = ("2T", "1R2T", "3T", "3R3T")
N_TRANS = {"2T": 2, "1R2T": 2, "3T": 3, "3R3T": 3}


def _min_length(robot: CableRobot) -> float:
    scale = max(np.abs(robot.exit_points).max(), np.abs(robot.attachment_points).max(),
                tolerance.TINY)
    return float(tolerance.threshold(RT, scale))


def _ball_sets(robot: CableRobot, rng: np.random.Generator) -> dict[str, Any]:
    """RTS makers ``s -> set`` (s scales the set): the kinds of this module."""
    n = robot.n
    nt = N_TRANS[str(robot.motion_pattern)]
    c = rng.uniform(-0.05, 0.05, n)
    Q = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
    L = np.eye(n)
    k = min(n, 3)
    L[:k, :k] = Q[:k, :k] @ np.diag(rng.uniform(0.5, 1.5, k))
    out: dict[str, Any] = {"ball": lambda s: Ball.origin(n, s),
           "offset ball": lambda s: Ball(c * s, s),
           "ellipsoid": lambda s: Ellipsoid(c * s, L * s)}
    if nt < n:  # the CLI's ball:A,B: a speed bound times an angular-rate bound
        out["product"] = lambda s: CartesianProduct(Ball.origin(nt, s),
                                                    Ball.origin(n - nt, 0.4 * s))
        out["offset product"] = lambda s: CartesianProduct(Ball(c[:nt] * s, s),
                                                           Ball(c[nt:] * s, 0.3 * s))
    else:
        out["product"] = lambda s: CartesianProduct(Ball.origin(n - 1, s), Ball.origin(1, 0.5 * s))
    return out


def _acvs_sets(robot: CableRobot, rng: np.random.Generator) -> list[Any]:
    lim = np.asarray(robot.velocity_limits)
    m = robot.m
    rows = rng.normal(size=(3, m))
    poly = HPolytope(np.vstack([np.eye(m), -np.eye(m), rows]),
                     np.concatenate([lim[:, 1], -lim[:, 0], 0.6 * np.abs(rows).sum(axis=1)]))
    return [Box(lim[:, 0], lim[:, 1]), poly]


def _kernel(robot: CableRobot, P: Any, orient: Any, rts: Any, acvs: Any,
            **extra: Any) -> tuple[Any, Any, Any, Any]:
    req = feasibility.required_form("rts", rts, robot.n, "the twist")
    assert type(req) is EllipsoidForm
    lim = feasibility.limit_form("acvs", acvs, robot.m, "the cable velocity")
    kw: dict[str, Any] = {"acvs_box": lim.box} if lim.box is not None \
        else {"acvs_rows": (lim.C, lim.d)}
    return K.twist_margins(
        robot.exit_points, robot.attachment_points, robot.motion_pattern, P, orient, req.c,
        rts_ellipsoids=req.Ls, rt=RT, min_length=_min_length(robot), want_mrcv=True,
        **kw, **extra)


def _scale(J: np.ndarray, rts: Any, acvs: Any, mrcv: np.ndarray) -> np.ndarray:
    """Per pose: the largest required velocity along a limit row and the largest limit."""
    box = acvs.as_box()
    if box is not None:
        return np.maximum(mrcv.max(axis=1), float(np.abs(np.asarray(box)).max()))
    A = np.asarray(acvs.A, dtype=float)
    nrm = np.linalg.norm(A, axis=1)
    D = np.matmul(A / nrm[:, None], J)
    big = np.abs(rts.support(D.reshape(-1, J.shape[2]))).reshape(D.shape[:2]).max(axis=1)
    return np.maximum(big, float(np.abs(np.asarray(acvs.b) / nrm).max()))


def _check(robot: CableRobot, P: Any, orient: Any, make: Any, acvs: Any,
           mixed: bool = True) -> np.ndarray:
    """Kernel vs numpy at an RTS scaled to mixed verdicts; returns the fallback mask."""
    J = robot.jacobian(P, orient)
    cap = twist.twist_capacity(J, make(1.0), acvs)
    assert isinstance(cap, np.ndarray)
    cap = cap[np.isfinite(cap)]
    if np.ptp(cap) <= 1e-9 * cap.max():
        # one capacity at every pose (a point-mass platform under a centred ball:
        # every |J_i| is a unit vector): inside it, not at the threshold
        mixed, s = False, 0.9 * float(cap.max())
    else:
        s = float(np.median(cap))
    rts = make(s)
    ref = as_batch(twist.twist_feasible(J, rts, acvs))
    mrcv_ref = twist.max_required_cable_velocity(J, rts)
    scale = _scale(J, rts, acvs, mrcv_ref)
    mg, ok, mrcv, fb = _kernel(robot, P, orient, rts, acvs)
    good = ~fb
    assert fb.sum() <= max(2, fb.size // 100), "too many poses left to the numpy path"
    np.testing.assert_array_less(np.abs(mg - ref.margin)[good], AGREE * scale[good])
    np.testing.assert_array_equal(ok[good], ref.feasible[good])
    np.testing.assert_array_less(np.abs(mrcv - mrcv_ref).max(axis=1)[good], AGREE * scale[good])
    if mixed:
        assert ref.feasible[good].any() and not ref.feasible[good].all(), "a test that can fail"
    req = feasibility.required_form("rts", rts, robot.n, "the twist")
    assert isinstance(req, EllipsoidForm)
    hot = K.coordinate_ellipsoids(req.Ls, robot.n) is not None
    assert hot == (not isinstance(rts, Ellipsoid) or isinstance(rts, Ball))
    if hot and acvs.as_box() is not None:
        viol = np.empty((len(mg), robot.m), dtype=bool)
        mg2, _, _, fb2 = _kernel(robot, P, orient, rts, acvs, violations_out=viol)
        np.testing.assert_array_equal(mg2, mg)
        assert ref.violations is not None
        np.testing.assert_array_equal(viol[~fb2], ref.violations[~fb2])
    return fb


@pytest.mark.parametrize("name", list_robots())
@pytest.mark.parametrize("batched", [False, True])
def test_ball_kernels_match_numpy_on_bundled_robots(name: str, batched: bool,
                                                    random_poses: Callable[..., Any]) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(21)
    P, orient = random_poses(robot, 300, rng, batched)
    for acvs in _acvs_sets(robot, rng):
        for make in _ball_sets(robot, rng).values():
            _check(robot, P, orient, make, acvs)


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("seed", range(2))
def test_ball_kernels_match_numpy_on_random_robots(pattern: str, seed: int,
                                                   random_poses: Callable[..., Any]) -> None:
    rng = np.random.default_rng(300 + seed)
    dp = 2 if pattern in ("2T", "1R2T") else 3
    m = int(rng.integers({"2T": 3, "1R2T": 4, "3T": 4, "3R3T": 7}[pattern], 9))
    robot = CableRobot(rng.uniform(-3.0, 3.0, (m, dp)), rng.uniform(-0.3, 0.3, (m, dp)),
                       pattern, velocity_limits=np.tile([-1.0, 1.5], (m, 1)))
    lo = np.full(dp, -1.5)
    P = lo + 3.0 * rng.random((250, dp))
    _, orient = random_poses(robot, 250, rng, batched=True)
    for acvs in _acvs_sets(robot, rng):
        for make in _ball_sets(robot, rng).values():
            _check(robot, P, orient, make, acvs)


def test_ball_kernels_at_rank_deficient_poses() -> None:
    # CoGiRo's platform in the plane of its exit points (all cables nearly
    # horizontal: the Jacobian nearly loses the vertical direction) and a planar
    # robot whose cables are all on one line (a Jacobian of rank 1)
    robot = load_robot("cogiro")
    a = np.asarray(robot.exit_points)
    P = np.column_stack([np.linspace(-5, 5, 60), np.linspace(-3, 3, 60),
                         np.full(60, a[:, 2].mean())])
    rng = np.random.default_rng(4)
    for acvs in _acvs_sets(robot, rng):
        for make in _ball_sets(robot, rng).values():
            _check(robot, P, None, make, acvs)
    line = CableRobot([[0.0, 0.0], [4.0, 0.0], [8.0, 0.0]], np.zeros((3, 2)), "2T",
                      velocity_limits=np.tile([-1.0, 1.0], (3, 1)))
    P2 = np.column_stack([np.linspace(0.5, 3.5, 40), np.zeros(40)])
    acvs = Box(-np.ones(3), np.ones(3))
    J = line.jacobian(P2)
    assert (np.linalg.matrix_rank(J) < 2).all()
    for rts in (Ball.origin(2, 0.5), CartesianProduct(Ball.origin(1, 0.5), Ball.origin(1, 2.0))):
        ref = as_batch(twist.twist_feasible(J, rts, acvs))
        mg, ok, mrcv, fb = _kernel(line, P2, None, rts, acvs)
        assert not fb.any()
        np.testing.assert_array_equal(ok, ref.feasible)
        np.testing.assert_allclose(mg, ref.margin, rtol=0.0, atol=AGREE * 2.0)
        np.testing.assert_allclose(mrcv, twist.max_required_cable_velocity(J, rts), rtol=0.0,
                                   atol=AGREE * 2.0)


def test_coordinate_ellipsoids_recognises_balls_only() -> None:
    E = K.coordinate_ellipsoids([2.0 * np.eye(3)], 3)
    assert E is not None
    np.testing.assert_array_equal(E[0, :3], [2.0, 2.0, 2.0])
    assert not E[1].any() and not E[0, 3:].any()
    lin = np.zeros((6, 3))
    lin[:3] = np.eye(3)
    ang = np.zeros((6, 3))
    ang[3:] = -0.5 * np.eye(3)
    E = K.coordinate_ellipsoids([lin, ang], 6)
    assert E is not None
    np.testing.assert_array_equal(E, [[1, 1, 1, 0, 0, 0], [0, 0, 0, 0.5, 0.5, 0.5]])
    # overlapping coordinates, a rotated axis, three blocks: the general kernel
    assert K.coordinate_ellipsoids([lin, lin], 6) is None
    assert K.coordinate_ellipsoids([np.array([[1.0, 1.0], [0.0, 1.0]])], 2) is None
    e1 = np.eye(3)[:, :1]
    assert K.coordinate_ellipsoids([e1, np.eye(3)[:, 1:2], np.eye(3)[:, 2:]], 3) is None
    # a zero block (a radius-0 ball) drops out
    assert K.coordinate_ellipsoids([np.zeros((3, 3)), np.eye(3)], 3) is not None
