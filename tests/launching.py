"""Running apcs systems from the tests: apcs-launch in a subprocess, bags read back."""

from __future__ import annotations

import os
import signal
import subprocess
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import yaml

REPO = Path(__file__).resolve().parents[1]


def executable(name: str) -> Path:
    """An installed executable: its package is the distribution that declares the console
    script, and ``apcs_common.resources.find_executable`` finds it where that package's
    install puts it (beside this interpreter in a venv, ``lib/<package>/`` of a colcon install
    space), so that the suite runs against either."""
    from importlib.metadata import entry_points

    from apcs_common.resources import find_executable
    owners = [point.dist.name.replace('-', '_') for point in
              entry_points(group='console_scripts', name=name) if point.dist is not None]
    return Path(find_executable(name, owners[0] if owners else ''))


class _Executables:
    """``BIN / 'apcs-launch'``: :func:`executable`."""

    def __truediv__(self, name: str) -> Path:
        return executable(name)


BIN = _Executables()
_for_life: list = []            # leases taken outside a test (at import, module fixtures)
_this_test: list | None = None  # leases taken during the running test (conftest.py)


def domain_id() -> int:
    """A ROS_DOMAIN_ID of its own for one run of this test process, leased on this host
    (``apcs_common.lease``, from the tests' ids ``lease.TESTS``: 30-149 and 200-232 but 42;
    apcs-launch leases its own from 150-199), so that no other test process, apcs-launch or
    user's run on this host shares it. Given to apcs-launch (``--domain-id``), the lease is
    handed down to that one run (an id an ancestor leased: ``lease.lease``); a second run given
    it at the same time is refused. Taken during a test, the lease is released when the test
    ends (``conftest.py``); at import or in a module fixture, it is held for the process's
    life."""
    from apcs_common.lease import TESTS, lease
    held = lease(None, TESTS)
    (_this_test if _this_test is not None else _for_life).append(held)
    return held.domain_id


def begin_test() -> None:
    """From now on, ``domain_id`` leases for the running test (conftest.py)."""
    global _this_test
    _this_test = []


def end_test() -> None:
    """Release the leases the test took (its processes are gone: its fixtures have ended)."""
    global _this_test
    held, _this_test = _this_test or [], None
    for lease in held:
        lease.release()


class Run(NamedTuple):
    returncode: int
    output: str
    bag: Path | None


def write_system(path: Path, nodes: list[dict], **extra) -> Path:
    path.write_text(yaml.safe_dump({'apcs_system': 1, 'name': path.stem, 'nodes': nodes,
                                    **extra}, sort_keys=False))
    return path


def launch(system: Path, *args: str, record: Path | None = None, timeout: float = 180) -> Run:
    command = [str(BIN / 'apcs-launch'), str(system), '--domain-id', str(domain_id()), *args]
    if record is not None:
        command += ['--record', str(record)]
    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=env, stdin=subprocess.DEVNULL)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stdout, stderr = stop(process)
        raise AssertionError(f'apcs-launch did not finish within {timeout} s:\n'
                             f'{(stdout + stderr)[-4000:]}') from None
    return Run(process.returncode, stdout + stderr, record)


def stop(process: subprocess.Popen, grace: float = 20) -> tuple[str, str]:
    """Stop an apcs-launch as a user would, so that it stops its nodes (each in a session of
    its own: a SIGKILL of the launcher alone would leave them running): SIGINT, then SIGKILL
    after ``grace`` seconds. Its remaining output (stdout, stderr; text or None)."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        stdout, stderr = process.communicate(timeout=grace)
    except subprocess.TimeoutExpired:
        process.kill()
        stdout, stderr = process.communicate()
    return stdout or '', stderr or ''


def read_bag(path: Path) -> dict[str, list]:
    """topic -> list of (bag timestamp [ns], message)."""
    from apcs_bags.bag import read_messages
    topics = defaultdict(list)
    for topic, stamp, msg in read_messages(path):
        topics[topic].append((stamp, msg))
    return topics


def dynamics_node(plant: str, **parameters) -> dict:
    return {'name': 'dynamics', 'executable': 'apcs-dynamics',
            'component': 'apcs_dynamics.ros.node:DynamicsNode',
            'parameters': {'plant_file': str(REPO / 'ros2_ws/config/plants' / plant),
                           **parameters}}


class NodeProcess:
    """One node's console script run as a subprocess on a private domain, output to a log.

    Args:
        script: console script name (found beside this Python).
        namespace: the node's namespace.
        parameters: ``name:=value`` strings for ``-p``.
        log: file for the node's output.
        domain: its ROS_DOMAIN_ID.
    """

    STOP_TIMEOUT_S = 10.0

    def __init__(self, script: str, namespace: str, parameters: list[str], log: Path,
                 domain: int):
        from apcs_common.environment import ensure_dds_environment
        env = dict(os.environ)
        ensure_dds_environment(env)
        env['ROS_DOMAIN_ID'] = str(domain)
        args = [str(BIN / script), '--ros-args', '-r', f'__ns:={namespace}']
        for parameter in parameters:
            args += ['-p', parameter]
        self.log = log
        with open(log, 'w') as out:
            self.process = subprocess.Popen(args, env=env, cwd=REPO, stdout=out,
                                            stderr=subprocess.STDOUT, text=True)

    def output(self) -> str:
        return self.log.read_text(errors='replace')

    def stop(self) -> int | None:
        """SIGINT (the node's clean shutdown), then kill; the exit status of the SIGINT."""
        if self.process.poll() is not None:
            return self.process.returncode
        self.process.send_signal(signal.SIGINT)
        try:
            return self.process.wait(timeout=self.STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            return None
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()
