"""The cable robot model: geometry, wrench matrix and Jacobian over batches of poses.

Every quantity follows Section 2 of Lessanibahri, Gouttefarde, Caro and Cardou,
"Twist feasibility analysis of cable-driven parallel robots", CableCon 2017 (the seed paper):
eq. (1) the cable vectors, eq. (2) the unit vectors, eq. (4) the wrench matrix,
eq. (5)-(6) the Jacobian ``J = -W^T``.

(Over 600 lines on purpose: the batched kernels, the checks of a robot's
definition and the per-pose sanity checks share the validated state of one class.)
"""

from __future__ import annotations

import unicodedata
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polycdpr import tolerance
from polycdpr._validation import as_finite, as_matrix, as_real, as_vector
from polycdpr.errors import (
    InvalidInputError,
    NumericalError,
    OutsideFrameWarning,
    ZeroLengthCableError,
)
from polycdpr.robot import dynamics as _dyn
from polycdpr.robot.patterns import MotionPattern, get_pattern
from polycdpr.robot.rotations import (
    as_rotation_matrices,
    check_rotation_entries,
    check_rotation_matrices,
)

__all__ = ["CHUNK", "CableRobot"]

Array = NDArray[np.float64]

#: poses processed per block in the batched kernels; chosen by measurement
#: (benchmarks/bench_robot.py) so that a block's temporaries stay in cache
CHUNK: int = 2048


def _limits(name: str, value: Any, m: int, *, nonnegative: bool) -> Array | None:
    if value is None:
        return None
    arr = as_finite(name, value)
    if arr.shape != (m, 2):
        raise InvalidInputError(
            f"{name} must have shape (m, 2) = ({m}, 2) (one (lo, hi) row per cable), "
            f"got shape {arr.shape}"
        )
    bad = np.flatnonzero(arr[:, 0] > arr[:, 1])
    if bad.size:
        i = int(bad[0])
        raise InvalidInputError(
            f"{name}: cable {i + 1} has lo > hi ({float(arr[i, 0]):g} > {float(arr[i, 1]):g})"
        )
    if nonnegative:
        bad = np.flatnonzero(arr[:, 0] < 0.0)
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(
                f"{name}: cable {i + 1} has a negative lower tension {arr[i, 0]!r}; "
                "cables can only pull (tensions are >= 0)"
            )
    arr.setflags(write=False)
    return arr


def _readonly(arr: Array) -> Array:
    arr.setflags(write=False)
    return arr


class CableRobot:
    """A cable-driven parallel robot with fixed exit points and massless, rigid cables.

    Parameters
    ----------
    exit_points : array_like (m, dp)
        Cable exit points ``a_i`` in the base frame (rows), in metres.
    attachment_points : array_like (m, dp), optional
        Platform attachment points ``b_i`` in the platform frame, in metres.
        Zeros (a point mass) by default.
    motion_pattern : {"2T", "1R2T", "3T", "3R3T"}, optional
        See :mod:`polycdpr.robot.patterns`.  By default inferred from ``dp``
        and the attachment points: ``"2T"``/``"3T"`` when every ``b_i`` is
        zero, ``"1R2T"``/``"3R3T"`` otherwise.
    velocity_limits : array_like (m, 2), optional
        Per-cable ``(lo, hi)`` limits of the cable velocity ``l̇_i`` in m/s.
        **Sign convention:** ``l̇_i > 0`` means the cable lengthens (unwinds
        from its winch), ``l̇_i < 0`` that it shortens (winds in).
    tension_limits : array_like (m, 2), optional
        Per-cable ``(lo, hi)`` tension limits in N, with ``0 <= lo <= hi``.
        **Sign convention:** a tension is positive when the cable pulls the
        platform towards its exit point (force ``τ_i d_i``).
    name, source, citation : str
        Identification of the robot and where its numbers come from.
    mass : float, optional
        Platform mass in kg (needed by :meth:`gravity_wrench`).
    com : array_like (dp,), optional
        Centre of mass in the platform frame, in metres (the origin by default).
    inertia : array_like (3, 3) or float, optional
        Inertia tensor about the centre of mass, in the platform frame, kg·m²
        (3R3T); the scalar ``I_zz`` for 1R2T; not allowed for point-mass
        patterns.  Checked: symmetric, positive semi-definite, principal moments
        satisfying the triangle inequalities.  Needed (with ``mass``) by
        :meth:`mass_matrix` and :meth:`bias_wrench`.
    assumptions : sequence of str
        Numbers that are not from the source (e.g. a chosen velocity limit).
    workspace_bounds : array_like (dp, 2), optional
        A ``(lo, hi)`` box of positions of interest, per coordinate, in metres.
    length_limits : array_like (m, 2), optional
        Per-cable ``(lo, hi)`` cable lengths in m, ``0 <= lo <= hi`` (the cable
        on the drum, the workspace of the winch); see :meth:`length_feasible`.
    under_constrained : bool
        Must be True for a robot with fewer cables than degrees of freedom
        (``m < n``): such a robot cannot hold or move its platform in every
        direction, so it is refused unless meant (and says so in :meth:`describe`).

    Notes
    -----
    Poses: a position is an array (dp,) or a batch (N, dp) (rows).  The
    orientation is ``None`` for ``2T``/``3T`` (passing one is an error); an
    angle in rad (scalar or (N,)) about z for ``1R2T``; a rotation matrix
    (3, 3), a batch (N, 3, 3) or a :class:`scipy.spatial.transform.Rotation`
    for ``3R3T``; for both, ``None`` means the reference orientation (angle 0,
    identity).  Rotation matrices are checked (orthonormal within ``tol``,
    det = +1).  A single orientation with N
    positions means a constant orientation; otherwise N must agree (no silent
    broadcast).  A single position gives unbatched results, a batch (N, dp)
    gives results with N first.

    The twist is ``t = [ṗ, ω]`` with the angular velocity ``ω`` in the base
    frame (a scalar rate about z for ``1R2T``); ``l̇ = J t``.  The wrench is
    ``[f, μ]`` with the moment about the platform origin, in the base frame;
    static equilibrium is ``W τ + w_e = 0`` (eq. (3)), ``w_e`` e.g. from
    :meth:`gravity_wrench`.
    """

    def __init__(
        self,
        exit_points: ArrayLike,
        attachment_points: ArrayLike | None = None,
        motion_pattern: str | MotionPattern | None = None,
        velocity_limits: ArrayLike | None = None,
        tension_limits: ArrayLike | None = None,
        *,
        name: str = "cable robot",
        source: str = "",
        citation: str = "",
        mass: float | None = None,
        com: ArrayLike | None = None,
        assumptions: Sequence[str] = (),
        workspace_bounds: ArrayLike | None = None,
        inertia: ArrayLike | float | None = None,
        length_limits: ArrayLike | None = None,
        under_constrained: bool = False,
    ) -> None:
        a = as_matrix("exit_points", exit_points)
        m, dp = a.shape
        if m < 1:
            raise InvalidInputError("exit_points must hold at least one cable exit point")
        if attachment_points is None:
            b = np.zeros_like(a)
        else:
            b = as_matrix("attachment_points", attachment_points)
            if b.shape[0] != m:
                raise InvalidInputError(
                    f"attachment_points must have one row per cable: exit_points has {m} "
                    f"rows, attachment_points {b.shape[0]}"
                )
            if b.shape[1] != dp:
                raise InvalidInputError(
                    f"attachment_points must have {dp} columns like exit_points, "
                    f"got shape {b.shape}"
                )
        if motion_pattern is None:
            if dp not in (2, 3):
                raise InvalidInputError(
                    f"exit_points must have 2 (planar) or 3 (spatial) columns, got {dp}"
                )
            motion_pattern = ("2T", "3T")[dp - 2] if not b.any() else ("1R2T", "3R3T")[dp - 2]
        pattern = get_pattern(motion_pattern)
        if dp != pattern.dp:
            raise InvalidInputError(
                f"exit_points must have {pattern.dp} columns for motion pattern "
                f"{pattern.name!r}, got shape {a.shape}"
            )
        if not isinstance(under_constrained, (bool, np.bool_)):
            raise InvalidInputError(
                f"under_constrained must be True or False, got {under_constrained!r}"
            )
        if m < pattern.n and not under_constrained:
            raise InvalidInputError(
                f"exit_points: {m} cable(s) for {pattern.n} degrees of freedom "
                f"({pattern.name}): with fewer cables than DOF the platform cannot be held "
                "in every direction and no pose is fully feasible; pass "
                "under_constrained=True if this robot is under-constrained on purpose"
            )
        if m >= pattern.n and under_constrained:
            raise InvalidInputError(
                f"under_constrained=True but the robot has m = {m} cables for n = "
                f"{pattern.n} DOF (m >= n is not under-constrained)"
            )
        self._under_constrained = bool(under_constrained)
        self._pattern = pattern
        self._scale = float(max(np.abs(a).max(), np.abs(b).max(), tolerance.TINY))
        # coincident exit points: all pairwise distances, m is small
        diff = a[:, None, :] - a[None, :, :]
        dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
        dist[np.diag_indices(m)] = np.inf
        flat = np.unravel_index(np.argmin(dist), dist.shape)
        if dist[flat] <= tolerance.threshold(tolerance.rtol(), self._scale):
            i, j = sorted((int(flat[0]), int(flat[1])))
            raise InvalidInputError(
                f"exit_points: cables {i + 1} and {j + 1} have coincident exit points {a[i]}"
            )
        self._a = _readonly(a)
        self._b = _readonly(b)
        self._aT = _readonly(np.ascontiguousarray(a.T))
        self._bT = _readonly(np.ascontiguousarray(b.T))
        if dp == 3:
            # kron(I3, b): row (i, cable) picks R[i, :] . b_cable out of R's 9 entries
            self._kron_b = _readonly(np.asarray(np.kron(np.eye(3), b), dtype=np.float64))
        self._velocity_limits = _limits("velocity_limits", velocity_limits, m, nonnegative=False)
        self._tension_limits = _limits("tension_limits", tension_limits, m, nonnegative=True)
        self._length_limits = _limits("length_limits", length_limits, m, nonnegative=False)
        if self._length_limits is not None and (self._length_limits[:, 0] < 0.0).any():
            i = int(np.flatnonzero(self._length_limits[:, 0] < 0.0)[0])
            raise InvalidInputError(
                f"length_limits: cable {i + 1} has a negative lower length "
                f"{float(self._length_limits[i, 0])!r} m"
            )
        for label, text in (("name", name), ("source", source), ("citation", citation)):
            if not isinstance(text, str):
                raise InvalidInputError(f"{label} must be a string, got {type(text).__name__}")
        self.name = name
        self.source = source
        self.citation = citation
        if isinstance(assumptions, str) or not all(isinstance(s, str) for s in assumptions):
            raise InvalidInputError("assumptions must be a sequence of strings")
        self.assumptions: tuple[str, ...] = tuple(assumptions)
        if mass is None:
            self._mass: float | None = None
        else:
            mv = as_finite("mass", mass, ndim=0)
            if mv <= 0.0:
                raise InvalidInputError(f"mass must be positive, got {float(mv)!r}")
            self._mass = float(mv)
        self._com = None if com is None else _readonly(as_vector("com", com, dp))
        self._inertia = _dyn.check_inertia(inertia, pattern.orientation)
        if workspace_bounds is None:
            self._workspace_bounds: Array | None = None
        else:
            wb = as_finite("workspace_bounds", workspace_bounds)
            if wb.shape != (dp, 2):
                raise InvalidInputError(
                    f"workspace_bounds must have shape (dp, 2) = ({dp}, 2), got {wb.shape}"
                )
            if (wb[:, 0] > wb[:, 1]).any():
                raise InvalidInputError("workspace_bounds: a coordinate has lo > hi")
            self._workspace_bounds = _readonly(wb)

    # ------------------------------------------------------------------ properties
    @property
    def pattern(self) -> MotionPattern:
        """The :class:`~polycdpr.robot.patterns.MotionPattern`."""
        return self._pattern

    @property
    def motion_pattern(self) -> str:
        """The motion pattern's name: ``"2T"``, ``"1R2T"``, ``"3T"`` or ``"3R3T"``."""
        return self._pattern.name

    @property
    def n(self) -> int:
        """Degrees of freedom."""
        return self._pattern.n

    @property
    def m(self) -> int:
        """Number of cables."""
        return int(self._a.shape[0])

    @property
    def dp(self) -> int:
        """Dimension of positions (2 planar, 3 spatial)."""
        return self._pattern.dp

    @property
    def exit_points(self) -> Array:
        """Exit points ``a_i``, (m, dp), base frame (read-only)."""
        return self._a

    @property
    def attachment_points(self) -> Array:
        """Attachment points ``b_i``, (m, dp), platform frame (read-only)."""
        return self._b

    @property
    def velocity_limits(self) -> Array | None:
        """(m, 2) cable velocity limits ``(lo, hi)`` in m/s, or None."""
        return self._velocity_limits

    @property
    def tension_limits(self) -> Array | None:
        """(m, 2) cable tension limits ``(lo, hi)`` in N, or None."""
        return self._tension_limits

    @property
    def length_limits(self) -> Array | None:
        """(m, 2) cable length limits ``(lo, hi)`` in m, or None."""
        return self._length_limits

    @property
    def under_constrained(self) -> bool:
        """True for a robot with fewer cables than DOF (``m < n``), built on purpose
        with ``under_constrained=True``; its analyses cannot reach every direction."""
        return self._under_constrained

    @property
    def mass(self) -> float | None:
        """Platform mass in kg, or None."""
        return self._mass

    @property
    def com(self) -> Array | None:
        """Centre of mass in the platform frame (dp,), or None (the origin)."""
        return self._com

    @property
    def inertia(self) -> Array | None:
        """Inertia about the centre of mass, platform frame: (3, 3) (3R3T) or (1, 1)
        ``[[I_zz]]`` (1R2T), kg·m², read-only; or None."""
        return self._inertia

    @property
    def workspace_bounds(self) -> Array | None:
        """(dp, 2) box of positions of interest, or None."""
        return self._workspace_bounds

    @property
    def frame_bounds(self) -> Array:
        """(dp, 2) bounding box ``(lo, hi)`` of the exit points, per coordinate."""
        return np.stack([self._a.min(axis=0), self._a.max(axis=0)], axis=1)

    # ------------------------------------------------------------------ poses
    def _poses(
        self, position: ArrayLike, orientation: Any, tol: float | None
    ) -> tuple[Array, Array | None, bool]:
        """Validated positions (N, dp), orientation data and whether single.

        Orientation data: None (translation only, or identity); (N|1,) angles
        for 1R2T; (N|1, 3, 3) rotation matrices for 3R3T.  Rotation matrices
        are checked later, block by block, while they are in cache.
        """
        dp = self.dp
        tolerance.rtol(tol)  # a bad tol is refused even where no check uses it
        P = as_real("position", position)
        if P.ndim == 1:
            if P.shape[0] != dp:
                raise InvalidInputError(
                    f"position must have length {dp} for motion pattern "
                    f"{self.motion_pattern!r}, got shape {P.shape}"
                )
            P = P[None]
            single = True
        elif P.ndim == 2 and P.shape[1] == dp:
            single = False
        else:
            raise InvalidInputError(
                f"position must have shape ({dp},) or (N, {dp}) (positions are rows) for "
                f"motion pattern {self.motion_pattern!r}, got shape {P.shape}"
            )
        if not np.isfinite(P).all():
            bad = int(np.flatnonzero(~np.isfinite(P).all(axis=1))[0])
            raise InvalidInputError(f"position must be finite: pose {bad} is not")
        N = P.shape[0]
        kind = self._pattern.orientation
        rot: Array | None
        if kind == "none":
            if orientation is not None:
                raise InvalidInputError(
                    f"orientation must be None for motion pattern {self.motion_pattern!r} "
                    "(the platform only translates)"
                )
            return P, None, single
        if orientation is None:
            return P, None, single
        if kind == "angle":
            rot = as_real("orientation", orientation, what="an angle or angles (rad)")
            if rot.ndim > 1:
                raise InvalidInputError(
                    f"orientation must be an angle (scalar) or a batch of angles (N,) for "
                    f"motion pattern '1R2T', got shape {rot.shape}"
                )
            if not np.isfinite(rot).all():
                raise InvalidInputError("orientation must be finite")
            rsingle = rot.ndim == 0
            rot = rot.reshape(-1)
        else:
            rot, rsingle = as_rotation_matrices(orientation, "orientation", tol, check=False)
        if not rsingle:
            if single:
                raise InvalidInputError(
                    f"orientation is a batch of {rot.shape[0]} but position is a single "
                    f"point: pass positions of shape (N, {dp})"
                )
            if rot.shape[0] != N:
                raise InvalidInputError(
                    f"position and orientation must have the same number of poses, got "
                    f"{N} positions and {rot.shape[0]} orientations"
                )
        return P, rot, single

    def _orientation_count(self, orientation: Any) -> int | None:
        """The batch size of an orientation, None for a single one (or none)."""
        kind = self._pattern.orientation
        if orientation is None or kind == "none":
            return None
        if kind == "angle":
            shape = np.shape(orientation)
            return int(shape[0]) if len(shape) == 1 else None
        mat, single = as_rotation_matrices(orientation, "orientation", check=False)
        return None if single else int(mat.shape[0])

    # The kernels work on blocks of k poses in a "poses last" layout, e.g. (dp, m, k):
    # every elementwise operation then runs over contiguous length-k rows instead of
    # numpy looping over tiny (m, dp) inner dimensions, ``R b`` for a block is one
    # GEMM, and the block's buffers are allocated once per call and reused (fresh
    # large arrays cost page faults).  Results are transposed to "poses first" once,
    # when written to the output (a plain 2-D transpose of (n m, k)).
    def _run(self, what: str, position: ArrayLike, orientation: Any, tol: float | None) -> Array:
        P, rot, single = self._poses(position, orientation, tol)
        if what in ("wrench", "jacobian"):
            self._warn_outside_frame(P, tol)
        N = P.shape[0]
        n, m, dp = self.n, self.m, self.dp
        shapes = {
            "vectors": (N, m, dp),
            "lengths": (N, m),
            "units": (N, m, dp),
            "wrench": (N, n, m),
            "jacobian": (N, m, n),
        }
        out = np.empty(shapes[what])
        rb_const = None if rot is not None else self._bT[:, :, None]
        if rot is not None and rot.shape[0] == 1:
            # a constant orientation: R b once, checked once
            rb_const = self._rb_block(rot, 1, tol, 0, None)
        bufs: dict[str, Array] = {}
        for start in range(0, N, CHUNK):
            stop = min(start + CHUNK, N)
            k = stop - start
            if bufs.get("lv", np.empty((0, 0, 0))).shape[2] != k:
                bufs = {
                    "lv": np.empty((dp, m, k)),
                    "pt": np.empty((dp, k)),
                    "sq": np.empty((m, k)),
                    "tmp": np.empty((m, k)),
                    "rb": np.empty((dp * m, k)),
                    "rt": np.empty((9 if dp == 3 else 1, k)),
                    "w": np.empty((n * m, k)),
                }
            if rb_const is None:
                assert rot is not None
                rb = self._rb_block(rot[start:stop], k, tol, start, bufs)
            else:
                rb = rb_const
            lv = bufs["lv"]
            pt = bufs["pt"]
            np.copyto(pt, P[start:stop].T)
            np.subtract(self._aT[:, :, None], pt[:, None, :], out=lv)
            lv -= rb
            if what == "vectors":
                out[start:stop] = lv.transpose(2, 1, 0)
                continue
            sq, tmp = bufs["sq"], bufs["tmp"]
            np.multiply(lv[0], lv[0], out=sq)
            for c in range(1, dp):
                np.multiply(lv[c], lv[c], out=tmp)
                sq += tmp
            if what == "lengths":
                np.sqrt(sq, out=sq)
                out[start:stop] = sq.T
                continue
            if not sq.max() < np.inf:  # overflow: 1/|l| would be 0, a direction of zeros
                i, j = np.unravel_index(np.argmax(~np.isfinite(sq)), sq.shape)
                raise NumericalError(f"the length of cable {int(i)} at the position "
                                     f"{P[start + int(j)].tolist()} overflows float64")
            thr = float(tolerance.threshold(tolerance.rtol(tol), self._scale))
            if sq.min() <= thr * thr:
                i, j = np.unravel_index(np.argmin(sq), sq.shape)
                raise ZeroLengthCableError("position", int(j) + start, int(i))
            np.sqrt(sq, out=sq)
            np.divide(1.0, sq, out=sq)
            if what == "units":
                lv *= sq
                out[start:stop] = lv.transpose(2, 1, 0)
                continue
            # W poses-last: rows (n, m) for "wrench", (m, n) for "jacobian", so that
            # the final write is a 2-D transpose; V is the (n, m, k) view either way
            w = bufs["w"]
            V = w.reshape(n, m, k) if what == "wrench" else w.reshape(m, n, k).transpose(1, 0, 2)
            d = V[:dp]
            np.multiply(lv, sq, out=d)
            kind = self._pattern.orientation
            rbk = np.broadcast_to(rb, (dp, m, k))
            if kind == "angle":
                # planar moment: z-component of (R b) x d
                np.multiply(rbk[0], d[1], out=V[2])
                np.multiply(rbk[1], d[0], out=tmp)
                V[2] -= tmp
            elif kind == "rotation":
                for c, (u, v) in enumerate(((1, 2), (2, 0), (0, 1))):
                    np.multiply(rbk[u], d[v], out=V[3 + c])
                    np.multiply(rbk[v], d[u], out=tmp)
                    V[3 + c] -= tmp
            dest = out[start:stop].reshape(k, n * m)
            if what == "wrench":
                np.copyto(dest, w.T)
            else:
                np.negative(w.T, out=dest)
        return out[0] if single else out

    def _warn_outside_frame(self, P: Array, tol: float | None) -> None:
        """One :class:`OutsideFrameWarning` for the poses of ``P`` (N, dp) outside the
        frame (see the warning's docstring), within the tolerance of the geometry."""
        slack = float(tolerance.threshold(tolerance.rtol(tol), self._scale))
        lo = self._a.min(axis=0)
        hi = self._a.max(axis=0)
        # the frame stands on the ground: a suspended robot's exit points are all near
        # the ceiling, and its workspace lies below them
        lo[-1] = min(lo[-1], 0.0)
        if self._workspace_bounds is not None:
            lo = np.minimum(lo, self._workspace_bounds[:, 0])
            hi = np.maximum(hi, self._workspace_bounds[:, 1])
        outside = ((P < lo - slack) | (P > hi + slack)).any(axis=1)
        count = int(np.count_nonzero(outside))
        if count:
            i = int(np.flatnonzero(outside)[0])
            box = " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi, strict=True))
            warnings.warn(
                f"{self.name}: {count} of {P.shape[0]} pose(s) outside the frame {box} m "
                f"(first: pose {i}, position {P[i].tolist()})",
                OutsideFrameWarning,
                stacklevel=4,
            )

    def length_feasible(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> tuple[NDArray[np.bool_], list[str]]:
        """Whether every cable length is within :attr:`length_limits`, and why not.

        Returns ``(feasible, reasons)``: ``feasible`` is (N,) bool (a 0-d array
        for a single pose) and ``reasons`` a list of one string per pose, empty
        where feasible, else naming the cable (from 1) furthest outside its
        limits, its length and the limit it breaks.  A length within
        ``rtol(tol)`` of a limit (relative to the robot's size) counts as inside.

        Raises ``InvalidInputError`` for a robot without length limits.

        Algorithm
        ---------
        Cable lengths ``||a_i - p - R b_i||`` (eq. (1) of the seed paper), batched,
        compared with the limits per cable; the excess over the tightest limit
        picks the cable reported.

        Examples
        --------
        >>> robot = CableRobot([[0, 0], [2, 0], [2, 2], [0, 2]],
        ...                    length_limits=[[0.5, 2.0]] * 4)
        >>> ok, why = robot.length_feasible([[1.0, 1.0], [0.1, 0.1]])
        >>> ok.tolist(), why[1].split(":")[0]
        ([True, False], 'cable 3 too long')
        """
        if self._length_limits is None:
            raise InvalidInputError(
                f"robot {self.name!r} has no length limits: length_feasible needs "
                "CableRobot(length_limits=...) or length_limits in the robot file"
            )
        lengths = np.asarray(self.cable_lengths(position, orientation, tol=tol))
        single = lengths.ndim == 1
        L = lengths.reshape(-1, self.m)
        slack = float(tolerance.threshold(tolerance.rtol(tol), self._scale))
        lo, hi = self._length_limits[:, 0], self._length_limits[:, 1]
        excess = np.maximum(lo - L, L - hi)
        ok: NDArray[np.bool_] = np.asarray((excess <= slack).all(axis=1), dtype=np.bool_)
        reasons = [""] * L.shape[0]
        # strings only for the infeasible poses, for people to read
        for k in np.flatnonzero(~ok).tolist():
            c = int(np.argmax(excess[k]))
            short = L[k, c] < lo[c]
            reasons[k] = (
                f"cable {c + 1} too {'short' if short else 'long'}: length {L[k, c]:.6g} m "
                f"{'<' if short else '>'} {'lower' if short else 'upper'} limit "
                f"{(lo if short else hi)[c]:g} m"
            )
        return (ok.reshape(()) if single else ok), reasons

    def _rb_block(
        self, r: Array, k: int, tol: float | None, offset: int, bufs: dict[str, Array] | None
    ) -> Array:
        """``R b_i`` poses-last (dp, m, k) for the orientations ``r`` of a block."""
        bT = self._bT
        m = bT.shape[1]
        rb = np.empty((self.dp * m, k)) if bufs is None else bufs["rb"]
        rb3 = rb.reshape(self.dp, m, k)
        if self._pattern.orientation == "angle":
            c, s = np.cos(r), np.sin(r)
            bx, by = bT[0][:, None], bT[1][:, None]
            np.multiply(bx, c, out=rb3[0])
            rb3[0] -= by * s
            np.multiply(bx, s, out=rb3[1])
            rb3[1] += by * c
            return rb3
        # the 9 entries as contiguous rows (9, k): a transposed copy is far cheaper
        # than letting BLAS and the check read a strided view
        rt = np.empty((9, k)) if bufs is None else bufs["rt"]
        np.copyto(rt, r.reshape(k, 9).T)
        check_rotation_entries(rt, "orientation", tol, offset=offset)
        # kron(I3, b) (3m, 9) @ entries (9, k): one GEMM for the block
        np.matmul(self._kron_b, rt, out=rb)
        return rb3

    # ------------------------------------------------------------------ geometry
    def cable_vectors(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> Array:
        """Cable vectors ``l_i = a_i - p - R b_i`` (eq. (1)), from ``B_i`` to ``A_i``.

        Returns (m, dp) for a single pose, (N, m, dp) for a batch (rows are cables).

        Algorithm
        ---------
        Eq. (1) of the seed paper, vectorised over blocks of :data:`CHUNK` poses
        (one GEMM for ``R b`` per block).
        """
        return self._run("vectors", position, orientation, tol)

    def cable_lengths(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> Array:
        """Cable lengths ``l_i = ||a_i - p - R b_i||``: (m,) or (N, m).

        A zero length is returned as such (it is a valid length); the methods
        that need a direction (unit vectors, W, J) raise on it.
        """
        return self._run("lengths", position, orientation, tol)

    def unit_vectors(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> Array:
        """Unit vectors ``d_i = l_i / l_i`` (eq. (2)), pointing from the platform to
        the exit point: (m, dp) or (N, m, dp).

        Raises ``InvalidInputError`` naming the pose where a cable has zero length.
        """
        return self._run("units", position, orientation, tol)

    def wrench_matrix(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> Array:
        """The wrench matrix ``W`` (eq. (4)): (n, m) or (N, n, m).

        Column i is ``[d_i; (R b_i) × d_i]`` (3R3T), ``[d_i; ((R b_i) × d_i)_z]``
        (1R2T) or ``d_i`` (2T, 3T).  ``W τ`` is the wrench (force, moment about
        the platform origin, base frame) the cables apply for tensions ``τ``.

        Raises ``InvalidInputError`` naming the pose where a cable has zero length,
        or where an orientation is not a rotation (``tol`` applies to that check).

        Algorithm
        ---------
        Eq. (1), (2), (4) of the seed paper in closed form, vectorised over
        blocks of :data:`CHUNK` poses so that the temporaries stay in cache.
        """
        return self._run("wrench", position, orientation, tol)

    def jacobian(
        self, position: ArrayLike, orientation: Any = None, *, tol: float | None = None
    ) -> Array:
        """The Jacobian ``J = -W^T`` (eq. (5)-(6)): (m, n) or (N, m, n), with ``l̇ = J t``.

        The twist ``t = [ṗ, ω]`` has the angular velocity in the base frame.

        Algorithm
        ---------
        Kineto-static duality, eq. (6) of the seed paper: each block's wrench
        matrices are computed in cache (poses last) and written transposed and
        negated.
        """
        return self._run("jacobian", position, orientation, tol)

    def gravity_wrench(
        self, position: ArrayLike | None = None, orientation: Any = None, *, g: float = 9.81
    ) -> Array:
        """The external wrench ``w_e`` of the platform weight, for ``W τ + w_e = 0`` (eq. (3)).

        Gravity acts along ``-z`` for spatial robots and along ``-y`` for
        planar ones, with magnitude ``g`` (m/s²).  The moment is about the
        platform origin, ``(R c) × (mass g)``, with ``c`` the centre of mass
        (only for 1R2T, its z-component, and 3R3T).

        Parameters
        ----------
        position : array_like (dp,) or (N, dp), optional
            Only its batch size matters (the weight does not depend on position);
            a batch gives an (N, n) result.
        orientation : optional
            As in :meth:`wrench_matrix`; the identity by default.
        g : float
            Gravitational acceleration, m/s².

        Returns
        -------
        ndarray (n,) or (N, n)
        """
        if self._mass is None:
            raise InvalidInputError(
                f"robot {self.name!r} has no mass: gravity_wrench needs CableRobot(mass=...)"
            )
        gv = float(as_finite("g", g, ndim=0))
        if gv < 0.0:
            raise InvalidInputError(
                f"g must be a non-negative magnitude (gravity acts along -{'zy'[3 - self.dp]}), "
                f"got {gv!r}"
            )
        dp = self.dp
        if position is None:
            count = self._orientation_count(orientation)
            position = np.zeros(dp) if count is None else np.zeros((count, dp))
        P, rot, single = self._poses(position, orientation, None)
        N = P.shape[0]
        out = np.zeros((N, self.n))
        weight = self._mass * gv
        out[:, dp - 1] = -weight
        com = np.zeros(dp) if self._com is None else self._com
        kind = self._pattern.orientation
        if kind != "none" and com.any():
            if rot is None:
                rc = np.broadcast_to(com, (1, dp))
            elif kind == "angle":
                c, s = np.cos(rot), np.sin(rot)
                rc = np.stack([c * com[0] - s * com[1], s * com[0] + c * com[1]], axis=1)
            else:
                check_rotation_matrices(rot, "orientation")
                rc = np.einsum("kij,j->ki", rot, com)
            if kind == "angle":
                # (rc_x, rc_y, 0) x (0, -w, 0) = (0, 0, -rc_x w)
                out[:, 2] = -rc[:, 0] * weight
            else:
                # (rc) x (0, 0, -w) = (-rc_y w, rc_x w, 0)
                out[:, 3] = -rc[:, 1] * weight
                out[:, 4] = rc[:, 0] * weight
        return out[0] if single else out

    # ------------------------------------------------------------------ dynamics
    def _rigid_body(
        self, position: ArrayLike | None, orientation: Any, what: str
    ) -> tuple[str, float, Array | None, Array | None, int, bool]:
        """``(kind, mass, r = R c (N, dp), R I Rᵀ, N, single)`` for the poses given."""
        if self._mass is None:
            raise InvalidInputError(
                f"robot {self.name!r} has no mass: {what} needs CableRobot(mass=...)"
            )
        kind = self._pattern.orientation
        if kind != "none" and self._inertia is None:
            raise InvalidInputError(
                f"robot {self.name!r} has no inertia: {what} of a rotating platform "
                f"({self.motion_pattern}) needs CableRobot(inertia=...)"
            )
        dp = self.dp
        if position is None:
            count = self._orientation_count(orientation)
            position = np.zeros(dp) if count is None else np.zeros((count, dp))
        P, rot, single = self._poses(position, orientation, None)
        N = P.shape[0]
        if kind == "none":
            return kind, self._mass, np.zeros((N, dp)), None, N, single
        assert self._inertia is not None
        if kind == "rotation" and rot is not None:
            check_rotation_matrices(rot, "orientation")
        com = np.zeros(dp) if self._com is None else self._com
        r, Ic = _dyn.base_frame_terms(kind, com, self._inertia, rot, N)
        return kind, self._mass, r, Ic, N, single

    def mass_matrix(self, position: ArrayLike | None = None, orientation: Any = None) -> Array:
        """The mass matrix ``M`` in the twist coordinates ``[v, ω]``: (n, n) or (N, n, n).

        ``M ṫ + b = w`` with ``w`` the total wrench on the platform (force, moment
        about the platform origin, base frame; see :meth:`bias_wrench`).  Only
        the orientation matters (and the batch size of ``position``).

        Algorithm
        ---------
        Newton-Euler equations about the platform origin,
        ``M = [[m 1, -m S(r)], [m S(r), I_c - m S(r)²]]`` with ``r = R c`` and
        ``I_c = R I Rᵀ`` (:mod:`polycdpr.robot.dynamics`; Featherstone 2008, ch. 2).
        """
        kind, mass, r, Ic, N, single = self._rigid_body(position, orientation, "mass_matrix")
        out = _dyn.mass_matrices(kind, mass, r, Ic, N)
        return out[0] if single else out

    def bias_wrench(
        self, position: ArrayLike | None = None, orientation: Any = None,
        twist: ArrayLike | None = None,
    ) -> Array:
        """The velocity-dependent wrench ``b`` of ``M ṫ + b = w``: (n,) or (N, n).

        ``b = [m ω × (ω × r), ω × (I_p ω)]`` (centripetal force of the centre of
        mass, gyroscopic moment about the platform origin), ``[-m ω² r, 0]`` for
        1R2T, zero for point-mass patterns.  Gravity is separate
        (:meth:`gravity_wrench`): the cables must supply
        ``W τ = M ṫ + b - w_g - w_e``.

        Parameters
        ----------
        position, orientation :
            As in :meth:`wrench_matrix` (only the orientation and batch size matter).
        twist : array_like (n,) or (N, n)
            ``[v, ω]``; only ``ω`` matters (zero by default).

        Algorithm
        ---------
        Newton-Euler about the platform origin (:mod:`polycdpr.robot.dynamics`).
        """
        kind, mass, r, Ic, N, single = self._rigid_body(position, orientation, "bias_wrench")
        omega = _dyn.angular_velocity(kind, twist, N, self.n)
        out = _dyn.bias_wrenches(kind, mass, r, Ic, omega)
        return out[0] if single else out

    def with_payload(self, mass: float, offset: ArrayLike | None = None) -> CableRobot:
        """This robot carrying a point-mass payload fixed to its platform.

        Parameters
        ----------
        mass : float
            The payload (kg, > 0).
        offset : array_like (dp,), optional
            Where it sits in the platform frame (m); the platform origin by default.

        Returns
        -------
        CableRobot
            A new robot with the combined mass, centre of mass and inertia, so that
            :meth:`gravity_wrench` includes the payload's weight and its moment
            ``(R offset) × (mass g)`` about the platform origin.

        Algorithm
        ---------
        Parallel-axis theorem, through :func:`polycdpr.dynamics.with_payload`.

        Examples
        --------
        >>> from polycdpr.robot import load_robot
        >>> r = load_robot("cogiro").with_payload(10.0, [0.0, 0.0, -0.5])
        >>> bool(r.mass > 10.0)
        True
        """
        # polycdpr.dynamics sits above the robot package (it imports it): a module-level
        # import here would be circular
        from polycdpr.dynamics import with_payload

        return with_payload(self, mass, offset)

    # ------------------------------------------------------------------ files and text
    def to_toml(self) -> str:
        """This robot as a TOML robot file (see :mod:`polycdpr.robot.files`)."""
        from polycdpr.robot.files import robot_to_toml

        return robot_to_toml(self)

    def describe(self) -> str:
        """A multi-line, human-readable summary (used by ``str(robot)``)."""
        lines = [
            f"{self.name}: {self.motion_pattern} cable robot, n = {self.n} DOF, m = {self.m} cables"
        ]
        if self.source:
            lines.append(f"  source:   {self.source}")
        if self.citation:
            lines.append(f"  citation: {self.citation}")
        if self._mass is not None:
            com = "" if self._com is None else f", centre of mass {self._com.tolist()} m"
            lines.append(f"  mass:     {self._mass:g} kg{com}")
        lo, hi = self.frame_bounds.T
        box = " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi, strict=True))
        lines.append(f"  frame:    {box} m")
        if self._under_constrained:
            lines.append(
                f"  UNDER-CONSTRAINED: m = {self.m} cables < n = {self.n} DOF; the platform "
                "cannot be held or moved in every direction"
            )
        # columns as wide as their widest cell, so that headers sit over their data
        cols: list[tuple[str, list[str]]] = [
            ("cable", [str(i + 1) for i in range(self.m)]),
            ("exit point a_i (m)", [_fmt(a) for a in self._a]),
            ("attachment b_i (m)", [_fmt(b) for b in self._b]),
        ]
        for title, lim in (("l̇ (m/s)", self._velocity_limits), ("τ (N)", self._tension_limits),
                           ("l (m)", self._length_limits)):
            if lim is not None:
                cols.append((title, [f"[{lo:g}, {hi:g}]" for lo, hi in lim]))
        widths = [max(_width(t), *(len(c) for c in cells)) for t, cells in cols]
        lines.append(
            ("  " + "  ".join(
                t + " " * (w - _width(t)) for (t, _), w in zip(cols, widths, strict=True)
            )).rstrip()
        )
        for i in range(self.m):
            cells = [cells[i].rjust(w) if k == 0 else cells[i].ljust(w)
                     for k, ((_, cells), w) in enumerate(zip(cols, widths, strict=True))]
            lines.append(("  " + "  ".join(cells)).rstrip())
        for note in self.assumptions:
            lines.append(f"  assumption: {note}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.describe()

    def __repr__(self) -> str:
        return f"CableRobot(name={self.name!r}, motion_pattern={self.motion_pattern!r}, m={self.m})"


def _width(text: str) -> int:
    """Columns the text takes on a terminal (a combining dot, as in l̇, takes none)."""
    return sum(1 for ch in text if not unicodedata.combining(ch))


def _fmt(v: Array) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"
