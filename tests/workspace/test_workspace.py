"""Tests of polycdpr.workspace: pose grids, twist feasible workspaces, components."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.spatial.transform import Rotation

from polycdpr import twist, workspace
from polycdpr.errors import InvalidInputError, ZeroLengthCableError
from polycdpr.robot import CableRobot, load_robot
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.zonotope import Box

SQRT2 = float(np.sqrt(2.0))
UNIT_RTS = Box(-np.ones(2), np.ones(2))


def box_acvs(m: int, lim: float) -> Box:
    return Box(np.full(m, -lim), np.full(m, lim))


@pytest.fixture(scope="module")
def paper() -> CableRobot:
    return load_robot("paper-planar")


PAPER_GRID = workspace.grid([[0.02, 3.48], [0.02, 2.48]], [70, 50])

# ------------------------------------------------------------------ grids


def test_grid_counts_steps_and_order() -> None:
    g = workspace.grid([[0.0, 1.0], [10.0, 12.0]], [3, 5])
    assert g.shape == (3, 5) and len(g) == 15 and g.dp == 2
    np.testing.assert_allclose(g.axes[0], [0.0, 0.5, 1.0])
    np.testing.assert_allclose(g.axes[1], [10.0, 10.5, 11.0, 11.5, 12.0])
    # C order: the first axis varies slowest
    np.testing.assert_allclose(g.positions[:5, 0], 0.0)
    np.testing.assert_allclose(g.positions[:5, 1], g.axes[1])
    X = g.reshape(g.positions[:, 0])
    assert X.shape == (3, 5) and np.all(X[1] == 0.5)
    gs = workspace.grid([[0.0, 1.0], [0.0, 0.3]], step=0.1)
    assert gs.shape == (11, 4)
    np.testing.assert_allclose(gs.axes[0][-1], 1.0)
    g3 = workspace.grid([[0.0, 1.0, 2], [0.0, 1.0, 3], [5.0, 5.0, 1]])
    assert g3.shape == (2, 3, 1) and g3.positions.shape == (6, 3)
    assert workspace.grid([[0.0, 1.0], [0.0, 2.0]], 4).shape == (4, 4)


def test_grid_with_orientation_axis() -> None:
    angles = np.array([-0.2, 0.0, 0.2])
    g = workspace.grid([[0.0, 1.0], [0.0, 1.0]], 2, orientations=angles)
    assert g.shape == (2, 2, 3) and len(g) == 12
    np.testing.assert_allclose(g.orientation[:3], angles)
    np.testing.assert_allclose(g.positions[:3], 0.0)
    R = Rotation.from_euler("z", [[0.0], [0.3]]).as_matrix()
    g2 = workspace.grid([[0.0, 1.0], [0.0, 1.0], [1.0, 2.0]], 2, orientations=R)
    assert g2.shape == (2, 2, 2, 2) and g2.orientation.shape == (16, 3, 3)
    gc = workspace.grid([[0.0, 1.0], [0.0, 1.0]], 2, orientation=0.4)
    assert gc.orientation == 0.4


def test_grid_bad_input() -> None:
    with pytest.raises(InvalidInputError, match="exceeds"):
        workspace.grid([[1.0, 0.0]], 3)
    with pytest.raises(InvalidInputError, match="count"):
        workspace.grid([[0.0, 1.0]], 0)
    with pytest.raises(InvalidInputError, match="count or step"):
        workspace.grid([[0.0, 1.0]])
    with pytest.raises(InvalidInputError, match="not both"):
        workspace.grid([[0.0, 1.0]], 3, step=0.1)
    with pytest.raises(InvalidInputError, match="finite"):
        workspace.grid([[0.0, np.nan]], 3)
    with pytest.raises(InvalidInputError, match="step"):
        workspace.grid([[0.0, 1.0]], step=-1.0)
    with pytest.raises(InvalidInputError, match="bounds must have shape"):
        workspace.grid(np.zeros((2, 4)), 3)
    with pytest.raises(InvalidInputError, match="orientations"):
        workspace.grid([[0.0, 1.0]], 2, orientations=np.zeros((2, 2)))
    # a grid too large to hold is refused before numpy runs out of memory
    with pytest.raises(InvalidInputError, match="MAX_GRID_POSES"):
        workspace.grid([(0, 1, 10**5), (0, 1, 10**5)])
    with pytest.raises(InvalidInputError, match="MAX_GRID_POSES"):
        workspace.grid([[0.0, 1.0]], 10**12)
    with pytest.raises(InvalidInputError, match="MAX_GRID_POSES"):
        workspace.grid([[0.0, 1.0]], step=1e-12)
    with pytest.raises(InvalidInputError, match="MAX_GRID_POSES"):
        workspace.grid([[0.0, 1.0], [0.0, 1.0]], 10**4, orientations=np.zeros(10))


def test_grid_edges_match_brute_force() -> None:
    for shape in [(4,), (3, 4), (2, 3, 2), (1, 5)]:
        E = workspace.grid_edges(shape)
        got = {tuple(sorted(map(int, e))) for e in E}
        assert len(got) == E.shape[0]  # no duplicates
        idx = list(itertools.product(*[range(s) for s in shape]))
        flat = {p: i for i, p in enumerate(idx)}
        want = {
            tuple(sorted((flat[p], flat[q])))
            for p in idx for q in idx
            if sum(abs(a - b) for a, b in zip(p, q, strict=True)) == 1
        }
        assert got == want


# ------------------------------------------------------------------ components


def synthetic(mask: np.ndarray) -> workspace.WorkspaceResult:
    g = workspace.grid([[0.0, 1.0], [0.0, 1.0]], list(mask.shape))
    f = mask.reshape(-1)
    return workspace.WorkspaceResult(f, np.where(f, 1.0, -1.0), grid=g)


def test_components_of_a_two_blob_mask() -> None:
    mask = np.zeros((6, 8), dtype=bool)
    mask[1:3, 1:4] = True  # 6 cells
    mask[3:6, 5:8] = True  # 9 cells, touching the first only diagonally? no: separate
    res = synthetic(mask)
    comps = res.components()
    assert len(comps) == 2
    assert [c.size for c in comps] == [9, 6]  # largest first
    labels = res.labels()
    assert labels[~mask.reshape(-1)].tolist() == [-1] * int((~mask).sum())
    assert set(labels[mask.reshape(-1)]) == {0, 1}
    # diagonal neighbours are not connected (axis neighbourhood)
    diag = np.zeros((3, 3), dtype=bool)
    diag[0, 0] = diag[1, 1] = True
    assert len(synthetic(diag).components()) == 2
    assert synthetic(np.zeros((3, 3), dtype=bool)).components() == []


def test_components_match_scipy_label_on_a_split_workspace(paper: CableRobot) -> None:
    # at 1.35 m/s the TFW of the paper's robot falls apart into three pieces
    res = workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, box_acvs(3, 1.35))
    comps = res.components()
    lab, count = ndimage.label(res.reshape())  # 4-neighbourhood by default
    assert len(comps) == count >= 2
    assert sorted(c.size for c in comps) == sorted(np.bincount(lab.ravel())[1:].tolist())


def test_components_need_a_grid(paper: CableRobot) -> None:
    res = workspace.twist_feasible_workspace(paper, PAPER_GRID.positions, UNIT_RTS)
    assert res.grid is None
    with pytest.raises(InvalidInputError, match="PoseGrid"):
        res.components()
    with pytest.raises(InvalidInputError, match="PoseGrid"):
        res.reshape()


# ------------------------------------------------------------------ twist feasible workspace


def test_paper_tfw(paper: CableRobot) -> None:
    full = workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, box_acvs(3, SQRT2))
    assert full.fraction == 1.0 and full.kind == "twist" and full.units == "m/s"
    assert full.mrcv.shape == (len(PAPER_GRID), 3)
    assert full.mrcv.max() <= SQRT2 * (1 + 1e-12)
    part = workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS)  # robot: ±1.3 m/s
    assert 0.0 < part.fraction < 1.0
    assert part.violations is not None and part.violations.shape == (len(PAPER_GRID), 3)
    np.testing.assert_array_equal(part.violations.any(axis=1), ~part.feasible)
    np.testing.assert_array_equal(part.feasible, part.mrcv.max(axis=1) <= 1.3 * (1 + 1e-9))
    ts = workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, method="twist-space")
    np.testing.assert_array_equal(ts.feasible, part.feasible)
    np.testing.assert_allclose(ts.margin, part.margin, atol=1e-12)
    # Fig. 6: the feasible fraction grows with the limit
    fr = [
        workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, box_acvs(3, v)).fraction
        for v in (1.1, 1.2, 1.3, SQRT2)
    ]
    assert fr == sorted(fr) and fr[-1] == 1.0 and fr[0] > 0


def test_workspace_equals_pose_by_pose_for_every_pattern() -> None:
    rng = np.random.default_rng(5)
    cases = [
        (load_robot("paper-planar"), None),
        (load_robot("cogiro"), Rotation.from_euler("xyz", [0.1, -0.05, 0.2]).as_matrix()),
    ]
    for robot, ori in cases:
        lo = robot.frame_bounds[:, 0] * 0.5 + robot.frame_bounds[:, 1] * 0.5
        P = lo + rng.uniform(-0.4, 0.4, size=(40, robot.dp))
        n, m = robot.n, robot.m
        rts = Box(np.full(n, -0.3), np.full(n, 0.4))  # not centred
        acvs = box_acvs(m, float(np.median(
            twist.max_required_cable_velocity(robot.jacobian(P, ori), rts).max(axis=1))))
        res = workspace.twist_feasible_workspace(robot, (P, ori), rts, acvs, chunk_size=7)
        assert 0 < res.fraction < 1
        for k in range(P.shape[0]):
            one = twist.twist_feasible(robot.jacobian(P[k], ori), rts, acvs)
            assert bool(res.feasible[k]) == bool(one)
            assert res.margin[k] == pytest.approx(one.margin, abs=1e-12)
            np.testing.assert_allclose(
                res.mrcv[k], twist.max_required_cable_velocity(robot.jacobian(P[k], ori), rts),
                atol=1e-12,
            )


def test_workspace_with_orientation_axis_and_general_acvs() -> None:
    rng = np.random.default_rng(8)
    a = np.array([[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]])
    b = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    robot = CableRobot(a, b, motion_pattern="1R2T", velocity_limits=np.tile([-1.0, 1.0], (4, 1)))
    g = workspace.grid([[-1.0, 1.0], [-1.0, 1.0]], 5, orientations=np.linspace(-0.3, 0.3, 4))
    rts = Box([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5])
    # a shared budget |l1 + l2| <= 0.9 on top of the box
    rows = np.vstack([np.eye(4), -np.eye(4), [[1, 1, 0, 0], [-1, -1, 0, 0]]])
    acvs = HPolytope(rows, np.concatenate([np.ones(8), [0.9, 0.9]]))
    res = workspace.twist_feasible_workspace(robot, g, rts, acvs, chunk_size=13)
    assert res.violations is not None and res.violations.shape == (len(g), 10)
    assert res.reshape().shape == (5, 5, 4)
    J = robot.jacobian(g.positions, g.orientation)
    want = twist.twist_feasible(J, rts, acvs, method="twist-space")
    np.testing.assert_array_equal(res.feasible, want.feasible)
    np.testing.assert_allclose(res.margin, want.margin, atol=1e-12)
    lp = workspace.twist_feasible_workspace(robot, (g.positions[::10], g.orientation[::10]),
                                            rts, acvs, method="lp")
    np.testing.assert_allclose(lp.margin, res.margin[::10], atol=1e-7)
    assert rng is not None


def test_progress_and_chunks(paper: CableRobot) -> None:
    calls: list[tuple[int, int]] = []
    res = workspace.twist_feasible_workspace(
        paper, PAPER_GRID, UNIT_RTS, chunk_size=1000, progress=lambda d, t: calls.append((d, t))
    )
    N = len(PAPER_GRID)
    assert calls[-1] == (N, N) and len(calls) == -(-N // 1000)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    big = workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, chunk_size=10**6)
    np.testing.assert_array_equal(res.feasible, big.feasible)
    np.testing.assert_array_equal(res.margin, big.margin)


def test_workspace_bad_input(paper: CableRobot) -> None:
    with pytest.raises(InvalidInputError, match="poses must be"):
        workspace.twist_feasible_workspace(paper, np.zeros((4, 3)), UNIT_RTS)
    with pytest.raises(InvalidInputError, match="finite"):
        workspace.twist_feasible_workspace(paper, np.full((4, 2), np.nan), UNIT_RTS)
    with pytest.raises(InvalidInputError, match="chunk_size"):
        workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, chunk_size=0)
    with pytest.raises(InvalidInputError, match="rts lives in"):
        workspace.twist_feasible_workspace(paper, PAPER_GRID, Box(-np.ones(3), np.ones(3)))
    with pytest.raises(InvalidInputError, match="acvs lives in"):
        workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, box_acvs(4, 1.0))
    with pytest.raises(InvalidInputError, match="progress"):
        workspace.twist_feasible_workspace(paper, PAPER_GRID, UNIT_RTS, progress=3)  # type: ignore[arg-type]
    cog = load_robot("cogiro")
    with pytest.raises(InvalidInputError, match="orientations"):
        workspace.twist_feasible_workspace(
            cog, (np.tile([0.0, 0.0, 2.0], (3, 1)), np.stack([np.eye(3)] * 2)),
            Box(np.full(6, -0.1), np.full(6, 0.1)),
        )
    nolim = CableRobot(paper.exit_points, motion_pattern="2T")
    with pytest.raises(InvalidInputError, match="velocity_limits"):
        workspace.twist_feasible_workspace(nolim, PAPER_GRID, UNIT_RTS)


def test_grid_accepts_a_scipy_rotation_stack() -> None:
    R = Rotation.from_euler("z", [[0.0], [0.2], [0.4]])
    g = workspace.grid([[0.0, 1.0], [0.0, 1.0], [1.0, 2.0]], 2, orientations=R)
    assert g.shape == (2, 2, 2, 3)
    np.testing.assert_allclose(g.orientation[:3], R.as_matrix())


@settings(max_examples=60, deadline=None)
@given(
    shape=st.lists(st.integers(1, 7), min_size=1, max_size=3).map(tuple),
    seed=st.integers(0, 2**31 - 1),
    density=st.floats(0.2, 0.8),
)
def test_feasible_components_match_scipy_label(shape: tuple[int, ...], seed: int,
                                               density: float) -> None:
    mask = np.random.default_rng(seed).random(shape) < density
    comps = workspace.feasible_components(shape, mask.reshape(-1))
    lab, count = ndimage.label(mask)  # axis neighbourhood: the default structure
    assert len(comps) == count
    got = sorted(tuple(c.tolist()) for c in comps)
    want = sorted(tuple(np.flatnonzero(lab.reshape(-1) == k).tolist())
                  for k in range(1, count + 1))
    assert got == want
    assert [c.size for c in comps] == sorted((c.size for c in comps), reverse=True)
    for c in comps:
        assert np.all(np.diff(c) > 0)


def test_feasible_components_bad_input() -> None:
    with pytest.raises(InvalidInputError, match="entries"):
        workspace.feasible_components((3, 3), np.ones(8, dtype=bool))


def test_zero_length_cable_is_reported_at_its_pose_in_the_sweep(paper: CableRobot) -> None:
    # the bad pose sits in the third chunk: its index must count every pose before it
    P = np.tile([[1.0, 1.0]], (25, 1))
    P[21] = paper.exit_points[1]
    rts = Box([-1.0, -1.0], [1.0, 1.0])
    with pytest.raises(ZeroLengthCableError, match=r"poses: cable 2 has zero length at pose 21"):
        workspace.twist_feasible_workspace(paper, P, rts, chunk_size=10)
    try:
        workspace.twist_feasible_workspace(paper, P, rts, chunk_size=10)
    except ZeroLengthCableError as exc:
        assert (exc.pose, exc.cable) == (21, 1)


def test_default_limits_need_the_robot_to_have_them() -> None:
    bare = CableRobot([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]], motion_pattern="2T", name="bare")
    P = np.array([[0.5, 0.4]])
    with pytest.raises(InvalidInputError, match="acvs is None but robot 'bare' has no velocity"):
        workspace.twist_feasible_workspace(bare, P, Box([-1.0, -1.0], [1.0, 1.0]))
    with pytest.raises(InvalidInputError, match="tensions is None but robot 'bare' has no tension"):
        workspace.wrench_feasible_workspace(bare, P, Box([-1.0, -1.0], [1.0, 1.0]))


def test_a_grid_is_checked_once_and_a_users_pose_grid_every_time(paper: CableRobot) -> None:
    """A sweep reads the positions of workspace.grid in place (read-only, checked at
    construction); a PoseGrid built by hand, or a replaced one, is checked in full."""
    import dataclasses

    from polycdpr.workspace.poses import PoseGrid, _Poses, _poses

    g = workspace.grid([[0.02, 3.48], [0.02, 2.48]], [7, 6])
    assert not g.positions.flags.writeable
    with pytest.raises(ValueError):
        g.positions[0, 0] = np.nan
    ps = _poses(paper, g)
    assert ps.positions is g.positions
    # the conditions get writeable rows of the same memory (no copy for the kernels)
    P, _ = ps.chunk(slice(2, 9))
    assert P.flags.writeable and np.shares_memory(P, g.positions)
    np.testing.assert_array_equal(P, g.positions[2:9])
    bad = g.positions.copy()
    bad[3, 1] = np.nan
    by_hand = PoseGrid(bad, None, g.shape, g.axes)
    with pytest.raises(InvalidInputError, match="poses"):
        _poses(paper, by_hand)
    with pytest.raises(InvalidInputError, match="poses"):
        _poses(paper, dataclasses.replace(g, positions=bad))
    # a writeable copy is not trusted either, even with the right flags otherwise
    ok = PoseGrid(g.positions.copy(), None, g.shape, g.axes)
    assert _poses(paper, ok).positions is not ok.positions
    copied = _poses(paper, ok)
    assert isinstance(copied, _Poses) and copied.data is None
    a = workspace.twist_feasible_workspace(paper, g, UNIT_RTS, box_acvs(3, 1.35))
    b = workspace.twist_feasible_workspace(paper, ok, UNIT_RTS, box_acvs(3, 1.35))
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_array_equal(a.margin, b.margin)
