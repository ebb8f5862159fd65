"""Input validation shared by every public function.

Each helper names the argument in its error message and never broadcasts
silently: a wrong shape is an :class:`~polycdpr.errors.InvalidInputError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from polycdpr.errors import InvalidInputError

__all__ = ["as_batch_of_matrices", "as_finite", "as_matrix", "as_points", "as_vector"]


def as_finite(name: str, value: Any, *, ndim: int | None = None) -> NDArray[np.float64]:
    """``value`` as a float array with only finite entries (and ``ndim`` dimensions)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a numeric array: {exc}") from None
    if ndim is not None and arr.ndim != ndim:
        raise InvalidInputError(
            f"{name} must have {ndim} dimension(s), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidInputError(
            f"{name} must be finite, got a non-finite entry at index {tuple(int(i) for i in bad)}"
        )
    return arr


def as_vector(name: str, value: Any, size: int | None = None) -> NDArray[np.float64]:
    """A finite 1-D array (of length ``size`` when given)."""
    arr = as_finite(name, value)
    if arr.ndim == 0 and size == 1:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise InvalidInputError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if size is not None and arr.shape[0] != size:
        raise InvalidInputError(f"{name} must have length {size}, got {arr.shape[0]}")
    return arr


def as_matrix(
    name: str, value: Any, rows: int | None = None, cols: int | None = None
) -> NDArray[np.float64]:
    """A finite 2-D array, with ``rows`` rows and ``cols`` columns when given."""
    arr = as_finite(name, value)
    if arr.ndim != 2:
        raise InvalidInputError(f"{name} must be a 2-D array, got shape {arr.shape}")
    if rows is not None and arr.shape[0] != rows:
        raise InvalidInputError(f"{name} must have {rows} rows, got shape {arr.shape}")
    if cols is not None and arr.shape[1] != cols:
        raise InvalidInputError(f"{name} must have {cols} columns, got shape {arr.shape}")
    return arr


def as_points(name: str, value: Any, dim: int) -> tuple[NDArray[np.float64], bool]:
    """Points as rows of an (N, dim) array; a single point (dim,) is accepted.

    Returns the (N, dim) array and whether the input was a single point, so that
    the caller can return a scalar for a scalar input.
    """
    arr = as_finite(name, value)
    if arr.ndim == 1:
        if arr.shape[0] != dim:
            raise InvalidInputError(f"{name} must have length {dim}, got shape {arr.shape}")
        return arr.reshape(1, dim), True
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise InvalidInputError(
            f"{name} must have shape (N, {dim}) (points are rows), got shape {arr.shape}"
        )
    return arr, False


def as_batch_of_matrices(
    name: str, value: Any, shape: Sequence[int | None] = (None, None)
) -> tuple[NDArray[np.float64], bool]:
    """A matrix (r, c) or a batch (N, r, c); returns the (N, r, c) array and
    whether the input was a single matrix."""
    arr = as_finite(name, value)
    single = arr.ndim == 2
    if single:
        arr = arr[None]
    if arr.ndim != 3:
        raise InvalidInputError(
            f"{name} must be a matrix (r, c) or a batch (N, r, c), got shape {arr.shape}"
        )
    for axis, want in zip((1, 2), shape, strict=True):
        if want is not None and arr.shape[axis] != want:
            raise InvalidInputError(
                f"{name} must have shape (..., {shape[0]}, {shape[1]}), got {arr.shape}"
            )
    return arr, single
