"""Bootstrap over realizations: confidence intervals of the ensemble's transition points.

The standard error of ``rho_J`` (the spread of the per-realization values over sqrt(R))
assumes those values are normal and independent of the ensemble's size; ``rho_p`` is a
statistic of the whole ensemble (where the isotonic fit of ``P_c`` crosses 0.5) and has
no standard error at all. The non-parametric bootstrap answers both the same way: draw R
realizations with replacement, recompute the statistic, repeat; the central ``level``
of the resampled values is the interval (percentile bootstrap, Efron & Tibshirani 1993,
ch. 13). The draws come from a fixed seed, so the same ensemble always gives the same
interval.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: resamples, confidence level and seed of every reported interval
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_LEVEL = 0.95
BOOTSTRAP_SEED = 20150301


@dataclass(frozen=True)
class Interval:
    """A percentile-bootstrap interval: ``low``, ``high`` at ``level``; ``sd``: the
    standard deviation of the resampled statistic (the bootstrap standard error).
    NaN where the statistic is undefined in more than half the resamples, or R < 2."""

    low: float
    high: float
    sd: float
    level: float
    resamples: int
    #: resamples whose statistic was undefined (NaN), left out
    undefined: int

    def as_list(self) -> list[float]:
        return [self.low, self.high]


def bootstrap(
    statistic: Callable[[np.ndarray], float],
    R: int,
    resamples: int = BOOTSTRAP_RESAMPLES,
    level: float = BOOTSTRAP_LEVEL,
    seed: int = BOOTSTRAP_SEED,
) -> Interval:
    """Percentile interval of ``statistic(indices)`` over ``resamples`` draws of R
    realization indices (shape (R,), with replacement) out of ``range(R)``."""
    nan = Interval(math.nan, math.nan, math.nan, level, resamples, resamples)
    if R < 2:
        return nan
    draws = np.random.default_rng(seed).integers(0, R, size=(resamples, R))
    values = np.array([statistic(idx) for idx in draws], dtype=float)
    finite = values[np.isfinite(values)]
    if finite.size < resamples / 2:
        return nan
    tail = (1 - level) / 2
    low, high = np.quantile(finite, [tail, 1 - tail])
    return Interval(
        float(low),
        float(high),
        float(finite.std(ddof=1)),
        level,
        resamples,
        int(resamples - finite.size),
    )


def mean_interval(values: np.ndarray, **kw: float) -> Interval:
    """Bootstrap interval of the mean of per-realization ``values`` (R,), NaN left out
    (as the ensemble's ``rho_J`` is the mean of the finite per-realization values)."""
    values = np.asarray(values, float)

    def mean(idx: np.ndarray) -> float:
        v = values[idx]
        v = v[np.isfinite(v)]
        return float(v.mean()) if v.size else math.nan

    return bootstrap(mean, len(values), **kw)  # type: ignore[arg-type]
