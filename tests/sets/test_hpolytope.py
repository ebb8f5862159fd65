"""Tests of HPolytope against scipy, brute force and closed forms."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, HalfspaceIntersection

from polycdpr.errors import InvalidInputError, UnboundedError
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.vpolytope import VPolytope


def box(d: int, lo: float = -1.0, hi: float = 1.0) -> HPolytope:
    return HPolytope(np.vstack([np.eye(d), -np.eye(d)]),
                     np.concatenate([hi * np.ones(d), -lo * np.ones(d)]))


def random_polytope(seed: int, d: int = 3, m: int = 12) -> tuple[HPolytope, np.ndarray]:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((m, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    A = np.vstack([A, np.eye(d), -np.eye(d)])
    c = rng.standard_normal(d)
    b = A @ c + rng.uniform(0.3, 2.0, A.shape[0])
    return HPolytope(A, b), c


# ---- construction and bad input ---------------------------------------------------


def test_attributes_are_read_only_copies() -> None:
    A = np.vstack([np.eye(2), -np.eye(2)])
    b = np.ones(4)
    P = HPolytope(A, b)
    A[0, 0] = 5.0
    assert P.A[0, 0] == 1.0
    with pytest.raises(ValueError):
        P.A[0, 0] = 3.0
    assert P.Aeq.shape == (0, 2) and P.beq.shape == (0,)
    assert P.ambient_dim == 2


@pytest.mark.parametrize(
    "args",
    [
        (np.array([[np.nan, 0.0]]), [1.0]),
        (np.array([[1.0, 0.0]]), [np.inf]),
        (np.array([1.0, 0.0]), [1.0]),  # A 1-D
        (np.array([[1.0, 0.0]]), [1.0, 2.0]),  # b too long
        (np.array([[1.0, 0.0]]), [[1.0]]),  # b 2-D
        (np.zeros((1, 0)), [1.0]),  # no ambient dimension
        (np.zeros((0, 2)), [1.0]),  # b for no row
        ("abc", [1.0]),
    ],
)
def test_bad_inequalities_raise(args: tuple[object, object]) -> None:
    with pytest.raises(InvalidInputError):
        HPolytope(*args)  # type: ignore[arg-type]


def test_bad_equalities_raise() -> None:
    A, b = np.eye(2), np.ones(2)
    with pytest.raises(InvalidInputError):
        HPolytope(A, b, Aeq=np.ones((1, 2)))
    with pytest.raises(InvalidInputError):
        HPolytope(A, b, beq=np.ones(1))
    with pytest.raises(InvalidInputError):
        HPolytope(A, b, np.ones((1, 3)), np.ones(1))  # wrong ambient dimension
    with pytest.raises(InvalidInputError):
        HPolytope(A, b, np.ones((1, 2)), np.ones(2))  # beq length
    with pytest.raises(InvalidInputError):
        HPolytope(A, b, np.ones((1, 2)), [np.nan])


def test_bad_arguments_to_methods_raise() -> None:
    P = box(3)
    with pytest.raises(InvalidInputError):
        P.contains_points(np.ones((4, 2)))
    with pytest.raises(InvalidInputError):
        P.contains_points([np.nan, 0, 0])
    with pytest.raises(InvalidInputError):
        P.support(np.ones((2, 4)))
    with pytest.raises(InvalidInputError):
        P.linear_map(np.ones((2, 2)))
    with pytest.raises(InvalidInputError):
        P.preimage(np.ones((2, 2)))
    with pytest.raises(InvalidInputError):
        P & box(2)
    with pytest.raises(InvalidInputError):
        P.contains_points(np.zeros(3), tol=-1.0)
    with pytest.raises(InvalidInputError):
        P.project([0, 5])


# ---- predicates --------------------------------------------------------------------


def test_contains_points_matches_brute_force() -> None:
    P, _ = random_polytope(3)
    rng = np.random.default_rng(0)
    X = rng.uniform(-4, 4, (500, 3))
    got = P.contains_points(X)
    want = np.all(X @ P.A.T <= P.b, axis=1)
    # only points within 1e-9 of the boundary may differ
    slack = np.min(P.b - X @ P.A.T, axis=1)
    assert np.all((got == want) | (np.abs(slack) < 1e-8))
    assert got.shape == (500,) and got.dtype == bool
    assert P.contains_points(X[0]) in (True, False)
    assert isinstance(P.contains_points(X[0]), bool)


def test_contains_is_scale_invariant() -> None:
    """The same set in different units gives the same answer for the same points."""
    P = box(2, 0.0, 1.0)
    X = np.array([[1.0 + 5e-10, 0.5], [1.0 + 1e-6, 0.5], [0.5, 0.5]])
    for s in (1e-3, 1.0, 1e3):
        Ps = HPolytope(P.A, P.b * s)
        np.testing.assert_array_equal(Ps.contains_points(X * s), [True, False, True])


def test_empty_nonempty_bounded_dim() -> None:
    assert not box(3).is_empty() and box(3).is_bounded() and box(3).dim() == 3
    E = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0])
    assert E.is_empty() and E.is_bounded() and E.dim() == -1
    assert not E.contains_points(np.zeros((3, 2))).any()
    H = HPolytope([[1.0, 1.0]], [1.0])
    assert not H.is_empty() and not H.is_bounded() and H.dim() == 2
    flat = HPolytope(np.vstack([np.eye(3), -np.eye(3)]), [1, 1, 0, 1, 1, 0])  # z = 0 hidden
    assert flat.dim() == 2
    point = HPolytope(np.vstack([np.eye(2), -np.eye(2)]), np.zeros(4))
    assert point.dim() == 0 and point.is_bounded()
    seg = HPolytope(np.array([[1.0, 0], [-1.0, 0]]), [1.0, 1.0], np.array([[0.0, 1]]), [2.0])
    assert seg.dim() == 1 and seg.is_bounded()
    line = HPolytope(np.zeros((0, 2)), np.zeros(0), np.array([[1.0, 1.0]]), [0.0])
    assert line.dim() == 1 and not line.is_bounded()


# ---- support -----------------------------------------------------------------------


def test_support_closed_form_box_and_unbounded() -> None:
    rng = np.random.default_rng(5)
    D = rng.standard_normal((40, 4))
    np.testing.assert_allclose(box(4).support(D), np.abs(D).sum(axis=1), rtol=1e-7)
    assert isinstance(box(4).support(D[0]), float)
    H = HPolytope([[1.0, 0.0]], [2.0])
    vals = H.support(np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]))
    assert vals[0] == pytest.approx(2.0, rel=1e-7)
    assert np.isinf(vals[1]) and np.isinf(vals[2])
    with pytest.raises(InvalidInputError):
        HPolytope([[1.0], [-1.0]], [0.0, -1.0]).support([1.0])


def test_support_uses_vertices_when_cached() -> None:
    P, _ = random_polytope(4)
    D = np.random.default_rng(1).standard_normal((30, 3))
    lp = P.support(D)
    P.to_v()
    np.testing.assert_allclose(P.support(D), lp, rtol=1e-7)
    np.testing.assert_allclose(P.support(D), (D @ P.vertices.T).max(axis=1), rtol=1e-14)


# ---- conversions -------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_to_v_matches_scipy(seed: int) -> None:
    P, c = random_polytope(seed)
    hs = HalfspaceIntersection(np.hstack([P.A, -P.b[:, None]]), c)
    ref = hs.intersections[ConvexHull(hs.intersections).vertices]
    V = P.vertices
    assert V.shape == ref.shape
    dist = np.linalg.norm(V[:, None] - ref[None], axis=2)
    assert dist.min(axis=1).max() < 1e-7


def test_to_v_empty_and_unbounded() -> None:
    E = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0])
    V = E.to_v()
    assert isinstance(V, VPolytope) and V.vertices.shape == (0, 2) and V.is_empty()
    assert E.vertices.shape == (0, 2)
    Q = HPolytope([[-1.0, 0.0], [0.0, -1.0]], [0.0, 0.0])  # quadrant
    Vq = Q.to_v()
    assert Vq.rays.shape == (2, 2) and Vq.lines.shape == (0, 2)
    with pytest.raises(UnboundedError):
        _ = Q.vertices
    S = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [1.0, 1.0])  # slab
    Vs = S.to_v()
    assert Vs.lines.shape == (1, 2) and abs(Vs.lines[0, 0]) < 1e-12
    assert S.to_h() is S


def test_round_trip_v_h_cached() -> None:
    P = box(3)
    V = P.to_v()
    assert P.to_v() is V and V.to_h() is P


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 100_000), st.integers(2, 4))
def test_h_to_v_to_h_describes_the_same_set(seed: int, d: int) -> None:
    P, c = random_polytope(seed, d, 3 * d)
    Q = VPolytope(P.to_v().vertices).to_h()
    rng = np.random.default_rng(seed)
    X = c + rng.uniform(-3, 3, (300, d))
    slack = np.min(P.b - X @ P.A.T, axis=1)
    far = np.abs(slack) > 1e-7
    np.testing.assert_array_equal(P.contains_points(X)[far], Q.contains_points(X)[far])
    D = rng.standard_normal((10, d))
    np.testing.assert_allclose(Q.support(D), P.support(D), rtol=1e-6, atol=1e-9)


# ---- maps ------------------------------------------------------------------------


def test_rank_deficient_image_of_box_is_flat() -> None:
    """Peer trap: the image of [-1,1]^4 under a rank-2 3x4 map must not contain (100,-100,0)."""
    rng = np.random.default_rng(11)
    M = rng.standard_normal((3, 2)) @ rng.standard_normal((2, 4))
    img = box(4).linear_map(M)
    assert isinstance(img, HPolytope)
    assert img.Aeq.shape[0] == 1
    assert img.dim() == 2
    assert not img.contains_points([100.0, -100.0, 0.0])
    # any normal of range(M) along which (100,-100,0) is off: also the exact sum direction
    corners = np.array(list(itertools.product([-1.0, 1.0], repeat=4)))
    assert img.contains_points(corners @ M.T).all()
    U = rng.uniform(-1, 1, (200, 4))
    assert img.contains_points(U @ M.T).all()
    # a point of range(M) outside the image
    far = 10 * np.abs(M).sum() * M[:, 0] / np.linalg.norm(M[:, 0])
    assert not img.contains_points(far)


def test_image_for_named_matrix_of_rank_two() -> None:
    M = np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]])
    img = box(4).linear_map(M)
    assert not img.contains_points([100.0, -100.0, 0.0])
    assert img.contains_points([2.0, -2.0, 0.0])
    assert not img.contains_points([2.0, -2.0, 0.1])


def test_linear_map_of_unbounded_and_empty() -> None:
    Q = HPolytope([[-1.0, 0.0], [0.0, -1.0]], [0.0, 0.0])  # quadrant
    img = Q.linear_map(np.array([[1.0, 1.0]]))  # x + y: the half-line [0, inf)
    assert img.contains_points(np.array([[0.0], [1e6]])).all()
    assert not img.contains_points([-1e-3])
    E = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0])
    assert E.linear_map(np.ones((3, 2))).is_empty()
    assert E.linear_map(np.ones((3, 2))).ambient_dim == 3


def test_preimage_rank_deficient_is_unbounded() -> None:
    M = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # R^3 -> R^2, kernel (1,-1,0)
    P = box(2).preimage(M)
    assert P.ambient_dim == 3 and not P.is_bounded() and not P.is_empty()
    X = np.array([[1e6, -1e6, 0.5], [0.5, 0.5, 1.0], [0.6, 0.6, 0.0]])
    np.testing.assert_array_equal(P.contains_points(X), [True, True, False])
    V = P.to_v()
    assert V.lines.shape == (1, 3)
    np.testing.assert_allclose(np.abs(V.lines[0]), np.array([1, 1, 0]) / np.sqrt(2), atol=1e-9)


def test_project_of_simplex() -> None:
    S = HPolytope(np.vstack([-np.eye(3), np.ones((1, 3))]), [0, 0, 0, 1.0])
    T = S.project([0, 2])
    X = np.array([[0.5, 0.5], [0.6, 0.6], [0.0, 1.0]])
    np.testing.assert_array_equal(T.contains_points(X), [True, False, True])


def test_intersection_is_conjunction() -> None:
    P, Q = box(2), HPolytope([[1.0, 1.0]], [0.0], np.array([[1.0, -1.0]]), [0.0])
    R = P & Q
    X = np.random.default_rng(2).uniform(-2, 2, (200, 2))
    X[:50, 1] = X[:50, 0]
    np.testing.assert_array_equal(R.contains_points(X), P.contains_points(X) & Q.contains_points(X))
    assert R.dim() == 1


# ---- minimal, centre, normalised --------------------------------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_minimal_matches_scipy_facet_count(seed: int) -> None:
    rng = np.random.default_rng(seed)
    P0, c = random_polytope(seed, 3, 30)
    # add duplicates and far-away redundant rows
    A = np.vstack([P0.A, P0.A[:5] * 3.0, rng.standard_normal((5, 3))])
    b = np.concatenate([P0.b, P0.b[:5] * 3.0, 100 + rng.uniform(size=5)])
    P = HPolytope(A, b)
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), c)
    hull = ConvexHull(hs.intersections)
    n_facets = len({tuple(np.round(e, 6)) for e in hull.equations})
    m = P.minimal()
    assert m.A.shape[0] == n_facets and m.Aeq.shape[0] == 0
    X = c + rng.uniform(-3, 3, (300, 3))
    np.testing.assert_array_equal(m.contains_points(X), P.contains_points(X))
    assert P.minimal() is m


def test_minimal_moves_implicit_equalities() -> None:
    A = np.vstack([np.eye(3), -np.eye(3), [[1.0, 1.0, 1.0]], [[-1.0, -1.0, -1.0]]])
    b = np.array([1, 1, 1, 1, 1, 1, 0.0, 0.0])
    m = HPolytope(A, b).minimal()
    assert m.Aeq.shape == (1, 3)
    np.testing.assert_allclose(np.abs(m.Aeq[0]), np.ones(3) / np.sqrt(3), atol=1e-9)
    assert m.A.shape[0] == 6  # the hexagon
    np.testing.assert_allclose(m.A @ m.Aeq[0], 0.0, atol=1e-12)
    assert HPolytope(A, b).dim() == 2
    E = HPolytope([[1.0], [-1.0]], [0.0, -1.0]).minimal()
    assert E.is_empty()


def test_chebyshev_center() -> None:
    c, r = box(3, 0.0, 2.0).chebyshev_center()
    np.testing.assert_allclose(c, [1, 1, 1], atol=1e-7)
    assert r == pytest.approx(1.0, rel=1e-7)
    # a flat square (z = 0 given as two inequalities): radius relative to the plane
    flat = HPolytope(np.vstack([np.eye(3), -np.eye(3)]), [1, 1, 0, 1, 1, 0])
    c, r = flat.chebyshev_center()
    assert r == pytest.approx(1.0, rel=1e-6)
    assert abs(c[2]) < 1e-9
    c, r = HPolytope([[1.0, 0.0]], [1.0]).chebyshev_center()
    assert r == np.inf and c[0] <= 1.0
    with pytest.raises(InvalidInputError):
        HPolytope([[1.0], [-1.0]], [0.0, -1.0]).chebyshev_center()


def test_normalized_same_set_unit_rows() -> None:
    A = np.array([[2.0, 0.0], [0.0, 3.0], [-1.0, -1.0], [0.0, 0.0]])
    b = np.array([2.0, 3.0, 1.0, 5.0])
    P = HPolytope(A, b)
    N = P.normalized()
    np.testing.assert_allclose(np.linalg.norm(N.A, axis=1), 1.0)
    assert N.A.shape[0] == 3  # the zero row 0 <= 5 is dropped
    X = np.random.default_rng(0).uniform(-3, 3, (200, 2))
    np.testing.assert_array_equal(N.contains_points(X), P.contains_points(X))
    bad = HPolytope(np.zeros((1, 2)), [-1.0]).normalized()
    assert bad.is_empty()


def test_tension_scale_linear_map_keeps_all_facets() -> None:
    """Units trap: [0, 1000]^8 through a random 6x8 map keeps every facet (as [0, 1]^8)."""
    rng = np.random.default_rng(3)
    W = rng.standard_normal((6, 8))
    small = box(8, 0.0, 1.0).linear_map(W)
    big = box(8, 0.0, 1000.0).linear_map(W)
    assert small.A.shape[0] == big.A.shape[0] == 112
    D = rng.standard_normal((20, 6))
    np.testing.assert_allclose(big.support(D), 1000 * small.support(D), rtol=1e-6)


def test_point_and_tiny_sets() -> None:
    pt = HPolytope(np.vstack([np.eye(2), -np.eye(2)]), [1.0, 2.0, -1.0, -2.0])
    c, r = pt.chebyshev_center()
    np.testing.assert_allclose(c, [1.0, 2.0], atol=1e-9)
    assert r == 0.0 and pt.dim() == 0
    np.testing.assert_allclose(pt.vertices, [[1.0, 2.0]], atol=1e-9)
    tiny = box(3, 0.0, 1e-9)
    assert tiny.dim() == 3 and tiny.minimal().A.shape[0] == 6
    assert tiny.chebyshev_center()[1] == pytest.approx(0.5e-9, rel=1e-6)
    assert tiny.vertices.shape == (8, 3)
    assert tiny.contains_points([0.5e-9] * 3) and not tiny.contains_points([1.1e-9, 0, 0])


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 100_000), st.integers(2, 4), st.integers(1, 3))
def test_rank_deficient_maps_give_flat_images(seed: int, n: int, p: int) -> None:
    """Image under M (p x n) of rank r < p: dimension r, equalities, nothing off range(M)."""
    rng = np.random.default_rng(seed)
    p = p + 1  # at least 2 rows, so that rank r <= p - 1 leaves room
    r = int(rng.integers(1, min(p, n + 1)))
    if r >= p:
        r = p - 1
    M = rng.standard_normal((p, r)) @ rng.standard_normal((r, n)) * rng.uniform(0.1, 10)
    P, _ = random_polytope(seed, n, 2 * n)
    img = P.linear_map(M)
    assert img.dim() == r
    assert img.Aeq.shape[0] >= p - r
    inside = P.vertices @ M.T
    lam = rng.dirichlet(np.ones(inside.shape[0]), 50)
    assert img.contains_points(lam @ inside).all()
    # a normal of range(M) moves every point off the image
    U = np.linalg.svd(M)[0]
    off = lam[:5] @ inside + 1e-3 * np.abs(inside).max() * U[:, -1]
    assert not img.contains_points(off).any()
    D = rng.standard_normal((8, p))
    np.testing.assert_allclose(img.support(D), (D @ inside.T).max(axis=1),
                               rtol=1e-6, atol=1e-7 * np.abs(inside).max())


# ---- far from the origin: scales are the set's own size, not max |b| ---------------------


def far_box(centre: float, half: float, d: int = 3) -> HPolytope:
    return box(d, centre - half, centre + half)


def test_far_gap_is_empty() -> None:
    """x <= 1e6 and x >= 1e6 + 1e-3: empty (the gap is 1e4 ulps wide).  At unit size the
    capped Chebyshev LP saw a relative infeasibility of 1e-9 and called it feasible; to_v
    then failed with NumericalError instead of returning the empty set."""
    P = HPolytope([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]],
                  [1e6, -(1e6 + 1e-3), 1.0, 1.0])
    assert P.is_empty()
    assert P.dim() == -1
    assert P.to_v().vertices.shape == (0, 2)
    # the same gap near the origin, for comparison
    assert HPolytope([[1.0], [-1.0]], [0.0, -1e-3]).is_empty()


@pytest.mark.parametrize("centre", [0.0, 1e6])
@pytest.mark.parametrize("half", [1e-6, 1.0, 1e6])
def test_far_box_dim_minimal_chebyshev_support(centre: float, half: float) -> None:
    """Oracle: the closed forms of a box.  A box of half-width 1e-6 centred at 1e6 was
    reported as a point (dim 0, radius 0, minimal() without inequalities): the
    implicit-equality test used a slack threshold relative to max |b| = 1e6."""
    P = far_box(centre, half)
    hi, lo = P.b[0], -P.b[3]  # the bounds as stored (centre ± half, rounded)
    assert P.dim() == 3
    M = P.minimal()
    assert M.A.shape == (6, 3) and M.Aeq.shape == (0, 3)
    x, r = P.chebyshev_center()
    assert r == pytest.approx((hi - lo) / 2, rel=1e-6)
    np.testing.assert_allclose(x, (hi + lo) / 2, rtol=0, atol=1e-6 * half)
    D = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 1.0], [-1.0, 2.0, 0.5]])
    want = np.where(D > 0, D * hi, D * lo).sum(axis=1)
    got = far_box(centre, half).support(D)  # fresh: by LP, not from cached vertices
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8 * half + 1e-15 * abs(centre))


def test_far_cut_row_is_not_redundant() -> None:
    """A row cutting 1e-6 off a unit box at 1e6 is kept by minimal() and decides
    membership (oracle: the rows evaluated exactly on points 1e-7 from the cut)."""
    c = 1e6
    A = np.vstack([np.eye(3), -np.eye(3), [[1.0, 0.0, 0.0]]])
    b = np.concatenate([np.full(3, c + 1.0), -np.full(3, c - 1.0), [c + 1.0 - 1e-6]])
    P = HPolytope(A, b)
    M = P.minimal()
    assert M.A.shape == (6, 3)
    X = np.array([[c + 1.0 - 1e-6 + 1e-7, c, c], [c + 1.0 - 1e-6 - 1e-7, c, c]])
    want = (X @ A.T <= b).all(axis=1)
    assert want.tolist() == [False, True]
    assert P.contains_points(X).tolist() == want.tolist()
    assert M.contains_points(X).tolist() == want.tolist()
    assert P.to_v().contains_points(X).tolist() == want.tolist()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), centre=st.sampled_from([1e3, 1e6]),
       unit=st.sampled_from([1e-6, 1.0, 1e6]))
def test_translation_and_units_do_not_change_answers(seed: int, centre: float, unit: float) -> None:
    """The same polytope scaled by ``unit`` and moved by ``centre·unit`` gives the same
    facet count, dimension and membership verdicts (oracle: scipy's
    HalfspaceIntersection vertex count and the exact rows at the origin)."""
    P0, c = random_polytope(seed)
    hs = HalfspaceIntersection(np.hstack([P0.A, -P0.b[:, None]]), c)
    nv = ConvexHull(hs.intersections).vertices.size
    shift = np.full(3, centre)
    P = HPolytope(P0.A, unit * (P0.b + P0.A @ shift))
    assert P.dim() == 3
    assert P.minimal().A.shape[0] == P0.minimal().A.shape[0]
    assert P.to_v().vertices.shape[0] == nv
    rng = np.random.default_rng(seed)
    X0 = c + rng.normal(size=(200, 3))
    slack = (P0.A @ X0.T - P0.b[:, None]).max(axis=0)
    clear = np.abs(slack) > 1e-5  # far enough from the boundary to have one answer
    got = P.contains_points(unit * (X0 + shift))
    assert got[clear].tolist() == (slack <= 0)[clear].tolist()
