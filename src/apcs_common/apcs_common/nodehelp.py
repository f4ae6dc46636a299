"""A node's ``--help``, without ROS: its usage and every parameter it declares (name, type,
unit, default, description, what it accepts), from the declarations the node makes when it runs.

A node executable describes itself with a :class:`NodeHelp`: its summary, its default name
and namespace, and ``declare(params, name, namespace)``: what the node itself calls at start
(its core's constructor) with a parameter source. The help calls it with a source that
records the declarations (``apcs_common.params.collect``), so there is one list of
parameters, the node's own: no second list to keep in step. The same text, as Markdown,
is the parameter reference of docs/NODES.md (``python -m apcs_common.ros.nodes``).
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

from .errors import ApcsError
from .params import Declared, collect
from .rosargs import configuration

WIDTH = 100
USAGE_ROS = ('[--ros-args [-r __node:=NAME] [-r __ns:=NAMESPACE] [-p NAME:=VALUE ...] '
             '[--params-file FILE ...]]')
CONVENTIONS = ('Every parameter is read-only: it is given at start (-p NAME:=VALUE, '
               '--params-file FILE) and a change at run time is refused. Where a double is '
               'expected an integer is accepted (also in a list: [0.1, 1, 0.01]). A value '
               'the node refuses stops it with exit status 2 and a one-line error, also on '
               '/rosout.')


class NodeHelp(NamedTuple):
    """What a node executable says about itself.

    Attributes:
        summary: one paragraph: what the node does.
        name: the node's name by default.
        namespace: its namespace by default.
        declare: ``declare(params, name, namespace)``: what the node calls at start to
            declare its parameters (its core's constructor); may raise ApcsError.
        notes: more paragraphs (e.g. parameters that depend on other parameters).
    """

    summary: str
    name: str
    namespace: str
    declare: Callable[[Any, str, str], Any]
    notes: str = ''

    def parameters(self, argv: Sequence[str] = ()) -> tuple[str, str, list[Declared],
                                                             str | None]:
        """(name, namespace, the declared parameters, the refusal of the given values or
        None) of the node as ``argv``'s ROS arguments configure it (a parameter whose
        declaration depends on another's value, e.g. the sensors', follows the value given)."""
        try:
            name, namespace, values = configuration(argv, self.name, self.namespace)
        except ApcsError as exc:
            name, namespace, values, problem = self.name, self.namespace, {}, str(exc)
        else:
            problem = None
        declared, refused = collect(lambda params: self.declare(params, name, namespace),
                                    values)
        return name, namespace, declared, problem or (refused if values else None)


def default_text(value: Any) -> str:
    """A default as it is given on the command line (``-p NAME:=VALUE``)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(default_text(v) for v in value) + ']'
    return repr(value)


def text(prog: str, node: NodeHelp, argv: Sequence[str] = ()) -> str:
    """The ``--help`` of the executable ``prog``."""
    name, namespace, declared, refused = node.parameters(argv)
    out = [f'usage: {prog} [-h] {USAGE_ROS}', '']
    out += textwrap.wrap(node.summary, WIDTH)
    out += ['', *textwrap.wrap(f"Node '{name}' in namespace '{namespace}' (-r __node:=NAME, "
                               '-r __ns:=NAMESPACE to change them).', WIDTH)]
    if node.notes:
        out += ['', *textwrap.wrap(node.notes, WIDTH)]
    out += ['', *textwrap.wrap(CONVENTIONS, WIDTH), '']
    if declared:
        out.append('parameters (name  type  [unit]  default):')
        for item in declared:
            unit = f'  [{item.unit}]' if item.unit else ''
            out.append(f'  {item.name}  {item.type}{unit}  {default_text(item.default)}')
            out += textwrap.wrap(item.description, WIDTH, initial_indent=' ' * 6,
                                 subsequent_indent=' ' * 6)
            if item.expected:
                out += textwrap.wrap(f'accepts: {item.expected}', WIDTH,
                                     initial_indent=' ' * 6, subsequent_indent=' ' * 8)
    else:
        out.append('parameters: none')
    if refused:
        out += ['', *textwrap.wrap(f'note: with the values given the node would not start: '
                                   f'{refused}', WIDTH)]
    return '\n'.join(out) + '\n'


def markdown(prog: str, node: NodeHelp) -> str:
    """The parameter table of ``prog`` (its defaults) for docs/NODES.md."""
    name, namespace, declared, _ = node.parameters(())
    out = [f'### {prog}', '', f"Node `{name}`, namespace `{namespace}`. {node.summary}", '']
    if node.notes:
        out += [node.notes, '']
    if not declared:
        return '\n'.join([*out, 'No parameters.', ''])
    out += ['| parameter | type | unit | default | description | accepts |',
            '|---|---|---|---|---|---|']
    for item in declared:
        cells = [f'`{item.name}`', item.type, item.unit, f'`{default_text(item.default)}`',
                 item.description, item.expected]
        out.append('| ' + ' | '.join(cell.replace('|', '\\|') for cell in cells) + ' |')
    return '\n'.join([*out, ''])
