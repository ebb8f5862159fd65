"""Tests of VPolytope against scipy (ConvexHull, Delaunay), brute force and closed forms."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, Delaunay

from polycdpr.errors import InvalidInputError
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.vpolytope import VPolytope

CUBE4 = np.array(list(itertools.product([-1.0, 1.0], repeat=4)))


# ---- construction and bad input ---------------------------------------------------


def test_attributes_read_only_and_zero_directions_dropped() -> None:
    V0 = np.array([[0.0, 0.0], [1.0, 0.0]])
    P = VPolytope(V0, rays=[[0.0, 0.0], [0.0, 2.0]], lines=np.zeros((1, 2)))
    V0[0, 0] = 9.0
    assert P.vertices[0, 0] == 0.0
    with pytest.raises(ValueError):
        P.vertices[0, 0] = 1.0
    assert P.rays.shape == (1, 2) and P.lines.shape == (0, 2)
    assert P.ambient_dim == 2


@pytest.mark.parametrize(
    "kwargs",
    [
        {"vertices": [[np.nan, 0.0]]},
        {"vertices": [[np.inf, 0.0]]},
        {"vertices": [1.0, 2.0]},  # 1-D
        {"vertices": []},  # no dimension
        {"vertices": np.zeros((2, 0))},
        {"vertices": [[0.0, 0.0]], "rays": [[1.0, 0.0, 0.0]]},  # mismatched dims
        {"vertices": [[0.0, 0.0]], "lines": [[1.0]]},
        {"vertices": [[0.0, 0.0]], "rays": [[np.nan, 0.0]]},
        {"vertices": np.zeros((0, 2)), "rays": [[1.0, 0.0]]},  # rays without apex
        {"vertices": "x"},
    ],
)
def test_bad_input_raises(kwargs: dict[str, object]) -> None:
    with pytest.raises(InvalidInputError):
        VPolytope(**kwargs)  # type: ignore[arg-type]


def test_bad_method_arguments_raise() -> None:
    P = VPolytope(CUBE4)
    with pytest.raises(InvalidInputError):
        P.contains_points(np.zeros((2, 3)))
    with pytest.raises(InvalidInputError):
        P.contains_points([0, 0, np.nan, 0])
    with pytest.raises(InvalidInputError):
        P.support(np.zeros(3))
    with pytest.raises(InvalidInputError):
        P.linear_map(np.ones((3, 3)))
    with pytest.raises(InvalidInputError):
        P & VPolytope(np.zeros((1, 2)))


# ---- predicates and support -----------------------------------------------------------


def test_empty_set() -> None:
    E = VPolytope(np.zeros((0, 3)))
    assert E.is_empty() and E.is_bounded() and E.dim() == -1
    assert not E.contains_points(np.zeros((4, 3))).any()
    with pytest.raises(InvalidInputError):
        E.support(np.eye(3))
    assert E.to_h().is_empty()
    assert E.linear_map(np.ones((2, 3))).is_empty()


def test_dim() -> None:
    assert VPolytope(CUBE4).dim() == 4
    assert VPolytope([[1.0, 2.0, 3.0]]).dim() == 0
    sq = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    assert VPolytope(sq).dim() == 2
    assert VPolytope(sq * 1e-6).dim() == 2  # units do not matter
    assert VPolytope(sq[:1], rays=[[0, 0, 1.0]]).dim() == 1
    assert VPolytope(sq[:2], lines=[[0, 1.0, 0]]).dim() == 2


def test_contains_points_matches_delaunay() -> None:
    rng = np.random.default_rng(0)
    V = rng.standard_normal((15, 3)) * 5 + 20
    P = VPolytope(V)
    X = 20 + rng.uniform(-10, 10, (150, 3))
    want = Delaunay(V).find_simplex(X) >= 0
    hull = ConvexHull(V)
    dist = np.max(X @ hull.equations[:, :-1].T + hull.equations[:, -1], axis=1)
    clear = np.abs(dist) > 1e-6
    got = P.contains_points(X)
    np.testing.assert_array_equal(got[clear], want[clear])
    # the cached H-representation answers the same
    P.to_h()
    np.testing.assert_array_equal(P.contains_points(X)[clear], want[clear])
    assert isinstance(P.contains_points(X[0]), bool)


def test_contains_with_rays_and_lines() -> None:
    P = VPolytope([[0.0, 0.0, 0.0]], rays=[[1.0, 0.0, 0.0]], lines=[[0.0, 1.0, 0.0]])
    X = np.array([[5.0, -7.0, 0.0], [-1.0, 3.0, 0.0], [1.0, 1.0, 1e-3]])
    np.testing.assert_array_equal(P.contains_points(X), [True, False, False])


def test_support_closed_form() -> None:
    rng = np.random.default_rng(1)
    D = rng.standard_normal((30, 4))
    np.testing.assert_allclose(VPolytope(CUBE4).support(D), np.abs(D).sum(axis=1), rtol=1e-14)
    P = VPolytope([[0.0, 0.0]], rays=[[1.0, 0.0]])
    vals = P.support(np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [-1.0, 1e-3]]))
    assert vals[0] == np.inf and vals[1] == 0.0 and vals[2] == 0.0 and vals[3] == 0.0
    L = VPolytope([[0.0, 0.0]], lines=[[1.0, 1.0]])
    vals = L.support(np.array([[1.0, -1.0], [1.0, 0.0]]))
    assert vals[0] == 0.0 and vals[1] == np.inf
    assert isinstance(VPolytope(CUBE4).support(D[0]), float)


# ---- conversions and named traps ---------------------------------------------------


def test_square_in_plane_to_h_rejects_point_above() -> None:
    """Peer trap (cdd lin_set): the square in z = 0 must not contain (0.5, 0.5, 5)."""
    sq = VPolytope(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]))
    H = sq.to_h()
    assert isinstance(H, HPolytope)
    assert not H.contains_points([0.5, 0.5, 5.0])
    assert H.contains_points([0.5, 0.5, 0.0])
    assert not H.contains_points([0.5, 0.5, 1e-6])
    assert H.dim() == 2
    assert sq.to_h() is H and H.to_v() is sq


def test_rank_deficient_image_of_box_vertices() -> None:
    """Peer trap: image of [-1,1]^4 under a rank-2 3x4 map must not contain (100,-100,0)."""
    rng = np.random.default_rng(4)
    M = rng.standard_normal((3, 2)) @ rng.standard_normal((2, 4))
    img = VPolytope(CUBE4).linear_map(M)
    assert isinstance(img, VPolytope) and img.dim() == 2
    assert not img.contains_points([100.0, -100.0, 0.0])
    H = img.to_h()
    assert H.Aeq.shape[0] == 1
    assert not H.contains_points([100.0, -100.0, 0.0])
    U = rng.uniform(-1, 1, (100, 4)) @ M.T
    assert H.contains_points(U).all() and img.contains_points(U[:10]).all()


def test_tension_scale_v_to_h_keeps_all_facets() -> None:
    """Units trap: [0, 1000]^8 through a random 6x8 map, V->H, has every facet."""
    rng = np.random.default_rng(12)
    W = rng.standard_normal((6, 8))
    S = np.array(list(itertools.product([0.0, 1.0], repeat=8)))
    small = VPolytope(S @ W.T).to_h()
    big = VPolytope(1000.0 * S @ W.T).to_h()
    assert small.A.shape[0] == big.A.shape[0] == 112
    assert big.Aeq.shape[0] == 0
    # the same facets, scaled
    order_s = np.lexsort(np.round(small.A, 6).T)
    order_b = np.lexsort(np.round(big.A, 6).T)
    np.testing.assert_allclose(big.A[order_b], small.A[order_s], atol=1e-9)
    np.testing.assert_allclose(big.b[order_b], 1000 * small.b[order_s], rtol=1e-8, atol=1e-6)


def test_unbounded_v_to_h() -> None:
    P = VPolytope([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], rays=[[1.0, 1.0, 0.0]],
                  lines=[[0.0, 0.0, 1.0]])
    H = P.to_h()
    X = np.array([[10.0, 9.5, -100.0], [0.5, 0.5, 3.0], [0.0, 0.0, 0.0], [3.0, 1.0, 0.0]])
    np.testing.assert_array_equal(H.contains_points(X), [True, True, False, False])
    np.testing.assert_array_equal(P.contains_points(X), H.contains_points(X))
    assert not H.is_bounded()


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 100_000), st.integers(2, 4))
def test_v_to_h_to_v_same_extreme_points(seed: int, d: int) -> None:
    rng = np.random.default_rng(seed)
    V = rng.standard_normal((3 * d + 2, d)) * rng.uniform(0.01, 100)
    P = VPolytope(V)
    ext = V[ConvexHull(V).vertices]
    back = HPolytope(P.to_h().A, P.to_h().b).to_v().vertices
    assert back.shape == ext.shape
    dist = np.linalg.norm(back[:, None] - ext[None], axis=2)
    assert dist.min(axis=1).max() <= 1e-7 * np.abs(V).max()


# ---- operations -----------------------------------------------------------------------


def test_minimal_drops_interior_and_duplicate_points() -> None:
    rng = np.random.default_rng(2)
    V = np.vstack([CUBE4, 0.5 * rng.uniform(-1, 1, (20, 4)), CUBE4[:3]])
    m = VPolytope(V).minimal()
    assert m.vertices.shape == (16, 4)
    assert {tuple(v) for v in m.vertices} == {tuple(v) for v in CUBE4}
    assert VPolytope(V).minimal().minimal() is not None


def test_minimal_matches_convex_hull_vertices() -> None:
    rng = np.random.default_rng(3)
    V = rng.standard_normal((40, 3))
    m = VPolytope(V).minimal()
    assert m.vertices.shape[0] == ConvexHull(V).vertices.size


def test_minimal_with_lines_and_rays() -> None:
    P = VPolytope([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]], rays=[[1.0, 0.0], [2.0, 0.0]],
                  lines=[[0.0, 1.0], [0.0, 3.0]])
    m = P.minimal()
    assert m.lines.shape == (1, 2) and m.rays.shape == (1, 2) and m.vertices.shape == (1, 2)
    X = np.array([[5.0, -3.0], [-0.1, 0.0]])
    np.testing.assert_array_equal(m.contains_points(X), P.contains_points(X))


def test_linear_map_exact_and_project() -> None:
    P = VPolytope(CUBE4, rays=[[1.0, 0, 0, 0]])
    M = np.array([[1.0, 1.0, 0.0, 0.0]])
    img = P.linear_map(M)
    np.testing.assert_allclose(img.vertices, CUBE4 @ M.T)
    assert img.rays.shape == (1, 1)
    pr = VPolytope(CUBE4).project([1, 3])
    assert pr.contains_points([1.0, -1.0]) and not pr.contains_points([1.1, 0.0])
    # a ray mapped to zero disappears
    assert VPolytope([[0.0, 0.0]], rays=[[0.0, 1.0]]).linear_map([[1.0, 0.0]]).is_bounded()


def test_intersection_and_chebyshev_and_preimage() -> None:
    P = VPolytope(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]]))
    Q = VPolytope(np.array([[1.0, 1.0], [3.0, 1.0], [1.0, 3.0], [3.0, 3.0]]))
    R = P & Q
    assert isinstance(R, HPolytope)
    np.testing.assert_allclose(np.sort(R.support(np.eye(2))), [2.0, 2.0], rtol=1e-7)
    c, r = P.chebyshev_center()
    np.testing.assert_allclose(c, [1.0, 1.0], atol=1e-7)
    assert r == pytest.approx(1.0, rel=1e-7)
    pre = P.preimage(np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    assert pre.ambient_dim == 3 and not pre.is_bounded()


def test_minimal_of_flat_point_cloud() -> None:
    """Lower-dimensional clouds go through their affine hull (Qhull needs full dimension)."""
    rng = np.random.default_rng(8)
    P2 = rng.standard_normal((60, 2))
    Q = np.linalg.qr(rng.standard_normal((4, 4)))[0][:, :2]  # a plane in R^4
    V = P2 @ Q.T + np.array([1.0, 2.0, 3.0, 4.0])
    m = VPolytope(V).minimal()
    assert m.vertices.shape[0] == ConvexHull(P2).vertices.size
    seg = VPolytope(np.outer(np.linspace(0, 1, 7), [1.0, 2.0, 3.0])).minimal()
    assert seg.vertices.shape[0] == 2
    assert VPolytope(np.ones((5, 3))).minimal().vertices.shape == (1, 3)


@pytest.mark.parametrize("centre", [0.0, 1e6])
def test_far_membership_and_minimal(centre: float) -> None:
    """The same point cloud at the origin and at 1e6: same extreme points, and a point
    1e-5 beyond a vertex is outside (it was accepted at 1e6, where the threshold was
    1e-7 of max |V| = 1e6).  Oracle: scipy's ConvexHull of the cloud at the origin."""
    rng = np.random.default_rng(3)
    V0 = rng.normal(size=(12, 3))
    V = VPolytope(V0 + centre)
    top = V0[np.argmax(V0[:, 0])]
    e = np.array([1e-5, 0.0, 0.0])
    X = np.vstack([V0.mean(axis=0), top + e, top - e]) + centre
    assert V.contains_points(X).tolist() == [True, False, True]
    ext = np.sort(ConvexHull(V0).vertices)
    got = VPolytope(V0 + centre).minimal().vertices - centre
    np.testing.assert_allclose(got, V0[ext], atol=1e-9)
