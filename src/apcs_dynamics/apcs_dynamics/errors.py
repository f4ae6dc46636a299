"""Errors of the dynamics core.

Every error names the value, what was expected and where it came from. Each class also
subclasses the matching built-in so that callers who do not know apcs can still catch it.
"""


from apcs_common.errors import ApcsError, ParameterError  # one class for bad configuration


class ModalDataError(ParameterError):
    """FE modal data (nodes, mass matrix, mode shapes) is inconsistent."""


class ModelError(ApcsError, ValueError):
    """A model was used in a way it does not support (unknown channel, wrong state size)."""

__all__ = ["ApcsError", "ModalDataError", "ModelError", "ParameterError"]
