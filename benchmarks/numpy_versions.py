"""The dynamics kernel on the pinned numpy (1.26.4) against numpy 2.4.6, side by side.

    python benchmarks/numpy_versions.py [--rounds 3] [--sim-time 60] [--modes 10 30]

The project moved from numpy 2.4.6 to 1.26.4 (pyNastran 1.4.1 needs numpy < 2; 1.26.4 is
also Ubuntu 24.04's, i.e. an apt-installed ROS 2 Jazzy's). This script measures what that
costs the dynamics kernel: it makes (once) a scratch virtual environment under
``out/bench/numpy2-venv`` with numpy 2.4.6, scipy 1.17.1 and pyyaml 6.0.4 from PyPI, then runs
``benchmarks/dynamics_kernel.py`` under the project's interpreter and that one in turn,
``--rounds`` times (A B A B ...: the machine's speed drifts, alternation spreads the drift
over both), and prints the steps per second of the ZOH and the nonlinear RK4 integrators
and the ratio 1.26.4 / 2.4.6 per round and for the best of each.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import venv
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCRATCH = REPO / 'out' / 'bench' / 'numpy2-venv'
OTHER = ('numpy==2.4.6', 'scipy==1.17.1', 'pyyaml==6.0.4')
ROW = re.compile(r'^\s*(\d+)\s+\d+\s+([\d,]+)\s+[\d,]+\s+[\d.]+\s+([\d,]+)\s', re.MULTILINE)


def other_python() -> Path:
    python = SCRATCH / 'bin' / 'python'
    stamp = SCRATCH / '.packages'
    if not (python.is_file() and stamp.is_file() and stamp.read_text() == ' '.join(OTHER)):
        print(f'making {SCRATCH} with {" ".join(OTHER)} ...', flush=True)
        venv.EnvBuilder(clear=True, with_pip=True).create(SCRATCH)
        subprocess.run([str(python), '-m', 'pip', 'install', '--quiet', *OTHER], check=True)
        stamp.write_text(' '.join(OTHER))
    return python


def kernel(python: Path, sim_time: float, modes: list[int]) -> dict[int, tuple[float, float]]:
    source = [str(REPO / 'src' / name) for name in ('apcs_dynamics', 'apcs_common')]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(source))
    done = subprocess.run([str(python), str(REPO / 'benchmarks' / 'dynamics_kernel.py'),
                           '--sim-time', str(sim_time), '--modes', *map(str, modes)],
                          capture_output=True, text=True, env=env, check=False)
    if done.returncode != 0:
        sys.exit(f'numpy_versions: {python} failed:\n{done.stderr[-2000:]}')
    rates = {int(m): (float(z.replace(',', '')), float(r.replace(',', '')))
             for m, z, r in ROW.findall(done.stdout)}
    if sorted(rates) != sorted(modes):
        sys.exit(f'numpy_versions: cannot read the kernel table:\n{done.stdout}')
    return rates


def version(python: Path) -> str:
    return subprocess.run([str(python), '-c', 'import numpy; print(numpy.__version__)'],
                          capture_output=True, text=True, check=True).stdout.strip()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--sim-time', type=float, default=60.0)
    parser.add_argument('--modes', type=int, nargs='+', default=[10, 30])
    args = parser.parse_args()
    pinned, other = Path(sys.executable), other_python()
    names = (f'numpy {version(pinned)}', f'numpy {version(other)}')
    print(f'dynamics kernel, {args.sim_time:g} s simulated at 1 ms per case; A = {names[0]} '
          f'(the project), B = {names[1]}; steps/s, ratio A/B')
    best = {name: {} for name in names}
    for round_ in range(1, args.rounds + 1):
        results = {}
        for name, python in zip(names, (pinned, other)):
            results[name] = kernel(python, args.sim_time, args.modes)
            for m, rates in results[name].items():
                old = best[name].get(m, (0.0, 0.0))
                best[name][m] = (max(old[0], rates[0]), max(old[1], rates[1]))
        for m in args.modes:
            (za, ra), (zb, rb) = results[names[0]][m], results[names[1]][m]
            print(f'round {round_}, {m:3d} modes: ZOH {za:10,.0f} / {zb:10,.0f} = {za / zb:5.2f}'
                  f'   RK4 {ra:9,.0f} / {rb:9,.0f} = {ra / rb:5.2f}', flush=True)
    for m in args.modes:
        (za, ra), (zb, rb) = best[names[0]][m], best[names[1]][m]
        print(f'best of {args.rounds}, {m:3d} modes: ZOH {za / zb:5.2f}, RK4 {ra / rb:5.2f} '
              f'(A/B; above 1: {names[0]} faster)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
