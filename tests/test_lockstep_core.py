"""The lock-step rule's pure parts: tick gate, the dynamics' input schedule, the scenario."""

import math

import numpy as np
import pytest

from apcs_bringup.scenario import parse_scenario
from apcs_common.errors import ConfigurationError
from apcs_common.lockstep import InputSchedule, RequiredInput, TickGate, period_ns, seconds_to_ns

MS = 1_000_000


def test_a_tick_is_released_only_when_every_input_has_its_message():
    gate = TickGate(['rf', 'apm'], 10 * MS)
    assert gate.add('rf', 0, 'r0') == []
    assert gate.missing() == ['apm']
    assert gate.add('apm', 0, 'a0') == [(0, {'rf': 'r0', 'apm': 'a0'})]
    assert gate.next_tick == 10 * MS


def test_ticks_are_released_in_order_whatever_the_arrival_order():
    gate = TickGate(['a', 'b'], 10 * MS)
    assert gate.add('a', 10 * MS, 1) == []
    assert gate.add('b', 10 * MS, 2) == []          # tick 0 still incomplete
    assert gate.add('a', 0, 3) == []
    released = gate.add('b', 0, 4)
    assert [tick for tick, _ in released] == [0, 10 * MS]


def test_messages_between_ticks_and_old_messages_are_not_waited_for():
    gate = TickGate(['gyro'], 100 * MS)
    assert gate.add('gyro', 50 * MS, 'between') == []
    assert gate.add('gyro', 0, 'g0') == [(0, {'gyro': 'g0'})]
    assert gate.add('gyro', 0, 'again') == []       # already answered
    assert gate.next_tick == 100 * MS


def test_periods_must_be_multiples_of_the_step_and_times_finite():
    assert period_ns(0.01, MS) == 10 * MS
    with pytest.raises(ConfigurationError, match='expected a multiple of the step'):
        period_ns(0.0105, MS)
    with pytest.raises(ConfigurationError, match='time = nan: expected a finite time'):
        seconds_to_ns(math.nan)
    with pytest.raises(ConfigurationError, match='expected a period > 0'):
        period_ns(0.0)


def test_a_time_beyond_the_last_stamp_is_refused_not_overflowed():
    # builtin_interfaces/Time holds int32 seconds: 2**31 - 1 s is the last stamp
    assert seconds_to_ns(2**31 - 1) == (2**31 - 1) * 10**9
    for seconds in (2**31, 1e300, 1e400, -1e-9, True, '1'):
        with pytest.raises(ConfigurationError, match='expected a finite time >= 0 and <= '
                           '2147483647 s'):
            seconds_to_ns(seconds, 'end_time')


def schedule():
    return InputSchedule([RequiredInput('acs/torque', 100 * MS),
                          RequiredInput('adcs/torque', 10 * MS)])


def test_the_dynamics_waits_for_the_inputs_due_at_each_step():
    s = schedule()
    assert [i.topic for i in s.missing(0)] == ['acs/torque', 'adcs/torque']
    assert [i.topic for i in s.missing(10 * MS)] == ['adcs/torque']
    assert s.missing(5 * MS) == []                  # nothing due between ticks
    s.offer('adcs/torque', 10 * MS, 'm', 0)
    assert s.missing(10 * MS) == []
    assert s.take(10 * MS) == {'adcs/torque': 'm'}


def test_off_grid_stamps_are_reported_and_old_ones_ignored():
    s = schedule()
    assert 'not on the 0.01 s tick grid' in s.offer('adcs/torque', 3 * MS, 'm', 0)
    assert s.offer('adcs/torque', 0, 'old', 20 * MS) is None
    assert s.missing(20 * MS)[0].topic == 'adcs/torque'


def test_an_overdue_input_is_reported_after_its_timeout_and_a_lost_one_is_not_waited_for():
    s = schedule()
    assert s.overdue(10 * MS, now=100.0, timeout=1.0) == []      # starts the clock
    late = s.overdue(10 * MS, now=101.5, timeout=1.0)
    assert [i.topic for i in late] == ['adcs/torque']
    late[0].lost = True
    assert s.missing(10 * MS) == []
    s.offer('adcs/torque', 20 * MS, 'back', 10 * MS)             # it speaks again
    assert not s.inputs['adcs/torque'].lost


def test_scenario_values_are_the_sum_of_the_active_events():
    scenario = parse_scenario({
        'apcs_scenario': 1, 'period': 0.01, 'events': [
            {'kind': 'pulse', 'topic': 'disturbance/torque', 'start': 1.0, 'duration': 0.4,
             'value': [1.0, 0.0, 0.0]},
            {'kind': 'step', 'topic': 'adcs/command', 'start': 2.0, 'value': [0.05, 0.0],
             'unit': 'deg'},
            {'kind': 'chirp', 'topic': 'disturbance/torque', 'start': 0.0, 'duration': 10.0,
             'amplitude': [0.0, 0.0, 2.0], 'f0': 0.5, 'f1': 1.5}]})
    t = 1.2
    chirp = 2.0 * math.sin(2 * math.pi * (0.5 * t + 1.0 * t * t / 20.0))
    np.testing.assert_allclose(scenario.value('disturbance/torque', seconds_to_ns(t)),
                               [1.0, 0.0, chirp])
    np.testing.assert_allclose(scenario.value('disturbance/torque', seconds_to_ns(1.4)),
                               [0.0, 0.0, 2.0 * math.sin(2 * math.pi * (0.7 + 1.96 / 20))],
                               atol=1e-12)
    np.testing.assert_allclose(scenario.value('adcs/command', seconds_to_ns(1.99)), [0, 0])
    np.testing.assert_allclose(scenario.value('adcs/command', seconds_to_ns(2.0)),
                               [np.radians(0.05), 0.0])


@pytest.mark.parametrize('event, fragment', [
    ({'kind': 'ramp'}, "expected one of ['step', 'pulse', 'chirp']"),
    ({'kind': 'step', 'topic': 'acs/torque'}, 'events[0].topic'),
    ({'kind': 'step', 'topic': 'adcs/command', 'start': 0, 'value': [1.0]}, 'expected 2 finite'),
    ({'kind': 'pulse', 'topic': 'adcs/command', 'start': 0, 'value': [1.0, 0.0],
      'duration': -1}, 'expected > 0'),
    ({'kind': 'step', 'topic': 'adcs/command', 'start': 0, 'value': [1.0, 0.0], 'unit': 'mrad'},
     "expected one of ['rad', 'deg']"),
])
def test_bad_scenario_events_are_named(event, fragment):
    with pytest.raises(ConfigurationError) as info:
        parse_scenario({'apcs_scenario': 1, 'events': [event]}, 'scen.yaml')
    assert fragment in str(info.value) and 'scen.yaml' in str(info.value)


def test_an_event_beyond_the_last_time_a_stamp_holds_is_refused_naming_it():
    with pytest.raises(ConfigurationError, match=r'events\[0\]: start 1 s \+ duration 1e\+300 s'):
        parse_scenario({'apcs_scenario': 1, 'events': [
            {'kind': 'pulse', 'topic': 'disturbance/torque', 'start': 1.0, 'duration': 1e300,
             'value': [1.0, 0.0, 0.0]}]}, 'scen.yaml')
