"""Every console script of the project, run as a user runs it (a real process from the
installed executable), on a small table of arguments: ``--help`` prints and exits 0; an option
that does not exist and a file that does not exist end in status 2 with one error line last on
standard error; none prints a traceback. And Ctrl-C while a command starts (its NumPy still
loading) ends it in status 130 with one line, no traceback."""

from __future__ import annotations

import importlib.metadata
import os
import signal
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from launching import BIN, domain_id

ROOT = Path(__file__).resolve().parents[1]
MISSING = '/nonexistent/apcs-no-such-file.yaml'
ARGUMENTS = {'help': (['--help'], 0), 'unknown option': (['--no-such-option'], 2),
             'missing file': ([MISSING], 2)}


def console_scripts() -> list[str]:
    """The console scripts of the apcs_* distributions (the node executables too)."""
    names = {point.name for point in importlib.metadata.entry_points(group='console_scripts')
             if point.value.startswith('apcs_')}
    return sorted(names)


def nodes() -> set[str]:
    """The node executables (a core each, the recorder and the viewer): they take no argument
    of their own, so a file name is refused as the unknown option is, by the same check (one
    run)."""
    return {point.name for point in importlib.metadata.entry_points(group='apcs.cores')} | {
        'apcs-record', 'apcs-view'}


def table() -> list[tuple[str, str]]:
    """(script, argument kind) of every run."""
    return [(name, kind) for name in console_scripts() for kind in ARGUMENTS
            if not (kind == 'missing file' and name in nodes())]


def _run(name: str, args: list[str], environment: dict) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / name), *args], capture_output=True, text=True,
                          timeout=120, env=environment, stdin=subprocess.DEVNULL,
                          cwd=environment['APCS_TEST_CWD'])


@pytest.fixture(scope='module')
def results(tmp_path_factory):
    """(script, argument kind) -> CompletedProcess, every run at once on a few threads."""
    environment = dict(os.environ, ROS_DOMAIN_ID=str(domain_id()),
                       APCS_TEST_CWD=str(tmp_path_factory.mktemp('entry-points')))
    jobs = table()
    with ThreadPoolExecutor(max_workers=4) as pool:
        done = pool.map(lambda job: _run(job[0], ARGUMENTS[job[1]][0], environment), jobs)
        return dict(zip(jobs, done))


def test_the_project_has_console_scripts_and_nodes_among_them():
    names = console_scripts()
    assert {'apcs-launch', 'apcs-linear', 'apcs-fe', 'apcs-dynamics', 'apcs-record'} <= set(names)
    assert {'apcs-dynamics', 'apcs-acs', 'apcs-record'} <= nodes() <= set(names)


@pytest.mark.parametrize('name, kind', table(), ids=[f'{n}-{k}' for n, k in table()])
def test_a_console_script_ends_in_its_status_without_a_traceback(name, kind, results):
    result = results[name, kind]
    status = ARGUMENTS[kind][1]
    output = result.stdout + result.stderr
    assert 'Traceback' not in output, output[-3000:]
    assert result.returncode == status, (result.returncode, output[-3000:])
    if status == 0:
        assert result.stdout.strip(), 'no help printed'
    else:
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert lines and 'error' in lines[-1], result.stderr[-3000:]


def _mapped(pid: int, library: str) -> bool:
    try:
        return library in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


STARTS = {        # script -> arguments; it maps NumPy or rclpy in main or in its module's imports
    'apcs-linear': [str(ROOT / 'ros2_ws/config/plants/ets6.yaml'), '--input', 'T_ctrl.z',
                    '--output', 'theta.z', '--bode', 'bode.png'],
    'apcs-fe': ['export-flex42', str(ROOT / 'ros2_ws/config/plants/ets6.yaml'), '--appendage',
                'main_reflector', '--out', 'Flex_main_reflector.txt'],
    'apcs-adcs-design': ['--no-table3'],
    'apcs-acs-design': [],                       # NumPy and SciPy imported by its module
    'apcs-analyze': [MISSING],                   # likewise
    'apcs-dynamics': [],                         # rclpy imported by its module: a node
    'apcs-record': [],                           # likewise
}
LIBRARIES = ('_multiarray_umath', '_rclpy_pybind11')


@pytest.mark.parametrize('name', sorted(STARTS))
def test_ctrl_c_while_a_command_starts_is_one_line_and_status_130(name, tmp_path):
    """SIGINT once NumPy's or rclpy's library is mapped (the command's module importing, or
    its main): a command ends with one line and status 130; a node, whose runner takes the
    signal as a stop request, exits 0 before it spins, silently."""
    process = subprocess.Popen([str(BIN / name), *STARTS[name]], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                               stdin=subprocess.DEVNULL,
                               env=dict(os.environ, ROS_DOMAIN_ID=str(domain_id())))
    try:
        deadline = time.monotonic() + 60
        while (not any(_mapped(process.pid, library) for library in LIBRARIES)
               and process.poll() is None):
            assert time.monotonic() < deadline, 'neither NumPy nor rclpy ever loaded'
            time.sleep(0.002)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
        process.wait()
    assert 'Traceback' not in stdout + stderr, stderr[-3000:]
    if name in nodes():
        assert process.returncode == 0, (process.returncode, stderr[-3000:])
        assert 'error' not in (stdout + stderr).lower(), stdout + stderr
    else:
        assert process.returncode == 130, (process.returncode, stderr[-3000:])
        assert stderr.strip().splitlines() == [f'{name}: interrupted'], stderr[-3000:]
