"""Two hosts: the dynamics in one network namespace, the sensors and controllers in another,
joined by a veth pair (the test's own hosts and addresses; nothing else is reachable from
them), each with a multi-host Fast DDS profile. The recorded data equal a single-host run's."""

import os
import shutil
import subprocess
import signal


import pytest

from launching import BIN, domain_id, launch
from test_system_ets6 import SYSTEM, assert_same_streams

HOSTS = ('10.231.77.1', '10.231.77.2')     # inside the test's own namespaces only


def ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check)


def namespaces_available():
    if os.geteuid() != 0 or shutil.which('ip') is None:
        return 'needs root and iproute2 to create network namespaces'
    name = f'apcs_probe_{os.getpid()}'
    result = ip('netns', 'add', name, check=False)
    if result.returncode != 0:
        return f'cannot create a network namespace: {result.stderr.strip()}'
    ip('netns', 'del', name, check=False)
    return None


@pytest.fixture
def two_hosts():
    reason = namespaces_available()
    if reason:
        pytest.skip(reason)
    tag = os.getpid() % 10000
    names = (f'apcs_h1_{tag}', f'apcs_h2_{tag}')
    links = (f'vapcs{tag}a', f'vapcs{tag}b')
    try:
        for name in names:
            ip('netns', 'add', name)
        ip('link', 'add', links[0], 'type', 'veth', 'peer', 'name', links[1])
        for name, link, address in zip(names, links, HOSTS):
            ip('link', 'set', link, 'netns', name)
            ip('-n', name, 'addr', 'add', f'{address}/30', 'dev', link)
            ip('-n', name, 'link', 'set', 'lo', 'up')
            ip('-n', name, 'link', 'set', link, 'up')
        yield names
    finally:
        for name in names:
            ip('netns', 'del', name, check=False)


def test_dynamics_and_controllers_on_two_hosts_record_the_same_data(two_hosts, tmp_path):
    single = launch(SYSTEM, '--duration', '8', record=tmp_path / 'single', timeout=180)
    assert single.returncode == 0, single.output[-3000:]
    profiles = []
    for index, address in enumerate(HOSTS):
        path = tmp_path / f'host{index + 1}.xml'
        subprocess.run([str(BIN / 'apcs-dds-profile'), '--address', address, '--peers',
                        ','.join(HOSTS), '--output', str(path)], check=True)
        profiles.append(path)
    domain = str(domain_id())
    base = {k: v for k, v in os.environ.items() if not k.startswith(('FASTRTPS_', 'FASTDDS_'))}
    base['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SYSTEM_DEFAULT'
    launcher = str(BIN / 'apcs-launch')
    controllers = subprocess.Popen(
        ['ip', 'netns', 'exec', two_hosts[1], launcher, str(SYSTEM), '--domain-id', domain,
         '--only', 'sensors,acs,adcs,scenario'],
        env={**base, 'APCS_DDS_PROFILE': str(profiles[1])}, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    try:
        dynamics = subprocess.run(
            ['ip', 'netns', 'exec', two_hosts[0], launcher, str(SYSTEM), '--domain-id', domain,
             '--only', 'dynamics', '--duration', '8', '--record', str(tmp_path / 'two')],
            env={**base, 'APCS_DDS_PROFILE': str(profiles[0])}, capture_output=True, text=True,
            timeout=180)
    finally:
        controllers.send_signal(signal.SIGINT)
        try:
            remote_output, _ = controllers.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            controllers.kill()
            remote_output, _ = controllers.communicate()
    assert dynamics.returncode == 0, dynamics.stdout[-3000:] + remote_output[-3000:]
    assert str(profiles[0]) in dynamics.stdout          # the multi-host profile was used
    assert_same_streams(tmp_path / 'single', tmp_path / 'two')
