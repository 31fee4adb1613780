"""Persistence diagrams of force networks (forcechain.topology): hand-built networks
with known diagrams, beta0 against a union-find of the same filtration, storage in the
realization files and ``forcechain topology`` on an existing run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import forcechain as fc
from forcechain import topology as tp
from forcechain.runner import realization_path

from .test_runner import small_ensemble


def disk_forces(i: np.ndarray, j: np.ndarray, fn: np.ndarray, n: int) -> np.ndarray:
    f = np.zeros(n)
    np.add.at(f, i, fn)
    np.add.at(f, j, fn)
    return f


def diagrams(edges: list[tuple[int, int, float]], f: np.ndarray | None = None, **kw):  # type: ignore[no-untyped-def]
    i, j, fn = (np.array(x) for x in zip(*edges, strict=True))
    n = int(max(i.max(), j.max())) + 1
    f = disk_forces(i, j, fn.astype(float), n) if f is None else f
    return tp.persistence_diagrams(i, j, fn, f, f_mean=1.0, **kw)


def test_triangle_has_no_loop() -> None:
    """A loop closed by a triangle is filled as it closes: no beta1 point."""
    b0, b1 = diagrams([(0, 1, 3.0), (1, 2, 2.0), (2, 0, 1.0)])
    assert b1.shape == (0, 2)
    # disks at f = 4, 5, 3: disk 1 is oldest; 0 joins at 3, 2 at 2; the cluster lives on
    np.testing.assert_array_equal(b0, [[5.0, 0.0], [4.0, 3.0], [3.0, 2.0]])


def test_square_loop_is_born_at_its_weakest_contact() -> None:
    b0, b1 = diagrams([(0, 1, 4.0), (1, 2, 3.0), (2, 3, 2.0), (3, 0, 1.0)])
    np.testing.assert_array_equal(b1, [[1.0, 0.0]])  # never filled: dies at force 0
    assert tp.total_persistence(b1) == 1.0
    assert tp.betti_number(b1, 0.5) == 1 and tp.betti_number(b1, 1.5) == 0


def test_square_filled_by_a_weaker_diagonal() -> None:
    """The loop closes at 2 and dies at 1, when the diagonal brings two triangles."""
    _, b1 = diagrams([(0, 1, 4.0), (1, 2, 3.0), (2, 3, 2.0), (3, 0, 2.0), (0, 2, 1.0)])
    np.testing.assert_array_equal(b1, [[2.0, 1.0]])


def test_two_clusters_merge_at_the_bridge_force() -> None:
    """a-b at 5 and c-d at 4 joined by b-c at 1: the younger cluster (born at 4 + 1 =
    5 at disk c, against 5 + 1 = 6 at disk b) dies at 1. With vertex = "contact" the
    clusters are born at their strongest contacts, 5 and 4."""
    edges = [(0, 1, 5.0), (2, 3, 4.0), (1, 2, 1.0)]
    b0, b1 = diagrams(edges)
    assert b1.size == 0
    assert [5.0, 1.0] in b0.tolist() and [6.0, 0.0] in b0.tolist()
    b0c, _ = diagrams(edges, vertex="contact")
    np.testing.assert_array_equal(b0c, [[5.0, 0.0], [4.0, 1.0]])


def test_ties_give_no_zero_length_points() -> None:
    """Equal forces everywhere: every disk is born at its f_i and joins at once; only
    the cluster (and the loop of the square) remain."""
    b0, b1 = diagrams([(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 0, 1.0)], vertex="contact")
    np.testing.assert_array_equal(b0, [[1.0, 0.0]])
    np.testing.assert_array_equal(b1, [[1.0, 0.0]])


def test_walls_and_disks_without_contacts_are_left_out() -> None:
    i, j, fn = np.array([0, 1, 2]), np.array([1, -1, -3]), np.array([2.0, 5.0, 7.0])
    b0, b1 = tp.persistence_diagrams(i, j, fn, np.array([2.0, 7.0, 7.0]), f_mean=1.0)
    np.testing.assert_array_equal(b0, [[7.0, 0.0]])  # disk 2 has walls only; 0 joins at once
    assert b1.size == 0
    empty = tp.persistence_diagrams(np.array([2]), np.array([-2]), np.array([1.0]), np.ones(3))
    assert empty[0].shape == empty[1].shape == (0, 2)


def union_find_beta0(i: np.ndarray, j: np.ndarray, fn: np.ndarray, f: np.ndarray) -> list:  # type: ignore[type-arg]
    """Elder rule by hand: disks enter at f_i, contacts at |F_n| in decreasing order;
    joining two clusters kills the one with the weaker oldest disk."""
    events = sorted(
        [(f[v], 0, v, v) for v in set(i) | set(j)]
        + [(x, 1, a, b) for a, b, x in zip(i, j, fn, strict=True)],
        key=lambda e: (-e[0], e[1]),
    )
    parent: dict[int, int] = {}
    peak: dict[int, float] = {}

    def find(v: int) -> int:
        while parent[v] != v:
            v = parent[v]
        return v

    points = []
    for value, kind, a, b in events:
        if kind == 0:
            parent[a], peak[a] = a, value
            continue
        ra, rb = find(a), find(b)
        if ra == rb:
            continue
        young, old = (ra, rb) if peak[ra] < peak[rb] else (rb, ra)
        if peak[young] > value:  # zero-length pairs are not points
            points.append((peak[young], value))
        parent[young] = old
    roots = {find(v) for v in parent}
    points += [(peak[r], 0.0) for r in roots]
    return sorted(points)


@pytest.mark.parametrize("seed", range(5))
def test_beta0_equals_union_find_merge_forces(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 40
    pairs = {tuple(sorted(rng.choice(n, 2, replace=False))) for _ in range(70)}
    i, j = (np.array(x) for x in zip(*sorted(pairs), strict=True))
    fn = rng.exponential(1.0, i.size)
    f = disk_forces(i, j, fn, n)
    b0, _ = tp.persistence_diagrams(i, j, fn, f, f_mean=1.0)
    expected = union_find_beta0(i, j, fn, f)
    np.testing.assert_allclose(sorted(map(tuple, b0)), expected, rtol=0, atol=1e-12)


def test_distances() -> None:
    """One point (b, d) against an empty diagram: bottleneck (b - d)/2 (to the diagonal
    in the L-infinity norm); Wasserstein-1 the same for one point."""
    a = np.array([[3.0, 1.0]])
    empty = np.zeros((0, 2))
    assert tp.bottleneck_distance(a, empty) == pytest.approx(1.0)
    assert tp.wasserstein_distance(a, empty) == pytest.approx(1.0)
    assert tp.bottleneck_distance(a, a) == pytest.approx(0.0, abs=1e-12)
    assert tp.bottleneck_distance(a, np.array([[3.5, 1.0]])) == pytest.approx(0.5)


def test_stored_with_every_snapshot_and_added_to_old_runs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    fc.run(small_ensemble(realizations=2), out, jobs=1)
    ens = fc.open(out)
    for r in ens.realizations.values():
        previous = None
        for snap in r["snapshots"]:
            b0, b1 = tp.snapshot_diagrams(snap)
            np.testing.assert_array_equal(snap["persistence/b0"], b0)
            np.testing.assert_array_equal(snap["persistence/b1"], b1)
            if previous is None:
                assert np.all(np.isnan(snap["persistence/distances"]))
            else:
                np.testing.assert_array_equal(
                    snap["persistence/distances"], tp.distances(previous, (b0, b1))
                )
            previous = (b0, b1)
    result = fc.analyze(out)
    t = result.topology
    assert len(t["topology_rho"]) == len(ens.realizations[0]["snapshots"])
    assert np.isnan(t["topology_bottleneck0"][0])  # no previous snapshot
    assert t["topology_TP1"][-1] > 0  # a dense packing has loops
    # an old run without diagrams: `forcechain topology` adds them, nothing else changes
    with h5py.File(realization_path(out, 0), "r") as h5:
        before = h5["samples/Z"][()]
    for k in (0, 1):
        data = fc.io.hdf5.read_realization(realization_path(out, k))
        for snap in data["snapshots"]:
            for key in ("b0", "b1", "distances"):
                del snap[f"persistence/{key}"]
        fc.io.hdf5.write_realization(
            realization_path(out, k), data["samples"], data["snapshots"], data["attrs"]
        )
    assert not fc.analyze(out).topology
    res = subprocess.run(
        [sys.executable, "-m", "forcechain.cli", "topology", str(out)],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert "2 realization file(s)" in res.stdout
    assert json.dumps(fc.analyze(out).topology) == json.dumps(t)  # NaN-safe equality
    with h5py.File(realization_path(out, 0), "r") as h5:
        np.testing.assert_array_equal(h5["samples/Z"][()], before)
        assert h5["snapshots/0000/persistence/b0"].attrs["units"] == "<f>"


def test_bad_directories_exit_2(tmp_path: Path) -> None:
    def topology(d: Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "forcechain.cli", "topology", str(d)],
            capture_output=True,
            text=True,
        )

    out = tmp_path / "nosnap"
    fc.run(small_ensemble(realizations=1, d_rho_snapshot=1.0), out, jobs=1)
    data = fc.io.hdf5.read_realization(realization_path(out, 0))
    fc.io.hdf5.write_realization(realization_path(out, 0), data["samples"], [], data["attrs"])
    res = topology(out)
    assert res.returncode == 2 and "no snapshots" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
    # a snapshot that lost its contact arrays
    out2 = tmp_path / "nocontacts"
    fc.run(small_ensemble(realizations=1), out2, jobs=1)
    data = fc.io.hdf5.read_realization(realization_path(out2, 0))
    for snap in data["snapshots"]:
        for key in [k for k in snap if k.startswith(("contacts/", "persistence/"))]:
            del snap[key]
    fc.io.hdf5.write_realization(
        realization_path(out2, 0), data["samples"], data["snapshots"], data["attrs"]
    )
    res = topology(out2)
    assert res.returncode == 2 and "snapshot 0 has no contacts" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    res = topology(tmp_path / "missing")
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
