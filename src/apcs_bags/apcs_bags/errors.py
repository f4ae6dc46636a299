"""The errors of apcs_bags."""

from apcs_common.errors import ApcsError


class BagError(ApcsError, ValueError):
    """A bag cannot be written or read (its message is one line)."""
