"""Step-by-step simulation of a plant with held inputs and integer-nanosecond time.

This is what the dynamics node drives (it adds only the messages and the waiting):
inputs are set by name and validated, the state advances by whole steps, and the truth of the
current state is read as plain arrays.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .errors import ModelError
from .nonlinear import quaternion_to_rotation_vector
from .plant import Plant

INTEGRATORS = ('zoh', 'rk4')


class Truth(NamedTuple):
    """The true state of the plant at one time, in SI units and radians."""

    attitude: np.ndarray     # (4,) quaternion x, y, z, w: body relative to the reference frame
    rate: np.ndarray         # (3,) body rate [rad/s], body frame
    apm_angle: np.ndarray    # (n_axes,) drive angles [rad]
    apm_rate: np.ndarray     # (n_axes,) drive rates [rad/s]
    beam: np.ndarray         # (2,) beam pointing error x, y [rad]
    modes: np.ndarray        # (n_modes,) modal coordinates [kg^0.5 m]


def rotation_vector_to_quaternion(theta: np.ndarray) -> np.ndarray:
    x, y, z = (float(v) for v in theta)      # three components: plain floats beat arrays
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return np.array([0.5 * x, 0.5 * y, 0.5 * z, 1.0])
    half = math.sin(angle / 2)
    return np.array([half * (x / angle), half * (y / angle), half * (z / angle),
                     math.cos(angle / 2)])


class Simulator:
    """A plant advanced in whole steps of ``step_ns`` with inputs held between changes.

    Args:
        plant: the plant.
        step_ns: integration step [ns].
        integrator: 'zoh' (linear model, exact) or 'rk4' (nonlinear model).
    """

    def __init__(self, plant: Plant, step_ns: int, integrator: str = 'zoh'):
        if integrator not in INTEGRATORS:
            raise ModelError(f'integrator {integrator!r} unknown; expected one of {INTEGRATORS}')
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
        if integrator == 'zoh':
            self._model = plant.zoh()
            system = plant.linear
            self._C = {name: system.C[system.outputs.slice(name)]
                       for name in ('theta', 'omega', 'beam')}
            if self.drive_axes:
                self._C['theta_AS'] = system.C[system.outputs.slice('theta_AS')]
                self._C['theta_AS_rate'] = system.C[system.outputs.slice('theta_AS_rate')]
            self._C['modes'] = np.vstack(
                [system.C[system.outputs.slice(f'xi.{name}')] for name in asm.modal_blocks]
                or [np.zeros((0, system.A.shape[0]))])
        else:
            self._model = plant.nonlinear()
            # where the truth sits in the nonlinear state (q_flex omits the 3 attitude angles)
            self._drive = slice(asm.drive_q.start - 3, asm.drive_q.stop - 3)
            self._drive_rate = [asm.velocity_index(i)
                                for i in range(asm.drive_q.start, asm.drive_q.stop)]
            self._mode_slices = [slice(s.start - 3, s.stop - 3) for s in asm.modal_blocks.values()]
        self.x = self._model.initial_state()

    def input_size(self, name: str) -> int:
        if name not in self.inputs:
            raise ModelError(f'unknown input {name!r}; expected one of {list(self.inputs)}')
        span = self.inputs[name][0]
        return span.stop - span.start

    def check_input(self, name: str, values, limit: float) -> np.ndarray:
        """Validate an input: right size, finite, |value| <= limit. Returns it as an array."""
        values = np.asarray(values, dtype=float)
        size = self.input_size(name)
        if values.shape != (size,):
            raise ModelError(f'{name}: got {values.shape[0] if values.ndim else 1} values, '
                             f'expected {size}')
        if not np.isfinite(values).all():      # ndarray methods: no np.all wrapper
            raise ModelError(f'{name}: value {values.tolist()} is not finite')
        if (np.abs(values) > limit).any():
            raise ModelError(f'{name}: value {values.tolist()} exceeds the limit {limit:g}')
        return values

    def set_input(self, name: str, values: np.ndarray) -> None:
        self.u[self.inputs[name][0]] = values

    def advance(self, steps: int) -> None:
        """Integrate ``steps`` steps with the inputs held."""
        step, x, u, dt = self._model.step, self.x, self.u, self.dt
        for _ in range(steps):
            x = step(x, u, dt)
        if not np.isfinite(x).all():
            raise ModelError(f'the state became non-finite at t = {self.t_ns * 1e-9:.6f} s')
        self.x = x
        self.t_ns += steps * self.step_ns

    def truth(self) -> Truth:
        x = self.x
        if self.integrator == 'zoh':
            C = self._C
            theta = C['theta'] @ x
            apm = (C['theta_AS'] @ x, C['theta_AS_rate'] @ x) if self.drive_axes else \
                (np.zeros(0), np.zeros(0))
            return Truth(rotation_vector_to_quaternion(theta), C['omega'] @ x, apm[0], apm[1],
                         C['beam'] @ x, C['modes'] @ x)
        model = self._model
        nu = x[model.nu]
        q_flex = x[model.flex]
        modes = np.concatenate([q_flex[s] for s in self._mode_slices] or [np.zeros(0)])
        return Truth(model.attitude(x), nu[0:3].copy(), q_flex[self._drive].copy(),
                     nu[self._drive_rate].copy(), model.beam(x), modes)

    def attitude_error(self) -> np.ndarray:
        """Rotation vector of the attitude [rad] (helper for reports)."""
        return quaternion_to_rotation_vector(self.truth().attitude)
