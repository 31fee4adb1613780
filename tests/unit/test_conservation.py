"""Conservation laws and symmetries (docs/validation.md#physics-tests)."""

from __future__ import annotations

import numpy as np
import pytest

import forcechain as fc
from tests.conftest import free_config


def gas_in_box(integrator: str, dt: float, seed: int = 3) -> fc.Simulation:
    """~100 disks in static walls, no damping, no friction: a conservative system."""
    cfg = fc.Config().replace(
        N=100,
        r_p=0.2,
        e_n=1.0,
        mu=0.0,
        v_c=0.0,
        v_init=0.5,
        rho_start=0.65,
        dt=dt,
        integrator=integrator,
    )
    return fc.Simulation(cfg, seed)


def total_energy(sim: fc.Simulation) -> float:
    s = sim.sample()
    return s.E_kin + s.E_rot + s.E_el


def energy_drift(integrator: str, dt: float, seed: int, t_end: float = 100.0) -> float:
    """Largest relative deviation of the total energy from its start over ``t_end``."""
    sim = gas_in_box(integrator, dt, seed)
    e0 = total_energy(sim)
    worst = 0.0
    for _ in range(int(t_end)):
        sim.step(int(round(1.0 / dt)))
        worst = max(worst, abs(total_energy(sim) - e0) / e0)
    return worst


def test_energy_conserved_without_damping_and_friction(integrator: str) -> None:
    """A hot gas of 100 disks (v_init = 0.5) in static walls for 100 tau_c: thousands of
    collisions. The force has a kink at x = 0, which makes both integrators second order
    in dt for a collision's energy error; errors of single runs scatter with the
    chaotic trajectory, so the test averages three seeds. Measured mean of the largest
    deviation: Gear 2.5e-3 -> 4.7e-4, Verlet 2.2e-3 -> 6.1e-4 for dt = 0.02 -> 0.01.
    Bound: 5e-3 at dt = 0.02, and at least a 2.5x reduction when dt halves (4x for
    second order)."""
    seeds = (1, 2, 3)
    coarse = np.mean([energy_drift(integrator, 0.02, s) for s in seeds])
    fine = np.mean([energy_drift(integrator, 0.01, s) for s in seeds])
    assert coarse < 5e-3
    assert fine < coarse / 2.5
    sim = gas_in_box(integrator, 0.02)
    sim.step(500)
    assert sim.sample().n_contacts > 0  # the gas collides


def cluster(seed: int, lever_arm: str = "radius", integrator: str = "gear") -> fc.Simulation:
    """A free cluster of frictional, damped disks moving toward each other."""
    rng = np.random.default_rng(seed)
    g = np.arange(6) * 1.25
    pos = np.array([(x, y) for x in g for y in g]) + rng.uniform(-0.05, 0.05, size=(36, 2))
    d = 1 + 0.3 * (rng.random(36) - 0.5)
    vel = -0.15 * (pos - pos.mean(axis=0)) + rng.normal(0, 0.05, size=pos.shape)
    om = rng.normal(0, 0.2, size=len(d))
    cfg = free_config(r_p=0.3, lever_arm=lever_arm, integrator=integrator)
    return fc.Simulation.from_state(cfg, pos, d, vel, om)


def momentum(sim: fc.Simulation) -> np.ndarray:
    return (sim.masses[:, None] * sim.velocities).sum(axis=0)


def angular_momentum(sim: fc.Simulation) -> float:
    r, v, m = sim.positions, sim.velocities, sim.masses
    orbital = np.sum(m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]))
    spin = np.sum(m * sim.diameters**2 / 8 * sim.angular_velocities)
    return float(orbital + spin)


def test_momentum_conserved_to_round_off(integrator: str) -> None:
    sim = cluster(1, integrator=integrator)
    p0 = momentum(sim)
    scale = float(np.sum(sim.masses * np.hypot(*sim.velocities.T)))
    contacts = 0
    for _ in range(40):
        sim.step(50)
        contacts += len(sim.contacts())
        assert np.all(np.abs(momentum(sim) - p0) < 1e-13 * scale * 100)
    assert contacts > 50


def test_angular_momentum_with_contact_lever_arm(integrator: str) -> None:
    """With the lever arm to the contact point, the pair's torques balance the moment of
    its forces exactly (torques about the contact point vanish), so total angular
    momentum is conserved up to the integrator's truncation error."""
    sim = cluster(2, lever_arm="contact", integrator=integrator)
    L0 = angular_momentum(sim)
    scale = float(np.sum(sim.masses * np.hypot(*sim.positions.T) * np.hypot(*sim.velocities.T)))
    worst = 0.0
    for _ in range(40):
        sim.step(50)
        worst = max(worst, abs(angular_momentum(sim) - L0) / scale)
    assert worst < 1e-6


def test_two_disk_impact_torques_balance_about_contact() -> None:
    """Each torque equals the moment about the disk's centre of the tangential force at
    its contact point: tau_i = -a_i (n x F_t) on i and the same with a_j on j
    (docs/model.md#contact-law)."""
    cfg = free_config(mu=0.3)
    pos = np.array([[0.0, 0.0], [0.98, 0.05]])
    sim = fc.Simulation.from_state(
        cfg, pos, [1.0, 1.0], [[0.05, 0.02], [-0.05, -0.03]], [0.3, -0.2]
    )
    sim.step(3)
    c = sim.contacts()
    assert len(c) == 1
    n = np.array([c.nx[0], c.ny[0]])
    t = np.array([-n[1], n[0]])
    f_t = c.ft[0] * t
    cross = n[0] * f_t[1] - n[1] * f_t[0]
    # torques of a read-only evaluation of the same state as contacts() (the stored ones
    # are those of the integrator's evaluation point, the half-step or predicted state)
    tq = sim._sys.current_forces()[2] * sim.config.force_unit
    assert tq[0] == pytest.approx(-0.5 * cross, rel=1e-12)
    assert tq[1] == pytest.approx(-0.5 * cross, rel=1e-12)
    assert tq[0] == pytest.approx(tq[1], rel=1e-12)  # equal radii, radius lever arms


def rotate(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return v @ np.array([[c, s], [-s, c]])


def test_rotating_a_configuration_rotates_every_force() -> None:
    base = cluster(5)
    base.step(200)  # overlapping, sliding and sticking contacts with history
    pos, vel, om, d = base.positions, base.velocities, base.angular_velocities, base.diameters
    cfg = base.config
    angle = 0.7
    a = fc.Simulation.from_state(cfg, pos, d, vel, om)
    b = fc.Simulation.from_state(cfg, rotate(pos, angle), d, rotate(vel, angle), om)
    fa, fb = a.forces(), b.forces()
    assert np.abs(fa).max() > 0
    np.testing.assert_allclose(rotate(fa, angle), fb, atol=1e-12 * np.abs(fa).max())
    for sim_a, sim_b in ((a, b),):
        sim_a.step(100)
        sim_b.step(100)
        np.testing.assert_allclose(rotate(sim_a.positions, angle), sim_b.positions, atol=1e-10)
        ca, cb = sim_a.contacts(), sim_b.contacts()
        np.testing.assert_allclose(np.sort(ca.fn), np.sort(cb.fn), atol=1e-10)
        np.testing.assert_allclose(np.sort(ca.ft), np.sort(cb.ft), atol=1e-10)
