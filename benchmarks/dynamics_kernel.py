"""Dynamics kernel benchmark: steps per second of the ZOH and nonlinear RK4 integrators.

    python benchmarks/dynamics_kernel.py [--sim-time 1000] [--modes 3 10 30 100]

For each total mode count, a three-axis spacecraft (reaction wheels, a reflector and two
paddles sharing the modes, and a boom with a two-axis subreflector) is stepped through
``--sim-time`` seconds of simulated time at a 1 ms step with a held input, through the public
``step(x, u, dt)`` API. Beside each, in the same run, a bare NumPy loop ``x = Phi @ x +
Gamma @ u`` of the same size gives the floor, and the ratio is printed. Memory: the resident
set size is sampled every 10 % of the run; its growth from the first to the last sample shows
whether memory stays flat in simulated time.

Targets on the 2-core development machine (issue 2): ZOH >= 300,000 steps/s with 10 modes,
nonlinear RK4 >= 50,000 steps/s (10 modes), memory flat.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tests'))
from plants import q  # noqa: E402

from apcs_dynamics.params import parse_plant  # noqa: E402
from apcs_dynamics.plant import Plant  # noqa: E402

DT = 1e-3


def benchmark_plant(modes: int) -> Plant:
    """A spacecraft with ``modes`` modal coordinates in all (boom: 2, or 1 if modes < 3)."""
    rng = np.random.default_rng(modes)
    boom_modes = 2 if modes >= 3 else 1
    rest = modes - boom_modes
    split = [rest - 2 * (rest // 3), rest // 3, rest // 3]
    appendages = []
    for name, count in zip(('reflector', 'paddle_north', 'paddle_south'), split):
        if count == 0:
            continue
        appendages.append({
            'name': name, 'origin': q(rng.uniform(-2, 2, 3), 'm'), 'mass': q(30.0, 'kg'),
            'frequencies': q(np.sort(rng.uniform(0.5, 60.0, count)), 'rad/s'),
            'damping': q([0.005] * count, '1'),
            'P': q(rng.uniform(-0.3, 0.3, (3, count)), 'kg^0.5'),
            'H': q(rng.uniform(-0.6, 0.6, (3, count)), 'kg^0.5 m')})
    data = {
        'apcs_plant': 1, 'name': f'bench{modes}', 'description': 'benchmark plant',
        'body': {'dofs': ['rx', 'ry', 'rz'], 'mass': q(2000.0, 'kg'),
                 'center_of_mass': q([0.0, 0.0, 0.0], 'm'),
                 'inertia': q(np.diag([2600.0, 1900.0, 2300.0]), 'kg m^2'),
                 'wheels': {'momentum': q([0.0, 0.0, 0.0], 'N m s')}},
        'appendages': appendages,
        'subreflector': {
            'name': 'boom',
            'axes': [{'name': 'apm_az', 'axis': q([1.0, 0.0, 0.0], '1'),
                      'displacement_direction': q([0.0, 1.0, 0.0], '1')},
                     {'name': 'apm_el', 'axis': q([0.0, 1.0, 0.0], '1'),
                      'displacement_direction': q([1.0, 0.0, 0.0], '1')}],
            'boom': {'origin': q([0.5, 0.3, 1.4], 'm'),
                     'frequencies': q(np.linspace(6.0, 9.0, boom_modes), 'rad/s'),
                     'damping': q([0.01] * boom_modes, '1'),
                     'P': q(rng.uniform(-1, 1, (3, boom_modes)), 'kg^0.5'),
                     'H': q(rng.uniform(-1, 1, (3, boom_modes)), 'kg^0.5 m'),
                     'tip_position': q([0.0, 0.0, 2.0], 'm'),
                     'tip_translation': q(rng.uniform(-0.06, 0.06, (3, boom_modes)), 'kg^-0.5'),
                     'tip_rotation': q(rng.uniform(-0.16, 0.16, (3, boom_modes)),
                                       'kg^-0.5 m^-1')},
            'mass': q(4.0, 'kg'), 'center_of_mass': q([0.0, 0.0, 0.0], 'm'),
            'inertia': q(np.diag([0.15, 0.15, 0.2]), 'kg m^2'),
            'bearing_stiffness': q([2.0, 2.0], 'N m/rad'),
            'drive_ratio': q([[0.3, 0.0], [0.0, 0.3]], '1'), 'gamma': q(0.4, 'rad/m')},
    }
    return Plant(parse_plant(data))


def rss_kib() -> int:
    with open('/proc/self/statm') as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() // 1024


def run(step, x, u, steps: int) -> tuple[float, int]:
    """Steps per second and RSS growth [KiB] between the first and last tenth of the run."""
    chunk = max(steps // 10, 1)
    samples = []
    start = time.perf_counter()
    done = 0
    while done < steps:
        for _ in range(min(chunk, steps - done)):
            x = step(x, u, DT)
        done += chunk
        samples.append(rss_kib())
    elapsed = time.perf_counter() - start
    if not np.all(np.isfinite(x)):
        raise RuntimeError('the integration diverged')
    return steps / elapsed, samples[-1] - samples[0]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--sim-time', type=float, default=1000.0, help='simulated seconds')
    parser.add_argument('--modes', type=int, nargs='+', default=[3, 10, 30, 100])
    args = parser.parse_args()
    steps = int(round(args.sim_time / DT))
    print(f'{steps} steps of {DT * 1e3:g} ms ({args.sim_time:g} s simulated) per case')
    header = (f'{"modes":>5} {"states":>6} {"ZOH step/s":>11} {"bare loop/s":>11} '
              f'{"ZOH/bare":>8} {"RK4 step/s":>11} {"RK4 states":>10} '
              f'{"RSS growth ZOH/RK4 [KiB]":>25}')
    print(header)
    for modes in args.modes:
        plant = benchmark_plant(modes)
        zoh = plant.zoh()
        u = np.zeros(plant.assembly.nu)
        u[plant.assembly.inputs['T_dist'][0]] = [1e-3, 0.0, 0.0]
        zoh_rate, zoh_growth = run(zoh.step, zoh.initial_state(), u, steps)
        phi, gamma = plant.linear.discretize(DT)

        def bare(x, u, dt, phi=phi, gamma=gamma):
            return phi @ x + gamma @ u
        bare_steps = min(steps, 300_000)
        start = time.perf_counter()
        x = zoh.initial_state()
        for _ in range(bare_steps):
            x = phi @ x + gamma @ u
        bare_rate = bare_steps / (time.perf_counter() - start)
        model = plant.nonlinear()
        rk4_rate, rk4_growth = run(model.step, model.initial_state(), u, steps)
        print(f'{modes:>5} {zoh.initial_state().size:>6} {zoh_rate:>11,.0f} {bare_rate:>11,.0f} '
              f'{zoh_rate / bare_rate:>8.2f} {rk4_rate:>11,.0f} {model.size:>10} '
              f'{zoh_growth:>12} / {rk4_growth:<10}', flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f'peak resident memory of the whole run: {peak / 1024:.1f} MiB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
