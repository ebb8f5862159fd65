"""The exception hierarchy is what users catch."""

from __future__ import annotations

from polycdpr import errors


def test_hierarchy() -> None:
    assert issubclass(errors.InvalidInputError, ValueError)
    assert issubclass(errors.InvalidInputError, errors.PolycdprError)
    assert issubclass(errors.UnboundedError, errors.InvalidInputError)
    assert issubclass(errors.NumericalError, errors.PolycdprError)
    assert not issubclass(errors.NumericalError, ValueError)
    exc = errors.BackendDisagreement("m", {"a": 1})
    assert exc.results == {"a": 1} and isinstance(exc, errors.PolycdprError)


def test_zero_length_cable_error_carries_the_pose() -> None:
    exc = errors.ZeroLengthCableError("poses", 7, 2)
    assert isinstance(exc, errors.InvalidInputError)
    assert (exc.argument, exc.pose, exc.cable) == ("poses", 7, 2)
    assert str(exc).startswith("poses: cable 3 has zero length at pose 7")
