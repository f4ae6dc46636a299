"""Errors of apcs_structures: each names the value, what was expected and where it came from."""

from apcs_dynamics.errors import ModalDataError, ParameterError


class FEModelError(ParameterError):
    """A frame model is malformed (bad node index, zero-length element, bad section...)."""


class FEDataError(ModalDataError):
    """Imported or computed FE modal data is inconsistent (sizes, normalisation, rigid modes)."""


class SolverError(FEDataError):
    """An external FE solver (CalculiX) failed or wrote output that cannot be read."""


__all__ = ['FEModelError', 'FEDataError', 'SolverError', 'ModalDataError', 'ParameterError']
