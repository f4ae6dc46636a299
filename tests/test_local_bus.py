"""The in-process bus of composed nodes (apcs_common.ros.local_bus) and apcs-launch's choice of
its DDS mode.

Nodes of one rclpy context on a private domain stand for a container; a plain rclpy node, a
``raw`` subscription and a MessageInfo callback in the same context stand for the readers the
bus does not deliver to. A spy on the real publisher counts what goes out over DDS.
"""

from __future__ import annotations

import time

import pytest

from apcs_common.environment import ensure_dds_environment

ensure_dds_environment()  # before rclpy loads the RMW, also when this file runs alone

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from apcs_bringup.check import only_nodes as only, with_recorder  # noqa: E402
from apcs_bringup.launch import build_commands  # noqa: E402
from apcs_bringup.system import load_system  # noqa: E402
from apcs_common.ros import local_bus  # noqa: E402
from apcs_common.ros.convert import time_msg  # noqa: E402
from apcs_common.ros.qos import LOCKSTEP_QOS  # noqa: E402
from launching import domain_id, write_system  # noqa: E402

WAIT_S = 5.0


class Process:
    """One rclpy context (a container process) with an executor; a fresh bus per test."""

    def __init__(self, dds: str) -> None:
        self.bus = local_bus.install(dds)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id())
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes = []

    def node(self, name: str, sim_time: bool = False, plain: bool = False):
        kind = Node if plain else local_bus.BusNode
        node = kind(name, context=self.context,
                    parameter_overrides=[Parameter('use_sim_time', value=sim_time)])
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def spin_until(self, condition, what: str) -> None:
        deadline = time.monotonic() + WAIT_S
        while not condition():
            if time.monotonic() > deadline:
                pytest.fail(f'timed out after {WAIT_S} s waiting for {what}')
            self.bus.dispatch()
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        for node in self.nodes:
            node.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def process(monkeypatch):
    made = []

    def make(dds: str = 'matched') -> Process:
        made.append(Process(dds))
        return made[-1]
    monkeypatch.setattr(local_bus, '_bus', None)
    yield make
    for p in made:
        p.close()


def dds_spy(publisher) -> list:
    """Record what ``publisher`` (a bus publisher) sends over DDS, and send it."""
    sent = []
    real = publisher._publisher
    send = real.publish

    def spy(msg):
        sent.append(msg)
        send(msg)
    real.publish = spy
    return sent


def matched(publisher, readers: int, process: Process) -> None:
    process.spin_until(lambda: publisher.get_subscription_count() >= readers,
                       f'{readers} DDS readers of {publisher.topic_name}')


def test_bus_delivery_is_in_publication_order_across_topics(process):
    p = process()
    p.bus.start()
    a, b = p.node('a'), p.node('b')
    log = []
    x = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    y = a.create_publisher(String, 'y', LOCKSTEP_QOS)
    z = b.create_publisher(String, 'z', LOCKSTEP_QOS)

    def on_x(msg):
        log.append(msg.data)
        z.publish(String(data=f'z{msg.data[1:]}'))     # re-entrant: queued behind the rest
    b.create_subscription(String, 'x', on_x, LOCKSTEP_QOS)
    b.create_subscription(String, 'y', lambda m: log.append(m.data), LOCKSTEP_QOS)
    a.create_subscription(String, 'z', lambda m: log.append(m.data), LOCKSTEP_QOS)
    sent = [dds_spy(pub) for pub in (x, y, z)]
    for pub, text in ((x, 'x1'), (y, 'y1'), (x, 'x2')):
        pub.publish(String(data=text))
    assert p.bus.dispatch() == 5
    assert log == ['x1', 'y1', 'x2', 'z1', 'z2']
    assert sent == [[], [], []]              # 'matched', every reader on the bus: no DDS


def test_sim_time_clock_subscriptions_are_on_the_bus_and_need_no_dds(process):
    p = process()
    p.bus.start()
    dynamics, sensor = p.node('dynamics', sim_time=True), p.node('sensor', sim_time=True)
    clock = dynamics.create_publisher(Clock, '/clock', LOCKSTEP_QOS)
    sent = dds_spy(clock)
    # both TimeSources subscribed through BusNode: the bus counts what DDS matches
    assert len(p.bus._subscribers['/clock']) == 2
    matched(clock, 2, p)
    clock.publish(Clock(clock=time_msg(1_250_000_000)))
    p.bus.dispatch()
    assert sensor.get_clock().now().nanoseconds == 1_250_000_000
    assert sent == []


def test_readers_the_bus_does_not_serve_get_dds_copies_in_matched_mode(process):
    p = process()
    p.bus.start()
    a, b = p.node('a'), p.node('b')
    plain = p.node('outside', plain=True)
    pub = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    on_bus, outside, with_info = [], [], []
    b.create_subscription(String, 'x', lambda m: on_bus.append(m.data), LOCKSTEP_QOS)
    plain.create_subscription(String, 'x', lambda m: outside.append(m.data), LOCKSTEP_QOS)
    # a callback that takes MessageInfo bypasses the bus (it would be called without it)
    b.create_subscription(String, 'x', lambda m, info: with_info.append((m.data, info)),
                          LOCKSTEP_QOS)
    assert len(p.bus._subscribers['/x']) == 1
    sent = dds_spy(pub)
    matched(pub, 3, p)
    pub.publish(String(data='one'))
    p.spin_until(lambda: outside and with_info, 'the DDS copies')
    assert on_bus == ['one'] and outside == ['one']
    assert with_info[0][0] == 'one' and 'source_timestamp' in with_info[0][1]
    assert len(sent) == 1


def test_a_raw_reader_on_the_bus_gets_the_bytes_a_dds_raw_reader_gets(process):
    p = process()
    p.bus.start()
    a, b = p.node('a'), p.node('b')
    plain = p.node('outside', plain=True)
    pub = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    on_bus, over_dds = [], []
    b.create_subscription(String, 'x', on_bus.append, LOCKSTEP_QOS, raw=True)
    plain.create_subscription(String, 'x', over_dds.append, LOCKSTEP_QOS, raw=True)
    assert len(p.bus._subscribers['/x']) == 1        # the raw reader is served by the bus
    matched(pub, 2, p)
    pub.publish(String(data='a message, serialised'))
    p.spin_until(lambda: on_bus and over_dds, 'both raw copies')
    assert isinstance(on_bus[0], bytes)
    assert on_bus == over_dds                        # the same CDR, byte for byte


def test_what_is_published_before_the_spin_reaches_later_subscriptions_only_until_it_starts(
        process):
    p = process()
    a, b = p.node('a'), p.node('b')
    pub = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    for k in range(3):
        pub.publish(String(data=f'm{k}'))
    early = []
    b.create_subscription(String, 'x', lambda m: early.append(m.data), LOCKSTEP_QOS)
    p.bus.start()
    late = []
    b.create_subscription(String, 'x', lambda m: late.append(m.data), LOCKSTEP_QOS)
    pub.publish(String(data='m3'))
    p.bus.dispatch()
    assert early == ['m0', 'm1', 'm2', 'm3']
    assert late == ['m3']
    assert p.bus._history == {}


def test_a_destroyed_subscription_gets_nothing_more_and_no_longer_hides_an_outside_reader(
        process):
    p = process()
    p.bus.start()
    a, b = p.node('a'), p.node('b')
    plain = p.node('outside', plain=True)
    pub = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    got, outside = [], []
    subscription = b.create_subscription(String, 'x', lambda m: got.append(m.data),
                                         LOCKSTEP_QOS)
    pub.publish(String(data='queued'))
    assert b.destroy_subscription(subscription)
    assert p.bus.dispatch() == 0 and got == []
    assert p.bus._subscribers['/x'] == []
    plain.create_subscription(String, 'x', lambda m: outside.append(m.data), LOCKSTEP_QOS)
    sent = dds_spy(pub)
    p.spin_until(lambda: pub.get_subscription_count() == 1, 'only the outside reader matched')
    pub.publish(String(data='after'))
    p.spin_until(lambda: outside, 'the outside reader')
    assert outside == ['after'] and len(sent) == 1 and got == []


def test_destroying_the_bus_publisher_lets_another_publisher_of_the_topic_be_heard(process):
    p = process('always')
    p.bus.start()
    a, b = p.node('a'), p.node('b')
    other = p.node('other_process', plain=True)
    pub = a.create_publisher(String, 'x', LOCKSTEP_QOS)
    foreign = other.create_publisher(String, 'x', LOCKSTEP_QOS)
    got = []
    b.create_subscription(String, 'x', lambda m: got.append(m.data), LOCKSTEP_QOS)
    matched(foreign, 1, p)
    pub.publish(String(data='local'))
    foreign.publish(String(data='ignored'))      # the documented limit: one publisher a topic
    p.spin_until(lambda: got == ['local'], 'the bus message')
    deadline = time.monotonic() + 0.3
    while time.monotonic() < deadline:
        p.executor.spin_once(timeout_sec=0.01)
    assert got == ['local']
    assert a.destroy_publisher(pub)
    assert pub._publisher not in list(a.publishers)
    foreign.publish(String(data='heard'))
    p.spin_until(lambda: 'heard' in got, 'the other publisher, once the bus has none')
    assert 'ignored' not in got


# -- apcs-launch: 'matched' only for a container that is the whole system --------------------

@pytest.fixture
def system(tmp_path):
    nodes = [{'name': n, 'executable': 'apcs-x', 'component': f'pkg.mod:{n.title()}'}
             for n in ('dynamics', 'acs')]
    return load_system(write_system(tmp_path / 'two.yaml', nodes))


def dds_mode(commands) -> str:
    (label, command), = [c for c in commands if c[0] == 'container']
    return command[-1]


def test_a_composed_whole_system_uses_dds_only_for_matched_outside_readers(system):
    assert dds_mode(build_commands(system, True, {})) == 'matched'


def test_nodes_run_by_another_launch_keep_dds_for_every_message(system, tmp_path):
    # a recorder composed with the rest reads the bus: no DDS needed for it
    assert dds_mode(build_commands(with_recorder(system, tmp_path / 'bag', 'mcap'), True,
                                   {})) == 'matched'
    # --only dynamics --compose: acs runs elsewhere and must get what was published before it
    # matched (TRANSIENT_LOCAL history), which 'matched' mode never sends
    part = only(system, ['dynamics'])
    assert part.elsewhere == ('acs',)
    assert dds_mode(build_commands(part, True, {})) == 'always'


def test_canonical_cdr_is_the_dds_payload_of_every_deterministic_contract_topic(tmp_path):
    # a recorded run, one process per node: every payload came through DDS
    import importlib

    from rclpy.serialization import deserialize_message, serialize_message

    from apcs_bags.bag import read_raw
    from apcs_bags.topics import CONTRACT_TOPICS, absolute
    from apcs_common.ros.cdr import canonical
    from launching import REPO, launch

    run = launch(REPO / 'ros2_ws/config/systems/ets6.yaml', '--duration', '2',
                 record=tmp_path / 'bag', timeout=180)
    assert run.returncode == 0, run.output[-3000:]
    raw = read_raw(tmp_path / 'bag')
    checked = 0
    for topic, msgtype in CONTRACT_TOPICS.items():
        if topic == '/diagnostics':      # wall-clock content; see cdr.canonical
            continue
        package, _, name = msgtype.partition('/msg/')
        kind = getattr(importlib.import_module(f'{package}.msg'), name)
        payloads = raw[absolute(topic, '/apcs')]
        assert payloads, topic
        for data in payloads:
            msg = deserialize_message(data, kind)
            assert canonical(msg, serialize_message(msg)) == data, topic
            checked += 1
    assert checked > 1000
