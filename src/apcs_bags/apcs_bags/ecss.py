"""The pointing error indices of ECSS-E-ST-60-10C over a sampled error signal (no ROS).

In the standard's terms (docs/POINTING.md gives them in full), for an error e(t):

- APE, absolute performance error: the error itself at an instant; reported as its largest
  magnitude over the observation;
- MPE, mean performance error: the mean of the error over a window of ``mean_s``; reported as
  the largest magnitude of that mean over every window inside the observation;
- RPE, relative performance error: the error at an instant minus its mean over a window of
  ``relative_s`` that contains the instant; reported as the largest magnitude over every
  window and every instant in it (the instant anywhere in the window);
- PDE, performance drift error: the difference between the means over two windows of
  ``mean_s`` whose starts are ``drift_separation_s`` apart, within one observation period;
  reported as its largest magnitude;
- PRE, performance reproducibility error: PDE's formula with the two windows in different
  observation periods (different runs); one run is one period, so it is not computed here.

Each index is given per axis (the magnitude of that component) and as the norm (the
Euclidean norm of the 2-vector: of the error, of the mean, of the difference of means).
Windows are whole numbers of samples (``round(window / dt)``) and lie inside one observation
interval (:func:`settled_intervals`): a window does not straddle an excluded transient.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

INDICES = ('ape', 'mpe', 'rpe', 'pde')
AXES = ('x', 'y', 'norm')
_CHUNK = 2048          # windows per block when RPE of the norm is computed


class Windows(NamedTuple):
    """The windows of the indices [s]."""

    mean_s: float = 10.0               # MPE's window, and each of PDE's two windows
    relative_s: float = 1.0            # RPE's window
    drift_separation_s: float = 20.0   # PDE: start of the first window to the second's


def settled_intervals(start: float, end: float,
                      transients: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """[start, end] without each transient [from, until): the observation intervals.

    A command step's transient runs from the step to its settling time (or, if it does not
    settle, to the next event); :func:`apcs_bags.analyze.analyse` builds the list."""
    intervals = [(start, end)]
    for lo, hi in sorted(transients):
        kept = []
        for a, b in intervals:
            if hi <= a or lo > b:
                kept.append((a, b))
                continue
            if a < lo:
                kept.append((a, lo))
            if hi <= b:
                kept.append((hi, b))
        intervals = kept
    return [(a, b) for a, b in intervals if b > a]


def _runs(time: np.ndarray, intervals: list[tuple[float, float]]) -> list[slice]:
    """The sample ranges of ``time`` in each interval: [a, b) but the last sample of the run
    kept when b is the end (an interval ends where a transient starts, which is excluded)."""
    runs = []
    for a, b in intervals:
        lo = int(np.searchsorted(time, a, side='left'))
        hi = int(np.searchsorted(time, b, side='right' if b >= time[-1] else 'left'))
        if hi > lo:
            runs.append(slice(lo, hi))
    return runs


def _sliding_mean(values: np.ndarray, n: int) -> np.ndarray:
    """Means over every n consecutive rows (len - n + 1 rows)."""
    total = np.cumsum(np.vstack([np.zeros((1, values.shape[1])), values]), axis=0)
    return (total[n:] - total[:-n]) / n


class Index(NamedTuple):
    value: float | None          # [deg]; None: no window fits in the observation
    at_s: float | None           # time of the worst instant, or the worst window's start


def _best(values: np.ndarray, times: np.ndarray) -> Index:
    if values.size == 0:
        return Index(None, None)
    k = int(np.argmax(values))
    return Index(float(values[k]), float(times[k]))


def indices(time: np.ndarray, error: np.ndarray, intervals: list[tuple[float, float]],
            windows: Windows) -> dict[str, dict[str, Index]]:
    """APE, MPE, RPE and PDE of ``error`` (n, 2) [deg] sampled at ``time`` [s], over the
    observation ``intervals``: {'ape': {'x': Index, 'y': ..., 'norm': ...}, ...}."""
    time = np.asarray(time, dtype=float)
    error = np.asarray(error, dtype=float).reshape(time.size, -1)
    dt = float(np.median(np.diff(time))) if time.size > 1 else 1.0
    n_mean = max(int(round(windows.mean_s / dt)), 1)
    n_rel = max(int(round(windows.relative_s / dt)), 1)
    n_sep = max(int(round(windows.drift_separation_s / dt)), 1)
    found: dict[str, dict[str, list]] = {i: {a: ([], []) for a in AXES} for i in INDICES}

    def add(index, per_axis, norm, times):
        for j, axis in enumerate(AXES[:2]):
            found[index][axis][0].append(per_axis[:, j])
            found[index][axis][1].append(times)
        found[index]['norm'][0].append(norm)
        found[index]['norm'][1].append(times)

    for run in _runs(time, intervals):
        e, t = error[run], time[run]
        add('ape', np.abs(e), np.linalg.norm(e, axis=1), t)
        if e.shape[0] >= n_mean:
            mean = _sliding_mean(e, n_mean)
            add('mpe', np.abs(mean), np.linalg.norm(mean, axis=1), t[:mean.shape[0]])
            if mean.shape[0] > n_sep:
                drift = mean[n_sep:] - mean[:-n_sep]
                add('pde', np.abs(drift), np.linalg.norm(drift, axis=1), t[:drift.shape[0]])
        if e.shape[0] >= n_rel:
            mean = _sliding_mean(e, n_rel)
            view = np.lib.stride_tricks.sliding_window_view(e, n_rel, axis=0)  # (m, 2, n)
            per_axis = np.maximum(view.max(axis=2) - mean, mean - view.min(axis=2))
            norm = np.empty(mean.shape[0])
            for lo in range(0, mean.shape[0], _CHUNK):
                block = view[lo:lo + _CHUNK] - mean[lo:lo + _CHUNK, :, None]
                norm[lo:lo + _CHUNK] = np.sqrt((block ** 2).sum(axis=1)).max(axis=1)
            add('rpe', per_axis, norm, t[:mean.shape[0]])
    out = {}
    for index in INDICES:
        out[index] = {}
        for axis in AXES:
            values, times = found[index][axis]
            out[index][axis] = _best(np.concatenate(values) if values else np.zeros(0),
                                     np.concatenate(times) if times else np.zeros(0))
    return out
