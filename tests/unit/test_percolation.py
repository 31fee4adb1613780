"""Exact percolation thresholds equal brute-force threshold scans (docs/model.md#observables,
docs/validation.md#physics-tests)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import forcechain as fc
from forcechain import _core

LEFT, RIGHT, BOTTOM, TOP = 1, 2, 4, 8


def spans(
    members: np.ndarray, ci: np.ndarray, cj: np.ndarray, touch: np.ndarray, a: int, b: int
) -> bool:
    """Does the subgraph on ``members`` connect a disk touching wall a to one touching b?"""
    n = len(members)
    keep = members[ci] & members[cj]
    g = coo_matrix((np.ones(keep.sum()), (ci[keep], cj[keep])), shape=(n, n))
    _, label = connected_components(g, directed=False)
    la = set(label[members & ((touch & a) != 0)].tolist())
    lb = set(label[members & ((touch & b) != 0)].tolist())
    return bool(la & lb)


def brute_threshold(
    f: np.ndarray, ci: np.ndarray, cj: np.ndarray, touch: np.ndarray, a: int, b: int
) -> float:
    """sup{F : {f_i > F <f>} spans}, scanning every distinct level from the top."""
    fmean = f.mean()
    for level in np.unique(f[f > 0])[::-1]:
        if spans(f >= level, ci, cj, touch, a, b):
            return float(level / fmean)
    return -1.0


def thresholds(f, ci, cj, touch):
    return _core.percolation_thresholds(
        np.asarray(f, float),
        np.asarray(ci, np.int32),
        np.asarray(cj, np.int32),
        np.asarray(touch, np.uint8),
        float(np.mean(f)),
    )


@settings(max_examples=150, deadline=None)
@given(
    n=st.integers(2, 40),
    density=st.floats(0.02, 0.4),
    levels=st.integers(1, 8),
    seed=st.integers(0, 2**32 - 1),
)
def test_thresholds_equal_brute_force_on_random_networks(n, density, levels, seed) -> None:
    rng = np.random.default_rng(seed)
    iu, ju = np.triu_indices(n, k=1)
    pick = rng.random(iu.size) < density
    ci, cj = iu[pick], ju[pick]
    # few distinct levels make ties common; some disks with f = 0
    f = rng.integers(0, levels + 1, size=n).astype(float)
    if f.sum() == 0:
        f[0] = 1.0
    touch = (rng.random(n) < 0.2) * LEFT | (rng.random(n) < 0.2) * RIGHT
    touch |= (rng.random(n) < 0.2) * BOTTOM | (rng.random(n) < 0.2) * TOP
    fx, fy = thresholds(f, ci, cj, touch)
    assert fx == pytest.approx(brute_threshold(f, ci, cj, touch, LEFT, RIGHT), abs=1e-12)
    assert fy == pytest.approx(brute_threshold(f, ci, cj, touch, BOTTOM, TOP), abs=1e-12)
    # the definition directly: the set spans just below F* and not at F*
    fmean = f.mean()
    for fs, a, b in ((fx, LEFT, RIGHT), (fy, BOTTOM, TOP)):
        if fs >= 0:
            assert spans(f > fs * fmean * (1 - 1e-9), ci, cj, touch, a, b)
            assert not spans(f > fs * fmean * (1 + 1e-9), ci, cj, touch, a, b)


def lattice(n: int):
    """n x n square lattice of disks, nearest-neighbour contacts, walls on all sides."""
    idx = np.arange(n * n).reshape(n, n)  # idx[row, col]
    ci = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    cj = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    touch = np.zeros(n * n, np.uint8)
    touch[idx[:, 0]] |= LEFT
    touch[idx[:, -1]] |= RIGHT
    touch[idx[0, :]] |= BOTTOM
    touch[idx[-1, :]] |= TOP
    return idx, ci, cj, touch


def test_lattice_with_a_weak_column() -> None:
    """A column of weak disks (f = 0.5) cuts every x path at force 0.5, while the strong
    columns (f = 1) carry y: F*_x = 0.5/<f>, F*_y = 1/<f>."""
    n = 9
    idx, ci, cj, touch = lattice(n)
    f = np.ones(n * n)
    f[idx[:, 4]] = 0.5
    fx, fy = thresholds(f, ci, cj, touch)
    assert fx == pytest.approx(0.5 / f.mean())
    assert fy == pytest.approx(1.0 / f.mean())


def test_lattice_strong_chain() -> None:
    """One strong row (f = 3) in a weak lattice (f = 1): F*_x = 3/<f>; y needs the weak
    disks: F*_y = 1/<f>. Removing a lattice bond column kills x contact percolation."""
    n = 7
    idx, ci, cj, touch = lattice(n)
    f = np.ones(n * n)
    f[idx[3, :]] = 3.0
    fx, fy = thresholds(f, ci, cj, touch)
    assert fx == pytest.approx(3.0 / f.mean())
    assert fy == pytest.approx(1.0 / f.mean())
    # cut every horizontal bond between columns 2 and 3: nothing spans in x
    horizontal_cut = np.isin(ci, idx[:, 2]) & np.isin(cj, idx[:, 3])
    fx, fy = thresholds(f, ci[~horizontal_cut], cj[~horizontal_cut], touch)
    assert fx == -1.0
    assert fy == pytest.approx(1.0 / f.mean())


def test_contact_percolation_flags_match_connected_components() -> None:
    cfg = fc.Config().replace(N=150, v_c=0.01, rho_end=0.86, d_rho_sample=0.01)
    sim = fc.Simulation(cfg, 4)
    seen = set()
    for s in sim.compress():
        c = sim.contacts()
        interior = c.j >= 0
        touch = np.zeros(sim.N, np.uint8)
        for w, bit in ((-1, LEFT), (-2, RIGHT), (-3, BOTTOM), (-4, TOP)):
            touch[c.i[c.j == w]] |= bit
        members = np.ones(sim.N, bool)
        ci, cj = c.i[interior], c.j[interior]
        assert s.percolates_x == spans(members, ci, cj, touch, LEFT, RIGHT)
        assert s.percolates_y == spans(members, ci, cj, touch, BOTTOM, TOP)
        # the quasi-static protocol's cheap geometric check agrees
        assert sim._sys.contact_network_spans() == s.percolates
        seen.add(s.percolates)
    assert seen == {True, False}


def test_snapshot_spanning_cluster_agrees_with_the_engine_threshold() -> None:
    """The file-side spanning rule (analysis/network.py, used by the figures) and the
    engine's exact threshold F* state the same rule: the disks above F <f> span for F
    just below F*, and not just above it."""
    from forcechain.analysis.network import spanning_disks

    cfg = fc.Config().replace(N=300, v_c=0.01, rho_start=0.62, rho_end=0.86)
    sim = fc.Simulation(cfg, 5)
    checked = 0
    for s in sim.compress():
        if s.F_star <= 0.2 or s.rho < 0.83:
            continue
        snap = sim.snapshot()
        c = snap.contacts
        f_mean = snap.f.mean()
        for side, F in ((-1, s.F_star * (1 - 1e-9)), (1, s.F_star * (1 + 1e-9))):
            members = snap.f > F * f_mean
            assert spanning_disks(members, c.i, c.j).any() == (side < 0)
        checked += 1
    assert checked >= 3
