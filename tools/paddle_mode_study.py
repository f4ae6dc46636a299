"""Why the default run leaves the beam ringing at about 0.27 Hz, and what would remove it.

The default run (ets6, 1 N m for 0.4 s about body x at 10 s) rings at the paddles' first
coupled mode for the rest of its 40 s. This runs the same 40 s scenario with one change at a
time (the in-process engine: the same cores and numbers as over DDS, about 2 s each) and
prints, per variant, the largest beam pointing error |truth/beam - adcs/command| (the norm of
x and y) from 12, 20 and 30 s on, and whether it is within the 0.002 deg of the ADCS control
accuracy from 20 s on (about 10 s after the pulse; the report's budget is the APE over every
settled interval, the pulse's response included, which no variant meets). About 35 s:

    .venv/bin/python tools/paddle_mode_study.py [--out DIR]

The variants (docs/BUDGET.md gives the reading):
- the default design;
- the structure: the paddles' structural damping 0.5 % -> 2 % and 5 % (added dampers);
- the ACS: its second-order roll-off 0.25 rad/s -> 3 and 5 rad/s (the gyro's rate feedback then
  reaches the mode: phase instead of gain stabilisation);
- the ADCS: all its PID gains x 0.7 and x 1.5 (the crossover moves, the mode stays near it).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from apcs_bags.budget import PAPER_DEG
from apcs_bags.pointing import _held, load_series

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
PLANT = REPO / 'ros2_ws/config/plants/ets6.yaml'
ADCS_PARAMS = REPO / 'src/apcs_adcs/config/adcs.yaml'
BUDGET_DEG = PAPER_DEG['adcs_control']
FROM_S = (12.0, 20.0, 30.0)


def paddle_damping(zeta: float, folder: Path) -> list[str]:
    plant = yaml.safe_load(PLANT.read_text())
    for appendage in plant['appendages']:
        if appendage['kind'] == 'paddle':
            appendage['damping']['value'] = [zeta] * len(appendage['damping']['value'])
    path = folder / f'ets6_paddle_damping_{zeta}.yaml'
    path.write_text(yaml.safe_dump(plant))
    return [f'dynamics.plant_file={path}']


def acs_rolloff(frequency: float) -> list[str]:
    return [f'acs.rolloff_frequency=[{frequency}, {frequency}, {frequency}]']


def adcs_gains(factor: float) -> list[str]:
    shipped = yaml.safe_load(ADCS_PARAMS.read_text())['/**']['ros__parameters']
    return [f'adcs.{name}=[{", ".join(str(v * factor) for v in shipped[name])}]'
            for name in ('kp', 'ki', 'kd')]


def residual(bag: Path) -> dict[float, float]:
    series = load_series(bag)           # as apcs-pointing reads the beam error
    beam = series['beam']
    error = np.degrees(np.linalg.norm(beam.values - _held(series['command'], beam.time), axis=1))
    return {start: float(error[beam.time >= start].max()) for start in FROM_S}


def run(name: str, sets: list[str], folder: Path) -> dict[float, float]:
    bag = folder / name
    command = [str(BIN / 'apcs-launch'), 'ets6', '--engine', 'inprocess', '--duration', '40',
               '--record', str(bag)]
    for item in sets:
        command += ['--set', item]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f'{name}: apcs-launch failed ({result.returncode}): '
                         f'{result.stderr.strip().splitlines()[-1:]}')
    return residual(bag)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=None, help='folder for the bags')
    out = parser.parse_args().out or Path(tempfile.mkdtemp(prefix='paddle_mode_study_'))
    out.mkdir(parents=True, exist_ok=True)
    variants = [
        ('default design', []),
        ('paddle damping 2 %', paddle_damping(0.02, out)),
        ('paddle damping 5 %', paddle_damping(0.05, out)),
        ('ACS roll-off 3 rad/s', acs_rolloff(3.0)),
        ('ACS roll-off 5 rad/s', acs_rolloff(5.0)),
        ('ADCS gains x 0.7', adcs_gains(0.7)),
        ('ADCS gains x 1.5', adcs_gains(1.5)),
    ]
    print('| variant | ' + ' | '.join(f'max error from {s:g} s [deg]' for s in FROM_S)
          + f' | {BUDGET_DEG} deg from 20 s |')
    print('| --- |' + ' --- |' * (len(FROM_S) + 1))
    for index, (name, sets) in enumerate(variants):
        figures = run(f'variant{index}', sets, out)
        verdict = 'met' if figures[20.0] <= BUDGET_DEG else 'NOT met'
        print(f'| {name} | ' + ' | '.join(f'{figures[s]:.4f}' for s in FROM_S)
              + f' | {verdict} |', flush=True)
    print(f'bags in {out}')


if __name__ == '__main__':
    main()
