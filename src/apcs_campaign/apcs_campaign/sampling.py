"""The samples of a campaign: one draw per parameter per run, reproducible from the seed.

Plans: ``random`` (independent uniforms from ``numpy.random.default_rng(seed)``), ``lhs``
(a Latin hypercube, ``scipy.stats.qmc.LatinHypercube`` on ``default_rng(seed)``: each range cut
into ``samples`` equal-probability strata, one draw in each), ``grid`` (the full factorial of
every parameter's levels, in order, the last parameter fastest). A uniform in [0, 1) becomes a
draw by the distribution's inverse CDF (``scipy.stats.norm`` / ``truncnorm`` for the normal
ones). Each run also gets its own seed (for sensor noise), from the campaign's seed and the
run's index only: the samples do not depend on how many workers run them.
"""

from __future__ import annotations

import inspect
import itertools
import math

import numpy as np
from scipy import stats

from .spec import Campaign, Distribution

SEED_SPACE = 2**31 - 1


def inverse_cdf(distribution: Distribution, u: float):
    """The draw of ``distribution`` at probability ``u`` in [0, 1)."""
    kind = distribution.kind
    if kind in ('percent', 'uniform'):
        return distribution.low + u * (distribution.high - distribution.low)
    if kind == 'normal':
        return float(stats.norm.ppf(u, loc=distribution.mean, scale=distribution.std))
    if kind == 'truncnormal':
        a = (distribution.low - distribution.mean) / distribution.std
        b = (distribution.high - distribution.mean) / distribution.std
        return float(stats.truncnorm.ppf(u, a, b, loc=distribution.mean,
                                         scale=distribution.std))
    values = distribution.values
    return values[min(int(math.floor(u * len(values))), len(values) - 1)]


def _generator_keyword(seed: int) -> dict:
    """The keyword that gives a scipy.stats.qmc engine ``numpy.random.default_rng(seed)``:
    ``rng`` since SciPy 1.15, ``seed`` before (1.11.4 is Ubuntu 24.04's). A Generator, not the
    int: SciPy 1.11's ``seed=int`` draws other numbers than 1.15's ``rng=int``, while a Generator
    gives the same draws on both."""
    generator = np.random.default_rng(seed)
    if 'rng' in inspect.signature(stats.qmc.LatinHypercube).parameters:
        return {'rng': generator}
    return {'seed': generator}


def unit_samples(campaign: Campaign) -> np.ndarray:
    """(samples, parameters) uniforms in [0, 1) of the random and lhs plans."""
    d = len(campaign.parameters)
    if campaign.plan == 'lhs':
        return stats.qmc.LatinHypercube(d=d, **_generator_keyword(campaign.seed)).random(
            campaign.samples)
    return np.random.default_rng(campaign.seed).random((campaign.samples, d))


def samples(campaign: Campaign) -> list[dict]:
    """One mapping per run: parameter name -> draw (a value, or a factor on the nominal value
    for a relative distribution)."""
    names = campaign.parameter_names
    if campaign.plan == 'grid':
        grid = itertools.product(*(p.distribution.levels for p in campaign.parameters))
        return [dict(zip(names, values)) for values in grid]
    units = unit_samples(campaign)
    return [{p.name: inverse_cdf(p.distribution, float(u)) for p, u in zip(campaign.parameters,
                                                                          row)}
            for row in units]


def run_seed(campaign: Campaign, index: int) -> int:
    """The seed of run ``index`` (its sensors' noise): from the campaign's seed and the index."""
    sequence = np.random.SeedSequence([campaign.seed, index])
    return int(sequence.generate_state(1)[0] % SEED_SPACE)
