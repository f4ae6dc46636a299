"""ROS 2 name rules (rmw's ``rmw_validate_node_name``, ``rmw_validate_namespace``,
``rmw_validate_full_topic_name``; rcl's parameter names after ``-p``), in pure Python: a system
file's names are checked before anything starts, without loading rclpy.
``tests/test_rosnames.py`` compares these rules with rclpy's own validators (and parameter
names with what ``rclpy.init`` parses).

Each function returns None for a valid name, else why it is not one (a phrase that follows
the name in a message: ``f'namespace {ns!r} {reason}'``).
"""

from __future__ import annotations

import re

TOPIC_MAX_LENGTH = 255 - 8        # RMW_TOPIC_MAX_NAME_LENGTH (room for DDS's 'rt/' prefixes)
NAMESPACE_MAX_LENGTH = TOPIC_MAX_LENGTH - 2      # RMW_NAMESPACE_MAX_LENGTH
NODE_NAME_MAX_LENGTH = 255        # RMW_NODE_NAME_MAX_NAME_LENGTH

# the name of the hidden node that ends a part of a system (apcs_bringup.launch.watch_name):
# a launch lists one per node run elsewhere, as it cannot know how they are parted, so the
# dynamics counts these as the run's when they show but does not wait for them (ros.foreign)
WATCHER_PREFIX = '_apcs_end_of_'

_WORD = re.compile(r'[A-Za-z0-9_]*\Z')
_PATH = re.compile(r'[A-Za-z0-9_/]*\Z')


def node_name_problem(name: object) -> str | None:
    if not isinstance(name, str):
        return f'is a {type(name).__name__}, expected a text'
    if not name:
        return 'is empty'
    if not _WORD.match(name):
        return "has characters other than letters, digits and '_'"
    if name[0].isdigit():
        return 'starts with a digit'
    if len(name) > NODE_NAME_MAX_LENGTH:
        return f'is longer than {NODE_NAME_MAX_LENGTH} characters'
    return None


def _path_problem(name: object) -> str | None:
    if not isinstance(name, str):
        return f'is a {type(name).__name__}, expected a text'
    if not name.startswith('/'):
        return "is not absolute (it must start with '/')"
    if not _PATH.match(name):
        return "has characters other than letters, digits, '_' and '/'"
    if '//' in name:
        return "has a repeated '/'"
    if any(token[:1].isdigit() for token in name.split('/')):
        return 'has a part that starts with a digit'
    return None


def namespace_problem(namespace: object) -> str | None:
    problem = _path_problem(namespace)
    if problem is not None:
        return problem
    if len(namespace) > 1 and namespace.endswith('/'):
        return "ends with '/'"
    if len(namespace) > NAMESPACE_MAX_LENGTH:
        return f'is longer than {NAMESPACE_MAX_LENGTH} characters'
    return None


def full_topic_problem(topic: object) -> str | None:
    problem = _path_problem(topic)
    if problem is not None:
        return problem
    if topic.endswith('/'):
        return "ends with '/'"
    if len(topic) > TOPIC_MAX_LENGTH:
        return f'is longer than {TOPIC_MAX_LENGTH} characters'
    return None


def expand_topic(topic: str, namespace: str, node: str) -> str:
    """A topic name as rcl expands it for a node: ``~`` the node's full name, a relative
    name in the namespace (substitutions in braces are left as they are: invalid)."""
    namespace = namespace.rstrip('/')
    if topic == '~' or topic.startswith('~/'):
        return f'{namespace}/{node}{topic[1:]}'
    if topic.startswith('/'):
        return topic
    return f'{namespace}/{topic}'


def topic_problem(topic: object, namespace: str, node: str) -> str | None:
    """Why a topic name (relative, ``~``, or absolute) is not valid for the node in the
    namespace, or None."""
    if not isinstance(topic, str):
        return f'is a {type(topic).__name__}, expected a text'
    if not topic:
        return 'is empty'
    return full_topic_problem(expand_topic(topic, namespace, node))


# a parameter name as rcl reads it after -p (``_rcl_parse_param_name``): parts joined by '.',
# a part made of tokens (letters, digits and '_', not starting with a digit or '__', no '___')
# and '/' (``qos_overrides./chatter.publisher.depth``). apcs hands every parameter of a system
# file and every --set to its node as ``-p NAME:=VALUE``, so this is the rule for all of them.
# Stricter than rcl in one way: 'node:name' (rcl: the rule of another node) is refused.
def parameter_name_problem(name: object) -> str | None:
    if not isinstance(name, str):
        return f'is a {type(name).__name__}, expected a text'
    if not name:
        return 'is empty'
    for part in name.split('.'):
        if not part:
            return "has an empty part (between '.')"
        for token in re.split('/+', part):
            if not token:
                continue
            if not _WORD.match(token):
                return "has characters other than letters, digits, '_', '/' and '.'"
            if token[0].isdigit():
                return 'has a part that starts with a digit'
            if token.startswith('__') or '___' in token:     # rcl's lexer: '__ns', '__node'...
                return "has a part that starts with '__' or holds '___' (rcl reserves them)"
    return None
