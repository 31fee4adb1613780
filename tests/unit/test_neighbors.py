"""The Verlet list equals brute force, and contacts survive rebuilds (SPEC §13)."""

from __future__ import annotations

import numpy as np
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


def test_contacts_equal_brute_force_overlaps_while_moving() -> None:
    """A hot gas compressed fast with a thin skin: at every check the engine's contacts
    are exactly the overlapping pairs (the rebuild criterion never misses one)."""
    cfg = fc.Config().replace(N=200, v_init=0.5, v_c=0.01, neighbor_skin=0.05)
    sim = fc.Simulation(cfg, 11)
    checked = 0
    for _ in range(60):
        sim.step(25)
        c = sim.contacts()
        interior = c.j >= 0
        got = set(zip(c.i[interior].tolist(), c.j[interior].tolist(), strict=True))
        assert got == brute_pairs(sim.positions, sim.diameters, 0.0)
        checked += len(got)
    assert checked > 100
    assert sim._sys.rebuild_count > 20
