"""apcs-campaign: run a campaign file and write its table and report (docs/CAMPAIGN.md).

    apcs-campaign CAMPAIGN.yaml [--out DIR] [--workers N] [--scheduler tcp://HOST:PORT]
                                [--resume] [--engine inprocess] [--keep-bags K]

Writes into ``--out`` (default out/campaigns/<name>): runs.jsonl (every run as it finishes),
results.csv and results.parquet (one row per run), timing.csv, report.md, report.json, one PNG
per metric, and with ``--keep-bags K`` the bags of the K worst runs (bags/run-<n>), each run
again with recording (a run depends on its inputs only, so it is the same run).
Exit status 0 when every run finished, 1 when some failed (their rows say why), 2 for a
campaign file or an argument that cannot be run (one line naming it), 130 on Ctrl-C (the runs
done are in runs.jsonl: ``--resume`` goes on).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from urllib.parse import urlsplit

from apcs_common.cliargs import EXIT_INTERRUPTED, entry_point, nonnegative_int, output_folder
from apcs_common.errors import ApcsError

EXIT_FAILED_RUNS = 1
EXIT_USAGE = 2
MAX_WORKERS_PER_CPU = 4


def _workers(text: str) -> int:
    value = nonnegative_int(text)
    cpus = os.cpu_count() or 1
    if value > MAX_WORKERS_PER_CPU * cpus:
        raise argparse.ArgumentTypeError(
            f'{value}: expected at most {MAX_WORKERS_PER_CPU} per CPU ({cpus} CPUs here: '
            f'<= {MAX_WORKERS_PER_CPU * cpus}); more processes only share the same CPUs')
    return value


def _scheduler(text: str) -> str:
    """tcp://HOST:PORT or tls://HOST:PORT, the port in 1..65535."""
    expected = f'{text!r}: expected tcp://HOST:PORT (or tls://), PORT in 1..65535'
    parts = urlsplit(text)
    try:
        port = parts.port
    except ValueError:
        raise argparse.ArgumentTypeError(expected) from None
    if parts.scheme not in ('tcp', 'tls') or not parts.hostname or port is None or port == 0 \
            or parts.path or parts.query or parts.fragment:
        raise argparse.ArgumentTypeError(expected)
    return text


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='apcs-campaign', description=__doc__.split('\n')[0])
    p.add_argument('campaign', help='campaign file (YAML)')
    p.add_argument('--out', type=output_folder,
                   help='output folder (default out/campaigns/<name>)')
    p.add_argument('--workers', type=_workers,
                   help='Dask worker processes on this machine (default: one per CPU); 0: run '
                        'in this process, without Dask')
    p.add_argument('--scheduler', metavar='ADDRESS', type=_scheduler,
                   help='an existing Dask scheduler (tcp://HOST:PORT) to send the runs to')
    p.add_argument('--resume', action='store_true',
                   help='continue the campaign in --out: runs already done are not run again')
    p.add_argument('--engine', choices=('inprocess', 'composed'),
                   help='transport of the runs (default: the campaign file\'s, inprocess); '
                        'composed: each run apcs-launch --compose --record, over DDS on a '
                        'leased domain id')
    p.add_argument('--keep-bags', type=nonnegative_int, metavar='K',
                   help='record the K worst runs (by the first metric with a budget) as bags')
    p.add_argument('--quiet', action='store_true', help='no progress line')
    p.add_argument('--check', action='store_true',
                   help='check the campaign file and its system as a launch is checked, '
                   'print one line and exit (0: ok, 2: the first error); runs nothing')
    return p


@entry_point('apcs-campaign')
def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from .run import prepare
    from .spec import load_campaign
    try:
        campaign = load_campaign(args.campaign)
        if args.engine is not None:
            import dataclasses
            campaign = dataclasses.replace(campaign, engine=args.engine)
        out = args.out
        if out is None:
            try:
                out = output_folder(str(Path('out/campaigns') / campaign.name))
            except argparse.ArgumentTypeError as exc:
                raise ApcsError(f'the default --out: {exc}') from None
        prepared = prepare(campaign)
        if args.check:
            print(f'apcs-campaign: ok: {campaign.name} ({campaign.path}): '
                  f'{len(prepared.samples)} runs of {campaign.duration:g} s on '
                  f'{campaign.engine} ({campaign.plan} plan, seed {campaign.seed}), system '
                  f'{prepared.base.system.path} checked', flush=True)
            return 0
        print(f'[apcs-campaign] {campaign.name}: {len(prepared.samples)} runs of '
              f'{campaign.duration:g} s ({campaign.plan} plan, seed {campaign.seed}) -> {out}',
              file=sys.stderr, flush=True)
        from . import execute, report
        rows = execute.execute(prepared, out, args.workers, args.scheduler, args.resume,
                               progress=not args.quiet)
        keep = args.keep_bags if args.keep_bags is not None else campaign.keep_bags
        extra = keep_bags(prepared, rows, out, keep) if keep else ''
        summary = report.write(prepared, rows, out, extra)
    except ApcsError as exc:
        print(f'apcs-campaign: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f'apcs-campaign: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print('apcs-campaign: interrupted; the runs done are in runs.jsonl (--resume goes on)',
              file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f'[apcs-campaign] wrote {out}/results.csv, results.parquet, report.md, '
          f'report.json: {summary["finished"]} of {summary["runs"]} runs finished',
          file=sys.stderr)
    return 0 if summary['failed'] == 0 else EXIT_FAILED_RUNS


def keep_bags(prepared, rows: list[dict], out: Path, count: int) -> str:
    """Run the ``count`` worst runs again, recorded; a line for the report."""
    from .run import run_one
    campaign = prepared.campaign
    if campaign.duration == 0:
        return 'No bags: the campaign has no time-domain runs (duration 0).'
    metric = next((m for m in campaign.metrics if m in campaign.budgets),
                  campaign.metrics[0])
    scored = [row for row in rows if isinstance(row.get(metric), (int, float))
              and not math.isnan(row[metric])]
    worst = sorted(scored, key=lambda row: row[metric], reverse=metric != 'boom_margin_db')
    folder = out / 'bags'
    folder.mkdir(exist_ok=True)
    kept = []
    for row in worst[:count]:
        bag = folder / f'run-{row["run"]}'
        if bag.exists():
            kept.append(bag.name)
            continue
        run_one(prepared, row['run'], record=bag)
        kept.append(bag.name)
    return (f'Bags of the {len(kept)} worst runs by {metric} (apcs-analyze, apcs-replay): '
            + ', '.join(f'`bags/{name}`' for name in kept))


if __name__ == '__main__':
    sys.exit(main())
