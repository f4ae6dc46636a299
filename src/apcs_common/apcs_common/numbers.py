"""Numbers read from files: the one rule of what a number is.

A number in a plant, scenario or parameter file is a YAML int or float; text (``"2000"``) and
booleans (``true``) are not numbers, even where Python or NumPy would convert them
(``float('2000')``, ``np.array(True, dtype=float)``). Readers call :func:`number` for a scalar
and :func:`not_a_number` for an array, and say what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import ParameterError


def is_number(value: Any) -> bool:
    """An int or a float (NumPy's too), not a boolean."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def kind(value: Any) -> str:
    """What a value read from YAML is, for messages: ``text``, ``a boolean``, ..."""
    if isinstance(value, (bool, np.bool_)):
        return 'a boolean'
    if isinstance(value, str):
        return 'text'
    if value is None:
        return 'empty (null)'
    if isinstance(value, dict):
        return 'a mapping'
    if isinstance(value, (list, tuple)):
        return 'a list'
    if is_number(value):
        return 'a number'
    return type(value).__name__


def not_a_number(value: Any) -> Any:
    """The first element of ``value`` (a number or nested lists of numbers) that is not a
    number, or None if every one is (an empty list has none)."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, Sequence) and not isinstance(item, (str, bytes)):
            stack.extend(reversed(item))
        elif isinstance(item, np.ndarray):
            if item.dtype.kind not in 'iuf':
                return _Found(item.flat[0]) if item.size else None
        elif not is_number(item):
            return _Found(item)
    return None


class _Found:
    """A non-number found by not_a_number (so that a None element is reported too)."""

    def __init__(self, value: Any):
        self.value = value

    def __repr__(self) -> str:
        return repr(self.value)


def describe_not_number(value: Any) -> str:
    """``'2000' is text`` for the result of :func:`not_a_number`."""
    inner = value.value if isinstance(value, _Found) else value
    return f'{inner!r} is {kind(inner)}'


def number(value: Any, key: str, where: str = '', *, error: type[Exception] = ParameterError,
           finite: bool = True, minimum: float | None = None, positive: bool = False,
           unit: str = '') -> float:
    """``value`` as a float, or ``error`` naming ``where``, ``key``, the value and what was
    expected (a finite number, > 0, >= minimum)."""
    prefix = ''.join(f'{part}: ' for part in (where, key) if part)
    unit_text = f' [{unit}]' if unit else ''
    if not is_number(value):
        raise error(f'{prefix}{value!r} is {kind(value)}; expected a number{unit_text}')
    if finite and not math.isfinite(value):
        raise error(f'{prefix}got {value!r}; expected a finite number{unit_text}')
    if positive and value <= 0:
        raise error(f'{prefix}got {value!r}; expected > 0{unit_text}')
    if minimum is not None and value < minimum:
        raise error(f'{prefix}got {value!r}; expected >= {minimum:g}{unit_text}')
    return float(value)
