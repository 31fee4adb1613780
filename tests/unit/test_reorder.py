"""The engine's re-ordering of the disks into strips (System::reorder, docs/model.md,
"Disk order"): every array the user sees keeps the user's order, the physics changes by
round-off only, and the bits stay those of any thread count, call length, skin or
checkpoint."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

import forcechain as fc
from forcechain import simulation
from forcechain.samples import Contacts

from .test_determinism import small, state_bytes

# Every run below re-orders every 250 steps (the engine's default is 16384) unless it
# asks for 0 (never).
PATCH = """
from forcechain import simulation as _s
_params = _s._system_params
def _every(config, walls, _n={every}):
    p = _params(config, walls)
    p.reorder_every = _n
    return p
_s._system_params = _every
"""


@pytest.fixture
def reorder_every(monkeypatch: pytest.MonkeyPatch) -> Iterator[Callable[[int], None]]:
    """Set the steps between re-orderings of the Simulations built afterwards."""
    original = simulation._system_params

    def use(every: int) -> None:
        def params(config: fc.Config, walls: object) -> object:
            p = original(config, walls)
            p.reorder_every = every
            return p

        monkeypatch.setattr(simulation, "_system_params", params)

    yield use


def test_the_users_order_survives_reordering(reorder_every: Callable[[int], None]) -> None:
    """Across a re-ordering (after step 250) every disk keeps its index: positions move by
    no more than a step's travel, diameters and masses are the same arrays, and each
    contact's (i, j) are two disks that touch. The engine's order is then the strips'."""
    reorder_every(250)
    start = fc.Simulation(small(), 5)  # shuffled: nearly every disk changes place
    perm = np.random.default_rng(2).permutation(start.N)
    args = (start.positions, start.diameters, start.velocities, start.angular_velocities)
    sim = fc.Simulation.from_state(start.config, *(a[perm] for a in args), walls=True)
    sim.step(249)
    before = sim.positions
    d, m = sim.diameters, sim.masses
    assert np.array_equal(sim._sys.order(), np.arange(sim.N))
    sim.step(1)
    order = sim._sys.order()
    assert np.count_nonzero(order != np.arange(sim.N)) > 0.9 * sim.N  # re-ordered
    assert np.array_equal(np.sort(order), np.arange(sim.N))
    speed = np.hypot(*sim.velocities.T).max()
    assert np.abs(sim.positions - before).max() <= 2 * speed * sim.config.dt
    assert np.array_equal(sim.diameters, d) and np.array_equal(sim.masses, m)
    # strips one largest diameter high, bottom to top, left to right within each
    y = sim.positions[order, 1]
    strip = np.floor((y - y.min()) / d.max())
    assert np.all(np.diff(strip) >= 0)
    x = sim.positions[order, 0]
    assert np.all(np.diff(x)[np.diff(strip) == 0] >= 0)
    sim.step(300)
    c = sim.contacts()
    pos = sim.positions
    inner = c.j >= 0
    i, j = c.i[inner], c.j[inner]
    gap = np.hypot(*(pos[i] - pos[j]).T) - 0.5 * (d[i] + d[j])
    assert len(gap) > 0 and np.all(gap < 0)


def test_reordering_changes_round_off_only(reorder_every: Callable[[int], None]) -> None:
    """Re-ordered every 250 steps or never, a compression follows the same trajectory to
    round-off: the per-disk sums run in another order (1 ulp per sum), amplified by the
    collisions of 1000 steps as in test_reordering_disks_permutes_the_trajectory."""
    runs = []
    for every in (0, 250):
        reorder_every(every)
        sim = fc.Simulation(small(), 6)
        sim.step(1000)
        runs.append(sim)
    a, b = runs
    assert not np.array_equal(a._sys.order(), b._sys.order())
    np.testing.assert_allclose(b.positions, a.positions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.velocities, a.velocities, rtol=0, atol=1e-9)
    assert a.sample().n_contacts == b.sample().n_contacts


def test_a_jammed_packing_keeps_its_springs_across_reorderings(
    reorder_every: Callable[[int], None], tmp_path: Path
) -> None:
    """Compressed by rigid walls to rho 0.80 (Z ~ 2.6, most contacts with a spring),
    then 1000 steps with the walls stopped: re-ordered four times or never, the disks
    end within 1e-10 d and the wall pressure within 1e-10 relative. Measured: 8e-13 d
    (round-off of the sums, slow to grow in a jammed packing); with the swapped pairs'
    springs left unnegated (a mutation tried once) 0.03 d."""
    reorder_every(0)
    cfg = fc.Config().replace(N=200, v_c=0.012, rho_start=0.62, wall_motion="rigid")
    sim = fc.Simulation(cfg, 11)
    sim.step(4000)
    assert sim.sample().Z > 2.3
    sim.checkpoint(tmp_path / "c.npz")
    ends = []
    for every in (0, 250):
        reorder_every(every)
        run = fc.Simulation.restore(tmp_path / "c.npz")
        run.set_wall_speed(0.0)
        run.step(1000)
        ends.append(run)
    a, b = ends
    assert np.count_nonzero(b._sys.order() != np.arange(b.N)) > b.N // 2
    np.testing.assert_allclose(b.positions, a.positions, rtol=0, atol=1e-10)
    assert b.sample().Pi == pytest.approx(a.sample().Pi, rel=1e-10)


def test_any_engine_order_shows_the_same_packing() -> None:
    """A state put in a random engine order reads the same through the API: positions,
    the contacts as pairs of the user's indices, and the quasi-static protocol's digest
    of the contact set (which must not see a re-ordering as a rearrangement)."""
    cfg = fc.Config().replace(N=200, v_c=0.012, rho_start=0.62, wall_motion="rigid")
    sim = fc.Simulation(cfg, 11)
    sim.step(4000)

    def pairs(c: Contacts) -> set[tuple[int, int]]:
        return {
            (min(i, j), max(i, j)) if j >= 0 else (i, j)
            for i, j in zip(c.i.tolist(), c.j.tolist(), strict=True)
        }

    before = (sim.positions, pairs(sim.contacts()), sim._sys.relaxation_state())
    state = sim._sys.state()
    state.order = np.random.default_rng(3).permutation(sim.N).astype(np.int32)
    sim._sys.set_state(state)
    assert np.array_equal(sim._sys.order(), state.order)
    assert np.array_equal(sim.positions, before[0])
    assert pairs(sim.contacts()) == before[1] and len(before[1]) > 200
    spans, _, _, contacts, digest = sim._sys.relaxation_state()
    assert (spans, contacts, digest) == (before[2][0], before[2][3], before[2][4])


THREADS_SCRIPT = """
import hashlib, sys
import forcechain as fc
{patch}
wet = {{"bridge_volume": 1.6e-8}} if sys.argv[2] == "wet" else {{}}
cfg = fc.Config().replace(N=1200, v_c=0.01, integrator=sys.argv[1], rho_start=0.62,
                          wall_motion="rigid", **wet)
sim = fc.Simulation(cfg, 5)
for n in (700, 1, 299, 1000):
    sim.step(n)
h = hashlib.sha256()
for a in (sim.positions, sim.velocities, sim.angular_velocities, sim.forces()):
    h.update(a.tobytes())
print(hashlib.sha256(sim._sys.order().tobytes()).hexdigest()[:8], h.hexdigest())
"""


@pytest.mark.parametrize(
    ("integrator", "wet"), [("verlet", "dry"), ("gear", "dry"), ("verlet", "wet")]
)
def test_reordering_gives_the_same_bits_on_any_thread_count(integrator: str, wet: str) -> None:
    """Eight re-orderings in 2000 steps, calls of any length, 1, 2 and 3 threads (the
    threaded step from 1000 disks on), dry and with capillary bridges (whose history
    has bridged pairs that do not touch): the same bits."""
    script = THREADS_SCRIPT.format(patch=PATCH.format(every=250))
    digests = set()
    for threads in ("1", "2", "3"):
        out = subprocess.run(
            [sys.executable, "-c", script, integrator, wet],
            env=dict(os.environ, OMP_NUM_THREADS=threads),
            capture_output=True,
            text=True,
            check=True,
        )
        digests.add(out.stdout.strip())
    assert len(digests) == 1, digests


def test_reordering_gives_the_same_bits_with_any_skin(
    integrator: str, reorder_every: Callable[[int], None]
) -> None:
    reorder_every(250)
    a = fc.Simulation(small(integrator, neighbor_skin=0.1), 3)
    b = fc.Simulation(small(integrator, neighbor_skin=0.6), 3)
    a.step(1500)
    b.step(1500)
    assert a._sys.rebuild_count != b._sys.rebuild_count
    assert state_bytes(a) == state_bytes(b)


def test_checkpoints_carry_the_order(
    integrator: str, reorder_every: Callable[[int], None], tmp_path: Path
) -> None:
    """A checkpoint between two re-orderings restores the engine's order with the
    state: the continuation is bit-identical. One taken at a re-ordering's step too."""
    reorder_every(250)
    ref = fc.Simulation(small(integrator), 4)
    ref.step(1600)
    for at in (1234, 1250):
        sim = fc.Simulation(small(integrator), 4)
        sim.step(at)
        sim.checkpoint(tmp_path / "c.npz")
        restored = fc.Simulation.restore(tmp_path / "c.npz")
        assert np.array_equal(restored._sys.order(), sim._sys.order())
        restored.step(1600 - at)
        assert state_bytes(restored) == state_bytes(ref)


def test_a_state_without_an_order_is_the_users_order(tmp_path: Path) -> None:
    """Checkpoints written before the engine re-ordered disks have no ``order``: they
    restore in the user's order, and bit-identically."""
    sim = fc.Simulation(small(), 4)
    sim.step(500)
    path = tmp_path / "c.npz"
    sim.checkpoint(path)
    with np.load(path) as z:
        data = {k: z[k] for k in z.files if k != "order"}
    np.savez(path, **data)
    restored = fc.Simulation.restore(path)
    sim.step(300)
    restored.step(300)
    assert state_bytes(restored) == state_bytes(sim)


def test_a_state_whose_order_is_no_permutation_is_refused() -> None:
    sim = fc.Simulation(small(), 4)
    state = sim._sys.state()
    order = np.arange(sim.N, dtype=np.int32)
    order[3] = 5
    state.order = order
    with pytest.raises(ValueError, match="order is not a permutation"):
        sim._sys.set_state(state)
