"""The Verlet list equals brute force, and contacts survive rebuilds
(docs/validation.md#physics-tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import forcechain as fc
from tests.conftest import free_config


def brute_pairs(pos: np.ndarray, d: np.ndarray, skin: float) -> set[tuple[int, int]]:
    diff = pos[:, None, :] - pos[None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    cut = 0.5 * (d[:, None] + d[None, :]) + skin
    i, j = np.nonzero(np.triu(dist < cut, k=1))
    return set(zip(i.tolist(), j.tolist(), strict=True))


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(1, 150),
    box=st.floats(2.0, 30.0),
    r_p=st.floats(0.0, 0.8),
    skin=st.floats(0.01, 1.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_verlet_list_equals_brute_force(
    n: int, box: float, r_p: float, skin: float, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, box, size=(n, 2))
    d = 1 + r_p * (rng.random(n) - 0.5)
    cfg = free_config(r_p=r_p, neighbor_skin=skin)
    sim = fc.Simulation.from_state(cfg, pos, d)
    sim._sys.rebuild_neighbors()
    pi, pj, _, _ = sim._sys.neighbor_pairs()
    got = set(zip(pi.tolist(), pj.tolist(), strict=True))
    assert got == brute_pairs(pos, d, skin)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), skin=st.floats(0.02, 0.6))
def test_wall_pairs_equal_brute_force(seed: int, skin: float) -> None:
    cfg = fc.Config().replace(N=60, neighbor_skin=skin, v_init=1.0, rho_start=0.55)
    sim = fc.Simulation(cfg, seed % 1000)
    sim.step(37)
    sim._sys.rebuild_neighbors()
    _, _, wi, wj = sim._sys.neighbor_pairs()
    pos, d, w = sim.positions, sim.diameters, sim.wall_positions
    dist = np.hypot(*(pos[:, None, :] - w[None, :, :]).transpose(2, 0, 1))
    i, k = np.nonzero(dist < 0.5 * d[:, None] + 0.5 + skin)
    assert set(zip(wi.tolist(), wj.tolist(), strict=True)) == set(
        zip(i.tolist(), k.tolist(), strict=True)
    )


def assert_contacts_are_the_overlaps(sim: fc.Simulation) -> int:
    """The engine's interior contacts are exactly the overlapping pairs; their number."""
    c = sim.contacts()
    interior = c.j >= 0
    got = set(zip(c.i[interior].tolist(), c.j[interior].tolist(), strict=True))
    assert got == brute_pairs(sim.positions, sim.diameters, 0.0)
    return len(got)


def test_contacts_equal_brute_force_overlaps_while_moving() -> None:
    """A hot gas compressed fast with a thin skin: at every check the engine's contacts
    are exactly the overlapping pairs (the rebuild criterion never misses one)."""
    cfg = fc.Config().replace(N=200, v_init=0.5, v_c=0.01, neighbor_skin=0.05)
    sim = fc.Simulation(cfg, 11)
    checked = 0
    for _ in range(60):
        sim.step(25)
        checked += assert_contacts_are_the_overlaps(sim)
    assert checked > 100
    assert sim._sys.rebuild_count > 20


@pytest.mark.parametrize("dense, K", [(True, 23.0), (False, 70.0)])
@pytest.mark.parametrize("u", [2e-5, 1e-4, 1e-3])
@pytest.mark.parametrize("bridge", [0.0, 0.004])
def test_adaptive_skin_settles_at_the_cost_optimum(
    dense: bool, K: float, u: float, bridge: float
) -> None:
    """The rule of neighbor_skin = "auto" (RebuildCriterion.h), iterated on lists that
    last room / (2 u) steps (disks moving u d per step): it settles at the room
    sqrt(2 u K) that balances the listed pairs' cost against the rebuilds', changes by
    at most 2x per rebuild, and keeps the room within [max(0.01, b), 0.5] d."""
    from forcechain import _core

    skin, rooms = 0.15 + bridge, []
    for _ in range(40):
        room = skin - bridge
        lasted = max(1, int(room / (2 * u)))
        nxt = _core.adapted_skin(skin, bridge, lasted, dense)
        assert 0.5 - 1e-12 <= (nxt - bridge) / room <= 2 + 1e-12
        assert max(0.01, bridge) - 1e-15 <= nxt - bridge <= 0.5 + 1e-15
        skin = nxt
        rooms.append(skin - bridge)
    best = min(max(np.sqrt(2 * u * K), max(0.01, bridge)), 0.5)
    assert rooms[-1] == pytest.approx(best, rel=0.05)  # int() rounding of the steps
    assert rooms[-1] == pytest.approx(rooms[-2], rel=0.02)  # settled


def test_adaptive_skin_follows_the_motion(tmp_path: Path) -> None:
    """neighbor_skin = "auto" in the engine: a hot gas's lists run out within a few
    steps, so its skin grows; a packing compressed fast and then slowly lists for
    thousands of steps, so its skin shrinks; the contacts stay exactly the overlapping
    pairs throughout, and a checkpoint resumes at the skin it had."""
    gas = fc.Simulation(free_config(N=200, v_init=1.0, L=30.0, neighbor_skin="auto"), 4)
    gas.step(400)  # lists at 0.15 d last ~4 steps at v ~ 1 d / tau_c
    assert gas._sys.skin > 0.3
    cfg = fc.Config().replace(
        N=200, v_c=0.02, rho_start=0.62, rho_end=0.86, wall_motion="rigid", neighbor_skin="auto"
    )
    dense = fc.Simulation(cfg, 8)
    dense.step(2300)  # compressed to rho ~ 0.82
    dense.set_wall_speed(0.002)  # walls 4e-5 d per step: lists last ~2000 steps
    for _ in range(16):
        dense.step(500)
        assert_contacts_are_the_overlaps(dense)
    assert dense.sample().Z > 3
    assert 0.01 <= dense._sys.skin < 0.075  # half the first skin, 0.15 d, or less
    dense.checkpoint(tmp_path / "c.npz")
    assert fc.Simulation.restore(tmp_path / "c.npz")._sys.skin == dense._sys.skin
