"""Rotation helpers for platform orientations, batched over poses.

Conventions
-----------
* Roll-pitch-yaw: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (extrinsic x-y-z,
  the same as ``scipy.spatial.transform.Rotation.from_euler("xyz", [roll,
  pitch, yaw])``).  Angles in radians.
* Quaternions: scalar-last ``(x, y, z, w)`` by default, as in scipy;
  ``scalar_first=True`` reads ``(w, x, y, z)``.  A quaternion is normalised;
  a zero quaternion is an error.
* A rotation matrix maps platform-frame coordinates to base-frame coordinates.
* ``skew(w) @ v == np.cross(w, v)``.

Every function takes a single value or a batch and returns a single matrix
(3, 3) or a batch (N, 3, 3) accordingly.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr._validation import as_finite, as_real, check_flag
from polycdpr.errors import InvalidInputError

__all__ = [
    "as_rotation_matrices",
    "check_rotation_entries",
    "check_rotation_matrices",
    "random_rotations",
    "rotation_2d",
    "rotation_from_quaternion",
    "rotation_from_rpy",
    "rotation_tolerance",
    "skew",
]


def _is_scipy_rotation(value: Any) -> bool:
    # scipy is imported lazily: most callers never pass a Rotation
    cls = type(value)
    return cls.__name__ == "Rotation" and cls.__module__.startswith("scipy.spatial.transform")


def _angles(name: str, value: ArrayLike) -> NDArray[np.float64]:
    arr = as_finite(name, value)
    if arr.ndim > 1:
        raise InvalidInputError(
            f"{name} must be a scalar or a 1-D array (N,), got shape {arr.shape}"
        )
    return arr


def rotation_from_rpy(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices from roll-pitch-yaw angles (rad).

    Parameters
    ----------
    roll, pitch, yaw : float or array_like (N,)
        All three scalars, or all three arrays of the same length.

    Returns
    -------
    ndarray (3, 3) or (N, 3, 3)
        ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

    Algorithm
    ---------
    Closed-form product of the three elementary rotations (e.g. Siciliano et
    al., *Robotics: Modelling, Planning and Control*, 2009, eq. (2.20)).
    """
    r = _angles("roll", roll)
    p = _angles("pitch", pitch)
    y = _angles("yaw", yaw)
    if not (r.shape == p.shape == y.shape):
        raise InvalidInputError(
            f"roll, pitch and yaw must have the same shape, got {r.shape}, {p.shape}, {y.shape}"
        )
    cr, sr = np.cos(r), np.sin(r)
    cp, sp = np.cos(p), np.sin(p)
    cy, sy = np.cos(y), np.sin(y)
    out = np.empty((*r.shape, 3, 3))
    out[..., 0, 0] = cy * cp
    out[..., 0, 1] = cy * sp * sr - sy * cr
    out[..., 0, 2] = cy * sp * cr + sy * sr
    out[..., 1, 0] = sy * cp
    out[..., 1, 1] = sy * sp * sr + cy * cr
    out[..., 1, 2] = sy * sp * cr - cy * sr
    out[..., 2, 0] = -sp
    out[..., 2, 1] = cp * sr
    out[..., 2, 2] = cp * cr
    return out


def rotation_from_quaternion(q: ArrayLike, *, scalar_first: bool = False) -> NDArray[np.float64]:
    """Rotation matrices from quaternions.

    Parameters
    ----------
    q : array_like (4,) or (N, 4)
        Quaternions, scalar-last ``(x, y, z, w)`` unless ``scalar_first``.
        They are normalised; a zero quaternion raises ``InvalidInputError``.
    scalar_first : bool
        Read ``(w, x, y, z)`` instead.

    Returns
    -------
    ndarray (3, 3) or (N, 3, 3)

    Algorithm
    ---------
    The closed-form rotation matrix of a unit quaternion (Shoemake, "Animating
    rotation with quaternion curves", SIGGRAPH 1985).
    """
    check_flag("scalar_first", scalar_first)
    arr = as_finite("q", q)
    single = arr.ndim == 1
    if single:
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise InvalidInputError(f"q must have shape (4,) or (N, 4), got {np.shape(q)}")
    norm = np.sqrt(np.einsum("ij,ij->i", arr, arr))
    bad = np.flatnonzero(norm <= tolerance.TINY)
    if bad.size:
        raise InvalidInputError(f"q must be non-zero, quaternion {int(bad[0])} is zero")
    arr = arr / norm[:, None]
    if scalar_first:
        w, x, y, z = arr.T
    else:
        x, y, z, w = arr.T
    out = np.empty((arr.shape[0], 3, 3))
    out[:, 0, 0] = 1 - 2 * (y * y + z * z)
    out[:, 0, 1] = 2 * (x * y - z * w)
    out[:, 0, 2] = 2 * (x * z + y * w)
    out[:, 1, 0] = 2 * (x * y + z * w)
    out[:, 1, 1] = 1 - 2 * (x * x + z * z)
    out[:, 1, 2] = 2 * (y * z - x * w)
    out[:, 2, 0] = 2 * (x * z - y * w)
    out[:, 2, 1] = 2 * (y * z + x * w)
    out[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return out[0] if single else out


def rotation_2d(theta: ArrayLike) -> NDArray[np.float64]:
    """Planar rotation matrices ``[[cos, -sin], [sin, cos]]``: (2, 2) or (N, 2, 2)."""
    t = _angles("theta", theta)
    c, s = np.cos(t), np.sin(t)
    out = np.empty((*t.shape, 2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def skew(w: ArrayLike) -> NDArray[np.float64]:
    """The cross-product matrix, ``skew(w) @ v == np.cross(w, v)``.

    (3,) gives (3, 3); (N, 3) gives (N, 3, 3).
    """
    arr = as_finite("w", w)
    if arr.ndim not in (1, 2) or arr.shape[-1] != 3:
        raise InvalidInputError(f"w must have shape (3,) or (N, 3), got {arr.shape}")
    out = np.zeros((*arr.shape[:-1], 3, 3))
    x, y, z = arr[..., 0], arr[..., 1], arr[..., 2]
    out[..., 0, 1] = -z
    out[..., 0, 2] = y
    out[..., 1, 0] = z
    out[..., 1, 2] = -x
    out[..., 2, 0] = -y
    out[..., 2, 1] = x
    return out


def random_rotations(n: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
    """``n`` rotation matrices drawn uniformly (Haar measure), shape (n, 3, 3).

    Algorithm
    ---------
    Normalised Gaussian quaternions are uniform on the 3-sphere (Shoemake,
    "Uniform random rotations", Graphics Gems III, 1992).
    """
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 0:
        raise InvalidInputError(f"n must be a non-negative integer, got {n!r}")
    try:
        gen = np.random.default_rng(rng)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(
            f"rng must be a numpy Generator, a seed (non-negative int) or None, got {rng!r}: {exc}"
        ) from None
    q = gen.standard_normal((int(n), 4))
    # a Gaussian draw of exactly zero has probability zero, but never divide by it
    q[np.einsum("ij,ij->i", q, q) == 0.0] = (0.0, 0.0, 0.0, 1.0)
    return rotation_from_quaternion(q) if n else np.empty((0, 3, 3))


def check_rotation_matrices(
    R: NDArray[np.float64], name: str = "orientation", tol: float | None = None, offset: int = 0
) -> None:
    """Raise ``InvalidInputError`` unless every matrix of the batch (N, 3, 3) is a rotation.

    A matrix passes when ``max |R^T R - I| <= tol`` (relative to the unit
    columns, so absolute) and ``det R > 0``.  ``offset`` is added to the pose
    index in the message (for chunked callers).

    Algorithm
    ---------
    The six distinct entries of ``R^T R`` and the triple product
    ``c0 · (c1 × c2)`` (= det R) in closed form, vectorised over the batch.
    """
    arr = as_real(name, R)  # no copy; a NaN entry fails the check below
    if arr.shape[-2:] != (3, 3) or arr.ndim not in (2, 3):
        raise InvalidInputError(
            f"{name} must be a rotation matrix (3, 3) or a batch (N, 3, 3), got shape {arr.shape}"
        )
    check_rotation_entries(np.ascontiguousarray(arr.reshape(-1, 9).T), name, tol, offset)


def rotation_tolerance(tol: float | None = None) -> float:
    """The largest ``max |R^T R - I|`` a rotation matrix may have (absolute: the
    columns are unit vectors), as :func:`check_rotation_matrices` checks it."""
    return float(tolerance.threshold(tolerance.rtol(tol), 1.0))


def check_rotation_entries(
    rt: NDArray[np.float64], name: str = "orientation", tol: float | None = None, offset: int = 0
) -> None:
    """:func:`check_rotation_matrices` on the entries of a batch laid out as
    rows, ``rt[3 * i + j] = R[:, i, j]`` (shape (9, N)), the layout the robot
    kernels already hold (every operation then runs over contiguous rows)."""
    t = rotation_tolerance(tol)
    # columns of R: c_j = (rt[j], rt[3 + j], rt[6 + j])
    c0, c1, c2 = rt[0::3], rt[1::3], rt[2::3]

    def dot(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]

    err = np.abs(dot(c0, c0) - 1.0)
    np.maximum(err, np.abs(dot(c1, c1) - 1.0), out=err)
    np.maximum(err, np.abs(dot(c2, c2) - 1.0), out=err)
    np.maximum(err, np.abs(dot(c0, c1)), out=err)
    np.maximum(err, np.abs(dot(c0, c2)), out=err)
    np.maximum(err, np.abs(dot(c1, c2)), out=err)
    # not (err <= t): a NaN entry fails the check instead of slipping through
    bad = np.flatnonzero(~(err <= t))
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(
            f"{name} must be a rotation matrix: pose {i + offset} has max |R^T R - I| = "
            f"{err[i]:.3g} > {t:.3g} (orthonormalise it, e.g. with "
            "scipy.spatial.transform.Rotation.from_matrix, or pass a looser tol)"
        )
    det = (
        c0[0] * (c1[1] * c2[2] - c1[2] * c2[1])
        + c0[1] * (c1[2] * c2[0] - c1[0] * c2[2])
        + c0[2] * (c1[0] * c2[1] - c1[1] * c2[0])
    )
    bad = np.flatnonzero(det <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(
            f"{name} must be a rotation matrix with det = +1: pose {i + offset} has "
            f"det = {det[i]:.3g} (a reflection)"
        )


def as_rotation_matrices(
    orientation: Any, name: str = "orientation", tol: float | None = None, check: bool = True
) -> tuple[NDArray[np.float64], bool]:
    """A rotation matrix (3, 3), a batch (N, 3, 3) or a scipy ``Rotation`` as an
    (N, 3, 3) float array, and whether the input was a single rotation.

    Matrices are checked with :func:`check_rotation_matrices` unless ``check``
    is False; a scipy ``Rotation`` is orthonormal by construction and is not
    re-checked.
    """
    if _is_scipy_rotation(orientation):
        mat = np.asarray(orientation.as_matrix(), dtype=float)
        check = False
    else:
        mat = as_real(name, orientation, what="a rotation matrix (3, 3) or (N, 3, 3)")
    single = mat.ndim == 2
    if single:
        mat = mat[None]
    if mat.ndim != 3 or mat.shape[1:] != (3, 3):
        raise InvalidInputError(
            f"{name} must be a rotation matrix (3, 3), a batch (N, 3, 3) or a "
            f"scipy Rotation, got shape {np.shape(orientation)}"
        )
    if not np.isfinite(mat).all():
        raise InvalidInputError(f"{name} must be finite")
    if check:
        check_rotation_matrices(mat, name, tol)
    return mat, single
