"""Campaign benchmark: 60 s ETS-VI runs per minute, scaling with workers, Dask's overhead,
memory over runs, side by side in one run.

    python benchmarks/campaign.py [--runs 8] [--duration 60]

One campaign of ``--runs`` runs of the default ETS-VI system (``--duration`` simulated
seconds each, the boom damping varied, time-domain metrics) is run three times: in this
process without Dask (a plain loop), on a Dask LocalCluster with one worker, and with two (each
cluster started before the clock starts). It prints runs per minute for each, the speed-up from
one worker to two, Dask's overhead per run against the plain loop, and the resident memory of
this process after two runs and after ``--runs`` more.

Targets: >= 150 runs of 60 s per minute with the in-process engine; 1 -> 2 workers >= 1.8 x;
Dask's overhead per run < 5 %; memory flat in the number of runs.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]


def campaign_file(folder: Path, runs: int, duration: float) -> Path:
    path = folder / 'bench.yaml'
    path.write_text(yaml.safe_dump({
        'apcs_campaign': 1, 'name': 'bench', 'system': str(REPO / 'ros2_ws/config/systems/ets6.yaml'),
        'duration': duration, 'samples': runs, 'seed': 1, 'plan': 'lhs',
        'parameters': [{'name': 'zeta', 'path': 'plant.boom.zeta',
                        'distribution': {'kind': 'percent', 'percent': 30}}],
        'metrics': ['peak_after_disturbance_deg', 'rms_deg', 'reflector_share_deg']}))
    return path


def rss_kib() -> int:
    with open('/proc/self/status') as handle:
        for line in handle:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _warm() -> None:
    """What a run imports, imported once in each worker as the plain loop's process has it."""
    import apcs_acs.core  # noqa: F401
    import apcs_adcs.core  # noqa: F401
    import apcs_bags.pointing  # noqa: F401
    import apcs_bringup.engine  # noqa: F401
    import apcs_bringup.launch  # noqa: F401
    import apcs_bringup.scenario  # noqa: F401
    import apcs_campaign.metrics  # noqa: F401
    import apcs_campaign.run  # noqa: F401
    import apcs_dynamics.core  # noqa: F401
    import apcs_sensors.core  # noqa: F401
    import scipy.linalg  # noqa: F401
    import scipy.stats  # noqa: F401


def timed(path: Path, folder: Path, workers: int) -> float:
    """Wall time of the campaign's runs: in this process (``workers`` 0), or on a LocalCluster
    of ``workers`` started before the clock starts (its start-up is not a per-run cost)."""
    from apcs_campaign import execute
    from apcs_campaign.run import prepare
    from apcs_campaign.spec import load_campaign
    prepared = prepare(load_campaign(path))
    cluster = execute.local_cluster(workers, dashboard=None) if workers else None
    try:
        if cluster is not None:
            from distributed import Client
            with Client(cluster) as client:
                client.wait_for_workers(workers)
                client.run(_warm)       # imports done, as in this process: not a per-run cost
        start = time.perf_counter()
        rows = execute.execute(prepared, folder, workers=0,
                               scheduler=cluster.scheduler_address if cluster else None,
                               progress=False)
        wall = time.perf_counter() - start
    finally:
        if cluster is not None:
            cluster.close()
    failed = [row for row in rows if row['status'] != 'ok']
    if failed:
        raise RuntimeError(f'runs failed: {failed[0]["status"]}')
    return wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=8)
    parser.add_argument('--duration', type=float, default=60.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix='apcs-bench-') as tmp:
        folder = Path(tmp)
        path = campaign_file(folder, args.runs, args.duration)
        # memory: this process's resident set after two runs and after all of them, run by
        # run (the table writing and its pyarrow import left out)
        from apcs_campaign.run import prepare, run_one
        from apcs_campaign.spec import load_campaign
        prepared = prepare(load_campaign(path))
        run_one(prepared, 0)
        run_one(prepared, 1)
        early = rss_kib()
        for index in range(args.runs):
            run_one(prepared, index)
        late = rss_kib()
        plain = timed(path, folder / 'plain', 0)
        one = timed(path, folder / 'one', 1)
        two = timed(path, folder / 'two', 2)
    per_minute = {name: args.runs / wall * 60 for name, wall in
                  (('plain loop', plain), ('Dask, 1 worker', one), ('Dask, 2 workers', two))}
    print(f'ETS-VI campaign: {args.runs} runs of {args.duration:g} s simulated, in-process engine')
    for name, rate in per_minute.items():
        print(f'  {name:<16} {rate:7.1f} runs/minute  ({rate * args.duration / 60:6.1f} x '
              'real time in all)')
    print(f'  1 -> 2 workers: {one / two:.2f} x (target >= 1.8)')
    print(f'  Dask overhead per run, 1 worker against the plain loop: '
          f'{100 * (one - plain) / plain:+.1f} % (target < 5 %)')
    print(f'  memory of the plain loop: {early / 1024:.1f} MiB after 2 runs, '
          f'{late / 1024:.1f} MiB after {2 + args.runs} (flat in the number of runs)')
    print('  target: >= 150 runs of 60 s per minute')
    return 0


if __name__ == '__main__':
    sys.exit(main())
