"""Foreign participants: what, in a run's ROS domain, is not one of the run's own nodes.

A run leases its domain id on its host (``apcs_common.lease``), but a lease cannot see a
participant of another host, a tool started by hand in that domain (``ros2 topic echo``, a
``ros2`` daemon, a plain rclpy node), or one that joined after the lease was taken. So the
dynamics looks at the ROS graph once every input of t = 0 is in, before it leaves t = 0
(``lockstep.DynamicsGate``, parameter ``run_nodes`` set by apcs-launch), and stops the run with
exit status 2 if the graph holds

- a node that is not one of the run's (``run_nodes``: full names, the run's parts on other
  hosts included), or a second node of one of the run's names (another run of the same
  system in this domain);
- a DDS participant without any ROS node (an endpoint of it, e.g. its ``ros_discovery_info``
  writer, and none of a node), once ``NAMELESS_GRACE_S`` has passed since it was first seen:
  a participant's node names arrive shortly after its endpoints, so a participant of the run
  that has just started is not taken for a foreign one.

The domain is clear only once it holds every node of ``run_nodes`` too (but the parts'
watchers, ``WATCHER_PREFIX``): a node from which nothing the dynamics needs at t = 0 comes
(one that only observes the truth, as a sensor whose output no controller reads) may still
be starting when the inputs of t = 0 are in, and a run that left t = 0 without it would have
the recorder give up its streams. The nodes not seen
yet are ``ForeignWatch.absent`` (``Admission.absent``); the gate stops the run, naming them,
once its start-up timeout has passed (``lockstep.DynamicsGate``).

A participant's endpoints reach the graph by DDS discovery, apart from its messages: a message
of t = 0 can arrive before the graph shows its sender. So the domain is clear only once the
graph shows a publisher on every input topic of the dynamics (each has sent its t = 0
message); until then the check waits, for at most ``NAMELESS_GRACE_S`` per topic (a sender
that left after its t = 0 message, a node that died at once, is not waited for for ever: the
run goes on and its input timeout applies). (Of two senders on one topic, the graph may show
the run's own before a foreign one: that one is caught by a later look only if it still runs;
nor is a foreign sender that left within the grace seen at all.)

The pure part (:func:`intruders`, :class:`ForeignWatch`) takes the graph as data; :func:`graph_of`
reads it from an rclpy node's graph queries (the node is passed in: this module imports no
rclpy).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field

from ..rosnames import WATCHER_PREFIX

UNKNOWN_NAME = '_NODE_NAME_UNKNOWN_'     # rmw's node name of an endpoint that has no node
# [s] wall: a participant's node names follow its endpoints, by seconds on a loaded machine;
# the run's own are waited for only until they come, a foreign one is refused after it
NAMELESS_GRACE_S = 10.0
SHOWN = 3                                # foreign names named in the one line


def full_name(namespace: str, name: str) -> str:
    """``/ns/name`` of a node."""
    return f'{namespace.rstrip("/")}/{name}'


@dataclass(frozen=True)
class Graph:
    """What a participant sees of its domain.

    Attributes:
        nodes: the full name of every node found, once per node (two nodes of one name: twice).
        participants: GUID prefix (hex) of every participant that has endpoints -> the full
            names of the nodes those endpoints belong to (empty: none belongs to a node).
        publishers: each input topic of the run's dynamics -> how many publishers the graph
            shows on it.
    """

    nodes: tuple[str, ...]
    participants: Mapping[str, frozenset[str]] = field(default_factory=dict)
    publishers: Mapping[str, int] = field(default_factory=dict)


def present(graph: Graph) -> set[str]:
    """The full names of the nodes ``graph`` shows: a node named by a participant's endpoints
    counts even before the node list shows it (the two reach the graph apart: an intruder's
    t = 0 message was let through so)."""
    return set(graph.nodes).union(*graph.participants.values())


def intruders(graph: Graph, own: Collection[str]) -> tuple[list[str], list[str]]:
    """(foreign nodes, participants without a ROS node) of ``graph`` for a run whose nodes
    are ``own`` (full names): each foreign node as a phrase, each nameless participant by its
    GUID prefix."""
    own = set(own)
    counts = Counter(graph.nodes)
    found = [f'node {name}' for name in sorted(present(graph)) if name not in own]
    found += [f'a second node {name}' for name in sorted(counts)
              if name in own and counts[name] > 1]
    nameless = sorted(prefix for prefix, names in graph.participants.items() if not names)
    return found, nameless


class ForeignWatch:
    """The check of a run's domain before it leaves t = 0, repeated until it has a verdict.

    Args:
        own: the run's nodes (full names).
        domain_id: the run's ROS_DOMAIN_ID (for the message).
        grace_s: how long a participant without a node is waited for [s] (wall).
    """

    def __init__(self, own: Iterable[str], domain_id: int, grace_s: float = NAMELESS_GRACE_S):
        self.own = frozenset(own)
        self.domain_id = domain_id
        self.grace_s = grace_s
        self._first_seen: dict[str, float] = {}
        self._unseen_since: dict[str, float] = {}   # input topic -> when first without publisher
        self.absent: list[str] = []      # the run's nodes the last graph did not show

    def check(self, graph: Graph, now: float) -> tuple[bool, str]:
        """(clear, refusal) at wall time ``now`` [s]: (True, '') the domain holds the run's
        nodes, all of them and no other; (False, '') wait, a participant's names or a node of
        the run (``absent``) may still come; (False, text) refuse, ``text`` the one line
        naming what is foreign."""
        found, nameless = intruders(graph, self.own)
        self.absent = sorted(name for name in self.own - present(graph)
                             if not name.rpartition('/')[2].startswith(WATCHER_PREFIX))
        for prefix in nameless:
            self._first_seen.setdefault(prefix, now)
        overdue = [prefix for prefix in nameless
                   if now - self._first_seen[prefix] >= self.grace_s]
        found += [f'a DDS participant without ROS nodes (GUID prefix {prefix})'
                  for prefix in overdue]
        if found:
            return False, self.refusal(found)
        unseen = [topic for topic, count in graph.publishers.items() if not count]
        for topic in unseen:
            self._unseen_since.setdefault(topic, now)
        waiting = [topic for topic in unseen if now - self._unseen_since[topic] < self.grace_s]
        return not nameless and not waiting and not self.absent, ''

    def refusal(self, found: list[str]) -> str:
        shown = ', '.join(found[:SHOWN]) + (f' and {len(found) - SHOWN} more'
                                            if len(found) > SHOWN else '')
        daemon = (', a ros2 daemon: ros2 daemon stop' if any('_ros2cli_daemon' in item
                                                              for item in found) else '')
        return (f'foreign participants in ROS domain {self.domain_id}: {shown} (expected only '
                f'the {len(self.own)} nodes of this run: another run or a tool shares the '
                f'domain; stop it{daemon}, or give this run another --domain-id)')


def graph_of(node, inputs: Iterable[str] = ()) -> Graph:
    """The graph as the rclpy ``node`` sees it: every node, every participant (GUID prefix
    of its endpoints, on any DDS topic) with the nodes of its endpoints, and how many
    publishers each topic of ``inputs`` (names as the node resolves them) has."""
    nodes = tuple(full_name(namespace, name)
                  for name, namespace in node.get_node_names_and_namespaces())
    participants: dict[str, set[str]] = {}
    for topic, _types in node.get_topic_names_and_types(no_demangle=True):
        for info in (*node.get_publishers_info_by_topic(topic, no_mangle=True),
                     *node.get_subscriptions_info_by_topic(topic, no_mangle=True)):
            names = participants.setdefault(bytes(info.endpoint_gid[:12]).hex(), set())
            if info.node_name != UNKNOWN_NAME:
                names.add(full_name(info.node_namespace, info.node_name))
    publishers = {topic: node.count_publishers(topic) for topic in inputs}
    return Graph(nodes, {prefix: frozenset(names) for prefix, names in participants.items()},
                 publishers)


class Admission:
    """The dynamics gate's check of its domain (``lockstep.DynamicsGate`` ``admit``) for the
    rclpy ``node``, a ``CoreNode`` whose core's ``inputs`` are the topics whose senders must
    show in the graph: called as ``(run_nodes, now) -> (clear, refusal)``; ``absent``: the
    run's nodes the last look did not find."""

    def __init__(self, node):
        self._node = node
        self._watch: ForeignWatch | None = None

    def __call__(self, own: Iterable[str], now: float) -> tuple[bool, str]:
        node = self._node
        if self._watch is None:
            self._watch = ForeignWatch(own, node.context.get_domain_id())
        inputs = [node.resolve_topic_name(topic) for topic in node.core.inputs]
        return self._watch.check(graph_of(node, inputs), now)

    @property
    def absent(self) -> list[str]:
        return self._watch.absent if self._watch is not None else []
