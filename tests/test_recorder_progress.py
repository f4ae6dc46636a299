"""The recorder's progress covers every expected stream (docs/LOCKSTEP.md section 6): the
time up to which every message of every stream is written, each stream of period P complete
up to its latest stamp + P - 1 ns; a stream whose publishers left is no longer counted."""

import pytest

from apcs_bags.ros.recorder_node import expected_streams
from apcs_common import wire
from apcs_common.errors import ConfigurationError

MS = 1_000_000


def make_recorder(tmp_path, topics, periods):
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()
    import rclpy
    from rclpy.parameter import Parameter

    from apcs_bags.ros.recorder_node import RecorderNode
    from launching import domain_id
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id())
    try:
        node = RecorderNode(context=context, namespace='/apcs', parameter_overrides=[
            Parameter('output', value=str(tmp_path / 'bag')),
            Parameter('expected_topics', value=topics),
            Parameter('expected_periods', value=periods)])
    except BaseException:
        rclpy.try_shutdown(context=context)
        raise
    return context, node


def test_the_progress_is_the_least_stream_end_and_waits_for_the_slowest_stream(tmp_path):
    import rclpy
    context, node = make_recorder(tmp_path, ['/clock', 'sensors/attitude', 'truth/modes'],
                                  [0.01, 0.1, 0.01])
    try:
        clock = lambda k: node._on('/clock', wire.clock(k * 10 * MS), False)   # noqa: E731
        modes = lambda: node._on('/apcs/truth/modes', wire.float64_multi_array(  # noqa: E731
            [], [0.0]), True)
        attitude = lambda t: node._on('/apcs/sensors/attitude',                 # noqa: E731
                                      wire.vector3_stamped(t, 'body', [0.0] * 3), False)
        clock(0)
        assert node.complete_ns() == -1                 # nothing yet of two streams
        modes()
        attitude(0)
        assert node.complete_ns() == 10 * MS - 1        # /clock and truth/modes: up to 10 ms
        for k in range(1, 15):
            clock(k)
            modes()
        # /clock and truth/modes have 140 ms; sensors/attitude (100 ms) holds it at 100 ms
        assert node.complete_ns() == 100 * MS - 1
        attitude(100 * MS)
        assert node.complete_ns() == 150 * MS - 1
        assert node._reported == 150 * MS - 1           # published as it moved
        for k in (15, 16, 17):                          # three ticks without truth/modes
            clock(k)
        attitude(200 * MS)
        assert node.complete_ns() == 150 * MS - 1       # truth/modes holds it now
        for k in range(18, 25):
            clock(k)
            modes()     # each paired with the /clock it was published with: 150 ... 210 ms
        assert node.complete_ns() == 220 * MS - 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_stream_whose_publishers_left_is_no_longer_waited_for_until_it_publishes(tmp_path):
    import rclpy
    context, node = make_recorder(tmp_path, ['/clock', 'acs/torque'], [0.01, 0.1])
    try:
        torque = lambda t: node._on('/apcs/acs/torque',                         # noqa: E731
                                    wire.vector3_stamped(t, 'body', [0.0] * 3), False)
        torque(0)
        for k in range(31):
            node._on('/clock', wire.clock(k * 10 * MS), False)
        assert node.complete_ns() == 100 * MS - 1       # acs/torque stamped 0 only
        node._watch()                                   # no publisher of it in this graph
        assert node.complete_ns() == 310 * MS - 1       # /clock alone
        torque(300 * MS)                                # it publishes again: counted again
        assert node.complete_ns() == 310 * MS - 1
        torque(400 * MS)
        node._on('/clock', wire.clock(500 * MS), False)
        assert node.complete_ns() == 500 * MS - 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_stream_that_never_had_a_publisher_is_no_longer_waited_for_after_the_first_clock(
        tmp_path):
    # its node died at start-up (the dynamics left t = 0 once it was in the graph) or was
    # never started (a run without run_nodes): the progress follows the other streams once
    # STALL_S (wall) has passed since the first /clock
    import rclpy

    from apcs_bags.ros.recorder_node import STALL_S
    context, node = make_recorder(tmp_path, ['/clock', 'acs/torque'], [0.01, 0.1])
    try:
        for k in range(31):
            node._on('/clock', wire.clock(k * 10 * MS), False)
        node._watch()
        assert node.complete_ns() == -1                 # not yet: its publisher may come
        node._first_clock_wall -= STALL_S               # STALL_S later, still no publisher
        node._watch()
        assert node.complete_ns() == 310 * MS - 1       # /clock alone
        node._on('/apcs/acs/torque', wire.vector3_stamped(300 * MS, 'body', [0.0] * 3), False)
        assert node.complete_ns() == 310 * MS - 1       # it publishes at last: counted again
        node._on('/clock', wire.clock(500 * MS), False)
        assert node.complete_ns() == 400 * MS - 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.parametrize('topics, periods, text', [
    (['/clock', 'acs/torque'], [0.01], 'expected one period per topic'),
    (['acs/torqe'], [0.1], "'acs/torqe' is not a recorded topic"),
    (['acs/torque'], [0.0], 'expected_periods: 0.0 for acs/torque; expected a period > 0'),
    (['acs/torque'], [float('nan')], 'expected_periods: nan for acs/torque'),
])
def test_expected_streams_are_checked_naming_the_value(topics, periods, text):
    with pytest.raises(ConfigurationError, match=text.replace('(', r'\(')):
        expected_streams(topics, periods, '/apcs')
