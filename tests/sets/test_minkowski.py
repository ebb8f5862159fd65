"""Tests of the Minkowski sum ``S + T`` (``polycdpr.sets.minkowski``).

Oracles: the defining identity of support functions ``h_{S+T} = h_S + h_T``
evaluated by brute force over vertex lists, and scipy's ConvexHull of all
pairwise vertex sums.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from polycdpr.errors import InvalidInputError
from polycdpr.sets import Box, HPolytope, VPolytope, Zonotope
from polycdpr.sets.minkowski import minkowski_sum

RNG = np.random.default_rng(11)
DIRS = RNG.normal(size=(60, 3))


def sign_vertices(c: np.ndarray, G: np.ndarray) -> np.ndarray:
    S = np.array(list(itertools.product((-1.0, 1.0), repeat=G.shape[1])))
    return c + S @ G.T


def hull_vertices(points: np.ndarray) -> np.ndarray:
    return points[ConvexHull(points).vertices]


def same_rows(X: np.ndarray, Y: np.ndarray, tol: float = 1e-7) -> bool:
    if X.shape != Y.shape:
        return False
    D = np.abs(X[:, None, :] - Y[None, :, :]).max(axis=2)
    return bool(np.all(D.min(axis=1) < tol) and np.all(D.min(axis=0) < tol))


def test_box_plus_box_is_a_box() -> None:
    S = Box([0.0, -1.0], [1.0, 2.0])
    T = Box([-2.0, 0.5], [0.0, 0.5])  # degenerate in y
    U = S + T
    assert type(U) is Box
    np.testing.assert_allclose(U.lo, [-2.0, -0.5])
    np.testing.assert_allclose(U.hi, [1.0, 2.5])


def test_zonotope_plus_zonotope_concatenates_generators() -> None:
    Z1 = Zonotope([1.0, 0.0, 0.0], RNG.normal(size=(3, 2)))
    Z2 = Zonotope([0.0, 2.0, -1.0], RNG.normal(size=(3, 3)))
    U = Z1 + Z2
    assert isinstance(U, Zonotope)
    np.testing.assert_allclose(U.center, Z1.center + Z2.center)
    # generator order is irrelevant to the set; compare through support functions
    np.testing.assert_allclose(U.support(DIRS), Z1.support(DIRS) + Z2.support(DIRS))
    assert U.generators.shape[1] <= 5
    # zonotope + box also stays a zonotope
    B = Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    assert isinstance(Z1 + B, Zonotope) and isinstance(B + Z1, Zonotope)
    np.testing.assert_allclose((Z1 + B).support(DIRS), Z1.support(DIRS) + B.support(DIRS))


def test_v_plus_v_against_hull_of_pairwise_sums() -> None:
    P = RNG.normal(size=(7, 3))
    Q = RNG.normal(size=(5, 3))
    U = VPolytope(P) + VPolytope(Q)
    assert isinstance(U, VPolytope)
    sums = (P[:, None] + Q[None]).reshape(-1, 3)
    assert same_rows(U.vertices, hull_vertices(sums))
    want = (DIRS @ P.T).max(1) + (DIRS @ Q.T).max(1)
    np.testing.assert_allclose(U.support(DIRS), want, rtol=1e-9, atol=1e-9)


def test_h_plus_h_is_h() -> None:
    A = np.vstack([np.eye(3), -np.eye(3)])
    P = HPolytope(A, np.ones(6))  # the cube [-1, 1]^3
    Pv = sign_vertices(np.zeros(3), np.eye(3))
    Q = HPolytope(np.vstack([np.ones((1, 3)), -np.eye(3)]), np.array([1.0, 0, 0, 0]))  # simplex
    Qv = np.vstack([np.zeros(3), np.eye(3)])
    U = P + Q
    assert isinstance(U, HPolytope)
    want = (DIRS @ Pv.T).max(1) + (DIRS @ Qv.T).max(1)
    np.testing.assert_allclose(U.support(DIRS), want, rtol=1e-7, atol=1e-7)
    assert same_rows(U.vertices, hull_vertices((Pv[:, None] + Qv[None]).reshape(-1, 3)))


def test_mixed_sum_is_v() -> None:
    Z = Zonotope([0.0, 0.0, 0.0], RNG.normal(size=(3, 3)))
    V = VPolytope(RNG.normal(size=(4, 3)))
    H = Box([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]).to_h()
    for S, T in ((Z, V), (V, Z), (Z, H), (H, V)):
        U = S + T
        assert isinstance(U, VPolytope)
        np.testing.assert_allclose(U.support(DIRS), S.support(DIRS) + T.support(DIRS),
                                   rtol=1e-7, atol=1e-7)


def test_rays_and_lines_join() -> None:
    cone = VPolytope([[0.0, 0.0]], rays=[[1.0, 0.0]])
    line = VPolytope([[0.0, 1.0]], lines=[[0.0, 1.0]])
    square = VPolytope([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    U = cone + square
    assert not U.is_bounded()
    assert U.contains_points([100.0, 0.5]) and not U.contains_points([-0.5, 0.5])
    W = line + cone  # the half-plane x >= 0
    assert W.contains_points([[3.0, -50.0], [0.0, 7.0]]).all()
    assert not W.contains_points([-1e-3, 0.0])


def test_lower_dimensional_sum() -> None:
    seg1 = VPolytope([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    seg2 = VPolytope([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    U = seg1 + seg2
    assert isinstance(U, VPolytope)
    assert U.dim() == 2
    assert same_rows(U.vertices, np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]))


def test_empty_operand_gives_empty_sum() -> None:
    empty = VPolytope(np.zeros((0, 2)))
    sq = Box([0.0, 0.0], [1.0, 1.0])
    assert (empty + sq).is_empty()
    assert (sq.to_v() + empty).is_empty()
    empty_h = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0])
    assert (empty_h + sq.to_h()).is_empty()


def test_bad_input() -> None:
    with pytest.raises(InvalidInputError, match="ambient dimension"):
        Box([0.0], [1.0]) + Box([0.0, 0.0], [1.0, 1.0])
    with pytest.raises(InvalidInputError, match="ambient dimension"):
        minkowski_sum(VPolytope([[0.0]]), VPolytope([[0.0, 1.0]]))
    with pytest.raises(InvalidInputError, match="convex set"):
        minkowski_sum(VPolytope([[0.0]]), np.zeros(1))  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        VPolytope([[0.0]]) + 1.0
