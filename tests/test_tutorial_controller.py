"""docs/TUTORIAL_CONTROLLER.md, run from the page.

The page's marked blocks (```python file=PATH, ```yaml file=PATH, ```bash cmd=NAME) are
written to a scratch folder exactly as printed and its commands run there as printed, with
shorter ``--duration`` s, the venv's tools (its ``python3`` first on PATH, as the page's
``source .venv/bin/activate``) and a domain id of the tests' range. The reference is
independent of the page's code: the same scenario run with apcs' own adcs node, whose law the
page's controller restates. Every recorded stream but /diagnostics must agree with it value by
value within TOLERANCE of that value's peak over the run (the page says why: the two differ by
round-off, found about 1e-14), and the fault run must really saturate, hold and coast.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import os
import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from apcs_common.resources import share_directory
from launching import BIN, REPO, domain_id

PAGE = REPO / 'docs' / 'TUTORIAL_CONTROLLER.md'
# the installed default system (the source tree's, or an install space's when the suite runs
# against one: the page's package:// paths resolve there too)
DEFAULT_SYSTEM = share_directory('apcs_bringup') / 'config' / 'systems' / 'ets6.yaml'
BLOCK = re.compile(r'^```(\w+)[ \t]+(file|cmd)=(\S+)[ \t]*\n(.*?)^```[ \t]*$', re.M | re.S)
TOOLS = ('apcs-launch', 'apcs-pointing', 'apcs-analyze', 'python3', 'chmod')
TOLERANCE = 1e-9       # of each value's peak over the run (found: below 1e-12)
# 11 s: the step at 1 s and the disturbance at 10 s (0.4 s) in the default run; the saturated
# step, the dropout 4.0-5.5 s (1 s held, 0.5 s coasting) and the recovery in the fault run
DURATION_S = 11.0
TICKS = int(DURATION_S * 100)          # 100 Hz ticks before the last one (which may be missing)
SLOW = {'/apcs/acs/torque', '/apcs/sensors/attitude'}     # 10 Hz
ONCE = {'/tf_static'}     # the recorder writes the static frames once, at the start
FAULT_LIMIT = 0.0002                   # [N m] the page's torque limit of the fault run
STANDARD_PACKAGES = {'rclpy', 'geometry_msgs', 'sensor_msgs', 'std_msgs', 'diagnostic_msgs',
                     'rosgraph_msgs', 'builtin_interfaces'}


def page_blocks() -> dict[tuple[str, str], str]:
    """(kind, name) -> text of every marked block of the page."""
    blocks = {}
    for _, kind, name, text in BLOCK.findall(PAGE.read_text(encoding='utf-8')):
        assert (kind, name) not in blocks, f'{PAGE.name}: two blocks {kind}={name}'
        blocks[kind, name] = text
    return blocks


def command_lines(name: str) -> list[list[str]]:
    """The commands of the page's block cmd=NAME, each split as the shell would."""
    text = page_blocks()[('cmd', name)].replace('\\\n', ' ')
    commands = [shlex.split(line, comments=True) for line in text.splitlines()]
    return [c for c in commands if c]


def run(argv: list[str], cwd: Path, duration: float | None = None,
        timeout: float = 240) -> subprocess.CompletedProcess:
    """One of the page's commands in ``cwd``: its tool from this venv, ``--duration`` made
    ``duration`` (not longer than the page's), apcs-launch on a domain of the tests' range."""
    tool, *args = argv
    assert tool in TOOLS, f'{PAGE.name}: {tool!r} is not a tool the test knows ({TOOLS})'
    assert not any(a.startswith('/') for a in args), f'{argv}: the page uses absolute paths'
    if '--duration' in args and duration is not None:
        at = args.index('--duration') + 1
        assert float(args[at]) >= duration, f'{argv}: shorter than the test run'
        args[at] = repr(duration)
    if tool == 'python3':
        command = [sys.executable, *args]
    elif tool == 'chmod':
        command = argv
    else:
        command = [str(BIN / tool), *args]
    from apcs_common.environment import ensure_dds_environment
    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)
    ensure_dds_environment(env)
    env['PATH'] = os.pathsep.join([str(Path(sys.executable).parent), env.get('PATH', '')])
    for _ in range(5):
        domain = str(domain_id())
        try:
            result = subprocess.run(
                command + (['--domain-id', domain] if tool == 'apcs-launch' else []), cwd=cwd,
                env=env, capture_output=True, text=True, timeout=timeout,
                stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as exc:
            raise AssertionError(f'{argv} did not finish within {timeout} s:\n'
                                 f'{(exc.stdout or b"")[-4000:]!r}') from None
        # another run on this host (another test process) holds that domain: take the next
        if not (tool == 'apcs-launch' and result.returncode == 2
                and f'domain id {domain} is ' in result.stderr):
            break
    return result


def succeeded(result: subprocess.CompletedProcess) -> str:
    output = result.stdout + result.stderr
    assert result.returncode == 0, f'{result.args}: status {result.returncode}\n{output[-5000:]}'
    return output


def record_path(argv: list[str], cwd: Path) -> Path:
    return cwd / argv[argv.index('--record') + 1]


@pytest.fixture(scope='module')
def workspace(tmp_path_factory) -> Path:
    """The page's files written as printed, as at the root of a checkout (ros2_ws/ beside
    them: the page names the plant file there), made executable by the page's command."""
    root = tmp_path_factory.mktemp('tutorial')
    files = {name: text for (kind, name), text in page_blocks().items() if kind == 'file'}
    assert set(files) == {'my_adcs/my_adcs.py', 'my_adcs/my_system.yaml', 'my_adcs/compare.py'}
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding='utf-8')
    (root / 'ros2_ws').symlink_to(REPO / 'ros2_ws')
    for command in command_lines('setup'):
        succeeded(run(command, root))
    assert os.access(root / 'my_adcs' / 'my_adcs.py', os.X_OK)
    return root


@pytest.fixture(scope='module')
def runs(workspace) -> dict[str, tuple[Path, Path, subprocess.CompletedProcess]]:
    """'default' and 'faults': the page's run, its reference run (each shortened) and the
    page's comparison of the two. The two page runs go side by side, then the references."""
    (mine,) = command_lines('run')
    reference, compare = command_lines('reference')
    assert 'ets6' in reference and '--engine' in reference
    faults_mine, faults_reference, faults_compare = command_lines('faults')
    with ThreadPoolExecutor(2) as pool:
        for commands in ([mine, faults_mine], [reference, faults_reference]):
            for result in pool.map(lambda c: run(c, workspace, DURATION_S), commands):
                succeeded(result)
        compared = list(pool.map(lambda c: run(c, workspace), [compare, faults_compare]))
    return {'default': (record_path(mine, workspace), record_path(reference, workspace),
                        compared[0]),
            'faults': (record_path(faults_mine, workspace),
                       record_path(faults_reference, workspace), compared[1])}


@pytest.fixture(scope='module')
def default_runs(runs):
    return runs['default']


@pytest.fixture(scope='module')
def fault_runs(runs):
    return runs['faults']


# -- the comparison, independent of the page's compare.py --------------------------------------
def parts(value, exact: list, numbers: list) -> None:
    """Split a message into what must be equal (stamps, integers, names, labels) and its floats."""
    if dataclasses.is_dataclass(value):
        for field in dataclasses.fields(value):
            parts(getattr(value, field.name), exact, numbers)
    elif isinstance(value, np.ndarray):
        (numbers if value.dtype.kind == 'f' else exact).extend(value.ravel().tolist())
    elif isinstance(value, (list, tuple)):
        for item in value:
            parts(item, exact, numbers)
    elif isinstance(value, float):
        numbers.append(value)
    else:
        exact.append(value)


def streams(bag: Path) -> dict[str, tuple[list, np.ndarray]]:
    """topic -> (exact parts of each message, its floats as rows), /diagnostics left out."""
    from apcs_bags.bag import read_messages
    found: dict[str, tuple[list, list]] = {}
    for topic, _, msg in read_messages(bag):
        if topic == '/diagnostics':
            continue
        exact, numbers = [], []
        parts(msg, exact, numbers)
        rows = found.setdefault(topic, ([], []))
        rows[0].append(exact)
        rows[1].append(numbers)
    return {topic: (exact, np.array(numbers, dtype=float))
            for topic, (exact, numbers) in found.items()}


def differences(mine: Path, reference: Path) -> dict[str, float]:
    """topic -> the largest |mine - reference| of a value over its peak in the reference,
    over the ticks before the last (answers to the very last tick may not be recorded)."""
    a, b = streams(mine), streams(reference)
    assert set(a) == set(b), (sorted(a), sorted(b))
    worst = {}
    for topic in b:
        (exact_a, va), (exact_b, vb) = a[topic], b[topic]
        n = min(len(exact_a), len(exact_b))
        assert n >= (1 if topic in ONCE else TICKS // 10 if topic in SLOW else TICKS), (topic, n)
        assert exact_a[:n] == exact_b[:n], f'{topic}: stamps, names or layout differ'
        va, vb = va[:n], vb[:n]
        assert (np.isnan(va) == np.isnan(vb)).all(), f'{topic}: NaN on other ticks'
        finite = np.isfinite(vb)
        peak = np.where(finite, np.abs(vb), 0).max(axis=0, initial=0.0)
        gap = np.where(finite, np.abs(va - vb), 0).max(axis=0, initial=0.0)
        # a value that stays 0 in the reference: against the stream's largest peak
        scale = np.where(peak > 0, peak, max(peak.max(initial=0.0), 1e-300))
        worst[topic] = float((gap / scale).max(initial=0.0))
    return worst


def assert_same_run(mine: Path, reference: Path) -> None:
    worst = differences(mine, reference)
    above = {topic: value for topic, value in worst.items() if not value <= TOLERANCE}
    assert not above, f'streams differ from the adcs node by more than {TOLERANCE}: {above}'


def torques(bag: Path) -> tuple[np.ndarray, np.ndarray]:
    """(stamps [s], efforts (n, 2) by joint apm_az, apm_el) of adcs/torque."""
    from apcs_bags.bag import read_messages
    t, u = [], []
    for _, _, msg in read_messages(bag, ['/apcs/adcs/torque']):
        t.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        effort = dict(zip(msg.name, msg.effort))
        u.append([effort['apm_az'], effort['apm_el']])
    return np.array(t), np.array(u)


# -- the tests ---------------------------------------------------------------------------------
def test_the_controller_imports_rclpy_and_standard_messages_only(workspace):
    script = workspace / 'my_adcs' / 'my_adcs.py'
    text = script.read_text(encoding='utf-8')
    assert text.startswith('#!/usr/bin/env python3\n')
    top = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            top.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            top.add(node.module.split('.')[0])
    outside = top - STANDARD_PACKAGES - set(sys.stdlib_module_names)
    assert not outside, f'the page\'s controller imports {sorted(outside)}'
    assert 'rclpy' in top


def test_the_system_is_the_default_one_with_its_adcs_replaced(workspace):
    from apcs_bringup.system import load_system
    page = load_system(workspace / 'my_adcs' / 'my_system.yaml')
    default = load_system(DEFAULT_SYSTEM)
    assert (page.namespace, page.domain_id, page.on_node_exit, page.containers) == (
        default.namespace, default.domain_id, default.on_node_exit, default.containers)
    assert [n.name for n in page.nodes] == [n.name for n in default.nodes]
    for mine, ours in zip(page.nodes, default.nodes):
        if mine.name == 'adcs':
            assert Path(mine.executable) == workspace / 'my_adcs' / 'my_adcs.py'
            assert (mine.component, mine.core, mine.package) == ('', '', '')
        else:
            assert mine == ours, mine.name


def test_the_page_run_records_the_streams_of_the_adcs_node(default_runs):
    mine, reference, _ = default_runs
    _, torque = torques(reference)
    assert np.abs(torque).max() > 1e-4      # the step drives the loop: the law is exercised
    assert_same_run(mine, reference)


def test_the_page_comparison_script_tells_the_same_run_from_another(default_runs, fault_runs,
                                                                    workspace):
    _, _, same = default_runs
    assert succeeded(same).rstrip().endswith('the same run')
    _, compare = command_lines('reference')
    # the page's run against the fault run of the adcs node: as long, but another run
    other = run([*compare[:3], str(fault_runs[1].relative_to(workspace))], workspace)
    assert other.returncode == 1 and 'the same run' not in other.stdout, other.stdout


def test_the_page_judges_the_run_as_the_adcs_node_is_judged(default_runs, workspace):
    from apcs_bags.pointing import load_series, pointing_figures
    mine, reference, _ = default_runs
    commands = command_lines('judge')
    assert all(str(mine.relative_to(workspace)) in command for command in commands), commands
    with ThreadPoolExecutor(2) as pool:
        for result in pool.map(lambda c: run(c, workspace), commands):
            succeeded(result)
    figures = json.loads((workspace / 'out' / 'my_adcs' / 'pointing.json').read_text())
    expected = pointing_figures(load_series(reference))
    (step,), (expected_step,) = figures['steps'], expected['steps']
    assert step['settling_time_s'] == expected_step['settling_time_s'] < 4.0
    (disturbance,), (expected_disturbance,) = figures['disturbances'], expected['disturbances']
    assert disturbance['peak_error_deg'] == pytest.approx(expected_disturbance['peak_error_deg'],
                                                          rel=TOLERANCE)
    analysis = json.loads((workspace / 'out' / 'my_adcs' / 'analysis.json').read_text())
    (analysed,) = analysis['steps']
    assert analysed['settling_time_s'] == pytest.approx(expected_step['settling_time_s'])
    assert analysis['reflectors']['main_reflector']['within_budget'] is True   # --plant


def test_saturation_hold_and_coast_record_the_streams_of_the_adcs_node(fault_runs):
    mine, reference, compare = fault_runs
    t, torque = torques(reference)
    # the reference's behaviour in this run: the step saturates apm_el (beam x) at the limit,
    # the dropout 4.0-5.5 s holds the last torque for max_hold = 1 s, then coasts at zero
    assert np.isclose(np.abs(torque[:, 1]), FAULT_LIMIT, rtol=1e-12).sum() > 5
    held = (t > 4.0 + 1e-6) & (t < 5.0 - 1e-6)
    assert held.sum() > 90 and (torque[held] == torque[t < 4.0][-1]).all()
    assert np.abs(torque[t < 4.0][-1]).max() > 0
    coasting = (t > 5.0 + 1e-6) & (t < 5.5 - 1e-6)
    assert coasting.sum() > 40 and (torque[coasting] == 0).all()
    assert np.abs(torque[t > 5.5 + 1e-6]).max() > 0
    assert_same_run(mine, reference)
    assert succeeded(compare).rstrip().endswith('the same run')
