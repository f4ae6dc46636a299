"""Errors shared by the apcs nodes."""


class ApcsError(Exception):
    """Base class of every error raised by apcs nodes."""


class ConfigurationError(ApcsError, ValueError):
    """A node or system configuration is malformed."""


class LockstepError(ApcsError, RuntimeError):
    """A message breaks the lock-step rule (stamp off the tick grid, in the past)."""
