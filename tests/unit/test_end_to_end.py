"""End-to-end continuous compression of a small system through every observable."""

from __future__ import annotations

import numpy as np
import pytest

import forcechain as fc


@pytest.fixture(scope="module")
def run() -> tuple[fc.Simulation, list[fc.Sample]]:
    cfg = fc.Config().replace(N=200, v_c=1e-3)  # 40 v_0: ~65k steps, about a second
    sim = fc.Simulation(cfg, 1)
    return sim, list(sim.compress())


def test_samples_sit_on_the_exact_rho_grid(run) -> None:
    sim, samples = run
    cfg = sim.config
    grid = cfg.rho_start + cfg.d_rho_sample * np.arange(len(samples))
    assert len(samples) == 271
    np.testing.assert_array_equal([s.rho for s in samples], grid)
    actual = np.array([s.rho_inner for s in samples])
    # the sampled step is the first one whose walls reach the grid value
    assert np.all(actual >= grid * (1 - 1e-12))
    one_step = np.array([sim.rho_at_step(s.step - 1) for s in samples[1:]])
    assert np.all(one_step < grid[1:])


def test_jamming_percolation_and_pressure(run) -> None:
    sim, samples = run
    rho = np.array([s.rho for s in samples])
    Z = np.array([s.Z for s in samples])
    Pi = np.array([s.Pi for s in samples])
    assert Z[0] == 0 and samples[0].n_rattlers == sim.N
    assert Z[-1] > 3.5  # a jammed frictional packing (isostatic bound 3 < Z < 4 ... 4.4)
    # Z rises through jamming. Below rho 0.75 Z is transient collisions, whose largest
    # value is one sample's luck (1.2-1.8 over round-off-level changes): its 90th percentile
    assert Z[rho > 0.88].min() > np.quantile(Z[rho < 0.75], 0.9) + 2
    # the contact network spans before the end and keeps spanning once jammed
    assert all(s.percolates for s in samples if s.rho >= 0.86)
    first = next(s.rho for s in samples if s.percolates)
    assert first < 0.86
    # F*: spanning force chains carry more than the mean force, less than the maximum
    end = samples[-1]
    assert 0.5 < end.F_star < 5.0 and end.F_star == max(end.F_star_x, end.F_star_y)
    assert end.snapshot is not None
    assert end.F_star <= end.snapshot.f.max() / end.f_mean + 1e-12
    # pressure rises steeply once jammed
    assert np.all(np.diff(Pi[rho >= 0.84][::10]) > 0)
    assert Pi[-1] > 100 * np.median(Pi[rho < 0.75])  # early values: transient collisions
    # force balance: wall pressure equals the interior contact-stress pressure up to the
    # wall boundary layer (measured 4-6 % for N = 200)
    for s in samples:
        if s.rho >= 0.84:
            assert s.pressure_stress == pytest.approx(s.Pi, rel=0.1)
            assert 0 <= s.tau_a <= 1
    assert end.n_rattlers < 0.05 * sim.N


def test_histograms_and_counts_are_consistent(run) -> None:
    sim, samples = run
    for s in samples[::30]:
        h = s.contact_number_histogram
        assert h.sum() == sim.N
        assert (np.arange(13) * h).sum() == 2 * s.n_contacts
        assert s.angle_histogram.sum() == s.n_contacts
        assert s.Z == pytest.approx(2 * s.n_contacts / sim.N)
        assert s.Z_w == pytest.approx((2 * s.n_contacts + s.n_wall_contacts) / sim.N)
        assert s.Pi == pytest.approx(np.mean(s.Pi_walls))
        assert np.isfinite([s.E_kin, s.E_rot, s.E_el]).all()


def test_snapshots(run) -> None:
    sim, samples = run
    snaps = [s for s in samples if s.snapshot is not None]
    assert [round(s.rho, 6) for s in snaps] == [round(0.63 + 0.01 * k, 6) for k in range(28)]
    for s in snaps[::9]:
        snap = s.snapshot
        assert snap.positions.shape == (sim.N, 2) and snap.f.shape == (sim.N,)
        c = snap.contacts
        assert np.sum(c.j >= 0) == s.n_contacts and np.sum(c.j < 0) == s.n_wall_contacts
        assert snap.f.mean() == pytest.approx(s.f_mean)
        # f_i sums |F_n| over a disk's contacts, walls included
        f = np.zeros(sim.N)
        np.add.at(f, c.i, np.abs(c.fn))
        np.add.at(f, c.j[c.j >= 0], np.abs(c.fn[c.j >= 0]))
        np.testing.assert_allclose(f, snap.f, rtol=1e-12, atol=1e-300)


def test_listed_snapshot_rho() -> None:
    cfg = fc.Config().replace(
        N=50, v_c=0.01, rho_start=0.6, rho_end=0.65, d_rho_snapshot=0.5, snapshot_rho=[0.6123]
    )
    snaps = [s.rho for s in fc.Simulation(cfg, 0).compress() if s.snapshot is not None]
    assert snaps == pytest.approx([0.6, 0.613])
