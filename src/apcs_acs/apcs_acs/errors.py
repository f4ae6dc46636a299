"""Errors of the attitude control core.

Every error names the value, what was expected and where it came from. Each class subclasses
:class:`apcs_common.errors.ApcsError` (so that ``run_node`` reports it at start-up and exits
with status 2) and the matching built-in, so that callers who do not know apcs can catch it.
"""

from apcs_common.errors import ApcsError


class ParameterError(ApcsError, ValueError):
    """A controller parameter set is malformed or out of range."""


class MeasurementError(ApcsError, ValueError):
    """A measurement has the wrong shape (non-finite values are not errors: they are missing)."""
