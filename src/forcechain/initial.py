"""Initial state of one realization (docs/model.md#initial-state) and the ensemble seed
derivation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import packing
from .config import Config, ConfigError


def realization_seed(base_seed: int, k: int) -> int:
    """Seed of realization ``k`` of an ensemble with base seed ``S``.

    ``int(SeedSequence(S, spawn_key=(k,)).generate_state(1, uint64)[0])`` — the k-th child
    of ``SeedSequence(S).spawn``, stable across NumPy versions (NEP 19).
    """
    seq = np.random.SeedSequence(base_seed, spawn_key=(k,))
    return int(seq.generate_state(1, np.uint64)[0])


@dataclass(frozen=True)
class InitialState:
    """Arrays of the initial state. positions (N, 2) [d], diameters (N,) [d],
    velocities (N, 2) [d / tau_c]; L0 the initial wall side [d]; center (2,) [d]."""

    positions: np.ndarray
    diameters: np.ndarray
    velocities: np.ndarray
    L0: float
    center: tuple[float, float]
    lattice: str


def side_for_density(config: Config, disk_area: float, rho: float) -> float:
    """Wall side L (centre line to centre line) [d] at packing fraction ``rho`` (the
    area definitions: packing.py, docs/model.md#packing-fraction)."""
    return packing.side_for_density(config, disk_area, rho)


def draw_diameters(config: Config, rng: np.random.Generator) -> np.ndarray:
    """``d_i = 1 + r_p (u_i - 1/2)``, ``u_i ~ U(0, 1)`` (docs/model.md#particles); or,
    bidisperse, half the disks (the first ``N // 2`` of a random permutation) small and
    the rest large (``Config.bidisperse_diameters``)."""
    if config.size_distribution == "bidisperse":
        small, large = config.bidisperse_diameters
        d = np.full(config.n_disks, large)
        d[rng.permutation(config.n_disks)[: config.n_disks // 2]] = small
        return d
    return 1.0 + config.r_p * (rng.random(config.n_disks) - 0.5)


def masses(config: Config, diameters: np.ndarray) -> np.ndarray:
    """``m_i = d_i^2 / (1 + r_p^2/12)`` [m] (docs/model.md#particles)."""
    return diameters**2 / config.mean_mass_factor


def _square_sites(n: int, side: float) -> tuple[np.ndarray, float]:
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    ax, ay = side / cols, side / rows
    xs = (np.arange(cols) + 0.5) * ax
    ys = (np.arange(rows) + 0.5) * ay
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()]), min(ax, ay)


def _triangular_sites(a: float, side: float) -> np.ndarray:
    dy = a * math.sqrt(3.0) / 2.0
    rows = int(math.floor((side - a) / dy + 1e-12)) + 1 if side >= a else 0
    sites = []
    for r in range(rows):
        x0 = a / 2.0 if r % 2 == 0 else a
        count = int(math.floor((side - a / 2.0 - x0) / a + 1e-12)) + 1 if side - a / 2 >= x0 else 0
        xs = x0 + a * np.arange(max(count, 0))
        sites.append(np.column_stack([xs, np.full(xs.size, a / 2.0 + r * dy)]))
    if not sites:
        return np.zeros((0, 2))
    pts = np.vstack(sites)
    # centre the lattice in the square
    return pts + (side - (pts.max(axis=0) + pts.min(axis=0))) / 2.0


def _triangular_fit(n: int, d_max: float, side: float) -> tuple[np.ndarray, float] | None:
    """Largest spacing a > d_max whose triangular lattice holds n sites (bisection)."""
    lo = d_max * (1.0 + 1e-9)
    if len(_triangular_sites(lo, side)) < n:
        return None
    hi = side
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if len(_triangular_sites(mid, side)) >= n:
            lo = mid
        else:
            hi = mid
    return _triangular_sites(lo, side), lo


def lattice_sites(n: int, d_max: float, side: float) -> tuple[np.ndarray, str]:
    """Sites in [0, side]^2 for n disks of largest diameter d_max, no overlaps: the square
    lattice with the fewest rows and columns, else a triangular one
    (docs/model.md#initial-state)."""
    sites, spacing = _square_sites(n, side)
    if d_max < spacing:
        return sites, "square"
    tri = _triangular_fit(n, d_max, side)
    if tri is not None:
        return tri[0], "triangular"
    raise ConfigError(
        "rho_start",
        f"{n} disks of largest diameter {d_max:.4g} d fit neither a square nor a triangular "
        f"lattice in the initial inner square of side {side:.4g} d; lower rho_start or r_p",
    )


def initial_state(config: Config, seed: int) -> InitialState:
    """Build docs/model.md#initial-state: diameters, then site choice, then velocities, all from one
    ``numpy.random.default_rng(seed)`` in that order."""
    rng = np.random.default_rng(seed)
    n = config.n_disks
    diameters = draw_diameters(config, rng)
    disk_area = packing.disk_area(config, diameters)
    L0 = side_for_density(config, disk_area, config.rho_start)
    inner = L0 - 1.0
    sites, kind = lattice_sites(n, float(diameters.max()), inner)
    # Which sites is random; storing the disks in lattice (row-major) order keeps
    # neighbours close in memory, which the force loop's cache use depends on.
    chosen = np.sort(rng.choice(len(sites), size=n, replace=False))
    positions = sites[chosen] + 0.5  # the inner square starts at the left wall's inner edge
    velocities = rng.uniform(-config.v_init, config.v_init, size=(n, 2))
    return InitialState(positions, diameters, velocities, L0, (L0 / 2.0, L0 / 2.0), kind)
