"""Errors of the attitude control core.

Every error names the value, what was expected and where it came from. Each class subclasses
:class:`apcs_common.errors.ApcsError` (so that ``run_node`` reports it at start-up and exits
with status 2) and the matching built-in, so that callers who do not know apcs can catch it.
"""

from apcs_common.errors import ApcsError, ParameterError  # the one ParameterError class


class MeasurementError(ApcsError, ValueError):
    """A measurement has the wrong shape (non-finite values are not errors: they are missing)."""

__all__ = ["ApcsError", "MeasurementError", "ParameterError"]
