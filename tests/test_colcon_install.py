"""The colcon path of a ROS 2 user: scripts/colcon-check builds every package with colcon into a
scratch workspace, in an environment that has the ROS 2 wheels and the requirements but no apcs
package, sources install/setup.bash and, from a directory outside the repository, runs a
distributed run, a composed run, ``apcs-reproduce --only fig7 --quick``, both design CLIs and
tests/test_launch_file.py against the install space. The environment copies the venv this suite
runs in (its interpreter and third-party packages), so each CI combination checks its own.

Slow (about a minute; scripts/test builds .venv-colcon-<python> before the suite, with
``scripts/colcon-check --prepare``: about 2 minutes the first time. Run alone on a fresh
checkout, this test builds it).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TIMEOUT_S = 1800


def test_colcon_build_and_run_from_the_install_space():
    env = dict(os.environ, APCS_VENV=str(Path(sys.prefix)))
    run = subprocess.run(['bash', str(REPO / 'scripts' / 'colcon-check')], capture_output=True,
                         text=True, timeout=TIMEOUT_S, env=env, stdin=subprocess.DEVNULL)
    output = run.stdout + run.stderr
    assert run.returncode == 0, output[-6000:]
    assert 'Traceback' not in output, output[-6000:]
    # each step said what it ran, from the install space
    for step in ('apcs_bringup/lib/apcs_bringup/apcs-launch ets6 --duration 2\n',
                 'apcs_bringup/lib/apcs_bringup/apcs-launch ets6 --duration 2 --compose',
                 'apcs_reproduce/lib/apcs_reproduce/apcs-reproduce --only fig7 --quick',
                 '3 of 3 claims agree with the paper', 'colcon-check: ok:'):
        assert step in output, f'{step!r} missing from:\n{output[-6000:]}'
    # the runs from the install space end in the state the source tree's in-process engine
    # reaches, bit for bit
    installed = re.findall(r'final state sha256 ([0-9a-f]+)', output)
    assert len(installed) == 2, output[-6000:]
    assert set(installed) == {_source_tree_final_state()}


def _source_tree_final_state() -> str:
    run = subprocess.run([str(Path(sys.executable).parent / 'apcs-launch'), 'ets6', '--duration',
                          '2', '--engine', 'inprocess'], capture_output=True, text=True,
                         timeout=300, stdin=subprocess.DEVNULL)
    assert run.returncode == 0, run.stdout + run.stderr
    found, = re.findall(r'final state sha256 ([0-9a-f]+)', run.stdout + run.stderr)
    return found
