"""Frequency response estimated from a recorded excitation and response (no ROS).

H1 estimate G(f) = P_uy(f) / P_uu(f) from Welch's averaged periodograms (scipy.signal.csd,
welch), with the magnitude-squared coherence; resonances are the peaks of |G| and
anti-resonances its dips, refined by a parabola through the three samples around each (in
log magnitude), inside a band where the coherence is high.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.signal


class FrequencyResponse(NamedTuple):
    frequency: np.ndarray    # [Hz]
    response: np.ndarray     # complex G(f)
    coherence: np.ndarray    # [0, 1]


def estimate(u: np.ndarray, y: np.ndarray, rate_hz: float, segment: int = 8192,
             overlap: float = 0.5) -> FrequencyResponse:
    """H1 estimate of y / u sampled at ``rate_hz`` (Hann windows of ``segment`` samples)."""
    if u.shape != y.shape or u.ndim != 1:
        raise ValueError(f'excitation and response need one equal length, got {u.shape} '
                         f'and {y.shape}')
    segment = min(segment, u.size)
    keep = int(segment * overlap)
    f, p_uu = scipy.signal.welch(u, rate_hz, nperseg=segment, noverlap=keep, detrend='linear')
    _, p_uy = scipy.signal.csd(u, y, rate_hz, nperseg=segment, noverlap=keep, detrend='linear')
    _, coherence = scipy.signal.coherence(u, y, rate_hz, nperseg=segment, noverlap=keep,
                                          detrend='linear')
    with np.errstate(divide='ignore', invalid='ignore'):
        response = p_uy / p_uu
    return FrequencyResponse(f, response, coherence)


def _refine(f: np.ndarray, values: np.ndarray, k: int) -> float:
    """Vertex of the parabola through (k-1, k, k+1)."""
    a, b, c = values[k - 1], values[k], values[k + 1]
    denominator = a - 2 * b + c
    shift = 0.5 * (a - c) / denominator if denominator != 0 else 0.0
    return float(f[k] + shift * (f[k + 1] - f[k]))


def extrema(estimate: FrequencyResponse, band_hz: tuple[float, float],
            min_coherence: float = 0.0) -> tuple[list[float], list[float]]:
    """(resonance frequencies, anti-resonance frequencies) [Hz] inside ``band_hz``: the local
    maxima and minima of log |G|, each more than a factor 3 above / below its neighbourhood."""
    f, g, c = estimate.frequency, np.abs(estimate.response), estimate.coherence
    inside = np.flatnonzero((f >= band_hz[0]) & (f <= band_hz[1]))
    magnitude = np.log(np.maximum(g, 1e-300))
    peaks, dips = [], []
    for k in inside:
        if k < 3 or k > f.size - 4:
            continue
        window = magnitude[k - 3:k + 4]
        if magnitude[k] == window.max() and magnitude[k] - np.median(window) > np.log(3) \
                and c[k] >= min_coherence:
            peaks.append(_refine(f, magnitude, k))
        if magnitude[k] == window.min() and np.median(window) - magnitude[k] > np.log(3):
            dips.append(_refine(f, magnitude, k))
    return peaks, dips
