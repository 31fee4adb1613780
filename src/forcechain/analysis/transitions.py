"""Transition points from sampled curves (docs/analysis.md), using SciPy's implementations."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import isotonic_regression
from scipy.signal import savgol_filter

#: Savitzky-Golay window in rho and polynomial order (docs/analysis.md).
SAVGOL_WINDOW_RHO = 0.011
SAVGOL_ORDER = 3


def _crossing(x: np.ndarray, y: np.ndarray, level: float) -> float:
    """First x where the non-decreasing y reaches ``level``, linearly interpolated."""
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0:
        return float(x[0])
    x0, x1, y0, y1 = x[k - 1], x[k], y[k - 1], y[k]
    return float(x0 + (level - y0) * (x1 - x0) / (y1 - y0)) if y1 != y0 else float(x1)


def percolation_point(rho: np.ndarray, P_c: np.ndarray) -> tuple[float, tuple[float, float]]:
    """``rho_p``: where the isotonic (non-decreasing) regression of ``P_c(rho)`` reaches
    0.5, with linear interpolation; its range is where the regression lies in [0.4, 0.6].
    NaN where the regression never gets there. rho, P_c: shape (S,)."""
    fit = isotonic_regression(np.asarray(P_c, float), increasing=True).x
    rho = np.asarray(rho, float)
    return _crossing(rho, fit, 0.5), (_crossing(rho, fit, 0.4), _crossing(rho, fit, 0.6))


def _window(rho: np.ndarray) -> int:
    step = float(np.median(np.diff(rho)))
    n = max(SAVGOL_ORDER + 2, int(round(SAVGOL_WINDOW_RHO / step)))
    return n if n % 2 == 1 else n + 1


def _parabola_vertex(x: np.ndarray, y: np.ndarray, k: int) -> float:
    """Vertex of the parabola through samples k-1, k, k+1 (k at an end: x[k])."""
    if k <= 0 or k >= len(x) - 1:
        return float(x[k])
    (x0, x1, x2), (y0, y1, y2) = x[k - 1 : k + 2], y[k - 1 : k + 2]
    denom = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denom
    b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / denom
    return float(-b / (2 * a)) if a != 0 else float(x1)


def inflection_point(rho: np.ndarray, Z: np.ndarray) -> float:
    """``rho_J`` by the inflection method: the maximum of dZ/drho of the Savitzky-Golay
    smoothed curve (window 0.011 in rho, cubic), refined by a parabola through the three
    samples around it; searched where the window fits whole. rho, Z: shape (S,) on an
    even grid."""
    rho = np.asarray(rho, float)
    Z = np.asarray(Z, float)
    n = _window(rho)
    if len(rho) < n + 1:
        return math.nan
    slope = savgol_filter(Z, n, SAVGOL_ORDER, deriv=1, delta=float(np.median(np.diff(rho))))
    first, last = _searched(len(rho), n)
    return _parabola_vertex(rho, slope, first + int(np.argmax(slope[first:last])))


def _searched(S: int, n: int) -> tuple[int, int]:
    """The sample range [first, last) searched for a transition: where the filter of
    width n has a full window (at the ends it extrapolates a one-sided fit) that does
    not hold sample 0, the constructed initial state without contacts, whose jump to
    the first contacts would otherwise win (a cohesive quasi-static run jumps from Z = 0
    to 3 in its first increment)."""
    h = n // 2
    return h + 1, S - h


def kink_point(rho: np.ndarray, Z: np.ndarray) -> float:
    """``rho_J`` by the kink method (cohesive systems): the local minimum of the smoothed
    Z before its final rise, i.e. the minimum of smoothed Z below the rho of the
    steepest rise, refined by a parabola. Where Z has no dip before the rise (the
    minimum lies within one filter window of the start of the searched range: Z never
    falls, as in a quasi-static cohesive run whose bridges hold Z near 3 from the first
    increment), the kink is the onset of the rise itself: the inflection point."""
    rho = np.asarray(rho, float)
    Z = np.asarray(Z, float)
    n = _window(rho)
    if len(rho) < n + 1:
        return math.nan
    step = float(np.median(np.diff(rho)))
    smooth = savgol_filter(Z, n, SAVGOL_ORDER)
    slope = savgol_filter(Z, n, SAVGOL_ORDER, deriv=1, delta=step)
    first, last = _searched(len(rho), n)
    rise = first + int(np.argmax(slope[first:last]))
    k = first + int(np.argmin(smooth[first : rise + 1]))
    if k - first < n:  # no dip: Z does not fall before its rise
        return _parabola_vertex(rho, slope, rise)
    return _parabola_vertex(rho, smooth, k)
