"""Running a campaign: on Dask (a LocalCluster by default, or an existing scheduler), or in
this process, with results that are never lost.

- Every finished run is appended at once to ``runs.jsonl`` in the output folder (one JSON line,
  flushed and synced), failed runs included. ``--resume`` reads it back and runs only the runs
  whose key (a hash of the run's inputs: ``run.prepare``) is not there.
- At the end the table is written sorted by run: ``results.csv`` and ``results.parquet``
  (pyarrow), the parameters, seed, engine, status and metrics of each run; the wall time of
  each run goes to ``timing.csv``, so that the same campaign file and seed give the same
  results table, bit for bit, whatever the number of workers.
- The embedded cluster listens on 127.0.0.1 only, its dashboard too (on a free port, printed),
  one thread per worker; ``--scheduler tcp://HOST:PORT`` sends the same runs to an existing
  Dask cluster. A worker that dies mid-run has its run redone by another (Dask reschedules
  it), with the same result: a run depends on its inputs only.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from .run import Prepared, run_one
from .spec import CampaignError

RUNS = 'runs.jsonl'


def load_done(folder: Path) -> dict[str, dict]:
    """key -> row of the runs already in ``runs.jsonl`` (a last line cut by a kill is
    ignored)."""
    path = folder / RUNS
    done: dict[str, dict] = {}
    if not path.exists():
        return done
    for line in path.read_text(encoding='utf-8').splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue                          # the line a kill cut short
        if isinstance(row, dict) and 'key' in row:
            done[row['key']] = row
    return done


class Journal:
    """Appends finished rows to runs.jsonl, each synced to disk before the next."""

    def __init__(self, folder: Path):
        self._file = open(folder / RUNS, 'a', encoding='utf-8')

    def write(self, row: dict) -> None:
        self._file.write(json.dumps(row, default=_json_default) + '\n')
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()


def _json_default(value):
    if hasattr(value, 'item'):
        return value.item()
    if hasattr(value, 'tolist'):
        return value.tolist()
    return str(value)


class Progress:
    """One line on the terminal: runs done, failed, ETA."""

    def __init__(self, total: int, done: int, stream=sys.stderr, enabled: bool = True):
        self.total, self.done, self.failed = total, done, 0
        self.start, self.started_at = time.monotonic(), done
        self.stream = stream
        self.enabled = enabled and hasattr(stream, 'write')

    def update(self, row: dict) -> None:
        self.done += 1
        if row.get('status') != 'ok':
            self.failed += 1
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        rate = (self.done - self.started_at) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        eta = f'{left:.0f} s' if math.isfinite(left) else '?'
        self.stream.write(f'\r[apcs-campaign] {self.done}/{self.total} runs, '
                          f'{self.failed} failed, ETA {eta}   ')
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write('\n')
            self.stream.flush()


def execute(prepared: Prepared, folder: Path, workers: int | None = None,
            scheduler: str | None = None, resume: bool = False,
            on_row: Callable[[dict], None] | None = None, progress: bool = True) -> list[dict]:
    """Run every run of ``prepared`` not already done; return all rows sorted by run.

    Args:
        workers: Dask worker processes of the embedded LocalCluster (default: the CPU count);
            0: run in this process, one after the other (no Dask).
        scheduler: the address of an existing Dask scheduler (then ``workers`` is ignored).
        resume: continue the campaign whose runs.jsonl is in ``folder``.

    Raises:
        CampaignError: ``folder`` holds a campaign's runs and ``resume`` is not set.
    """
    folder.mkdir(parents=True, exist_ok=True)
    done = load_done(folder)
    if done and not resume:
        raise CampaignError(f'{folder}: holds {len(done)} runs of a campaign already; '
                            '--resume continues it, or choose another --out')
    keys = set(prepared.keys)
    rows = {key: row for key, row in done.items() if key in keys}
    todo = [i for i, key in enumerate(prepared.keys) if key not in rows]
    bar = Progress(len(prepared.keys), len(rows), enabled=progress)
    journal = Journal(folder)
    try:
        for row in _rows(prepared, todo, workers, scheduler):
            journal.write(row)
            rows[row['key']] = row
            bar.update(row)
            if on_row is not None:
                on_row(row)
    finally:
        journal.close()
        bar.close()
    ordered = sorted((rows[key] for key in prepared.keys if key in rows),
                     key=lambda row: row['run'])
    write_tables(folder, prepared, ordered)
    return ordered


def _rows(prepared: Prepared, todo: list[int], workers: int | None,
          scheduler: str | None) -> Iterable[dict]:
    if not todo:
        return
    if scheduler is None and workers == 0:
        for index in todo:
            yield run_one(prepared, index)
        return
    from distributed import Client, as_completed
    cluster = None
    if scheduler is None:
        cluster = local_cluster(workers or os.cpu_count() or 1)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout='30s')
    try:
        if cluster is not None and cluster.dashboard_link:
            print(f'[apcs-campaign] Dask dashboard: {cluster.dashboard_link}', file=sys.stderr,
                  flush=True)
        shared = client.scatter(prepared, broadcast=True)
        futures = [client.submit(run_one, shared, index, key=f'apcs-run-{prepared.keys[index]}',
                                 pure=False, retries=2)
                   for index in todo]
        for future in as_completed(futures):
            yield future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


WORKER_CONFIG = {
    # the workers' statistical profiler samples every thread's stack every 10 ms: against a
    # run that holds the GIL it cost several per cent of every run here
    'distributed.worker.profile.enabled': False,
}


def local_cluster(workers: int, dashboard: str | None = '127.0.0.1:0'):
    """A LocalCluster of ``workers`` processes, one thread each, listening on 127.0.0.1 only
    (scheduler, workers and dashboard), without the workers' profiler."""
    import dask
    from distributed import LocalCluster
    with dask.config.set(WORKER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            host='127.0.0.1', dashboard_address=dashboard,
                            worker_dashboard_address=None, silence_logs=40)


def write_tables(folder: Path, prepared: Prepared, rows: list[dict]) -> None:
    """results.csv, results.parquet (deterministic: no wall time) and timing.csv."""
    columns = ['run', 'key', 'seed', 'engine', *prepared.campaign.parameter_names, 'status',
               *prepared.campaign.metrics]
    with open(folder / 'results.csv', 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_cell(row.get(column)) for column in columns])
    with open(folder / 'timing.csv', 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle)
        writer.writerow(['run', 'key', 'wall_s'])
        for row in rows:
            writer.writerow([row['run'], row['key'], f'{row.get("wall_s", math.nan):.6f}'])
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.table({column: [_parquet(row.get(column)) for row in rows] for column in columns})
    pq.write_table(table, folder / 'results.parquet')


def _cell(value):
    if value is None:
        return ''
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return json.dumps(value)
    return value


def _parquet(value):
    if isinstance(value, (list, tuple)):
        return json.dumps(value)
    return value
