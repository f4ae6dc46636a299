"""Runs that cannot see each other: ROS domain ids leased per host (apcs_common.lease) and
foreign participants refused before t = 0 (apcs_common.ros.foreign).

A held id is refused to a second run, naming who holds it; an id whose discovery port something
binds is refused too; automatic ids differ; an id leased by a parent process goes to one of its
runs. Six apcs-launch started at once (three on one explicit id) never share a domain: each runs
alone (its bag as a lone run's) or is refused in one line. A plain rclpy node in the run's
domain makes the launch refuse, before t = 0: found by the lease when it was there first, by the
dynamics' look at its graph when it joined after the lease."""

from __future__ import annotations

import os
import re
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from apcs_common.errors import ConfigurationError
from apcs_common.lease import TESTS, discovery_port, lease, lease_folder
from apcs_common.ros.foreign import ForeignWatch, Graph, intruders
from launching import BIN, REPO, domain_id, read_bag, write_system

SYSTEM = REPO / 'ros2_ws/config/systems/apparatus1_chirp.yaml'     # dynamics and scenario
RUN_S = 1.0
LOCKSTEP = ('/apcs/disturbance/torque', '/apcs/truth/attitude', '/apcs/truth/rate', '/clock')


@pytest.fixture()
def own_folder(tmp_path, monkeypatch):
    """A lease folder of the test's own: the ids below are then free whatever else runs."""
    monkeypatch.setenv('APCS_LEASE_DIR', str(tmp_path / 'leases'))


def environment() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}


def holder(domain_id: int, folder: Path) -> subprocess.Popen:
    """Another process holding a lease of ``domain_id`` until its stdin closes."""
    code = ('import sys; from apcs_common.lease import lease; held = lease(int(sys.argv[1])); '
            'print("held", flush=True); sys.stdin.read()')
    process = subprocess.Popen([sys.executable, '-c', code, str(domain_id)],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                               env={**os.environ, 'APCS_LEASE_DIR': str(folder)})
    assert process.stdout.readline().strip() == 'held'
    return process


@pytest.mark.usefixtures('own_folder')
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


@pytest.mark.usefixtures('own_folder')
def test_an_id_whose_discovery_port_is_bound_is_refused():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(('127.0.0.1', discovery_port(122)))
        with pytest.raises(ConfigurationError, match='domain id 122 is in use on this host'):
            lease(122)
        automatic = lease(None, range(122, 124))
        assert automatic.domain_id == 123         # the bound one is skipped
        automatic.release()


@pytest.mark.usefixtures('own_folder')
def test_automatic_ids_differ_and_an_id_out_of_range_is_refused():
    held = [lease(None) for _ in range(5)]
    assert len({h.domain_id for h in held}) == 5
    for h in held:
        h.release()
    for bad in (-1, 233, True, '7'):
        with pytest.raises(ConfigurationError, match='expected an integer 0-232'):
            lease(bad)



HOLD_AND_REPORT = ('import sys; from apcs_common.lease import lease; '
                   'held = lease(int(sys.argv[1])); print("held", flush=True); sys.stdin.read()')
TRY = ('import sys; from apcs_common.lease import lease\n'
       'try:\n    lease(int(sys.argv[1]))\n'
       'except ValueError as exc:\n    print(exc)\nelse:\n    print("held")')


@pytest.mark.usefixtures('own_folder')
def test_an_id_leased_by_a_parent_goes_to_one_of_its_children_only():
    with lease(None, TESTS) as mine:
        first = subprocess.Popen([sys.executable, '-c', HOLD_AND_REPORT, str(mine.domain_id)],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        try:
            assert first.stdout.readline().strip() == 'held'      # handed down
            second = subprocess.run([sys.executable, '-c', TRY, str(mine.domain_id)],
                                    capture_output=True, text=True, timeout=60)
            assert (f'domain id {mine.domain_id}, leased by pid {os.getpid()} (a parent '
                    f'process of this run), is used by another of its runs (pid {first.pid})'
                    in second.stdout), second.stdout + second.stderr
        finally:
            first.stdin.close()
            first.wait(timeout=30)
        again = subprocess.run([sys.executable, '-c', TRY, str(mine.domain_id)],
                               capture_output=True, text=True, timeout=60)
        assert again.stdout.strip() == 'held'        # the first child gave it back


@pytest.mark.usefixtures('own_folder')
def test_a_parent_s_pid_left_in_a_lock_file_hands_nothing_down(tmp_path):
    from apcs_common.lease import lease_folder
    other = holder(126, tmp_path / 'leases')      # another process (not a parent) holds 126
    try:
        (lease_folder() / '126.lock').write_text(f'{os.getpid()}\n')    # stale text
        child = subprocess.run([sys.executable, '-c', TRY, '126'], capture_output=True,
                               text=True, timeout=60)
        assert child.stdout.strip() == ('domain id 126 is leased by another run on this host '
                                        f'(pid {other.pid}); choose another or leave it out')
    finally:
        other.stdin.close()
        other.wait(timeout=30)


def test_the_tests_domain_ids_are_leased_apart_from_apcs_launch_s():
    import fcntl

    from apcs_common.lease import AUTO, lease_folder
    ids = [domain_id() for _ in range(3)]
    assert len(set(ids)) == 3 and not set(ids) & set(AUTO) and 42 not in ids
    for id_ in ids:                   # each locked, by this process (a lock per open file)
        with open(lease_folder() / f'{id_}.lock', encoding='utf-8') as handle:
            assert handle.read().strip() == str(os.getpid())
            with pytest.raises(BlockingIOError):
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_a_graph_of_the_run_s_own_nodes_is_clear_and_any_other_is_named():
    own = ['/apcs/dynamics', '/apcs/scenario']
    nodes = {'dynamics': frozenset({'/apcs/dynamics'}), 'scenario': frozenset({'/apcs/scenario'})}
    assert intruders(Graph(tuple(own), nodes), own) == ([], [])
    watch = ForeignWatch(own, 57)
    assert watch.check(Graph(tuple(own), nodes), 0.0) == (True, '')
    seen = Graph((*own, '/intruder', '/apcs/dynamics'), {**nodes, 'x': frozenset({'/intruder'})})
    clear, refusal = watch.check(seen, 0.0)
    assert not clear
    assert refusal.startswith('foreign participants in ROS domain 57: node /intruder, a second '
                              'node /apcs/dynamics (expected only the 2 nodes of this run')
    assert '\n' not in refusal


def test_the_domain_is_clear_only_once_every_input_shows_a_publisher():
    # a t = 0 message can arrive before DDS discovery shows its sender in the graph
    own = ['/apcs/dynamics', '/apcs/scenario']
    nodes = {'d': frozenset({'/apcs/dynamics'}), 's': frozenset({'/apcs/scenario'})}
    watch = ForeignWatch(own, 57)
    unseen = Graph(tuple(own), nodes, {'/apcs/acs/torque': 1, '/apcs/disturbance/torque': 0})
    assert watch.check(unseen, 0.0) == (False, '')
    assert watch.check(unseen, 9.9) == (False, '')            # waited for, NAMELESS_GRACE_S
    seen = Graph(tuple(own), nodes, {'/apcs/acs/torque': 1, '/apcs/disturbance/torque': 1})
    assert watch.check(seen, 9.95) == (True, '')
    # a sender that left after its t = 0 message is waited for no longer than the grace
    left = ForeignWatch(own, 57, grace_s=2.0)
    assert left.check(unseen, 50.0) == (False, '')
    assert left.check(unseen, 51.9) == (False, '')
    assert left.check(unseen, 52.0) == (True, '')
    sender = Graph((*own, '/intruder'), {**nodes, 'x': frozenset({'/intruder'})},
                   {'/apcs/acs/torque': 1, '/apcs/disturbance/torque': 1})
    assert watch.check(sender, 10.0)[1].startswith(
        'foreign participants in ROS domain 57: node /intruder (')
    # its endpoint names it before the node list does
    early = Graph(tuple(own), {**nodes, 'x': frozenset({'/intruder'})},
                  {'/apcs/acs/torque': 1, '/apcs/disturbance/torque': 1})
    assert ForeignWatch(own, 57).check(early, 0.0)[1].startswith(
        'foreign participants in ROS domain 57: node /intruder (')


def test_the_domain_is_clear_only_once_every_node_of_the_run_shows():
    # a node that observes only (no input of t = 0 comes from it) may still be starting
    own = ['/apcs/dynamics', '/apcs/recorder', '/apcs/echo']
    watch = ForeignWatch(own, 57)
    starting = Graph(('/apcs/dynamics', '/apcs/recorder'),
                     {'d': frozenset({'/apcs/dynamics'}), 'r': frozenset({'/apcs/recorder'})})
    assert watch.check(starting, 0.0) == (False, '') and watch.absent == ['/apcs/echo']
    assert watch.check(starting, 100.0) == (False, '')     # no grace: the gate times it out
    # its endpoints name it before the node list does: it is there
    named = Graph(starting.nodes, {**starting.participants, 'e': frozenset({'/apcs/echo'})})
    assert watch.check(named, 100.5) == (True, '') and watch.absent == []
    # a part's watcher is named for each node run elsewhere (the launch does not know how they
    # are parted): of the run if it shows, not waited for
    parted = ForeignWatch([*own, '/apcs/_apcs_end_of_echo'], 57)
    assert parted.check(named, 0.0) == (True, '') and parted.absent == []


def test_a_participant_without_nodes_is_waited_for_then_refused():
    own = ['/apcs/dynamics']
    watch = ForeignWatch(own, 57, grace_s=2.0)
    nameless = Graph(tuple(own), {'a': frozenset(own), 'b': frozenset()})
    assert watch.check(nameless, 10.0) == (False, '')          # its names may still come
    assert watch.check(nameless, 11.9) == (False, '')
    named = Graph((*own, '/apcs/scenario'), {'a': frozenset(own),
                                             'b': frozenset({'/apcs/scenario'})})
    assert watch.check(named, 11.95)[1] == 'foreign participants in ROS domain 57: node ' \
        '/apcs/scenario (expected only the 1 nodes of this run: another run or a tool shares ' \
        'the domain; stop it, or give this run another --domain-id)'
    clear, refusal = watch.check(nameless, 12.0)
    assert not clear and 'a DDS participant without ROS nodes (GUID prefix b)' in refusal


def start(*args: str, record: Path | None = None) -> subprocess.Popen:
    command = [str(BIN / 'apcs-launch'), *args]
    if record is not None:
        command += ['--record', str(record)]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=environment(), stdin=subprocess.DEVNULL)


def counts(bag: Path) -> dict[str, int]:
    return {topic: len(messages) for topic, messages in read_bag(bag).items()
            if topic != '/diagnostics'}


@pytest.mark.slow
def test_six_runs_started_at_once_never_share_a_domain(tmp_path):
    lone = start(str(SYSTEM), '--duration', str(RUN_S), record=tmp_path / 'lone')
    out, err = lone.communicate(timeout=120)
    assert lone.returncode == 0, out + err
    expected = counts(tmp_path / 'lone')
    assert {expected[topic] for topic in LOCKSTEP} == {round(RUN_S / 0.01) + 1}
    shared = str(domain_id())              # three runs given one id: one gets it
    runs = [start(str(SYSTEM), '--duration', str(RUN_S), *(['--domain-id', shared] if k % 2
                                                           else []), record=tmp_path / f'r{k}')
            for k in range(6)]
    results = []
    for run in runs:
        out, err = run.communicate(timeout=240)
        results.append((run.returncode, out, err))
    done = [(k, out) for k, (code, out, _) in enumerate(results) if code == 0]
    refused = [(k, code, err) for k, (code, _, err) in enumerate(results) if code != 0]
    assert [k for k, _ in done if k % 2 == 0] == [0, 2, 4], results     # the automatic ids
    assert len([k for k, _ in done if k % 2]) == 1, results             # one of the shared
    for k, code, err in refused:
        assert k % 2 and code == 2, results
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith(f'apcs-launch: error: domain id {shared}'), err
        assert not (tmp_path / f'r{k}').exists()          # refused before anything started
    ids = [int(re.search(r'ROS_DOMAIN_ID (\d+)', out).group(1)) for _, out in done]
    assert len(set(ids)) == 4 and int(shared) in ids, ids
    digests = {re.search(r'final state sha256 ([0-9a-f]+)', out).group(1) for _, out in done}
    assert len(digests) == 1, digests
    for k, _ in done:                               # none heard another: a lone run's bag
        assert counts(tmp_path / f'r{k}') == expected, k


INTRUDER = r"""
import sys
import rclpy
from geometry_msgs.msg import Vector3Stamped
from apcs_common.ros.qos import LOCKSTEP_QOS
rclpy.init(domain_id=int(sys.argv[1]))
node = rclpy.create_node('intruder')
if len(sys.argv) > 2:      # it also sends the input the run waits for at t = 0
    publisher = node.create_publisher(Vector3Stamped, sys.argv[2], LOCKSTEP_QOS)
    message = Vector3Stamped()
    message.header.frame_id = 'body'
    publisher.publish(message)
print('up', flush=True)
sys.stdin.read()
"""


def intruder(tmp_path: Path, domain: int | str, *topic: str) -> subprocess.Popen:
    """A plain rclpy node (not an apcs one) in ``domain``, up until its stdin closes."""
    script = tmp_path / 'intruder.py'
    script.write_text(INTRUDER)
    from apcs_common.environment import ensure_dds_environment
    env = environment()
    ensure_dds_environment(env)
    process = subprocess.Popen([sys.executable, str(script), str(domain), *topic],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    assert process.stdout.readline().strip() == 'up'
    return process


def stop(process: subprocess.Popen) -> None:
    process.stdin.close()
    process.wait(timeout=30)


def test_a_foreign_node_there_before_the_launch_makes_it_refuse_an_explicit_id(tmp_path):
    domain = domain_id()
    other = intruder(tmp_path, domain)
    try:
        run = start(str(SYSTEM), '--duration', str(RUN_S), '--domain-id', str(domain),
                    record=tmp_path / 'bag')
        out, err = run.communicate(timeout=120)
    finally:
        stop(other)
    assert run.returncode == 2, out + err
    assert err.strip() == (f'apcs-launch: error: domain id {domain} is in use on this host (its '
                           f'discovery port {discovery_port(domain)} is bound) by a run that '
                           'holds no lease; choose another')
    assert 'ROS_DOMAIN_ID' not in out and not (tmp_path / 'bag').exists()   # nothing started


def test_a_foreign_node_that_joins_after_the_lease_is_refused_before_t_0(tmp_path):
    # the dynamics alone waits at t = 0 for an input that the intruder sends
    system = write_system(tmp_path / 'alone.yaml', [{
        'name': 'dynamics', 'executable': 'apcs-dynamics',
        'component': 'apcs_dynamics.ros.node:DynamicsNode', 'parameters': {
            'plant_file': str(REPO / 'ros2_ws/config/plants/apparatus1.yaml'),
            'input_topics': ['disturbance/torque'], 'input_limits': [1.0]}}], namespace='/apcs')
    run = start(str(system), '--duration', str(RUN_S), record=tmp_path / 'bag')
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(run.stdout), daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 60
        while not any('lockstep, plant apparatus1' in line for line in lines):   # at t = 0
            assert time.monotonic() < deadline and run.poll() is None, lines
            time.sleep(0.05)
        domain = int(re.search(r'ROS_DOMAIN_ID (\d+)', ''.join(lines)).group(1))
        other = intruder(tmp_path, domain, '/apcs/disturbance/torque')
        try:
            run.wait(timeout=120)
        finally:
            stop(other)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    reader.join(timeout=10)
    out, err = ''.join(lines), run.stderr.read()
    assert run.returncode == 2, out + err
    assert err.strip() == (f'apcs-launch: error: dynamics: foreign participants in ROS domain '
                           f'{domain}: node /intruder (expected only the 2 nodes of this run: '
                           'another run or a tool shares the domain; stop it, or give this run '
                           'another --domain-id)')
    assert 'reached' not in out
    bag = read_bag(tmp_path / 'bag')                   # closed, with t = 0 only
    assert [stamp for stamp, _ in bag['/clock']] == [0]


class SteppedPlant:
    """A stand-in plant for the gate: whole steps of 1 ms, outputs by name."""

    step_ns = 1_000_000

    def __init__(self):
        self.t_ns = 0

    def apply(self, topic, message):
        pass

    def advance(self, steps):
        self.t_ns += steps * self.step_ns

    def outputs(self, names):
        return [(name, self.t_ns) for name in names]

    def digest(self):
        return 'cafe'


def gate_with(verdicts, run_nodes=('/apcs/dynamics', '/apcs/acs')):
    from apcs_common.lockstep import DynamicsConfig, DynamicsGate
    asked = []

    def admit(own, now):
        asked.append((tuple(own), now))
        return next(verdicts)
    config = DynamicsConfig(inputs=(('acs', 10_000_000),), output_periods={'clock': 10_000_000},
                            namespace='/apcs', run_nodes=run_nodes)
    plant = SteppedPlant()
    return DynamicsGate(plant, config, admit=admit), plant, asked


def test_the_gate_leaves_t_0_only_once_its_domain_is_clear():
    gate, plant, asked = gate_with(iter([(False, ''), (True, '')]))
    gate.start(0.0)
    assert asked == []                          # the input of t = 0 is not in: not asked yet
    gate.command('acs', 0, 'torque', 0.1)
    assert plant.t_ns == 0 and asked == [(('/apcs/dynamics', '/apcs/acs'), 0.1)]   # waits
    gate.poll(0.2)
    assert plant.t_ns == 10_000_000 and len(asked) == 2 and gate.exit_code is None
    gate.command('acs', 10_000_000, 'torque', 0.3)
    assert plant.t_ns == 20_000_000 and len(asked) == 2         # asked before t = 0 only


def test_a_refusal_stops_the_gate_at_t_0_with_status_2_naming_it():
    from apcs_common.lockstep import EXIT_REFUSED
    gate, plant, asked = gate_with(iter([(False, 'foreign participants in ROS domain 5: '
                                          'node /intruder (...)')]))
    gate.start(0.0)
    out = gate.command('acs', 0, 'torque', 0.1)
    assert gate.exit_code == EXIT_REFUSED == 2 and plant.t_ns == 0
    assert gate.status == 'stopped: foreign participants in ROS domain 5: node /intruder (...)'
    assert [item.message for item in out if getattr(item, 'level', '') == 'ERROR'] == [
        'foreign participants in ROS domain 5: node /intruder (...)']


def test_a_node_of_the_run_that_never_shows_stops_the_gate_at_its_start_up_timeout():
    from apcs_common.lockstep import EXIT_STOPPED, DynamicsConfig, DynamicsGate

    class Admit:                               # as foreign.Admission: the nodes not seen yet
        absent = ['/apcs/echo']

        def __call__(self, own, now):
            return not self.absent, ''
    config = DynamicsConfig(inputs=(('acs', 10_000_000),), output_periods={'clock': 10_000_000},
                            namespace='/apcs', run_nodes=('/apcs/dynamics', '/apcs/acs',
                                                          '/apcs/echo'), startup_timeout=3.0)
    admit = Admit()
    gate = DynamicsGate(SteppedPlant(), config, admit=admit)
    gate.start(0.0)
    gate.command('acs', 0, 'torque', 0.1)
    assert gate.plant.t_ns == 0 and gate.waiting_for == ['/apcs/echo']
    assert gate.deadline() == 3.0
    gate.poll(2.9)
    assert gate.exit_code is None and gate.plant.t_ns == 0     # waited for
    out = gate.poll(3.1)
    assert gate.exit_code == EXIT_STOPPED and gate.plant.t_ns == 0
    assert [item.message for item in out if getattr(item, 'level', '') == 'ERROR'] == [
        "nodes ['/apcs/echo'] of the run did not appear in the ROS graph within 3 s (wall); "
        'stopping']
    # one that shows in time: the run goes on
    admit = Admit()
    gate = DynamicsGate(SteppedPlant(), config, admit=admit)
    gate.start(0.0)
    gate.command('acs', 0, 'torque', 0.1)
    admit.absent = []
    gate.poll(2.5)
    assert gate.plant.t_ns == 10_000_000 and gate.exit_code is None


def test_without_run_nodes_the_domain_is_not_looked_at():
    gate, plant, asked = gate_with(iter([]), run_nodes=())
    gate.start(0.0)
    gate.command('acs', 0, 'torque', 0.1)
    assert plant.t_ns == 10_000_000 and asked == []


@pytest.mark.usefixtures('own_folder')
def test_a_part_of_a_system_given_no_id_leases_one_and_a_part_given_one_joins_it_or_holds_it():
    from apcs_bringup.check import only_nodes
    from apcs_bringup.launch import domain_for
    from apcs_bringup.system import load_system
    part = only_nodes(load_system(SYSTEM), ['scenario'])          # the dynamics runs elsewhere
    first, held = domain_for(part, None)
    try:
        assert held is not None and held.domain_id == first
        with pytest.raises(ConfigurationError, match=f'domain id {first} is leased'):
            lease(first)                                    # no other run gets it
        assert domain_for(part, first) == (first, None)     # its other part joins it
    finally:
        held.release()
    free = first                      # a part given a free id holds it for the run on this host
    joined, kept = domain_for(part, free)
    try:
        assert joined == free and kept is not None and kept.domain_id == free
        with pytest.raises(ConfigurationError, match=f'domain id {free} is leased'):
            lease(free)
        assert domain_for(part, free) == (free, None)       # its other part, started later
    finally:
        kept.release()
    with pytest.raises(ConfigurationError, match='domain id 233: expected an integer 0-232'):
        domain_for(part, 233)


def test_the_lease_folder_and_files_are_shared_by_every_user_of_the_host(own_folder, tmp_path):
    """Made as /tmp is (1777) and 0666 whatever the umask, so that a second user's run can
    lock the ids a first user's made; a file that cannot be opened counts as held."""
    old = os.umask(0o077)
    try:
        with lease(None, candidates=range(210, 212)) as taken:
            folder = lease_folder()
            assert stat.S_IMODE(folder.stat().st_mode) == 0o1777
            assert stat.S_IMODE(folder.parent.stat().st_mode) == 0o1777
            assert stat.S_IMODE((folder / f'{taken.domain_id}.lock').stat().st_mode) == 0o666
    finally:
        os.umask(old)
    (folder / '211.lock').unlink(missing_ok=True)
    (folder / '211.lock').mkdir()                 # cannot be opened, even by root
    with pytest.raises(ConfigurationError, match=r'211 is leased .*cannot be opened'):
        lease(211)
