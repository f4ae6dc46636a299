"""The live view (apcs-launch --live, docs/LIVE.md) seen by an independent client: the
official npm Foxglove client (@foxglove/ws-protocol over a `ws` WebSocket, subprotocol
foxglove.sdk.v1) decodes every message with @foxglove/rosmsg2-serialization from the channel's
ros2msg schema (parsed by @foxglove/rosmsg), and what it decoded must equal the run's bag,
read with the project's bag reader (rosbags), message for message.

The npm packages are pinned exactly (tests/foxglove_client/package-lock.json) and installed
with ``npm ci`` into a cache folder outside the repository (APCS_NPM_CACHE, default
~/.cache/apcs). Without Node.js the test is skipped, unless APCS_REQUIRE_NODE is set (CI): then
it fails, saying so.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import shutil
import socket
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from apcs_bags.tfstream import TF_TOPICS
from apcs_bags.topics import CONTRACT_TOPICS, HEADERLESS, absolute
from launching import BIN, REPO, domain_id, read_bag, stop

CLIENT = REPO / 'tests/foxglove_client'
SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'
NAMESPACE = '/apcs'
NODE = shutil.which('node')
NPM = shutil.which('npm')
REQUIRED = bool(os.environ.get('APCS_REQUIRE_NODE'))

pytestmark = [
    pytest.mark.slow,       # a 10 s real-time run
    pytest.mark.skipif((NODE is None or NPM is None) and not REQUIRED,
                       reason='Node.js (node and npm) not found; set APCS_REQUIRE_NODE=1 to '
                       'make this a failure'),
]


@pytest.fixture(scope='module')
def client() -> Path:
    """The folder of the client, its pinned npm packages installed (once per lock file)."""
    if NODE is None or NPM is None:
        pytest.fail('APCS_REQUIRE_NODE is set but Node.js is missing (node: '
                    f'{NODE}, npm: {NPM}); install Node.js 20 and npm')
    lock = (CLIENT / 'package-lock.json').read_bytes()
    cache = Path(os.environ.get('APCS_NPM_CACHE', Path.home() / '.cache/apcs')).expanduser()
    folder = cache / f'foxglove_client-{hashlib.sha256(lock).hexdigest()[:16]}'
    installed = folder / 'installed'      # written once npm ci has finished: a cut install redone
    if not installed.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        for name in ('package.json', 'package-lock.json'):
            shutil.copy(CLIENT / name, folder / name)
        result = subprocess.run([NPM, 'ci', '--no-audit', '--no-fund', '--ignore-scripts'],
                                cwd=folder, capture_output=True, text=True, timeout=600,
                                stdin=subprocess.DEVNULL)
        if result.returncode:
            pytest.fail(f'npm ci in {folder} failed:\n{(result.stdout + result.stderr)[-3000:]}')
        installed.write_text('npm ci finished\n')
    shutil.copy(CLIENT / 'client.js', folder / 'client.js')     # the repository's, always
    return folder


# every node publishes /diagnostics: the client gets them in the order they arrive, the bag
# holds them in stamp order
# (/tf: each tick once its truth has come, which the viewer and the recorder may see apart)
SEVERAL_PUBLISHERS = {'/diagnostics', '/tf'}


def ordered(values: list) -> list:
    """Values in one order whatever the order they came in (by their JSON text)."""
    return sorted(values, key=lambda value: json.dumps(value, sort_keys=True))


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the kernel's choice: port 0)."""
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


def plain(value):
    """A message of rosbags as JSON-like data (the client's form): NaN as None."""
    if dataclasses.is_dataclass(value):
        # its fields, not __msgtype__ nor its constants (upper case; a ROS 2 field's name is
        # lower case), which the client's decoder leaves out
        return {field.name: plain(getattr(value, field.name))
                for field in dataclasses.fields(value)
                if not field.name.startswith('__') and not field.name.isupper()}
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


class Launch:
    """apcs-launch in a subprocess, its output read line by line."""

    def __init__(self, *args: str):
        env = dict(os.environ)
        env.pop('ROS_DOMAIN_ID', None)
        self.process = subprocess.Popen(
            [str(BIN / 'apcs-launch'), *args, '--domain-id', str(domain_id())],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
            stdin=subprocess.DEVNULL)
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.append(line.rstrip('\n'))

    def wait_for(self, text: str, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in self.lines):
                return True
            if self.process.poll() is not None:
                self._reader.join(2)
                return any(text in line for line in self.lines)
            time.sleep(0.05)
        return False

    def finish(self, timeout: float) -> int:
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            stop(self.process)
            raise AssertionError('apcs-launch did not finish:\n' + self.output()) from None
        self._reader.join(5)
        return self.process.returncode

    def output(self) -> str:
        return '\n'.join(self.lines)[-6000:]


@pytest.fixture(scope='module')
def live_run(client, tmp_path_factory):
    """A 10 s real-time run of ets6, recorded and viewed live by the npm client: (the
    client's result, the bag folder, the launch's output)."""
    folder = tmp_path_factory.mktemp('live')
    bag, out, port = folder / 'bag', folder / 'client.json', free_port()
    run = Launch(str(SYSTEM), '--duration', '10', '--realtime', '--record', str(bag),
                 '--live', str(port), '--live-wait', 'all')
    try:
        assert run.wait_for(f'ws://127.0.0.1:{port}', 120), run.output()
        viewer = subprocess.Popen([NODE, str(client / 'client.js'), f'ws://127.0.0.1:{port}',
                                   str(out)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, stdin=subprocess.DEVNULL)
        status = run.finish(240)
        try:
            said, _ = viewer.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            viewer.kill()
            said, _ = viewer.communicate()
            raise AssertionError(f'the client did not see the server close:\n{said}') from None
    finally:
        if run.process.poll() is None:
            stop(run.process)
    assert status == 0, run.output()
    assert viewer.returncode == 0, said
    return json.loads(out.read_text()), bag, run.output()


def test_the_client_decodes_every_message_of_the_bag_with_equal_values(live_run):
    result, bag, output = live_run
    assert result['errors'] == []
    recorded = read_bag(bag)
    topics = {absolute(topic, NAMESPACE) for topic in CONTRACT_TOPICS} | set(TF_TOPICS)
    assert set(result['messages']) == topics
    for topic in sorted(topics):
        got = [item['value'] for item in result['messages'][topic]]
        expected = [plain(message) for _, message in recorded[topic]]
        assert len(got) == len(expected), (topic, len(got), len(expected))
        if topic in SEVERAL_PUBLISHERS:     # arrival order (live) vs stamp order (bag)
            got, expected = ordered(got), ordered(expected)
        assert got == expected, topic
    assert sum(len(v) for v in recorded.values()) > 12_000      # 10 s of 14 streams at 100 Hz
    assert 'live view: stopped after' in output


def test_every_channel_is_cdr_with_the_ros2msg_schema_of_its_contract_type(live_run):
    result, _, _ = live_run
    for topic, msgtype in {**CONTRACT_TOPICS, **TF_TOPICS}.items():
        channel = result['channels'][absolute(topic, NAMESPACE)]
        assert channel == {'schemaName': msgtype, 'encoding': 'cdr',
                           'schemaEncoding': 'ros2msg'}, topic


def test_the_log_time_of_a_message_with_a_header_is_its_stamp(live_run):
    result, bag, _ = live_run
    recorded = read_bag(bag)
    for topic, msgtype in {**CONTRACT_TOPICS, **TF_TOPICS}.items():
        if msgtype in HEADERLESS:
            continue
        name = absolute(topic, NAMESPACE)
        got = [int(item['logTime']) for item in result['messages'][name]]
        expected = [stamp for stamp, _ in recorded[name]]
        if name in SEVERAL_PUBLISHERS:
            got, expected = sorted(got), sorted(expected)
        assert got == expected, name


def test_the_server_time_follows_every_clock(live_run):
    result, bag, _ = live_run
    clocks = [stamp for stamp, _ in read_bag(bag)['/clock']]
    assert [int(t) for t in result['times']] == clocks


def test_the_run_parameters_are_offered_as_the_dynamics_got_them(live_run):
    result, bag, _ = live_run
    values = {p['name']: p['value'] for p in result['parameters']}
    assert values['/apcs/dynamics.end_time'] == 10.0
    assert values['/apcs/dynamics.mode'] == 'realtime'
    # the recorder's output folder, as the recorder got it
    assert values['/apcs/recorder.output'] == str(bag)
    assert 'viewer' in values['/apcs/dynamics.wait_for_nodes']
