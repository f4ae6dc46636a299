"""Open-loop time responses of a plant to a body torque pulse, linear and nonlinear."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .assembly import AXES
from .plant import Plant


class Response(NamedTuple):
    """Sampled response; every array has one row per sample."""

    time: np.ndarray          # [s]
    theta: np.ndarray         # [rad] (n, 3) attitude (rotation vector for the nonlinear model)
    omega: np.ndarray         # [rad/s] (n, 3)
    beam: np.ndarray          # [rad] (n, 2)
    modes: dict[str, np.ndarray]  # name -> (n, modes) modal coordinates [kg^0.5 m]


def torque_pulse_response(plant: Plant, torque_B: np.ndarray, pulse: float, duration: float,
                          dt: float = 1e-3, sample_every: int = 10,
                          nonlinear: bool = False) -> Response:
    """Response from rest to a body torque ``torque_B`` [N m] held for ``pulse`` [s].

    The linear model is stepped by exact ZOH, the nonlinear one by RK4, both at ``dt`` [s].
    """
    asm = plant.assembly
    steps = int(round(duration / dt))
    pulse_steps = int(round(pulse / dt))
    u_on = np.zeros(asm.nu)
    u_on[asm.inputs['T_dist'][0]] = torque_B
    u_off = np.zeros(asm.nu)
    if nonlinear:
        model = plant.nonlinear()
        x = model.initial_state()
        omega_slice = slice(model.nu.start, model.nu.start + 3)

        def sample(x):
            modes = {name: x[model.flex][s.start - 3:s.stop - 3]
                     for name, s in asm.modal_blocks.items()}
            return model.rotation_vector(x), x[omega_slice], model.beam(x), modes
    else:
        model = plant.zoh()
        x = model.initial_state()
        outputs = plant.linear.outputs
        C = plant.linear.C

        def sample(x):
            y = C @ x
            modes = {name: y[outputs.slice(f'xi.{name}')] for name in asm.modal_blocks}
            return (y[outputs.slice('theta')], y[outputs.slice('omega')],
                    y[outputs.slice('beam')], modes)
    times, thetas, omegas, beams = [], [], [], []
    modes: dict[str, list] = {name: [] for name in asm.modal_blocks}
    for k in range(steps + 1):
        if k % sample_every == 0:
            theta, omega, beam, modal = sample(x)
            times.append(k * dt)
            thetas.append(theta)
            omegas.append(omega)
            beams.append(beam)
            for name, values in modal.items():
                modes[name].append(values)
        if k < steps:
            x = model.step(x, u_on if k < pulse_steps else u_off, dt)
    return Response(np.array(times), np.array(thetas), np.array(omegas), np.array(beams),
                    {name: np.array(values) for name, values in modes.items()})


def summarise(response: Response) -> dict:
    """Peak figures of a response, in SI units and degrees where marked."""
    summary = {
        'duration_s': float(response.time[-1]),
        'peak_rate_rad_s': {AXES[i]: float(np.max(np.abs(response.omega[:, i])))
                            for i in range(3)},
        'final_attitude_deg': {AXES[i]: float(np.degrees(response.theta[-1, i]))
                               for i in range(3)},
        'peak_beam_error_deg': {axis: float(np.degrees(np.max(np.abs(response.beam[:, i]))))
                                for i, axis in enumerate(('x', 'y'))},
        'peak_modal_coordinate': {name: float(np.max(np.abs(values), initial=0.0))
                                  for name, values in response.modes.items()},
    }
    return summary
