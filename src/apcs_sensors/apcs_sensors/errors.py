"""Errors of the sensor models.

Every error names the value, what was expected and where it came from. The classes derive from
``apcs_common.errors`` so that the node runner (``apcs_common.ros.runner.run_node``) reports a
bad configuration at start-up and exits with status 2, and each also subclasses the matching
built-in so that callers who do not know apcs can still catch it.
"""

from apcs_common.errors import ApcsError, ParameterError  # the one ParameterError class


class SensorError(ApcsError):
    """Base class of the errors of this package."""


class MeasurementError(SensorError, ValueError):
    """A model was used against its contract (truth of the wrong size, a tick twice, no truth)."""

__all__ = ["ApcsError", "MeasurementError", "ParameterError", "SensorError"]
