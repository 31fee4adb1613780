"""FIRE energy minimisation (forcechain/integrate/Fire.h, Simulation.minimize) and the
minimized protocol (docs/model.md#energy-minimised-compression): known minima, the
tolerance met, no energy rise after a restart, bit-identical across threads and resume."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import forcechain as fc

K_N = 2 * np.pi**2  # simulation units: m / tau_c^2


def frictionless(**changes: object) -> fc.Config:
    base = dict(r_p=0.0, mu=0.0, v_init=0.0, v_c=0.0)
    base.update(changes)
    return fc.Config().replace(**base)


def pair_overlaps(sim: fc.Simulation) -> np.ndarray:
    p, d = sim.positions, sim.diameters
    i, j = np.triu_indices(len(d), 1)
    return (d[i] + d[j]) / 2 - np.hypot(*(p[i] - p[j]).T)


def test_a_triangle_of_overlapping_disks_relaxes_to_its_minimum() -> None:
    """Three unit disks overlapping by 0.05 in free space: the minimum is E = 0, all three
    just apart; FIRE stops there with every net force below the tolerance, and the
    energy one step after each restart never exceeded the energy at it."""
    h = 0.95 * np.sqrt(3) / 2
    sim = fc.Simulation.from_state(
        frictionless(), [[0.0, 0.0], [0.95, 0.0], [0.475, h]], [1.0, 1.0, 1.0]
    )
    before = sim.relaxation_state()[2]
    res = sim.minimize(tolerance=1e-10)
    assert res.converged and res.max_force < 1e-10 * K_N
    assert res.energy_rises_after_restart == 0
    assert sim.relaxation_state()[2] < 1e-6 * before  # essentially zero: no overlap left
    assert pair_overlaps(sim).max() < 1e-10 + 1e-12  # |F| = K x < tol K
    # the triangle keeps its centre (internal forces only)
    np.testing.assert_allclose(sim.positions.mean(axis=0), [0.475, h / 3], atol=1e-12)


def test_a_compressed_packing_is_brought_to_force_balance() -> None:
    """A frictionless packing compressed past jamming, the walls then stopped: FIRE lowers
    the elastic energy and meets the tolerance; the packing keeps its contacts (jammed,
    E > 0 at the minimum)."""
    cfg = frictionless(N=100, v_c=2e-3, rho_start=0.63, rho_end=0.86, d_rho_sample=0.01)
    sim = fc.Simulation(cfg, 3)
    for _ in sim.compress():  # continuous compression to rho = 0.86
        pass
    sim.set_wall_speed(0.0)
    e0 = sim.relaxation_state()[2]
    res = sim.minimize(tolerance=1e-9)
    assert res.converged and res.restarts >= 1
    assert res.energy_rises_after_restart == 0
    e1 = sim.relaxation_state()[2]
    assert 0 < e1 < e0
    f = sim.forces()  # in m g: the tolerance 1e-9 K_n d is 1e-9 k_n
    assert np.hypot(f[:, 0], f[:, 1]).max() < 1e-9 * cfg.k_n
    # a second minimisation from there has nothing to do
    assert sim.minimize(tolerance=1e-9).steps == 0


def test_minimized_protocol_samples_balanced_packings() -> None:
    cfg = frictionless(N=100, v_c=2e-3, rho_start=0.78, rho_end=0.86, d_rho_sample=0.01)
    samples = list(fc.Simulation(cfg.replace(protocol="minimized"), 2).compress())
    assert len(samples) == 9
    assert all(s.relax_reason == 5 for s in samples)  # every increment met the tolerance
    Z = np.array([s.Z for s in samples])
    assert Z[-1] > 3.5  # jammed at the end, frictionless: close to isostatic 4 with walls
    assert samples[-1].E_kin < 1e-12


SCRIPT = """
import hashlib, sys
import forcechain as fc
cfg = fc.Config().replace(N=1200, mu=float(sys.argv[1]), v_c=4e-3, rho_start=0.63,
                          rho_end=0.76, d_rho_sample=0.01, protocol="minimized",
                          fire_tolerance=1e-6)
sim = fc.Simulation(cfg, 5)
samples = list(sim.compress())
h = hashlib.sha256()
for a in (sim.positions, sim.velocities, sim.forces()):
    h.update(a.tobytes())
print(h.hexdigest(), [s.relax_steps for s in samples])
"""


@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_minimized_bits_do_not_depend_on_threads(mu: float) -> None:
    out = []
    for threads in ("1", "2"):
        env = {**os.environ, "OMP_NUM_THREADS": threads}
        res = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(mu)], capture_output=True, text=True, env=env
        )
        assert res.returncode == 0, res.stderr[-2000:]
        out.append(res.stdout)
    assert out[0] == out[1]


def test_minimized_resumes_bit_identically(tmp_path: Path) -> None:
    cfg = frictionless(
        N=100, v_c=2e-3, rho_start=0.78, rho_end=0.84, d_rho_sample=0.01, protocol="minimized"
    )
    ref = [(s.Z, s.relax_steps) for s in fc.Simulation(cfg, 4).compress()]
    sim = fc.Simulation(cfg, 4)
    gen = sim.compress()
    first = [(s.Z, s.relax_steps) for s in (next(gen) for _ in range(3))]
    sim.checkpoint(tmp_path / "c.npz")
    rest = [(s.Z, s.relax_steps) for s in fc.Simulation.restore(tmp_path / "c.npz").compress()]
    assert first + rest == ref


def test_minimized_needs_verlet() -> None:
    with pytest.raises(fc.ConfigError, match="protocol"):
        list(
            fc.Simulation(
                frictionless(N=50, v_c=1e-3, protocol="minimized", dynamics="overdamped"), 1
            ).compress()
        )
