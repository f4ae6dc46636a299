"""Reading and validating the quantities of a YAML parameter file.

A quantity is a mapping ``{value, unit, source}`` (docs/PLANT_FILE.md). :class:`Section`
walks one mapping of a parsed file, checks each key it is asked for (presence, unit, shape,
finiteness, sign, range) and, when :meth:`Section.finish` is called, rejects the keys nobody
asked for, so that a misspelt key is an error rather than a silently ignored value.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from apcs_common.numbers import describe_not_number, not_a_number

from .errors import ParameterError

_UNIT_SPACES = re.compile(r'\s+')
_UNIT_ALIASES = {
    '': '1', '-': '1', 'none': '1', 'dimensionless': '1', 'rad/rad': '1',
    'sqrt(kg)': 'kg^0.5', 'sqrt(kg) m': 'kg^0.5 m', 'sqrt(kg m^2)': 'kg^0.5 m',
    'rad kg^-0.5 m^-1': 'kg^-0.5 m^-1', 'nm': 'N m', 'n m': 'N m',
}


def normalise_unit(unit: str) -> str:
    """Return the canonical spelling of a unit string (``kg*m^2`` -> ``kg m^2``)."""
    text = str(unit).replace('\u00b7', ' ').replace('*', ' ').replace('\u00b2', '^2')
    text = _UNIT_SPACES.sub(' ', text).strip()
    return _UNIT_ALIASES.get(text, _UNIT_ALIASES.get(text.lower(), text))


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Parse a YAML file into a mapping, with errors that name the file."""
    from apcs_common.yamlfile import read_mapping
    return read_mapping(path, 'parameter file', ParameterError)


class Section:
    """One mapping of a parameter file, read key by key with validation.

    Args:
        data: the mapping.
        path: the file it came from (for messages).
        where: the dotted key path of this mapping inside the file ('' at the top).
    """

    def __init__(self, data: Any, path: str | Path, where: str = ''):
        self.path = Path(path)
        self.where = where
        if not isinstance(data, Mapping):
            raise self.error(f'expected a mapping, got {_describe(data)}')
        self._data = dict(data)
        self._used: set[str] = set()

    # -- messages --------------------------------------------------------------------------
    def key_path(self, key: str | None = None) -> str:
        if key is None:
            return self.where or '(top level)'
        return f'{self.where}.{key}' if self.where else key

    def error(self, message: str, key: str | None = None) -> ParameterError:
        return ParameterError(f'{self.path}: {self.key_path(key)}: {message}')

    # -- structure ---------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        return key in self._data

    def raw(self, key: str, default: Any = None, required: bool = True) -> Any:
        self._used.add(key)
        if key not in self._data:
            if required:
                raise self.error('missing required key', key)
            return default
        return self._data[key]

    def section(self, key: str, required: bool = True) -> Section | None:
        """The mapping under ``key``; None if it is optional and absent (a key given
        without a value, ``beam:``, is an error: a file cut short after it reads so)."""
        if not required and not self.has(key):
            self._used.add(key)
            return None
        return Section(self.raw(key), self.path, self.key_path(key))

    def sections(self, key: str, required: bool = False) -> list[Section]:
        data = self.raw(key, default=[], required=required)
        if not isinstance(data, Sequence) or isinstance(data, (str, bytes)):
            raise self.error(f'expected a list, got {_describe(data)}', key)
        return [Section(item, self.path, f'{self.key_path(key)}[{i}]')
                for i, item in enumerate(data)]

    def text(self, key: str, required: bool = True, default: str | None = None,
             choices: Sequence[str] | None = None) -> str | None:
        value = self.raw(key, default=default, required=required)
        if value is None and not required:
            return default
        if not isinstance(value, str) or not value.strip():
            raise self.error(f'expected non-empty text, got {_describe(value)}', key)
        if choices is not None and value not in choices:
            raise self.error(f'got {value!r}, expected one of {list(choices)}', key)
        return value

    def finish(self) -> None:
        """Reject keys that were never read (misspelt or unsupported)."""
        unknown = sorted(set(self._data) - self._used)
        if unknown:
            raise self.error(f'unexpected key(s) {unknown}; expected only '
                             f'{sorted(self._used)}')

    # -- quantities --------------------------------------------------------------------------
    def quantity(self, key: str, unit: str, shape: tuple[int, ...] | None = (), *,
                 required: bool = True, default: Any = None, minimum: float | None = None,
                 below: float | None = None, exclusive_minimum: bool = False
                 ) -> np.ndarray | float | None:
        """Read a ``{value, unit, source}`` quantity.

        Args:
            key: key in this mapping.
            unit: the expected unit (canonical or any spelling normalise_unit accepts).
            shape: the expected array shape; () for a scalar, None for any shape.
            required: raise if missing; else return ``default`` (not validated).
            minimum: smallest allowed value (inclusive unless exclusive_minimum).
            below: values must be strictly below this.

        Returns:
            a float for shape (), else a float64 array of that shape.
        """
        if not self.has(key):
            self.raw(key, required=required)
            return default
        item = Section(self.raw(key), self.path, self.key_path(key))
        expected_unit = normalise_unit(unit)
        got_unit = item.raw('unit')
        if not isinstance(got_unit, (str, int)) or normalise_unit(got_unit) != expected_unit:
            raise item.error(f'unit {got_unit!r} is not the expected {expected_unit!r} '
                             '(no conversion is done; give the value in the expected unit)')
        source = item.raw('source')
        if not isinstance(source, str) or not source.strip():
            raise item.error('every value needs a non-empty "source": where it comes from '
                             'or the reasoning behind it')
        raw_value = item.raw('value')
        item.finish()
        bad = not_a_number(raw_value)
        if bad is not None:
            raise item.error(f'value {describe_not_number(bad)}; expected '
                             f'{"a number" if shape == () else "numbers"} [{expected_unit}]')
        try:
            array = np.array(raw_value, dtype=float)
        except (TypeError, ValueError):
            raise item.error(f'value {_short(raw_value)} is not a number or a rectangular '
                             'array of numbers') from None
        if shape is not None and array.shape != tuple(shape):
            raise item.error(f'value has shape {array.shape}, expected {tuple(shape)}')
        if not np.all(np.isfinite(array)):
            bad = array[~np.isfinite(array)].flat[0]
            raise item.error(f'value contains {bad} (NaN or infinite); expected finite numbers')
        if minimum is not None:
            low = array.min(initial=math.inf)
            if low < minimum or (exclusive_minimum and low <= minimum):
                relation = '>' if exclusive_minimum else '>='
                raise item.error(f'value {low:g} out of range; expected {relation} {minimum:g}')
        if below is not None and array.size and array.max() >= below:
            raise item.error(f'value {array.max():g} out of range; expected < {below:g}')
        if array.ndim == 0:
            return float(array)
        return array


def _describe(value: Any) -> str:
    if value is None:
        return 'nothing'
    return f'{type(value).__name__} {_short(value)}'


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + '...'
