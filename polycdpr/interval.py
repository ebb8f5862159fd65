"""Interval arithmetic over numpy arrays with outward rounding.

An :class:`Interval` holds two float64 arrays ``lo <= hi`` of one shape; every
operation returns an interval that contains the exact (real-number) result for
every choice of real numbers inside the operands.  Operations broadcast like
numpy arrays, so a whole batch of boxes is one array computation.

Rounding: IEEE 754 ``+ - * /`` and ``sqrt`` are correctly rounded (error at most
half an ulp), so widening each computed endpoint by one ulp with
:func:`numpy.nextafter` encloses the exact value.  Library functions that are not
correctly rounded (``sin``, ``cos``) are widened by an absolute ``2**-48``
(hundreds of ulps of 1, far above any libm error).  Matrix products and sums
go through BLAS / pairwise summation, whose order is unknown: they are widened by
the a-priori bound of a floating-point dot product, ``|fl(x·y) - x·y| <=
γ_n |x|·|y|`` with ``γ_n = n u / (1 - n u)`` (Higham, *Accuracy and Stability of
Numerical Algorithms*, 2nd ed., 2002, eq. (3.5); it holds for any summation order
and with fused multiply-adds).

References
----------
R. E. Moore, R. B. Kearfott, M. J. Cloud, *Introduction to Interval Analysis*,
SIAM, 2009 (interval operations, Ch. 2-5).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr.errors import InvalidInputError

__all__ = [
    "Interval",
    "cos",
    "cross",
    "dot",
    "hull",
    "matmul",
    "norm",
    "normalize",
    "normalized_dot_range",
    "sin",
    "stack",
]

Array = NDArray[np.float64]

_EPS = float(np.finfo(np.float64).eps)  # 2u
_U = _EPS / 2.0
_TRIG_SLACK = 2.0**-48


def _down(x: Array) -> Array:
    return np.nextafter(x, -np.inf)


def _up(x: Array) -> Array:
    return np.nextafter(x, np.inf)


def _gamma(n: int) -> float:
    """``γ_n`` of Higham (2002), rounded up generously (a factor of 2)."""
    nu = (n + 2) * _U
    return 2.0 * nu / (1.0 - nu)


def _clean(lo: Array, hi: Array) -> tuple[Array, Array]:
    """NaN endpoints (``inf - inf`` after an overflow) become the real line's ends."""
    bad_lo, bad_hi = np.isnan(lo), np.isnan(hi)
    if bad_lo.any() or bad_hi.any():
        lo = np.where(bad_lo | bad_hi, -np.inf, lo)
        hi = np.where(bad_lo | bad_hi, np.inf, hi)
    return lo, hi


def _as_float(x: ArrayLike) -> Array:
    return np.asarray(x, dtype=np.float64)


class Interval:
    """An array of closed intervals ``[lo, hi]`` (elementwise).

    Parameters
    ----------
    lo, hi : array_like
        Lower and upper endpoints (broadcast to one shape); ``hi`` defaults to ``lo``
        (a degenerate interval: an exactly known float).

    Algorithm
    ---------
    Moore-Kearfott-Cloud (2009) interval operations with outward rounding (see the
    module docstring).  A product ``0 * inf`` (an unbounded operand) is taken as the
    whole real line, so NaN never appears in an endpoint.

    Examples
    --------
    >>> x = Interval([1.0, -2.0], [2.0, 3.0])
    >>> y = x * x - 2.0 * x
    >>> bool((y.lo <= -1.0).all())
    True
    >>> x.square().hi.tolist() == [np.nextafter(4.0, 5.0), np.nextafter(9.0, 10.0)]
    True
    """

    __slots__ = ("hi", "lo")
    __array_priority__ = 1000  # ndarray op Interval defers to Interval's reflected ops

    def __init__(self, lo: ArrayLike, hi: ArrayLike | None = None) -> None:
        low = _as_float(lo)
        high = low if hi is None else _as_float(hi)
        low, high = np.broadcast_arrays(low, high)
        if np.isnan(low).any() or np.isnan(high).any():
            raise InvalidInputError("Interval: lo and hi must not be NaN")
        if (low > high).any():
            raise InvalidInputError("Interval: lo must not exceed hi")
        self.lo: Array = np.array(low, dtype=np.float64)
        self.hi: Array = np.array(high, dtype=np.float64)

    @classmethod
    def _raw(cls, lo: Array, hi: Array) -> Interval:
        """An interval from endpoints known to be ordered (no checks, no copies)."""
        out = cls.__new__(cls)
        out.lo = lo
        out.hi = hi
        return out

    # ------------------------------------------------------------------ array protocol
    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.lo.shape)

    @property
    def ndim(self) -> int:
        return int(self.lo.ndim)

    def __getitem__(self, key: Any) -> Interval:
        return Interval._raw(self.lo[key], self.hi[key])

    def __len__(self) -> int:
        return int(self.lo.shape[0])

    def reshape(self, *shape: Any) -> Interval:
        return Interval._raw(self.lo.reshape(*shape), self.hi.reshape(*shape))

    def swapaxes(self, a: int, b: int) -> Interval:
        return Interval._raw(self.lo.swapaxes(a, b), self.hi.swapaxes(a, b))

    def __repr__(self) -> str:
        if np.size(self.lo) <= 12:
            return f"Interval(lo={self.lo!r}, hi={self.hi!r})"
        return (f"Interval(shape={np.shape(self.lo)}, lo in [{np.min(self.lo):g}, "
                f"{np.max(self.lo):g}], hi in [{np.min(self.hi):g}, {np.max(self.hi):g}])")

    # ------------------------------------------------------------------ queries
    @property
    def width(self) -> Array:
        """``hi - lo`` (rounded up)."""
        return _up(self.hi - self.lo)

    @property
    def mid(self) -> Array:
        """A float inside each interval (the midpoint, up to rounding)."""
        return np.clip(self.lo / 2.0 + self.hi / 2.0, self.lo, self.hi)

    @property
    def mag(self) -> Array:
        """``max |x|`` over each interval."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    @property
    def mig(self) -> Array:
        """``min |x|`` over each interval (0 when it contains 0)."""
        return np.where((self.lo <= 0.0) & (self.hi >= 0.0), 0.0,
                        np.minimum(np.abs(self.lo), np.abs(self.hi)))

    def contains(self, x: ArrayLike) -> NDArray[np.bool_]:
        """Elementwise ``lo <= x <= hi``."""
        v = _as_float(x)
        return np.asarray((self.lo <= v) & (v <= self.hi))

    def contains_zero(self) -> NDArray[np.bool_]:
        return np.asarray((self.lo <= 0.0) & (self.hi >= 0.0))

    # ------------------------------------------------------------------ arithmetic
    def __neg__(self) -> Interval:
        return Interval._raw(-self.hi, -self.lo)

    def __pos__(self) -> Interval:
        return self

    def __add__(self, other: Any) -> Interval:
        o = _coerce(other)
        return Interval._raw(*_clean(_down(self.lo + o.lo), _up(self.hi + o.hi)))

    __radd__ = __add__

    def __sub__(self, other: Any) -> Interval:
        o = _coerce(other)
        return Interval._raw(*_clean(_down(self.lo - o.hi), _up(self.hi - o.lo)))

    def __rsub__(self, other: Any) -> Interval:
        return _coerce(other) - self

    def __mul__(self, other: Any) -> Interval:
        o = _coerce(other)
        with np.errstate(invalid="ignore", over="ignore"):
            p = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
        hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
        bad = np.isnan(lo) | np.isnan(hi)
        lo, hi = _down(lo), _up(hi)
        if bad.any():
            lo = np.where(bad, -np.inf, lo)
            hi = np.where(bad, np.inf, hi)
        return Interval._raw(lo, hi)

    __rmul__ = __mul__

    def reciprocal(self) -> Interval:
        """``1 / x``; the whole real line where the interval contains 0."""
        z = self.contains_zero()
        with np.errstate(divide="ignore", over="ignore"):
            lo = _down(1.0 / self.hi)
            hi = _up(1.0 / self.lo)
        return Interval._raw(np.where(z, -np.inf, lo), np.where(z, np.inf, hi))

    def __truediv__(self, other: Any) -> Interval:
        return self * _coerce(other).reciprocal()

    def __rtruediv__(self, other: Any) -> Interval:
        return _coerce(other) * self.reciprocal()

    def square(self) -> Interval:
        """``x**2`` (the exact range, not ``x * x``, which would allow negatives)."""
        a, b = self.mig, self.mag
        with np.errstate(over="ignore"):
            return Interval._raw(_down(a * a), _up(b * b))

    def abs(self) -> Interval:
        return Interval._raw(self.mig, self.mag)

    __abs__ = abs

    def sqrt(self) -> Interval:
        """``sqrt(x)`` over the non-negative part; an error if the interval is all negative."""
        if (self.hi < 0.0).any():
            raise InvalidInputError("Interval.sqrt: an interval lies entirely below 0")
        lo = np.maximum(self.lo, 0.0)
        return Interval._raw(np.maximum(_down(np.sqrt(lo)), 0.0), _up(np.sqrt(self.hi)))

    def sum(self, axis: int = -1) -> Interval:
        """Sum along ``axis`` (any summation order: widened by Higham's bound)."""
        n = self.lo.shape[axis]
        g = _gamma(n)
        with np.errstate(invalid="ignore", over="ignore"):
            lo = np.sum(self.lo, axis=axis)
            hi = np.sum(self.hi, axis=axis)
            elo = _up(g * np.sum(np.abs(self.lo), axis=axis))
            ehi = _up(g * np.sum(np.abs(self.hi), axis=axis))
            return Interval._raw(*_clean(_down(lo - elo), _up(hi + ehi)))

    def max(self, axis: int = -1) -> Interval:
        """The range of ``max_j x_j`` along ``axis``."""
        return Interval._raw(np.max(self.lo, axis=axis), np.max(self.hi, axis=axis))

    def min(self, axis: int = -1) -> Interval:
        """The range of ``min_j x_j`` along ``axis``."""
        return Interval._raw(np.min(self.lo, axis=axis), np.min(self.hi, axis=axis))


def _coerce(x: Any) -> Interval:
    if isinstance(x, Interval):
        return x
    v = _as_float(x)
    return Interval._raw(v, v)


def hull(a: Interval, b: Interval) -> Interval:
    """The smallest interval array containing both ``a`` and ``b``."""
    return Interval._raw(np.minimum(a.lo, b.lo), np.maximum(a.hi, b.hi))


def stack(items: Sequence[Interval], axis: int = 0) -> Interval:
    """:func:`numpy.stack` for intervals."""
    return Interval._raw(np.stack([i.lo for i in items], axis=axis),
                         np.stack([i.hi for i in items], axis=axis))


def _has_extremum(x: Interval, phase: float) -> NDArray[np.bool_]:
    """Whether ``[lo, hi]`` may contain a point ``phase + 2 pi k``.

    Conservative: a point within a relative ``1e-12`` of an endpoint counts as
    inside (including one more extremum only widens the enclosure).
    """
    two_pi = 2.0 * np.pi
    slack = 1e-12 * (1.0 + np.maximum(np.abs(x.lo), np.abs(x.hi)))
    k_lo = np.ceil((x.lo - phase - slack) / two_pi)
    k_hi = np.floor((x.hi - phase + slack) / two_pi)
    return np.asarray(k_lo <= k_hi)


def _trig(x: Interval, f: Any, phase_max: float, phase_min: float) -> Interval:
    x = _coerce(x)
    if not (np.isfinite(x.lo).all() and np.isfinite(x.hi).all()):
        raise InvalidInputError("sin/cos of an unbounded interval")
    a, b = f(x.lo), f(x.hi)
    lo = np.minimum(a, b) - _TRIG_SLACK
    hi = np.maximum(a, b) + _TRIG_SLACK
    full = (x.hi - x.lo) >= 2.0 * np.pi
    hi = np.where(full | _has_extremum(x, phase_max), 1.0, hi)
    lo = np.where(full | _has_extremum(x, phase_min), -1.0, lo)
    return Interval._raw(np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0))


def sin(x: Interval) -> Interval:
    """The range of ``sin`` over each interval (extrema at ``±pi/2 + 2 pi k`` detected).

    Algorithm
    ---------
    Endpoint values widened by ``2**-48`` (libm's ``sin`` is not correctly rounded),
    replaced by ±1 when the interval may contain a maximiser / minimiser.
    """
    return _trig(x, np.sin, np.pi / 2.0, -np.pi / 2.0)


def cos(x: Interval) -> Interval:
    """The range of ``cos`` over each interval (extrema at ``pi k`` detected); see :func:`sin`."""
    return _trig(x, np.cos, 0.0, np.pi)


def dot(a: Interval | ArrayLike, b: Interval | ArrayLike, axis: int = -1) -> Interval:
    """``sum_k a_k b_k`` along ``axis`` (broadcasting the other axes)."""
    return (_coerce(a) * _coerce(b)).sum(axis=axis)


def norm(x: Interval, axis: int = -1) -> Interval:
    """The Euclidean norm of interval vectors along ``axis`` (exact squares, then sqrt)."""
    return x.square().sum(axis=axis).sqrt()


def cross(a: Interval, b: Interval) -> Interval:
    """The cross product of interval 3-vectors along the last axis."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def matmul(A: Interval | ArrayLike, B: Interval | ArrayLike) -> Interval:
    """``A @ B`` with interval (or float) operands, batched like :func:`numpy.matmul`.

    Algorithm
    ---------
    Midpoint-radius form (Rump, "Fast and parallel interval arithmetic", BIT 39, 1999):
    ``A = mA ± rA``, ``B = mB ± rB``; the product lies in
    ``mA mB ± (|mA| rB + rA |mB| + rA rB)``.  The rounding of the three float products
    and of the endpoint arithmetic is covered by Higham's dot-product bound applied to
    ``|mA| |mB|`` and the radius terms, so one BLAS call per term suffices.
    """
    a, b = _coerce(A), _coerce(B)
    n = a.lo.shape[-1]
    g = _gamma(n + 2)
    with np.errstate(invalid="ignore", over="ignore"):
        ma = a.lo if a.lo is a.hi else a.lo / 2.0 + a.hi / 2.0
        mb = b.lo if b.lo is b.hi else b.lo / 2.0 + b.hi / 2.0
        mid = np.matmul(ma, mb)
        abs_ma, abs_mb = np.abs(ma), np.abs(mb)
        # radii rounded up so that [m - r, m + r] covers [lo, hi]; the rounding of the
        # float products (Higham: at most g |mA| |mB|) is folded into the radius terms
        if b.lo is b.hi:
            ra = _up(np.maximum(a.hi - ma, ma - a.lo)) if a.lo is not a.hi else 0.0
            rad = np.matmul(_up(ra + g * abs_ma), abs_mb)
        elif a.lo is a.hi:
            rb = _up(np.maximum(b.hi - mb, mb - b.lo))
            rad = np.matmul(abs_ma, _up(rb + g * abs_mb))
        else:
            ra = _up(np.maximum(a.hi - ma, ma - a.lo))
            rb = _up(np.maximum(b.hi - mb, mb - b.lo))
            rad = np.matmul(abs_ma, _up(rb + g * abs_mb)) + np.matmul(ra, abs_mb + rb)
        # the radius products are sums of non-negative terms: relative error below 2g;
        # 1e-300 covers underflow
        tot = rad * (1.0 + 4.0 * g) + 1e-300
        # an overflow leaves no finite bound: the real line
        return Interval._raw(*_clean(_down(mid - tot), _up(mid + tot)))


def normalize(x: Interval, axis: int = -1) -> tuple[Interval, NDArray[np.bool_]]:
    """The exact componentwise range of ``x / ||x||_2`` over a box of vectors.

    Parameters
    ----------
    x : Interval (..., d)
        A box of vectors (components vary independently).
    axis : int
        The vector axis (must be the last one).

    Returns
    -------
    u : Interval (..., d)
        For each component k, an enclosure of ``{x_k / ||x|| : x in the box}``: exact
        up to outward rounding.
    singular : bool array (...)
        True where the box contains the zero vector (``u`` is then ``[-1, 1]``).

    Algorithm
    ---------
    Monotonicity: with ``s = sum_{j != k} x_j^2``, ``u_k = x_k / sqrt(x_k^2 + s)`` is
    increasing in ``x_k`` (``du_k/dx_k = s / ||x||^3 >= 0``) and, for fixed ``x_k``,
    ``|u_k|`` decreases in ``s``.  Over a box, ``s`` ranges over ``[s_min, s_max]``
    independently of ``x_k``, so ``max u_k = hi_k / sqrt(hi_k^2 + s_min)`` when
    ``hi_k >= 0`` and ``hi_k / sqrt(hi_k^2 + s_max)`` otherwise (and symmetrically for
    the minimum).  Each bound is evaluated with the rounding of its numerator and
    denominator directed so as to move the bound outward.
    """
    if axis not in (-1, x.ndim - 1):
        raise InvalidInputError("normalize: the vector axis must be the last one")
    sq = x.square()
    g = _gamma(x.shape[-1])
    tot_lo = np.sum(sq.lo, axis=-1, keepdims=True)
    tot_hi = np.sum(sq.hi, axis=-1, keepdims=True)
    # sums of the other components: totals minus own term, rounded outward
    s_min = np.maximum(_down(_down(tot_lo * (1.0 - g)) - sq.lo), 0.0)
    s_max = _up(_up(tot_hi * (1.0 + g)) - sq.hi)
    lo, hi = x.lo, x.hi
    with np.errstate(divide="ignore", invalid="ignore"):
        # upper bound of u_k
        den_small = _down(np.sqrt(np.maximum(_down(_down(hi * hi) + s_min), 0.0)))
        den_big = _up(np.sqrt(_up(_up(hi * hi) + s_max)))
        u_hi = np.where(hi >= 0.0, _up(hi / den_small), _up(hi / den_big))
        # lower bound of u_k
        den_small_l = _down(np.sqrt(np.maximum(_down(_down(lo * lo) + s_min), 0.0)))
        den_big_l = _up(np.sqrt(_up(_up(lo * lo) + s_max)))
        u_lo = np.where(lo <= 0.0, _down(lo / den_small_l), _down(lo / den_big_l))
    singular = np.asarray(x.contains_zero().all(axis=-1))
    bad = singular[..., None] | np.isnan(u_lo) | np.isnan(u_hi)
    u_lo = np.where(bad, -1.0, np.clip(u_lo, -1.0, 1.0))
    u_hi = np.where(bad, 1.0, np.clip(u_hi, -1.0, 1.0))
    return Interval._raw(u_lo, u_hi), singular


def _ray_interval(lo: Array, hi: Array, w: Array) -> tuple[Array, Array]:
    """``[s_lo, s_hi]``: the s with ``s w`` in the box ``[lo, hi]`` (widened outward)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = lo / w, hi / w
    pos, neg = w > 0.0, w < 0.0
    low = np.where(pos, a, np.where(neg, b, np.where((lo <= 0.0) & (hi >= 0.0), -np.inf, np.inf)))
    upp = np.where(pos, b, np.where(neg, a, np.where((lo <= 0.0) & (hi >= 0.0), np.inf, -np.inf)))
    fin_l, fin_u = np.isfinite(low), np.isfinite(upp)
    low = np.where(fin_l, low - 1e-12 * np.abs(np.where(fin_l, low, 0.0)) - 1e-300, low)
    upp = np.where(fin_u, upp + 1e-12 * np.abs(np.where(fin_u, upp, 0.0)) + 1e-300, upp)
    return np.max(low, axis=-1), np.min(upp, axis=-1)


def normalized_dot_range(L: Interval, W: ArrayLike) -> Interval:
    """The range of ``w · x / ||x||`` over each box of vectors ``x``, for each ``w``.

    Parameters
    ----------
    L : Interval (..., d), d = 2 or 3
        Boxes of vectors.
    W : array (..., V, d)
        Directions ``w`` (floats); the leading axes broadcast against ``L``'s.

    Returns
    -------
    Interval (..., V)
        An enclosure of ``{w · x/||x|| : x in the box}``, tight up to rounding (the
        bounds are attained).  Boxes holding the zero vector give ``±||w||``.

    Algorithm
    ---------
    ``w·x/||x||`` is the cosine of the angle to ``w`` (times ``||w||``); on the unit
    sphere its only critical points are ``±w/||w||``.  Over the spherical image of a
    box (not holding 0) the maximum is therefore ``||w||`` when the ray of ``w``
    meets the box, and otherwise lies on the image of the box's boundary silhouette:
    at a corner, or (d = 3) on the great-circle arc of an edge, where the value is
    the norm of ``w`` projected onto the plane of the edge's two corner rays, provided
    that projection lies between them.  Every candidate is evaluated in interval
    arithmetic and every membership test is conservative (a doubtful candidate is
    kept), so the result is a rigorous enclosure; the minimum is the same with ``-w``.

    Examples
    --------
    >>> r = normalized_dot_range(Interval([[1.0, 1.0]], [[2.0, 2.0]]), [[1.0, 0.0]])
    >>> bool(abs(r.lo[0, 0] - 1 / 5**0.5) < 1e-12), bool(abs(r.hi[0, 0] - 2 / 5**0.5) < 1e-12)
    (True, True)
    """
    Wa = _as_float(W)
    d = L.shape[-1]
    if d not in (2, 3) or Wa.shape[-1] != d:
        raise InvalidInputError("normalized_dot_range: vectors of dimension 2 or 3, W (..., V, d)")
    lo, hi = L.lo, L.hi
    n_c = 2**d
    bits = (np.arange(n_c)[:, None] >> np.arange(d)[None, :]) & 1  # (C, d)
    cor = np.where(bits.astype(bool), hi[..., None, :], lo[..., None, :])  # (..., C, d)
    C = Interval(cor)
    uc = C / norm(C, axis=-1)[..., None]
    WT = np.swapaxes(Wa, -1, -2)  # (..., d, V)
    vals = matmul(uc, WT)  # (..., C, V)
    top = vals.hi.max(axis=-2)
    bot = vals.lo.min(axis=-2)
    wn = norm(Interval(Wa), axis=-1).hi  # (..., V)
    s_lo, s_hi = _ray_interval(lo[..., None, :], hi[..., None, :], Wa)
    meet = s_lo <= s_hi
    top = np.where(meet & (s_hi >= 0.0), np.maximum(top, wn), top)
    bot = np.where(meet & (s_lo <= 0.0), np.minimum(bot, -wn), bot)
    if d == 3:
        pairs = [(c, c | (1 << k)) for k in range(3) for c in range(n_c) if not c >> k & 1]
        i1 = np.array([p[0] for p in pairs])
        i2 = np.array([p[1] for p in pairs])
        c1, c2 = C[..., i1, :], C[..., i2, :]
        nrm = cross(c1, c2)  # (..., 12, 3)
        t1 = matmul(cross(nrm, c1), WT)
        t2 = matmul(cross(c2, nrm), WT)
        wdotn = matmul(nrm, WT)  # (..., 12, V)
        # ||P w||^2 = ||w||^2 - (w·n)^2 / ||n||^2, bounded above with directed rounding
        nn_hi = nrm.square().sum(axis=-1).hi[..., None]
        ww_hi = Interval(Wa).square().sum(axis=-1).hi[..., None, :]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            mig = wdotn.mig
            q_lo = _down(_down(mig * mig) / _up(nn_hi))
            proj = _up(ww_hi - np.where(np.isnan(q_lo), 0.0, q_lo))
            pv = np.minimum(_up(np.sqrt(np.maximum(proj, 0.0))), wn[..., None, :])
        plus = (t1.hi >= 0.0) & (t2.hi >= 0.0)
        minus = (t1.lo <= 0.0) & (t2.lo <= 0.0)
        top = np.maximum(top, np.where(plus, pv, -np.inf).max(axis=-2))
        bot = np.minimum(bot, np.where(minus, -pv, np.inf).min(axis=-2))
    singular = np.asarray(L.contains_zero().all(axis=-1))[..., None]
    top = np.where(singular, wn, np.minimum(top, wn))
    bot = np.where(singular, -wn, np.maximum(bot, -wn))
    return Interval._raw(bot, top)
