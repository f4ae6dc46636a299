"""apcs_common.cliargs, the argument checks every command uses: what each accepts and refuses,
and that checking an output leaves nothing behind."""

from __future__ import annotations

import argparse
import math

import pytest

from apcs_common import cliargs


@pytest.mark.parametrize('check, good, bad', [
    (cliargs.finite_float, ['-1e300', '0', '2.5'], ['nan', 'inf', '-inf', '1e999', 'x', '']),
    (cliargs.positive_float, ['1e-300', '3'], ['0', '-0.0', '-1', 'nan']),
    (cliargs.nonnegative_float, ['0', '7'], ['-1e-300', 'inf']),
    (cliargs.float_in(0.0, 1.0, high_open=True), ['0', '0.999'], ['1', '-0.1', 'nan']),
    (cliargs.float_in(0.0, 1.0, low_open=True), ['1', '1e-9'], ['0', '1.1']),
    (cliargs.positive_int, ['1', '65536'], ['0', '-3', '2.5', 'one']),
    (cliargs.nonnegative_int, ['0'], ['-1']),
    (cliargs.int_in(1, 3), ['1', '3'], ['0', '4']),
    (cliargs.non_empty, ['a'], ['', '  ']),
    (cliargs.ros_namespace, ['/', '/apcs', '/a/b_2'], ['apcs', '/a b', '/a//b', '/a/', '/2a']),
])
def test_each_check_takes_what_it_names_and_refuses_the_rest(check, good, bad):
    for text in good:
        value = check(text)
        assert not isinstance(value, float) or math.isfinite(value)
    for text in bad:
        with pytest.raises(argparse.ArgumentTypeError):
            check(text)


def test_topic_names_are_absolute_and_none_is_empty():
    assert cliargs.topic_names('/clock,/apcs/truth/rate') == ['/clock', '/apcs/truth/rate']
    for text in (',', '/clock,', 'clock', '/a b', ''):
        with pytest.raises(argparse.ArgumentTypeError):
            cliargs.topic_names(text)


def test_an_existing_file_is_a_file_with_the_extension_asked_for(tmp_path):
    path = tmp_path / 'plant.yaml'
    path.write_text('x: 1\n')
    assert cliargs.existing_file('.yaml')(str(path)) == path
    for text, message in ((str(tmp_path), 'is a directory'), (str(tmp_path / 'no.yaml'),
                                                                'no such file'),
                          ('', 'expected a path')):
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            cliargs.existing_file()(text)
    with pytest.raises(argparse.ArgumentTypeError, match='ending in .json'):
        cliargs.existing_file('.json')(str(path))


def test_checking_outputs_leaves_nothing_behind_and_makes_no_folder(tmp_path):
    before = sorted(tmp_path.iterdir())
    assert cliargs.output_file('.png')(str(tmp_path / 'b.PNG')) == tmp_path / 'b.PNG'
    assert cliargs.output_file('.json', make_folders=True)(str(tmp_path / 'a/b/r.json'))
    assert cliargs.output_folder(str(tmp_path / 'new/out')) == tmp_path / 'new/out'
    assert cliargs.new_folder(str(tmp_path / 'bag')) == tmp_path / 'bag'
    assert sorted(tmp_path.iterdir()) == before


def test_an_output_needs_its_folder_a_folder_that_takes_a_file_and_the_right_extension(
        tmp_path):
    blocker = tmp_path / 'file.txt'
    blocker.write_text('x')
    cases = [(cliargs.output_file('.png'), str(tmp_path / 'no/b.png'), 'does not exist'),
             (cliargs.output_file('.png'), str(tmp_path), 'is a directory'),
             (cliargs.output_file('.png'), str(tmp_path / 'b.txt'), 'ending in .png'),
             (cliargs.output_file('.json', make_folders=True), str(blocker / 'r.json'),
              'not a folder'),
             (cliargs.output_folder, str(blocker), 'not a folder'),
             (cliargs.output_folder, '/proc/apcs-no-such/x', 'cannot write in /proc'),
             (cliargs.new_folder, str(tmp_path), 'exists')]
    for check, text, message in cases:
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            check(text)


def test_entry_point_turns_ctrl_c_into_one_line_and_status_130(capsys):
    @cliargs.entry_point('apcs-x')
    def main(argv=None):
        raise KeyboardInterrupt

    assert main([]) == cliargs.EXIT_INTERRUPTED == 130
    assert capsys.readouterr().err == 'apcs-x: interrupted\n'


def test_entry_point_lets_other_errors_through_when_no_interrupt_came():
    @cliargs.entry_point('apcs-x')
    def main(argv=None):
        raise ImportError('a real import error')

    with pytest.raises(ImportError, match='a real import error'):
        main([])
