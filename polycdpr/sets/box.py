"""Axis-aligned boxes ``{x : lo <= x <= hi}``, zonotopes with axis generators.

Every operation of :class:`Box` is a closed form on the bounds (no facet
enumeration, no rounding of the corners).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_points, as_vector
from polycdpr.errors import InvalidInputError, NumericalError
from polycdpr.sets._zonotope_facets import HRep
from polycdpr.sets._zonotope_kernels import _readonly, _sign_table
from polycdpr.sets.zonotope import Zonotope
from polycdpr.tolerance import along, rtol

__all__ = ["MAX_BOX_VERTEX_DIM", "Box"]

#: a box of more coordinates is shown by its ranges in ``repr`` (a tension box of a
#: 12-cable robot still shows its bounds)
_REPR_MAX_COORDINATES = 12

FloatArray = NDArray[np.float64]

#: largest number of non-degenerate axes for which ``Box.vertices`` lists its 2^d corners
MAX_BOX_VERTEX_DIM = 16


class Box(Zonotope):
    """The axis-aligned box ``{x : lo <= x <= hi}``, a zonotope with axis generators.

    Parameters
    ----------
    lo, hi : array_like, shape (d,)
        Bounds with ``lo <= hi``; ``lo[i] == hi[i]`` makes axis i degenerate
        (no generator along it, an equality in the H-rep).
    """

    def __init__(self, lo: ArrayLike, hi: ArrayLike) -> None:
        low = as_vector("lo", lo)
        if low.size == 0:
            raise InvalidInputError("lo must have at least one coordinate, got shape (0,)")
        high = as_vector("hi", hi, size=low.size)
        bad = np.nonzero(low > high)[0]
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(
                f"lo must not exceed hi: lo[{i}] = {low[i]!r} > hi[{i}] = {high[i]!r}"
            )
        # halves first: (hi - lo) / 2 overflows for bounds beyond ±0.9e308
        radius = high / 2.0 - low / 2.0
        axes = np.nonzero(radius > 0.0)[0]
        G = np.zeros((low.size, axes.size))
        G[axes, np.arange(axes.size)] = radius[axes]
        super().__init__(low / 2.0 + high / 2.0, G)
        self._lo = _readonly(low)
        self._hi = _readonly(high)

    @property
    def lo(self) -> FloatArray:
        """Lower bounds, shape (d,)."""
        return self._lo

    @property
    def hi(self) -> FloatArray:
        """Upper bounds, shape (d,)."""
        return self._hi

    def dim(self) -> int:
        return int(np.count_nonzero(self._hi > self._lo))

    def as_box(self) -> tuple[FloatArray, FloatArray]:
        """``(lo, hi)``."""
        return self.lo, self.hi

    @functools.cached_property
    def _reduced_generators(self) -> FloatArray:
        return self._generators

    @functools.cached_property
    def _hrep_or_error(self) -> HRep | NumericalError:
        """Two axis rows per axis of positive width, one equality per flat axis."""
        d = self.ambient_dim
        wide = self._hi > self._lo
        eye = np.eye(d)
        A = np.vstack([eye[wide], -eye[wide]])
        b = np.concatenate([self._hi[wide], -self._lo[wide]])
        Aeq = eye[~wide]
        beq = self._lo[~wide].copy()
        return _readonly(A), _readonly(b), _readonly(Aeq), _readonly(beq)

    @functools.cached_property
    def vertices(self) -> FloatArray:
        """The 2^w corners (w = number of axes of positive width) as rows.

        Raises
        ------
        InvalidInputError
            When w exceeds :data:`MAX_BOX_VERTEX_DIM` (the list would not fit).
        """
        wide = np.nonzero(self._hi > self._lo)[0]
        if wide.size > MAX_BOX_VERTEX_DIM:
            raise InvalidInputError(
                f"a box with {wide.size} non-degenerate axes has 2^{wide.size} vertices; "
                f"listing them is limited to {MAX_BOX_VERTEX_DIM} axes"
            )
        table = _sign_table(int(wide.size))
        V = np.repeat(self._center[None, :], table.shape[0], axis=0)
        # Corners exactly on the bounds, not c ± r with its rounding.
        V[:, wide] = np.where(table > 0, self._hi[wide], self._lo[wide])
        return _readonly(V)

    def support(self, D: ArrayLike) -> Any:
        """``h(d) = sum_i max(d_i lo_i, d_i hi_i)`` (closed form, exact at the corners)."""
        X, single = as_points("D", D, self.ambient_dim)
        h = np.maximum(X * self._lo, X * self._hi).sum(axis=1)
        return float(h[0]) if single else h

    def contains_points(self, X: ArrayLike, tol: float | None = None) -> Any:
        """Bounds check ``lo_i - s_i <= x_i <= hi_i + s_i`` per axis.

        ``s_i = tol * (hi_i - lo_i)``: each bound is judged against the box's own width
        along that axis (``tolerance.along``), not its largest one, so that
        ``Box([-1e6, -1], [1e6, 1])`` rejects ``y = 1.001``; plus for ``tol > 0`` the
        rounding floor ``tolerance.ROUNDING * (|x_i| + |c_i|)``.  A flat axis
        (``lo_i = hi_i``) is an equality, held to that rounding floor.  Independent of
        units and of where the origin is.
        """
        P, single = as_points("X", X, self.ambient_dim)
        t = rtol(tol)
        c = self._center  # lo/2 + hi/2: no overflow for bounds near ±1.8e308
        width = self._hi / 2.0 - self._lo / 2.0  # half-widths: no overflow either
        # tol times the full width, written on the half-width (2 * width may overflow)
        slack = along(width, 2.0 * t, magnitude=np.abs(P) + np.abs(c)) if t > 0 else (
            np.zeros_like(P))
        ok = np.all((P >= self._lo - slack) & (P <= self._hi + slack), axis=1)
        return bool(ok[0]) if single else ok

    def project(self, dims: Sequence[int] | ArrayLike) -> Box:
        """The coordinate projection onto ``dims``: ``Box(lo[dims], hi[dims])``."""
        idx = np.nonzero(self._selection(dims))[1]
        return Box(self._lo[idx], self._hi[idx])

    def __repr__(self) -> str:
        if self._lo.size <= _REPR_MAX_COORDINATES:
            return f"Box(lo={self._lo.tolist()}, hi={self._hi.tolist()})"
        # a notebook shows the repr of a box of hundreds of coordinates: its ranges only
        return (f"Box(ambient_dim={self._lo.size}, lo in [{self._lo.min():g}, "
                f"{self._lo.max():g}], hi in [{self._hi.min():g}, {self._hi.max():g}])")
