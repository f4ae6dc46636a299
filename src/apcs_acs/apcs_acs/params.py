"""Parameters of the attitude controller: one frozen, validated record.

:class:`AcsParams` holds the period, the PID gains, the torque limit and the roll-off and notch
filters, one value per body axis (x roll, y pitch, z yaw). Building one validates it: an error
names the parameter, the value and what was expected. :func:`load_params_file` reads a ROS 2
parameter file (``/**: ros__parameters: {...}`` or ``acs: ros__parameters: {...}``) into one.

The names are those of the ``acs`` node's ROS parameters (``src/apcs_acs/README.md``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from apcs_common.lockstep import MAX_TIME_S
from apcs_common.params import ROS_KEYS, ros_parameters

from .errors import ParameterError

AXES = ('x', 'y', 'z')
Vector3 = tuple[float, float, float]

# The default design for the representative ETS-VI (ros2_ws/config/plants/ets6.yaml); the
# reasoning is in src/apcs_acs/README.md ("Design") and in config/acs.yaml, which holds the
# same numbers (a test keeps them equal). Gains: kp = J wn^2, kd = 2 zeta J wn,
# ki = kp wn / 10 with wn = 0.045 rad/s, zeta = 0.8 and J the axis inertia.
DEFAULTS: dict[str, Any] = {
    'period': 0.1,
    'kp': [35.58836, 6.509277, 36.55554],
    'kd': [1265.364, 231.441, 1299.753],
    'ki': [0.1601476, 0.02929175, 0.1644999],
    'torque_limit': [0.2, 0.2, 0.2],
    'rolloff_frequency': [0.25, 0.25, 0.25],
    'rolloff_damping': [0.7, 0.7, 0.7],
    'notch_frequency': [0.0, 0.0, 0.0],
    'notch_zeta_zero': [0.0, 0.0, 0.0],
    'notch_zeta_pole': [0.5, 0.5, 0.5],
    'max_hold': 5.0,
}

UNITS = {
    'period': 's', 'kp': 'N m/rad', 'kd': 'N m s/rad', 'ki': 'N m/(rad s)',
    'torque_limit': 'N m', 'rolloff_frequency': 'rad/s', 'rolloff_damping': '1',
    'notch_frequency': 'rad/s', 'notch_zeta_zero': '1', 'notch_zeta_pole': '1', 'max_hold': 's',
}

DESCRIPTIONS = {
    'period': 'controller period T; a multiple of the dynamics step',
    'kp': 'proportional gain per body axis x, y, z (torque per attitude error)',
    'kd': 'rate gain per body axis x, y, z (torque per measured body rate)',
    'ki': 'integral gain per body axis x, y, z (torque per integrated attitude error); 0: PD',
    'torque_limit': 'largest |commanded torque| per body axis x, y, z (wheel torque)',
    'rolloff_frequency': 'natural frequency of the second-order roll-off low-pass per axis',
    'rolloff_damping': 'damping ratio of the roll-off low-pass per axis',
    'notch_frequency': 'notch centre frequency per axis; 0: no notch on that axis',
    'notch_zeta_zero': 'notch zero damping ratio per axis (0: infinitely deep notch)',
    'notch_zeta_pole': 'notch pole damping ratio per axis (sets the width)',
    'max_hold': 'after this long with missing measurements an axis coasts (zero torque)',
}

_AXES3 = '3 finite numbers (x, y, z) or one for every axis'
RULES = {
    'period': 'a finite period > 0, a multiple of the dynamics step',
    'kp': f'{_AXES3}, each >= 0',
    'kd': f'{_AXES3}, each >= 0',
    'ki': f'{_AXES3}, each >= 0',
    'torque_limit': f'{_AXES3}, each > 0',
    'rolloff_frequency': f'{_AXES3}, each > 0 and below the Nyquist frequency pi/period',
    'rolloff_damping': f'{_AXES3}, each > 0',
    'notch_frequency': f'{_AXES3}, each 0 (no notch) or > 0 and below pi/period',
    'notch_zeta_zero': f'{_AXES3}, each >= 0 and <= notch_zeta_pole',
    'notch_zeta_pole': f'{_AXES3}, each > 0',
    'max_hold': f'a number >= 0 and <= {MAX_TIME_S}, or inf (hold for ever)',
}
"""What each parameter accepts, in words (--help); :class:`AcsParams` checks it."""


@dataclass(frozen=True)
class AcsParams:
    """The controller's parameters, validated; vectors have one entry per body axis x, y, z.

    Attributes:
        period: controller period T [s].
        kp: proportional gains [N m/rad].
        kd: rate gains [N m s/rad].
        ki: integral gains [N m/(rad s)]; 0 on an axis makes it a PD.
        torque_limit: saturation of the commanded torque [N m], > 0.
        rolloff_frequency: second-order low-pass natural frequency [rad/s], below pi / T.
        rolloff_damping: its damping ratio [1], > 0.
        notch_frequency: notch centre [rad/s]; 0 means no notch on that axis.
        notch_zeta_zero: notch numerator damping ratio [1], 0 <= zeta_zero <= zeta_pole.
        notch_zeta_pole: notch denominator damping ratio [1], > 0.
        max_hold: how long an axis with missing measurements holds its last torque before
            it coasts with zero torque [s], >= 0 (``math.inf``: hold for ever).
    """

    period: float
    kp: Vector3
    kd: Vector3
    ki: Vector3
    torque_limit: Vector3
    rolloff_frequency: Vector3
    rolloff_damping: Vector3
    notch_frequency: Vector3
    notch_zeta_zero: Vector3
    notch_zeta_pole: Vector3
    max_hold: float
    source: str = '<memory>'

    def __post_init__(self):
        where = self.source
        period = _scalar(where, 'period', self.period)
        if period <= 0 or not math.isfinite(period):
            raise ParameterError(f'{where}: period = {self.period!r} s; expected a finite '
                                 f'period > 0')
        object.__setattr__(self, 'period', period)
        nyquist = math.pi / period
        checks = {
            'kp': ('>= 0', lambda v: v >= 0),
            'kd': ('>= 0', lambda v: v >= 0),
            'ki': ('>= 0', lambda v: v >= 0),
            'torque_limit': ('> 0', lambda v: v > 0),
            'rolloff_frequency': (f'> 0 and below the Nyquist frequency pi/T = {nyquist:.6g}'
                                  ' rad/s', lambda v: 0 < v < nyquist),
            'rolloff_damping': ('> 0', lambda v: v > 0),
            'notch_frequency': (f'0 (no notch) or > 0 and below pi/T = {nyquist:.6g} rad/s',
                                lambda v: 0 <= v < nyquist),
            'notch_zeta_zero': ('>= 0', lambda v: v >= 0),
            'notch_zeta_pole': ('> 0', lambda v: v > 0),
        }
        for name, (expected, ok) in checks.items():
            values = _vector(where, name, getattr(self, name))
            for axis, value in zip(AXES, values):
                if not ok(value):
                    raise ParameterError(f'{where}: {name}.{axis} = {value!r} '
                                         f'{UNITS[name]}; expected {expected}')
            object.__setattr__(self, name, values)
        for axis, zero, pole in zip(AXES, self.notch_zeta_zero, self.notch_zeta_pole):
            if zero > pole:
                raise ParameterError(f'{where}: notch_zeta_zero.{axis} = {zero!r} is above '
                                     f'notch_zeta_pole.{axis} = {pole!r}; expected a notch '
                                     f'(zeta_zero <= zeta_pole)')
        max_hold = _scalar(where, 'max_hold', self.max_hold)
        if not (max_hold >= 0 and (max_hold <= MAX_TIME_S or math.isinf(max_hold))):
            raise ParameterError(f'{where}: max_hold = {self.max_hold!r} s; expected >= 0 '
                                 f'and <= {MAX_TIME_S} (the last time a stamp holds), or inf '
                                 '(hold for ever)')
        object.__setattr__(self, 'max_hold', max_hold)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], source: str = '<memory>') -> AcsParams:
        """Parameters from a mapping of ROS parameter names; missing names take DEFAULTS."""
        unknown = sorted(set(values) - set(DEFAULTS) - ROS_KEYS)
        if unknown:
            raise ParameterError(f'{source}: unknown parameters {unknown}; expected some of '
                                 f'{sorted(DEFAULTS)}')
        merged = {**DEFAULTS, **{k: v for k, v in values.items() if k in DEFAULTS}}
        return cls(**merged, source=source)

    def as_mapping(self) -> dict[str, Any]:
        """The ROS parameter names and values (vectors as lists)."""
        out = asdict(self)
        out.pop('source')
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}

    def array(self, name: str) -> np.ndarray:
        """A per-axis parameter as a (3,) float array."""
        return np.array(getattr(self, name), dtype=float)

    @property
    def has_integral(self) -> np.ndarray:
        return self.array('ki') > 0

    @property
    def has_notch(self) -> np.ndarray:
        return self.array('notch_frequency') > 0


def default_params() -> AcsParams:
    return AcsParams.from_mapping({}, source='apcs_acs.params.DEFAULTS')


def load_params_file(path: str | Path, node: str = 'acs') -> AcsParams:
    """Read a ROS 2 parameter file (``apcs_common.params.ros_parameters``: the sections
    ``/**``, ``<node>`` or ``/<namespace>/<node>``, key ``ros__parameters``)."""
    return AcsParams.from_mapping(ros_parameters(path, node, required=True), source=str(path))


def field_names() -> tuple[str, ...]:
    return tuple(f.name for f in fields(AcsParams) if f.name != 'source')


def _scalar(where: str, name: str, value: Any, unit: str | None = None) -> float:
    unit = UNITS[name] if unit is None else unit
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f'{where}: {name} = {value!r}; expected a number [{unit}]')
    value = float(value)
    if math.isnan(value):
        raise ParameterError(f'{where}: {name} = nan; expected a number [{unit}]')
    return value


def _vector(where: str, name: str, value: Any) -> Vector3:
    """Three finite floats from a sequence of 3 numbers or one number (the same per axis)."""
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        value = [value] * 3
    try:
        if isinstance(value, (str, bytes, Mapping)):
            raise TypeError
        items = list(value)
    except TypeError:
        raise ParameterError(f'{where}: {name} = {value!r}; expected 3 numbers (x, y, z) '
                             f'[{UNITS[name]}]') from None
    if len(items) != 3:
        raise ParameterError(f'{where}: {name} = {items!r} has {len(items)} values; expected '
                             f'3 (x, y, z) [{UNITS[name]}]')
    out = []
    for axis, item in zip(AXES, items):
        number = _scalar(where, f'{name}.{axis}', item, UNITS[name])
        if not math.isfinite(number):
            raise ParameterError(f'{where}: {name}.{axis} = {item!r}; expected a finite number '
                                 f'[{UNITS[name]}]')
        out.append(number)
    return tuple(out)
