"""The discrete-time three-axis attitude controller (zero-momentum reaction wheels).

Per body axis i (x roll, y pitch, z yaw), at each tick k of period T, from the measured attitude
error theta_k [rad] (earth sensor roll, pitch; yaw) and body rate omega_k [rad/s] (gyro):

    sigma_k = sigma_{k-1} + T theta_k                       integral of the attitude error
    v_k     = kp theta_k + kd omega_k + ki sigma_k          PID (the rate term from the gyro)
    w_k     = N(z) F(z) v_k                                 roll-off low-pass F, optional notch N
    T_k     = -sat(w_k, torque_limit)                       commanded body torque [N m]

F is the second-order low-pass wf^2 / (s^2 + 2 zf wf s + wf^2) and N the notch
(s^2 + 2 zz wn s + wn^2) / (s^2 + 2 zp wn s + wn^2), both by the Tustin transform prewarped at
their frequency (:mod:`apcs_acs.filters`). The command applies from the tick of the
measurements it used (docs/LOCKSTEP.md: computation takes no simulated time); the plant holds
it for one period (zero-order hold).

Anti-windup (conditional integration): when w_k with the new integral would exceed the limit
and the integral increment pushes it further the same way (sign theta_k = sign w_k), the
integral keeps sigma_{k-1} on that axis and v_k, w_k are recomputed with it.

Missing measurements: an axis whose theta_k or omega_k is not finite (NaN: a sensor dropout,
docs/LOCKSTEP.md section 5) holds its last output torque and freezes its state (integral and
filter); after ``max_hold`` seconds of consecutive missing ticks it coasts with zero torque.
The other axes go on normally. The state depends only on the inputs: the same sequence of
measurements gives the same torques bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from . import filters
from .errors import MeasurementError
from .params import AcsParams


@dataclass(frozen=True)
class ControllerState:
    """Everything the controller remembers between ticks (arrays copied on construction).

    Attributes:
        integral: sigma, integral of the attitude error per axis [rad s] (3,).
        filter: direct form II transposed states (sections = low-pass, notch; 2; 3 axes).
        torque: last output torque per axis [N m] (3,).
        held: consecutive ticks with missing measurements per axis (3,) int.
    """

    integral: np.ndarray = field(default_factory=lambda: np.zeros(3))
    filter: np.ndarray = field(default_factory=lambda: np.zeros((2, 2, 3)))
    torque: np.ndarray = field(default_factory=lambda: np.zeros(3))
    held: np.ndarray = field(default_factory=lambda: np.zeros(3, dtype=np.int64))

    def __post_init__(self):
        for name, shape, dtype in (('integral', (3,), float), ('filter', (2, 2, 3), float),
                                   ('torque', (3,), float), ('held', (3,), np.int64)):
            value = np.array(getattr(self, name), dtype=dtype)
            if value.shape != shape:
                raise MeasurementError(f'controller state {name} has shape {value.shape}; '
                                       f'expected {shape}')
            value.setflags(write=False)
            object.__setattr__(self, name, value)


class StepInfo(NamedTuple):
    """What happened on each axis at the last tick (bool arrays (3,))."""

    saturated: np.ndarray   # |w| > torque_limit: the command was clipped
    missing: np.ndarray     # theta or omega not finite: last torque held, state frozen
    coasting: np.ndarray    # missing for longer than max_hold: zero torque


class Coefficients(NamedTuple):
    """The discrete filter sections of a parameter set."""

    lowpass: filters.Biquad
    notch: filters.Biquad


def coefficients(params: AcsParams) -> Coefficients:
    T = params.period
    return Coefficients(
        filters.lowpass(params.array('rolloff_frequency'), params.array('rolloff_damping'), T),
        filters.notch(params.array('notch_frequency'), params.array('notch_zeta_zero'),
                      params.array('notch_zeta_pole'), T))


def _filter(coeffs: Coefficients, state: np.ndarray, v: np.ndarray):
    y, low = filters.step(coeffs.lowpass, state[0], v)
    w, notch = filters.step(coeffs.notch, state[1], y)
    return w, np.stack([low, notch])


def _measurement(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,):
        raise MeasurementError(f'{name} has shape {array.shape}; expected 3 values (x, y, z)')
    return array


def step(params: AcsParams, coeffs: Coefficients, state: ControllerState, attitude_rad,
         rate_rad_s) -> tuple[np.ndarray, ControllerState, StepInfo]:
    """One controller tick: (torque [N m] (3,), next state, info). Pure function.

    Args:
        attitude_rad: measured attitude error theta (roll, pitch, yaw) [rad] (3,).
        rate_rad_s: measured body rate omega_BN_B [rad/s] (3,).
    """
    theta = _measurement('attitude', attitude_rad)
    omega = _measurement('rate', rate_rad_s)
    missing = ~(np.isfinite(theta) & np.isfinite(omega))
    theta = np.where(missing, 0.0, theta)
    omega = np.where(missing, 0.0, omega)
    T = params.period
    kp, kd, ki = params.array('kp'), params.array('kd'), params.array('ki')
    limit = params.array('torque_limit')

    integral = state.integral + T * theta
    w, filt = _filter(coeffs, state.filter, kp * theta + kd * omega + ki * integral)
    freeze = (ki > 0) & (np.abs(w) > limit) & (np.sign(theta) == np.sign(w))
    if freeze.any():
        w_frozen, filt_frozen = _filter(coeffs, state.filter,
                                        kp * theta + kd * omega + ki * state.integral)
        integral = np.where(freeze, state.integral, integral)
        w = np.where(freeze, w_frozen, w)
        filt = np.where(freeze, filt_frozen, filt)
    saturated = (np.abs(w) > limit) & ~missing
    torque = -np.clip(w, -limit, limit)

    held = np.where(missing, state.held + 1, 0)
    hold_ticks = math.inf if math.isinf(params.max_hold) else \
        math.floor(params.max_hold / T + 1e-9)
    coasting = missing & (held > hold_ticks)
    torque = np.where(missing, np.where(coasting, 0.0, state.torque), torque)
    nxt = ControllerState(integral=np.where(missing, state.integral, integral),
                          filter=np.where(missing, state.filter, filt),
                          torque=torque, held=held)
    return torque, nxt, StepInfo(saturated, missing, coasting)


class AttitudeController:
    """The controller with its state held in the object.

    >>> acs = AttitudeController(default_params())
    >>> torque_N_m = acs.step(attitude_rad, rate_rad_s)   # once per tick, in order
    """

    def __init__(self, params: AcsParams, state: ControllerState | None = None):
        self.params = params
        self.coefficients = coefficients(params)
        self.state = ControllerState() if state is None else state
        self.info = StepInfo(*(np.zeros(3, dtype=bool) for _ in range(3)))

    def step(self, attitude_rad, rate_rad_s) -> np.ndarray:
        """Torque command [N m] (3,) for this tick's measurements; advances the state."""
        torque, self.state, self.info = step(self.params, self.coefficients, self.state,
                                             attitude_rad, rate_rad_s)
        return torque

    def reset(self) -> None:
        self.state = ControllerState()
