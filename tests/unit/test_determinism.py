"""Bit-reproducibility: seeds, thread counts, checkpoints, neighbour skin
(docs/guide.md#guarantees)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import forcechain as fc
from forcechain import _core
from forcechain.simulation import state_arrays

SCRIPT = """
import hashlib, sys
import forcechain as fc
form = sys.argv[3]  # dry, wet (capillary bridges), hertz, wet-hertz
law = {"contact_law": "hertz"} if "hertz" in form else {}
wet = {"bridge_volume": 1.6e-8} if "wet" in form else {}
scheme = sys.argv[1]  # an integrator, or overdamped (dynamics)
time = {"dynamics": "overdamped"} if scheme == "overdamped" else {"integrator": scheme}
cfg = fc.Config().replace(N=int(sys.argv[2]), v_c=0.002, rho_start=0.62, **time, **wet, **law)
sim = fc.Simulation(cfg, 5)
sim.step(2000)
h = hashlib.sha256()
for a in (sim.positions, sim.velocities, sim.angular_velocities, sim.forces()):
    h.update(a.tobytes())
print(h.hexdigest())
"""


def state_bytes(sim: fc.Simulation) -> bytes:
    st = state_arrays(sim._sys.state())
    return b"".join(np.ascontiguousarray(v).tobytes() for k, v in sorted(st.items()) if k != "step")


def small(integrator: str = "verlet", **changes: object) -> fc.Config:
    """200 disks compressed from 0.62; ``integrator`` "overdamped" for overdamped dynamics."""
    if integrator == "overdamped":
        changes = {"dynamics": "overdamped", **changes}
    else:
        changes = {"integrator": integrator, **changes}
    return fc.Config().replace(N=200, v_c=0.003, rho_start=0.62, **changes)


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
        ("verlet", 1200, "hertz"),
        ("gear", 1200, "wet-hertz"),
        ("overdamped", 1200, "dry"),
        ("overdamped", 1200, "hertz"),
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


def test_threaded_calls_of_any_length_give_the_same_bits() -> None:
    """With Verlet the threaded step works on copies whose threads' blocks lie a page and
    more apart (ThreadBlocks.h), copied in on entry and back on exit, for every rebuild and
    every health check: many short calls, with samples read between them, give the bits
    of one long call and of one thread."""
    cfg = small("verlet").replace(N=1200)
    before = _core.threads()
    ends = []
    try:
        for threads, calls in ((1, [1500]), (2, [1500]), (2, [1, 7, 300, 1023, 2, 167])):
            _core.set_threads(threads)
            sim = fc.Simulation(cfg, 4)
            for n in calls:
                sim.step(n)
                sim.sample()
            ends.append(state_bytes(sim))
    finally:
        _core.set_threads(before)
    assert sim._sys.rebuild_count > 5  # rebuilds inside the threaded calls
    assert ends[0] == ends[1] == ends[2]


@pytest.mark.parametrize("law", ["hooke", "hertz"])
def test_neighbor_skin_does_not_change_bits(integrator: str, law: str) -> None:
    """Forces of non-touching pairs are exact zeros and rows are sorted, so the list's
    extent and rebuild times never change a result, only the cost."""
    a = fc.Simulation(small(integrator, neighbor_skin=0.1, contact_law=law), 3)
    b = fc.Simulation(small(integrator, neighbor_skin=0.7, contact_law=law), 3)
    a.step(2000)
    b.step(2000)
    assert a._sys.rebuild_count != b._sys.rebuild_count
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)


def test_adaptive_skin_does_not_change_bits(integrator: str) -> None:
    """neighbor_skin = "auto" picks a new skin at every rebuild: the same bits as a fixed
    skin, with two threads too (the threaded step adapts it the same way)."""
    fixed = fc.Simulation(small(integrator, neighbor_skin=0.15), 3)
    fixed.step(2000)
    before = _core.threads()
    try:
        for threads in (1, 2):
            _core.set_threads(threads)
            big = small(integrator).replace(N=1200)  # threaded from 1000 disks on
            auto = fc.Simulation(big.replace(neighbor_skin="auto"), 3)
            ref = fc.Simulation(big.replace(neighbor_skin=0.15), 3)
            auto.step(1500)
            ref.step(1500)
            assert auto._sys.skin != 0.15  # it adapted
            assert state_bytes(auto) == state_bytes(ref)
    finally:
        _core.set_threads(before)
    auto = fc.Simulation(small(integrator, neighbor_skin="auto"), 3)
    auto.step(2000)
    assert state_bytes(auto) == state_bytes(fixed)


@pytest.mark.parametrize("law", ["hooke", "hertz"])
def test_checkpoint_restore_continues_bit_identically(
    integrator: str, law: str, tmp_path: Path
) -> None:
    ref = fc.Simulation(small(integrator, contact_law=law), 4)
    ref.step(2500)
    sim = fc.Simulation(small(integrator, contact_law=law), 4)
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


ISA_SCRIPT = """
import hashlib, sys
import forcechain as fc
from forcechain import _core
form = sys.argv[2]  # dry, wet (capillary bridges), hertz, wet-hertz
law = {"contact_law": "hertz"} if "hertz" in form else {}
wet = {"bridge_volume": 1.6e-8} if "wet" in form else {}
cfg = fc.Config().replace(
    N=200, v_c=0.012, integrator=sys.argv[1], rho_start=0.62, wall_motion="rigid", **wet, **law
)
sim = fc.Simulation(cfg, 11)
sim.step(4000)  # to rho ~ 0.8: dense steps run the SIMD kernel, dilute ones the scalar loop
h = hashlib.sha256()
for a in (sim.positions, sim.velocities, sim.angular_velocities, sim.forces()):
    h.update(a.tobytes())
print(_core.kernel_instruction_set(), sim.sample().Z, h.hexdigest())
"""


@pytest.mark.parametrize(
    ("integrator", "wet"),
    [
        ("verlet", "dry"),
        ("gear", "dry"),
        ("gear4", "dry"),
        ("verlet", "wet"),
        ("verlet", "hertz"),
        ("gear", "wet-hertz"),
    ],
)
def test_every_instruction_set_gives_the_same_bits(integrator: str, wet: str) -> None:
    """Each compiled copy of the hot loops (the contact kernel, dry and with capillary
    bridges, the integrators), forced in turn with FORCECHAIN_ISA, ends in the same state to the
    last bit."""
    copies = _core.instruction_sets()
    if len(copies) < 2:  # nothing to compare: say so instead of passing
        pytest.skip(f"this CPU runs one instruction-set copy only ({', '.join(copies)})")
    results = {}
    for isa in copies:
        env = dict(os.environ, FORCECHAIN_ISA=isa)
        out = subprocess.run(
            [sys.executable, "-c", ISA_SCRIPT, integrator, wet],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        assert out[0] == isa  # the copy asked for is the one that ran
        assert float(out[1]) > 2.0  # dense enough for the SIMD kernel
        results[isa] = out[2]
    assert len(results) == len(copies) >= 2 and len(set(results.values())) == 1, results


@pytest.mark.parametrize(
    ("mu", "wet", "law"),
    [
        (0.5, False, "hooke"),
        (0.05, False, "hooke"),
        (0.05, True, "hooke"),
        (0.05, False, "hertz"),
        (0.05, True, "hertz"),
    ],
)
def test_every_pair_path_gives_the_same_bits(mu: float, wet: bool, law: str) -> None:
    """The pair loop has three paths: one pair at a time (dilute), and the SIMD kernel
    either with the full law on every slot or stuck-first (every slot as if its contact
    stuck, then the sliding ones again with the full law); wet (capillary bridges), each
    with the bridge law. A fast compression with little friction makes many contacts
    slide: each path, forced for the whole run, ends in the same state to the last bit
    as the automatic choice. Wet, bridges also hold between disks apart and rupture.
    The Hertzian law (every loop's Hertz instance) likewise."""
    bridge = {"bridge_volume": 1.6e-8} if wet else {}
    cfg = fc.Config().replace(
        N=400,
        v_c=0.02,
        mu=mu,
        rho_start=0.62,
        rho_end=0.86,
        wall_motion="rigid",
        contact_law=law,
        **bridge,
    )
    runs, sliding, apart = {}, 0, 0
    for path in ("auto", "scalar", "simd_full", "simd_stuck_first"):
        sim = fc.Simulation(cfg, 8)
        _core.debug.set_pair_path(sim._sys, path)
        for _ in range(16):
            sim.step(300)
            if path == "auto":  # contacts at the Coulomb cap; bridges beyond a touch
                c = sim.contacts()
                sliding += int(np.count_nonzero(np.abs(c.ft) >= mu * np.abs(c.fn) * (1 - 1e-12)))
                apart += int(np.count_nonzero(state_arrays(sim._sys.state())["hist_flags"] == 2))
        assert sim.sample().Z > 2.5  # dense: the SIMD kernel runs where allowed
        runs[path] = state_bytes(sim)
    assert sliding > 100  # the stuck-first form's second pass has work
    assert (apart > 100) == wet  # flag kBridge alone: a bridge holds between disks apart
    assert len(set(runs.values())) == 1, [p for p in runs if runs[p] != runs["auto"]]


@pytest.mark.parametrize("order", ["lattice", "shuffled"])
def test_result_ring_gives_the_threaded_bits(order: str) -> None:
    """The one-thread dense pass keeps its slot results in a ring of block buffers
    (NeighborList::ringBuffers) where every disk's terms come from its block or the few
    before it, as in the lattice order; a shuffled order has partners blocks apart, and
    the pass then uses the global layout. Either way the bits are the threaded step's
    (whose layout is always global). 4200 disks (five blocks of 1024 rows), compressed
    to rho ~ 0.8 so that the SIMD path runs."""
    cfg = fc.Config().replace(
        N=4200, v_c=0.05, integrator="verlet", rho_start=0.62, wall_motion="rigid"
    )
    start = fc.Simulation(cfg, 11)
    args = [start.positions, start.diameters, start.velocities, start.angular_velocities]
    if order == "shuffled":
        perm = np.random.default_rng(1).permutation(cfg.N)
        args = [a[perm] for a in args]
    ends, rings = [], []
    before = _core.threads()
    try:
        for threads in (1, 2):
            _core.set_threads(threads)
            sim = fc.Simulation.from_state(cfg, *args, walls=True)
            sim.step(5000)
            rings.append(_core.debug.result_ring(sim._sys))
            ends.append(state_bytes(sim))
    finally:
        _core.set_threads(before)
    assert sim.sample().Z > 2.5  # dense: the blocked SIMD pass ran
    assert ends[0] == ends[1]
    if order == "lattice":
        assert 1 <= rings[0] <= 4
    else:
        assert rings[0] == 0


CHOICE_SCRIPT = """
import os, sys
import forcechain as fc
from forcechain import _core, simulation
sim = fc.Simulation(fc.Config.preset("reference").replace(N=int(sys.argv[1])), 2)
print(_core.kernel_instruction_set(), simulation._ISA_CHOSEN.get("isa"))
"""


def test_the_measured_instruction_set_choice() -> None:
    """The first Simulation of a process (N >= 500) measures the AVX-512 and AVX2 copies
    and runs one of them; FORCECHAIN_ISA, when set, is obeyed unmeasured; a small system
    measures nothing. (Every copy's bits are the same: the test above.)"""
    copies = _core.instruction_sets()
    if "avx512f" not in copies:
        pytest.skip(f"this CPU has no AVX-512 copy to choose against ({', '.join(copies)})")

    def run(n: int, **env: str) -> list[str]:
        environ = {k: v for k, v in os.environ.items() if k != "FORCECHAIN_ISA"} | env
        out = subprocess.run(
            [sys.executable, "-c", CHOICE_SCRIPT, str(n)],
            env=environ,
            capture_output=True,
            text=True,
            check=True,
        )
        return out.stdout.split()

    active, chosen = run(2000)
    assert chosen in ("avx512f", "avx2") and active == chosen
    assert run(2000, FORCECHAIN_ISA="sse2") == ["sse2", "None"]
    assert run(100) == ["avx512f", "None"]  # too small to measure: the best copy


def test_overdamped_dynamics_is_bit_reproducible(tmp_path: Path) -> None:
    """Overdamped dynamics (frictional, the reference disks) under the guarantees every
    scheme has: the same seed the same bits, another seed other bits; the skin does not
    change a bit; a checkpoint continues bit-identically (threads: the test above)."""
    a, b = fc.Simulation(small("overdamped"), 9), fc.Simulation(small("overdamped"), 9)
    a.step(1500)
    b.step(1500)
    assert state_bytes(a) == state_bytes(b)
    other = fc.Simulation(small("overdamped"), 10)
    other.step(1500)
    assert state_bytes(a) != state_bytes(other)
    thin = fc.Simulation(small("overdamped", neighbor_skin=0.1), 3)
    thick = fc.Simulation(small("overdamped", neighbor_skin=0.7), 3)
    thin.step(3000)
    thick.step(3000)
    assert state_bytes(thin) == state_bytes(thick)
    ref = fc.Simulation(small("overdamped"), 4)
    ref.step(2500)
    sim = fc.Simulation(small("overdamped"), 4)
    sim.step(1234)
    sim.checkpoint(tmp_path / "state.npz")
    restored = fc.Simulation.restore(tmp_path / "state.npz")
    restored.step(2500 - 1234)
    assert state_bytes(restored) == state_bytes(ref)
