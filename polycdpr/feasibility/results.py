"""The answers of a feasibility test: :class:`Feasibility` (one pose),
:class:`BatchFeasibility` (N poses) and the :class:`Violation` records.

Twist and wrench feasibility return the same types (they are the same engine seen
from the two sides of the kineto-static duality), so that sweeps, plots and the
command line read one kind of result.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["BatchFeasibility", "Feasibility", "Violation", "batch_of"]


@dataclass(frozen=True)
class Violation:
    """One broken constraint.

    Attributes
    ----------
    constraint : int
        Index of the constraint, counted from 0 as in the arrays: the cable (twist,
        box limits), the row of the ACVS H-representation, or the facet of the
        available wrench set; ``-1`` when the test that decided names no single
        constraint (a membership LP).  Text for a person (``str(v)``, the CLI)
        counts from 1: constraint 0 is "cable 1".
    limit : str
        ``"max"`` or ``"min"`` for a box limit, ``"row"`` for a general
        inequality, ``"facet"`` for a facet of the AWS, ``"equality"`` for an
        equality constraint, ``"membership"`` for a point outside a set tested
        without its facets.
    point_index : int
        Index of the required twist/wrench (vertex of the required set), ``-1``
        when the point is no listed vertex (e.g. a support point of an ellipsoid).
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
        # for a person, numbers count from 1 (cable 1 is constraint 0 of the arrays)
        what = {"max": "cable {} max limit", "min": "cable {} min limit", "row": "row {}",
                "facet": "facet {}", "equality": "equality {}"}.get(self.limit, "constraint {}")
        which = what.format(self.constraint + 1) if self.constraint >= 0 else \
            f"the limit set ({self.limit})"
        point = f"required point {self.point_index + 1}" if self.point_index >= 0 \
            else "a required point"
        return (f"{which} broken by {point} {np.array2string(self.point, precision=4)} "
                f"by {self.excess:.6g}")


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
    margin_kind : str
        What ``margin`` measures when it is not what the backend's registered kind
        says (e.g. ``"gauge"`` when a zonotope limit set was decided by membership
        LPs); empty for the backend's own kind.  Margins are compared only between
        results of the same kind.
    """

    feasible: bool
    margin: float
    violations: tuple[Violation, ...] = ()
    method: str = ""
    margin_kind: str = ""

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
    margin_kind : str
        As in :class:`Feasibility` (one kind for the whole batch).
    """

    feasible: NDArray[np.bool_]
    margin: NDArray[np.float64]
    violations: NDArray[np.bool_] | None = None
    method: str = ""
    margin_kind: str = ""

    def __len__(self) -> int:
        return int(self.feasible.shape[0])

    def __repr__(self) -> str:
        # counts and ranges, never the arrays: a batch holds one entry per pose
        N = len(self)
        margin = np.asarray(self.margin)
        parts = [f"poses={N}", f"feasible={int(np.count_nonzero(self.feasible))}/{N}"]
        if margin.size:
            parts.append(f"margin=[{margin.min() + 0.0:.4g}, {margin.max() + 0.0:.4g}]")
        parts.append("violations=None" if self.violations is None
                     else f"violations={tuple(np.shape(self.violations))}")
        metrics = getattr(self, "metrics", None)
        if metrics:
            parts.append("metrics={" + ", ".join(f"{k}: {tuple(np.shape(v))}"
                                                 for k, v in metrics.items()) + "}")
        parts.append(f"method={self.method!r}")
        return f"{type(self).__name__}({', '.join(parts)})"

    def __getitem__(self, k: int) -> Feasibility:
        return Feasibility(
            bool(self.feasible[k]), float(self.margin[k]), (), self.method, self.margin_kind
        )

    def __iter__(self) -> Iterator[Feasibility]:
        return (self[k] for k in range(len(self)))

    def __bool__(self) -> bool:
        raise TypeError(
            "the truth value of a BatchFeasibility is ambiguous; use .feasible.all() or .any()"
        )


def batch_of(results: Sequence[Feasibility], method: str, width: int | None = None
             ) -> BatchFeasibility:
    """One :class:`BatchFeasibility` from per-pose results.

    ``violations[k, i]`` is True when some violation of pose k names constraint
    ``i >= 0`` (a negative constraint, "no particular constraint", sets nothing);
    ``width`` is the number of constraints (default: the largest named, plus one).
    The batch's ``margin_kind`` is the results' common one (empty if they differ).
    """
    if width is None:
        width = max((v.constraint + 1 for r in results for v in r.violations), default=0)
    mask = np.zeros((len(results), width), dtype=bool)
    for k, r in enumerate(results):
        for v in r.violations:
            if v.constraint >= 0:
                mask[k, v.constraint] = True
    kinds = {r.margin_kind for r in results}
    return BatchFeasibility(
        np.array([bool(r) for r in results], dtype=bool),
        np.array([r.margin for r in results], dtype=np.float64),
        mask, method, kinds.pop() if len(kinds) == 1 else "mixed",
    )


def as_batch(res: Feasibility | BatchFeasibility) -> BatchFeasibility:
    """``res`` as a batch: unchanged if batched, else a batch of its one pose.

    A call on (N, m, n) arrays returns a :class:`BatchFeasibility`; this narrows the
    public functions' ``Feasibility | BatchFeasibility`` for code that passed a batch.
    """
    if isinstance(res, BatchFeasibility):
        return res
    return batch_of([res], res.method)
