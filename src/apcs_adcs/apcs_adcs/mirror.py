"""The apparatus-2 mirror controller: a PD on the one drive axis of the paper's Fig. 8 (no ROS).

The ``adcs`` controller is two-axis (``apm_az``, ``apm_el``, an invertible 2 x 2 K_B); the
apparatus of the paper's Fig. 8 / Table 2 (``plants/apparatus2.yaml``) has one drive axis,
``mirror``, so it gets this small controller of its own. Its design, gains and I/O table are in
``src/apcs_adcs/MIRROR_PD.md``; the node is ``apcs_adcs.ros.mirror_node`` (``apcs-mirror-pd``).

At tick k (period T), with theta_k the measured drive angle and c_k the beam command:

    rate:    w_k = a w_{k-1} + (1 - a) (theta_k - theta_{k-1}) / (n T),  a = exp(-w_f T)
    torque:  u_k = clip(kp (c_k / K_B - theta_k) - kd w_k, +-torque_limit)

(n = 1 unless measurements were missing; at the first tick w = 0). The torque of tick k acts
over [kT, (k+1)T) (the lock-step rule). The derivative acts on the measured angle, not on the
error, so a command step gives no derivative kick.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from apcs_common.params import ROS_KEYS, ros_parameters

from .errors import MeasurementError, ParameterError

NODE_NAME = 'mirror_pd'

# The design for apparatus 2 (src/apcs_adcs/MIRROR_PD.md "Design"): I_AS = 5.0e-4 kg m^2
# (Table 2), k_p = 0 (plants/apparatus2.yaml), closed-loop drive pair wn = 2 pi rad/s,
# zeta = 0.7.
DESIGN_INERTIA = 5.0e-4            # [kg m^2] I_AS, Table 2
DESIGN_STIFFNESS = 0.0             # [N m/rad] k_p, plants/apparatus2.yaml
DESIGN_FREQUENCY = 2.0 * math.pi   # [rad/s] wn of the drive pair (1 Hz)
DESIGN_DAMPING = 0.7               # [1] zeta of the drive pair

DEFAULTS: dict[str, Any] = {
    'period': 0.01,
    'joint': 'mirror',
    'drive_ratio': 1.0,
    'kp': 0.01974,
    'kd': 0.004398,
    'rate_filter_frequency': 60.0,
    'torque_limit': 0.01,
}

UNITS = {'period': 's', 'joint': '', 'drive_ratio': '1', 'kp': 'N m/rad', 'kd': 'N m s/rad',
         'rate_filter_frequency': 'rad/s', 'torque_limit': 'N m'}

DESCRIPTIONS = {
    'period': 'controller period T (one torque per tick n T); a multiple of the dynamics step',
    'joint': 'drive axis: joint name in sensors/apm and adcs/torque (the plant file\'s axis)',
    'drive_ratio': 'K_B: beam angle per drive angle (Eq. 24); the beam command x is divided '
                   'by it to give the drive angle set point',
    'kp': 'proportional gain: torque per drive angle error (set point - measured angle)',
    'kd': 'rate gain: torque per drive rate, the filtered difference of the measured angle',
    'rate_filter_frequency': 'corner of the first-order low-pass on the angle difference',
    'torque_limit': 'largest |commanded torque|',
}


RULES = {
    'period': 'a finite period > 0, a multiple of the dynamics step',
    'joint': 'a non-empty joint name',
    'drive_ratio': 'a finite number other than 0',
    'kp': 'a finite number >= 0',
    'kd': 'a finite number >= 0',
    'rate_filter_frequency': 'a finite number > 0 and below pi/period',
    'torque_limit': 'a finite number > 0',
}
"""What each parameter accepts, in words (--help); :class:`MirrorPdParams` checks it."""

def design_gains(inertia: float = DESIGN_INERTIA, stiffness: float = DESIGN_STIFFNESS,
                 frequency: float = DESIGN_FREQUENCY,
                 damping: float = DESIGN_DAMPING) -> tuple[float, float]:
    """(kp [N m/rad], kd [N m s/rad]) that place the rigid drive loop
    I s^2 theta + k_p theta = kp (theta_ref - theta) - kd s theta at s^2 + 2 zeta wn s + wn^2:
    kp = I wn^2 - k_p, kd = 2 zeta wn I (Eq. 22 without the boom term)."""
    return inertia * frequency ** 2 - stiffness, 2.0 * damping * frequency * inertia


@dataclass(frozen=True)
class MirrorPdParams:
    """The mirror controller's parameters, validated (see :data:`DESCRIPTIONS`).

    Attributes:
        period: controller period T [s], > 0.
        joint: the drive axis' joint name.
        drive_ratio: K_B [1], non-zero.
        kp: proportional gain [N m/rad], >= 0.
        kd: rate gain [N m s/rad], >= 0.
        rate_filter_frequency: low-pass corner of the rate estimate [rad/s], in (0, pi/T).
        torque_limit: torque saturation [N m], > 0.
    """

    period: float = DEFAULTS['period']
    joint: str = DEFAULTS['joint']
    drive_ratio: float = DEFAULTS['drive_ratio']
    kp: float = DEFAULTS['kp']
    kd: float = DEFAULTS['kd']
    rate_filter_frequency: float = DEFAULTS['rate_filter_frequency']
    torque_limit: float = DEFAULTS['torque_limit']

    def __post_init__(self):
        for name in ('period', 'drive_ratio', 'kp', 'kd', 'rate_filter_frequency',
                     'torque_limit'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise _error(name, value, 'a finite number')
            object.__setattr__(self, name, float(value))
        if not isinstance(self.joint, str) or not self.joint:
            raise _error('joint', self.joint, 'a non-empty joint name')
        if self.period <= 0:
            raise _error('period', self.period, 'a period > 0')
        checks = (('drive_ratio', self.drive_ratio != 0, 'a non-zero drive ratio'),
                  ('kp', self.kp >= 0, 'a gain >= 0'), ('kd', self.kd >= 0, 'a gain >= 0'),
                  ('rate_filter_frequency', 0 < self.rate_filter_frequency < math.pi / self.period,
                   f'a frequency in (0, pi/period = {math.pi / self.period:.4g}) rad/s'),
                  ('torque_limit', self.torque_limit > 0, 'a limit > 0'))
        for name, ok, expected in checks:
            if not ok:
                raise _error(name, getattr(self, name), expected)

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any],
                     where: str = 'parameters') -> MirrorPdParams:
        """From ``{name: value}`` (ROS parameters); unknown keys are an error."""
        unknown = sorted(set(mapping) - {f.name for f in fields(cls)} - ROS_KEYS)
        if unknown:
            raise ParameterError(f'{where}: unknown parameter(s) {unknown}; expected only '
                                 f'{sorted(f.name for f in fields(cls))}')
        try:
            return cls(**{k: v for k, v in mapping.items() if k not in ROS_KEYS})
        except ParameterError as exc:
            raise ParameterError(f'{where}: {exc}') from None

    def to_mapping(self) -> dict[str, Any]:
        return asdict(self)


class MirrorPd:
    """The PD of the module docstring; :meth:`step` once per tick, in tick order."""

    def __init__(self, params: MirrorPdParams):
        self.params = params
        self._a = math.exp(-params.rate_filter_frequency * params.period)
        self._previous: float | None = None    # last finite angle [rad]
        self._gap = 1                           # ticks since it
        self.rate = 0.0                         # filtered drive rate [rad/s]
        self.command = 0.0                      # last finite beam command [rad]
        self.torque = 0.0                       # last torque [N m]
        self.saturated = False
        self.held = False

    def step(self, angle: float, command: float) -> float:
        """Torque [N m] of this tick from the measured drive angle [rad] and the beam command
        [rad]. A non-finite angle is a missing measurement: the last torque is held and the
        filter does not advance; a non-finite command is ignored (the last one stays)."""
        angle, command = _scalar('angle', angle), _scalar('command', command)
        if math.isfinite(command):
            self.command = command
        if not math.isfinite(angle):
            self.held = True
            self._gap += 1
            return self.torque
        p = self.params
        if self._previous is not None:
            difference = (angle - self._previous) / (self._gap * p.period)
            self.rate = self._a * self.rate + (1.0 - self._a) * difference
        self._previous, self._gap, self.held = angle, 1, False
        torque = p.kp * (self.command / p.drive_ratio - angle) - p.kd * self.rate
        self.saturated = abs(torque) > p.torque_limit
        self.torque = float(np.clip(torque, -p.torque_limit, p.torque_limit))
        return self.torque

    def linear_model(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of the unsaturated controller in discrete time, state [theta_{k-1},
        w_{k-1}], input [theta_k, c_k], output u_k (tick k); the zero state is the first tick's
        (theta_{-1} = theta_0 = 0, w = 0) for a start at rest."""
        p, a = self.params, self._a
        g = (1.0 - a) / p.period
        # w_k = a w_{k-1} + g (theta_k - theta_{k-1});  u_k = -kp theta_k + kp/K_B c_k - kd w_k
        A = np.array([[0.0, 0.0], [-g, a]])
        B = np.array([[1.0, 0.0], [g, 0.0]])
        C = np.array([[p.kd * g, -p.kd * a]])
        D = np.array([[-p.kp - p.kd * g, p.kp / p.drive_ratio]])
        return A, B, C, D


def _scalar(name: str, value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise MeasurementError(f'{name} {value!r}: expected one number') from None


def _error(name: str, value: Any, expected: str) -> ParameterError:
    unit = f' [{UNITS[name]}]' if UNITS.get(name) else ''
    return ParameterError(f'{name} = {value!r}{unit}: expected {expected}')


def load_params_file(path, node_name: str = NODE_NAME) -> MirrorPdParams:
    """The ``ros__parameters`` of ``/**`` and of ``node_name`` in a ROS 2 parameter file
    (node-specific values win, ``apcs_common.params.ros_parameters``), validated.

    Raises:
        ParameterError: naming the file and the problem.
    """
    return MirrorPdParams.from_mapping(ros_parameters(path, node_name, required=True),
                                       where=str(path))
