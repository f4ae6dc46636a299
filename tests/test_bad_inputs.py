"""The bad-input corpus (tests/badinput.py, tests/corpus/): every case ends in a clear error,
one line on standard error naming what is wrong, with a non-zero status; never a traceback, a
hang or a silent acceptance. The cases of one speed run together, two at a time, once per
session; each case is then one test."""

import pytest
from badinput import load_corpus, run_all

CASES = load_corpus()


def test_the_corpus_holds_at_least_300_cases_over_every_kind_of_input():
    kinds = {c.id.split('/')[0] for c in CASES}
    assert len(CASES) >= 300, len(CASES)
    assert {'plant', 'system', 'scenario', 'params', 'cli', 'bag', 'fe'} <= kinds, kinds


@pytest.fixture(scope='session')
def outcomes(request, tmp_path_factory):
    """id -> Outcome of every selected case, run on first use, two at a time."""
    selected = [item.callspec.params['case'] for item in request.session.items
                if getattr(item, 'originalname', '') == 'test_a_bad_input_ends_in_one_clear_error']
    return run_all(selected, tmp_path_factory.mktemp('corpus'))


@pytest.mark.parametrize('case', [pytest.param(c, id=c.id, marks=[pytest.mark.slow] if c.slow
                                               else []) for c in CASES])
def test_a_bad_input_ends_in_one_clear_error(case, outcomes):
    outcome = outcomes[case.id]
    assert outcome.kind == 'error', outcome.describe()
