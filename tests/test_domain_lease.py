"""ROS domain ids leased per host (apcs_common.lease): a held id is refused to a second run,
naming who holds it; an id whose discovery port something binds is refused too; automatic ids
differ; several apcs-launch started at once all get their own domain."""

from __future__ import annotations

import re
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from apcs_common.errors import ConfigurationError
from apcs_common.lease import discovery_port, lease
from launching import BIN, REPO



@pytest.fixture(autouse=True)
def own_folder(tmp_path, monkeypatch):
    monkeypatch.setenv('APCS_LEASE_DIR', str(tmp_path / 'leases'))


def holder(domain_id: int, folder: Path) -> subprocess.Popen:
    """Another process holding a lease of ``domain_id`` until its stdin closes."""
    code = ('import sys; from apcs_common.lease import lease; held = lease(int(sys.argv[1])); '
            'print("held", flush=True); sys.stdin.read()')
    process = subprocess.Popen([sys.executable, '-c', code, str(domain_id)],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                               env={**__import__('os').environ, 'APCS_LEASE_DIR': str(folder)})
    assert process.stdout.readline().strip() == 'held'
    return process


def test_an_id_leased_by_another_run_is_refused_naming_its_pid(tmp_path):
    other = holder(121, tmp_path / 'leases')
    try:
        with pytest.raises(ConfigurationError, match=rf'domain id 121 is leased by another run '
                                                     rf'on this host \(pid {other.pid}\)'):
            lease(121)
    finally:
        other.stdin.close()
        other.wait(timeout=30)
    with lease(121) as mine:                  # released when its holder ended
        assert mine.domain_id == 121


def test_an_id_whose_discovery_port_is_bound_is_refused():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(('127.0.0.1', discovery_port(122)))
        with pytest.raises(ConfigurationError, match='domain id 122 is in use on this host'):
            lease(122)
        automatic = lease(None, range(122, 124))
        assert automatic.domain_id == 123         # the bound one is skipped
        automatic.release()


def test_automatic_ids_differ_and_an_id_out_of_range_is_refused():
    held = [lease(None) for _ in range(5)]
    assert len({h.domain_id for h in held}) == 5
    for h in held:
        h.release()
    for bad in (-1, 233, True, '7'):
        with pytest.raises(ConfigurationError, match='expected an integer 0-232'):
            lease(bad)


def test_runs_started_at_once_each_get_their_own_domain(tmp_path):
    system = REPO / 'ros2_ws/config/systems/ets6.yaml'
    env = {k: v for k, v in __import__('os').environ.items() if k != 'ROS_DOMAIN_ID'}
    env['APCS_LEASE_DIR'] = str(tmp_path / 'leases')
    runs = [subprocess.Popen([str(BIN / 'apcs-launch'), str(system), '--duration', '1'],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
            for _ in range(3)]
    outputs = [run.communicate(timeout=240)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0, 0], outputs
    ids = [int(re.search(r'ROS_DOMAIN_ID (\d+)', out).group(1)) for out in outputs]
    assert len(set(ids)) == 3, ids
    digests = {re.search(r'final state sha256 ([0-9a-f]+)', out).group(1) for out in outputs}
    assert len(digests) == 1                  # and none heard another: the same final state
    # an explicit id that a running launcher holds is refused, before anything starts
    first = subprocess.Popen([str(BIN / 'apcs-launch'), str(system), '--duration', '30',
                              '--domain-id', '124'], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=env)
    try:
        line = first.stdout.readline()
        assert 'ROS_DOMAIN_ID 124' in line, line
        second = subprocess.run([str(BIN / 'apcs-launch'), str(system), '--duration', '1',
                                 '--domain-id', '124'], capture_output=True, text=True, env=env,
                                timeout=60)
        assert second.returncode == 2
        assert 'domain id 124 is leased by another run on this host' in second.stderr
    finally:
        first.terminate()
        first.communicate(timeout=60)
