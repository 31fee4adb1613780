"""Initial state (docs/model.md#initial-state)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import forcechain as fc
from forcechain.initial import lattice_sites


@pytest.mark.parametrize("n,r_p", [(2000, 0.2), (500, 0.2), (100, 0.0), (300, 0.4)])
def test_initial_state_is_clean(n: int, r_p: float) -> None:
    cfg = fc.Config().replace(N=n, r_p=r_p, rho_start=0.6)
    sim = fc.Simulation(cfg, 7)
    d, pos = sim.diameters, sim.positions
    assert d.min() >= 1 - r_p / 2 and d.max() <= 1 + r_p / 2
    a_p = np.sum(math.pi * d**2 / 4)
    assert a_p / (sim.L0 - 1) ** 2 == pytest.approx(cfg.rho_start, rel=1e-14)
    s = sim.sample()
    assert s.n_contacts == 0 and s.n_wall_contacts == 0  # no overlaps at all
    assert np.all(np.abs(sim.angular_velocities) == 0)
    v = sim.velocities
    assert np.all(np.abs(v) <= cfg.v_init)
    inner_lo, inner_hi = 0.5, sim.L0 - 0.5
    assert np.all(pos - d[:, None] / 2 >= inner_lo) and np.all(pos + d[:, None] / 2 <= inner_hi)
    np.testing.assert_allclose(sim.masses, d**2 / (1 + r_p**2 / 12))


def test_masses_have_mean_one_in_expectation() -> None:
    sim = fc.Simulation(fc.Config().replace(N=2000, r_p=0.4, rho_start=0.55), 1)
    assert sim.masses.mean() == pytest.approx(1.0, abs=0.01)  # 2000 samples: sd ~ 0.005


def test_square_then_triangular_lattice() -> None:
    sites, kind = lattice_sites(100, 0.9, 11.0)
    assert kind == "square" and len(sites) == 100
    sites, kind = lattice_sites(90, 1.05, 10.0)  # square spacing 1.0: does not fit
    assert kind == "triangular" and len(sites) >= 90
    diff = sites[:, None] - sites[None]
    dist = np.hypot(diff[..., 0], diff[..., 1]) + np.eye(len(sites)) * 9
    assert dist.min() > 1.05
    assert sites.min() >= 1.05 / 2 - 1e-9 and sites.max() <= 10.0 - 1.05 / 2 + 1e-9


def test_clear_error_when_disks_do_not_fit() -> None:
    with pytest.raises(fc.ConfigError, match="rho_start"):
        fc.Simulation(fc.Config().replace(N=100, r_p=0.4, rho_start=0.85), 0)


def test_realization_seeds_are_stable_and_distinct() -> None:
    seeds = [fc.realization_seed(20260101, k) for k in range(20)]
    assert len(set(seeds)) == 20
    # NEP 19 SeedSequence derivation: pinned so results stay reproducible across versions
    assert seeds[0] == int(
        np.random.SeedSequence(20260101, spawn_key=(0,)).generate_state(1, np.uint64)[0]
    )
    a = fc.Simulation(fc.Config().replace(N=50, rho_start=0.5), seeds[3])
    b = fc.Simulation(fc.Config().replace(N=50, rho_start=0.5), seeds[3])
    assert np.array_equal(a.positions, b.positions)
