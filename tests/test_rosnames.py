"""apcs_common.rosnames against rclpy's own validators (rmw's rules), on generated names."""

from __future__ import annotations

import random

import pytest

from apcs_common import rosnames

ALPHABET = 'ab_Z09/ ~{}-.'
SPECIAL = ['', '/', '//', '/a', 'a', '/a/', '/1a', '/a1', '/_a', '/a b', 'a b', '/a//b',
           '/a/~', '~', '~/a', '/{a}', '_', '1', 'a' * 300, '/' + 'a' * 243, '/' + 'a' * 244,
           '/' + 'a' * 245, '/' + 'a' * 246, '/' + 'a' * 247, 'n' * 255, 'n' * 256]


def names(count: int = 3000, seed: int = 1) -> list[str]:
    rng = random.Random(seed)
    out = list(SPECIAL)
    for _ in range(count):
        out.append(''.join(rng.choice(ALPHABET) for _ in range(rng.randint(0, 8))))
    return out


def valid(function, name: str) -> bool:
    try:
        function(name)
    except Exception as exc:                 # rclpy's Invalid*Exception classes
        assert type(exc).__name__.startswith('Invalid'), exc
        return False
    return True


@pytest.mark.parametrize('ours, theirs', [
    ('node_name_problem', 'rclpy.validate_node_name:validate_node_name'),
    ('namespace_problem', 'rclpy.validate_namespace:validate_namespace'),
    ('full_topic_problem', 'rclpy.validate_full_topic_name:validate_full_topic_name'),
])
def test_a_name_is_valid_here_exactly_when_rclpy_says_so(ours, theirs):
    import importlib
    module, _, function = theirs.partition(':')
    reference = getattr(importlib.import_module(module), function)
    rule = getattr(rosnames, ours)
    differ = [name for name in names() if (rule(name) is None) != valid(reference, name)]
    assert differ == []


def test_a_relative_or_private_topic_is_expanded_in_the_namespace_and_node():
    assert rosnames.expand_topic('acs/torque', '/apcs', 'acs') == '/apcs/acs/torque'
    assert rosnames.expand_topic('~/out', '/apcs', 'acs') == '/apcs/acs/out'
    assert rosnames.expand_topic('/clock', '/apcs', 'acs') == '/clock'
    assert rosnames.expand_topic('x', '/', 'acs') == '/x'
    assert rosnames.topic_problem('bad name', '/apcs', 'acs') is not None
    assert rosnames.topic_problem('acs/torque', '/apcs', 'acs') is None


PARAMETER_ALPHABET = 'a_Z0/.'            # ':' (another node's rule) and the rest: see below


def rcl_reads_parameter(name: str) -> bool:
    """Whether rcl parses ``-p NAME:=1`` (how apcs hands a node its parameters)."""
    import rclpy
    context = rclpy.Context()
    try:
        rclpy.init(args=['x', '--ros-args', '-p', f'{name}:=1'], context=context)
    except RuntimeError:                 # rclpy's RCLError: 'Couldn't parse parameter override'
        return False
    rclpy.shutdown(context=context)
    return True


def test_a_parameter_name_is_valid_here_exactly_when_rcl_reads_it():
    from apcs_common.environment import ensure_dds_environment
    ensure_dds_environment()             # rclpy.init only parses: no node, no participant
    rng = random.Random(2)
    candidates = ['qos_overrides./chatter.publisher.depth', 'truth.modes_period', 'a/b', '/a',
                  'gains.0.kp', '0a', 'a..b', '.a', 'a.', '__a', 'a___b', 'a__b', '', '/.']
    candidates += [''.join(rng.choice(PARAMETER_ALPHABET) for _ in range(rng.randint(1, 7)))
                   for _ in range(1500)]
    differ = [name for name in candidates if name and (
        rosnames.parameter_name_problem(name) is None) != rcl_reads_parameter(name)]
    assert differ == []
    assert rosnames.parameter_name_problem('qos_overrides./chatter.publisher.depth') is None
    # refused although rcl reads them: 'node:name' is a rule for another node, and rcl reads
    # 'a:=b' as the name 'a'; the others rcl refuses too
    for name in ('', 'acs:period', 'a:=b', 'a b', 'a\tb', 'a-b', 'ä', 'a\n'):
        assert rosnames.parameter_name_problem(name) is not None, name
