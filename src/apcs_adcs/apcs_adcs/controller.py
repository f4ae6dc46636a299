"""The discrete-time two-axis antenna drive controller (ADCS), one step per tick.

Inputs at tick k (period T): the RF sensor's beam pointing error ``rf`` (x, y) [rad], the APM
angle sensor's drive angles ``theta`` (apm_az, apm_el) [rad] and the commanded target offset
``cmd`` (x, y) [rad]. Output: the APM motor torques ``u`` (apm_az, apm_el) [N m], applied over
[kT, (k+1)T) (docs/LOCKSTEP.md: the command acts at the time of the measurements it used).

Beam to drive axes (docs/MODEL.md Eq. 24: beam = K_B theta_AS + ...): the beam error relative to
the target, mapped to drive angles, is

    e = K_B^-1 (rf - cmd)                                   [rad of drive angle]

(ETS-VI: K_B = [[0, 0.35], [0.35, 0]], so apm_az acts on beam y and apm_el on beam x.) Per axis:

    rate:      w_k = a w_{k-1} + (1 - a) (theta_k - theta_prev) / (n T),  a = exp(-w_d T)
               (filtered difference of the APM angle; n = ticks since theta_prev, 1 normally)
    PID:       v_k = -kp e_b,k - x_k - kd w_k      (P, I on the RF error; D from the APM angle)
               e_b = K_B^-1 (rf - b cmd): the proportional term sees a share b of the command
               (set-point weight; the integral sees all of it, so the steady state is exact)
               v_k clipped to +-torque_limit
    roll-off:  u_k = F(z) v_k, F the Tustin (pre-warped) image of
               w_f^2 / (s^2 + 2 z_f w_f s + w_f^2)
               u_k clipped to +-torque_limit
    integral:  x_{k+1} = x_k + ki T e_k, |x| <= torque_limit; not updated on a tick where the
               output saturates and the update would push it further (anti-windup)

Missing measurements: a tick whose ``rf`` or ``theta`` has a non-finite component (a sensor in
dropout publishes NaN) is *missing*: the controller outputs its last torque unchanged and does
not advance its filters or integrator; after ``max_hold`` seconds of consecutive missing ticks
it outputs zero (coast) until a complete tick arrives. The first complete tick after a gap
takes the angle difference over the whole gap (n ticks), so a gap makes no rate spike. A
non-finite command is ignored: the last finite command (initially zero) stays in force.

The state is a :class:`ControllerState` (plain arrays): the same inputs from the same state
give bit-for-bit the same torque. :func:`linear_model` gives the same equations, without
the clips, as a discrete state space for the design (``design.py``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .errors import MeasurementError
from .params import AXES, AdcsParams

STATE_NAMES = ('theta_prev', 'rate', 'integral', 'rolloff_1', 'rolloff_2')   # per axis
LINEAR_INPUTS = ('rf.x', 'rf.y', 'theta.apm_az', 'theta.apm_el', 'command.x', 'command.y')


class ControllerState(NamedTuple):
    """Everything the controller remembers; arrays are per drive axis (apm_az, apm_el)."""

    theta_prev: np.ndarray   # (2,) [rad] last valid APM angles (NaN before the first)
    gap: int                 # ticks since theta_prev was measured
    rate: np.ndarray         # (2,) [rad/s] filtered drive rate
    integral: np.ndarray     # (2,) [N m] integrator output x
    rolloff: np.ndarray      # (2, 2) [N m] roll-off filter states, one row per axis
    torque: np.ndarray       # (2,) [N m] last output
    command: np.ndarray      # (2,) [rad] command in force (beam x, y)
    missing: int             # consecutive missing ticks


class StepStatus(NamedTuple):
    """What happened on the last step."""

    held: bool                  # measurements missing: last torque held
    coasting: bool              # missing for longer than max_hold: zero torque
    saturated: np.ndarray       # (2,) bool: the torque (or its pre-filter demand) hit the limit
    integrator_frozen: np.ndarray  # (2,) bool: anti-windup stopped the integrator
    command_ignored: bool       # the command was non-finite; the previous one stays


class Rolloff(NamedTuple):
    """Second-order low-pass as a biquad (transposed direct form II), per axis:
    u = b0 v + s1; s1' = b1 v - a1 u + s2; s2' = b2 v - a2 u."""

    b0: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    a1: np.ndarray
    a2: np.ndarray


def rolloff_coefficients(params: AdcsParams) -> Rolloff:
    """Tustin image of w^2 / (s^2 + 2 zeta w s + w^2), pre-warped so that its natural
    frequency is exactly w [rad/s]; a pass-through on axes with w = 0."""
    T = params.period
    rows = []
    for w, zeta in zip(params.rolloff_frequency, params.rolloff_damping):
        if w == 0:
            rows.append((1.0, 0.0, 0.0, 0.0, 0.0))
            continue
        wa = 2.0 / T * math.tan(w * T / 2.0)
        k = 2.0 / T
        a0 = k * k + 2.0 * zeta * wa * k + wa * wa
        b0 = wa * wa / a0
        rows.append((b0, 2.0 * b0, b0, (2.0 * wa * wa - 2.0 * k * k) / a0,
                     (k * k - 2.0 * zeta * wa * k + wa * wa) / a0))
    return Rolloff(*(np.array(column) for column in zip(*rows)))


def rate_filter_pole(params: AdcsParams) -> np.ndarray:
    """a = exp(-w_d T) per axis: the pole of the rate estimate's first-order low-pass."""
    return np.exp(-params.vector('rate_filter_frequency') * params.period)


def initial_state() -> ControllerState:
    return ControllerState(np.full(2, np.nan), 0, np.zeros(2), np.zeros(2), np.zeros((2, 2)),
                           np.zeros(2), np.zeros(2), 0)


class AdcsController:
    """The ADCS: ``step(rf_error_xy, apm_angles, command_xy) -> torques`` once per tick.

    The state is kept in plain floats (two axes: several times faster than arrays);
    ``state`` and ``status`` give it as :class:`ControllerState` and :class:`StepStatus`.

    Args:
        params: validated parameters.
        state: state to start from (default: :func:`initial_state`).
    """

    def __init__(self, params: AdcsParams, state: ControllerState | None = None):
        self.params = params
        # per-axis coefficients as plain floats (step() works in floats)
        self._binv = params.beam_to_drive.tolist()
        self._a = rate_filter_pole(params).tolist()
        self._f = tuple(c.tolist() for c in rolloff_coefficients(params))
        self._kp, self._ki, self._kd, self._b, self._limit = (
            params.vector(n).tolist()
            for n in ('kp', 'ki', 'kd', 'setpoint_weight', 'torque_limit'))
        self._period = params.period
        self._max_missing = int(math.floor(params.max_hold / params.period + 1e-9))
        self.reset(state)
        # flags of the last step: held, coasting, saturated (2), frozen (2), command ignored
        self._flags = (False, False, (False, False), (False, False), False)

    def reset(self, state: ControllerState | None = None) -> None:
        state = initial_state() if state is None else state
        self._theta = tuple(state.theta_prev.tolist())
        self._gap = int(state.gap)
        self._rate = tuple(state.rate.tolist())
        self._integral = tuple(state.integral.tolist())
        self._rolloff = tuple(tuple(row) for row in np.asarray(state.rolloff).tolist())
        self._torque = tuple(state.torque.tolist())
        self._command = tuple(state.command.tolist())
        self._missing = int(state.missing)

    @property
    def state(self) -> ControllerState:
        return ControllerState(np.array(self._theta), self._gap, np.array(self._rate),
                               np.array(self._integral), np.array(self._rolloff),
                               np.array(self._torque), np.array(self._command), self._missing)

    @property
    def status(self) -> StepStatus:
        held, coasting, saturated, frozen, ignored = self._flags
        return StepStatus(held, coasting, np.array(saturated), np.array(frozen), ignored)

    @property
    def flags(self) -> tuple:
        """The last step's status in plain values: (held, coasting, saturated per axis,
        integrator frozen per axis, command ignored)."""
        return self._flags

    @property
    def torque(self) -> tuple[float, float]:
        """The last torque output [N m]."""
        return self._torque

    def step(self, rf_error_xy, apm_angles, command_xy) -> np.ndarray:
        """One tick: beam error (x, y) [rad], APM angles (apm_az, apm_el) [rad], command (x, y)
        [rad] -> APM torques (apm_az, apm_el) [N m]. Non-finite rf or angles: missing tick.

        Raises:
            MeasurementError: if an input does not have two components.
        """
        r0, r1 = _pair('rf_error_xy', rf_error_xy)
        t0, t1 = _pair('apm_angles', apm_angles)
        c0, c1 = _pair('command_xy', command_xy)
        isfinite = math.isfinite
        command_ignored = not (isfinite(c0) and isfinite(c1))
        if command_ignored:
            c0, c1 = self._command
        else:
            self._command = (c0, c1)
        if not (isfinite(r0) and isfinite(r1) and isfinite(t0) and isfinite(t1)):
            missing = self._missing + 1
            coasting = missing > self._max_missing
            if coasting:
                self._torque = (0.0, 0.0)
            self._gap += 1
            self._missing = missing
            self._flags = (True, coasting, (False, False), (False, False), command_ignored)
            return np.array(self._torque)
        # the equations of the module docstring per axis in plain floats
        (b00, b01), (b10, b11) = self._binv
        d0, d1 = r0 - c0, r1 - c1
        e = (b00 * d0 + b01 * d1, b10 * d0 + b11 * d1)
        weight = self._b
        p0, p1 = b00 * c0 + b01 * c1, b10 * c0 + b11 * c1
        e_p = (b00 * r0 + b01 * r1 - weight[0] * p0, b10 * r0 + b11 * r1 - weight[1] * p1)
        prev0, prev1 = self._theta
        if isfinite(prev0) and isfinite(prev1):
            span = max(self._gap, 1) * self._period
            difference = ((t0 - prev0) / span, (t1 - prev1) / span)
        else:
            difference = (0.0, 0.0)
        rate_prev, integral_prev, rolloff_prev = self._rate, self._integral, self._rolloff
        a, kp, ki, kd, limit = self._a, self._kp, self._ki, self._kd, self._limit
        b0, b1, b2, a1, a2 = self._f
        period = self._period
        rate, integral, rolloff, torque = [], [], [], []
        saturated, frozen = [], []
        for i in (0, 1):
            lim = limit[i]
            w = a[i] * rate_prev[i] + (1.0 - a[i]) * difference[i]
            demand = -kp[i] * e_p[i] - integral_prev[i] - kd[i] * w
            v = min(max(demand, -lim), lim)
            filtered = b0[i] * v + rolloff_prev[i][0]
            torque.append(min(max(filtered, -lim), lim))
            rolloff.append((b1[i] * v - a1[i] * filtered + rolloff_prev[i][1],
                            b2[i] * v - a2[i] * filtered))
            up = demand > lim or filtered > lim
            down = demand < -lim or filtered < -lim
            increment = ki[i] * period * e[i]
            # the integrator enters v as -x: a positive increment pushes the torque down
            hold = (up and increment < 0) or (down and increment > 0)
            x = integral_prev[i] if hold else integral_prev[i] + increment
            integral.append(min(max(x, -lim), lim))
            rate.append(w)
            saturated.append(up or down)
            frozen.append(hold)
        self._theta, self._gap, self._missing = (t0, t1), 1, 0
        self._rate, self._integral = tuple(rate), tuple(integral)
        self._rolloff, self._torque = tuple(rolloff), tuple(torque)
        self._flags = (False, False, tuple(saturated), tuple(frozen), command_ignored)
        return np.array(torque)


class LinearController(NamedTuple):
    """x' = A x + B y, u = C x + D y over y = [rf (2), theta (2), command (2)] (LINEAR_INPUTS)
    and x = per-axis blocks of STATE_NAMES; u = torques (apm_az, apm_el) [N m]."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]


def linear_model(params: AdcsParams) -> LinearController:
    """The controller without its clips (torque limit, anti-windup, missing ticks) as a
    discrete state space at its period, for loop analysis. It equals :class:`AdcsController`
    from a state whose theta_prev is the first angle, while no clip acts (tested)."""
    T = params.period
    a = rate_filter_pole(params)
    f = rolloff_coefficients(params)
    kp, ki, kd, b = (params.vector(n) for n in ('kp', 'ki', 'kd', 'setpoint_weight'))
    binv = params.beam_to_drive
    n = len(STATE_NAMES)
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 6))
    C = np.zeros((2, 2 * n))
    D = np.zeros((2, 6))
    for i in range(2):
        o = n * i
        c = (1.0 - a[i]) / T
        # rate w_k = a w + c theta_i - c theta_prev; e_i = binv[i] (rf - cmd)
        e_row = np.concatenate([binv[i], np.zeros(2), -binv[i]])
        p_row = np.concatenate([binv[i], np.zeros(2), -b[i] * binv[i]])
        theta_row = np.zeros(6)
        theta_row[2 + i] = 1.0
        # v = -kp e_b - x - kd w_k, as (state row, input row)
        v_x = np.zeros(2 * n)
        v_x[o + 0] = kd[i] * c
        v_x[o + 1] = -kd[i] * a[i]
        v_x[o + 2] = -1.0
        v_y = -kp[i] * p_row - kd[i] * c * theta_row
        A[o + 0] = 0.0
        B[o + 0] = theta_row
        A[o + 1, o + 0], A[o + 1, o + 1] = -c, a[i]
        B[o + 1] = c * theta_row
        A[o + 2, o + 2] = 1.0
        B[o + 2] = ki[i] * T * e_row
        # u = b0 v + s1; s1' = (b1 - a1 b0) v - a1 s1 + s2; s2' = (b2 - a2 b0) v - a2 s1
        s1, s2 = o + 3, o + 4
        C[i] = f.b0[i] * v_x
        C[i, s1] += 1.0
        D[i] = f.b0[i] * v_y
        g1, g2 = f.b1[i] - f.a1[i] * f.b0[i], f.b2[i] - f.a2[i] * f.b0[i]
        A[s1] += g1 * v_x
        A[s1, s1] += -f.a1[i]
        A[s1, s2] += 1.0
        B[s1] = g1 * v_y
        A[s2] += g2 * v_x
        A[s2, s1] += -f.a2[i]
        B[s2] = g2 * v_y
    names = tuple(f'{name}.{axis}' for axis in AXES for name in STATE_NAMES)
    return LinearController(A, B, C, D, names)


def state_vector(state: ControllerState) -> np.ndarray:
    """The linear model's state vector of a controller state (theta_prev NaN taken as 0)."""
    theta = np.nan_to_num(state.theta_prev)
    return np.concatenate([[theta[i], state.rate[i], state.integral[i], state.rolloff[i, 0],
                            state.rolloff[i, 1]] for i in range(2)])


def _pair(name: str, values) -> tuple[float, float]:
    try:
        first, second = values
        return float(first), float(second)
    except (TypeError, ValueError):
        raise MeasurementError(f'{name}: {values!r} is not two numbers; expected 2 '
                               'components') from None
