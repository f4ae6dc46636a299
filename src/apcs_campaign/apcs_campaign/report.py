"""The campaign's report: per metric its distribution against its budget, the worst case, the
probability of meeting the budget, which parameters drive it (report.md, report.json, PNGs).

- Percentiles P50, P95 and P99.73 (the 3-sigma point) by linear interpolation between order
  statistics (``numpy.percentile``), over the runs that finished with a value; for a metric
  whose low values are the bad ones (a margin) they are taken on the low tail (P95 is then
  the value 95 % of the runs stay above).
- The probability of meeting a budget is the fraction of runs at or below it, with its
  Clopper-Pearson (exact binomial) 95 % confidence interval (``scipy.stats.beta``). A failed
  run counts as not meeting any budget.
- Sensitivity: Spearman's rank correlation (``scipy.stats.spearmanr``) of each parameter's draw
  with each metric; the scatter plot of the strongest pair per metric.
- Convergence: P95 over the first n runs, n growing, to show whether there are runs enough.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy import stats

from apcs_common import fmt

from .metrics import LOWER_IS_WORSE, METRICS
from .run import Prepared

PERCENTILES = (50.0, 95.0, 99.73)
CONFIDENCE = 0.95


def clopper_pearson(successes: int, trials: int, confidence: float = CONFIDENCE):
    """The exact binomial confidence interval of a proportion."""
    if trials == 0:
        return math.nan, math.nan
    alpha = 1.0 - confidence
    low = 0.0 if successes == 0 else float(stats.beta.ppf(alpha / 2, successes,
                                                           trials - successes + 1))
    high = 1.0 if successes == trials else float(stats.beta.ppf(1 - alpha / 2, successes + 1,
                                                                 trials - successes))
    return low, high


def _values(rows, name):
    pairs = [(row['run'], row.get(name)) for row in rows]
    return np.array([v if isinstance(v, (int, float)) and v is not None else np.nan
                     for _, v in pairs], dtype=float)


def summarise(prepared: Prepared, rows: list[dict]) -> dict:
    campaign = prepared.campaign
    ok = [row for row in rows if row.get('status') == 'ok']
    summary = {'campaign': campaign.name, 'description': campaign.description,
               'system': str(campaign.system), 'plan': campaign.plan, 'seed': campaign.seed,
               'runs': len(rows), 'finished': len(ok), 'failed': len(rows) - len(ok),
               'failures': [{'run': row['run'], 'status': row.get('status')}
                            for row in rows if row.get('status') != 'ok'][:20],
               'parameters': [{'name': p.name, 'path': p.path, 'kind': p.distribution.kind,
                               'relative': p.distribution.relative}
                              for p in campaign.parameters],
               'metrics': {}}
    draws_of = {p: _values(rows, p) for p in campaign.parameter_names}
    for name in campaign.metrics:
        values = _values(rows, name)
        have = values[~np.isnan(values)]
        entry: dict = {'description': METRICS[name], 'count': int(have.size)}
        lower = name in LOWER_IS_WORSE
        entry['bad_tail'] = 'low' if lower else 'high'
        if have.size:
            entry.update({f'P{p:g}': float(np.percentile(have, 100.0 - p if lower else p))
                          for p in PERCENTILES})
            entry.update(min=float(have.min()), max=float(have.max()),
                         mean=float(have.mean()))
            worst = int(np.nanargmin(values)) if lower else int(np.nanargmax(values))
            entry['worst'] = {'run': rows[worst]['run'], 'value': float(values[worst]),
                              'parameters': {p: rows[worst].get(p)
                                             for p in campaign.parameter_names}}
            entry['sensitivity'] = {}
            for p, draws in draws_of.items():
                keep = ~np.isnan(values) & ~np.isnan(draws)
                if keep.sum() >= 3 and np.ptp(draws[keep]) > 0 and np.ptp(values[keep]) > 0:
                    rho = stats.spearmanr(draws[keep], values[keep]).statistic
                    entry['sensitivity'][p] = float(rho)
            entry['p95_convergence'] = [
                [n, float(np.percentile(values[:n][~np.isnan(values[:n])], 5 if lower else 95))]
                for n in _counts(len(values)) if (~np.isnan(values[:n])).any()]
        budget = campaign.budgets.get(name)
        if budget is not None:
            met = sum(budget.met(row.get(name)) for row in rows)   # a failed run does not
            low, high = clopper_pearson(met, len(rows))
            entry['budget'] = budget.bound
            entry['budget_is'] = 'min' if budget.lower else 'max'
            entry['meets_budget'] = {'runs': met, 'of': len(rows),
                                     'probability': met / len(rows) if rows else math.nan,
                                     'confidence': CONFIDENCE, 'interval': [low, high]}
        if name in campaign.references and have.size:
            entry['references'] = {
                label: {'value': value, 'runs_above': int(np.sum(have > value)),
                        'percentile': float(100.0 * np.mean(have <= value))}
                for label, value in campaign.references[name].items()}
        summary['metrics'][name] = entry
    return summary


def _counts(total: int) -> list[int]:
    counts = sorted({max(1, int(round(total * f))) for f in
                     (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)})
    return [n for n in counts if n >= 1]


def _fmt(value, unit: str = '') -> str:
    """A figure of the report, by the project's one number format (``apcs_common.fmt``):
    a percentage as such, anything else to 4 significant digits with its unit."""
    return fmt.percent(value) if unit == '%' else fmt.number(value, unit)


def _unit(name: str) -> str:
    for suffix, unit in (('_deg', 'deg'), ('_db', 'dB'), ('_pct', '%'), ('_s', 's')):
        if name.endswith(suffix):
            return unit
    return ''


def markdown(summary: dict, extra: str = '') -> str:
    lines = [f'# Campaign {summary["campaign"]}', '', summary['description'], '',
             f'{summary["runs"]} runs ({summary["plan"]} plan, seed {summary["seed"]}) of '
             f'`{summary["system"]}`: {summary["finished"]} finished, {summary["failed"]} '
             'failed.', '']
    if summary['failures']:
        lines += ['Failed runs (first 20):', '']
        lines += [f'- run {f["run"]}: {f["status"]}' for f in summary['failures']]
        lines.append('')
    lines += ['P95 and P99.73 are taken on the bad tail: the high one, or the low one for a '
              'margin (marked "low").', '',
              '| metric | P50 | P95 | P99.73 | worst | budget | runs meeting it (95 % CI) |',
              '| --- | --- | --- | --- | --- | --- | --- |']
    for name, m in summary['metrics'].items():
        unit = _unit(name)
        meets = m.get('meets_budget')
        budget = (f'{fmt.percent(meets["probability"] * 100)} ({meets["runs"]}/{meets["of"]}; '
                  f'{fmt.percent(meets["interval"][0] * 100)} - '
                  f'{fmt.percent(meets["interval"][1] * 100)})' if meets else '')
        worst = m.get('worst', {})
        bound = '' if m.get('budget') is None else (
            ('>= ' if m.get('budget_is') == 'min' else '<= ') + _fmt(m['budget'], unit))
        label = f'{name} (low)' if m.get('bad_tail') == 'low' else name
        lines.append(f'| {label} | {_fmt(m.get("P50"), unit)} | {_fmt(m.get("P95"), unit)} | '
                     f'{_fmt(m.get("P99.73"), unit)} | {_fmt(worst.get("value"), unit)} '
                     f'(run {worst.get("run", "n/a")}) | {bound} | {budget} |')
    references = [(name, m['references']) for name, m in summary['metrics'].items()
                  if m.get('references')]
    if references:
        lines += ['', 'Against reference values:', '']
        for name, refs in references:
            for label, r in refs.items():
                lines.append(f'- {name}, {label} {_fmt(r["value"], _unit(name))}: at the '
                             f'{_fmt(r["percentile"])}th percentile of the runs; '
                             f'{r["runs_above"]} runs above it')
    lines += ['', 'Worst cases (the draws of relative parameters are factors on the nominal '
              'value):', '']
    for name, m in summary['metrics'].items():
        worst = m.get('worst')
        if worst:
            draws = ', '.join(f'{p} {_fmt(v)}' for p, v in worst['parameters'].items())
            lines.append(f'- {name}: {_fmt(worst["value"], _unit(name))} in run {worst["run"]} '
                         f'({draws})')
    lines += ['', 'Sensitivity (Spearman rank correlation of each draw with each metric):', '',
              '| metric | ' + ' | '.join(p['name'] for p in summary['parameters']) + ' |',
              '| --- |' + ' --- |' * len(summary['parameters'])]
    for name, m in summary['metrics'].items():
        cells = [_fmt(m.get('sensitivity', {}).get(p['name'])) for p in summary['parameters']]
        lines.append(f'| {name} | ' + ' | '.join(cells) + ' |')
    if extra:
        lines += ['', extra]
    return '\n'.join(lines) + '\n'


def plots(prepared: Prepared, rows: list[dict], summary: dict, folder: Path) -> list[str]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    written = []
    for name, m in summary['metrics'].items():
        values = _values(rows, name)
        have = np.sort(values[~np.isnan(values)])
        if not have.size:
            continue
        figure, (hist, cdf, conv, scatter) = plt.subplots(1, 4, figsize=(16, 3.6))
        unit = _unit(name)
        hist.hist(have, bins=min(40, max(5, have.size // 5)))
        cdf.step(have, np.arange(1, have.size + 1) / have.size, where='post')
        for ax in (hist, cdf):
            if 'budget' in m:
                ax.axvline(m['budget'], color='r', ls='--', label=f'budget {_fmt(m["budget"], unit)}')
            ax.axvline(m['P95'], color='k', ls=':', label=f'P95 {_fmt(m["P95"], unit)}')
            ax.set_xlabel(f'{name} [{unit}]' if unit else name)
            ax.legend(fontsize=7)
        hist.set_ylabel('runs')
        cdf.set_ylabel('fraction of runs')
        points = m.get('p95_convergence', [])
        conv.plot([n for n, _ in points], [v for _, v in points], 'o-')
        conv.set_xlabel('runs')
        conv.set_ylabel('P95')
        sensitivity = m.get('sensitivity', {})
        if sensitivity:
            strongest = max(sensitivity, key=lambda p: abs(sensitivity[p]))
            scatter.plot(_values(rows, strongest), values, '.', ms=3)
            scatter.set_xlabel(f'{strongest} (rho {sensitivity[strongest]:+.2f})')
            scatter.set_ylabel(name)
        for ax in (hist, cdf, conv, scatter):
            ax.grid(True, alpha=0.3)
        figure.tight_layout()
        path = folder / f'{name}.png'
        figure.savefig(path, dpi=100)
        plt.close(figure)
        written.append(path.name)
    return written


def write(prepared: Prepared, rows: list[dict], folder: Path, extra: str = '') -> dict:
    summary = summarise(prepared, rows)
    summary['plots'] = plots(prepared, rows, summary, folder)
    (folder / 'report.json').write_text(json.dumps(summary, indent=2) + '\n', encoding='utf-8')
    (folder / 'report.md').write_text(markdown(summary, extra), encoding='utf-8')
    return summary
