"""Numerical failure stops the run with a clear error and a saved state
(docs/guide.md#guarantees)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import forcechain as fc
from tests.conftest import free_config, two_disks


def test_huge_overlap_stops_with_saved_state(tmp_path: Path) -> None:
    # a head-on impact at 40 d/tau_c drives the overlap far past 0.5 d
    sim = two_disks(free_config(), gap=0.01, v_rel=40.0)
    sim.failure_dir = tmp_path
    with pytest.raises(fc.NumericalFailure, match="overlap") as err:
        sim.step(200)
    assert err.value.state_path.exists()
    back = fc.Simulation.restore(err.value.state_path)
    np.testing.assert_array_equal(back.positions, sim.positions)


def test_escaping_disk_is_caught(tmp_path: Path) -> None:
    cfg = fc.Config().replace(N=4, v_c=0.0, rho_start=0.05, max_overlap=0.9, r_p=0.0)
    sim = fc.Simulation(cfg, 0)
    sim.failure_dir = tmp_path
    v = sim.velocities
    v[0] = (300.0, 0.0)  # through the wall within one contact
    escaping = fc.Simulation.from_state(cfg, sim.positions, sim.diameters, v, walls=True)
    escaping.failure_dir = tmp_path
    with pytest.raises(fc.NumericalFailure, match="escaped|overlap"):
        escaping.step(2000)
