"""The live view of a run, without ROS: a foxglove-sdk WebSocket server with one channel per
contract topic (docs/LIVE.md).

Each contract topic (``apcs_bags.topics.CONTRACT_TOPICS``), and ``/tf`` and ``/tf_static``
(tf2_msgs/msg/TFMessage, which no node publishes: made from the truth by
``apcs_bags.tfstream``, as the recorder writes them into a bag), is a channel of encoding ``cdr``
with its ``ros2msg`` schema: the full concatenated message definition, as rosbag2 writes it
into MCAP (rosbags' typestore generates it). The viewer forwards each message's CDR bytes
unchanged, with its simulated time as log time; ``/clock`` is also the server's time (the
Time capability). The run's parameters are offered read-only (the Parameters capability).

foxglove-sdk calls the listener on its own threads: its callbacks only read or update this
module's own state under a lock, never ROS entities, and never block.
"""

from __future__ import annotations

import ipaddress
import json
import math
import socket
import threading
from typing import Any, NamedTuple

from apcs_bags.bag import TYPESTORE
from apcs_bags.frames import DEFAULT_GEOMETRY, Geometry, load_geometry
from apcs_bags.tfstream import TF_TOPICS
from apcs_bags.topics import CONTRACT_TOPICS, absolute, expected_streams
from apcs_common.errors import ConfigurationError
from apcs_common.params import choice, integer, numbers, string, strings

from .settings import DEFAULT_BACKLOG, DEFAULT_HOST, DEFAULT_PORT, WAITS, port_number



def ready_line(wait: str) -> str:
    """The line the viewer prints once the run may start (apcs-launch waits for it)."""
    return 'live view: the run starts' if wait == 'none' else \
        'live view: a Foxglove client has subscribed; the run starts'


class ViewerSettings(NamedTuple):
    host: str
    port: int
    wait: str                       # 'first', 'all' or 'none'
    backlog: int                    # messages queued per client
    parameters: dict[str, Any]      # parameter name -> value, as the clients see them
    geometry: Geometry              # of /tf and /tf_static (the plant's, or the default)
    expected: dict[str, int]        # truth streams of the run: absolute topic -> period [ns]


def viewer_settings(params, name: str = 'viewer', namespace: str = '/') -> ViewerSettings:
    """The viewer's parameters, declared through a parameter source (``apcs_common.params``;
    the node's, or the one ``--help`` reads)."""
    host = params.get('host', DEFAULT_HOST, 'address the WebSocket server binds to (loopback '
                      'unless another is given)', '', rule=string(nonempty=True))
    port = params.get('port', DEFAULT_PORT, 'TCP port of the WebSocket server', '',
                      rule=integer(minimum=1, maximum=65535))
    wait = params.get('wait', 'first', "when the run may start: 'first' (a client has "
                      "subscribed to a channel), 'all' (every channel has a subscriber) or "
                      "'none' (at once)", '', rule=choice(WAITS))
    backlog = params.get('backlog', DEFAULT_BACKLOG, 'messages queued per client before the '
                         'oldest is dropped', '', rule=integer(minimum=1))
    text = params.get('run_parameters', '{}', "the run's parameters shown to clients, a JSON "
                      'object of name -> value (apcs-launch --live sets them)', '',
                      rule=string())
    plant_file = params.get('plant_file', '', "the plant file of the run, for /tf's geometry "
                            "(apcs-launch --live sets the dynamics'; empty: ETS-VI's axes)", '',
                            rule=string())
    topics = params.get('expected_topics', [], 'the streams of the run (apcs-launch --live: '
                        'those its nodes publish), for the ticks of /tf', '', kind='string[]',
                        rule=strings())
    periods = params.get('expected_periods', [], 'the period of each expected topic', 's',
                         kind='double[]', rule=numbers(above=0))
    check_address(host, port, probe=False)
    expected = expected_streams(list(topics), list(periods), namespace)
    geometry = load_geometry(plant_file) if plant_file else DEFAULT_GEOMETRY
    return ViewerSettings(host, port, wait, backlog, run_parameters(text), geometry, expected)


def run_parameters(text: str) -> dict[str, Any]:
    """``run_parameters`` read: a JSON object of name -> bool, number, string or list."""
    try:
        values = json.loads(text)
    except ValueError as exc:
        raise ConfigurationError(f'parameter run_parameters: not JSON ({exc})') from None
    if not isinstance(values, dict):
        raise ConfigurationError(f'parameter run_parameters {text[:60]!r}: expected a JSON '
                                 'object of name -> value')
    return values


def check_address(host: str, port: int, probe: bool = True) -> None:
    """``host`` is an IP address and, with ``probe``, ``port`` can be bound on it now.

    Raises:
        ConfigurationError: one line naming the host or the port and what was expected.
    """
    try:
        family = socket.AF_INET6 if ipaddress.ip_address(host).version == 6 else socket.AF_INET
    except ValueError:
        raise ConfigurationError(f'--live-host {host!r}: expected an IP address (e.g. '
                                 f'{DEFAULT_HOST}, the default)') from None
    port = port_number(port)
    if not probe:
        return
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        # as the server binds (tokio sets SO_REUSEADDR): a port whose last connection is in
        # TIME_WAIT after an earlier live run is free for it
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError as exc:
            raise ConfigurationError(f'--live {port} on {host}: cannot listen there '
                                     f'({exc.strerror or exc}); expected a free port') from None


def schema_text(msgtype: str) -> str:
    """The ``ros2msg`` schema of a message type: its definition and those of every type it
    uses, concatenated as rosbag2 writes them into MCAP."""
    return TYPESTORE.generate_msgdef(msgtype, ros_version=2)[0]


def parameter_list(values: dict[str, Any], names=None) -> list:
    """foxglove Parameters of ``values`` (those of ``names``, if given); a float keeps its
    type on the wire (1.0 is not sent as 1)."""
    import foxglove
    kinds = foxglove.ParameterType
    out = []
    for name, value in values.items():
        if names and name not in names:
            continue
        if isinstance(value, float) and math.isfinite(value):
            out.append(foxglove.Parameter(name, value=value, type=kinds.Float64))
        elif (isinstance(value, list) and value
              and all(isinstance(v, float) for v in value)):
            out.append(foxglove.Parameter(name, value=value, type=kinds.Float64Array))
        elif isinstance(value, (bool, int, str, list)) and not isinstance(value, float):
            out.append(foxglove.Parameter(name, value=value))
        else:                                   # nan, inf, a dict...: shown as text
            out.append(foxglove.Parameter(name, value=json.dumps(value)))
    return out


class _Listener:
    """foxglove-sdk's ServerListener: the subscriptions seen, the parameters read-only."""

    def __init__(self, parameters: dict[str, Any]):
        self._lock = threading.Lock()
        self._subscribed: dict[int, set[int]] = {}     # channel id -> client ids
        self._ever: set[int] = set()                   # channels ever subscribed
        self._parameters = parameters
        self._latched: set[str] = set()                # topics sent once, for all time
        self._late: set[str] = set()                   # of them, subscribed after the send

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._subscribed.setdefault(channel.id, set()).add(client.id)
            self._ever.add(channel.id)
            if channel.topic in self._latched:
                self._late.add(channel.topic)

    def latched(self, topic: str) -> None:
        """``topic``'s one message has been sent: a subscriber from now on needs it again."""
        with self._lock:
            self._latched.add(topic)

    def late(self) -> set[str]:
        """The latched topics subscribed since their message was sent (and forgets them)."""
        with self._lock:
            late, self._late = self._late, set()
            return late

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._subscribed.get(channel.id, set()).discard(client.id)

    def on_get_parameters(self, client, param_names, request_id=None) -> list:
        return parameter_list(self._parameters, param_names)

    def on_set_parameters(self, client, parameters, request_id=None) -> list:
        # read-only: the values stay those of the run (the client shows them unchanged)
        return parameter_list(self._parameters, [p.name for p in parameters])

    def subscribed(self) -> tuple[int, int]:
        """(channels with a subscriber now, channels ever subscribed)."""
        with self._lock:
            return sum(1 for c in self._subscribed.values() if c), len(self._ever)


class LiveServer:
    """The WebSocket server of a run and its channels.

    Args:
        settings: the viewer's settings.
        namespace: the run's namespace (relative contract topics are resolved in it).

    Raises:
        ConfigurationError: the server cannot listen on the host and port.
    """

    def __init__(self, settings: ViewerSettings, namespace: str = '/'):
        import foxglove
        from foxglove import Channel, Context, Schema
        from foxglove.websocket import Capability
        self.settings = settings
        self.topics = {absolute(topic, namespace): msgtype
                       for topic, msgtype in CONTRACT_TOPICS.items()}
        self.channel_types = {**self.topics, **TF_TOPICS}
        self._context = Context()
        self._listener = _Listener(settings.parameters)
        self.channels = {
            topic: Channel(topic, message_encoding='cdr', context=self._context,
                           schema=Schema(name=msgtype, encoding='ros2msg',
                                         data=schema_text(msgtype).encode()))
            for topic, msgtype in self.channel_types.items()}
        try:
            self._server = foxglove.start_server(
                name='apcs', host=settings.host, port=settings.port, context=self._context,
                capabilities=[Capability.Time, Capability.Parameters],
                server_listener=self._listener, supported_encodings=['cdr'],
                message_backlog_size=settings.backlog)
        except RuntimeError as exc:         # foxglove-sdk's error: the address is taken...
            raise ConfigurationError(f'--live {settings.port} on {settings.host}: cannot '
                                     f'listen there ({" ".join(str(exc).split())})') from None
        self.forwarded = 0
        self._latest: dict[str, tuple[bytes, int]] = {}    # latched topic -> its message

    @property
    def url(self) -> str:
        host = self.settings.host
        host = f'[{host}]' if ':' in host else host
        return f'ws://{host}:{self._server.port}'

    def ready(self) -> bool:
        """Whether the run may start (``wait``): at once, once a client has subscribed to a
        channel, or once every channel has a subscriber."""
        wait = self.settings.wait
        if wait == 'none':
            return True
        now, ever = self._listener.subscribed()
        return ever > 0 if wait == 'first' else now == len(self.channels)

    def forward(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Send one message's CDR bytes, unchanged, to the clients subscribed to its topic."""
        self.channels[topic].log(bytes(data), log_time=log_time_ns)
        self.forwarded += 1

    def latch(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Send the one message of a topic that has one for the whole run (``/tf_static``),
        and remember it: :meth:`relatch` sends it again once a client subscribes later
        (foxglove-sdk keeps no message for late subscribers, as DDS's TRANSIENT_LOCAL does)."""
        self._latest[topic] = (bytes(data), log_time_ns)
        self._listener.latched(topic)     # first: a subscriber from here on is sent it again
        self.forward(topic, data, log_time_ns)

    def relatch(self) -> None:
        """Send again each latched message whose topic a client subscribed to after it was
        sent (every subscriber of that channel gets it again: the same static frames)."""
        for topic in self._listener.late():
            data, log_time_ns = self._latest[topic]
            self.channels[topic].log(data, log_time=log_time_ns)

    def time(self, t_ns: int) -> None:
        """The server's time (simulated: each /clock)."""
        self._server.broadcast_time(t_ns)

    def stop(self) -> None:
        self._server.stop()
