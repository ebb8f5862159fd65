"""The arrays of the fused kernels (:mod:`polycdpr.feasibility._kernels`): inputs and outputs.

Inputs as the kernels read them (contiguous float64 geometry, orientations in
the kernels' layout, the pattern's code, the axis-aligned ellipsoids of the hot
path) and the thresholds derived from them (the short-cable length, the rotation
check's tolerance); outputs written cable-major (:class:`_CableMajor`).  Plain
numpy, no compilation: shared by the twist and the wrench kernels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from polycdpr import tolerance
from polycdpr.errors import InvalidInputError

__all__ = [
    "PATTERN_CODES",
    "KernelGeometry",
    "as_kernel_orientation",
    "coordinate_ellipsoids",
    "kernel_geometry",
    "short_cable_sq",
]

Array = NDArray[np.float64]

#: motion pattern name -> the integer the kernels branch on
PATTERN_CODES: dict[str, int] = {"2T": 0, "1R2T": 1, "3T": 2, "3R3T": 3}
_N_OF_CODE = (2, 3, 3, 6)
_DP_OF_CODE = (2, 2, 3, 3)

_TINY = tolerance.TINY
_ROUNDING = tolerance.ROUNDING


def as_kernel_orientation(code: int, orientation: Any, N: int) -> Array:
    """The orientation as the kernels read it: (N or 1, 9) rotation entries row-major
    (3R3T), (N or 1, 1) angles (1R2T) or a (1, 1) dummy (2T, 3T)."""
    if code == 3:
        R = np.asarray(orientation if orientation is not None else np.eye(3), dtype=np.float64)
        if R.ndim == 2:
            R = R[None]
        if R.ndim != 3 or R.shape[1:] != (3, 3) or R.shape[0] not in (1, N):
            raise InvalidInputError(
                f"orientation must be (3, 3) or ({N}, 3, 3) rotation matrices, got {R.shape}")
        return np.ascontiguousarray(R.reshape(-1, 9))
    if code == 1:
        th = np.asarray(0.0 if orientation is None else orientation, dtype=np.float64)
        th = th.reshape(-1, 1)
        if th.shape[0] not in (1, N):
            raise InvalidInputError(f"orientation must be one angle or {N} angles, got {th.size}")
        return np.ascontiguousarray(th)
    return np.zeros((1, 1))


def _code(pattern: Any) -> int:
    name = getattr(pattern, "name", pattern)
    if isinstance(name, (int, np.integer)) and not isinstance(name, bool) \
            and 0 <= int(name) <= 3:
        return int(name)
    if name not in PATTERN_CODES:
        raise InvalidInputError(f"pattern must be one of {sorted(PATTERN_CODES)}, got {pattern!r}")
    return PATTERN_CODES[name]


def _f64(x: Any, shape: tuple[int, ...] | None = None) -> Array:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if not arr.flags.writeable:
        # numba types read-only arrays apart: one signature, one compilation
        arr = arr.copy()
    return arr if shape is None else arr.reshape(shape)


class KernelGeometry(NamedTuple):
    """A robot and its poses as the kernels take them (contiguous float64 arrays)."""

    code: int
    n: int
    dp: int
    a: Array  # exit points (m, dp)
    b: Array  # attachment points (m, dp)
    m: int
    P: Array  # positions (N, dp)
    N: int
    rot: Array  # orientations in the kernels' layout (as_kernel_orientation)


def kernel_geometry(pattern: Any, exit_points: Any, attachment_points: Any, positions: Any,
                    orientation: Any) -> KernelGeometry:
    """The pattern code, sizes and arrays both kernel entries start from."""
    code = _code(pattern)
    dp = _DP_OF_CODE[code]
    a = _f64(exit_points)
    P = _f64(positions).reshape(-1, dp)
    return KernelGeometry(code, _N_OF_CODE[code], dp, a, _f64(attachment_points), a.shape[0],
                          P, P.shape[0], as_kernel_orientation(code, orientation, P.shape[0]))


def coordinate_ellipsoids(Ls: Sequence[Array], n: int) -> Array | None:
    """The semi-axes ``E`` (2, 6) of at most two axis-aligned ellipsoids in disjoint
    coordinates (a ball, a product of a linear and an angular ball) given as the
    ``L_b`` of an :class:`~polycdpr.feasibility.forms.EllipsoidForm`, else None.

    Such an ``L_b`` has columns that are multiples of distinct unit vectors, so
    that ``||x L_b|| = ||E_b ∘ x||`` with ``E_b[j]`` the entry of row j (zero off
    the ellipsoid's coordinates): the hot kernel's form.
    """
    E = np.zeros((2, 6))
    used = np.zeros(n, dtype=bool)
    blocks = [np.asarray(L, dtype=np.float64).reshape(n, -1) for L in Ls]
    blocks = [L for L in blocks if L.any()]
    if len(blocks) > 2 or n > 6:
        return None
    for bi, L in enumerate(blocks):
        for col in L.T:
            nz = np.flatnonzero(col)
            if nz.size == 0:
                continue
            if nz.size != 1 or used[nz[0]] or not np.isfinite(col[nz[0]]):
                return None
            used[nz[0]] = True
            E[bi, nz[0]] = abs(col[nz[0]])
    return E


def short_cable_sq(code: int, b: Array, min_length: float, accuracy: float) -> float:
    """The squared length at or below which a kernel flags a cable: ``min_length``,
    or for a turning platform (1R2T, 3R3T) ``ROUNDING · max|b| / accuracy`` if longer.

    ``R b`` rounds differently in a kernel than in the robot model (its GEMM, numpy's
    cos and sin): a few ulps of ``|b|`` in ``l = (a - p) - R b`` (the rest of ``l``
    is the same arithmetic on both paths), so the direction of a shorter cable is
    not the numpy path's to ``accuracy``.
    """
    short = _ROUNDING * float(np.abs(b).max(initial=0.0)) / max(float(accuracy), _TINY) \
        if code in (1, 3) else 0.0
    return max(float(min_length), short) ** 2


def _rotation_tol(tol: float | None) -> float:
    """The kernels' ``rot_tol``: -1 (no check: the caller checked) or ``tol``."""
    if tol is None:
        return -1.0
    t = float(tol)
    if not (math.isfinite(t) and t >= 0.0):
        raise InvalidInputError(f"rotation_tol must be a finite number >= 0, got {tol!r}")
    return t


class _CableMajor:
    """An (N, m) result the kernels write cable-major: entry (k, i) at
    ``flat[i * stride + k]``.

    An array given by the caller whose columns are contiguous (``strides[0]`` one
    item, as ``np.empty((m, N)).T`` or a row range of it) is written in place
    through a flat view of its memory; any other is filled from a cable-major
    buffer by :meth:`finish`, which reads it back: an array whose entries share
    memory (a writeable ``as_strided`` view) cannot hold the result and is refused.
    Without one, the result is a fresh ``(m, N)`` buffer seen as (N, m).
    """

    def __init__(self, given: NDArray[Any] | None, N: int, m: int, dtype: Any, name: str,
                 wanted: bool) -> None:
        self.target: NDArray[Any] | None = None
        self.name = name
        if given is not None:
            if not isinstance(given, np.ndarray) or given.shape != (N, m) \
                    or given.dtype != dtype or not given.flags.writeable:
                raise InvalidInputError(
                    f"{name} must be a writeable ({N}, {m}) {np.dtype(dtype).name} array")
            size = given.itemsize
            st0, st1 = given.strides
            if N > 1 and m > 1 and st0 == size and st1 % size == 0 and st1 >= N * size:
                self.stride = st1 // size
                self.flat = np.lib.stride_tricks.as_strided(
                    given, shape=((m - 1) * self.stride + N,), strides=(size,))
                self.result = given
                return
            self.target = given
        rows = (m, N) if wanted else (0, 0)
        buf = np.empty(rows, dtype=dtype)
        self.flat = buf.reshape(-1)
        self.stride = N
        self.result = buf.T if self.target is None else self.target
        self._buf = buf

    def finish(self) -> NDArray[Any]:
        """The (N, m) result, copied into the caller's array where it was not written
        in place."""
        if self.target is not None:
            want = self._buf.T
            self.target[...] = want
            # only a self-overlapping array reads back otherwise (NaN: a flagged pose's
            # unspecified entry); a nested layout cannot overlap, so is not read
            if not _nested(self.target) and not np.array_equal(self.target, want,
                                                               equal_nan=True):
                raise InvalidInputError(
                    f"{self.name} must not overlap itself (its entries share memory)")
        return self.result


def _nested(a: NDArray[Any]) -> bool:
    """Whether each axis of ``a`` steps over the whole extent of the axes with smaller
    strides (so that no two entries share memory): any C- or F-ordered array and its
    slices, transposes and reversals."""
    extent = a.itemsize
    for step, n in sorted((abs(s), n) for s, n in zip(a.strides, a.shape, strict=True)
                          if n > 1):
        if step < extent:
            return False
        extent = step * (n - 1) + extent
    return True
