"""The packing-fraction definitions (packing.py, docs/model.md#packing-fraction): each
area is inverted exactly by side_for_density, the contact height is the geometry of a
disk resting on two wall disks, the defaults keep their bits and identity, and a run in
the ``contact`` definition samples its grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

import forcechain as fc
from forcechain import packing
from forcechain.io.rundir import identity_hash

from .test_runner import small_ensemble


@pytest.mark.parametrize("area", ["inner", "centerline", "contact"])
@pytest.mark.parametrize("motion", ["homothetic", "rigid"])
def test_side_for_density_inverts_the_area(area: str, motion: str) -> None:
    cfg = fc.Config.preset("reference").replace(area=area, wall_motion=motion)
    A = 2000 * math.pi / 4 * (1 + 0.2**2 / 12)
    L0 = packing.initial_side(cfg, A)
    assert A / packing.container_area(cfg, L0, L0) == pytest.approx(cfg.rho_start, rel=1e-15)
    for rho in np.linspace(0.63, 0.90, 28):
        L = packing.side_for_density(cfg, A, float(rho))
        assert A / packing.container_area(cfg, L, L0) == pytest.approx(rho, rel=1e-14)


@pytest.mark.parametrize("s", [1.0, 0.95, 0.9, 0.8])
def test_contact_height_is_the_geometry_of_a_disk_on_two_wall_disks(s: float) -> None:
    """Unit wall disks at (-s/2, 0) and (s/2, 0); a unit disk above them touching both
    (found by bisection on its height); the contact point lies on the line of centres,
    0.5 from the wall disk's centre."""
    lo, hi = 0.0, 2.0
    for _ in range(200):
        H = 0.5 * (lo + hi)
        lo, hi = (H, hi) if math.hypot(s / 2, H) < 1.0 else (lo, H)
    centre = np.array([0.0, H])
    wall = np.array([s / 2, 0.0])
    point = wall + 0.5 * (centre - wall) / np.linalg.norm(centre - wall)
    assert packing.contact_height(s) == pytest.approx(point[1], abs=1e-12)
    assert packing.contact_height(1.0) == pytest.approx(math.sqrt(3) / 4, abs=1e-15)


def test_defaults_keep_their_bits_and_identity() -> None:
    cfg = fc.Config.preset("reference")
    d = 1 + 0.2 * (np.random.default_rng(0).random(2000) - 0.5)
    assert packing.disk_area(cfg, d) == float(np.sum(math.pi * d**2 / 4.0))
    A = packing.disk_area(cfg, d)
    assert packing.side_for_density(cfg, A, 0.8) == math.sqrt(A / 0.8) + 1.0
    assert cfg.disk_area is None
    assert identity_hash(cfg.replace(disk_area="sum")) == identity_hash(cfg)
    mean = cfg.replace(disk_area="mean_diameter")
    assert packing.disk_area(mean, d) == pytest.approx(2000 * math.pi * d.mean() ** 2 / 4)
    assert packing.disk_area(mean, d) < A  # <d>^2 < <d^2>
    with pytest.raises(fc.ConfigError, match="disk_area"):
        cfg.replace(disk_area="median")


def test_a_run_in_the_contact_definition_samples_its_grid() -> None:
    """Each sample is the first step whose packing fraction, in the configured
    definitions, reaches the grid value: above it by less than one step of the walls."""
    cfg = small_ensemble(area="contact", disk_area="mean_diameter", realizations=1)
    sim = fc.Simulation(cfg, 0)
    A = packing.disk_area(cfg, sim.diameters)
    rows = []
    for s in sim.compress():
        actual = A / packing.container_area(cfg, s.L, sim._L0)
        side = math.sqrt(packing.container_area(cfg, s.L, sim._L0))
        # one step moves L by 2 v_c dt, so rho by 2 rho (2 v_c dt) / side
        rows.append((s.rho, actual, 4 * s.rho * cfg.v_c * cfg.dt / side))
    rho, actual, per_step = np.array(rows).T
    assert np.all(actual >= rho * (1 - 1e-12))
    assert np.all(actual - rho <= per_step * 1.01)
    np.testing.assert_allclose(np.diff(rho), cfg.d_rho_sample, rtol=1e-9)
