"""Pose sets: regular grids of positions, optionally times an axis of orientations.

A pose set is what a sweep (:func:`polycdpr.workspace.sweep`) evaluates its conditions
on: a :class:`PoseGrid` (which keeps the grid structure needed for connected
components), positions ``(N, dp)``, or a tuple ``(positions, orientation)``.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr._validation import as_finite
from polycdpr.errors import InvalidInputError
from polycdpr.feasibility import check_robot
from polycdpr.robot.protocol import Robot
from polycdpr.robot.rotations import rotation_from_rpy

__all__ = [
    "MAX_GRID_POSES", "LazyGrid", "PoseGrid", "grid", "grid_edges", "lazy_grid",
    "orientation_grid",
]

Array = NDArray[np.float64]


def _grid_shape(shape: Any) -> tuple[int, ...]:
    """``shape`` as a non-empty tuple of positive ints, or an error naming it."""
    try:
        items = tuple(shape)
    except TypeError:
        raise InvalidInputError(f"shape must be a tuple of positive ints, got {shape!r}") from None
    if not items or any(
        isinstance(k, (bool, np.bool_)) or not isinstance(k, numbers.Integral) or k < 1
        for k in items
    ):
        raise InvalidInputError(f"shape must be a non-empty tuple of positive ints, got {shape!r}")
    return tuple(int(k) for k in items)


def grid_edges(shape: Sequence[int]) -> NDArray[np.int64]:
    """The edges ``(E, 2)`` of the grid graph of ``shape`` (C order of the flat indices).

    Two grid points are neighbours when their multi-indices differ by one along
    exactly one axis (4-neighbourhood in 2-D, 6 in 3-D).

    Algorithm
    ---------
    Index arithmetic on ``arange(N).reshape(shape)``: along each axis, the pairs
    ``(idx[..., :-1, ...], idx[..., 1:, ...])``.  No loop over points.
    """
    shp = _grid_shape(shape)
    idx = np.arange(int(np.prod(shp)), dtype=np.int64).reshape(shp)
    parts = []
    for ax in range(len(shp)):
        a = np.take(idx, np.arange(shp[ax] - 1), axis=ax).reshape(-1)
        b = np.take(idx, np.arange(1, shp[ax]), axis=ax).reshape(-1)
        parts.append(np.stack([a, b], axis=1))
    if not parts:
        return np.zeros((0, 2), dtype=np.int64)
    return np.concatenate(parts, axis=0)


@dataclass(frozen=True)
class PoseGrid:
    """A regular grid of poses.

    Attributes
    ----------
    positions : (N, dp) array
        Positions (rows), in C order of the grid (the first axis varies slowest).
    orientation : None, one orientation, or an (N, ...) array
        What :meth:`CableRobot.jacobian` takes: ``None`` (identity / none), one
        orientation for every pose, or one per pose (when the grid has an
        orientation axis).
    shape : tuple of int
        The grid shape; ``values.reshape(shape)`` (or :meth:`reshape`) maps a
        per-pose array onto the grid.  With an orientation axis it is the last one.
    axes : tuple of arrays
        The coordinates along each position axis.
    orientations : array or None
        The orientations along the orientation axis (K, ...), if there is one.

    Notes
    -----
    The positions of a grid made by :func:`grid` are read-only: they are checked
    once, there, and a sweep reads them in place (no copy, no second check).
    """

    positions: Array
    orientation: Any
    shape: tuple[int, ...]
    axes: tuple[Array, ...]
    orientations: Any = None
    #: set by :func:`grid` only (never by the constructor nor ``dataclasses.replace``):
    #: the checked, finite float64 C-contiguous array whose read-only view is
    #: ``positions``; a sweep hands its rows to the conditions (numba types a
    #: read-only array apart, and would copy or compile again)
    _data: Any = field(default=None, init=False, repr=False, compare=False)

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def __repr__(self) -> str:
        return _grid_repr("PoseGrid", self.shape, self.axes, self.orientations,
                          None if self.orientations is not None else self.orientation)

    @property
    def dp(self) -> int:
        """Dimension of the positions."""
        return int(self.positions.shape[1])

    def reshape(self, values: ArrayLike) -> NDArray[Any]:
        """A per-pose array (N, ...) reshaped to the grid, ``shape + (...)``."""
        v = np.asarray(values)
        if v.ndim == 0 or v.shape[0] != len(self):
            raise InvalidInputError(
                f"values must have {len(self)} rows (one per pose), got shape {v.shape}"
            )
        return v.reshape(self.shape + v.shape[1:])

    def edges(self) -> NDArray[np.int64]:
        """Neighbouring pose pairs (E, 2), see :func:`grid_edges`."""
        return grid_edges(self.shape)


def _grid_repr(kind: str, shape: tuple[int, ...], axes: tuple[Array, ...], orientations: Any,
               orientation: Any) -> str:
    """A grid by its shape, axis ranges and orientation kind, never its arrays."""
    names = ("x", "y", "z")
    ranges = ", ".join(
        f"{names[k] if len(axes) <= 3 else f'p{k + 1}'} in [{float(a[0]):g}, {float(a[-1]):g}]"
        if np.size(a) else f"axis {k} empty" for k, a in enumerate(axes))
    parts = [f"shape={tuple(int(s) for s in shape)}",
             f"poses={int(np.prod(shape, dtype=np.int64))}", ranges]
    if orientations is not None:
        parts.append(f"orientations={int(np.shape(orientations)[0])}")
    elif orientation is not None:
        ori = np.asarray(orientation)
        parts.append(f"orientation={float(ori):g}" if ori.ndim == 0
                     else f"orientation={'rotation' if ori.shape == (3, 3) else ori.shape}")
    return f"{kind}({', '.join(parts)})"


#: the largest grid :func:`grid` builds (its positions are held in memory, 8 bytes
#: per coordinate: 10^8 planar poses are 1.6 GB)
MAX_GRID_POSES: int = 10**8


def _check_grid_size(shape: tuple[int, ...]) -> None:
    # the grid is materialised (N, dp): refuse before numpy fails with a MemoryError
    total = 1
    for k in shape:
        total *= int(k)
    if total > MAX_GRID_POSES:
        raise InvalidInputError(
            f"bounds/count/step give {total:,} poses, more than MAX_GRID_POSES = "
            f"{MAX_GRID_POSES:,}: sweep the workspace as several grids"
        )


def _axis(name: str, lo: float, hi: float, count: int | None, step: float | None) -> Array:
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise InvalidInputError(f"{name}: bounds must be finite, got ({lo}, {hi})")
    if hi < lo:
        raise InvalidInputError(f"{name}: lower bound {lo} exceeds upper bound {hi}")
    if step is not None:
        if not (np.isfinite(step) and step > 0):
            raise InvalidInputError(f"{name}: step must be positive, got {step}")
        # the small allowance keeps hi itself when (hi - lo) is a multiple of step
        k = int(np.floor((hi - lo) / step * (1 + 1e-12) + 1e-9))
        _check_grid_size((k + 1,))
        return np.asarray(lo + step * np.arange(k + 1), dtype=np.float64)
    if count is None:
        raise InvalidInputError(f"{name}: give a count or a step")
    if int(count) != count or count < 1:
        raise InvalidInputError(f"{name}: count must be a positive integer, got {count}")
    if count > 1 and hi == lo:
        raise InvalidInputError(f"{name}: {count} points on an empty interval [{lo}, {hi}]")
    _check_grid_size((int(count),))
    return np.linspace(lo, hi, int(count))


def _axes(bounds: ArrayLike, count: Any, step: Any) -> tuple[Array, ...]:
    """The coordinates along each axis of a grid over ``bounds`` (see :func:`grid`)."""
    B = as_finite("bounds", bounds)
    if B.ndim == 1 and B.shape[0] in (2, 3):
        B = B[None]
    if B.ndim != 2 or B.shape[1] not in (2, 3) or B.shape[0] < 1:
        raise InvalidInputError(
            f"bounds must have shape (dp, 2) of (lo, hi) or (dp, 3) of (lo, hi, count), "
            f"got {B.shape}"
        )
    dp = B.shape[0]
    if B.shape[1] == 3:
        if count is not None or step is not None:
            raise InvalidInputError("bounds give (lo, hi, count): do not pass count or step too")
        counts: list[int | None] = [int(c) if c == int(c) else -1 for c in B[:, 2]]
        steps: list[float | None] = [None] * dp
    elif step is not None:
        if count is not None:
            raise InvalidInputError("give count or step, not both")
        st = np.broadcast_to(as_finite("step", step), (dp,)) if np.ndim(step) == 0 else \
            as_finite("step", step)
        if st.shape != (dp,):
            raise InvalidInputError(f"step must be a number or have length {dp}, got {st.shape}")
        counts, steps = [None] * dp, [float(s) for s in st]
    else:
        if count is None:
            raise InvalidInputError("give count or step (points per axis, or their spacing)")
        cn = np.atleast_1d(np.asarray(count))
        if cn.dtype.kind not in "iuf" or not np.all(np.isfinite(cn)):
            raise InvalidInputError(f"count must be a positive integer per axis, got {count!r}")
        if cn.ndim != 1 or cn.shape[0] not in (1, dp):
            raise InvalidInputError(f"count must be an int or have length {dp}, got {count!r}")
        cn = np.broadcast_to(cn, (dp,))
        counts, steps = [c.item() for c in cn], [None] * dp
    return tuple(
        _axis(f"bounds[{i}]", float(B[i, 0]), float(B[i, 1]), counts[i], steps[i])
        for i in range(dp)
    )


def _orientation_axis(orientation: Any, orientations: Any) -> Any:
    """The orientations of a grid's orientation axis (K,) or (K, 3, 3), or None."""
    if orientations is None:
        return None
    if orientation is not None:
        raise InvalidInputError(
            "give orientation (one for all) or orientations (an axis), not both"
        )
    if hasattr(orientations, "as_matrix"):  # a scipy Rotation (stack)
        orientations = np.asarray(orientations.as_matrix(), dtype=np.float64).reshape(-1, 3, 3)
    Os = as_finite("orientations", orientations)
    if Os.ndim not in (1, 3) or Os.shape[0] < 1 or (Os.ndim == 3 and Os.shape[1:] != (3, 3)):
        raise InvalidInputError(
            f"orientations must be angles (K,) or rotation matrices (K, 3, 3), got {Os.shape}"
        )
    return Os


def grid(
    bounds: ArrayLike,
    count: int | Sequence[int] | None = None,
    *,
    step: float | Sequence[float] | None = None,
    orientation: Any = None,
    orientations: Any = None,
) -> PoseGrid:
    """A regular grid of positions over a box, optionally times a set of orientations.

    Parameters
    ----------
    bounds : array_like (dp, 2) or (dp, 3)
        Per axis ``(lo, hi)``, or ``(lo, hi, count)`` (then ``count`` is not given),
        e.g. ``robot.workspace_bounds``.
    count : int or sequence of int, optional
        Points per axis (``lo`` and ``hi`` included).
    step : float or sequence of float, optional
        Spacing per axis instead of a count (from ``lo``, up to ``hi``).
    orientation : optional
        One orientation for every pose (an angle for 1R2T, a rotation (3, 3) for 3R3T).
    orientations : sequence, optional
        K orientations forming an extra, last grid axis (angles (K,), rotations
        (K, 3, 3) or a scipy ``Rotation``); consecutive orientations count as
        neighbours in :meth:`PoseGrid.edges`.

    Returns
    -------
    PoseGrid

    Algorithm
    ---------
    ``numpy.meshgrid(..., indexing="ij")``: C order, the first axis slowest.
    """
    axes = _axes(bounds, count, step)
    shape = tuple(a.shape[0] for a in axes)
    Os = _orientation_axis(orientation, orientations)
    # refused before numpy builds the positions (or fails with a MemoryError)
    _check_grid_size(shape if Os is None else (*shape, Os.shape[0]))
    mesh = np.meshgrid(*axes, indexing="ij")
    pos = np.stack([g.reshape(-1) for g in mesh], axis=1)
    if Os is None:
        return _checked_grid(PoseGrid(pos, orientation, shape, axes))
    K = Os.shape[0]
    P = np.repeat(pos, K, axis=0)
    ori = np.tile(Os, (pos.shape[0],) + (1,) * (Os.ndim - 1))
    return _checked_grid(PoseGrid(P, ori, (*shape, K), axes, Os))


def _checked_grid(g: PoseGrid) -> PoseGrid:
    """``g`` (whose positions come from finite axes) with a read-only view as its
    positions and the array itself kept, so that a sweep reads it without a copy or
    a second check."""
    P = g.positions
    if P.dtype == np.float64 and P.ndim == 2 and P.flags.c_contiguous and P.flags.owndata:
        view = P.view()
        view.flags.writeable = False
        object.__setattr__(g, "positions", view)
        object.__setattr__(g, "_data", P)
    return g


def _trusted_positions(poses: PoseGrid) -> Array | None:
    """The array :func:`grid` checked when ``poses.positions`` is still its read-only
    view, else None (a PoseGrid built by hand is checked in full)."""
    D, P = poses._data, poses.positions
    if not isinstance(D, np.ndarray) or not isinstance(P, np.ndarray) or P.base is not D \
            or P.flags.writeable \
            or P.shape != D.shape or P.strides != D.strides or P.dtype != D.dtype \
            or P.__array_interface__["data"][0] != D.__array_interface__["data"][0]:
        return None
    return np.asarray(D)


@dataclass(frozen=True)
class LazyGrid:
    """A regular grid of poses whose positions are generated chunk by chunk.

    The same grid as :func:`grid` (C order, the first axis slowest, an optional last
    axis of orientations), without the positions array: a sweep asks for the poses
    of each chunk (:meth:`chunk`), so the grid's size is bounded by the sweep's
    results (one verdict and one margin per pose), not by ``MAX_GRID_POSES``.

    Attributes
    ----------
    axes : tuple of arrays
        The coordinates along each position axis.
    shape : tuple of int
        The grid shape (with the orientation axis, K, last when there is one).
    orientation : None or one orientation
        The orientation of every pose when there is no orientation axis.
    orientations : array or None
        The orientations along the orientation axis, angles (K,) or rotations (K, 3, 3).
    """

    axes: tuple[Array, ...]
    shape: tuple[int, ...]
    orientation: Any = None
    orientations: Any = None

    def __len__(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def __repr__(self) -> str:
        return _grid_repr("LazyGrid", self.shape, self.axes, self.orientations,
                          self.orientation)

    @property
    def dp(self) -> int:
        """Dimension of the positions."""
        return len(self.axes)

    @property
    def n_orientations(self) -> int:
        """K, the length of the orientation axis (1 without one)."""
        return 1 if self.orientations is None else int(self.orientations.shape[0])

    @property
    def position_shape(self) -> tuple[int, ...]:
        """The shape of the grid of positions (without the orientation axis)."""
        return tuple(int(a.shape[0]) for a in self.axes)

    def chunk(self, rows: slice) -> tuple[Array, Any]:
        """Positions (k, dp) and orientation (None, one, or (k, ...)) of the poses
        ``rows`` (flat indices in C order).

        Algorithm
        ---------
        Run lengths: along axis d (stride ``S_d`` in pose indices, the product of the
        later axes' lengths) the coordinate is constant on runs of ``S_d`` poses, so a
        chunk's column is ``numpy.repeat`` of the few coordinates it meets by their
        run lengths inside the chunk (no index arithmetic per pose except for the
        orientation, ``i % K``: whole copies of the orientation axis).
        """
        start, stop, _ = rows.indices(len(self))
        stop = max(stop, start)
        P = np.empty((stop - start, self.dp))
        if stop > start:
            stride = len(self)
            for d, axis in enumerate(self.axes):
                n = int(axis.shape[0])
                stride //= n
                q = np.arange(start // stride, (stop - 1) // stride + 1, dtype=np.int64)
                runs = np.minimum((q + 1) * stride, stop) - np.maximum(q * stride, start)
                P[:, d] = np.repeat(axis[q % n], runs)
        if self.orientations is None:
            return P, self.orientation
        K = self.n_orientations
        axis = self.orientations
        # the orientation of pose i is axis[i % K]: whole copies of the axis (a block
        # copy each) instead of a gather by index
        off = start % K
        reps = max(-(-(off + stop - start) // K), 1)
        return P, np.tile(axis, (reps,) + (1,) * (axis.ndim - 1))[off:off + stop - start]

    @property
    def positions(self) -> Array:
        """All the positions (N, dp), built on request (refused above ``MAX_GRID_POSES``)."""
        _check_grid_size(self.shape)
        return self.chunk(slice(0, len(self)))[0]

    def reshape(self, values: ArrayLike) -> NDArray[Any]:
        """A per-pose array (N, ...) reshaped to the grid, ``shape + (...)``."""
        v = np.asarray(values)
        if v.ndim == 0 or v.shape[0] != len(self):
            raise InvalidInputError(
                f"values must have {len(self)} rows (one per pose), got shape {v.shape}"
            )
        return v.reshape(self.shape + v.shape[1:])

    def edges(self) -> NDArray[np.int64]:
        """Neighbouring pose pairs (E, 2), see :func:`grid_edges`."""
        return grid_edges(self.shape)


def lazy_grid(
    bounds: ArrayLike,
    count: int | Sequence[int] | None = None,
    *,
    step: float | Sequence[float] | None = None,
    orientation: Any = None,
    orientations: Any = None,
) -> LazyGrid:
    """The grid of :func:`grid`, generated chunk by chunk by the sweep.

    Parameters are those of :func:`grid`; ``orientations`` may be the rotations of
    :func:`orientation_grid`, making a 6-D pose set (positions × orientations).

    Returns
    -------
    LazyGrid
        No positions array is built; a grid of any size sweeps in the memory of its
        results (use ``for_all_orientations`` / ``for_some_orientation`` of
        :func:`~polycdpr.workspace.sweep` to reduce them to the positions).

    Algorithm
    ---------
    The axes of :func:`grid`; the poses of a chunk by index arithmetic
    (:meth:`LazyGrid.chunk`).

    Examples
    --------
    >>> from polycdpr import workspace
    >>> g = workspace.lazy_grid([[0.0, 1.0], [0.0, 2.0]], [2, 3])
    >>> len(g), g.chunk(slice(2, 4))[0].tolist()
    (6, [[0.0, 2.0], [1.0, 0.0]])
    """
    axes = _axes(bounds, count, step)
    shape = tuple(int(a.shape[0]) for a in axes)
    Os = _orientation_axis(orientation, orientations)
    if Os is None:
        return LazyGrid(axes, shape, orientation)
    return LazyGrid(axes, (*shape, int(Os.shape[0])), None, Os)


def orientation_grid(
    bounds: ArrayLike,
    count: int | Sequence[int] | None = None,
    *,
    step: float | Sequence[float] | None = None,
) -> Array:
    """A regular grid of orientations: angles (1R2T) or roll-pitch-yaw rotations (3R3T).

    Parameters
    ----------
    bounds : array_like (1, 2) or (3, 2), or with counts (1, 3) / (3, 3)
        ``(lo, hi)`` of the angle (rad), or of roll, pitch and yaw (rad).
    count, step :
        As in :func:`grid`, per angle.

    Returns
    -------
    (K,) angles or (K, 3, 3) rotation matrices
        ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (:func:`polycdpr.robot.rotation_from_rpy`),
        in C order (roll slowest); pass them as ``orientations=`` of :func:`grid` or
        :func:`lazy_grid`.

    Algorithm
    ---------
    The axes of :func:`grid` over the angles, meshed, then rotation matrices.

    Examples
    --------
    >>> from polycdpr import workspace
    >>> workspace.orientation_grid([[-0.1, 0.1, 3]]).tolist()
    [-0.1, 0.0, 0.1]
    >>> workspace.orientation_grid([[0, 0], [0, 0], [-0.5, 0.5]], [1, 1, 5]).shape
    (5, 3, 3)
    """
    axes = _axes(bounds, count, step)
    if len(axes) not in (1, 3):
        raise InvalidInputError(
            f"bounds must give one angle (1R2T) or roll, pitch and yaw (3R3T), got "
            f"{len(axes)} ranges"
        )
    _check_grid_size(tuple(int(a.shape[0]) for a in axes))
    if len(axes) == 1:
        return axes[0]
    r, p, y = (g.reshape(-1) for g in np.meshgrid(*axes, indexing="ij"))
    return np.asarray(rotation_from_rpy(r, p, y), dtype=np.float64).reshape(-1, 3, 3)


@dataclass(frozen=True)
class _Poses:
    """A checked pose set: positions (N, dp), the orientation (None, one for all, or
    one per pose when ``batched_orientation``) and the grid it came from, if any."""

    positions: Array
    orientation: Any
    batched_orientation: bool
    grid: PoseGrid | None
    #: the writeable array behind read-only ``positions`` (a grid's), read by chunk()
    data: Array | None = None

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def chunk(self, rows: slice) -> tuple[Array, Any]:
        """Positions and orientation of the poses ``rows``."""
        ori = self.orientation[rows] if self.batched_orientation else self.orientation
        return (self.positions if self.data is None else self.data)[rows], ori


@dataclass(frozen=True)
class _LazyPoses:
    """The poses of a :class:`LazyGrid`, with the interface of :class:`_Poses`; no
    positions array (``positions`` is None)."""

    grid: LazyGrid
    positions: None = None

    def __len__(self) -> int:
        return len(self.grid)

    @property
    def orientation(self) -> Any:
        return self.grid.orientation

    @property
    def batched_orientation(self) -> bool:
        return self.grid.orientations is not None

    def chunk(self, rows: slice) -> tuple[Array, Any]:
        return self.grid.chunk(rows)


def _poses(robot: Robot, poses: Any) -> _Poses | _LazyPoses:
    if isinstance(poses, LazyGrid):
        check_robot("robot", robot)
        if poses.dp != int(robot.dp):
            raise InvalidInputError(
                f"poses: the grid has {poses.dp}-D positions but the robot's are "
                f"{int(robot.dp)}-D"
            )
        return _LazyPoses(poses)
    if isinstance(poses, PoseGrid):
        P, ori, g = poses.positions, poses.orientation, poses
    elif isinstance(poses, tuple) and len(poses) == 2:
        P, ori, g = poses[0], poses[1], None
    else:
        P, ori, g = poses, None, None
    check_robot("robot", robot)
    # a grid made by grid() was checked there: its positions are read in place
    data = None if g is None else _trusted_positions(g)
    if data is None:
        P = as_finite("poses", P)
    dp = int(robot.dp)
    # 0 poses is an empty sweep (empty results), like an empty batch of matrices
    if P.ndim != 2 or P.shape[1] != dp:
        raise InvalidInputError(
            f"poses must be a PoseGrid, positions (N, {dp}) or a tuple (positions, "
            f"orientation); got positions of shape {P.shape}"
        )
    N = P.shape[0]
    batched = False
    if ori is not None:
        arr = np.asarray(ori) if not hasattr(ori, "as_matrix") else ori.as_matrix()
        batched = arr.ndim in (1, 3)
        if batched and arr.shape[0] != N:
            raise InvalidInputError(
                f"poses: {N} positions but {arr.shape[0]} orientations (no silent broadcast)"
            )
        ori = arr
    return _Poses(P, ori, batched, g, data)
