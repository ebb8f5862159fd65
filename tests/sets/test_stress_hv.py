"""Stress corpus for H/V conversions on thin, badly scaled and far-away simplices.

Every case is a simplex ``x = c + M u`` over the standard simplex ``u``, with M
built from rotations, an aspect ratio up to 1e8 ("thin") and per-axis scaling
by 10^±6 ("scaled"), and an offset c of 1e6 times the set's size ("offset";
1e3 combined with the others in "all").  The oracle needs no conversion: a point
given by barycentric coordinates ``lambda`` is inside iff ``lambda >= 0``, and
the points are drawn at least 1e-3 (in barycentric units) away from the
boundary, so the verdict is the same under any tolerance of the policy.  The
exact facets are those of the standard simplex mapped by ``M^-T``; HiGHS
(scipy) decides membership by an LP in the simplex's own frame as a second,
independent opinion.  Checked per case: V->H (no spurious equality, d + 1
facets), H->V (d + 1 vertices, no ray), H->V->H and V->H->V round trips,
``dim()`` and ``is_bounded()`` in both orders, membership of H and V against
the oracle, and invariance when the same problem is expressed in other units.

``pytest -m slow -k stress -s`` runs the larger corpus and prints counts per category.
"""

from __future__ import annotations

from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
from scipy.optimize import linprog

from polycdpr import HPolytope, VPolytope
from polycdpr._linalg import affine_frame
from polycdpr.errors import NumericalError

CATEGORIES = ("thin", "scaled", "offset", "all")


def _case(rng: np.random.Generator, d: int, category: str) -> tuple[np.ndarray, np.ndarray]:
    """(c, M): the simplex c + M conv(0, e_1, ..., e_d)."""
    Q1 = np.linalg.qr(rng.standard_normal((d, d)))[0]
    Q2 = np.linalg.qr(rng.standard_normal((d, d)))[0]
    a = np.ones(d)
    if category in ("thin", "all"):
        a = 10.0 ** rng.uniform(-4, 4, d)
        a[0], a[-1] = 1e-4, 1e4  # aspect ratio 1e8
    M = Q1 @ np.diag(a) @ Q2
    if category in ("scaled", "all"):
        M = np.diag(10.0 ** rng.uniform(-6, 6, d)) @ M
    c = np.zeros(d)
    if category in ("offset", "all"):
        # 1e6 times the set's size; with a thin set ("all") 1e3, since exact facets written
        # in floating point at 1e6 carry rounding of 1e-10 of the size, which is 1e-2 of a
        # width of 1e-8 of the size: no method can recover what the data lost
        far = 1e6 if category == "offset" else 1e3
        c = far * np.abs(M).max(axis=1) * rng.choice([-1.0, 1.0], d)
    return c, M


def _aspect(V: np.ndarray) -> float:
    """The simplex's largest width over its smallest (along its principal axes)."""
    w = affine_frame(V)[2]
    return float(w.max() / w.min()) if w.size == V.shape[1] else np.inf


def _points(rng: np.random.Generator, d: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric coordinates (n, d + 1) at least 1e-3 from the boundary, and the verdicts."""
    lam = rng.dirichlet(np.ones(d + 1), n)
    inside = rng.random(n) < 0.5
    lam = 1e-3 + (1.0 - (d + 1) * 1e-3) * lam
    # outside: push one coordinate below zero by at least 1e-3
    k = rng.integers(0, d + 1, n)
    out = np.flatnonzero(~inside)
    push = rng.uniform(2e-3, 0.5, out.size)
    lam[out, k[out]] = -push
    lam[out] /= lam[out].sum(axis=1)[:, None]
    return lam, lam.min(axis=1) > 0


def _vertices(c: np.ndarray, M: np.ndarray) -> np.ndarray:
    d = c.size
    return c + np.vstack([np.zeros(d), np.eye(d)]) @ M.T


def _exact_h(c: np.ndarray, M: np.ndarray) -> HPolytope:
    """Facets of the standard simplex (-u_i <= 0, sum u <= 1) mapped by x = c + M u."""
    d = c.size
    Au = np.vstack([-np.eye(d), np.ones((1, d))])
    bu = np.concatenate([np.zeros(d), [1.0]])
    Minv = np.linalg.inv(M)
    A = Au @ Minv
    return HPolytope(A, bu + A @ c)


def _highs_member(c: np.ndarray, M: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Membership by HiGHS in the simplex's frame: is u = lam[1:] in the standard simplex?"""
    d = c.size
    out = np.empty(lam.shape[0], dtype=bool)
    for i, l_ in enumerate(lam):
        u = l_[1:]
        # max t  s.t.  t <= u_j, t <= 1 - sum u  (a feasibility margin, exact in this frame)
        res = linprog([-1.0], A_ub=np.ones((d + 1, 1)),
                      b_ub=np.concatenate([u, [1.0 - u.sum()]]), bounds=[(None, None)],
                      method="highs")
        out[i] = res.status == 0 and -res.fun > 0
    return out


#: beyond this aspect ratio a simplex is flat under the default tolerance (1e-9 of its
#: size); between the two the verdict may go either way
_NOT_FLAT, _FLAT = 5e8, 1e10


def _check_flat(V: np.ndarray, X: np.ndarray, c: np.ndarray, M: np.ndarray) -> str:
    """Flat by the policy: every route agrees on the dimension, H and V on membership.

    From the exact facets of a simplex this thin the LPs may not be able to
    answer at all; a NumericalError is then the right answer (never a wrong
    dimension or a ray), and is counted.
    """
    d = V.shape[1]
    P = VPolytope(V)
    H = P.to_h()
    dims = {P.dim(), H.dim(), H.to_v().dim()}
    assert H.Aeq.shape[0] == d - min(dims)
    np.testing.assert_array_equal(H.contains_points(X), H.to_v().to_h().contains_points(X))
    E = _exact_h(c, M)
    try:
        # emptiness and boundedness are certified (test_stress_flat_exact_h_is_never_wrong
        # checks them against exact arithmetic); a withheld answer raises
        assert not E.is_empty()
        if not E.is_bounded():
            # a ray within the rounding of the data: only where they are within rounding
            # of a line
            assert _within_rounding_of_a_line(E.A)
            return " (flat by policy; unbounded within rounding)"
        EV = E.to_v()
        dims |= {E.dim(), EV.dim()}
        assert EV.is_bounded() and E.is_bounded()
    except NumericalError:
        return " (flat by policy; H->V NumericalError)"
    assert dims == {d - 1}, f"flat simplex: dimensions {dims}"
    return " (flat by policy)"


def _check(rng: np.random.Generator, d: int, category: str, counts: Counter[str]) -> None:
    c, M = _case(rng, d, category)
    V = _vertices(c, M)
    lam, want = _points(rng, d, 40)
    X = lam @ V
    np.testing.assert_array_equal(_highs_member(c, M, lam), want)
    aspect = _aspect(V)
    if aspect > _FLAT:
        counts[category + _check_flat(V, X, c, M)] += 1
        return
    if aspect > _NOT_FLAT:
        counts[f"{category} (between)"] += 1
        return
    # V -> H: full-dimensional, d + 1 facets
    P = VPolytope(V)
    H = P.to_h()
    assert H.Aeq.shape[0] == 0, f"{category}: spurious equality"
    assert H.A.shape[0] == d + 1, f"{category}: {H.A.shape[0]} facets, want {d + 1}"
    np.testing.assert_array_equal(H.contains_points(X), want)
    assert P.dim() == H.dim() == d
    # H -> V from the exact facets, both orders of the queries; an LP that cannot decide
    # boundedness raises (an answer withheld, counted), it never answers wrongly
    E = _exact_h(c, M)
    try:
        bounded_first = E.is_bounded()
    except NumericalError:
        counts[f"{category} (H route NumericalError)"] += 1
        return
    EV = E.to_v()
    assert bounded_first and E.is_bounded() and EV.is_bounded()
    assert EV.minimal().vertices.shape[0] == d + 1, f"{category}: H->V vertex count"
    E2 = _exact_h(c, M)
    assert E2.to_v().dim() == E2.dim() == d and E2.is_bounded()
    np.testing.assert_array_equal(E.contains_points(X), want)
    # vertices found, each within a relative 1e-7 of the set's extent along each axis
    # (plus what the facets lost when they were written in floating point: a few ulps of
    # the offsets, times the conditioning of M)
    ext = np.ptp(V, axis=0)
    got = EV.minimal().vertices
    data = 1e-15 * np.linalg.cond(M) * (1.0 + np.abs(c).max() / np.abs(M).max())
    for v in V:
        err = (np.abs(got - v) / ext).max(axis=1).min()
        assert err <= 1e-7 + data, f"{category}: vertex lost ({err:.3g})"
    # round trips describe the same set (same verdicts)
    np.testing.assert_array_equal(EV.to_h().contains_points(X), want)
    np.testing.assert_array_equal(VPolytope(H.to_v().vertices).contains_points(X), want)
    # units: the same problem in other units per axis gives the same verdicts
    S = 10.0 ** rng.uniform(-3, 3, d)
    if _aspect(V * S) <= _NOT_FLAT:
        np.testing.assert_array_equal(VPolytope(V * S).to_h().contains_points(X * S), want)
        Es = _exact_h(c * S, S[:, None] * M)
        np.testing.assert_array_equal(Es.contains_points(X * S), want)
        np.testing.assert_array_equal(Es.to_v().to_h().contains_points(X * S), want)
        counts["units"] += 1
    counts[category] += 1
    counts["points"] += X.shape[0]


@pytest.mark.parametrize("category", CATEGORIES)
def test_hv_thin_scaled_far_simplices(category: str) -> None:
    rng = np.random.default_rng(CATEGORIES.index(category))
    counts: Counter[str] = Counter()
    for d in (2, 3):
        _check(rng, d, category, counts)
    assert sum(v for k, v in counts.items() if k.startswith(category)) == 2


@pytest.mark.slow
def test_stress_hv_corpus(capsys: pytest.CaptureFixture[str]) -> None:
    rng = np.random.default_rng(20261216)
    counts: Counter[str] = Counter()
    for category in CATEGORIES:
        for d in (2, 3, 4):
            for _ in range(6):
                _check(rng, d, category, counts)
    with capsys.disabled():  # the counts are the point of this run (pytest -m slow -k stress)
        print("\nH/V stress corpus, cases per category:", dict(sorted(counts.items())))
    assert sum(v for k, v in counts.items() if k not in ("points", "units")) == (
        len(CATEGORIES) * 3 * 6
    )


def _exact_bounded_empty(A: np.ndarray, b: np.ndarray) -> tuple[bool, bool]:
    """(bounded, empty) of {A x <= b}, d + 1 rows of rank d, in rational arithmetic.

    The left null vector l of A (unique up to scale) decides: bounded iff l has
    one strict sign (Stiemke), then empty iff l^T b < 0 (Farkas).
    """
    m, d = A.shape
    M = [[Fraction(float(A[i, j])) for i in range(m)] for j in range(d)]
    piv: list[int] = []
    for c in range(m):
        r = len(piv)
        p = next((i for i in range(r, d) if M[i][c] != 0), None)
        if p is None:
            continue
        M[r], M[p] = M[p], M[r]
        M[r] = [v / M[r][c] for v in M[r]]
        for i in range(d):
            if i != r and M[i][c] != 0:
                f = M[i][c]
                M[i] = [x - f * y for x, y in zip(M[i], M[r], strict=True)]
        piv.append(c)
        if len(piv) == d:
            break
    assert len(piv) == d, "oracle needs rank d"
    (free,) = [c for c in range(m) if c not in piv]
    lv = [Fraction(0)] * m
    lv[free] = Fraction(1)
    for i, c in enumerate(piv):
        lv[c] = -M[i][free]
    if all(v > 0 for v in lv):
        return True, sum((v * Fraction(float(x)) for v, x in zip(lv, b, strict=True)),
                         Fraction(0)) < 0
    return False, False


def _within_rounding_of_a_line(A: np.ndarray) -> bool:
    """Whether the unit normals are within rounding of rank-deficient (sigma_min <= 1e-13):
    such data are also within their rounding of an unbounded set, so an "unbounded"
    verdict (a ray within rounding) is as defensible as the exact "bounded"."""
    s = np.linalg.svd(A / np.linalg.norm(A, axis=1)[:, None], compute_uv=False)
    return bool(s[-1] <= 1e-13 * s[0])


def test_stress_flat_exact_h_is_never_wrong() -> None:
    """Simplices of aspect ratio beyond 1e10 given by their exact facets (as rounded to
    floating point): every emptiness and boundedness verdict agrees with exact rational
    arithmetic on those very data, or is withheld (NumericalError), counted.  Data
    within rounding of a line may be called unbounded (counted apart)."""
    rng = np.random.default_rng(20261216)
    counts: Counter[str] = Counter()
    for category in CATEGORIES:
        for d in (2, 3, 4):
            for _ in range(6):
                c, M = _case(rng, d, category)
                _points(rng, d, 40)
                if not _aspect(_vertices(c, M)) > _FLAT:
                    continue
                counts["flat"] += 1
                counts["cond > 1e10"] += int(np.linalg.cond(M) > 1e10)
                E = _exact_h(c, M)
                bounded, empty = _exact_bounded_empty(E.A, E.b)
                try:
                    got_empty = E.is_empty()
                except NumericalError:
                    counts["empty: NumericalError"] += 1
                    continue
                assert got_empty == empty, f"{category} d={d}: empty {got_empty}, exactly {empty}"
                counts["empty: right"] += 1
                try:
                    got_bounded = E.is_bounded()
                except NumericalError:
                    counts["bounded: NumericalError"] += 1
                    continue
                if got_bounded != bounded:
                    assert not got_bounded and _within_rounding_of_a_line(E.A), (
                        f"{category} d={d}: bounded {got_bounded}, exactly {bounded}")
                    counts["bounded: unbounded within rounding"] += 1
                else:
                    counts["bounded: right"] += 1
    print("\nflat needles from exact facets:", dict(sorted(counts.items())))
    # the corpus can fail: it has needles of condition beyond 1e10, and most get answers
    assert counts["flat"] >= 15 and counts["cond > 1e10"] >= 12, counts
    assert counts["empty: right"] >= counts["flat"] - 3, counts
    assert counts["bounded: right"] >= counts["flat"] - 5, counts
