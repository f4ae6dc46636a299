"""Running apcs systems from the tests: apcs-launch in a subprocess, bags read back."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import yaml

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
_counter = itertools.count()


def domain_id() -> int:
    """A ROS_DOMAIN_ID for one run of this test process (30..99; apcs-launch's own default
    range is 150..229 and the package tests use 100..149 and 200..230)."""
    return 30 + (os.getpid() * 7 + next(_counter)) % 70


class Run(NamedTuple):
    returncode: int
    output: str
    bag: Path | None


def write_system(path: Path, nodes: list[dict], **extra) -> Path:
    path.write_text(yaml.safe_dump({'apcs_system': 1, 'name': path.stem, 'nodes': nodes,
                                    **extra}, sort_keys=False))
    return path


def launch(system: Path, *args: str, record: Path | None = None, timeout: float = 180) -> Run:
    command = [str(BIN / 'apcs-launch'), str(system), '--domain-id', str(domain_id()), *args]
    if record is not None:
        command += ['--record', str(record)]
    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=timeout,
                                env=env, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as exc:
        raise AssertionError(f'apcs-launch did not finish within {timeout} s:\n'
                             f'{(exc.stdout or b"")[-4000:]!r}') from None
    return Run(result.returncode, result.stdout + result.stderr, record)


def read_bag(path: Path) -> dict[str, list]:
    """topic -> list of (bag timestamp [ns], message)."""
    from apcs_bags.bag import read_messages
    topics = defaultdict(list)
    for topic, stamp, msg in read_messages(path):
        topics[topic].append((stamp, msg))
    return topics


def dynamics_node(plant: str, **parameters) -> dict:
    return {'name': 'dynamics', 'executable': 'apcs-dynamics',
            'component': 'apcs_dynamics.ros.node:DynamicsNode',
            'parameters': {'plant_file': str(REPO / 'ros2_ws/config/plants' / plant),
                           **parameters}}
