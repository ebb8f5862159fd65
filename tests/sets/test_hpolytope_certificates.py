"""Emptiness and boundedness verdicts are certified: exact oracles, needles, bogus certificates.

The oracle is exact rational arithmetic on the floating-point data (read as
the rationals they are), independent of the library's code: for ``d + 1``
rows in R^d of full rank, the left null vector ``l`` of ``A`` (unique up to
scale) decides everything: the set is bounded iff ``l`` has one strict sign,
and then empty iff ``l^T b < 0`` (Farkas); with mixed signs it is unbounded
and non-empty.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from polycdpr import HPolytope
from polycdpr.errors import NumericalError
from polycdpr.sets import _lp_certificates as cert
from polycdpr.sets import _polyhedral_lp as plp
from polycdpr.sets._lp import LPResult


def _left_null(A: np.ndarray) -> list[Fraction] | None:
    """The exact left null vector of a (d + 1, d) matrix of rank d, or None."""
    m, d = A.shape
    M = [[Fraction(float(A[i, j])) for i in range(m)] for j in range(d)]
    piv: list[int] = []
    r = 0
    for c in range(m):
        p = next((i for i in range(r, d) if M[i][c] != 0), None)
        if p is None:
            continue
        M[r], M[p] = M[p], M[r]
        inv = 1 / M[r][c]
        M[r] = [v * inv for v in M[r]]
        for i in range(d):
            if i != r and M[i][c] != 0:
                f = M[i][c]
                M[i] = [a - f * b for a, b in zip(M[i], M[r], strict=True)]
        piv.append(c)
        r += 1
        if r == d:
            break
    if r < d:
        return None
    (free,) = [c for c in range(m) if c not in piv]
    lv = [Fraction(0)] * m
    lv[free] = Fraction(1)
    for i, c in enumerate(piv):
        lv[c] = -M[i][free]
    return lv


def exact_truth(A: np.ndarray, b: np.ndarray) -> tuple[bool, bool]:
    """(empty, bounded) of {A x <= b} for d + 1 rows of rank d, exactly."""
    lv = _left_null(A)
    assert lv is not None, "oracle needs full rank"
    if any(v == 0 for v in lv):
        # a zero entry: that row is a combination of the others; not used in this corpus
        raise AssertionError("degenerate case")
    if all(v > 0 for v in lv) or all(v < 0 for v in lv):
        s = 1 if lv[0] > 0 else -1
        lb = s * sum((v * Fraction(float(x)) for v, x in zip(lv, b, strict=True)), Fraction(0))
        return lb < 0, True
    return False, False


def _rotation(rng: np.random.Generator, d: int) -> np.ndarray:
    return np.linalg.qr(rng.standard_normal((d, d)))[0]


def _simplex_rows(rng: np.random.Generator, d: int, aspect: float, far: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Facets of c + M conv(0, e_1..e_d), M of condition ``aspect``, c at ``far`` sizes."""
    a = np.geomspace(1.0, 1.0 / aspect, d)
    M = _rotation(rng, d) @ np.diag(a) @ _rotation(rng, d)
    c = far * rng.choice([-1.0, 1.0], d)
    A = np.vstack([-np.eye(d), np.ones((1, d))]) @ np.linalg.inv(M)
    return A, np.concatenate([np.zeros(d), [1.0]]) + A @ c


def _verdicts(P: HPolytope) -> tuple[bool | None, bool | None]:
    """(empty, bounded); None where the method raised NumericalError (an answer withheld)."""
    try:
        empty: bool | None = P.is_empty()
    except NumericalError:
        return None, None
    try:
        bounded: bool | None = P.is_bounded()
    except NumericalError:
        bounded = None
    return empty, bounded


# ---- against the exact oracle ---------------------------------------------------------


def test_random_d_plus_one_rows_match_exact_oracle() -> None:
    """Random rows and offsets (bounded, unbounded, empty mixed; well and badly
    conditioned, near and far): every verdict given agrees with exact arithmetic,
    and the well-conditioned ones are all given."""
    rng = np.random.default_rng(7)
    kinds: dict[tuple[bool, bool], int] = {}
    withheld = 0
    for i in range(60):
        d = 2 + i % 3
        A = rng.standard_normal((d + 1, d))
        if i % 4 == 3:
            A[-1] = -A[:-1].sum(axis=0) * rng.uniform(0.5, 2.0)  # positively spanning
        b = rng.standard_normal(d + 1) + (A @ rng.standard_normal(d)) * (1e6 if i % 5 == 0 else 1)
        truth = exact_truth(A, b)
        empty, bounded = _verdicts(HPolytope(A, b))
        if np.linalg.cond(A) < 1e6:
            assert empty is not None and bounded is not None
        if empty is None:
            withheld += 1
            continue
        assert empty == truth[0], f"case {i}: empty {empty}, exactly {truth[0]}"
        if bounded is not None:
            assert bounded == (truth[1] or truth[0]), f"case {i}: bounded {bounded}"
        kinds[truth] = kinds.get(truth, 0) + 1
    # the corpus exercises all three kinds of answer
    assert set(kinds) == {(True, True), (False, True), (False, False)}, kinds
    assert withheld <= 6


def _within_rounding_of_a_line(A: np.ndarray) -> bool:
    s = np.linalg.svd(A / np.linalg.norm(A, axis=1)[:, None], compute_uv=False)
    return bool(s[-1] <= 1e-13 * s[0])


@pytest.mark.parametrize("aspect", [1e6, 1e10, 1e13, 1e15])
@pytest.mark.parametrize("far", [0.0, 1e3])
def test_bounded_needle_is_never_reported_unbounded_or_empty(aspect: float, far: float) -> None:
    """Needles from their facets, judged against exact arithmetic on the rounded data
    (up to aspect 1e13 exactly non-empty and bounded; beyond, the rounding of the facets
    may even have opened or emptied them): never a verdict the exact oracle refutes,
    except that data within rounding of a line (unit normals of relative sigma_min
    below 1e-13) may be called unbounded, a ray within the rounding of the data."""
    rng = np.random.default_rng(int(np.log10(aspect)) + int(far))
    for d in (2, 3):
        A, b = _simplex_rows(rng, d, aspect, far)
        truth = exact_truth(A, b)
        if aspect <= 1e13:
            assert truth == (False, True)
        empty, bounded = _verdicts(HPolytope(A, b))
        assert empty in (None, truth[0])
        if bounded is not None and bounded != (truth[1] or truth[0]):
            assert not bounded and _within_rounding_of_a_line(A), f"aspect {aspect:g}"
        if aspect <= 1e10:
            # resolvable: answered, not withheld
            assert (empty, bounded) == truth


def test_far_tiny_gap_is_empty_with_a_verified_certificate() -> None:
    """Two opposite half-spaces 1e-4 apart at 1e6 along a rotated normal (1e-10 of their
    distance from the origin), closed by a unit box around the gap: empty, exactly
    (y = (1, 1) on the two rows is a Farkas vector in rational arithmetic since the
    rows are exact negatives).  An LP at the scale of the offsets (1e6) cannot see the
    gap; the certificate is what decides."""
    rng = np.random.default_rng(3)
    a = rng.standard_normal(3)
    a /= np.linalg.norm(a)
    beta, gap = 1e6, 1e-4
    A = np.vstack([a, -a, np.eye(3), -np.eye(3)])
    box = np.concatenate([beta * a + 1.0, -(beta * a - 1.0)])
    b = np.concatenate([[beta, -(beta + gap)], box])
    # oracle: the exact combination of the two rows
    assert Fraction(beta) - Fraction(beta + gap) < 0
    P = HPolytope(A, b)
    assert P.is_empty() and P.is_bounded() and P.dim() == -1
    assert cert.farkas(A, b, np.zeros((0, 3)), np.zeros(0), np.r_[1.0, 1.0, np.zeros(6)],
                       np.zeros(0))
    # the same slab open (the gap reversed): a point, not a certificate
    Q = HPolytope(A, np.concatenate([[beta + gap, -beta], box]))
    assert not Q.is_empty()
    assert not cert.farkas(Q.A, Q.b, np.zeros((0, 3)), np.zeros(0),
                           np.r_[1.0, 1.0, np.zeros(6)], np.zeros(0))


def test_inconsistent_equalities_are_empty() -> None:
    P = HPolytope(np.zeros((0, 2)), np.zeros(0), [[1.0, 1.0], [2.0, 2.0]], [1.0, 2.0 + 1e-9])
    assert P.is_empty()
    Q = HPolytope(np.zeros((0, 2)), np.zeros(0), [[1.0, 1.0], [2.0, 2.0]], [1.0, 2.0])
    assert not Q.is_empty() and not Q.is_bounded()


@pytest.mark.parametrize("angle", [1e-6, 1e-12, 1e-15])
def test_thin_wedge_is_unbounded(angle: float) -> None:
    """Two half-planes through the apex with an opening angle down to 1e-15, rotated and
    moved to 1e6: unbounded (two rows in R^2 never make a pointed cone {0}: exactly)."""
    rng = np.random.default_rng(11)
    R = _rotation(rng, 2)
    A = np.array([[-angle, 1.0], [-angle, -1.0]]) @ R.T
    apex = np.array([1e6, -1e6])
    P = HPolytope(A, A @ apex)
    assert not P.is_empty()
    assert not P.is_bounded()
    # closed by a cap the wedge is a needle: bounded by the exact oracle, never unbounded
    cap = (np.array([1.0, 0.0]) @ R.T)[None, :]
    Ac = np.vstack([A, cap])
    bc = np.array([0.0, 0.0, 1.0])
    truth = exact_truth(Ac, bc)
    empty, bounded = _verdicts(HPolytope(Ac, bc))
    assert empty in (None, truth[0]) and bounded in (None, truth[1])


def test_line_and_slab_rays_are_exact() -> None:
    rng = np.random.default_rng(5)
    a = rng.standard_normal(3)
    slab = HPolytope(np.vstack([a, -a]), [1.0, 1.0])
    assert not slab.is_bounded()
    eq_line = HPolytope(np.vstack([np.eye(3)[:1], -np.eye(3)[:1]]), [1.0, 1.0],
                        rng.standard_normal((1, 3)), [0.5])
    assert not eq_line.is_bounded()


# ---- the checks can fail: bogus certificates give NumericalError, never a verdict -----


def _infeasible(n: int, m: int, p: int) -> LPResult:
    """A bogus "infeasible" with a certificate that certifies nothing."""
    return LPResult("infeasible", np.zeros(n + 1), -np.inf, np.ones(m + 2), np.ones(p))


def test_bogus_infeasibility_certificate_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    """A half-plane (no vertex, so no exact vertex either) whose LPs all lie "infeasible":
    the certificate fails its check, no solver offers a point, and the answer is
    withheld: NumericalError, not True."""
    A, b = np.array([[1.0, 2.0]]), np.array([3.0])
    monkeypatch.setattr(plp, "chebyshev_ball", lambda A_, *a, **k: _infeasible(2, 1, 0))
    monkeypatch.setattr(plp, "simplex_point", lambda *a: None)
    monkeypatch.setattr(plp, "simplex_solve", lambda *a, **k: np.array([1.0]))
    with pytest.raises(NumericalError, match="emptiness undecided"):
        HPolytope(A, b).is_empty()
    # on a box the check fails too, and the exact vertex then shows the set non-empty
    box = HPolytope(np.vstack([np.eye(2), -np.eye(2)]), np.ones(4))
    monkeypatch.setattr(plp, "chebyshev_ball", lambda A_, *a, **k: _infeasible(2, 4, 0))
    monkeypatch.setattr(plp, "simplex_solve", lambda *a, **k: np.ones(4))
    assert not box.is_empty()


def test_bogus_point_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    """An "optimal" Chebyshev centre far outside the set is not a point of it."""
    def outside(A_: np.ndarray, b_: np.ndarray, *a: object, **k: object) -> LPResult:
        return LPResult("optimal", np.array([50.0, 0.0, 0.0]), 0.0, np.zeros(5), np.zeros(0))

    monkeypatch.setattr(plp, "chebyshev_ball", outside)
    monkeypatch.setattr(plp, "simplex_point", lambda *a: None)
    # a box around (10, 10): neither the LP's point nor the origin is in it
    A = np.vstack([np.eye(2), -np.eye(2)])
    with pytest.raises(NumericalError, match="non-emptiness unverified"):
        HPolytope(A, [11.0, 11.0, -9.0, -9.0]).is_empty()


def test_bogus_boundedness_certificates_raise(monkeypatch: pytest.MonkeyPatch) -> None:
    """A half-strip (unbounded) whose Stiemke LPs return a bogus l and whose ray search
    finds nothing: NumericalError, not True.  A box whose ray search returns a bogus
    ray and whose Stiemke LPs fail: NumericalError, not False."""
    strip = HPolytope(np.array([[0.0, 1.0], [0.0, -1.0], [-1.0, 0.0]]), [1.0, 1.0, 0.0])
    assert not strip.is_empty()
    monkeypatch.setattr(plp, "linprog", lambda *a, **k: LPResult(
        "optimal", np.ones(3), 0.0, np.zeros(3), np.zeros(2)))
    monkeypatch.setattr(plp, "_ray_candidates", lambda *a: iter([]))
    monkeypatch.setattr(plp, "simplex_solve", lambda *a, **k: np.ones(3))
    with pytest.raises(NumericalError, match="boundedness undecided"):
        strip.is_bounded()
    # a box: l = 1 off a basis proves it bounded, so the LPs must fail and the exact
    # fallback be blinded for the bogus ray to reach the check
    box = HPolytope(np.vstack([np.eye(2), -np.eye(2)]), np.ones(4))
    assert not box.is_empty()
    monkeypatch.setattr(plp, "linprog", lambda *a, **k: LPResult(
        "infeasible", np.zeros(4), np.inf, np.zeros(4), np.zeros(2)))
    monkeypatch.setattr(plp, "_ray_candidates", lambda *a: iter([np.array([1.0, 1e-9])]))
    monkeypatch.setattr(plp, "simplex_solve", lambda *a, **k: None)
    real = cert.stiemke
    monkeypatch.setattr(cert, "stiemke", lambda A_, E_, lam=None, u=None: (
        False if lam is None else real(A_, E_, lam, u)))
    with pytest.raises(NumericalError, match="boundedness undecided"):
        box.is_bounded()


def test_certificate_checks_refuse_what_is_not_exact() -> None:
    A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    E0, e0 = np.zeros((0, 2)), np.zeros(0)
    # a box: bounded, no ray; a slightly perturbed ray is not exact and is refused
    assert cert.stiemke(A, E0, np.ones(4))
    assert not cert.recession_ray(A, E0, np.array([1.0, 1e-9]))
    # a needle's rows are exactly bounded (l = 1 off a basis is the exact test)
    An, _ = _simplex_rows(np.random.default_rng(0), 3, 1e15, 0.0)
    assert exact_truth(An, np.ones(4))[1] == cert.stiemke(An, np.zeros((0, 3)))
    # the unit box is non-empty: a Farkas vector for it cannot verify
    assert not cert.farkas(A, np.ones(4), E0, e0, np.ones(4), e0)
    v = cert.exact_vertex(A, np.ones(4), E0, e0, np.arange(4))
    assert v is not None and np.all(A @ v <= 1.0)
    assert cert.gamma(10) == pytest.approx(10 * 2.0**-53, rel=1e-12)


def test_farkas_correction_recovers_a_proof_the_solver_blurred() -> None:
    """x <= 1e6, x >= 1e6 + 1e-3: the solver's y = (1, 1 - 1e-8) gives b^T y = +9e-3 in
    floating point (its residual outweighs the gap); corrected exactly it is (1, 1)
    and proves emptiness.  The reversed gap (a non-empty slab) never verifies."""
    A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    b = np.array([1e6, -(1e6 + 1e-3), 1.0, 1.0])
    y = np.array([1.0, 1.0 - 1e-8, 1e-9, 1e-9])
    E0, e0 = np.zeros((0, 2)), np.zeros(0)
    assert float(b @ y) > 0.0
    assert cert.farkas(A, b, E0, e0, y, e0)
    assert not cert.farkas(A, np.array([1e6 + 1e-3, -1e6, 1.0, 1.0]), E0, e0, y, e0)


def test_exact_dots_are_exact_over_wide_exponents() -> None:
    rng = np.random.default_rng(2)
    M = rng.standard_normal((5, 4)) * 10.0 ** rng.integers(-300, 300, (5, 4))
    M[0, 1] = 0.0
    M[1, 2] = 5e-324  # subnormal
    w = [Fraction(1, 3), Fraction(float(rng.standard_normal())), Fraction(-7, 2**60), Fraction(0)]
    want = [sum((Fraction(float(a)) * x for a, x in zip(row, w, strict=True)), Fraction(0))
            for row in M]
    assert cert._exact_dots(M, w) == want


@pytest.mark.parametrize("far", [0.0, 1e6])
@pytest.mark.parametrize("gap", [1e-3, 1e-7, 1e-9, 1e-12, 0.0, -1e-12])
def test_gaps_around_the_tolerance_are_consistent(gap: float, far: float) -> None:
    """x <= far, x >= far + gap, |y| <= 1.  A gap of 1e-3 is empty (exactly, with the
    certificate); gaps far below the LP tolerance (1e-9 and less of the set's size) are
    within tolerance a segment: non-empty, of dimension 1, with 2 vertices.  In between
    any verified answer or NumericalError, never the user-error InvalidInputError that
    an LP's "infeasible" on a set with a verified point used to raise."""
    A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    b = np.array([far, -(far + gap), 1.0, 1.0])
    P = HPolytope(A, b)
    exactly_empty = Fraction(far) - Fraction(far + gap) < 0
    try:
        empty = P.is_empty()
        shape = P.to_v().vertices.shape
        dim = P.dim()
    except NumericalError:
        assert 1e-9 < gap < 1e-3
        return
    if gap >= 1e-3:
        assert empty and exactly_empty and shape == (0, 2) and dim == -1
    elif gap <= 1e-9:
        assert not empty and dim == 1 and shape == (2, 2)
    else:
        assert empty == (dim == -1)


def test_the_preimage_of_a_set_missed_by_a_rank_one_map_is_empty() -> None:
    # {t : C J t <= d} with J of rank 1 whose range misses the polytope {C l <= d}: its
    # rows are parallel only to rounding, so the exact set of the floating-point data
    # may keep points ~1e16 away (no exact Farkas vector, no LP point); for data within
    # their rounding it is empty, and it is reported so (the case CI drew)
    rng = np.random.default_rng(0)
    u, v = rng.normal(size=4), rng.normal(size=3)
    J = np.outer(u, v) / np.linalg.norm(u) / np.linalg.norm(v)
    C = rng.normal(size=(13, 4))
    C /= np.linalg.norm(C, axis=1, keepdims=True)
    centre = 3.0 * u / np.linalg.norm(u) + 2.0 * np.linalg.svd(u[None])[2][1]
    d = C @ centre + 0.5  # a polytope around a point 2 off the line range(J)
    P = HPolytope(C @ J, d)
    # the oracle: along the line t = s v / |v| the rows are k_i s <= d_i
    k = (C @ J) @ (v / np.linalg.norm(v))
    lo = max(d[i] / k[i] for i in range(13) if k[i] < 0)
    hi = min(d[i] / k[i] for i in range(13) if k[i] > 0)
    assert lo > hi + 0.1  # empty by a clear gap (a test that can fail)
    assert P.is_empty()


def test_a_farkas_vector_within_rounding_needs_a_clear_gap_and_a_small_residual() -> None:
    A = np.array([[1.0, 1.0], [-1.0, -1.0 + 1e-16]])
    E, e = np.zeros((0, 2)), np.zeros(0)
    y = np.array([1.0, 1.0])
    # x1 + x2 <= 1 and -(x1 + x2) <= -2 (to rounding): empty within rounding
    assert cert.farkas_within_rounding(A, np.array([1.0, -2.0]), E, e, y, np.zeros(0))
    # x1 + x2 <= 2 and -(x1 + x2) <= -1: the same combination has a positive gap
    assert not cert.farkas_within_rounding(A, np.array([2.0, -1.0]), E, e, y, np.zeros(0))
    # a residual far above rounding is no proof either
    A2 = np.array([[1.0, 1.0], [-1.0, -1.0 + 1e-3]])
    assert not cert.farkas_within_rounding(A2, np.array([1.0, -2.0]), E, e, y, np.zeros(0))
    # nor is a vector with no weight
    assert not cert.farkas_within_rounding(A, np.array([1.0, -2.0]), E, e, np.zeros(2),
                                           np.zeros(0))


def test_rounding_rank_counts_what_the_data_resolve() -> None:
    from polycdpr._linalg import numerical_rank, rounding_rank

    # rows 1e-17 off parallel are rank 1 to rounding; 1e-12 off, rank 2 (though the
    # numerical rank, at the 1e-9 tolerance, calls both rank 1)
    for off, want in ((1e-17, 1), (1e-12, 2)):
        A = np.array([[1.0, 1.0], [1.0, 1.0 + off], [-1.0, -1.0]])
        s = np.linalg.svd(A, compute_uv=False)
        assert rounding_rank(s) == want and numerical_rank(s, A.shape) == 1
    assert rounding_rank(np.zeros(0)) == 0
