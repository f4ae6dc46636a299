"""Bad node parameter values, for every core: through ``apcs-launch <installed system> --check
--set node.param=value`` (the check builds each node's core with its resolved parameters, so
the declared rule refuses the value before anything starts), through parameter files that a
system file gives a node, and, a few (``slow``: they start rclpy), through a node's own
executable (``apcs-acs --ros-args -p kp:=...``), which must refuse the value or the unknown
name itself, exit status 2, one line.

Each case names what the error line must hold: the parameter and the value (or, for an
unknown name, the name and the closest declared one)."""
from __future__ import annotations

import re
from pathlib import Path

import yaml
from badinput import case
from launching import domain_id

ROOT = Path(__file__).resolve().parents[2]
SYSTEMS = ROOT / 'ros2_ws' / 'config' / 'systems'
ACS_PARAMS = ROOT / 'src' / 'apcs_acs' / 'config' / 'acs.yaml'
ADCS_PARAMS = ROOT / 'src' / 'apcs_adcs' / 'config' / 'adcs.yaml'
ETS6_PLANT = ROOT / 'ros2_ws' / 'config' / 'plants' / 'ets6.yaml'
ETS6_SCENARIO = ROOT / 'ros2_ws' / 'config' / 'scenarios' / 'ets6_disturbance.yaml'


def s(id, node, assignment, *names, system='ets6'):
    """``--check --set <node>.<assignment>`` on an installed system."""
    return case(f'node/{id}', 'apcs-launch', [system, '--check', '--set',
                                              f'{node}.{assignment}'], *names)


def _damaged(source: Path, key: str, text: str):
    """A system (ets6) whose node reads a copy of ``source`` (a params file) in which the
    line of ``key`` says ``text`` instead (or ``text`` is added, when key is None)."""
    def build(folder: Path) -> list[str]:
        lines = source.read_text().splitlines()
        if key is None:
            at = next(i for i, line in enumerate(lines) if 'ros__parameters:' in line)
            lines.insert(at + 1, f'    {text}')
        else:
            pattern = re.compile(rf'^(\s*){re.escape(key)}:.*$')
            hits = [i for i, line in enumerate(lines) if pattern.match(line)]
            assert len(hits) == 1, (source, key)
            lines[hits[0]] = pattern.sub(lambda m: f'{m.group(1)}{text}', lines[hits[0]])
        params = folder / source.name
        params.write_text('\n'.join(lines) + '\n')
        data = yaml.safe_load((SYSTEMS / 'ets6.yaml').read_text())
        for node in data['nodes']:
            if node.get('params_file', '').endswith(source.name):
                node['params_file'] = str(params)
            if node['name'] == 'scenario':
                node['parameters']['scenario_file'] = str(ETS6_SCENARIO)
        (folder / 'ets6.yaml').write_text(yaml.safe_dump(data, sort_keys=False))
        return [str(folder / 'ets6.yaml'), '--check']
    return build


def f(id, source, key, text, *names):
    return case(f'node/{id}', 'apcs-launch', _damaged(source, key, text), *names)


DOMAIN = {'ROS_DOMAIN_ID': str(domain_id())}


def exe(id, entry, ros_args, *names):
    """A node's own executable with ROS arguments: it refuses them at start (slow: rclpy
    starts, and a refused node waits up to 5 s for a /rosout reader)."""
    build = ros_args if callable(ros_args) else (lambda folder: list(ros_args))
    return case(f'node/{id}', entry, lambda folder: ['--ros-args', *build(folder)], *names,
                slow=True, process=True, env=DOMAIN, timeout=60.0)


def _acs_params_file_with_a_typo(folder: Path) -> list[str]:
    text = ACS_PARAMS.read_text().replace('    max_hold:', '    max_hld:')
    assert 'max_hld:' in text
    (folder / 'acs.yaml').write_text(text)
    return ['--params-file', str(folder / 'acs.yaml')]


CASES = [
    # -- dynamics: timeouts, pacing, end, step ----------------------------------------------
    s('dynamics-input-timeout-negative', 'dynamics', 'input_timeout=-1', 'input_timeout',
      '-1', '> 0'),
    s('dynamics-input-timeout-nan', 'dynamics', 'input_timeout=.nan', 'input_timeout', 'nan'),
    s('dynamics-input-timeout-zero', 'dynamics', 'input_timeout=0', 'input_timeout', '= 0'),
    s('dynamics-input-timeout-inf', 'dynamics', 'input_timeout=.inf', 'input_timeout',
      'inf'),
    s('dynamics-input-timeout-text', 'dynamics', 'input_timeout=soon', 'input_timeout',
      'soon'),
    s('dynamics-input-timeout-bool', 'dynamics', 'input_timeout=true', 'input_timeout',
      'True'),
    s('dynamics-startup-timeout-negative', 'dynamics', 'startup_timeout=-5',
      'startup_timeout', '-5'),
    s('dynamics-startup-timeout-list', 'dynamics', 'startup_timeout=[60]', 'startup_timeout',
      '[60]'),
    s('dynamics-realtime-factor-negative', 'dynamics', 'realtime_factor=-1',
      'realtime_factor', '-1'),
    s('dynamics-realtime-factor-zero', 'dynamics', 'realtime_factor=0', 'realtime_factor',
      '= 0'),
    s('dynamics-realtime-factor-nan', 'dynamics', 'realtime_factor=.nan', 'realtime_factor',
      'nan'),
    s('dynamics-end-time-1e300', 'dynamics', 'end_time=1e300', 'end_time', '1e+300'),
    s('dynamics-end-time-beyond-int32', 'dynamics', 'end_time=3e9', 'end_time',
      '3000000000.0', '2147483647'),
    s('dynamics-end-time-nan', 'dynamics', 'end_time=.nan', 'end_time', 'nan'),
    s('dynamics-end-time-text', 'dynamics', 'end_time=never', 'end_time', 'never'),
    s('dynamics-step-zero', 'dynamics', 'step=0', 'step', '= 0'),
    s('dynamics-step-1e300', 'dynamics', 'step=1e300', 'step', '1e+300'),
    s('dynamics-step-inf', 'dynamics', 'step=.inf', 'step', 'inf'),
    s('dynamics-step-list', 'dynamics', 'step=[0.001]', 'step', '[0.001]'),
    s('dynamics-step-below-1ns', 'dynamics', 'step=1e-12', 'step', '1e-12'),
    s('dynamics-progress-window-negative', 'dynamics', 'progress_window=-0.5',
      'progress_window', '-0.5'),
    s('dynamics-progress-window-1e300', 'dynamics', 'progress_window=1e300',
      'progress_window', '1e+300'),
    s('dynamics-clock-period-negative', 'dynamics', 'clock_period=-0.01', 'clock_period',
      '-0.01'),
    s('dynamics-clock-period-nan', 'dynamics', 'clock_period=.nan', 'clock_period', 'nan'),
    s('dynamics-truth-beam-period-zero', 'dynamics', 'truth.beam_period=0',
      'truth.beam_period', '= 0'),
    s('dynamics-truth-modes-period-text', 'dynamics', 'truth.modes_period=fast',
      'truth.modes_period', 'fast'),
    s('dynamics-truth-rate-period-1e300', 'dynamics', 'truth.rate_period=1e300',
      'truth.rate_period', '1e+300'),
    # -- dynamics: the inputs' lists --------------------------------------------------------
    s('dynamics-input-limits-negative', 'dynamics', 'input_limits=[-1, -1, -1]',
      'input_limits', '[-1, -1, -1]', '> 0'),
    s('dynamics-input-limits-nan', 'dynamics', 'input_limits=[.nan, 1, 100]',
      'input_limits', 'nan'),
    s('dynamics-input-limits-zero', 'dynamics', 'input_limits=[1, 0, 100]', 'input_limits',
      '[1, 0, 100]'),
    s('dynamics-input-limits-short', 'dynamics', 'input_limits=[1, 1]', 'input_limits',
      '[1.0, 1.0]', 'one entry each'),
    s('dynamics-input-limits-text', 'dynamics', 'input_limits=big', 'input_limits', 'big'),
    s('dynamics-input-limits-strings', 'dynamics', "input_limits=['1', '1', '1']",
      'input_limits', "['1', '1', '1']"),
    s('dynamics-input-periods-1e300', 'dynamics', 'input_periods=[0.1, 1e300, 0.01]',
      'input_periods', '1e+300'),
    s('dynamics-input-periods-negative', 'dynamics', 'input_periods=[0.1, -0.01, 0.01]',
      'input_periods', '-0.01'),
    s('dynamics-input-periods-long', 'dynamics', 'input_periods=[0.1, 0.01, 0.01, 0.01]',
      'input_periods', 'one entry each'),
    s('dynamics-input-topics-twice', 'dynamics',
      'input_topics=[acs/torque, acs/torque, disturbance/torque]', 'input_topics',
      'none twice'),
    s('dynamics-input-topics-unknown', 'dynamics',
      'input_topics=[acs/torq, adcs/torque, disturbance/torque]', 'input_topics',
      'acs/torq'),
    s('dynamics-input-topics-numbers', 'dynamics', 'input_topics=[1, 2, 3]', 'input_topics',
      '[1, 2, 3]'),
    s('dynamics-input-topics-one-string', 'dynamics', 'input_topics=acs/torque',
      'input_topics', "'acs/torque'"),
    s('dynamics-wait-for-nodes-empty-name', 'dynamics', "wait_for_nodes=['']",
      'wait_for_nodes', "['']"),
    s('dynamics-wait-for-nodes-number', 'dynamics', 'wait_for_nodes=5', 'wait_for_nodes',
      '5'),
    s('dynamics-progress-topics-numbers', 'dynamics', 'progress_topics=[1, 2]',
      'progress_topics', '[1, 2]'),
    s('dynamics-progress-topics-twice', 'dynamics', 'progress_topics=[/p, /p]',
      'progress_topics', 'none twice'),
    # -- dynamics: choices and names --------------------------------------------------------
    s('dynamics-mode-unknown', 'dynamics', 'mode=fast', 'mode', 'fast', "'lockstep'"),
    s('dynamics-on-timeout-unknown', 'dynamics', 'on_timeout=wait', 'on_timeout', 'wait',
      "'hold'"),
    s('dynamics-integrator-number', 'dynamics', 'integrator=4', 'integrator', '4'),
    s('dynamics-plant-file-number', 'dynamics', 'plant_file=5', 'plant_file', '5'),
    s('dynamics-unknown-input-timout', 'dynamics', 'input_timout=5', "'input_timout'",
      "'input_timeout'"),
    s('dynamics-unknown-end', 'dynamics', 'end=10', "'end'", "'end_time'"),
    # -- acs ----------------------------------------------------------------------------------
    s('acs-kp-negative', 'acs', 'kp=[-1.0, 6.5, 36.5]', 'kp.x', '-1.0'),
    s('acs-kd-nan', 'acs', 'kd=.nan', 'kd', 'nan'),
    s('acs-ki-two', 'acs', 'ki=[0.1, 0.1]', 'ki', '2 values'),
    s('acs-ki-text', 'acs', 'ki=none', 'ki', "'none'"),
    s('acs-torque-limit-zero', 'acs', 'torque_limit=[0.2, 0, 0.2]', 'torque_limit.y',
      '0.0'),
    s('acs-period-negative', 'acs', 'period=-0.1', 'period', '-0.1'),
    s('acs-period-inf', 'acs', 'period=.inf', 'period', 'inf'),
    s('acs-rolloff-above-nyquist', 'acs', 'rolloff_frequency=[40, 0.25, 0.25]',
      'rolloff_frequency.x', '40.0', 'Nyquist'),
    s('acs-rolloff-damping-zero', 'acs', 'rolloff_damping=[0, 0.7, 0.7]', 'rolloff_damping.x',
      '0.0'),
    s('acs-notch-zero-above-pole', 'acs', 'notch_zeta_zero=[1, 1, 1]', 'notch_zeta_zero.x',
      'notch_zeta_pole'),
    s('acs-max-hold-negative', 'acs', 'max_hold=-1', 'max_hold', '-1'),
    s('acs-max-hold-1e308', 'acs', 'max_hold=1e308', 'max_hold', '1e+308'),
    s('acs-unknown-kpp', 'acs', 'kpp=1', "'kpp'", "'kp'"),
    # -- adcs ---------------------------------------------------------------------------------
    s('adcs-kp-negative', 'adcs', 'kp=[-1, 0.1487]', 'kp', '-1.0'),
    s('adcs-drive-ratio-singular', 'adcs', 'drive_ratio=[0, 0, 0, 0]', 'drive_ratio',
      'invertible'),
    s('adcs-drive-ratio-three', 'adcs', 'drive_ratio=[0, 0.35, 0.35]', 'drive_ratio',
      '4 finite numbers'),
    s('adcs-setpoint-weight-above-1', 'adcs', 'setpoint_weight=[2, 0.7568]',
      'setpoint_weight', '2.0', '[0, 1]'),
    s('adcs-torque-limit-one', 'adcs', 'torque_limit=[0.05]', 'torque_limit', '[0.05]'),
    s('adcs-max-hold-nan', 'adcs', 'max_hold=.nan', 'max_hold', 'nan'),
    s('adcs-max-hold-1e308', 'adcs', 'max_hold=1e308', 'max_hold', '1e+308'),
    s('adcs-period-zero', 'adcs', 'period=0', 'period', 'a period > 0'),
    s('adcs-rate-filter-above-nyquist', 'adcs', 'rate_filter_frequency=[1e6, 60]',
      'rate_filter_frequency', '1000000.0'),
    s('adcs-unknown-gain', 'adcs', 'gain=1', "'gain'"),
    # -- mirror_pd (apparatus 2) -------------------------------------------------------------
    s('mirror-kp-negative', 'mirror_pd', 'kp=-0.01', 'kp', '-0.01',
      system='apparatus2_step'),
    s('mirror-drive-ratio-zero', 'mirror_pd', 'drive_ratio=0', 'drive_ratio', '0.0',
      system='apparatus2_step'),
    s('mirror-joint-empty', 'mirror_pd', "joint=''", 'joint', "''",
      system='apparatus2_step'),
    s('mirror-torque-limit-text', 'mirror_pd', 'torque_limit=max', 'torque_limit', 'max',
      system='apparatus2_step'),
    s('mirror-unknown-kdd', 'mirror_pd', 'kdd=1', "'kdd'", "'kd'",
      system='apparatus2_step'),
    # -- sensors ------------------------------------------------------------------------------
    s('sensors-rf-noise-negative', 'sensors', 'rf.noise=-1', 'rf.noise', '-1.0'),
    s('sensors-gyro-period-zero', 'sensors', 'gyro.period=0', 'gyro.period', '0'),
    s('sensors-gyro-period-1e300', 'sensors', 'gyro.period=1e300', 'gyro.period', '1e+300'),
    s('sensors-earth-latency-negative', 'sensors', 'earth.latency=-0.1', 'earth.latency',
      '-0.1'),
    s('sensors-earth-latency-1e300', 'sensors', 'earth.latency=1e300', 'earth.latency',
      '1e+300'),
    s('sensors-rf-seed-negative', 'sensors', 'rf.seed=-1', 'rf.seed', '-1'),
    s('sensors-rf-seed-float', 'sensors', 'rf.seed=1.5', 'rf.seed', '1.5'),
    s('sensors-rf-dropout-backwards', 'sensors', 'rf.dropout=[2, 1]', 'rf.dropout',
      '[2.0, 1.0]'),
    s('sensors-rf-dropout-1e300', 'sensors', 'rf.dropout=[0, 1e300]', 'rf.dropout',
      '1e+300'),
    s('sensors-apm-stuck-at-negative', 'sensors', 'apm.stuck_at=-2', 'apm.stuck_at', '-2'),
    s('sensors-gyro-bias-step-time-1e300', 'sensors', 'gyro.bias_step_time=1e300',
      'gyro.bias_step_time', '1e+300'),
    s('sensors-rf-scale-factor-minus-1', 'sensors', 'rf.scale_factor=-1', 'rf.scale_factor',
      '-1.0'),
    s('sensors-rf-range-zero', 'sensors', 'rf.range=0', 'rf.range', '0.0'),
    s('sensors-earth-quantization-nan', 'sensors', 'earth.quantization=.nan',
      'earth.quantization', 'nan'),
    s('sensors-gyro-noise-three-of-two', 'sensors', 'rf.noise=[0, 0, 0]', 'rf.noise',
      '[0.0, 0.0, 0.0]'),
    s('sensors-twice', 'sensors', 'sensors=[rf, rf]', 'sensors', "['rf', 'rf']"),
    s('sensors-none', 'sensors', 'sensors=[]', 'sensors', '[]'),
    s('sensors-number', 'sensors', 'sensors=5', 'sensors', '5'),
    s('sensors-unknown-kind', 'sensors', 'sensors=[ghost]', 'ghost'),
    s('sensors-unknown-rf-nois', 'sensors', 'rf.nois=0.1', "'rf.nois'", "'rf.noise'"),
    # -- scenario -----------------------------------------------------------------------------
    s('scenario-tick-topic-empty', 'scenario', "tick_topic=''", 'tick_topic', "''"),
    s('scenario-tick-topic-number', 'scenario', 'tick_topic=5', 'tick_topic', '5'),
    s('scenario-file-number', 'scenario', 'scenario_file=5', 'scenario_file', '5'),
    s('scenario-file-empty', 'scenario', "scenario_file=''", 'scenario_file', "''"),
    s('scenario-unknown-file', 'scenario', 'scenario=x.yaml', "'scenario'",
      "'scenario_file'"),
    # -- parameter files given to a node by a system file -----------------------------------
    f('file-acs-kp-negative', ACS_PARAMS, 'kp', 'kp: [-35.58836, 6.509277, 36.55554]',
      'kp.x', '-35.58836'),
    f('file-acs-unknown-key', ACS_PARAMS, 'max_hold', 'max_hld: 5.0', "'max_hld'",
      "'max_hold'"),
    f('file-acs-period-text', ACS_PARAMS, 'period', "period: '0.1'", 'period', "'0.1'"),
    f('file-acs-torque-limit-nan', ACS_PARAMS, 'torque_limit', 'torque_limit: [.nan, 0.2, 0.2]',
      'torque_limit', 'nan'),
    f('file-adcs-ki-negative', ADCS_PARAMS, 'ki', 'ki: [-0.03377, 0.03377]', 'ki',
      '-0.03377'),
    f('file-adcs-unknown-key', ADCS_PARAMS, None, 'kp_gain: 1.0', "'kp_gain'"),
    f('file-adcs-max-hold-inf', ADCS_PARAMS, 'max_hold', 'max_hold: .inf', 'max_hold', 'inf'),
    # -- a node's own executable (slow: rclpy starts) -----------------------------------------
    exe('exe-acs-kp-negative', 'apcs-acs', ['-p', 'kp:=[-1.0, 1.0, 1.0]'], 'kp.x', '-1.0'),
    exe('exe-dynamics-unknown-stepp', 'apcs-dynamics',
        ['-p', f'plant_file:={ETS6_PLANT}', '-p', 'stepp:=0.01'], "'stepp'", "'step'"),
    exe('exe-dynamics-input-timeout-negative', 'apcs-dynamics',
        ['-p', f'plant_file:={ETS6_PLANT}', '-p', 'input_timeout:=-1.0'], 'input_timeout',
        '-1.0'),
    exe('exe-scenario-unknown-name', 'apcs-scenario',
        ['-p', f'scenario_file:={ETS6_SCENARIO}', '-p', 'tick_topik:=/clock'],
        "'tick_topik'", "'tick_topic'"),
    exe('exe-sensors-period-1e300', 'apcs-sensors', ['-p', 'gyro.period:=1e300'],
        'gyro.period', '1e+300'),
    exe('exe-acs-params-file-unknown-key', 'apcs-acs', _acs_params_file_with_a_typo,
        "'max_hld'", "'max_hold'"),
    exe('exe-recorder-unknown-storag', 'apcs-record',
        lambda folder: ['-p', f'output:={folder / "bag"}', '-p', 'storag:=mcap'],
        "'storag'", "'storage'"),
    # the DDS environment a node is started in: refused before any participant exists
    case('node/env-domain-id-999', 'apcs-acs', [], 'ROS_DOMAIN_ID', "'999'", '0-232',
         process=True, env={'ROS_DOMAIN_ID': '999'}, timeout=60.0),
    case('node/env-domain-id-text', 'apcs-sensors', [], 'ROS_DOMAIN_ID', "'abc'",
         process=True, env={'ROS_DOMAIN_ID': 'abc'}, timeout=60.0),
    case('node/env-domain-id-superscript', 'apcs-adcs', [], 'ROS_DOMAIN_ID', "'²'",
         process=True, env={'ROS_DOMAIN_ID': '²'}, timeout=60.0),
    case('node/env-domain-id-octal', 'apcs-acs', [], 'ROS_DOMAIN_ID', "'010'",
         process=True, env={'ROS_DOMAIN_ID': '010'}, timeout=60.0),
    case('node/env-rmw-cyclone', 'apcs-dynamics', [], 'RMW_IMPLEMENTATION',
         'rmw_fastrtps_cpp', process=True,
         env={**DOMAIN, 'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}, timeout=60.0),
    case('node/env-profile-missing', 'apcs-record', [], '/nonexistent/p.xml', 'not found',
         process=True, env={**DOMAIN, 'APCS_DDS_PROFILE': '/nonexistent/p.xml'}, timeout=60.0),
    case('node/launch-env-rmw-cyclone', 'apcs-launch', ['ets6', '--duration', '0.1'],
         'RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp',
         env={'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}),
]
