"""Distributed runs for the figures: ``apcs-launch`` in a subprocess, recorded to a bag (no ROS
in this process). The run is stopped cleanly (SIGTERM to apcs-launch, which stops every node)
on a timeout or an interrupt, so that no node is left behind."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path

from apcs_common.resources import find_executable, share_directory

# the systems, plants and scenarios installed with apcs_bringup (a source checkout's
# ros2_ws/config, or <prefix>/share/apcs_bringup/config of a colcon install)
CONFIG = share_directory('apcs_bringup') / 'config'
STOP_TIMEOUT_S = 30.0


def launch(system: Path, duration: float, record: Path, domain_id: int | None = None,
           settings: dict[str, str] | None = None, timeout: float = 900.0) -> str:
    """Run ``system`` for ``duration`` simulated seconds, recorded to ``record`` (a new
    folder); ``settings`` are ``--set NODE.PARAM=VALUE`` overrides. Without ``domain_id``
    apcs-launch picks its own ROS_DOMAIN_ID. Returns the run's output.

    Raises:
        RuntimeError: apcs-launch failed or did not finish within ``timeout`` [s] (wall).
    """
    command = [find_executable('apcs-launch', 'apcs_bringup'), str(system), '--duration',
               str(duration), '--record', str(record)]
    if domain_id is not None:
        command += ['--domain-id', str(domain_id)]
    for key, value in (settings or {}).items():
        command += ['--set', f'{key}={value}']
    env = dict(os.environ)
    if domain_id is not None:
        env.pop('ROS_DOMAIN_ID', None)
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, text=True, env=env)
    try:
        output, _ = process.communicate(timeout=timeout)
    except BaseException as exc:          # timeout, Ctrl-C: stop every node, then re-raise
        _stop(process)
        if isinstance(exc, subprocess.TimeoutExpired):
            raise RuntimeError(f'apcs-launch {system.name} did not finish within {timeout:g} s '
                               '(wall); stopped') from None
        raise
    if process.returncode != 0:
        raise RuntimeError(f'apcs-launch {system.name} failed (exit status '
                           f'{process.returncode}):\n{output[-3000:]}')
    return output


def _stop(process: subprocess.Popen) -> None:
    """SIGTERM to apcs-launch (it stops its nodes: SIGINT, SIGTERM, SIGKILL), then kill it."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.communicate(timeout=STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
