"""Overdamped dynamics (docs/model.md#overdamped-dynamics): b m v = F against the drag,
explicit Euler, no contact dashpots. Analytic cases: two overlapping disks separate along
the scheme's geometric sequence and, to its first-order error, the exponential; a disk
pushed by a wall moving at v_c moves at v_c with the overlap b m v_c / k_n; the drag
rate and the stability number as stated; bidisperse initial states."""

from __future__ import annotations

import math

import numpy as np
import pytest

import forcechain as fc
from forcechain import law
from forcechain.initial import draw_diameters, masses

K_N = 2 * math.pi**2  # the contact stiffness in simulation units (m / tau_c^2)


def overdamped(**changes: object) -> fc.Config:
    base = dict(dynamics="overdamped", r_p=0.0, mu=0.0, v_init=0.0, v_c=0.0)
    base.update(changes)
    return fc.Config().replace(**base)


def test_drag_rate_relaxes_an_overlap_in_the_stated_steps() -> None:
    cfg = overdamped(overdamped_steps=20.0, dt=0.02)
    assert law.drag_rate(cfg) == pytest.approx(4 * math.pi**2 * 20 * 0.02, rel=1e-15)
    assert fc.damping_bound("overdamped") == 2.0
    # the dashpots are off: the drag is the only dissipation
    params = law.contact_params(cfg)
    assert params.gamma_n == 0 and params.gamma_t == 0


@pytest.mark.parametrize("steps", [10.0, 20.0])
def test_two_overlapping_disks_separate_exponentially(steps: float) -> None:
    """Each disk moves at K x / (b m), so the overlap obeys x_{s+1} = (1 - 2 K dt / (b m))
    x_s = (1 - 1/n) x_s exactly (n = overdamped_steps); the continuous solution
    exp(-t / (n dt)) is met within the scheme's first-order error, about s / (2 n^2)."""
    cfg = overdamped(overdamped_steps=steps)
    x0 = 0.01
    sim = fc.Simulation.from_state(cfg, [[0.0, 0.0], [1.0 - x0, 0.0]], [1.0, 1.0])
    for s in range(1, 41):
        sim.step(1)
        p = sim.positions
        overlap = 1.0 - (p[1, 0] - p[0, 0])
        assert overlap == pytest.approx(x0 * (1 - 1 / steps) ** s, rel=1e-10)
        continuous = x0 * math.exp(-s / steps)
        # |ln ratio| = s (1/(2n^2) + 1/(3n^3) + ...) <= s (1 + 1/n) / (2 n^2)
        assert abs(overlap / continuous - 1) <= s * (1 + 1 / steps) / (2 * steps**2)
        # the disks move symmetrically, at the velocity of the current force
        assert p[0, 0] == pytest.approx(-(p[1, 0] - (1.0 - x0)), abs=1e-15)
    v = sim.velocities
    b = law.drag_rate(cfg)
    assert v[1, 0] == pytest.approx(K_N * overlap / b, rel=1e-10)  # F / (b m), m = 1
    assert np.all(v[:, 1] == 0)


def test_a_disk_pushed_by_a_moving_wall_moves_at_its_speed() -> None:
    """A unit disk touching the left wall, which moves right at v_c: in the steady state
    the disk moves at v_c, so its force K x is the drag b m v_c: x = b m v_c / K."""
    v_c = 1e-3
    cfg = overdamped(v_c=v_c, rho_start=2 * math.pi / 100, N=1)
    # two unit disks -> L0 = 6: disk 0 touches the left wall disk at (-3, 0), disk 1 the right
    sim = fc.Simulation.from_state(cfg, [[-2.0, 0.0], [2.0, 0.0]], [1.0, 1.0], walls=True)
    sim.step(3000)  # 3000 steps: the approach's time constant b m / K is 40 steps
    x = 1.0 - (sim.positions[0, 0] - sim.wall_positions[:, 0].min())
    b = law.drag_rate(cfg)
    assert sim.velocities[0, 0] == pytest.approx(v_c, rel=1e-9)
    assert sim.velocities[1, 0] == pytest.approx(-v_c, rel=1e-9)
    assert x == pytest.approx(b * v_c / K_N, rel=1e-6)


@pytest.mark.parametrize("kt_ratio", [0.8, 0.2])
def test_stability_number_is_dt_lambda_over_b(kt_ratio: float) -> None:
    """The guard's number for overdamped dynamics is dt lambda_max(M^-1 K) / b. One
    contact of two unit disks (m = 1, I = 1/8, lever arms 1/2) has two modes: normal,
    K (1/m + 1/m) = 2 K, and tangential with both rotations, k_t (1/m + 1/m + 2 (1/2)^2 /
    I) = 6 k_t. So the number is max(2 K, 6 k_t) dt / b = max(2, 6 kt_ratio) / (2 n)
    (0.12 and 0.05 at n = 20), whether or not friction lets the tangential spring load
    (an upper bound when it slides, as the inertial guard's)."""
    cfg = overdamped(overdamped_steps=20.0, kt_ratio=kt_ratio)
    sim = fc.Simulation.from_state(cfg, [[0.0, 0.0], [0.99, 0.0]], [1.0, 1.0])
    expected = max(2.0, 6.0 * kt_ratio) / (2 * 20)
    assert sim.sample().damping_number == pytest.approx(expected, rel=1e-6)


def test_overdamped_compression_jams() -> None:
    """A frictionless overdamped compression: Z rises past 3.5 and the pressure with it
    (the packing jams), and the guard's number stays below its bound."""
    cfg = fc.Config().replace(
        dynamics="overdamped", N=200, mu=0.0, v_c=2e-3, rho_start=0.63, d_rho_sample=0.005
    )
    samples = list(fc.Simulation(cfg, 1).compress())
    Z = np.array([s.Z for s in samples])
    assert Z[-1] > 3.5 and Z[0] < 1.0
    assert max(s.damping_number for s in samples) < 2.0
    assert samples[-1].Pi > 100 * max(samples[0].Pi, 1e-12)


def test_bidisperse_disks() -> None:
    cfg = fc.Config().replace(size_distribution="bidisperse", size_ratio=1.4, N=1000)
    d = draw_diameters(cfg, np.random.default_rng(1))
    small, large = cfg.bidisperse_diameters
    assert large / small == pytest.approx(1.4, rel=1e-15)
    assert (small + large) / 2 == pytest.approx(1.0, rel=1e-15)
    assert np.sum(d == small) == 500 and np.sum(d == large) == 500
    assert masses(cfg, d).mean() == pytest.approx(1.0, rel=1e-12)
    # the ensemble runs: the initial lattice fits the largest disks
    sim = fc.Simulation(cfg.replace(N=200, rho_start=0.55), 2)
    assert sorted(set(np.round(sim.diameters, 12))) == [round(small, 12), round(large, 12)]
