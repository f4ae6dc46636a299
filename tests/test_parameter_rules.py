"""Every node parameter states its rule where it is declared (``source.get(..., rule=)``,
``apcs_common.params.Rule``), and the rule holds: each declared parameter refuses a value just
outside it and accepts one just inside, through the core that declares it (the same check on
every transport). The references are independent of the rules' code: bounds written out here,
neighbours of a bound from ``math.nextafter``, and the values the cores' own records accept.
"""

from __future__ import annotations

import math

import pytest

from apcs_acs.core import AcsCore
from apcs_adcs.core import AdcsCore, MirrorPdCore
from apcs_bringup.scenario import ScenarioCore
from apcs_common.errors import ApcsError, ConfigurationError, ParameterError
from apcs_common.lockstep import MAX_TIME_S, seconds_to_ns
from apcs_common.nodehelp import text as help_text
from apcs_common.params import (Parameters, Rule, check_unknown, choice, collect, integer,
                                number, numbers, string, strings)
from apcs_dynamics.core import DynamicsCore
from apcs_sensors.core import SensorsCore
from launching import REPO

PLANT = str(REPO / 'ros2_ws/config/plants/ets6.yaml')
SCENARIO = str(REPO / 'ros2_ws/config/scenarios/ets6_disturbance.yaml')
REQUIRED = {DynamicsCore: {'plant_file': PLANT}, ScenarioCore: {'scenario_file': SCENARIO}}
CORES = (DynamicsCore, SensorsCore, AcsCore, AdcsCore, MirrorPdCore, ScenarioCore)
UP, DOWN = math.inf, -math.inf


def build(core, **values):
    return core(Parameters({**REQUIRED.get(core, {}), **values}), name=core.NAME)


def declared(core):
    items, refused = collect(lambda params: core(params, name=core.NAME),
                             REQUIRED.get(core, {}))
    assert refused is None
    return items


# -- the rule itself ---------------------------------------------------------------------------

def test_a_number_rule_refuses_its_bounds_and_beyond_and_takes_integers_as_floats():
    rule = number(above=0, maximum=10)
    assert rule.check('x', 1) == 1.0 and type(rule.check('x', 1)) is float
    assert rule.check('x', math.nextafter(0, UP)) > 0
    assert rule.check('x', 10) == 10.0
    for bad in (0, -1, math.nextafter(10, UP), math.nan, math.inf, True, '1', [1], None):
        with pytest.raises(ParameterError, match=r'^x = .*: expected a finite number > 0 and '
                           r'<= 10 \[s\]$'):
            rule.check('x', bad, 's')


def test_a_rule_may_accept_a_value_outside_its_range_that_has_a_meaning():
    rule = number(minimum=0, also={-1: 'never'})
    assert rule.check('t', -1) == -1.0 and rule.check('t', 0) == 0.0
    with pytest.raises(ParameterError, match=r'expected a finite number >= 0, or -1 \(never\)'):
        rule.check('t', -0.5)


def test_list_rules_check_length_each_item_and_repeats():
    rule = numbers(length=3, minimum=0)
    assert rule.check('kp', (1, 2.5, 0)) == [1.0, 2.5, 0.0]
    for bad in ([1, 2], [1, 2, -1e-300], [1, 2, math.nan], [1, 2, '3'], 5, 'abc', [True, 1, 1]):
        with pytest.raises(ParameterError, match='kp = .*: expected a list of 3 finite numbers, '
                           'each >= 0'):
            rule.check('kp', bad)
    topics = strings(choices=('a', 'b'), unique=True)
    assert topics.check('t', ['b', 'a']) == ['b', 'a'] and topics.check('t', []) == []
    for bad in (['a', 'a'], ['c'], 'a', [1], ['a', None]):
        with pytest.raises(ParameterError, match="expected a list of strings, each one of 'a', "
                           "'b', none twice"):
            topics.check('t', bad)


def test_string_choice_and_integer_rules():
    assert choice(('zoh', 'rk4')).check('i', 'rk4') == 'rk4'
    with pytest.raises(ParameterError, match="i = 'euler': expected one of 'zoh', 'rk4'$"):
        choice(('zoh', 'rk4')).check('i', 'euler')
    assert string(nonempty=True).check('s', 'x') == 'x'
    for bad in ('', 5, None):
        with pytest.raises(ParameterError, match='expected a non-empty string'):
            string(nonempty=True).check('s', bad)
    assert integer(minimum=0).check('seed', 0) == 0
    for bad in (-1, 1.0, True):
        with pytest.raises(ParameterError, match='expected an integer >= 0'):
            integer(minimum=0).check('seed', bad)


def test_an_unknown_name_is_refused_with_the_closest_declared_one():
    with pytest.raises(ParameterError, match="dynamics: unknown parameter 'stepp'; did you mean "
                       "'step'\\?"):
        check_unknown('dynamics', ['stepp'], ['step', 'end_time'])
    with pytest.raises(ParameterError, match="did you mean 'end_time'"):
        check_unknown('dynamics', ['end'], ['step', 'end_time'])
    check_unknown('dynamics', [], ['step'])


def test_times_beyond_the_last_stamp_are_refused_by_the_one_conversion():
    assert seconds_to_ns(MAX_TIME_S) == MAX_TIME_S * 1_000_000_000
    with pytest.raises(ConfigurationError, match='end_time = 2147483648'):
        seconds_to_ns(MAX_TIME_S + 1, 'end_time')


# -- every declared rule, through its core -----------------------------------------------------

def _outside_inside(rule: Rule):
    """(values just outside the rule, values just inside) of a number or list rule."""
    outside, inside = [math.nan] if rule.finite else [], []
    if rule.finite:
        outside.append(math.inf)
    for bound, step_out, step_in in ((rule.above, DOWN, UP), (rule.below, UP, DOWN)):
        if bound is not None:
            outside.append(float(bound))
            inside.append(math.nextafter(bound, step_in))
            if outside[-1] != math.nextafter(bound, step_out):
                outside.append(math.nextafter(bound, step_out))
    for bound, step_out in ((rule.minimum, DOWN), (rule.maximum, UP)):
        if bound is not None:
            outside.append(math.nextafter(bound, step_out))
            inside.append(float(bound))
    outside.append('text')
    return outside, inside


RULED = [(core, item) for core in CORES for item in declared(core)
         if item.rule is not None and item.rule.kind in ('number', 'numbers')]


@pytest.mark.parametrize('core, item', RULED,
                         ids=[f'{core.NAME}.{item.name}' for core, item in RULED])
def test_each_numeric_rule_refuses_just_outside_through_its_core_and_takes_just_inside(
        core, item):
    outside, inside = _outside_inside(item.rule)
    for value in outside:
        given = [value] * 3 if item.rule.kind == 'numbers' else value
        with pytest.raises(ParameterError) as error:
            build(core, **{item.name: given})
        message = str(error.value)
        assert f'{item.name} = ' in message and item.rule.expected in message, message
    for value in inside:
        given = [value] * 3 if item.rule.kind == 'numbers' else value
        assert item.check(given) == given


CHOICES = [(core, item) for core in CORES for item in declared(core)
           if item.rule is not None and item.rule.kind in ('string', 'strings')]


@pytest.mark.parametrize('core, item', CHOICES,
                         ids=[f'{core.NAME}.{item.name}' for core, item in CHOICES])
def test_each_text_rule_refuses_a_number_and_a_value_outside_its_choices(core, item):
    rule = item.rule
    bad = [5, None] + (['not-a-choice'] if rule.choices else [])
    for value in bad:
        given = [value] if rule.kind == 'strings' else value
        with pytest.raises(ParameterError, match=f'{item.name} = .*: expected'):
            build(core, **{item.name: given})
    if rule.choices:
        given = [rule.choices[-1]] if rule.kind == 'strings' else rule.choices[-1]
        assert item.check(given) == given


# the parameters whose rule a validated record checks (checked_by): a value just outside, the
# text the error holds, and a value just inside that the core builds with
RECORDED = {
    AcsCore: {
        'period': (0.0, 'period', 1e-3),
        'kp': ([-1e-12, 1, 1], 'kp.x', [0, 0, 0]),
        'kd': ([1, math.nan, 1], 'kd.y', [0, 0, 0]),
        'ki': ([1, 1], 'ki', [0, 0, 0]),
        'torque_limit': ([0.2, 0.2, 0], 'torque_limit.z', [1e-12] * 3),
        'rolloff_frequency': ([0, 0.25, 0.25], 'rolloff_frequency.x', [0.25] * 3),
        'rolloff_damping': ([0, 0.7, 0.7], 'rolloff_damping.x', [1e-9] * 3),
        'notch_frequency': ([-1e-9, 0, 0], 'notch_frequency.x', [0.1, 0, 0]),
        'notch_zeta_zero': ([0.6, 0, 0], 'notch_zeta_zero.x', [0.5, 0, 0]),
        'notch_zeta_pole': ([0, 0.5, 0.5], 'notch_zeta_pole.x', [1e-9, 0.5, 0.5]),
        'max_hold': (-1e-9, 'max_hold', 0.0),
    },
    AdcsCore: {
        'period': (0.0, 'period', 0.001),
        'drive_ratio': ([1, 2, 2, 4], 'drive_ratio', [1, 0, 0, 1]),
        'kp': ([-1e-12, 0.1], 'kp', [0, 0]),
        'ki': ([0.1, -1e-12], 'ki', [0, 0]),
        'kd': ([0.1], 'kd', [0, 0]),
        'setpoint_weight': ([1 + 1e-9, 0.5], 'setpoint_weight', [1, 0]),
        'rate_filter_frequency': ([0, 60], 'rate_filter_frequency', [1e-6, 60]),
        'rolloff_frequency': ([-1, 7], 'rolloff_frequency', [0, 7]),
        'rolloff_damping': ([0, 0.6], 'rolloff_damping', [1e-9, 0.6]),
        'torque_limit': ([0, 0.05], 'torque_limit', [1e-9, 0.05]),
        'max_hold': (-1e-9, 'max_hold', 0.0),
    },
    MirrorPdCore: {
        'period': (-0.01, 'period', 0.001),
        'joint': ('', 'joint', 'm'),
        'drive_ratio': (0.0, 'drive_ratio', -1e-9),
        'kp': (-1e-12, 'kp', 0.0),
        'kd': (math.inf, 'kd', 0.0),
        'rate_filter_frequency': (0.0, 'rate_filter_frequency', 1e-6),
        'torque_limit': (0.0, 'torque_limit', 1e-9),
    },
    SensorsCore: {
        'sensors': (['rf', 'rf'], 'sensors', ['rf']),
        'rf.period': (0.0, 'rf.period', 0.01),
        'rf.latency': (-1e-9, 'rf.latency', 0.0),
        'rf.noise': (-1e-12, 'rf.noise', 0.0),
        'rf.bias': (math.nan, 'rf.bias', [-1, 1]),
        'rf.scale_factor': (-1.0, 'rf.scale_factor', -1 + 1e-9),
        'rf.quantization': (-1e-12, 'rf.quantization', 0.0),
        'rf.range': (0.0, 'rf.range', math.inf),
        'rf.seed': (-1, 'rf.seed', 0),
        'rf.stuck_at': (-0.5, 'rf.stuck_at', 0.0),
        'rf.dropout': ([1, 1], 'rf.dropout', [1, math.inf]),
        'rf.bias_step_time': (MAX_TIME_S + 1, 'rf.bias_step_time', MAX_TIME_S),
        'rf.bias_step': ([1, 2, 3], 'rf.bias_step', [1, 2]),
    },
}


def _recorded():
    for core, table in RECORDED.items():
        for item in declared(core):
            if item.name in table:
                yield core, item


@pytest.mark.parametrize('core, item', list(_recorded()),
                         ids=[f'{c.NAME}.{i.name}' for c, i in _recorded()])
def test_each_rule_a_record_checks_refuses_just_outside_and_takes_just_inside(core, item):
    outside, named, inside = RECORDED[core][item.name]
    with pytest.raises(ApcsError) as error:
        build(core, **{item.name: outside})
    assert named in str(error.value)
    build(core, **{item.name: inside})


def test_every_core_parameter_states_its_rule_and_the_tables_cover_the_recorded_ones():
    for core in CORES:
        for item in declared(core):
            assert item.rule is not None and item.expected, f'{core.NAME}.{item.name}'
            if item.rule.kind == '' and not item.name.startswith(('earth.', 'gyro.', 'apm.')):
                assert item.name in RECORDED[core], f'{core.NAME}.{item.name}: no test'


def test_help_shows_what_each_parameter_accepts():
    from apcs_common.ros.core_node import node_help
    from apcs_dynamics.ros.node import DynamicsNode
    out = help_text('apcs-dynamics', node_help(DynamicsNode))
    assert 'accepts: a finite number > 0' in out
    assert "accepts: one of 'hold', 'stop'" in out


# what the dynamics' and the scenario's parameters accept, written out (docs/NODES.md)
DYNAMICS_RULES = {
    'step': 'a finite number > 0',
    'integrator': "one of 'zoh', 'rk4'",
    'mode': "one of 'lockstep', 'realtime'",
    'realtime_factor': 'a finite number > 0',
    'end_time': 'a finite number <= 2147483647 (< 0: never)',
    'input_topics': "a list of strings, each one of 'acs/torque', 'adcs/torque', "
                    "'disturbance/torque', none twice",
    'input_periods': 'a list of finite numbers, each > 0',
    'input_limits': 'a list of finite numbers, each > 0',
    'input_timeout': 'a finite number > 0',
    'startup_timeout': 'a finite number > 0',
    'on_timeout': "one of 'hold', 'stop'",
    'wait_for_nodes': 'a list of strings, none empty, none twice',
    'progress_topics': 'a list of strings, none empty, none twice',
    'progress_window': 'a finite number >= 0',
    'truth.beam_period': 'a finite number > 0',
    'clock_period': 'a finite number > 0',
}


def test_the_dynamics_parameters_accept_what_the_reference_says():
    rules = {item.name: item.expected for item in declared(DynamicsCore)}
    assert {name: rules.get(name) for name in DYNAMICS_RULES} == DYNAMICS_RULES
    scenario = {item.name: item.expected for item in declared(ScenarioCore)}
    assert scenario['tick_topic'] == 'a non-empty string'


def test_a_huge_realtime_factor_paces_to_the_end_without_overflowing_the_clock():
    # 1e300 simulated seconds per wall second: the time due is past the last stamp at once
    core = build(DynamicsCore, mode='realtime', realtime_factor=1e300, end_time=0.05,
                 input_topics=[])
    core.start(0.0)
    for now in (0.01, 0.02, 0.03):
        core.poll(now)
    assert (core.t_ns, core.exit_code) == (50_000_000, 0)
