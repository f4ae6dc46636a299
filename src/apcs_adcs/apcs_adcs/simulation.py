"""Closed-loop time responses: the ADCS controller (the real one, clips included) on the plant.

The plant is held by exact ZOH at the controller period (``loop.discrete_plant``), the body
free or with the stand-in ACS PD closed (``loop.AcsPd``). At each tick t = k T the ideal sensors
give the beam error and APM angles of the state at t, the controller computes the torques from
them, and the plant integrates over [t, t + T) with them held: the lock-step cycle of
docs/LOCKSTEP.md without sensor noise or latency.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from .controller import AdcsController
from .loop import AcsPd, DiscretePlant, discrete_plant
from .params import AdcsParams


class Response(NamedTuple):
    """One row per tick k (time k T); beam and torque are those of tick k."""

    time: np.ndarray        # [s] (n,)
    beam: np.ndarray        # [rad] (n, 2) beam pointing error x, y
    target: np.ndarray      # [rad] (n, 2) commanded target offset x, y
    apm: np.ndarray         # [rad] (n, 2) drive angles apm_az, apm_el
    torque: np.ndarray      # [N m] (n, 2) commanded APM torques
    body: np.ndarray        # [rad] (n, 3) body attitude (small angles)
    saturated: np.ndarray   # (n, 2) bool

    @property
    def error(self) -> np.ndarray:
        """Beam pointing error relative to the target [rad] (n, 2)."""
        return self.beam - self.target


class StepMetrics(NamedTuple):
    """Step response figures against a stated tolerance band."""

    overshoot: float        # [1] peak beyond the target over the step size
    settling_time: float    # [s] from the step until the response stays within the band
    tolerance: float        # [1] band half-width over the step size (e.g. 0.05)
    final_error: float      # [1] |y - target| at the end over the step size


def simulate(plant, params: AdcsParams, duration: float, *,
             command: Sequence[float] | Callable[[float], Sequence[float]] = (0.0, 0.0),
             disturbance: Sequence[float] = (0.0, 0.0, 0.0), disturbance_start: float = 0.0,
             disturbance_duration: float = 0.4, acs: AcsPd | None = AcsPd(),
             gain: Sequence[float] = (1.0, 1.0),
             dp: DiscretePlant | None = None) -> Response:
    """Run the closed loop from rest for ``duration`` [s].

    Args:
        plant: an apcs_dynamics Plant.
        params: controller parameters (the period is the simulation step).
        command: target offset (x, y) [rad] from t = 0, or a function of t [s] giving it.
        disturbance: body torque T_dist (x, y, z) [N m], applied from ``disturbance_start``
            for ``disturbance_duration`` [s].
        acs: the stand-in ACS PD, or None for a free body.
        gain: factor on each axis' torque between controller and plant (the loop gain).
        dp: a discrete plant made beforehand (else made here).
    """
    T = params.period
    dp = discrete_plant(plant, T, acs) if dp is None else dp
    steps = int(round(duration / T)) + 1
    controller = AdcsController(params)
    gain = np.asarray(gain, dtype=float)
    d_on = dp.G_dist @ np.asarray(disturbance, dtype=float)
    start = int(round(disturbance_start / T))
    stop = start + int(round(disturbance_duration / T))
    target_of = command if callable(command) else (lambda t, c=np.asarray(command, float): c)
    x = np.zeros(dp.Phi.shape[0])
    out = {name: np.zeros((steps, size)) for name, size in
           (('beam', 2), ('target', 2), ('apm', 2), ('torque', 2), ('body', 3))}
    saturated = np.zeros((steps, 2), dtype=bool)
    for k in range(steps):
        t = k * T
        y = dp.C_meas @ x
        target = np.asarray(target_of(t), dtype=float)
        torque = controller.step(y[:2], y[2:], target)
        out['beam'][k], out['apm'][k], out['target'][k] = y[:2], y[2:], target
        out['torque'][k] = torque
        out['body'][k] = dp.C_body[:3] @ x
        saturated[k] = controller.status.saturated
        x = dp.Phi @ x + dp.G_drive @ (gain * torque)
        if start <= k < stop:
            x = x + d_on
    return Response(np.arange(steps) * T, out['beam'], out['target'], out['apm'],
                    out['torque'], out['body'], saturated)


def step_metrics(time: np.ndarray, y: np.ndarray, step: float, tolerance: float = 0.05,
                 start: float = 0.0) -> StepMetrics:
    """Overshoot and settling time of ``y`` [any unit] after a step of size ``step`` at
    ``start`` [s] from 0: settled when |y - step| <= tolerance |step| from then on."""
    after = time >= start
    t, y = time[after], y[after]
    error = np.abs(y - step) / abs(step)
    outside = np.flatnonzero(error > tolerance)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == len(t) - 1:
        settling = math.inf
    else:
        settling = float(t[outside[-1] + 1] - start)
    overshoot = max(0.0, float(np.max(np.sign(step) * (y - step))) / abs(step))
    return StepMetrics(overshoot, settling, tolerance, float(error[-1]))


def oscillation_growth(response: Response, axis: int, window: float) -> float:
    """How the torque oscillation of ``axis`` grows: the largest tick-to-tick change of its
    torque over the last ``window`` [s] over that of the window before. Above 1: growing
    (unstable), below 1: decaying. Differencing removes the steady part and favours the
    fast (boom-band) oscillation over the slow modes."""
    change = np.abs(np.diff(response.torque[:, axis]))
    n = int(round(window / (response.time[1] - response.time[0])))
    if 2 * n > change.size:
        raise ValueError(f'window {window} s: the response is shorter than two windows')
    late, early = change[-n:].max(), change[-2 * n:-n].max()
    return float(late / early) if early > 0 else math.inf
