"""A component container: several apcs nodes in one process, on one EventsExecutor.

    python -m apcs_bringup.ros.container '[{"name": ..., "component": "pkg.mod:Class", "args": [...]}]' [always|matched]

Each node gets its own ``--ros-args`` (namespace, name, parameters) as in a separate process,
so the composed system computes exactly what the distributed one does: the lock-step rule
orders the computation by message stamps, not by process boundaries. The container exits when
a node sets ``exit_code`` (the dynamics when it finishes), with that status.

Messages between the composed nodes go through the process's LocalBus
(``apcs_common.ros.local_bus``), not through DDS; the second argument says when they also go
out over DDS: ``always`` (the default: something outside the container may listen) or
``matched`` (only while a reader outside the process is matched).
"""

from __future__ import annotations

import importlib
import json
import sys
import tempfile

from apcs_common.ros import local_bus
from apcs_common.rosargs import normalised
from apcs_common.ros.runner import run_nodes


def load_class(path: str):
    module, _, name = path.partition(':')
    return getattr(importlib.import_module(module), name)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    specs = json.loads(argv[0])
    mode = argv[1] if len(argv) > 1 else 'always'
    local_bus.install(mode)
    print(f'{len(specs)} nodes on the in-process bus, DDS for '
          f'{"every message" if mode == "always" else "matched outside readers only"}',
          flush=True)
    with tempfile.TemporaryDirectory(prefix='apcs-params-') as folder:
        # each node's arguments as a process's are (rcl refuses a list of ints and floats)
        return run_nodes([(spec['name'], lambda spec=spec: load_class(spec['component'])(
            cli_args=normalised(spec['args'], folder))) for spec in specs])


if __name__ == '__main__':
    sys.exit(main())
