"""Bit-reproducibility: seeds, thread counts, checkpoints, neighbour skin (SPEC §12)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import forcechain as fc

SCRIPT = """
import hashlib, sys
import forcechain as fc
wet = {"bridge_volume": 1.6e-8} if sys.argv[3] == "wet" else {}
cfg = fc.Config().replace(
    N=int(sys.argv[2]), v_c=0.002, integrator=sys.argv[1], rho_start=0.62, **wet
)
sim = fc.Simulation(cfg, 5)
sim.step(2000)
h = hashlib.sha256()
for a in (sim.positions, sim.velocities, sim.angular_velocities, sim.forces()):
    h.update(a.tobytes())
print(h.hexdigest())
"""


def state_bytes(sim: fc.Simulation) -> bytes:
    st = sim._sys.state()
    return b"".join(np.ascontiguousarray(v).tobytes() for k, v in sorted(st.items()) if k != "step")


def small(integrator: str = "verlet", **changes: object) -> fc.Config:
    return fc.Config().replace(N=200, v_c=0.003, integrator=integrator, rho_start=0.62, **changes)


def test_same_seed_same_bits(integrator: str) -> None:
    a, b = fc.Simulation(small(integrator), 9), fc.Simulation(small(integrator), 9)
    a.step(1500)
    b.step(1500)
    assert state_bytes(a) == state_bytes(b)
    c = fc.Simulation(small(integrator), 10)
    c.step(1500)
    assert state_bytes(a) != state_bytes(c)


@pytest.mark.parametrize(
    ("integrator", "n", "wet"),
    [
        ("gear", 300, "dry"),
        ("gear", 1200, "dry"),
        ("gear4", 1200, "dry"),
        ("verlet", 1200, "dry"),
        ("verlet", 1200, "wet"),
    ],
)
def test_thread_count_does_not_change_bits(integrator: str, n: int, wet: str) -> None:
    # N = 300 runs on one thread whatever the setting; N = 1200 takes the threaded step
    # (one parallel region, per-slot results and per-disk sums), with 3 threads an
    # uneven split of the disks.
    digests = []
    for threads in ("1", "2", "3"):
        env = dict(os.environ, OMP_NUM_THREADS=threads)
        out = subprocess.run(
            [sys.executable, "-c", SCRIPT, integrator, str(n), wet],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        digests.append(out.stdout.strip())
    assert digests[0] == digests[1] == digests[2]


def test_neighbor_skin_does_not_change_bits(integrator: str) -> None:
    """Forces of non-touching pairs are exact zeros and rows are sorted, so the list's
    extent and rebuild times never change a result, only the cost."""
    a = fc.Simulation(small(integrator, neighbor_skin=0.1), 3)
    b = fc.Simulation(small(integrator, neighbor_skin=0.7), 3)
    a.step(2000)
    b.step(2000)
    assert a._sys.rebuild_count != b._sys.rebuild_count
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)


def test_checkpoint_restore_continues_bit_identically(integrator: str, tmp_path: Path) -> None:
    ref = fc.Simulation(small(integrator), 4)
    ref.step(2500)
    sim = fc.Simulation(small(integrator), 4)
    sim.step(1234)
    assert len(sim.contacts()) > 0  # live contact history goes through the checkpoint
    path = tmp_path / "state.npz"
    sim.checkpoint(path)
    restored = fc.Simulation.restore(path)
    restored.step(2500 - 1234)
    assert restored.step_count == ref.step_count
    assert state_bytes(restored) == state_bytes(ref)
    assert not list(tmp_path.glob("*.tmp"))  # the atomic write left no temporary file


def test_compress_resumes_from_checkpoint(tmp_path: Path) -> None:
    cfg = small(rho_end=0.75, d_rho_sample=0.005)
    ref = [s.Z for s in fc.Simulation(cfg, 8).compress()]
    sim = fc.Simulation(cfg, 8)
    gen = sim.compress()
    first = [next(gen).Z for _ in range(7)]
    sim.checkpoint(tmp_path / "c.npz")
    rest = [s.Z for s in fc.Simulation.restore(tmp_path / "c.npz").compress()]
    assert first + rest == ref


def test_reordering_disks_permutes_the_trajectory() -> None:
    """Physics does not depend on the storage order: a permuted copy follows the same
    trajectory (to round-off: the per-disk force sums run in another order)."""
    base = fc.Simulation(small(), 6)
    base.step(400)
    perm = np.random.default_rng(0).permutation(base.N)
    args = (base.positions, base.diameters, base.velocities, base.angular_velocities)
    a = fc.Simulation.from_state(base.config, *args)
    b = fc.Simulation.from_state(base.config, *(x[perm] for x in args))
    a.step(300)
    b.step(300)
    np.testing.assert_allclose(a.positions[perm], b.positions, atol=1e-9)
