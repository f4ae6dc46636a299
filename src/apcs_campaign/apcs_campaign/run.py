"""A campaign prepared (checked, sampled, keyed), and one of its runs.

:func:`prepare` does everything that can fail before the first run: reads the system and its
files, checks every path and range, draws the samples, keys each run by a hash of its inputs.
:func:`run_one` runs sample ``index`` on the in-process engine (``apcs_bringup.engine``) in a
scratch folder and returns its row: the draws, the run's seed, the metrics, the status. A run
that fails (a sampled plant that cannot be assembled, a stopped run, a timeout) gets a row that
says why; nothing is raised.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from apcs_common import wire
from apcs_common.errors import ApcsError

from . import apply, sampling
from .metrics import LINEAR, TIME_DOMAIN, LinearReference
from .spec import Campaign, CampaignError

BEAM, COMMAND, DISTURBANCE, MODES = 'truth/beam', 'adcs/command', 'disturbance/torque', \
    'truth/modes'


@dataclass
class Prepared:
    campaign: Campaign
    base: apply.Base
    nominal: dict[str, Any]
    samples: list[dict]
    seeds: list[int]
    keys: list[str]


def _files_digest(found: apply.Base) -> str:
    digest = hashlib.sha256()
    paths = [found.system.path, found.plant_file, found.scenario_file,
             *(p for spec in found.system.nodes for p in spec.params_files)]
    for path in paths:
        if path is not None:
            digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def prepare(campaign: Campaign) -> Prepared:
    """The campaign checked and sampled: its files, paths and ranges, and its base system as
    ``apcs-launch --check`` checks a launch (``apcs_bringup.check``: every node's parameters
    with the campaign's ``set`` and ``scenario``, the timing grid, ``duration`` on it).

    Raises:
        CampaignError: naming the campaign file and what is wrong.
    """
    found = apply.base(campaign)
    check_system(campaign, found)
    nominal = apply.nominal(campaign, found)
    apply.check_ranges(campaign, nominal, found.scenario)
    if set(campaign.metrics) & set(LINEAR) and 'adcs' not in found.node_values:
        raise CampaignError(f'{campaign.path}: metrics {sorted(set(campaign.metrics) & set(LINEAR))} '
                            f'need the ADCS loop, and {found.system.path} has no node adcs')
    draws = sampling.samples(campaign)
    seeds = [sampling.run_seed(campaign, i) for i in range(len(draws))]
    files = _files_digest(found)
    keys = []
    for draw, seed in zip(draws, seeds):
        inputs = {'files': files, 'duration': campaign.duration, 'engine': campaign.engine,
                  'metrics': list(campaign.metrics), 'fixed': campaign.fixed,
                  'noise_seeds': campaign.noise_seeds,
                  'parameters': [[p.path, p.distribution.relative, _plain(draw[p.name])]
                                 for p in campaign.parameters],
                  'seed': seed}
        keys.append(hashlib.sha256(json.dumps(inputs, sort_keys=True, default=str).encode())
                    .hexdigest()[:20])
    return Prepared(campaign, found, nominal, draws, seeds, keys)


def check_system(campaign: Campaign, found: apply.Base) -> None:
    """The base system with the campaign's fixed changes, through the launch check (the
    sampled values are each run's own: a run they break fails, its row says why)."""
    from apcs_bringup.check import check
    overrides = {node: dict(values) for node, values in campaign.fixed.items()}
    if campaign.scenario is not None:
        for node, values in found.node_values.items():
            if 'scenario_file' in values:
                overrides.setdefault(node, {})['scenario_file'] = str(campaign.scenario)
    try:
        check(found.system, engine='composed' if campaign.engine == 'composed' else 'inprocess',
              duration=campaign.duration if campaign.duration > 0 else None,
              overrides=overrides)
    except ApcsError as error:
        raise CampaignError(f'{campaign.path}: {error}') from None


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    return value


_linear_cache: dict[str, LinearReference] = {}


def linear_reference(prepared: Prepared) -> LinearReference:
    """The nominal plant's loop, once per campaign and process."""
    key = prepared.keys[0] if prepared.keys else ''
    reference = _linear_cache.get(key)
    if reference is None:
        reference = _linear_cache[key] = LinearReference(
            prepared.base.plant, _adcs_values(prepared, {}))
    return reference


def _adcs_values(prepared: Prepared, overrides: dict) -> dict:
    values = dict(prepared.base.node_values.get('adcs', {}))
    values.update(overrides.get('adcs', {}))
    return {k: v for k, v in values.items() if k in prepared.base.node_defaults['adcs']}


class Probe:
    """Keeps the messages a run's time-domain metrics need (no bag)."""

    def __init__(self, namespace: str):
        ns = namespace.rstrip('/')
        self.wanted = {f'{ns}/{topic}': topic for topic in (BEAM, COMMAND, DISTURBANCE, MODES)}
        self.messages: dict[str, list[bytes]] = {topic: [] for topic in self.wanted.values()}
        self.modes_stamps: list[int] = []
        self._clock = 0

    def __call__(self, topic: str, data: bytes, stamp: int | None = None) -> None:
        """A published message (``stamp``: its bag timestamp, when read from a bag)."""
        if topic == '/clock':
            self._clock = wire.leading_stamp(data)
            return
        name = self.wanted.get(topic)
        if name is not None:
            self.messages[name].append(bytes(data))
            if name == MODES:
                self.modes_stamps.append(self._clock if stamp is None else stamp)


def _series(messages: list[bytes], width: int):
    from apcs_bags.pointing import Series

    decode = wire.decoder('geometry_msgs/msg/Vector3Stamped')
    rows = []
    for data in messages:
        view = decode(data)
        stamp = view.header.stamp           # seconds as apcs_bags.pointing.load_series has them
        rows.append((stamp.sec + stamp.nanosec * 1e-9, view.vector.x, view.vector.y,
                     view.vector.z))
    array = np.array(rows, dtype=float).reshape(-1, 4)
    return Series(array[:, 0], array[:, 1:1 + width])


def _reflector(prepared_plant: dict, mode_names, probe: Probe):
    """(Series of the main reflector's modal coordinates, its K_V) or (None, None)."""
    from apcs_bags.pointing import Series

    reflector = next((a for a in prepared_plant.get('appendages', [])
                      if a.get('kind') == 'reflector' and 'beam_sensitivity' in a), None)
    if reflector is None or not probe.messages[MODES]:
        return None, None
    prefix = f'xi.{reflector["name"]}.'
    columns = [i for i, name in enumerate(mode_names) if name.startswith(prefix)]
    decode = wire.decoder('std_msgs/msg/Float64MultiArray')
    values = np.array([decode(data).data for data in probe.messages[MODES]], dtype=float)
    k_v = np.array(reflector['beam_sensitivity']['value'], dtype=float)
    return Series(np.array(probe.modes_stamps) * 1e-9, values[:, columns]), k_v


def run_one(prepared: Prepared, index: int, record: Path | None = None) -> dict:
    """Run sample ``index``: its row (never raises for a failing run)."""
    from apcs_bringup.engine import Engine
    from apcs_bringup.check import derive_input_periods
    campaign = prepared.campaign
    sample = prepared.samples[index]
    row: dict[str, Any] = {'run': index, 'key': prepared.keys[index],
                           'seed': prepared.seeds[index], 'engine': campaign.engine,
                           **{name: _plain(value) for name, value in sample.items()}}
    metrics = {name: None for name in campaign.metrics}
    wall = time.perf_counter()
    folder = Path(tempfile.mkdtemp(prefix='apcs-run-'))
    try:
        config = apply.configure(campaign, prepared.base, prepared.nominal, sample,
                                 prepared.seeds[index])
        wanted = [m for m in campaign.metrics if m in LINEAR]
        if wanted:
            metrics.update(linear_reference(prepared).metrics(
                config.plant, _adcs_values(prepared, config.overrides), wanted))
        wanted = [m for m in campaign.metrics if m in TIME_DOMAIN]
        if campaign.duration > 0:
            overrides = apply.write_run_files(config, prepared.base, folder)
            probe = Probe(prepared.base.system.namespace)
            if campaign.engine == 'composed':
                mode_names = _composed(prepared, overrides, folder, probe, record)
            else:
                overrides.setdefault('dynamics', {})['end_time'] = campaign.duration
                overrides = derive_input_periods(prepared.base.system, overrides)
                engine = Engine(prepared.base.system, overrides, record=record, log=None,
                                tap=probe)
                result = engine.run(wall_limit=campaign.run_timeout)
                if result.exit_code != 0:
                    raise RunFailed(f'the run stopped at t = {result.simulated_s:g} s: '
                                    f'{result.status or "see the dynamics diagnostics"}')
                mode_names = engine.cores['dynamics'].sim.mode_names
            if wanted:
                from . import metrics as metric_functions
                series = {'beam': _series(probe.messages[BEAM], 2),
                          'command': _series(probe.messages[COMMAND], 2),
                          'disturbance': _series(probe.messages[DISTURBANCE], 3)}
                modes, k_v = _reflector(config.plant, mode_names, probe)
                metrics.update(metric_functions.time_domain(series, modes, k_v, wanted))
        row['status'] = 'ok'
    except TimeoutError as exc:
        row['status'] = f'timeout: {exc}'
    except (ApcsError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        row['status'] = f'failed: {exc}'
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    row.update(metrics)
    row['wall_s'] = time.perf_counter() - wall
    return row


class RunFailed(ApcsError):
    """A run that ended otherwise than at its end time."""


def _command_line(value) -> str:
    """A value as ``--set NODE.PARAM=VALUE`` text (YAML flow, which rcl and apcs-launch read)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return str(value)


def _composed(prepared: Prepared, overrides: dict, folder: Path, probe: Probe,
              record: Path | None) -> tuple[str, ...]:
    """Run over DDS: ``apcs-launch --compose --record`` in a child process (its ROS domain id
    leased on this host by apcs-launch), the probe fed from the bag; the plant's mode names."""
    import subprocess

    from apcs_bags.bag import iter_raw
    from apcs_common.environment import ensure_dds_environment
    from apcs_common.resources import find_executable
    from apcs_dynamics.plant import Plant
    from apcs_dynamics.simulator import Simulator
    campaign = prepared.campaign
    bag = record if record is not None else folder / 'bag'
    command = [find_executable('apcs-launch', 'apcs_bringup'), str(prepared.base.system.path),
               '--compose', '--duration', repr(float(campaign.duration)), '--record', str(bag)]
    for node, values in overrides.items():
        for name, value in values.items():
            command += ['--set', f'{node}.{name}={_command_line(value)}']
    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)
    ensure_dds_environment(env)
    try:
        result = subprocess.run(command, capture_output=True, text=True, env=env,
                                stdin=subprocess.DEVNULL, timeout=campaign.run_timeout)
    except subprocess.TimeoutExpired:
        raise TimeoutError(f'the composed run took longer than {campaign.run_timeout:g} s '
                           '(wall)') from None
    if result.returncode != 0:
        tail = ' | '.join((result.stdout + result.stderr).strip().splitlines()[-3:])
        raise RunFailed(f'apcs-launch --compose exited with status {result.returncode}: {tail}')
    for topic, _, stamp, data in iter_raw(bag):
        probe(topic, data, stamp)
    plant = Plant.from_file(overrides['dynamics']['plant_file'])
    return Simulator(plant, 1_000_000).mode_names
