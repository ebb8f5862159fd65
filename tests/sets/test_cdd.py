"""Tests of the cdd wrapper: conditioning, lin_set both ways, verification."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import cdd
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, HalfspaceIntersection

from polycdpr.errors import NumericalError
from polycdpr.sets import _cdd

Z3 = np.zeros((0, 3))


def _same_rows(X: np.ndarray, Y: np.ndarray, atol: float) -> bool:
    if X.shape != Y.shape:
        return False
    dist = np.linalg.norm(X[:, None, :] - Y[None, :, :], axis=2)
    return bool((dist.min(axis=1) <= atol).all() and (dist.min(axis=0) <= atol).all())


def _hull_facets(P: np.ndarray) -> np.ndarray:
    """Distinct facet planes [a, b] (unit a) of scipy's (simplicial) hull."""
    eq = ConvexHull(P).equations  # a x + c <= 0
    planes = np.hstack([eq[:, :-1], -eq[:, -1:]])
    out: list[np.ndarray] = []
    for p in planes:
        if not any(np.allclose(p, q, atol=1e-8) for q in out):
            out.append(p)
    return np.array(out)


@pytest.mark.parametrize("seed", range(5))
def test_h_to_v_matches_scipy_halfspace_intersection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    d = 3
    A = rng.standard_normal((12, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    A = np.vstack([A, np.eye(d), -np.eye(d)])
    c = rng.standard_normal(d)  # an interior point away from the origin
    b = A @ c + rng.uniform(0.5, 1.5, A.shape[0])
    V, R, L = _cdd.h_to_v(A, b, Z3, np.zeros(0))
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), c)
    ref = ConvexHull(hs.intersections)
    ref_v = hs.intersections[ref.vertices]
    assert R.shape == (0, d) and L.shape == (0, d)
    assert _same_rows(V, ref_v, 1e-7)


@pytest.mark.parametrize("seed", range(5))
def test_v_to_h_matches_scipy_convex_hull(seed: int) -> None:
    rng = np.random.default_rng(seed)
    P = rng.standard_normal((25, 3)) * 10 + 50  # away from the origin, not unit size
    A, b, Aeq, _ = _cdd.v_to_h(P, Z3, Z3)
    assert Aeq.shape == (0, 3)
    ref = _hull_facets(P)
    assert _same_rows(np.hstack([A, b[:, None]]), ref, 1e-7)


def test_square_in_plane_keeps_equality() -> None:
    """lin_set trap: the square in z = 0 must not become a slab or half-space."""
    sq = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    A, _, Aeq, beq = _cdd.v_to_h(sq, Z3, Z3)
    assert Aeq.shape == (1, 3)
    np.testing.assert_allclose(np.abs(Aeq[0]), [0, 0, 1], atol=1e-12)
    assert A.shape == (4, 3)
    x = np.array([0.5, 0.5, 5.0])
    assert abs(Aeq @ x - beq)[0] > 1


def test_h_equalities_go_to_cdd_lin_set() -> None:
    A = np.vstack([np.eye(3), -np.eye(3)])
    V, R, L = _cdd.h_to_v(A, np.ones(6), np.array([[1.0, 1.0, 1.0]]), np.array([0.0]))
    # the hexagon x + y + z = 0 inside the cube
    assert V.shape == (6, 3) and R.shape[0] == 0 and L.shape[0] == 0
    np.testing.assert_allclose(V.sum(axis=1), 0, atol=1e-12)


def test_unbounded_h_gives_rays_and_lines() -> None:
    # the half-space x <= 1 in R^3: one point, one ray, two lines
    V, R, L = _cdd.h_to_v(np.array([[2.0, 0, 0]]), np.array([2.0]), Z3, np.zeros(0))
    assert V.shape == (1, 3) and V[0, 0] <= 1 + 1e-12
    assert R.shape == (1, 3) and R[0, 0] < 0
    assert L.shape == (2, 3)
    np.testing.assert_allclose(L[:, 0], 0, atol=1e-12)
    # the line x + y = 0 in R^2 (no inequality): the whole line
    V, R, L = _cdd.h_to_v(np.zeros((0, 2)), np.zeros(0), np.array([[1.0, 1.0]]), np.array([2.0]))
    assert V.shape == (1, 2) and V.sum() == pytest.approx(2.0)
    assert L.shape == (1, 2) and R.shape[0] == 0


def test_whole_space_and_empty() -> None:
    V, R, L = _cdd.h_to_v(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), np.zeros(0))
    assert V.shape == (1, 2) and L.shape == (2, 2)
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    V, R, L = _cdd.h_to_v(A, np.array([0.0, -1.0]), np.zeros((0, 2)), np.zeros(0))
    assert V.shape == (0, 2) and R.shape == (0, 2) and L.shape == (0, 2)
    V, _, _ = _cdd.h_to_v(np.zeros((1, 2)), np.array([-1.0]), np.zeros((0, 2)), np.zeros(0))
    assert V.shape == (0, 2)


def test_v_to_h_with_rays_and_lines() -> None:
    A, b, Aeq, _ = _cdd.v_to_h(np.array([[1.0, 2.0, 3.0]]), np.array([[1.0, 0, 0]]),
                                 np.array([[0, 1.0, 0]]))
    # {x >= 1, z = 3}
    assert A.shape == (1, 3) and Aeq.shape == (1, 3)
    np.testing.assert_allclose(A[0], [-1.0, 0.0, 0.0], atol=1e-12)
    assert (A @ np.array([1.0, 0, 3]) - b)[0] == pytest.approx(0, abs=1e-12)


def test_tension_scale_keeps_all_facets() -> None:
    """DESIGN trap: tensions in [0, 1000]^8 mapped by a 6x8 matrix must keep all facets."""
    rng = np.random.default_rng(7)
    W = rng.standard_normal((6, 8))
    S = np.array(list(itertools.product([0.0, 1.0], repeat=8)))
    counts = {}
    for scale in (1.0, 1000.0):
        A, _, Aeq, _ = _cdd.v_to_h(S * scale @ W.T, np.zeros((0, 6)), np.zeros((0, 6)))
        assert Aeq.shape[0] == 0
        counts[scale] = A.shape[0]
    # a zonotope of 8 generators in general position in R^6 has 2*C(8, 5) = 112 facets
    assert counts[1.0] == counts[1000.0] == 112


def test_verification_catches_a_corrupt_facet(monkeypatch: pytest.MonkeyPatch) -> None:
    real = cdd.copy_inequalities

    def corrupt(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)
        arr[0, 0] -= 0.5  # move one facet inward: vertices now violate it
        return SimpleNamespace(array=arr, lin_set=out.lin_set)

    monkeypatch.setattr(_cdd.cdd, "copy_inequalities", corrupt)
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    with pytest.raises(NumericalError):
        _cdd.v_to_h(cube, Z3, Z3)


def test_verification_catches_a_spurious_vertex(monkeypatch: pytest.MonkeyPatch) -> None:
    real = cdd.copy_generators

    def corrupt(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)
        arr[0, 1:] *= 3.0
        return SimpleNamespace(array=arr, lin_set=out.lin_set)

    monkeypatch.setattr(_cdd.cdd, "copy_generators", corrupt)
    A = np.vstack([np.eye(3), -np.eye(3)])
    with pytest.raises(NumericalError):
        _cdd.h_to_v(A, np.ones(6), Z3, np.zeros(0))


def test_verification_catches_a_facet_off_the_set(monkeypatch: pytest.MonkeyPatch) -> None:
    real = cdd.copy_inequalities

    def loosen(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)
        arr[0, 0] += 0.5  # valid but not touching the set: not a facet
        return SimpleNamespace(array=arr, lin_set=out.lin_set)

    monkeypatch.setattr(_cdd.cdd, "copy_inequalities", loosen)
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    with pytest.raises(NumericalError):
        _cdd.v_to_h(cube, Z3, Z3)


def test_dropped_vertex_is_detected(monkeypatch: pytest.MonkeyPatch) -> None:
    """Completeness: an H-to-V answer missing one vertex must not pass as the set."""
    real = cdd.copy_generators

    def drop_first(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)
        if arr.shape[0] == 8 and np.all(arr[:, 0] == 1.0):  # the cube's vertices only
            arr = arr[1:]
        return SimpleNamespace(array=arr, lin_set=out.lin_set)

    monkeypatch.setattr(_cdd.cdd, "copy_generators", drop_first)
    A = np.vstack([np.eye(3), -np.eye(3)])
    with pytest.raises(NumericalError):
        _cdd.h_to_v(A, np.ones(6), Z3, np.zeros(0))


def test_dropped_facet_is_detected(monkeypatch: pytest.MonkeyPatch) -> None:
    """Completeness: a V-to-H answer missing one facet must not pass as the set."""
    real = cdd.copy_inequalities

    def drop_first(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)[1:]
        return SimpleNamespace(array=arr, lin_set={i - 1 for i in out.lin_set if i > 0})

    monkeypatch.setattr(_cdd.cdd, "copy_inequalities", drop_first)
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    with pytest.raises(NumericalError):
        _cdd.v_to_h(cube, Z3, Z3)


def test_facets_lost_by_default_row_order_are_recovered() -> None:
    """Regression: cdd's default row order loses 3 of the 17 facets of this 4-D polytope
    after centring; whichever order is tried first, the answer must be complete."""
    rng = np.random.default_rng(2289)
    A = rng.standard_normal((12, 4))
    A /= np.linalg.norm(A, axis=1)[:, None]
    A = np.vstack([A, np.eye(4), -np.eye(4)])
    c = rng.standard_normal(4)
    b = A @ c + rng.uniform(0.3, 2.0, A.shape[0])
    V, _, _ = _cdd.h_to_v(A, b, np.zeros((0, 4)), np.zeros(0))
    Ah, _, _, _ = _cdd.v_to_h(V, np.zeros((0, 4)), np.zeros((0, 4)))
    assert Ah.shape[0] == _hull_facets(V).shape[0] == 17


def test_cdd_runtime_error_becomes_numerical_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(mat: cdd.Matrix, row_order: object = None) -> object:
        raise RuntimeError("*Error: Numerical inconsistency is found.")

    monkeypatch.setattr(_cdd.cdd, "polyhedron_from_matrix", boom)
    A = np.vstack([np.eye(3), -np.eye(3)])
    with pytest.raises(NumericalError):
        _cdd.h_to_v(A, np.ones(6), Z3, np.zeros(0))
    with pytest.raises(NumericalError):
        _cdd.v_to_h(np.eye(3), Z3, Z3)


def test_whole_space_from_generators() -> None:
    for R, L in ((Z3, np.eye(3)), (np.vstack([np.eye(3), -np.ones((1, 3))]), Z3)):
        A, _, Aeq, _ = _cdd.v_to_h(np.array([[1.0, 2.0, 3.0]]), R, L)
        assert A.shape[0] == 0 and Aeq.shape[0] == 0


def test_polar_shortcut_detects_a_dropped_facet() -> None:
    rng = np.random.default_rng(0)
    G = rng.standard_normal((4, 6))
    Y = np.array(list(itertools.product([-1.0, 1.0], repeat=6))) @ G.T
    Y = Y / np.linalg.norm(Y, axis=1).max()
    A, b, E, _ = _cdd._v2h(Y, np.zeros((0, 4)), np.zeros((0, 4)), None)
    Z4 = np.zeros((0, 4))
    assert _cdd._facets_complete_by_polar(A, b, E, Y, Z4, Z4, 1e-7)
    assert not _cdd._facets_complete_by_polar(A[1:], b[1:], E, Y, Z4, Z4, 1e-7)


# ---- completeness at degenerate vertices, in closed form ----------------------------------


def _zonotope_h_and_vertices(
    seed: int, d: int, k: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit facet rows, offsets and vertices of a random zonotope (oracle: scipy's hull
    of the 2^k sign points, coplanar simplicial facets merged).  Its vertices are
    degenerate: most lie on more than d facets."""
    rng = np.random.default_rng(seed)
    G = rng.standard_normal((d, k))
    P = np.array(list(itertools.product([-1.0, 1.0], repeat=k))) @ G.T
    H = _hull_facets(P)
    V = P[ConvexHull(P).vertices]
    return H[:, :-1], H[:, -1], V


def _no_cdd(monkeypatch: pytest.MonkeyPatch) -> None:
    def forbidden(*args: object, **kwargs: object) -> object:
        raise AssertionError("cdd called although the closed form should decide")

    monkeypatch.setattr(_cdd.cdd, "polyhedron_from_matrix", forbidden)


@pytest.mark.parametrize(("seed", "d", "k"), [(0, 3, 5), (1, 4, 6), (2, 5, 6)])
def test_degenerate_vertices_complete_without_cdd(
    monkeypatch: pytest.MonkeyPatch, seed: int, d: int, k: int
) -> None:
    """The complete vertex list of a zonotope passes the completeness check with no
    cdd call (every degenerate vertex is decided in closed form)."""
    A, b, V = _zonotope_h_and_vertices(seed, d, k)
    counts = (np.abs(b[:, None] - A @ V.T) <= 1e-9).sum(axis=0)
    assert (counts > d).any()  # the case under test: degenerate vertices exist
    Zd = np.zeros((0, d))
    _no_cdd(monkeypatch)
    _cdd._check_edges_complete(A, b, Zd, V, Zd, Zd, 1e-7)


@pytest.mark.parametrize(("seed", "d", "k"), [(0, 3, 5), (1, 4, 6), (2, 5, 6)])
def test_any_dropped_degenerate_vertex_is_detected(seed: int, d: int, k: int) -> None:
    """Dropping any one vertex (oracle: scipy's hull) makes the check raise; the closed
    form at the dropped vertex's neighbours fails over to cdd, which must agree."""
    A, b, V = _zonotope_h_and_vertices(seed, d, k)
    Zd = np.zeros((0, d))
    tight = np.abs(b[:, None] - A @ V.T) <= 1e-9
    for i in range(V.shape[0]):
        W = np.delete(V, i, axis=0)
        with pytest.raises(NumericalError):
            _cdd._check_edges_complete(A, b, Zd, W, Zd, Zd, 1e-7)
        # the closed form alone never vouches for a neighbour of the missing vertex
        # (neighbours by the oracle: the common facets have rank d - 1)
        T = np.delete(tight, i, axis=1)
        nbrs = [j for j in range(W.shape[0])
                if np.linalg.matrix_rank(A[tight[:, i] & T[:, j]]) == d - 1]
        assert nbrs
        us = np.array([j for j in nbrs if T[:, j].sum() > d], dtype=np.intp)
        if us.size:
            assert not _cdd._degenerate_vertices_complete(A, T, W, Zd, us, 1e-7).any()


def test_degenerate_apex_with_rays(monkeypatch: pytest.MonkeyPatch) -> None:
    """A square cone {|x1| <= x3, |x2| <= x3}: the apex lies on 4 facets in R^3; its
    edges are the 4 rays.  Complete: passes without cdd; one ray dropped: raises."""
    A = np.array([[1.0, 0.0, -1.0], [-1.0, 0.0, -1.0], [0.0, 1.0, -1.0], [0.0, -1.0, -1.0]])
    A /= np.linalg.norm(A, axis=1)[:, None]
    R = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, 1.0], [-1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]])
    R /= np.linalg.norm(R, axis=1)[:, None]
    Y = np.zeros((1, 3))
    with monkeypatch.context() as m:
        _no_cdd(m)
        _cdd._check_edges_complete(A, np.zeros(4), Z3, Y, R, Z3, 1e-7)
    with pytest.raises(NumericalError):
        _cdd._check_edges_complete(A, np.zeros(4), Z3, Y, R[1:], Z3, 1e-7)


def test_dropped_vertex_of_zonotope_detected_through_h_to_v(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """End to end: cdd (mocked) drops one vertex of a degenerate 4-D zonotope on every
    attempt; h_to_v raises instead of returning the incomplete list."""
    A, b, V = _zonotope_h_and_vertices(1, 4, 6)
    real = cdd.copy_generators

    def drop_one(poly: cdd.Polyhedron) -> object:
        out = real(poly)
        arr = np.array(out.array, dtype=float)
        if arr.shape[0] == V.shape[0] and np.all(arr[:, 0] == 1.0):
            arr = arr[1:]
        return SimpleNamespace(array=arr, lin_set=out.lin_set)

    monkeypatch.setattr(_cdd.cdd, "copy_generators", drop_one)
    with pytest.raises(NumericalError):
        _cdd.h_to_v(A, b, np.zeros((0, 4)), np.zeros(0))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), d=st.integers(2, 4), extra=st.integers(1, 3),
       drop=st.integers(0, 10**6))
def test_degenerate_h_to_v_complete_and_drops_detected(
    seed: int, d: int, extra: int, drop: int
) -> None:
    """Random zonotopes (degenerate vertices): h_to_v finds exactly scipy's vertices, and
    the completeness check rejects the list with any one vertex removed."""
    A, b, V = _zonotope_h_and_vertices(seed, d, d + extra)
    Y, R, L = _cdd.h_to_v(A, b, np.zeros((0, d)), np.zeros(0))
    assert R.shape[0] == 0 and L.shape[0] == 0
    scale = float(np.abs(V).max())
    assert _same_rows(Y, V, 1e-7 * scale)
    s = float(np.abs(b).max())
    Zd = np.zeros((0, d))
    with pytest.raises(NumericalError):
        _cdd._check_edges_complete(A, b / s, Zd, np.delete(V / s, drop % V.shape[0], axis=0),
                                   Zd, Zd, 1e-7)
