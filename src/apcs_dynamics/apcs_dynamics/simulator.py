"""Step-by-step simulation of a plant with held inputs and integer-nanosecond time.

This is what the dynamics core drives (``core.py``; it adds only the messages and the lock-step
rule): inputs are set by name and validated, the state advances by whole steps with the inputs
held, and the truth of the current state is read as plain arrays (``truth``) or floats
(``truth_values``).

Integrators, by name (:data:`INTEGRATORS`):

- ``zoh``: the linear model, exact zero-order hold. ``advance(n)`` is one exact step over the
  held interval n dt (Phi(n dt), Gamma(n dt), cached per n): the same state as n steps of dt up
  to round-off, for a tenth of the cost at the ETS-VI rates (inputs held over 10 ms, 1 ms grid).
- ``rk4``: the nonlinear model, n classical Runge-Kutta steps of dt.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from apcs_common.rotations import rotation_vector_to_quaternion

from .errors import ModelError
from .nonlinear import quaternion_to_rotation_vector
from .plant import Plant


class Truth(NamedTuple):
    """The true state of the plant at one time, in SI units and radians."""

    attitude: np.ndarray     # (4,) quaternion x, y, z, w: body relative to the reference frame
    rate: np.ndarray         # (3,) body rate [rad/s], body frame
    apm_angle: np.ndarray    # (n_axes,) drive angles [rad]
    apm_rate: np.ndarray     # (n_axes,) drive rates [rad/s]
    beam: np.ndarray         # (2,) beam pointing error x, y [rad]
    modes: np.ndarray        # (n_modes,) modal coordinates [kg^0.5 m]


class ZohIntegration:
    """The linear model, exact ZOH over each held interval."""

    def __init__(self, plant: Plant, step_ns: int):
        self._model = plant.zoh()
        self._system = plant.linear
        self._step_ns = step_ns
        self._steps: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        asm = plant.assembly
        outputs = self._system.outputs
        names = ['theta', 'omega', 'beam'] + (['theta_AS', 'theta_AS_rate']
                                              if asm.drive_axes else [])
        rows = [self._system.C[outputs.slice(name)] for name in names]
        rows += [self._system.C[outputs.slice(f'xi.{name}')] for name in asm.modal_blocks]
        self._C = np.vstack(rows)
        n_drive = len(asm.drive_axes)
        self._cut = (3, 6, 8, 8 + n_drive, 8 + 2 * n_drive)

    def initial_state(self) -> np.ndarray:
        return self._model.initial_state()

    def advance(self, x: np.ndarray, u: np.ndarray, steps: int) -> np.ndarray:
        pair = self._steps.get(steps)
        if pair is None:
            if len(self._steps) >= 16:
                self._steps.pop(next(iter(self._steps)))
            pair = self._steps[steps] = self._system.discretize(steps * self._step_ns * 1e-9)
        phi, gamma = pair
        return phi @ x + gamma @ u

    def truth_values(self, x: np.ndarray) -> tuple[list, ...]:
        y = (self._C @ x).tolist()
        a, b, c, d, e = self._cut
        return rotation_vector_to_quaternion(y[:a]), y[a:b], y[c:d], y[d:e], y[b:c], y[e:]


class Rk4Integration:
    """The nonlinear model, classical RK4 steps of dt."""

    def __init__(self, plant: Plant, step_ns: int):
        self._model = plant.nonlinear()
        self._dt = step_ns * 1e-9
        asm = plant.assembly
        # where the truth sits in the nonlinear state (q_flex omits the 3 attitude angles)
        self._drive = slice(asm.drive_q.start - 3, asm.drive_q.stop - 3)
        self._drive_rate = [asm.velocity_index(i)
                            for i in range(asm.drive_q.start, asm.drive_q.stop)]
        self._mode_slices = [slice(s.start - 3, s.stop - 3) for s in asm.modal_blocks.values()]

    def initial_state(self) -> np.ndarray:
        return self._model.initial_state()

    def advance(self, x: np.ndarray, u: np.ndarray, steps: int) -> np.ndarray:
        step, dt = self._model.step, self._dt
        for _ in range(steps):
            x = step(x, u, dt)
        return x

    def truth_values(self, x: np.ndarray) -> tuple[list, ...]:
        model = self._model
        nu = x[model.nu]
        q_flex = x[model.flex]
        modes = [value for s in self._mode_slices for value in q_flex[s].tolist()]
        return (model.attitude(x).tolist(), nu[0:3].tolist(), q_flex[self._drive].tolist(),
                nu[self._drive_rate].tolist(), model.beam(x).tolist(), modes)


INTEGRATORS = {'zoh': ZohIntegration, 'rk4': Rk4Integration}


class Simulator:
    """A plant advanced in whole steps of ``step_ns`` with inputs held between changes.

    Args:
        plant: the plant.
        step_ns: integration step [ns].
        integrator: a name of :data:`INTEGRATORS`: 'zoh' (linear model, exact) or 'rk4'
            (nonlinear model).
    """

    def __init__(self, plant: Plant, step_ns: int, integrator: str = 'zoh'):
        if integrator not in INTEGRATORS:
            raise ModelError(f'integrator {integrator!r} unknown; expected one of '
                             f'{list(INTEGRATORS)}')
        if step_ns <= 0:
            raise ModelError(f'step {step_ns} ns is not positive')
        self.plant = plant
        self.step_ns = step_ns
        self.dt = step_ns * 1e-9
        self.integrator = integrator
        asm = plant.assembly
        self.inputs = asm.inputs
        self.drive_axes = asm.drive_axes
        self.mode_names = tuple(f'xi.{name}.{i}' for name, block in asm.modal_blocks.items()
                                for i in range(block.stop - block.start))
        self.u = np.zeros(asm.nu)
        self.t_ns = 0
        self._integration = INTEGRATORS[integrator](plant, step_ns)
        self.x = self._integration.initial_state()

    def input_size(self, name: str) -> int:
        if name not in self.inputs:
            raise ModelError(f'unknown input {name!r}; expected one of {list(self.inputs)}')
        span = self.inputs[name][0]
        return span.stop - span.start

    def check_input(self, name: str, values, limit: float) -> tuple[float, ...]:
        """Validate an input: right size, finite, |value| <= limit. Returns it as floats."""
        try:
            values = tuple(map(float, values))
        except (TypeError, ValueError):
            raise ModelError(f'{name}: {values!r} is not a sequence of numbers') from None
        size = self.input_size(name)
        if len(values) != size:
            raise ModelError(f'{name}: got {len(values)} values, expected {size}')
        for value in values:
            if not math.isfinite(value):
                raise ModelError(f'{name}: value {list(values)} is not finite')
        for value in values:
            if abs(value) > limit:
                raise ModelError(f'{name}: value {list(values)} exceeds the limit {limit:g}')
        return values

    def set_input(self, name: str, values) -> None:
        self.u[self.inputs[name][0]] = values

    def advance(self, steps: int) -> None:
        """Integrate ``steps`` steps with the inputs held."""
        if steps <= 0:
            return
        x = self._integration.advance(self.x, self.u, steps)
        if not np.isfinite(x).all():
            raise ModelError(f'the state became non-finite at t = {self.t_ns * 1e-9:.6f} s')
        self.x = x
        self.t_ns += steps * self.step_ns

    def truth_values(self) -> tuple[list, ...]:
        """The truth as lists of floats: attitude (x, y, z, w), rate, APM angles, APM rates,
        beam (x, y), modal coordinates (the fields of :class:`Truth`, in order)."""
        return self._integration.truth_values(self.x)

    def truth(self) -> Truth:
        return Truth(*(np.array(values, dtype=float) for values in self.truth_values()))

    def attitude_error(self) -> np.ndarray:
        """Rotation vector of the attitude [rad] (helper for reports)."""
        return quaternion_to_rotation_vector(self.truth().attitude)
