"""What twist and wrench feasibility share: result types and the backend registry.

:mod:`polycdpr.twist` and :mod:`polycdpr.wrench` are mirror images (kineto-static
duality, ``J = -Wᵀ``); both build on this module so that their results, their
backend mechanism and their cross-check behave identically.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from polycdpr.errors import BackendDisagreement, InvalidInputError

__all__ = [
    "BackendRegistry",
    "BatchFeasibility",
    "Feasibility",
    "Violation",
]


@dataclass(frozen=True)
class Violation:
    """One broken constraint.

    Attributes
    ----------
    constraint : int
        Index of the constraint: the cable (twist, box limits), the row of the
        ACVS H-representation, or the facet of the available wrench set.
    limit : str
        ``"max"`` or ``"min"`` for a box limit, ``"row"`` for a general
        inequality, ``"facet"`` for a facet of the AWS, ``"equality"`` for an
        equality constraint.
    point_index : int
        Index of the required twist/wrench (vertex of the required set).
    point : ndarray
        That required twist or wrench.
    excess : float
        By how much it breaks the constraint (positive), in the units of the margin.
    """

    constraint: int
    limit: str
    point_index: int
    point: NDArray[np.float64]
    excess: float

    def __str__(self) -> str:
        return (
            f"constraint {self.constraint} ({self.limit}) broken by required point "
            f"{self.point_index} {np.array2string(self.point, precision=4)} by {self.excess:.6g}"
        )


@dataclass(frozen=True)
class Feasibility:
    """The answer of a feasibility test at one pose; truthy when feasible.

    Attributes
    ----------
    feasible : bool
    margin : float
        Signed slack of the tightest constraint, in the units of the limits
        (positive: feasible with that much to spare; negative: violated by that much).
    violations : tuple of Violation
        Every (constraint, required point) pair that breaks feasibility, worst first.
    method : str
        The backend that computed the answer.
    """

    feasible: bool
    margin: float
    violations: tuple[Violation, ...] = ()
    method: str = ""

    def __bool__(self) -> bool:
        return bool(self.feasible)

    def __repr__(self) -> str:
        return (
            f"Feasibility(feasible={self.feasible}, margin={self.margin:.6g}, "
            f"violations={len(self.violations)}, method={self.method!r})"
        )


@dataclass(frozen=True)
class BatchFeasibility:
    """Feasibility over N poses: the same fields as :class:`Feasibility`, as arrays.

    Attributes
    ----------
    feasible : (N,) bool array
    margin : (N,) float array
    violations : (N, C) bool array or None
        ``violations[k, i]`` is True when constraint ``i`` is broken at pose ``k``
        (for some required point).
    method : str
    """

    feasible: NDArray[np.bool_]
    margin: NDArray[np.float64]
    violations: NDArray[np.bool_] | None = None
    method: str = ""

    def __len__(self) -> int:
        return int(self.feasible.shape[0])

    def __getitem__(self, k: int) -> Feasibility:
        return Feasibility(bool(self.feasible[k]), float(self.margin[k]), (), self.method)

    def __iter__(self) -> Iterator[Feasibility]:
        return (self[k] for k in range(len(self)))

    def __bool__(self) -> bool:
        raise TypeError(
            "the truth value of a BatchFeasibility is ambiguous; use .feasible.all() or .any()"
        )


Backend = Callable[..., Any]


@dataclass
class BackendRegistry:
    """Named, interchangeable feasibility backends.

    Every backend takes the same positional arguments (for twist:
    ``(J, rts, acvs, tol)``; for wrench: ``(W, rws, tensions, tol)``) and returns
    a :class:`Feasibility` (or :class:`BatchFeasibility` for a batch).
    """

    kind: str
    _backends: dict[str, Backend] = field(default_factory=dict)

    def register(self, name: str, function: Backend, *, replace: bool = False) -> None:
        """Add a backend under ``name`` (``replace=True`` to overwrite one)."""
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"backend name must be a non-empty string, got {name!r}")
        if not callable(function):
            raise InvalidInputError(f"backend {name!r} must be callable, got {function!r}")
        if name in self._backends and not replace:
            raise InvalidInputError(
                f"a {self.kind} backend named {name!r} exists already; pass replace=True"
            )
        self._backends[name] = function

    def get(self, name: str) -> Backend:
        """The backend called ``name``; a clear error lists the known ones."""
        try:
            return self._backends[name]
        except (KeyError, TypeError):
            raise InvalidInputError(
                f"method must be one of {sorted(self._backends)} for {self.kind} "
                f"feasibility, got {name!r}"
            ) from None

    def names(self) -> list[str]:
        """The registered backend names, in registration order."""
        return list(self._backends)

    def cross_check(
        self,
        results: dict[str, Feasibility],
        tol: float,
        scale: float,
        compare_margins: bool = True,
    ) -> dict[str, Feasibility]:
        """Raise :class:`BackendDisagreement` unless all ``results`` agree.

        Two verdicts disagree only when they differ and the margins are not both
        within ``tol * scale`` of zero (a pose on the boundary may go either way).
        With ``compare_margins`` the margins must also agree to ``tol * scale``.
        """
        band = tol * max(scale, 1e-300)
        items = list(results.items())
        ref_name, ref = items[0]
        for name, res in items[1:]:
            verdict_clash = bool(res) != bool(ref) and not (
                abs(res.margin) <= band and abs(ref.margin) <= band
            )
            margin_clash = compare_margins and abs(res.margin - ref.margin) > band
            if verdict_clash or margin_clash:
                detail = ", ".join(
                    f"{n}: feasible={bool(r)} margin={r.margin:.12g}" for n, r in items
                )
                raise BackendDisagreement(
                    f"{self.kind} backends {ref_name!r} and {name!r} disagree ({detail})",
                    dict(results),
                )
        return results
