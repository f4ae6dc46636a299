"""Parameters of the antenna drive controller: one frozen, validated record.

:class:`AdcsParams` holds the period, the drive ratio K_B that maps beam angles to drive angles,
the gains and filters of each drive axis (``apm_az``, ``apm_el``) and the torque limit. Building
one validates it: an error names the parameter, the value and what was expected.
:func:`load_params_file` reads a ROS 2 parameter file (``/**: ros__parameters: {...}`` or
``adcs: ros__parameters: {...}``) into one.

The field names are those of the ``adcs`` node's ROS parameters; ``config/adcs.yaml`` holds the
same default numbers with their units and reasoning (a test keeps them equal) and
``src/apcs_adcs/README.md`` the design behind them.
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

AXES = ('apm_az', 'apm_el')          # drive axes = joint names of sensors/apm and adcs/torque
BEAM_AXES = ('x', 'y')               # beam angles of sensors/rf and adcs/command
NODE_NAME = 'adcs'

# The default design for the representative ETS-VI (ros2_ws/config/plants/ets6.yaml); the
# reasoning is in src/apcs_adcs/README.md ("Design"), the numbers in config/adcs.yaml.
# K_B is the plant's subreflector.drive_ratio, row-major: beam.x = 0.35 apm_el,
# beam.y = 0.35 apm_az.
DEFAULTS: dict[str, Any] = {
    'period': 0.01,
    'drive_ratio': [0.0, 0.3501642, 0.3501642, 0.0],
    'kp': [0.1487, 0.1487],
    'ki': [0.03377, 0.03377],
    'kd': [0.1914, 0.1914],
    'setpoint_weight': [0.7568, 0.7568],
    'rate_filter_frequency': [60.0, 60.0],
    'rolloff_frequency': [7.0, 7.0],
    'rolloff_damping': [0.6, 0.6],
    'torque_limit': [0.05, 0.05],
    'max_hold': 1.0,
}

UNITS = {
    'period': 's', 'drive_ratio': '1', 'kp': 'N m/rad', 'ki': 'N m/(rad s)',
    'kd': 'N m s/rad', 'setpoint_weight': '1', 'rate_filter_frequency': 'rad/s',
    'rolloff_frequency': 'rad/s',
    'rolloff_damping': '1', 'torque_limit': 'N m', 'max_hold': 's',
}

DESCRIPTIONS = {
    'period': 'controller period T (one torque per tick n T); a multiple of the dynamics step',
    'drive_ratio': 'K_B row-major [bx_az, bx_el, by_az, by_el]: beam angles x, y per drive '
                   'angle apm_az, apm_el (the plant file\'s subreflector.drive_ratio)',
    'kp': 'proportional gain per drive axis apm_az, apm_el: torque per drive-equivalent beam '
          'error K_B^-1 (rf - command)',
    'ki': 'integral gain per drive axis: torque per integrated drive-equivalent beam error',
    'kd': 'rate gain per drive axis: torque per drive rate, the filtered difference of the '
          'measured APM angle',
    'setpoint_weight': 'share b of the command in the proportional term per drive axis: it acts '
                       'on K_B^-1 (rf - b command), the integral on K_B^-1 (rf - command)',
    'rate_filter_frequency': 'corner of the first-order low-pass on the APM angle difference '
                             'per drive axis',
    'rolloff_frequency': 'natural frequency of the second-order roll-off low-pass on the '
                         'torque per drive axis; 0: no roll-off',
    'rolloff_damping': 'damping ratio of the roll-off low-pass per drive axis',
    'torque_limit': 'largest |commanded APM torque| per drive axis',
    'max_hold': 'with measurements missing (non-finite) the last torque is held this long, '
                'then the torque is zero (coast) until they return',
}

RULES = {
    'period': 'a finite period > 0, a multiple of the dynamics step',
    'drive_ratio': '4 finite numbers, an invertible 2 x 2 K_B',
    'kp': '2 finite numbers (apm_az, apm_el), each >= 0',
    'ki': '2 finite numbers (apm_az, apm_el), each >= 0',
    'kd': '2 finite numbers (apm_az, apm_el), each >= 0',
    'setpoint_weight': '2 finite numbers (apm_az, apm_el), each >= 0 and <= 1',
    'rate_filter_frequency': '2 finite numbers (apm_az, apm_el), each > 0 and below pi/period',
    'rolloff_frequency': '2 finite numbers (apm_az, apm_el), each 0 (off) or > 0 and below '
                         'pi/period',
    'rolloff_damping': '2 finite numbers (apm_az, apm_el), each > 0',
    'torque_limit': '2 finite numbers (apm_az, apm_el), each > 0',
    'max_hold': f'a finite number >= 0 and <= {MAX_TIME_S}',
}
"""What each parameter accepts, in words (--help); :class:`AdcsParams` checks it."""

VECTOR_FIELDS = ('kp', 'ki', 'kd', 'setpoint_weight', 'rate_filter_frequency', 'rolloff_frequency',
                 'rolloff_damping', 'torque_limit')


@dataclass(frozen=True)
class AdcsParams:
    """The controller's parameters, validated. Per-axis tuples are ordered as :data:`AXES`.

    Attributes:
        period: controller period T [s].
        drive_ratio: K_B row-major (4,) [1]: beam angles (x, y) per drive angle (az, el).
        kp: proportional gains on the drive-equivalent beam error [N m/rad], >= 0.
        ki: integral gains [N m/(rad s)], >= 0 (0: no integral action on that axis).
        kd: rate gains on the filtered APM angle difference [N m s/rad], >= 0.
        setpoint_weight: share b of the command in the proportional term [1], in [0, 1]
            (two-degree-of-freedom PI: 1 is a plain PI on the error).
        rate_filter_frequency: first-order low-pass corner of the rate estimate [rad/s],
            in (0, pi/T).
        rolloff_frequency: second-order roll-off natural frequency [rad/s], in (0, pi/T), or
            0 for none.
        rolloff_damping: its damping ratio [1], > 0.
        torque_limit: saturation of the commanded torque [N m], > 0.
        max_hold: how long the last torque is held while measurements are missing [s], >= 0;
            after that the torque is zero until they return.
    """

    period: float = DEFAULTS['period']
    drive_ratio: tuple[float, ...] = tuple(DEFAULTS['drive_ratio'])
    kp: tuple[float, ...] = tuple(DEFAULTS['kp'])
    ki: tuple[float, ...] = tuple(DEFAULTS['ki'])
    kd: tuple[float, ...] = tuple(DEFAULTS['kd'])
    setpoint_weight: tuple[float, ...] = tuple(DEFAULTS['setpoint_weight'])
    rate_filter_frequency: tuple[float, ...] = tuple(DEFAULTS['rate_filter_frequency'])
    rolloff_frequency: tuple[float, ...] = tuple(DEFAULTS['rolloff_frequency'])
    rolloff_damping: tuple[float, ...] = tuple(DEFAULTS['rolloff_damping'])
    torque_limit: tuple[float, ...] = tuple(DEFAULTS['torque_limit'])
    max_hold: float = DEFAULTS['max_hold']

    def __post_init__(self):
        period = _number('period', self.period)
        if period <= 0:
            raise _error('period', self.period, 'a period > 0')
        object.__setattr__(self, 'period', period)
        ratio = _vector('drive_ratio', self.drive_ratio, 4)
        matrix = np.array(ratio).reshape(2, 2)
        det = float(np.linalg.det(matrix))
        if abs(det) <= 1e-9 * max(float(np.sum(matrix ** 2)), 1e-300):
            raise _error('drive_ratio', list(ratio), f'an invertible 2 x 2 K_B (det {det:.3e})')
        object.__setattr__(self, 'drive_ratio', ratio)
        nyquist = math.pi / period
        for name in VECTOR_FIELDS:
            value = _vector(name, getattr(self, name), len(AXES))
            object.__setattr__(self, name, value)
        for name in ('kp', 'ki', 'kd'):
            if min(getattr(self, name)) < 0:
                raise _error(name, list(getattr(self, name)), 'gains >= 0')
        if min(self.setpoint_weight) < 0 or max(self.setpoint_weight) > 1:
            raise _error('setpoint_weight', list(self.setpoint_weight), 'weights in [0, 1]')
        for name, allow_zero in (('rate_filter_frequency', False), ('rolloff_frequency', True)):
            for w in getattr(self, name):
                if not ((allow_zero and w == 0) or 0 < w < nyquist):
                    zero = '0 (off) or ' if allow_zero else ''
                    raise _error(name, list(getattr(self, name)),
                                 f'{zero}frequencies in (0, pi/period = {nyquist:.4g}) rad/s')
        if min(self.rolloff_damping) <= 0:
            raise _error('rolloff_damping', list(self.rolloff_damping), 'damping ratios > 0')
        if min(self.torque_limit) <= 0:
            raise _error('torque_limit', list(self.torque_limit), 'limits > 0')
        max_hold = _number('max_hold', self.max_hold)
        if not 0 <= max_hold <= MAX_TIME_S:
            raise _error('max_hold', self.max_hold, f'a duration >= 0 and <= {MAX_TIME_S} s '
                         '(the last time a stamp holds)')
        object.__setattr__(self, 'max_hold', max_hold)

    # -- derived ---------------------------------------------------------------------------
    @property
    def K_B(self) -> np.ndarray:
        """Drive ratio (2, 2): beam angles (x, y) per drive angle (az, el) [1]."""
        return np.array(self.drive_ratio).reshape(2, 2)

    @property
    def beam_to_drive(self) -> np.ndarray:
        """K_B^-1 (2, 2): drive angles per beam angle [1]."""
        return np.linalg.inv(self.K_B)

    def vector(self, name: str) -> np.ndarray:
        """A per-axis field as a float array (2,)."""
        return np.array(getattr(self, name), dtype=float)

    # -- mappings (ROS parameters, parameter files) ----------------------------------------
    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], where: str = 'parameters') -> AdcsParams:
        """Build from a ``{name: value}`` mapping (ROS parameters or a file); keys left out take
        their default, unknown keys are an error (typos must not pass silently)."""
        unknown = sorted(set(mapping) - {f.name for f in fields(cls)} - ROS_KEYS)
        if unknown:
            raise ParameterError(f'{where}: unknown parameter(s) {unknown}; expected only '
                                 f'{sorted(f.name for f in fields(cls))}')
        values = {k: v for k, v in mapping.items() if k not in ROS_KEYS}
        try:
            return cls(**values)
        except ParameterError as exc:
            raise ParameterError(f'{where}: {exc}') from None

    def to_mapping(self) -> dict[str, Any]:
        """Plain ``{name: float or list}`` (the ROS parameter values)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def load_params_file(path: str | Path, node_name: str = NODE_NAME) -> AdcsParams:
    """Read a ROS 2 parameter file (``apcs_common.params.ros_parameters``) into validated
    parameters.

    Raises:
        ParameterError: naming the file and the problem.
    """
    return AdcsParams.from_mapping(ros_parameters(path, node_name, required=True),
                                   where=str(path))


def _error(name: str, value: Any, expected: str) -> ParameterError:
    return ParameterError(f'{name} = {value!r} [{UNITS[name]}]: expected {expected}')


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise _error(name, value, 'a finite number')
    return float(value)


def _vector(name: str, value: Any, size: int) -> tuple[float, ...]:
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') or len(value) != size:
        raise _error(name, value, f'{size} finite numbers'
                     + (f' (one per drive axis {list(AXES)})' if size == len(AXES) else ''))
    try:
        return tuple(_number(name, v) for v in value)
    except ParameterError:
        raise _error(name, list(value), f'{size} finite numbers') from None
