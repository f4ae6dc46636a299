"""The one way numbers are written in the project's Markdown and text reports.

A report shows a number to its meaning, not to the 17 digits of a float (JSON keeps those):

- :func:`number`: 4 significant digits (trailing zeros dropped), 3 in scientific notation,
  which is used for a magnitude below 1e-3 or from 1e4 (``0.004508``, ``4.19e-05``, ``1.23e+05``);
- :func:`deg`: an angle in degrees to 3 significant digits (``0.00451 deg``, ``4.19e-05 deg``);
- :func:`seconds`: a time to the tick it was sampled on (``1.84 s`` at a 0.01 s tick);
- :func:`percent`: 2 decimals below 10 %, 1 above (``2.90 %``, ``12.5 %``);
- :func:`verdict`: a budget check as ``met`` or ``NOT met``.

A missing value (None, NaN) is written ``n/a`` by each of them.
"""

from __future__ import annotations

import math
from typing import Any

MISSING = 'n/a'


def _missing(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _strip(text: str) -> str:
    """Trailing zeros of a decimal fraction removed (``0.0500`` -> ``0.05``)."""
    return text.rstrip('0').rstrip('.') if '.' in text else text


def number(value: Any, unit: str = '', digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits (at most 3 in scientific notation, used for
    a magnitude below 1e-3 or from 1e4), then ``unit`` after a space if given."""
    if _missing(value):
        return MISSING
    if isinstance(value, bool):
        return str(value).lower()
    value = float(value)
    if math.isinf(value):
        text = '-inf' if value < 0 else 'inf'
    else:
        magnitude = abs(value)
        if magnitude and (magnitude < 1e-3 or magnitude >= 1e4):
            mantissa, exponent = f'{value:.{min(digits, 3) - 1}e}'.split('e')
            text = f'{_strip(mantissa)}e{exponent}'
        else:
            decimals = max(0, digits - 1 - math.floor(math.log10(magnitude))) if magnitude else 0
            text = _strip(f'{value:.{decimals}f}')
    return f'{text} {unit}'.strip()


def deg(value: Any, digits: int = 3) -> str:
    """An angle [deg] to ``digits`` significant digits, with its unit: ``0.00451 deg``."""
    return number(value, 'deg', digits)


def seconds(value: Any, tick: float | None = None) -> str:
    """A time [s] rounded to ``tick`` [s] (the sampling period), with as many decimals as the
    tick has (``1.84 s`` at 0.01 s); without a tick, to the millisecond."""
    if _missing(value):
        return MISSING
    value = float(value)
    if tick is None or not (math.isfinite(tick) and tick > 0):
        return f'{value:.3f} s'
    decimals = max(0, math.ceil(-math.log10(tick) - 1e-9))
    return f'{round(value / tick) * tick:.{decimals}f} s'


def percent(value: Any) -> str:
    """A percentage: 2 decimals below 10 %, 1 from 10 % (``2.90 %``, ``12.5 %``)."""
    if _missing(value):
        return MISSING
    value = float(value)
    return f'{value:.2f} %' if abs(value) < 10 else f'{value:.1f} %'


def verdict(met: bool | None) -> str:
    """A budget check: ``met``, ``NOT met``, or ``n/a`` when it could not be evaluated."""
    if met is None:
        return MISSING
    return 'met' if met else 'NOT met'
