"""The one reader of ROS 2 parameter files and the parameter source of the cores
(apcs_common.params), against what rcl does with the same files: sections by node name,
nested keys joined by dots, files then inline values then overrides."""

from __future__ import annotations

import pytest

from apcs_common.errors import ParameterError
from apcs_common.params import Parameters, resolve, ros_parameters, section_applies


def write(tmp_path, text, name='params.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_sections_that_name_the_node_apply_in_file_order(tmp_path):
    path = write(tmp_path, '/**:\n  ros__parameters: {a: 1, b: 1}\n'
                 'acs:\n  ros__parameters: {b: 2}\n'
                 '/apcs/acs:\n  ros__parameters: {c: 3}\n'
                 'adcs:\n  ros__parameters: {a: 99}\n')
    assert ros_parameters(path, 'acs', '/apcs') == {'a': 1, 'b': 2, 'c': 3}
    assert ros_parameters(path, 'acs', '/other') == {'a': 1, 'b': 2}
    assert ros_parameters(path, 'acs') == {'a': 1, 'b': 2, 'c': 3}   # namespace unknown: any


def test_nested_parameters_are_named_with_dots_as_ros_names_them(tmp_path):
    path = write(tmp_path, '/**:\n  ros__parameters:\n    truth:\n      modes_period: 0.02\n'
                 '    rf: {noise: 0.0, dropout: [1.0, 2.0]}\n')
    assert ros_parameters(path, 'x') == {'truth.modes_period': 0.02, 'rf.noise': 0.0,
                                         'rf.dropout': [1.0, 2.0]}


def test_a_bad_file_is_refused_naming_it(tmp_path):
    with pytest.raises(ParameterError, match='no such parameter file'):
        ros_parameters(tmp_path / 'none.yaml', 'acs')
    with pytest.raises(ParameterError, match='is a directory'):
        ros_parameters(tmp_path, 'acs')
    with pytest.raises(ParameterError, match='not valid YAML'):
        ros_parameters(write(tmp_path, 'a: [1, 2\n'), 'acs')
    with pytest.raises(ParameterError, match='expected a "ros__parameters" mapping'):
        ros_parameters(write(tmp_path, '/**:\n  kp: 1\n'), 'acs')
    with pytest.raises(ParameterError, match="no '/\\*\\*' or 'acs' section"):
        ros_parameters(write(tmp_path, 'adcs:\n  ros__parameters: {a: 1}\n'), 'acs',
                       required=True)


def test_values_resolve_as_rcl_does_files_then_inline_then_overrides_as_yaml(tmp_path):
    first = write(tmp_path, '/**:\n  ros__parameters: {a: 1, b: 1, c: 1}\n', 'one.yaml')
    second = write(tmp_path, 'acs:\n  ros__parameters: {b: 2}\n', 'two.yaml')
    values = resolve('acs', '/apcs', [first, second], {'c': 3}, {'a': '[0.1, 0.2]'})
    assert values == {'a': [0.1, 0.2], 'b': 2, 'c': 3}


def test_section_names_follow_rcl_for_the_forms_apcs_uses():
    assert section_applies('/**', 'acs', '/apcs')
    assert section_applies('/**/acs', 'acs', '/apcs')
    assert section_applies('/apcs/acs', 'acs', '/apcs')
    assert section_applies('apcs/acs', 'acs', '/apcs')
    assert not section_applies('/apcs/adcs', 'acs', '/apcs')
    assert not section_applies('/other/acs', 'acs', '/apcs')


def test_a_source_returns_given_values_or_defaults_and_names_an_unknown_one():
    params = Parameters({'step': 0.002, 'stepp': 1, 'use_sim_time': True}, where='node x')
    assert params.get('step', 0.001, 'integration step', 's') == 0.002
    assert params.get('mode', 'lockstep') == 'lockstep'
    assert params.unknown() == ['stepp']
    with pytest.raises(ParameterError, match="node x: unknown parameter 'stepp'; did you mean "
                                             "'step'\\?"):
        params.check_unknown()


def test_command_line_values_read_numbers_as_rcl_does():
    from apcs_common.params import command_line_value
    assert command_line_value('1e-1') == 0.1            # PyYAML alone: the string '1e-1'
    assert command_line_value('10') == 10 and command_line_value('0.5') == 0.5
    assert command_line_value('[1e-1, 2]') == [0.1, 2]
    assert command_line_value('zoh') == 'zoh' and command_line_value('true') is True
