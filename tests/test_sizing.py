"""Winch sizing: the returned limits are tight and verified; speeds are MRCV maxima."""

from __future__ import annotations

import numpy as np
import pytest

from polycdpr import Box, CableRobot, dynamics, load_robot, sizing, twist, wrench
from polycdpr.errors import InvalidInputError

RNG = np.random.default_rng(5)

RTS = Box(np.r_[-np.ones(3), np.zeros(3)], np.r_[np.ones(3), np.zeros(3)])
ACC = Box(np.r_[-2.0 * np.ones(3), np.zeros(3)], np.r_[2.0 * np.ones(3), np.zeros(3)])


def _poses(k: int) -> np.ndarray:
    return RNG.uniform([-3.0, -2.0, 1.0], [3.0, 2.0, 3.0], (k, 3))


def _dyn_ok(robot: CableRobot, P: np.ndarray, lo: np.ndarray, hi: np.ndarray,
            A: Box = ACC, T: Box | None = RTS) -> np.ndarray:
    return np.asarray(dynamics.dynamic_feasible(robot, P, A, T, tensions=Box(lo, hi)).feasible)


def test_dynamic_uniform_limit_is_tight_and_speeds_are_mrcv_maxima() -> None:
    robot = load_robot("cogiro")
    P = _poses(60)
    req = sizing.winch_requirements(robot, P, rts=RTS, accelerations=ACC)
    m = robot.m
    assert robot.tension_limits is not None
    lo = robot.tension_limits[:, 0]
    t = req.tension_limit
    assert _dyn_ok(robot, P, lo, np.full(m, t)).all()
    assert not _dyn_ok(robot, P, lo, np.full(m, 0.99 * t)).all()
    assert not _dyn_ok(robot, P, lo, np.full(m, 0.99 * t))[req.tension_limit_pose]
    # peak speeds: the maximum over poses of the MRCV, pose by pose
    mrcv = np.array([twist.max_required_cable_velocity(robot.jacobian(p), RTS) for p in P])
    assert req.peak_speed is not None and req.peak_power is not None
    np.testing.assert_allclose(req.peak_speed, mrcv.max(axis=0), rtol=1e-14)
    np.testing.assert_array_equal(req.peak_speed_pose, mrcv.argmax(axis=0))
    np.testing.assert_allclose(req.peak_power, req.peak_speed * t, rtol=1e-14)
    assert req.kind == "dynamic" and req.exact  # no angular velocity: b = 0


def test_per_cable_limits_are_tight() -> None:
    robot = load_robot("cogiro")
    P = _poses(30)
    req = sizing.winch_requirements(robot, P, rts=RTS, accelerations=ACC)
    assert robot.tension_limits is not None
    lo = robot.tension_limits[:, 0]
    t = req.tension_limit
    assert req.cable_tension_limit is not None and req.cable_tension_pose is not None
    assert np.all(req.cable_tension_limit <= t * (1 + 1e-12))
    for i in range(robot.m):
        hi = np.full(robot.m, t)
        hi[i] = req.cable_tension_limit[i]
        assert _dyn_ok(robot, P, lo, hi).all()
        if req.cable_tension_limit[i] > 1.02 * lo[i]:
            hi[i] = 0.99 * req.cable_tension_limit[i]
            assert not _dyn_ok(robot, P, lo, hi).all()


def test_bisection_agrees_with_the_exact_lp() -> None:
    robot = load_robot("cogiro")
    P = _poses(6)
    kw = dict(rts=RTS, accelerations=ACC, per_cable=False)
    bis = sizing.winch_requirements(robot, P, **kw)  # type: ignore[arg-type]
    lp = sizing.winch_requirements(robot, P, method="lp", **kw)  # type: ignore[arg-type]
    assert lp.tension_limit == pytest.approx(bis.tension_limit, rel=2e-4)
    assert bis.tension_limit >= lp.tension_limit * (1 - 1e-6)


def test_static_sizing_of_a_point_mass() -> None:
    a = np.array([[-3.0, -2.0, 4.0], [3.0, -2.0, 4.0], [3.0, 2.0, 4.0], [-3.0, 2.0, 4.0],
                  [0.0, 0.0, -1.0]])
    robot = CableRobot(a, None, "3T", tension_limits=np.tile([10.0, 800.0], (5, 1)), mass=20.0)
    P = RNG.uniform([-1.0, -0.7, 1.5], [1.0, 0.7, 3.0], (40, 3))
    rws = Box(-50.0 * np.ones(3), 50.0 * np.ones(3))
    req = sizing.winch_requirements(robot, P, rws=rws)
    lo = np.full(5, 10.0)
    W = robot.wrench_matrix(P)
    g = robot.gravity_wrench(P)

    def ok(t: float) -> np.ndarray:
        res = wrench.wrench_feasible(W, rws, Box(lo, np.full(5, t)), external_wrench=g)
        return np.asarray(res.feasible)

    assert ok(req.tension_limit).all() and not ok(0.99 * req.tension_limit).all()
    assert req.peak_speed is None and req.kind == "static"
    assert "cable" in str(req)


def test_table_has_one_based_cables() -> None:
    robot = load_robot("cogiro")
    req = sizing.winch_requirements(robot, _poses(5), rts=RTS, accelerations=ACC,
                                    per_cable=False)
    lines = str(req).splitlines()
    head = next(i for i, line in enumerate(lines) if line.lstrip().startswith("cable"))
    cables = [int(line.split()[0]) for line in lines[head + 1:]]
    assert cables == list(range(1, robot.m + 1))


def test_bad_input() -> None:
    robot = load_robot("cogiro")
    P = _poses(3)
    with pytest.raises(InvalidInputError, match="not both"):
        sizing.winch_requirements(robot, P, rws=RTS, accelerations=ACC)
    with pytest.raises(InvalidInputError, match="resolution"):
        sizing.winch_requirements(robot, P, rts=RTS, resolution=0.5)
    with pytest.raises(InvalidInputError, match="method"):
        sizing.winch_requirements(robot, P, rts=RTS, method="guess")
    with pytest.raises(InvalidInputError, match="rts must be a polycdpr set in R\\^6"):
        sizing.winch_requirements(robot, P, rts=Box(-np.ones(3), np.ones(3)))
    with pytest.raises(InvalidInputError, match="poses"):
        sizing.winch_requirements(robot, np.zeros((2, 2)), rts=RTS)
    # the platform above the exit points: no tension holds it
    with pytest.raises(InvalidInputError, match="max_tension"):
        sizing.winch_requirements(robot, np.array([[0.0, 0.0, 7.0]]), accelerations=ACC,
                                  max_tension=1e5)


def test_ball_sets_peak_speed_closed_form_and_limits_sandwiched() -> None:
    from polycdpr.sets import Ball, CartesianProduct

    robot = dynamics.with_payload(load_robot("cogiro"), 100.0)
    P = _poses(25)
    J = np.asarray(robot.jacobian(P))
    # a full ball of twists: MRCV_i = r ||J_i|| (the support of a ball)
    req = sizing.winch_requirements(robot, P, rts=Ball.origin(6, 0.8), per_cable=False)
    assert req.peak_speed is not None
    np.testing.assert_allclose(req.peak_speed, 0.8 * np.linalg.norm(J, axis=2).max(axis=0),
                               rtol=1e-13)
    # |v| <= 1 m/s in any direction, no rotation: r ||u_i|| = 1 for every cable
    lin = CartesianProduct(Ball.origin(3, 1.0), Ball.origin(3, 0.0))
    acc = CartesianProduct(Ball.origin(3, 2.0), Ball.origin(3, 0.0))
    ball = sizing.winch_requirements(robot, P, rts=lin, accelerations=acc, per_cable=False)
    assert ball.peak_speed is not None and ball.exact
    np.testing.assert_allclose(ball.peak_speed, 1.0, rtol=1e-13)
    # the acceleration ball lies between its inscribed and its enclosing cube
    z = np.zeros(3)
    h = 2.0 / np.sqrt(3.0)
    inner = Box(np.r_[-h * np.ones(3), z], np.r_[h * np.ones(3), z])
    outer = Box(np.r_[-2.0 * np.ones(3), z], np.r_[2.0 * np.ones(3), z])
    t_in = sizing.winch_requirements(robot, P, accelerations=inner, per_cable=False).tension_limit
    t_out = sizing.winch_requirements(robot, P, accelerations=outer, per_cable=False).tension_limit
    assert t_in * (1 - 2e-4) <= ball.tension_limit <= t_out * (1 + 2e-4)
    assert t_in < t_out


def test_winch_requirements_reports_progress() -> None:
    robot = load_robot("cogiro")
    P = np.array([[0.0, 0.0, 1.0], [2.0, 1.0, 2.0], [-1.0, 0.5, 3.0]])
    calls: list[tuple[int, int]] = []
    req = sizing.winch_requirements(robot, P, rws=Box(-np.ones(6), np.ones(6)),
                                    per_cable=True, resolution=1e-2,
                                    progress=lambda d, t: calls.append((d, t)))
    done = [d for d, _ in calls]
    # one call per evaluation over all poses, counted in order, never past the total,
    # and a last call that closes the bar
    assert done[:-1] == list(range(1, len(calls)))
    assert all(d <= t for d, t in calls) and calls[-1][0] == calls[-1][1] == len(calls) - 1
    quiet = sizing.winch_requirements(robot, P, rws=Box(-np.ones(6), np.ones(6)),
                                      per_cable=True, resolution=1e-2)
    assert quiet.tension_limit == req.tension_limit  # the callback changes nothing
    with pytest.raises(InvalidInputError, match="progress"):
        sizing.winch_requirements(robot, P, rws=Box(-np.ones(6), np.ones(6)),
                                  progress="yes")  # type: ignore[arg-type]
