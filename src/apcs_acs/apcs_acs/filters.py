"""Second-order filter sections (biquads): design by the Tustin transform, stepping, response.

A section is the continuous transfer function

    H(s) = (n2 s^2 + n1 s + n0) / (d2 s^2 + d1 s + d0)

mapped to discrete time by the bilinear (Tustin) transform s = c (1 - z^-1) / (1 + z^-1) with
frequency prewarping, c = w_p / tan(w_p T / 2): the discrete response equals the continuous one
exactly at w_p (the filter's natural frequency) and at 0, and it is close below. The discrete
section is

    H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2),

stepped in direct form II transposed (two states per section). All functions work on arrays:
one section per body axis at once.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Biquad(NamedTuple):
    """Discrete sections, one per column: ``b`` (3, n) = b0, b1, b2; ``a`` (2, n) = a1, a2."""

    b: np.ndarray
    a: np.ndarray


def tustin(num: np.ndarray, den: np.ndarray, period: float, prewarp: np.ndarray) -> Biquad:
    """Tustin transform of sections ``num``, ``den`` = (3, n) rows (s^2, s, 1) coefficients,
    prewarped at ``prewarp`` [rad/s] (n,) (0: no prewarping, c = 2 / T)."""
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    prewarp = np.broadcast_to(np.asarray(prewarp, dtype=float), num.shape[1:])
    safe = np.where(prewarp > 0, prewarp, 1.0)
    c = np.where(prewarp > 0, safe / np.tan(safe * period / 2), 2.0 / period)

    def expand(p):
        p2, p1, p0 = p[0] * c ** 2, p[1] * c, p[2]
        return np.stack([p2 + p1 + p0, 2 * (p0 - p2), p2 - p1 + p0])

    top, bottom = expand(num), expand(den)
    return Biquad(top / bottom[0], bottom[1:] / bottom[0])


def lowpass(omega: np.ndarray, zeta: np.ndarray, period: float) -> Biquad:
    """Second-order low-pass w^2 / (s^2 + 2 zeta w s + w^2) [omega in rad/s], prewarped at w."""
    omega = np.asarray(omega, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    zero = np.zeros_like(omega)
    return tustin(np.stack([zero, zero, omega ** 2]),
                  np.stack([np.ones_like(omega), 2 * zeta * omega, omega ** 2]), period, omega)


def notch(omega: np.ndarray, zeta_zero: np.ndarray, zeta_pole: np.ndarray,
          period: float) -> Biquad:
    """Notch (s^2 + 2 zz w s + w^2) / (s^2 + 2 zp w s + w^2), prewarped at w; a column with
    w = 0 is the identity (no notch on that axis)."""
    omega = np.asarray(omega, dtype=float)
    one = np.ones_like(omega)
    zz = np.asarray(zeta_zero, dtype=float) * one
    zp = np.asarray(zeta_pole, dtype=float) * one
    section = tustin(np.stack([one, 2 * zz * omega, omega ** 2]),
                     np.stack([one, 2 * zp * omega, omega ** 2]), period, omega)
    off = omega <= 0
    b = np.where(off, np.array([[1.0], [0.0], [0.0]]), section.b)
    a = np.where(off, 0.0, section.a)
    return Biquad(b, a)


def step(section: Biquad, state: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One sample of each section: output y (n,) and the next state (2, n) (direct form II
    transposed: y = b0 x + s1, s1' = b1 x - a1 y + s2, s2' = b2 x - a2 y)."""
    b, a = section
    y = b[0] * x + state[0]
    nxt = np.stack([b[1] * x - a[0] * y + state[1], b[2] * x - a[1] * y])
    return y, nxt


def response(section: Biquad, omega: np.ndarray, period: float) -> np.ndarray:
    """H(e^{j w T}) at each omega [rad/s]: (len(omega), n) complex."""
    zi = np.exp(-1j * np.asarray(omega, dtype=float) * period)[:, None]
    b, a = section
    return (b[0] + b[1] * zi + b[2] * zi ** 2) / (1 + a[0] * zi + a[1] * zi ** 2)


def state_space(section: Biquad, column: int) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of one section (the direct form II transposed realisation of ``step``)."""
    b = section.b[:, column]
    a1, a2 = section.a[:, column]
    A = np.array([[-a1, 1.0], [-a2, 0.0]])
    B = np.array([[b[1] - a1 * b[0]], [b[2] - a2 * b[0]]])
    C = np.array([[1.0, 0.0]])
    D = np.array([[b[0]]])
    return A, B, C, D
