"""Bad apcs-launch arguments on a valid installed system. Most go through ``--check``, which
starts nothing; the ``run-*`` cases launch without it, to show that the same check refuses
them before anything starts (``--duration 1``: a run that were accepted would end)."""
from __future__ import annotations

from pathlib import Path

from badinput import case


def c(id, argv, *names, system='ets6'):
    return case(f'launch/{id}', 'apcs-launch', [system, '--check', *argv], *names)


def run(id, argv, *names, system='ets6'):
    return case(f'launch/{id}', 'apcs-launch', [system, *argv], *names)


def _existing_record(folder: Path) -> list[str]:
    (folder / 'bag').mkdir()
    (folder / 'bag' / 'keep.txt').write_text('recorded before\n')
    return ['ets6', '--duration', '1', '--record', str(folder / 'bag')]


def _record_under_a_file(folder: Path) -> list[str]:
    (folder / 'file').write_text('')
    return ['ets6', '--check', '--record', str(folder / 'file' / 'bag')]


def _record_a_file(folder: Path) -> list[str]:
    (folder / 'bag').write_text('')
    return ['ets6', '--check', '--record', str(folder / 'bag')]


def _system_is_a_directory(folder: Path) -> list[str]:
    (folder / 'sys.yaml').mkdir()
    return [str(folder / 'sys.yaml'), '--check']


CASES = [
    # the run's limits
    c('domain-id-300', ['--domain-id', '300'], '--domain-id', '300'),
    c('domain-id-233', ['--domain-id', '233'], '--domain-id', '233'),
    c('domain-id-minus-1', ['--domain-id', '-1'], '--domain-id', '-1'),
    c('domain-id-text', ['--domain-id', 'abc'], '--domain-id', 'abc'),
    c('domain-id-float', ['--domain-id', '1.5'], '--domain-id', '1.5'),
    c('duration-1e300', ['--duration', '1e300'], '--duration', '1e300'),
    c('duration-1e10', ['--duration', '1e10'], '--duration', '1e10'),
    c('duration-zero', ['--duration', '0'], '--duration', '0'),
    c('duration-negative', ['--duration', '-5'], '--duration', '-5'),
    c('duration-nan', ['--duration', 'nan'], '--duration', 'nan'),
    c('duration-inf', ['--duration', 'inf'], '--duration', 'inf'),
    c('duration-text', ['--duration', 'ten'], '--duration', 'ten'),
    c('duration-off-step', ['--duration', '0.0005'], 'end_time', '0.0005'),
    # --only
    c('only-comma', ['--only', ','], '--only', "','"),
    c('only-empty', ['--only', ''], '--only'),
    c('only-unknown', ['--only', 'ghost'], '--only', 'ghost'),
    c('only-one-unknown', ['--only', 'acs,ghost'], 'ghost'),
    c('only-twice', ['--only', 'acs,dynamics,acs'], '--only', 'acs named twice'),
    c('only-inprocess', ['--only', 'acs', '--engine', 'inprocess'], '--only', 'inprocess'),
    # --set
    c('set-no-equals', ['--set', 'dynamics.step'], '--set', 'dynamics.step'),
    c('set-no-dot', ['--set', 'step=0.01'], '--set', 'step=0.01'),
    c('set-no-param', ['--set', 'dynamics.=0.01'], '--set', 'dynamics.=0.01'),
    c('set-unknown-node', ['--set', 'dynamix.step=0.01'], 'dynamix'),
    c('set-parameter-name-dash', ['--set', 'dynamics.bad-name=1'], 'bad-name'),
    c('set-parameter-name-space', ['--set', 'dynamics.bad name=1'], 'bad name'),
    c('set-tick-topic-space', ['--set', 'scenario.tick_topic=bad name'], 'tick', 'bad name'),
    c('set-tick-topic-digit', ['--set', 'scenario.tick_topic=truth/1x'], 'truth/1x'),
    c('set-tick-topic-double-slash', ['--set', 'scenario.tick_topic=truth//beam'],
      'truth//beam'),
    c('set-unknown-parameter', ['--set', 'dynamics.stepp=0.01'], 'stepp', "'step'"),
    c('set-step-text', ['--set', 'dynamics.step=abc'], 'step', 'abc'),
    c('set-step-negative', ['--set', 'dynamics.step=-0.001'], 'step', '-0.001'),
    c('set-integrator-unknown', ['--set', 'dynamics.integrator=euler'], 'integrator', 'euler'),
    c('set-unknown-acs-parameter', ['--set', 'acs.gain=1'], 'gain'),
    c('set-scenario-file-missing', ['--set', 'scenario.scenario_file=/nonexistent.yaml'],
      '/nonexistent.yaml'),
    c('set-input-period-disagrees', ['--set', 'dynamics.input_periods=[0.1, 0.02, 0.01]'],
      'input_periods', 'adcs/torque'),
    c('set-clock-period-off-grid', ['--set', 'dynamics.clock_period=0.0015'], 'clock_period'),
    c('set-sensors-off-grid', ['--set', 'sensors.gyro.period=0.0105'], '0.0105'),
    c('set-acs-period-off-grid', ['--set', 'acs.period=0.1005'], '0.1005'),
    c('set-adcs-period-off-its-inputs', ['--set', 'adcs.period=0.015'], 'adcs', '0.015',
      'sensors/rf'),
    c('set-acs-period-off-its-inputs', ['--set', 'acs.period=0.15'], 'acs', '0.15'),
    c('set-gyro-faster-than-truth', ['--set', 'sensors.gyro.period=0.005'], 'truth/rate',
      '0.005'),
    c('set-clock-slower-than-scenario', ['--set', 'dynamics.clock_period=0.02'], 'scenario',
      '/clock'),
    c('set-truth-slower-than-rf', ['--set', 'dynamics.truth.beam_period=0.02'], 'truth/beam'),
    # transports
    c('engine-unknown', ['--engine', 'threads'], '--engine', 'threads'),
    c('compose-and-inprocess', ['--compose', '--engine', 'inprocess'], '--compose',
      'inprocess'),
    c('storage-unknown', ['--storage', 'csv', '--record', 'bag'], '--storage', 'csv'),
    # --record
    c('record-proc', ['--record', '/proc/x'], '--record', '/proc/x'),
    c('record-in-proc', ['--record', '/proc/self/x/bag'], '--record', '/proc/self/x/bag'),
    c('record-empty', ['--record', ''], '--record'),
    case('launch/record-under-a-file', 'apcs-launch', _record_under_a_file, '--record',
         'not a folder'),
    case('launch/record-exists', 'apcs-launch', lambda f: ['ets6', '--check', '--record',
                                                           str(f)], '--record', 'exists'),
    case('launch/record-a-file', 'apcs-launch', _record_a_file, '--record', 'exists'),
    # the system argument
    c('system-unknown-name', [], 'ets7', system='ets7'),
    c('system-missing-file', [], 'nothere.yaml', system='/nonexistent/nothere.yaml'),
    case('launch/system-is-a-directory', 'apcs-launch', _system_is_a_directory, 'sys.yaml',
         'directory'),
    # a launch (no --check) refuses the same way, before anything starts
    run('run-domain-id-300', ['--domain-id', '300', '--duration', '1'], '--domain-id', '300'),
    run('run-domain-id-minus-1', ['--domain-id', '-1', '--duration', '1'], '--domain-id',
        '-1'),
    run('run-only-comma', ['--only', ',', '--duration', '1'], '--only'),
    run('run-duration-1e300', ['--duration', '1e300'], '1e300'),
    run('run-set-step-abc', ['--set', 'dynamics.step=abc', '--duration', '1'], 'abc'),
    run('run-set-stepp', ['--set', 'dynamics.stepp=0.01', '--duration', '1'], 'stepp'),
    run('run-compose-set-stepp', ['--compose', '--set', 'dynamics.stepp=0.01', '--duration',
                                  '1'], 'stepp'),
    run('run-inprocess-set-stepp', ['--engine', 'inprocess', '--set', 'dynamics.stepp=0.01',
                                    '--duration', '1'], 'stepp'),
    run('run-only-unknown', ['--only', 'ghost', '--duration', '1'], 'ghost'),
    case('launch/run-record-exists', 'apcs-launch', _existing_record, '--record', 'exists'),
]
