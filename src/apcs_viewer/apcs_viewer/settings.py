"""The live view's fixed values and its port rule, in a module that imports nothing heavy (the
launch's argument parser reads them before anything runs; docs/LIVE.md)."""

from __future__ import annotations

from apcs_common.errors import ConfigurationError

DEFAULT_HOST = '127.0.0.1'
DEFAULT_PORT = 8765
# the per-client queue of the server (foxglove-sdk's message_backlog_size; its default 1024
# would hold 0.8 s of an ets6 run, some 1,330 messages per simulated second): a client that
# falls this many messages behind loses the oldest (docs/LIVE.md)
DEFAULT_BACKLOG = 200_000
WAITS = ('first', 'all', 'none')
# foxglove-sdk accepts only the WebSocket subprotocol foxglove.sdk.v1 (docs/LIVE.md; the test
# client, tests/foxglove_client/client.js, offers it)


def port_number(value) -> int:
    """``--live [PORT]`` (a number or its decimal text) as a TCP port 1-65535.

    Raises:
        ConfigurationError: one line naming the value and what was expected.
    """
    if isinstance(value, bool):
        port = -1
    elif isinstance(value, int):
        port = value
    else:
        try:
            port = int(str(value), 10)
        except ValueError:
            port = -1
    if not 1 <= port <= 65535:
        raise ConfigurationError(f'--live {value}: expected a TCP port 1-65535')
    return port
