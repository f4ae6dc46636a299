"""The project's DDS environment: its own loopback-only Fast DDS profile, used by every process.

README "Network safety": nothing may send DDS traffic beyond 127.0.0.1, and a profile with
an XML error is silently ignored (``XMLPARSER Error`` lines) in favour of Fast DDS's multicast
defaults, so such a line is treated as a failure here. Fast DDS 2.14 (the Jazzy wheels) writes
those lines to stdout, not stderr, with ANSI colour codes between ``XMLPARSER`` and ``Error``:
both streams are searched after the colour codes are removed.
"""

from __future__ import annotations

import ipaddress
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from launching import domain_id

REPO = Path(__file__).resolve().parents[1]
PROFILE = REPO / 'ros2_ws' / 'config' / 'dds' / 'fastdds_loopback.xml'
ENV_SCRIPT = REPO / 'scripts' / 'env.sh'
XML_ERROR = 'XMLPARSER Error'
ANSI_ESCAPE = re.compile(r'\x1b\[[0-9;]*[A-Za-z]')
CHILD_TIMEOUT_S = 30.0
# Fast DDS 2.14 (Jazzy) reads FASTRTPS_..., Fast DDS 3.x reads FASTDDS_...: both are set.
PROFILE_VARIABLES = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')
SCRIPT_VARIABLES = ('RMW_IMPLEMENTATION', *PROFILE_VARIABLES, 'ROS_AUTOMATIC_DISCOVERY_RANGE',
                    'ROS_DOMAIN_ID', 'MPLBACKEND')

PUBSUB_CHILD = r'''
import sys
import time

import rclpy
from std_msgs.msg import String

rclpy.init()
node = rclpy.create_node('apcs_environment_check')
print('RMW', rclpy.get_rmw_implementation_identifier(), flush=True)
print('DOMAIN', node.context.get_domain_id(), flush=True)
received = []
node.create_subscription(String, 'environment_check', lambda msg: received.append(msg.data), 10)
publisher = node.create_publisher(String, 'environment_check', 10)
deadline = time.monotonic() + 10.0
while not received and time.monotonic() < deadline:
    publisher.publish(String(data='hello from apcs'))
    rclpy.spin_once(node, timeout_sec=0.05)
print('RECEIVED', received[0] if received else '<nothing within 10 s>', flush=True)
node.destroy_node()
rclpy.try_shutdown()
sys.exit(0 if received else 1)
'''

NODE_ONLY_CHILD = r'''
import rclpy

rclpy.init()
node = rclpy.create_node('apcs_profile_check')
node.destroy_node()
rclpy.try_shutdown()
'''


PRIVATE_DOMAIN_ID = domain_id()       # leased for this test process's life


def private_domain_id() -> int:
    """A ROS_DOMAIN_ID of this test process's own (``launching.domain_id``)."""
    return PRIVATE_DOMAIN_ID


def scripts_environment() -> dict[str, str]:
    """The variables that scripts/env.sh (sourced by scripts/test, scripts/main) exports.

    It is sourced in a clean copy of os.environ (none of SCRIPT_VARIABLES set), so that the
    result shows what the script sets, whatever the environment pytest runs in.
    """
    base = {k: v for k, v in os.environ.items() if k not in SCRIPT_VARIABLES}
    dump = subprocess.run(
        ['bash', '-c', 'source "$1" && env -0', 'bash', str(ENV_SCRIPT)], cwd=REPO, env=base,
        capture_output=True, check=True, timeout=10).stdout.decode()
    env = dict(item.split('=', 1) for item in dump.split('\0') if '=' in item)
    return {k: env[k] for k in SCRIPT_VARIABLES if k in env}


def test_the_scripts_name_the_shipped_profile_when_sourced_from_another_folder(tmp_path):
    base = {k: v for k, v in os.environ.items() if k not in SCRIPT_VARIABLES}
    dump = subprocess.run(['bash', '-c', 'source "$1" && echo "$FASTRTPS_DEFAULT_PROFILES_FILE"',
                           'bash', str(ENV_SCRIPT)], cwd=tmp_path, env=base,
                          capture_output=True, check=True, timeout=10).stdout.decode()
    assert Path(dump.strip()) == PROFILE


@pytest.mark.parametrize('given, text', [
    ({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
     "RMW_IMPLEMENTATION='rmw_cyclonedds_cpp': expected rmw_fastrtps_cpp"),
    ({'ROS_DOMAIN_ID': '233'}, "ROS_DOMAIN_ID='233': expected an integer 0-232"),
    ({'ROS_DOMAIN_ID': '-1'}, "ROS_DOMAIN_ID='-1': expected an integer 0-232"),
    ({'ROS_DOMAIN_ID': 'abc'}, "ROS_DOMAIN_ID='abc': expected an integer 0-232"),
])
def test_a_dds_environment_the_user_gave_wrong_is_refused_naming_the_variable(given, text):
    from apcs_common.environment import ensure_dds_environment
    from apcs_common.errors import ConfigurationError
    env = dict(given)
    with pytest.raises(ConfigurationError, match=re.escape(text)):
        ensure_dds_environment(env)
    assert env == given                       # nothing filled in
    for fine in ({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp', 'ROS_DOMAIN_ID': '232'},
                 {'ROS_DOMAIN_ID': '0'}, {}):
        assert ensure_dds_environment(dict(fine)) is not None


def child_environment(profile: Path = PROFILE) -> dict[str, str]:
    """os.environ plus the scripts' DDS environment, on a private domain, with ``profile``."""
    env = dict(os.environ)
    env.update(scripts_environment())
    env['ROS_DOMAIN_ID'] = str(private_domain_id())
    for name in PROFILE_VARIABLES:
        env[name] = str(profile)
    return env


def run_python(code: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    """Run ``code`` in a child Python; kill it and fail if it outlives CHILD_TIMEOUT_S."""
    child = subprocess.Popen([sys.executable, '-c', code], env=env, cwd=REPO, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        stdout, stderr = child.communicate(timeout=CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        child.kill()
        stdout, stderr = child.communicate()
        pytest.fail(f'child python did not finish within {CHILD_TIMEOUT_S} s\n'
                    f'stdout:\n{stdout}\nstderr:\n{stderr}')
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    return subprocess.CompletedProcess(child.args, child.returncode, stdout, stderr)


def xml_errors(result: subprocess.CompletedProcess) -> list[str]:
    """The Fast DDS ``XMLPARSER Error`` lines a child printed, on stdout or stderr."""
    text = ANSI_ESCAPE.sub('', result.stdout + '\n' + result.stderr)
    return [line for line in text.splitlines() if XML_ERROR in line]


def profile_root() -> ET.Element:
    return ET.parse(PROFILE).getroot()


def profile_elements(tag: str) -> list[ET.Element]:
    """Every element of the shipped profile named ``tag``, in any namespace."""
    return [element for element in profile_root().iter() if local_name(element) == tag]


def local_name(element: ET.Element) -> str:
    return element.tag.rpartition('}')[2]


def test_the_shipped_dds_profile_parses_as_xml():
    assert profile_root().tag == '{http://www.eprosima.com}dds'


def test_the_shipped_dds_profile_names_127_0_0_1_and_only_loopback_addresses():
    addresses = [element.text.strip() for element in profile_elements('address')]
    assert '127.0.0.1' in addresses
    assert all(ipaddress.ip_address(a).is_loopback for a in addresses), addresses


def test_the_shipped_dds_profile_enables_no_multicast_locator():
    root = profile_root()
    addresses = [element.text.strip() for element in profile_elements('address')]
    assert addresses
    assert not [a for a in addresses if a.startswith('239.')
                or ipaddress.ip_address(a).is_multicast]
    multicast_lists = [element for element in root.iter()
                       if 'multicastlocatorlist' in local_name(element).lower()]
    assert all(len(element) == 0 for element in multicast_lists)
    avoid = [element.text.strip() for element in profile_elements('avoid_builtin_multicast')]
    assert avoid == ['true']


def test_the_shipped_dds_profile_turns_the_builtin_transports_off():
    values = [element.text.strip() for element in profile_elements('useBuiltinTransports')]
    assert values == ['false']


def test_the_shipped_dds_profile_is_the_default_participant_profile():
    participants = profile_elements('participant')
    assert [p.get('is_default_profile') for p in participants] == ['true']


def test_the_scripts_export_the_loopback_dds_environment_with_the_shipped_profile():
    env = scripts_environment()
    assert set(env) == set(SCRIPT_VARIABLES)
    assert env['RMW_IMPLEMENTATION'] == 'rmw_fastrtps_cpp'
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['ROS_DOMAIN_ID'] == '42'
    assert env['MPLBACKEND'] == 'Agg'
    for name in PROFILE_VARIABLES:
        assert Path(env[name]) == PROFILE, name


def test_a_node_publishes_and_receives_a_string_on_a_private_domain_without_xml_errors():
    result = run_python(PUBSUB_CHILD, child_environment())
    report = f'exit {result.returncode}\nstdout:\n{result.stdout}\nstderr:\n{result.stderr}'
    assert not xml_errors(result), report
    assert result.returncode == 0, report
    assert 'RECEIVED hello from apcs' in result.stdout, report
    assert 'RMW rmw_fastrtps_cpp' in result.stdout, report
    assert f'DOMAIN {private_domain_id()}' in result.stdout, report


def test_fast_dds_reads_the_profile_that_the_environment_names(tmp_path):
    # Without this, "no XMLPARSER Error" would also pass if Fast DDS never read the profile.
    broken = tmp_path / 'broken_profile.xml'
    text = PROFILE.read_text(encoding='utf-8')
    marker = '<useBuiltinTransports>false</useBuiltinTransports>'
    assert marker in text
    broken.write_text(text.replace(marker, marker + '<notAnElement>1</notAnElement>'),
                      encoding='utf-8')
    result = run_python(NODE_ONLY_CHILD, child_environment(broken))
    assert xml_errors(result), f'stdout:\n{result.stdout}\nstderr:\n{result.stderr}'
