"""The exception hierarchy of polycdpr.

Every error the library raises on purpose is a :class:`PolycdprError`.  Bad
input is an :class:`InvalidInputError`, which is also a :class:`ValueError`
so that ``except ValueError`` keeps working for users who do not know our
names.  A solver or cdd that fails is a :class:`NumericalError`: it is never
read as "infeasible" or "not contained".
"""

from __future__ import annotations

__all__ = [
    "BackendDisagreement",
    "InvalidInputError",
    "NumericalError",
    "PolycdprError",
    "UnboundedError",
]


class PolycdprError(Exception):
    """Base class of every error raised by polycdpr."""


class InvalidInputError(PolycdprError, ValueError):
    """An argument is malformed: wrong shape, NaN/inf, mismatched dimensions.

    The message names the argument and says what is wrong with it.
    """


class UnboundedError(InvalidInputError):
    """A bounded set is required (e.g. for ``vertices``) but the set is unbounded."""


class NumericalError(PolycdprError, ArithmeticError):
    """A numerical method failed: an LP solver did not reach optimality, or cdd
    returned a representation that does not verify."""


class BackendDisagreement(PolycdprError, AssertionError):
    """Two feasibility backends gave different answers beyond tolerance.

    Attributes
    ----------
    results : dict
        ``{backend name: result}`` for every backend that ran.
    """

    def __init__(self, message: str, results: dict[str, object] | None = None) -> None:
        super().__init__(message)
        self.results = dict(results or {})
