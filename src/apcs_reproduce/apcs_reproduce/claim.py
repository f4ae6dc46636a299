"""One row of the reproduction report: a statement of the paper, our figure, the verdict."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass
class Claim:
    """One checked statement of the paper.

    Attributes:
        id: short stable key, e.g. 'fig5.convergence'.
        figure: where in the paper, e.g. 'Fig. 5', 'Eq. 17', 'Table 3'.
        paper: the paper's statement, with its number where it gives one.
        ours: our figure, in words with numbers, e.g. 'max |H - H_inf| / |H_inf| = 3e-4 at
            E_R = 1e4'.
        agrees: True when ours supports the paper's statement within ``tolerance``.
        tolerance: the criterion used for ``agrees``, in words.
        reason: when it does not agree (or agrees only in part), why; else ''.
        values: the numbers behind ``ours`` (JSON-serialisable: floats, lists, strings).
        plots: file names of the PNGs (relative to the output directory).
    """

    id: str
    figure: str
    paper: str
    ours: str
    agrees: bool
    tolerance: str
    reason: str = ''
    values: dict[str, Any] = field(default_factory=dict)
    plots: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)
