"""Errors of the dynamics core.

Every error names the value, what was expected and where it came from. Each class also
subclasses the matching built-in so that callers who do not know apcs can still catch it.
"""


from apcs_common.errors import ApcsError  # one base class for every apcs package


class ParameterError(ApcsError, ValueError):
    """A parameter file or parameter set is malformed or physically inconsistent."""


class ModalDataError(ParameterError):
    """FE modal data (nodes, mass matrix, mode shapes) is inconsistent."""


class ModelError(ApcsError, ValueError):
    """A model was used in a way it does not support (unknown channel, wrong state size)."""
