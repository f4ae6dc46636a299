"""Campaigns (apcs_campaign): the file checks, the sampling plans, how a sample changes the
plant (against apcs_adcs.design.boom_variant, the Table 3 reference), the runs' metrics
(against apcs-pointing on a recorded run), results that are the same whatever the workers,
resume after a kill, a failing run, the servers on 127.0.0.1 only, an existing Dask cluster
with a worker killed mid-run."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from apcs_campaign import apply, execute
from apcs_campaign.run import prepare, run_one
from apcs_campaign.sampling import run_seed, samples, unit_samples
from apcs_campaign.spec import CampaignError, load_campaign, parse_campaign
from launching import REPO
from launching import BIN

SYSTEM = REPO / 'ros2_ws/config/systems/ets6.yaml'


def campaign_file(tmp_path: Path, name: str = 'c.yaml', **fields) -> Path:
    data = {'apcs_campaign': 1, 'name': 'test', 'system': str(SYSTEM), 'duration': 2.0,
            'samples': 4, 'seed': 3, 'plan': 'lhs',
            'parameters': [{'name': 'zeta', 'path': 'plant.boom.zeta',
                            'distribution': {'kind': 'percent', 'percent': 30}},
                           {'name': 'rf_noise', 'path': 'sensors.rf.noise',
                            'distribution': {'kind': 'uniform', 'low': 1e-6, 'high': 3e-6}}],
            'metrics': ['peak_deg', 'rms_deg']}
    data.update(fields)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def refused(tmp_path, match, **fields):
    with pytest.raises(CampaignError, match=match):
        prepare(load_campaign(campaign_file(tmp_path, **fields)))


# -- the file ---------------------------------------------------------------------------------
def test_every_key_and_value_is_checked_before_any_run(tmp_path):
    refused(tmp_path, r"unexpected key\(s\) \['sample'\]", sample=3)
    refused(tmp_path, r'samples: got 0, expected an integer 1-1,000,000', samples=0)
    refused(tmp_path, r'samples: got 1000001, expected an integer 1-1,000,000',
            samples=10**6 + 1)
    refused(tmp_path, r"plan: got 'sobol'", plan='sobol')
    refused(tmp_path, r"unknown metric 'peak'", metrics=['peak'])
    refused(tmp_path, r"'peak_deg' comes from the run, and duration is 0", duration=0.0)


def one(path, distribution):
    return [{'name': 'x', 'path': path, 'distribution': distribution}]


def test_a_path_that_names_nothing_is_refused_naming_the_key(tmp_path):
    refused(tmp_path, r"parameters\[0\].path 'plant.boom.zeeta'.*no key 'boom'",
            parameters=one('plant.boom.zeeta', {'kind': 'percent', 'percent': 10}))
    refused(tmp_path, r"no element named 'reflector' \(names: \['paddle_north'",
            parameters=one('plant.appendages.reflector.damping',
                           {'kind': 'percent', 'percent': 10}))
    refused(tmp_path, r"node 'sensors' has no parameter 'rf.noize'; did you mean 'rf.noise'",
            parameters=one('sensors.rf.noize', {'kind': 'percent', 'percent': 10}))
    refused(tmp_path, r"'acss' is not plant, scenario or a node",
            parameters=one('acss.kp', {'kind': 'percent', 'percent': 10}))


def test_a_distribution_that_can_leave_the_allowed_range_is_refused(tmp_path):
    refused(tmp_path, r'a normal distribution is unbounded, and damping must be a damping '
            r'ratio in \[0, 1\)',
            parameters=one('plant.appendages.main_reflector.damping',
                           {'kind': 'normal', 'mean': 1.0, 'std': 0.1, 'relative': True}))
    refused(tmp_path, r'mass must be a mass > 0',
            parameters=one('plant.appendages.main_reflector.mass',
                           {'kind': 'percent', 'percent': 150}))
    refused(tmp_path, r'frequencies must be a frequency > 0',
            parameters=one('plant.subreflector.boom.frequencies',
                           {'kind': 'uniform', 'low': -1.0, 'high': 1.0, 'relative': True}))
    refused(tmp_path, r'zeta must be a damping ratio in \[0, 1\)',
            parameters=one('plant.boom.zeta', {'kind': 'uniform', 'low': 0.5, 'high': 1.5}))
    # a truncated normal inside the range is accepted
    prepare(load_campaign(campaign_file(tmp_path, parameters=one(
        'plant.appendages.main_reflector.damping',
        {'kind': 'truncnormal', 'mean': 1.0, 'std': 0.2, 'low': 0.5, 'high': 1.5,
         'relative': True}))))


def test_the_grid_plan_needs_levels_and_runs_their_full_factorial(tmp_path):
    refused(tmp_path, r'levels: got None; the grid plan needs', plan='grid')
    path = campaign_file(tmp_path, plan='grid', parameters=[
        {'name': 'a', 'path': 'plant.boom.zeta',
         'distribution': {'kind': 'percent', 'percent': 20, 'levels': 3}},
        {'name': 'b', 'path': 'sensors.rf.noise',
         'distribution': {'kind': 'list', 'values': [1e-6, 2e-6]}}])
    data = yaml.safe_load(path.read_text())
    del data['samples']
    campaign = parse_campaign(data, path)
    assert campaign.samples == 6
    assert [(round(s['a'], 12), s['b']) for s in samples(campaign)] == [
        (0.8, 1e-6), (0.8, 2e-6), (1.0, 1e-6), (1.0, 2e-6), (1.2, 1e-6), (1.2, 2e-6)]


# -- sampling ---------------------------------------------------------------------------------
def test_a_latin_hypercube_puts_one_draw_in_each_stratum_of_each_parameter(tmp_path):
    campaign = load_campaign(campaign_file(tmp_path, samples=50))
    units = unit_samples(campaign)
    for column in units.T:
        assert sorted(np.floor(column * 50).astype(int)) == list(range(50))
    assert samples(campaign) == samples(load_campaign(campaign_file(tmp_path, samples=50)))
    draws = [s['zeta'] for s in samples(campaign)]
    assert 0.7 <= min(draws) and max(draws) <= 1.3


def test_a_run_seed_depends_on_the_campaign_seed_and_the_run_only(tmp_path):
    campaign = load_campaign(campaign_file(tmp_path))
    other = load_campaign(campaign_file(tmp_path, seed=4))
    assert [run_seed(campaign, i) for i in range(5)] == [run_seed(campaign, i) for i in range(5)]
    assert len({run_seed(campaign, i) for i in range(100)}) == 100
    assert run_seed(campaign, 0) != run_seed(other, 0)


# -- applying a sample ------------------------------------------------------------------------
def test_the_boom_trio_changes_the_plant_as_the_table3_reference_does(tmp_path):
    from apcs_adcs.design import TABLE3, boom_variant
    path = campaign_file(tmp_path, parameters=[
        {'name': n, 'path': f'plant.boom.{n}', 'distribution': {'kind': 'percent', 'percent': 50}}
        for n in ('zeta', 'slope', 'displacement')])
    campaign = load_campaign(path)
    prepared = prepare(campaign)
    assert prepared.nominal == {'zeta': [0.01, 0.01], 'slope': [-0.157, -0.157],
                                'displacement': [0.06, 0.06]}
    worst = TABLE3[1]          # zeta 0.007, Phi'_AS -0.204, Phi_AS 0.078
    sample = {'zeta': worst.zeta / 0.01, 'slope': worst.slope / -0.157,
              'displacement': worst.displacement / 0.06}
    config = apply.configure(campaign, prepared.base, prepared.nominal, sample, None)
    reference = boom_variant(prepared.base.plant, worst)
    for key in ('damping', 'tip_rotation', 'tip_translation'):
        np.testing.assert_allclose(config.plant['subreflector']['boom'][key]['value'],
                                   reference['subreflector']['boom'][key]['value'], rtol=1e-12)


def test_the_linear_metrics_are_zero_change_at_nominal_and_match_table3(tmp_path):
    from apcs_adcs.design import TABLE3, table3
    from apcs_adcs.params import load_params_file
    path = campaign_file(tmp_path, duration=0.0, metrics=['adcs_gain_change_db',
                                                          'boom_margin_db'],
                         plan='grid', parameters=[
                             {'name': 'zeta', 'path': 'plant.boom.zeta',
                              'distribution': {'kind': 'list', 'values': [1.0, 0.7],
                                               'relative': True}},
                             {'name': 'slope', 'path': 'plant.boom.slope',
                              'distribution': {'kind': 'list', 'relative': True,
                                               'values': [1.0, -0.204 / -0.157]}},
                             {'name': 'displacement', 'path': 'plant.boom.displacement',
                              'distribution': {'kind': 'list', 'relative': True,
                                               'values': [1.0, 0.078 / 0.06]}}])
    data = yaml.safe_load(path.read_text())
    del data['samples']
    prepared = prepare(parse_campaign(data, path))
    rows = [run_one(prepared, i) for i in (0, 7)]          # nominal, and Table 3's worst case
    assert rows[0]['status'] == 'ok' and abs(rows[0]['adcs_gain_change_db']) < 1e-12
    expected = table3(prepared.base.plant, load_params_file(
        REPO / 'src/apcs_adcs/config/adcs.yaml'), cases=TABLE3[:2])
    worst = [r for r in expected if r.case == 'worst case']
    assert rows[1]['adcs_gain_change_db'] == pytest.approx(max(r.change_db for r in worst),
                                                           abs=1e-9)
    assert rows[1]['boom_margin_db'] == pytest.approx(min(r.margin_db for r in worst), abs=1e-9)


def test_the_run_metrics_equal_apcs_pointing_on_the_same_run_recorded(tmp_path):
    from apcs_bags.pointing import load_series, pointing_figures
    path = campaign_file(tmp_path, duration=12.0, samples=1,
                         metrics=['peak_deg', 'rms_deg', 'peak_after_disturbance_deg',
                                  'step_settling_s', 'reflector_share_deg'])
    prepared = prepare(load_campaign(path))
    row = run_one(prepared, 0)
    again = run_one(prepared, 0, record=tmp_path / 'bag')
    assert row['status'] == 'ok' and again['status'] == 'ok'
    figures = pointing_figures(load_series(tmp_path / 'bag'))
    assert row['peak_deg'] == figures['peak_error_deg'] == again['peak_deg']
    assert row['rms_deg'] == figures['rms_error_deg']
    assert row['peak_after_disturbance_deg'] == max(d['peak_error_deg']
                                                    for d in figures['disturbances'])
    assert row['step_settling_s'] == figures['steps'][0]['settling_time_s']
    assert 0 < row['reflector_share_deg'] < 0.001


# -- execution --------------------------------------------------------------------------------
def table(folder: Path) -> list[list[str]]:
    with open(folder / 'results.csv', newline='') as handle:
        return list(csv.reader(handle))


def test_the_table_is_the_same_bit_for_bit_whatever_the_number_of_workers(tmp_path):
    path = campaign_file(tmp_path, samples=6)
    prepared = prepare(load_campaign(path))
    execute.execute(prepared, tmp_path / 'alone', workers=0, progress=False)
    execute.execute(prepare(load_campaign(path)), tmp_path / 'two', workers=2, progress=False)
    first = (tmp_path / 'alone' / 'results.csv').read_bytes()
    assert first == (tmp_path / 'two' / 'results.csv').read_bytes()
    import pyarrow.parquet as pq
    assert pq.read_table(tmp_path / 'alone' / 'results.parquet').equals(
        pq.read_table(tmp_path / 'two' / 'results.parquet'))
    rows = table(tmp_path / 'alone')
    assert len(rows) == 7 and all(row[rows[0].index('status')] == 'ok' for row in rows[1:])


def test_a_campaign_killed_half_way_resumes_and_recomputes_nothing_that_finished(tmp_path):
    path = campaign_file(tmp_path, samples=8, duration=4.0)
    out = tmp_path / 'out'
    command = [str(BIN / 'apcs-campaign'), str(path), '--out', str(out), '--workers', '0',
               '--quiet']
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    journal = out / 'runs.jsonl'
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    before = journal.read_text().splitlines()
    done = [json.loads(line)['key'] for line in before if line.strip().endswith('}')]
    assert 3 <= len(done) < 8
    result = subprocess.run(command + ['--resume'], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    keys = [json.loads(line)['key'] for line in journal.read_text().splitlines()
            if line.strip().endswith('}')]
    assert sorted(keys) == sorted(set(keys)) and len(keys) == 8     # each run once
    assert keys[:len(done)] == done                                  # the finished kept
    execute.execute(prepare(load_campaign(path)), tmp_path / 'whole', workers=0, progress=False)
    assert (out / 'results.csv').read_bytes() == (tmp_path / 'whole' / 'results.csv').read_bytes()
    again = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert again.returncode == 2 and '--resume continues it' in again.stderr


def test_a_failing_run_gets_a_row_saying_why_and_the_campaign_goes_on(tmp_path):
    path = campaign_file(tmp_path, plan='random', samples=4, parameters=[
        {'name': 'inertia', 'path': 'plant.subreflector.inertia',
         'distribution': {'kind': 'list', 'values': [1.0, -1.0], 'relative': True}}])
    out = tmp_path / 'out'
    result = subprocess.run([str(BIN / 'apcs-campaign'), str(path), '--out', str(out),
                             '--workers', '0', '--quiet'], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 1, result.stdout + result.stderr
    rows = table(out)
    status = [row[rows[0].index('status')] for row in rows[1:]]
    draws = [float(row[rows[0].index('inertia')]) for row in rows[1:]]
    assert {s for s, d in zip(status, draws) if d > 0} == {'ok'}
    failed = [s for s, d in zip(status, draws) if d < 0]
    assert failed and all(s.startswith('failed: ') and 'positive definite' in s for s in failed)
    report = (out / 'report.md').read_text()
    assert 'failed' in report and 'Traceback' not in result.stderr


def listening(pids) -> set[str]:
    import psutil
    addresses = set()
    for connection in psutil.net_connections(kind='inet'):
        if connection.status == psutil.CONN_LISTEN and connection.pid in pids:
            addresses.add(connection.laddr.ip)
    return addresses


def test_the_embedded_cluster_and_its_dashboard_listen_on_127_0_0_1_only():
    import psutil
    cluster = execute.local_cluster(2)
    try:
        me = psutil.Process()
        pids = {me.pid, *(child.pid for child in me.children(recursive=True))}
        assert len(pids) >= 3                     # this process and two worker processes
        assert cluster.dashboard_link.startswith('http://127.0.0.1:')
        assert listening(pids) == {'127.0.0.1'}
    finally:
        cluster.close()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def test_an_existing_cluster_runs_the_campaign_and_redoes_the_run_of_a_killed_worker(tmp_path):
    port, dashboard = free_port(), free_port()
    address = f'tcp://127.0.0.1:{port}'
    env = {**os.environ, 'PYTHONUNBUFFERED': '1'}
    scheduler = subprocess.Popen([str(BIN / 'dask'), 'scheduler', '--host', '127.0.0.1',
                                  '--port', str(port), '--dashboard-address',
                                  f'127.0.0.1:{dashboard}'], env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # --no-dashboard would still leave the worker listening on 0.0.0.0 (seen with dask
    # 2026.11.0): the dashboard is given an address on 127.0.0.1 instead
    workers = [subprocess.Popen([str(BIN / 'dask'), 'worker', address, '--host', '127.0.0.1',
                                 '--nthreads', '1', '--nworkers', '1', '--dashboard-address',
                                 '127.0.0.1:0', '--no-nanny'], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
               for _ in range(2)]
    try:
        from distributed import Client
        with Client(address, timeout='60s') as client:
            client.wait_for_workers(2, timeout=60)
        pids = {scheduler.pid, *(w.pid for w in workers)}
        assert listening(pids) == {'127.0.0.1'}
        path = campaign_file(tmp_path, samples=8, duration=6.0)
        out = tmp_path / 'remote'
        campaign = subprocess.Popen([str(BIN / 'apcs-campaign'), str(path), '--out', str(out),
                                     '--scheduler', address, '--quiet'], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        journal = out / 'runs.jsonl'
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (
                journal.exists() and journal.read_text().strip()):
            time.sleep(0.05)
        workers[0].send_signal(signal.SIGKILL)        # mid-campaign: its run is redone
        output, _ = campaign.communicate(timeout=300)
        assert campaign.returncode == 0, output
    finally:
        for process in (*workers, scheduler):
            process.kill()
            process.wait(timeout=30)
    execute.execute(prepare(load_campaign(path)), tmp_path / 'local', workers=0, progress=False)
    assert (out / 'results.csv').read_bytes() == (tmp_path / 'local' / 'results.csv').read_bytes()


def test_runs_over_dds_composed_give_the_same_metrics_as_the_in_process_engine(tmp_path):
    path = campaign_file(tmp_path, samples=2, metrics=['peak_deg', 'rms_deg',
                                                       'reflector_share_deg'])
    inprocess = prepare(load_campaign(path))
    composed = prepare(load_campaign(campaign_file(tmp_path, 'composed.yaml', samples=2,
                                                   engine='composed', metrics=[
                                                       'peak_deg', 'rms_deg',
                                                       'reflector_share_deg'])))
    for index in range(2):
        a, b = run_one(inprocess, index), run_one(composed, index)
        assert a['status'] == b['status'] == 'ok', (a, b)
        assert b['engine'] == 'composed' and a['key'] != b['key']
        for metric in ('peak_deg', 'rms_deg', 'reflector_share_deg'):
            assert a[metric] == b[metric], metric


def test_scenario_and_node_paths_change_the_run_they_name(tmp_path):
    path = campaign_file(tmp_path, samples=2, parameters=[
        {'name': 'pulse_start', 'path': 'scenario.events[1].start',
         'distribution': {'kind': 'list', 'values': [8.0, 12.0]}},
        {'name': 'pulse', 'path': 'scenario.events[1].value',
         'distribution': {'kind': 'uniform', 'low': 0.5, 'high': 2.0, 'relative': True}},
        {'name': 'gyro_bias', 'path': 'sensors.gyro.bias',
         'distribution': {'kind': 'uniform', 'low': -1e-6, 'high': 1e-6}}])
    campaign = load_campaign(path)
    prepared = prepare(campaign)
    assert prepared.nominal['pulse_start'] == 10.0
    assert prepared.nominal['pulse'] == [1.0, 0.0, 0.0]
    sample = {'pulse_start': 12.0, 'pulse': 1.5, 'gyro_bias': 5e-7}
    config = apply.configure(campaign, prepared.base, prepared.nominal, sample, 99)
    event = config.scenario['events'][1]
    assert event['start'] == 12.0 and event['value'] == [1.5, 0.0, 0.0]
    assert prepared.base.scenario['events'][1]['start'] == 10.0     # the base is untouched
    assert config.overrides['sensors']['gyro.bias'] == 5e-7
    assert config.overrides['sensors']['earth.seed'] == 99           # each run its own noise
    assert config.overrides['sensors']['gyro.seed'] == 100


def test_the_table3_campaign_finishes_with_its_report(tmp_path):
    # the shipped file with 200 of its 1,000 samples (the rest as shipped: plan, parameters,
    # metrics, budgets, references), so that the suite spends 15 s here, not 70
    shipped = yaml.safe_load((REPO / 'ros2_ws/config/campaigns/table3.yaml').read_text())
    assert shipped['samples'] == 1000
    runs = 200
    spec = tmp_path / 'table3.yaml'
    spec.write_text(yaml.safe_dump({**shipped, 'samples': runs, 'system': str(
        (REPO / 'ros2_ws/config/campaigns' / shipped['system']).resolve())}))
    out = tmp_path / 'table3'
    result = subprocess.run([str(BIN / 'apcs-campaign'), str(spec), '--out', str(out),
                             '--workers', '2', '--quiet'], capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == 0, result.stdout + result.stderr
    rows = table(out)
    assert len(rows) == runs + 1 and {r[rows[0].index('status')] for r in rows[1:]} == {'ok'}
    summary = json.loads((out / 'report.json').read_text())
    change = summary['metrics']['adcs_gain_change_db']
    assert summary['runs'] == runs and change['min'] < change['P50'] < change['P95']
    assert 'paper worst case' in change['references']
    assert summary['metrics']['boom_margin_db']['meets_budget']['runs'] == runs
    for name in ('report.md', 'adcs_gain_change_db.png', 'boom_margin_db.png',
                 'results.parquet'):
        assert (out / name).exists(), name


def test_a_campaign_may_give_its_own_scenario(tmp_path):
    scenario = tmp_path / 'pulse.yaml'
    scenario.write_text(yaml.safe_dump({'apcs_scenario': 1, 'period': 0.01, 'events': [
        {'kind': 'pulse', 'topic': 'disturbance/torque', 'start': 0.5, 'duration': 0.2,
         'value': [0.5, 0.0, 0.0]}]}))
    path = campaign_file(tmp_path, samples=1, scenario=str(scenario),
                         metrics=['peak_after_disturbance_deg', 'step_settling_s'])
    prepared = prepare(load_campaign(path))
    assert prepared.base.scenario['events'][0]['start'] == 0.5
    row = run_one(prepared, 0)
    assert row['status'] == 'ok' and row['peak_after_disturbance_deg'] > 0
    assert row['step_settling_s'] is None                  # this scenario has no step
    refused(tmp_path, 'scenario: .* is not a file', scenario='none.yaml')
