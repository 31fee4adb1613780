"""Cundall-Strack friction: Coulomb cap, sliding and sticking impacts (docs/model.md#contact-law,
docs/validation.md#physics-tests)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import free_config, two_disks


def oblique_impact(v_n: float, v_t: float, integrator: str = "verlet", mu: float = 0.5):
    """Two unit disks, relative normal speed v_n and tangential speed v_t. Returns per
    contact step the normal and tangential force on disk 0 [m g] along the current n, t,
    and the Coulomb ratio from contacts()."""
    cfg = free_config(mu=mu, integrator=integrator)
    sim = two_disks(cfg, gap=0.002, v_rel=v_n, v_t=v_t)
    fn, ft, ratio = [], [], []
    touched = False
    for _ in range(2000):
        sim.step(1)
        pos = sim.positions
        r = pos[0] - pos[1]
        n = r / np.hypot(*r)
        t = np.array([-n[1], n[0]])
        f = sim.forces()[0]
        c = sim.contacts()
        if len(c) and mu > 0:
            ratio.append(abs(c.ft[0]) / (mu * abs(c.fn[0])))
        if np.any(f != 0):
            touched = True
            fn.append(f @ n)
            ft.append(f @ t)
        elif touched:
            break
    assert touched and len(fn) > 10
    return np.array(fn), np.array(ft), np.array(ratio), sim


def test_coulomb_cap_holds_at_every_step(integrator: str) -> None:
    for v_t in (0.001, 0.02, 0.1):
        _, _, ratio, _ = oblique_impact(0.01, v_t, integrator)
        assert np.all(ratio <= 1 + 1e-12)


def test_sliding_impact_tangential_impulse_is_mu_times_normal() -> None:
    """v_t / v_n = 10: the tangential relative velocity at the contact never reverses
    (rigid-body estimate: it changes by 6 mu J_n ~ 0.02 < 0.1), so the contact slides
    throughout and J_t = mu * integral |F_n| dt to round-off (Verlet applies exactly
    the forces of the evaluation at the post-drift positions)."""
    mu = 0.5
    fn, ft, _, sim = oblique_impact(0.01, 0.1, mu=mu)
    assert np.allclose(np.abs(ft), mu * np.abs(fn), rtol=1e-9)  # every step slides
    dt = sim.config.dt
    j_n, j_t, j_abs = fn.sum() * dt, ft.sum() * dt, np.abs(fn).sum() * dt
    assert abs(j_t) == pytest.approx(mu * j_abs, rel=1e-9)
    assert j_n > 0  # net repulsive normal impulse
    # friction opposes the sliding: n = (-1, 0), t = (0, -1), and disk 0 moves along +y,
    # i.e. along -t, relative to disk 1, so its friction force points along +t
    assert j_t > 0


def test_sticking_impact_stays_inside_the_cone() -> None:
    """v_t / v_n = 0.1: the rigid-body estimate 6 mu J_n ~ 0.02 far exceeds v_t = 0.001, so
    the spring holds the contact: most steps are strictly inside the Coulomb cone and the
    tangential impulse stays below mu * integral |F_n| dt."""
    mu = 0.5
    fn, ft, ratio, sim = oblique_impact(0.01, 0.001, mu=mu)
    sticking = np.abs(ft) < mu * np.abs(fn) * (1 - 1e-6)
    assert sticking.mean() > 0.5
    dt = sim.config.dt
    assert abs(ft.sum() * dt) < mu * np.abs(fn).sum() * dt


def test_frictionless_contact_has_no_tangential_force() -> None:
    fn, ft, _, _ = oblique_impact(0.01, 0.1, mu=0.0)
    assert np.all(np.abs(ft) <= 1e-15 * np.abs(fn).max())
