"""Errors shared by every apcs package."""


class ApcsError(Exception):
    """Base class of every error raised by apcs nodes."""


class ConfigurationError(ApcsError, ValueError):
    """A node or system configuration is malformed."""


class ParameterError(ConfigurationError):
    """A parameter (of a node, a plant, a sensor, a controller) is malformed or out of range:
    the one class for bad configuration values, used by every package (each error names the
    parameter, its value and what was expected)."""


class LockstepError(ApcsError, RuntimeError):
    """A message breaks the lock-step rule (stamp off the tick grid, in the past)."""
