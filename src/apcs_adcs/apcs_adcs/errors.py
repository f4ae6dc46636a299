"""Errors of the antenna drive controller.

Each names the value, what was expected and where it came from. They derive from
``apcs_common.errors`` so that ``apcs_common.ros.runner.run_node`` reports a bad parameter at
start-up as a configuration error (exit status 2), and from the matching built-in so that
callers who do not know apcs can still catch them.
"""

from apcs_common.errors import ApcsError, ParameterError  # the one ParameterError class


class MeasurementError(ApcsError, ValueError):
    """A measurement or command has the wrong shape (a non-finite value is not an error: it is
    a missing measurement, see ``controller.py``)."""


class DesignError(ApcsError, RuntimeError):
    """A design computation cannot be carried out on this plant (no crossover, no boom)."""


__all__ = ['ApcsError', 'DesignError', 'MeasurementError', 'ParameterError']
