"""docs/LOCKSTEP.md sections 3-8, rule by rule, on the pure lock-step objects: no processes,
no DDS, no real timeouts (the wall time is an argument). Each test is named after the rule it
checks. The plant is a recording stand-in (every call logged), so what the rule decides is
visible directly; the last tests drive the real dynamics core on apparatus 1."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from apcs_common import wire
from apcs_common.core import Diagnostic, TickCore
from apcs_common.errors import ConfigurationError
from apcs_common.lockstep import EXIT_INCOMPLETE, EXIT_STOPPED, DynamicsConfig, DynamicsGate
from apcs_common.params import Parameters

REPO = Path(__file__).resolve().parents[1]
MS = 1_000_000
VECTOR3 = 'geometry_msgs/msg/Vector3Stamped'


class Plant:
    """A plant that logs what the gate asks of it."""

    step_ns = MS

    def __init__(self):
        self.t_ns = 0
        self.held: dict[str, object] = {}
        self.steps: list[tuple[int, int, dict]] = []     # (from t, steps, inputs held)

    def apply(self, topic, message):
        if message == 'bad':
            raise ValueError('value [nan] is not finite')
        self.held[topic] = message

    def advance(self, steps):
        if self.held.get('boom') == 'explode':
            from apcs_common.errors import ApcsError
            raise ApcsError('the state became non-finite')
        self.steps.append((self.t_ns, steps, dict(self.held)))
        self.t_ns += steps * self.step_ns

    def outputs(self, names):
        return [(name, self.t_ns) for name in names]

    def digest(self):
        return 'cafe'


def gate(inputs=(('acs', 100 * MS), ('adcs', 10 * MS)), end=None, **config):
    plant = Plant()
    observers_ready = config.pop('observers_ready', None)
    cfg = DynamicsConfig(inputs=tuple(inputs), output_periods=config.pop(
        'output_periods', {'truth': 10 * MS, 'clock': 10 * MS}),
        end_ns=math.inf if end is None else end, namespace='/apcs', **config)
    return DynamicsGate(plant, cfg, observers_ready), plant


def published(items):
    return [item for item in items if type(item) is tuple]


def statuses(items, level=None):
    return [item for item in items if isinstance(item, Diagnostic)
            and (level is None or item.level == level)]


# -- section 3: a node that computes ----------------------------------------------------------
class Echo(TickCore):
    """A controller that answers each tick with the sum of its inputs."""

    def __init__(self, period=0.01):
        super().__init__('echo')
        convert = (lambda msg: msg.vector.x)
        self.tick_on(period, {'a': (VECTOR3, convert, None), 'b': (VECTOR3, convert, None)})
        self.outputs = {'out': VECTOR3}
        self.answered = []

    def compute(self, t_ns, values):
        self.answered.append((t_ns, values['a'] + values['b']))
        return [('out', wire.vector3_stamped(t_ns, '', (values['a'] + values['b'], 0, 0)))]


def message(t_ns, x=1.0):
    return wire.vector3_stamped(t_ns, '', (x, 0.0, 0.0))


def test_3_1_a_tick_is_computed_once_every_input_has_its_message_stamped_with_it():
    core = Echo()
    assert core.receive('a', message(0), 0.0) == []
    out = core.receive('b', message(0), 0.0)
    assert [wire.stamp_ns(wire.decode(VECTOR3, data).header) for _, data in out] == [0]


def test_3_1_messages_between_ticks_are_not_waited_for():
    core = Echo()
    assert core.receive('a', message(5 * MS), 0.0) == []
    assert core.receive('b', message(5 * MS), 0.0) == []
    assert core.answered == []
    core.receive('a', message(0), 0.0)
    core.receive('b', message(0), 0.0)
    assert [t for t, _ in core.answered] == [0]


def test_3_2_exactly_one_output_per_tick_stamped_with_the_tick_in_tick_order():
    core = Echo()
    core.receive('a', message(10 * MS), 0.0)
    core.receive('b', message(10 * MS), 0.0)
    assert core.answered == []                          # tick 0 first
    core.receive('b', message(0), 0.0)
    out = core.receive('a', message(0), 0.0)
    assert [t for t, _ in core.answered] == [0, 10 * MS]
    assert len(out) == 2


def test_3_3_the_first_message_of_a_stamp_counts_and_old_stamps_are_ignored():
    core = Echo()
    core.receive('a', message(0, 1.0), 0.0)
    core.receive('a', message(0, 5.0), 0.0)             # second with the same stamp: ignored
    core.receive('b', message(0, 1.0), 0.0)
    assert core.answered == [(0, 2.0)]
    assert core.receive('a', message(0, 9.0), 0.0) == []   # older than the last tick answered
    assert core.receive('b', message(0, 9.0), 0.0) == []


def test_3_a_payload_that_does_not_decode_is_dropped_and_reported_naming_the_topic():
    core = Echo()
    out = core.receive('a', b'\x00\x01\x00\x00\x01', 0.0)
    assert [(d.level, d.name) for d in statuses(out)] == [('ERROR', 'a')]
    assert 'a: message dropped' in statuses(out)[0].message


def test_3_a_node_on_clock_ticks_on_clock_messages():
    from apcs_bringup.scenario import ScenarioCore
    core = ScenarioCore(Parameters({'scenario_file': str(
        REPO / 'ros2_ws/config/scenarios/ets6_disturbance.yaml')}))
    out = core.receive('/clock', wire.clock(0), 0.0)
    assert [topic for topic, _ in out] == ['disturbance/torque', 'adcs/command']
    assert core.receive('/clock', wire.clock(5 * MS), 0.0) == []     # off its 10 ms grid


# -- section 4: the dynamics ------------------------------------------------------------------
def test_4_1_the_dynamics_waits_for_every_input_due_at_t():
    g, plant = gate()
    g.start(0.0)
    assert plant.steps == []                            # t = 0: acs and adcs due
    g.command('adcs', 0, 'u0', 0.0)
    assert plant.steps == []                            # acs still missing
    g.command('acs', 0, 'a0', 0.0)
    assert plant.t_ns == 10 * MS                        # then only adcs is due at 10 ms
    g.command('adcs', 10 * MS, 'u1', 0.0)
    assert plant.t_ns == 20 * MS


def test_4_1_a_message_stamped_in_the_future_is_kept_until_its_tick():
    g, plant = gate(inputs=(('adcs', 10 * MS),))
    g.start(0.0)
    g.command('adcs', 10 * MS, 'u1', 0.0)
    assert plant.t_ns == 0
    g.command('adcs', 0, 'u0', 0.0)
    assert plant.t_ns == 20 * MS
    assert [held['adcs'] for _, _, held in plant.steps] == ['u0', 'u1']


def test_4_1_first_message_wins_and_a_stamp_off_the_grid_is_rejected():
    g, plant = gate(inputs=(('adcs', 10 * MS),))
    g.start(0.0)
    g.command('adcs', 10 * MS, 'first', 0.0)
    g.command('adcs', 10 * MS, 'second', 0.0)
    out = g.command('adcs', 15 * MS, 'off', 0.0)
    assert 'not on the 0.01 s tick grid' in statuses(out, 'ERROR')[0].message
    g.command('adcs', 0, 'u0', 0.0)
    assert [held['adcs'] for _, _, held in plant.steps] == ['u0', 'first']


def test_4_2_a_rejected_command_is_reported_and_the_last_valid_value_is_held():
    g, plant = gate(inputs=(('adcs', 10 * MS),))
    g.start(0.0)
    g.command('adcs', 0, 'good', 0.0)
    out = g.command('adcs', 10 * MS, 'bad', 0.0)
    error = statuses(out, 'ERROR')[0]
    assert error.name == 'adcs' and error.t_ns == 10 * MS
    assert error.message == ('rejected /apcs/adcs stamped 0.010000 s: value [nan] is not '
                             'finite; keeping the last valid value')
    assert [held['adcs'] for _, _, held in plant.steps] == ['good', 'good']


def test_4_3_a_command_is_held_over_its_period_and_zero_before_the_first():
    g, plant = gate(inputs=(('acs', 100 * MS),),
                    output_periods={'truth': 10 * MS, 'clock': 10 * MS})
    g.start(0.0)
    assert plant.steps == [] and plant.held == {}       # before the first message: zero
    g.command('acs', 0, 'a0', 0.0)
    # held over [0, 100 ms): ten steps to the truth ticks, all with a0
    assert [(t, n) for t, n, _ in plant.steps] == [(k * 10 * MS, 10) for k in range(10)]
    assert {held['acs'] for _, _, held in plant.steps} == {'a0'}


def test_4_4_truth_and_clock_are_published_at_their_periods_after_integrating():
    g, plant = gate(inputs=(('acs', 100 * MS),),
                    output_periods={'beam': 10 * MS, 'clock': 20 * MS})
    out = g.start(0.0)
    assert out == [('beam', 0), ('clock', 0)]           # t = 0 before anything is integrated
    out = g.command('acs', 0, 'a0', 0.0)
    assert out[:3] == [('beam', 10 * MS), ('beam', 20 * MS), ('clock', 20 * MS)]
    assert plant.t_ns == 100 * MS


def test_4_2_the_plant_names_a_non_finite_value_before_one_beyond_the_limit():
    from apcs_dynamics.core import DynamicsCore
    core = DynamicsCore(Parameters({'plant_file': str(REPO / 'ros2_ws/config/plants/apparatus1.yaml'),
                                    'input_topics': ['acs/torque'], 'input_limits': [10.0]}))
    core.start(0.0)
    out = core.receive('acs/torque', wire.vector3_stamped(0, 'body', (20.0, math.nan, 0.0)),
                       0.0)
    assert 'value [20.0, nan, 0.0] is not finite' in statuses(out, 'ERROR')[0].message
    out = core.receive('acs/torque', wire.vector3_stamped(100 * MS, 'body', (20.0, 0, 0)), 0.0)
    assert 'exceeds the limit 10' in statuses(out, 'ERROR')[0].message


def test_4_5_in_lockstep_the_dynamics_listens_to_its_required_inputs_only():
    from apcs_dynamics.core import DynamicsCore
    plant = str(REPO / 'ros2_ws/config/plants/apparatus1.yaml')
    core = DynamicsCore(Parameters({'plant_file': plant, 'input_topics': ['acs/torque'],
                                    'input_periods': [0.1], 'input_limits': [1.0]}))
    assert set(core.inputs) == {'acs/torque'}
    realtime = DynamicsCore(Parameters({'plant_file': plant, 'mode': 'realtime',
                                        'input_topics': ['acs/torque'], 'input_periods': [0.1],
                                        'input_limits': [1.0]}))
    assert set(realtime.inputs) == {'acs/torque', 'adcs/torque', 'disturbance/torque'}


# -- section 5: missing, late and bad inputs ------------------------------------------------
def test_5_an_input_that_does_not_come_times_out_and_hold_goes_on_with_its_last_value():
    g, plant = gate(input_timeout=5.0, on_timeout='hold')      # acs 100 ms, adcs 10 ms
    g.start(0.0)
    g.command('acs', 0, 'a0', 0.0)
    g.command('adcs', 0, 'u0', 0.0)                     # now at 10 ms, waiting for adcs
    assert g.poll(1.0) == [] and plant.t_ns == 10 * MS  # the wait starts at the first poll
    assert g.poll(5.9) == []
    out = g.poll(6.01)                                  # 5 s after the first poll
    error, warn = statuses(out)
    assert error.level == 'ERROR' and error.message == (
        'no message on /apcs/adcs stamped 0.010000 s within 5 s (wall); hold')
    assert warn.level == 'WARN' and 'lost: holding its last valid value' in warn.message
    assert g.exit_code is None
    assert plant.t_ns == 100 * MS                       # held, not waited for, up to acs
    assert {held['adcs'] for _, _, held in plant.steps[1:]} == {'u0'}
    g.command('adcs', 100 * MS, 'back', 7.0)            # it publishes again: waited for again
    assert g.schedule.inputs['adcs'].lost is False
    g.command('acs', 100 * MS, 'a1', 7.0)
    assert plant.steps[-1][2] == {'acs': 'a1', 'adcs': 'back'}
    assert plant.t_ns == 110 * MS


def test_5_an_input_lost_that_never_comes_back_ends_the_run_incomplete_naming_it():
    g, plant = gate(inputs=(('adcs', 10 * MS),), end=50 * MS, input_timeout=1.0,
                    on_timeout='hold')
    g.start(0.0)
    g.command('adcs', 0, 'u0', 0.0)
    g.command('adcs', 10 * MS, 'u1', 0.0)               # then nothing: waits at 20 ms
    g.poll(1.0)
    out = g.poll(2.5)                                   # lost; held up to the end
    assert plant.t_ns == 50 * MS and g.exit_code == EXIT_INCOMPLETE
    assert g.status == statuses(out, 'ERROR')[-1].message
    assert g.status == ('end_time 0.050000 s reached, but the run is incomplete: /apcs/adcs '
                        'lost at 0.020000 s and never came back (its last valid value held) '
                        f'(final state sha256 cafe; status {EXIT_INCOMPLETE})')
    assert statuses(out, 'ERROR')[-1].name == 'finished'


def test_5_an_input_lost_that_comes_back_before_the_end_ends_the_run_with_status_0():
    g, plant = gate(end=120 * MS, input_timeout=5.0, on_timeout='hold')  # acs 100, adcs 10 ms
    g.start(0.0)
    g.command('acs', 0, 'a0', 0.0)
    g.command('adcs', 0, 'u0', 0.0)
    g.poll(1.0)
    g.poll(6.01)                                        # adcs lost at 10 ms, held to 100 ms
    assert g.schedule.inputs['adcs'].lost and plant.t_ns == 100 * MS
    g.command('adcs', 100 * MS, 'u1', 7.0)              # back
    g.command('acs', 100 * MS, 'a1', 7.0)
    out = g.command('adcs', 110 * MS, 'u2', 7.0)
    assert plant.t_ns == 120 * MS and g.exit_code == 0
    assert statuses(out, 'OK')[-1].name == 'finished'


def test_5_stop_ends_the_run_with_status_3_naming_the_input_and_stamp():
    g, plant = gate(inputs=(('adcs', 10 * MS),), input_timeout=1.0, on_timeout='stop')
    g.start(0.0)
    g.command('adcs', 0, 'u0', 0.0)
    g.poll(10.0)
    out = g.poll(11.5)
    assert g.exit_code == EXIT_STOPPED
    assert statuses(out, 'ERROR')[0].message.startswith(
        'no message on /apcs/adcs stamped 0.010000 s within 1 s')
    assert g.poll(20.0) == []                            # a stopped gate does nothing more


def test_5_the_first_tick_waits_startup_timeout_the_others_input_timeout():
    g, plant = gate(inputs=(('adcs', 10 * MS),), input_timeout=1.0, startup_timeout=30.0,
                    on_timeout='stop')
    g.start(0.0)
    g.poll(0.0)
    assert g.poll(29.0) == [] and g.exit_code is None
    g.poll(30.5)
    assert g.exit_code == EXIT_STOPPED


def test_5_the_deadline_says_when_a_timeout_is_due():
    g, _ = gate(inputs=(('adcs', 10 * MS),), input_timeout=2.0, startup_timeout=4.0)
    g.start(100.0)
    assert g.deadline() is None                          # the wait starts at the first poll
    g.poll(100.5)
    assert g.deadline() == pytest.approx(104.5)


# -- section 6: recording without loss --------------------------------------------------------
def test_6_t0_is_left_only_once_the_observers_subscribe():
    ready = {'now': False}
    g, plant = gate(inputs=(('adcs', 10 * MS),), observers=('recorder',),
                    observers_ready=lambda names: ready['now'])
    g.start(0.0)
    g.command('adcs', 0, 'u0', 0.0)
    assert plant.t_ns == 0
    ready['now'] = True
    g.poll(0.1)
    assert plant.t_ns == 10 * MS


def test_6_observers_that_never_subscribe_stop_the_run_after_the_startup_timeout():
    g, _ = gate(inputs=(('adcs', 10 * MS),), observers=('recorder',), startup_timeout=3.0,
                observers_ready=lambda names: False)
    g.start(0.0)
    out = g.poll(3.5)
    assert g.exit_code == EXIT_STOPPED
    assert "nodes ['recorder'] did not subscribe" in statuses(out, 'ERROR')[0].message


def test_6_the_startup_timeout_names_the_observers_missing_and_not_those_that_subscribe():
    g, _ = gate(inputs=(('adcs', 10 * MS),), observers=('recorder', 'logger'),
                startup_timeout=3.0, observers_ready=lambda names: names == ['recorder'])
    g.start(0.0)
    g.command('adcs', 0, 'u0', 0.0)
    out = g.poll(3.5)
    assert g.exit_code == EXIT_STOPPED
    assert statuses(out, 'ERROR')[0].message.startswith("nodes ['logger'] did not subscribe")


def test_6_an_input_late_at_t0_is_named_by_the_timeout_not_the_observers_that_subscribe():
    # the observers subscribe, the controller never answers t = 0 (started 70 s late)
    g, _ = gate(inputs=(('adcs', 10 * MS),), observers=('recorder',), startup_timeout=3.0,
                on_timeout='stop', observers_ready=lambda names: True)
    g.start(0.0)
    g.poll(0.0)
    out = g.poll(3.5)
    assert g.exit_code == EXIT_STOPPED
    errors = [d.message for d in statuses(out, 'ERROR')]
    assert errors == ['no message on /apcs/adcs stamped 0.000000 s within 3 s (wall); stop']


def test_6_the_run_never_leads_its_progress_topics_by_more_than_the_window():
    g, plant = gate(inputs=(), output_periods={'clock': 10 * MS},
                    progress_topics=('recorder/progress',), progress_window_ns=50 * MS)
    g.start(0.0)
    # a step that starts at most 50 ms ahead of the progress is integrated (nothing has
    # been processed yet: the progress is -1 ns)
    assert plant.t_ns == 50 * MS
    g.progress('recorder/progress', 0, 0.0)
    assert plant.t_ns == 60 * MS
    g.progress('recorder/progress', 30 * MS, 0.1)
    assert plant.t_ns == 90 * MS
    assert g.held_count == 2


def test_6_at_the_end_the_run_finishes_only_once_the_progress_topics_caught_up():
    g, plant = gate(inputs=(), end=40 * MS, output_periods={'clock': 10 * MS},
                    progress_topics=('recorder/progress',), progress_window_ns=500 * MS)
    g.start(0.0)
    g.progress('recorder/progress', 0, 0.0)
    assert plant.t_ns == 40 * MS and g.exit_code is None
    g.progress('recorder/progress', 30 * MS, 0.0)
    assert g.exit_code is None
    out = g.progress('recorder/progress', 40 * MS, 0.0)
    assert g.exit_code == 0 and statuses(out, 'OK')[0].name == 'finished'


def test_6_a_progress_topic_behind_for_the_timeout_is_reported_and_dropped_with_hold():
    g, plant = gate(inputs=(), end=200 * MS, output_periods={'clock': 10 * MS}, input_timeout=2.0,
                    progress_topics=('recorder/progress',), progress_window_ns=50 * MS)
    g.start(0.0)
    g.progress('recorder/progress', 0, 0.0)              # held at 50 ms from wall 0.0
    g.poll(1.0)
    out = g.poll(2.5)
    assert "['recorder/progress'] fell more than 0.05 s behind" in \
        statuses(out, 'ERROR')[0].message
    assert plant.t_ns == 200 * MS                        # no longer waited for
    # but the recording may miss messages: the run ends incomplete, naming it
    assert g.exit_code == EXIT_INCOMPLETE
    finished = [d for d in statuses(out, 'ERROR') if d.name == 'finished']
    assert len(finished) == 1 and g.status == finished[0].message
    assert g.status.startswith('end_time 0.200000 s reached, but the run is incomplete: '
                               '/apcs/recorder/progress fell behind and was dropped at '
                               '0.060000 s')


def test_6_with_stop_a_progress_topic_behind_for_the_timeout_stops_the_run():
    g, _ = gate(inputs=(), output_periods={'clock': 10 * MS}, input_timeout=2.0,
                on_timeout='stop', progress_topics=('recorder/progress',),
                progress_window_ns=50 * MS)
    g.start(0.0)
    g.progress('recorder/progress', 0, 0.0)
    g.poll(2.5)
    assert g.exit_code == EXIT_STOPPED


# -- section 7: real time ----------------------------------------------------------------------
def test_7_realtime_paces_against_the_wall_clock_at_the_factor():
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime', realtime_factor=2.0)
    g.start(100.0)
    g.poll(100.0255)                                     # 25.5 ms wall -> 51 ms simulated
    assert plant.t_ns == 51 * MS
    assert g.deadline() == pytest.approx(100.0 + 52e-3 / 2.0)


def test_7_realtime_leaves_t0_only_once_the_observers_subscribe_and_paces_from_then():
    ready = {'now': False}
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime', observers=('viewer',),
                    observers_ready=lambda names: ready['now'])
    g.start(100.0)
    g.poll(101.0)
    assert plant.t_ns == 0 and g.deadline() is None and g.exit_code is None
    ready['now'] = True
    g.poll(102.0)                                        # they listen: the pace starts here
    assert plant.t_ns == 0
    g.poll(102.05)
    assert plant.t_ns == 50 * MS


def test_7_realtime_at_the_end_waits_for_the_progress_topics_then_finishes():
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime', end=40 * MS,
                    progress_topics=('recorder/progress',), input_timeout=2.0)
    g.start(0.0)
    g.progress('recorder/progress', 20 * MS, 0.0)
    g.poll(0.1)                                          # 100 ms due: the end, 40 ms, reached
    assert plant.t_ns == 40 * MS and g.exit_code is None
    assert g.deadline() == pytest.approx(0.1 + 2.0)      # the wait is bounded
    g.poll(1.0)
    assert g.exit_code is None
    out = g.progress('recorder/progress', 40 * MS, 1.2)  # caught up: finished, complete
    assert g.exit_code == 0 and statuses(out, 'OK')[0].name == 'finished'


def test_7_realtime_a_progress_topic_behind_at_the_end_for_the_timeout_ends_it_incomplete():
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime', end=40 * MS,
                    progress_topics=('recorder/progress',), input_timeout=2.0)
    g.start(0.0)
    g.progress('recorder/progress', 20 * MS, 0.0)
    g.poll(0.1)
    g.poll(2.0)
    assert g.exit_code is None
    out = g.poll(2.2)
    assert g.exit_code == EXIT_INCOMPLETE
    assert 'recorder/progress' in statuses(out, 'ERROR')[0].message


def test_7_realtime_observers_that_never_subscribe_stop_the_run_after_the_startup_timeout():
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime', observers=('viewer',),
                    startup_timeout=3.0, observers_ready=lambda names: False)
    g.start(0.0)
    g.poll(2.9)
    assert g.exit_code is None and plant.t_ns == 0
    out = g.poll(3.1)
    assert g.exit_code == EXIT_STOPPED and plant.t_ns == 0
    assert "nodes ['viewer'] did not subscribe" in statuses(out, 'ERROR')[0].message


def test_7_realtime_applies_the_newest_valid_message_whatever_its_stamp():
    g, plant = gate(inputs=(('adcs', 10 * MS),), mode='realtime')
    g.start(0.0)
    g.command('adcs', 990 * MS, 'late', 0.0)
    g.poll(0.02)
    assert plant.steps[-1][2] == {'adcs': 'late'}
    out = g.command('adcs', 0, 'bad', 0.02)
    assert statuses(out, 'ERROR') and plant.held == {'adcs': 'late'}


# -- section 8: the end -----------------------------------------------------------------------
def test_8_the_run_ends_after_publishing_the_truth_of_end_time_with_status_0():
    g, plant = gate(inputs=(('adcs', 10 * MS),), end=20 * MS)
    g.start(0.0)
    g.command('adcs', 0, 'u', 0.0)
    out = g.command('adcs', 10 * MS, 'u', 1.0)
    assert plant.t_ns == 20 * MS and g.exit_code == 0
    assert ('truth', 20 * MS) in published(out)
    finished = statuses(out, 'OK')[-1]
    assert finished.name == 'finished' and finished.message.startswith(
        'end_time 0.020000 s reached') and 'final state sha256 cafe' in finished.message


def test_a_plant_that_cannot_go_on_stops_the_run_naming_why():
    g, plant = gate(inputs=(('boom', 10 * MS),))
    g.start(0.0)
    out = g.command('boom', 0, 'explode', 0.0)
    assert g.exit_code == EXIT_STOPPED
    assert statuses(out, 'ERROR')[0].message == 'the state became non-finite'


def test_the_configuration_is_checked_naming_the_value():
    with pytest.raises(ConfigurationError, match="on_timeout 'wait'"):
        gate(on_timeout='wait')
    with pytest.raises(ConfigurationError, match='input_timeout -1'):
        gate(input_timeout=-1)
    with pytest.raises(ConfigurationError, match='realtime_factor nan'):
        gate(realtime_factor=math.nan)
