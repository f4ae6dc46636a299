"""Bad command-line arguments of the commands other than apcs-launch: every argument's bad
values (NaN, inf, negative, zero, empty, out of range, a folder for a file, a file for a
folder, a missing or unwritable folder, a wrong extension, unknown names), each on an
otherwise valid command line (the project's own plant, params and campaign files), so that a
case tests one fault. Each must end before any work runs, in one line naming the argument or
the value."""

from __future__ import annotations

from pathlib import Path

from badinput import case

ROOT = Path(__file__).resolve().parents[2]
PLANT = str(ROOT / 'ros2_ws/config/plants/apparatus1.yaml')
ETS6 = str(ROOT / 'ros2_ws/config/plants/ets6.yaml')
CAMPAIGN = str(ROOT / 'ros2_ws/config/campaigns/ets6_quick.yaml')
ACS_PARAMS = str(ROOT / 'src/apcs_acs/config/acs.yaml')
CHANNEL = ['--input', 'T_ctrl.z', '--output', 'theta.z']
UNWRITABLE = '/proc/apcs-no-such/x'      # /proc takes no new file, even for root


def _a_file(folder: Path, name: str = 'file.txt', text: str = 'x\n') -> str:
    path = folder / name
    path.write_text(text)
    return str(path)


def _linear(*args: str):
    return ['apcs-linear', [PLANT, *CHANNEL, *args]]


CASES = []


def add(id_, entry, argv, *names, **options):
    CASES.append(case(f'cli/{id_}', entry, argv, *names, **options))


# -- apcs-linear ------------------------------------------------------------------------------
add('linear-plant-missing', 'apcs-linear', ['no-such-plant.yaml', *CHANNEL], 'no-such-plant.yaml',
    'no such file')
add('linear-plant-empty-path', 'apcs-linear', ['', *CHANNEL], 'argument plant')
add('linear-omega-zero', *_linear('--bode', 'b.png', '--omega', '0', '0'), '--omega', "'0'")
add('linear-omega-negative', *_linear('--bode', 'b.png', '--omega', '-1', '10'), '--omega',
    "'-1'")
add('linear-omega-nan', *_linear('--bode', 'b.png', '--omega', 'nan', '10'), '--omega', 'nan')
add('linear-omega-inf', *_linear('--bode', 'b.png', '--omega', '0.1', 'inf'), '--omega', 'inf')
add('linear-omega-overflow', *_linear('--bode', 'b.png', '--omega', '0.1', '1e999'), '--omega',
    '1e999')
add('linear-omega-reversed', *_linear('--bode', 'b.png', '--omega', '10', '1'), '--omega',
    'MIN < MAX')
add('linear-omega-text', *_linear('--bode', 'b.png', '--omega', 'low', 'high'), '--omega', 'low')
add('linear-omega-without-bode', *_linear('--omega', '0.1', '10'), '--omega', '--bode')
add('linear-bode-missing-folder', *_linear('--bode', '/nonexistent/dir/b.png'), '--bode',
    '/nonexistent/dir')
add('linear-bode-unwritable', *_linear('--bode', UNWRITABLE + '.png'), '--bode', '/proc')
add('linear-bode-is-a-folder', 'apcs-linear', lambda f: [PLANT, *CHANNEL, '--bode', str(f)],
    '--bode', 'directory')
add('linear-bode-wrong-extension', *_linear('--bode', 'bode.txt'), '--bode', 'bode.txt', '.png')
add('linear-bode-no-extension', *_linear('--bode', 'bode'), '--bode', '.png')
add('linear-bode-empty', *_linear('--bode', ''), '--bode')
add('linear-unknown-input', 'apcs-linear', [PLANT, '--input', 'T_ctrl.q', '--output', 'theta.z'],
    'T_ctrl.q')
add('linear-unknown-output', 'apcs-linear', [PLANT, '--input', 'T_ctrl.z', '--output', 'theta.w'],
    'theta.w')
add('linear-input-missing', 'apcs-linear', [PLANT, '--output', 'theta.z'], '--input')
add('linear-plant-not-yaml-text', 'apcs-linear',
    lambda f: [_a_file(f, 'plant.yaml', '\x00\x01binary'), *CHANNEL], 'plant.yaml')

# -- apcs-plant-response ----------------------------------------------------------------------
for option, value, expected in (('--pulse', '0', "'0'"), ('--pulse', '-0.4', '-0.4'),
                                ('--pulse', 'nan', 'nan'), ('--duration', '0', "'0'"),
                                ('--duration', 'inf', 'inf'), ('--duration', '1e300', '1e+300'),
                                ('--duration', '-60', '-60'), ('--dt', '0', "'0'"),
                                ('--dt', 'nan', 'nan'), ('--dt', '1e-300', 'steps'),
                                ('--torque', 'nan', 'nan')):
    argv = [PLANT, '--out', 'out', option, value] + (['0', '0'] if option == '--torque' else [])
    add(f'response{option}-{value}', 'apcs-plant-response', argv, option, expected)
add('response-pulse-shorter-than-dt', 'apcs-plant-response',
    [PLANT, '--out', 'out', '--pulse', '1e-4', '--dt', '1e-3'], '--pulse', '--dt')
add('response-duration-shorter-than-dt', 'apcs-plant-response',
    [PLANT, '--out', 'out', '--duration', '1e-4', '--pulse', '1e-3', '--dt', '1e-3'],
    '--duration', '--dt')
add('response-out-is-a-file', 'apcs-plant-response',
    lambda f: [PLANT, '--out', _a_file(f)], '--out', 'not a folder')
add('response-out-unwritable', 'apcs-plant-response', [PLANT, '--out', UNWRITABLE], '--out',
    '/proc')
add('response-plant-is-a-folder', 'apcs-plant-response', lambda f: [str(f), '--out', 'out'],
    'argument plant', 'directory')

# -- apcs-acs-design --------------------------------------------------------------------------
add('acs-design-params-missing', 'apcs-acs-design', [ETS6, '--params', 'nothing.yaml'],
    '--params', 'nothing.yaml')
add('acs-design-params-folder', 'apcs-acs-design', lambda f: [ETS6, '--params', str(f)],
    '--params', 'directory')
add('acs-design-params-bad-package', 'apcs-acs-design',
    [ETS6, '--params', 'package://apcs_no_such_package/acs.yaml'], '--params',
    'apcs_no_such_package')
add('acs-design-angle-nan', 'apcs-acs-design', [ETS6, '--paddle-angles', 'nan'],
    '--paddle-angles', 'nan')
add('acs-design-angle-text', 'apcs-acs-design', [ETS6, '--paddle-angles', 'ninety'],
    '--paddle-angles', 'ninety')
add('acs-design-plot-wrong-extension', 'apcs-acs-design', [ETS6, '--plot', 'loops.csv'],
    '--plot', 'loops.csv')
add('acs-design-plot-missing-folder', 'apcs-acs-design', [ETS6, '--plot', 'no/dir/loops.png'],
    '--plot', 'does not exist')
add('acs-design-drive-unknown', 'apcs-acs-design', [ETS6, '--drive', 'loose'], '--drive',
    'loose')
add('acs-design-plant-missing', 'apcs-acs-design', ['ets7.yaml'], 'ets7.yaml')

# -- apcs-adcs-design -------------------------------------------------------------------------
add('adcs-design-plant-folder', 'apcs-adcs-design', lambda f: ['--plant', str(f)], '--plant',
    'directory')
add('adcs-design-params-missing', 'apcs-adcs-design', ['--params', 'nope.yaml'], '--params',
    'nope.yaml')
add('adcs-design-json-is-a-folder', 'apcs-adcs-design', lambda f: ['--json', str(f)], '--json',
    'directory')
add('adcs-design-json-wrong-extension', 'apcs-adcs-design', ['--json', 'report.md'], '--json',
    'report.md')
add('adcs-design-json-under-a-file', 'apcs-adcs-design',
    lambda f: ['--json', _a_file(f) + '/report.json'], '--json', 'not a folder')
add('adcs-design-plot-is-a-file', 'apcs-adcs-design', lambda f: ['--plot', _a_file(f)],
    '--plot', 'not a folder')
add('adcs-design-plot-unwritable', 'apcs-adcs-design', ['--plot', UNWRITABLE], '--plot', '/proc')

# -- apcs-fe (arguments; the FE files themselves: corpus/fe.py) -------------------------------
FLEX = '--origin 0 0 0 --name boom'.split()
add('fe-no-command', 'apcs-fe', [], 'command')
add('fe-unknown-command', 'apcs-fe', ['import-abaqus', 'x.inp'], 'import-abaqus')
add('fe-flex-missing', 'apcs-fe', ['import-flex42', 'Flex_none.txt', *FLEX], 'Flex_none.txt')
add('fe-flex-origin-nan', 'apcs-fe', lambda f: ['import-flex42', _a_file(f), '--origin', '0',
                                                'nan', '0', '--name', 'b'], '--origin', 'nan')
add('fe-flex-origin-short', 'apcs-fe', lambda f: ['import-flex42', _a_file(f), '--origin', '0',
                                                  '0', '--name', 'b'], '--origin')
add('fe-flex-name-empty', 'apcs-fe', lambda f: ['import-flex42', _a_file(f), '--origin', '0',
                                                '0', '0', '--name', ''], '--name')
add('fe-flex-mass-negative', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--mass', '-2'], '--mass', '-2')
add('fe-flex-mass-zero', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--mass', '0'], '--mass', "'0'")
add('fe-flex-damping-one', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--damping', '1'], '--damping', '[0, 1)')
add('fe-flex-damping-negative', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--damping', '-0.01'], '--damping', '-0.01')
add('fe-flex-dcm-inf', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--dcm', *'1 0 0 0 1 0 0 0 inf'.split()],
    '--dcm', 'inf')
add('fe-flex-node-mass-matrix-extension', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--node-mass-matrix', _a_file(f, 'm.csv')],
    '--node-mass-matrix', '.npy')
add('fe-flex-nodes-folder', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--nodes', str(f)], '--nodes', 'directory')
add('fe-flex-out-wrong-extension', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--out', 'boom.txt'], '--out', '.yaml')
add('fe-flex-out-missing-folder', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--out', 'no/such/boom.yaml'], '--out',
    'does not exist')
add('fe-flex-kind-unknown', 'apcs-fe',
    lambda f: ['import-flex42', _a_file(f), *FLEX, '--kind', 'antenna'], '--kind', 'antenna')
NASTRAN = ['--interface', '1', *FLEX]
add('fe-nastran-deck-missing', 'apcs-fe', lambda f: ['import-nastran', 'none.bdf', _a_file(f),
                                                     *NASTRAN], 'none.bdf')
add('fe-nastran-op2-folder', 'apcs-fe', lambda f: ['import-nastran', _a_file(f), str(f),
                                                   *NASTRAN], 'argument op2', 'directory')
add('fe-nastran-modes-zero', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--modes', '0'],
    '--modes', "'0'")
add('fe-nastran-modes-fraction', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--modes', '2.5'],
    '--modes', '2.5')
add('fe-nastran-max-frequency-negative', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--max-frequency',
               '-5'], '--max-frequency', '-5')
add('fe-nastran-mass-fraction-above-one', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--mass-fraction',
               '1.5'], '--mass-fraction', '1.5')
add('fe-nastran-mass-fraction-zero', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--mass-fraction',
               '0'], '--mass-fraction', "'0'")
add('fe-nastran-tip-negative', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--tip', '-3'],
    '--tip', '-3')
add('fe-nastran-shapes-out-extension', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--shapes-out',
               'shapes.npy'], '--shapes-out', '.npz')
add('fe-nastran-mass-missing', 'apcs-fe',
    lambda f: ['import-nastran', _a_file(f), _a_file(f, 'r.op2'), *NASTRAN, '--mass',
               'MGG.op4'], '--mass', 'MGG.op4')
add('fe-ccx-damping-nan', 'apcs-fe', ['import-ccx', 'job', *FLEX, '--damping', 'nan'],
    '--damping', 'nan')
add('fe-export-plant-missing', 'apcs-fe', ['export-flex42', 'none.yaml', '--appendage', 'a',
                                           '--out', 'Flex_a.txt'], 'none.yaml')
add('fe-export-out-folder', 'apcs-fe', lambda f: ['export-flex42', ETS6, '--appendage', 'a',
                                                  '--out', str(f)], '--out', 'directory')
add('fe-export-appendage-empty', 'apcs-fe', ['export-flex42', ETS6, '--appendage', ' ',
                                             '--out', 'Flex_a.txt'], '--appendage')

# -- apcs-reproduce ---------------------------------------------------------------------------
add('reproduce-out-is-a-file', 'apcs-reproduce', lambda f: ['--out', _a_file(f)], '--out',
    'not a folder')
add('reproduce-out-unwritable', 'apcs-reproduce', ['--out', UNWRITABLE], '--out', '/proc')
add('reproduce-out-empty', 'apcs-reproduce', ['--out', ''], '--out')
add('reproduce-only-unknown', 'apcs-reproduce', ['--out', 'r', '--only', 'fig6'], '--only',
    'fig6')
add('reproduce-only-comma', 'apcs-reproduce', ['--out', 'r', '--only', ','], '--only')
add('reproduce-no-out', 'apcs-reproduce', ['--quick'], '--out')

# -- apcs-dds-profile -------------------------------------------------------------------------
PEERS = ['--peers', '10.0.0.1,10.0.0.2']
add('dds-profile-address-text', 'apcs-dds-profile', ['--address', 'host1', *PEERS], '--address',
    'host1')
add('dds-profile-address-out-of-range', 'apcs-dds-profile', ['--address', '10.0.0.300', *PEERS],
    '--address', '10.0.0.300')
add('dds-profile-address-empty', 'apcs-dds-profile', ['--address', '', *PEERS], '--address')
add('dds-profile-address-multicast', 'apcs-dds-profile', ['--address', '239.255.0.1', *PEERS],
    '--address', '239.255.0.1')
add('dds-profile-address-unspecified', 'apcs-dds-profile', ['--address', '0.0.0.0', *PEERS],
    '--address', '0.0.0.0')
add('dds-profile-peers-empty-entry', 'apcs-dds-profile',
    ['--address', '10.0.0.1', '--peers', '10.0.0.1,,10.0.0.2'], '--peers')
add('dds-profile-peers-ipv6', 'apcs-dds-profile', ['--address', '10.0.0.1', '--peers', '::1'],
    '--peers', '::1')
add('dds-profile-output-folder', 'apcs-dds-profile',
    lambda f: ['--address', '10.0.0.1', *PEERS, '--output', str(f)], '--output', 'directory')
add('dds-profile-output-extension', 'apcs-dds-profile',
    ['--address', '10.0.0.1', *PEERS, '--output', 'host1.yaml'], '--output', '.xml')
add('dds-profile-output-unwritable', 'apcs-dds-profile',
    ['--address', '10.0.0.1', *PEERS, '--output', UNWRITABLE + '.xml'], '--output', '/proc')

# -- apcs-campaign (its arguments; the campaign file: corpus/campaign.py) ---------------------
add('campaign-workers-negative', 'apcs-campaign', [CAMPAIGN, '--workers', '-1'], '--workers',
    '-1')
add('campaign-workers-huge', 'apcs-campaign', [CAMPAIGN, '--workers', '100000'], '--workers',
    '100000')
add('campaign-workers-text', 'apcs-campaign', [CAMPAIGN, '--workers', 'all'], '--workers', 'all')
add('campaign-keep-bags-negative', 'apcs-campaign', [CAMPAIGN, '--keep-bags', '-3'],
    '--keep-bags', '-3')
add('campaign-scheduler-not-a-url', 'apcs-campaign', [CAMPAIGN, '--scheduler', 'notaurl'],
    '--scheduler', 'notaurl')
add('campaign-scheduler-no-port', 'apcs-campaign', [CAMPAIGN, '--scheduler', 'tcp://host'],
    '--scheduler', 'tcp://host')
add('campaign-scheduler-port-range', 'apcs-campaign',
    [CAMPAIGN, '--scheduler', 'tcp://127.0.0.1:70000'], '--scheduler', '70000')
add('campaign-out-is-a-file', 'apcs-campaign', lambda f: [CAMPAIGN, '--out', _a_file(f)],
    '--out', 'not a folder')
add('campaign-out-unwritable', 'apcs-campaign', [CAMPAIGN, '--out', UNWRITABLE], '--out',
    '/proc')
add('campaign-engine-unknown', 'apcs-campaign', [CAMPAIGN, '--engine', 'dds'], '--engine', 'dds')

# -- bag tools' arguments other than the bag (the bags themselves: corpus/bag.py) -------------
add('analyze-start-nan', 'apcs-analyze', ['bag', '--start', 'nan'], '--start', 'nan')
add('analyze-end-before-start', 'apcs-analyze', ['bag', '--start', '5', '--end', '1'], '--end',
    '--start')
add('analyze-namespace-space', 'apcs-analyze', ['bag', '--namespace', '/a b'], '--namespace',
    '/a b')
add('analyze-namespace-relative', 'apcs-analyze', ['bag', '--namespace', 'apcs'], '--namespace',
    'apcs')
add('analyze-out-is-a-file', 'apcs-analyze', lambda f: ['bag', '--out', _a_file(f)], '--out',
    'not a folder')
add('analyze-plant-missing', 'apcs-analyze', ['bag', '--plant', 'plant.yaml'], '--plant',
    'plant.yaml')
add('pointing-out-unwritable', 'apcs-pointing', ['bag', '--out', UNWRITABLE], '--out', '/proc')
add('pointing-namespace-empty', 'apcs-pointing', ['bag', '--namespace', ''], '--namespace')
add('salvage-broken-missing', 'apcs-bag-salvage', ['no-bag', 'out'], 'broken', 'no-bag')
add('salvage-output-exists', 'apcs-bag-salvage', lambda f: [str(f), str(f)], 'output', 'exists')
add('salvage-output-missing-parent', 'apcs-bag-salvage',
    lambda f: [str(f), 'no/such/salvaged'], 'output', 'does not exist')
add('replay-rate-nan', 'apcs-replay', ['bag', '--rate', 'nan'], '--rate', 'nan')
add('replay-rate-negative', 'apcs-replay', ['bag', '--rate', '-2'], '--rate', '-2')
add('replay-rate-inf', 'apcs-replay', ['bag', '--rate', 'inf'], '--rate', 'inf')
add('replay-topics-only-commas', 'apcs-replay', ['bag', '--topics', ',,'], '--topics')
add('replay-topics-relative', 'apcs-replay', ['bag', '--topics', 'clock'], '--topics', 'clock')
add('replay-remap-no-target', 'apcs-replay', ['bag', '--remap', '/clock:='], '--remap', '/clock')
add('replay-remap-bad-name', 'apcs-replay', ['bag', '--remap', '/clock:=bad name'], '--remap',
    'bad name')
