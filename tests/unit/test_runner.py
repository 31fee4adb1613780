"""Ensembles on disk: executors, resume after SIGKILL, refusal, sweeps, export (docs/guide.md,
docs/guide.md#guarantees)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

import forcechain as fc
from forcechain.io.export import read_xyz
from forcechain.runner import realization_path


def small_ensemble(**changes: object) -> fc.Config:
    """Three short realizations (~0.3 s each): 120 disks, fast walls, coarse samples."""
    base = dict(
        N=120,
        v_c=0.004,
        rho_start=0.6,
        rho_end=0.86,
        d_rho_sample=0.005,
        d_rho_snapshot=0.05,
        realizations=3,
    )
    base.update(changes)
    return fc.Config().replace(**base)


def datasets(out: Path) -> dict[str, np.ndarray]:
    """Every stored dataset of every realization file, by path."""
    found: dict[str, np.ndarray] = {}
    for path in sorted(out.glob("realization_*.h5")):
        with h5py.File(path, "r") as h5:

            def visit(name: str, obj: object, stem: str = path.name) -> None:
                if isinstance(obj, h5py.Dataset):
                    found[f"{stem}/{name}"] = obj[()]

            h5.visititems(visit)
    return found


def assert_same_results(a: Path, b: Path) -> None:
    da, db = datasets(a), datasets(b)
    assert da.keys() == db.keys() and da
    for key in da:
        assert np.array_equal(da[key], db[key], equal_nan=True), key


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref")
    summary = fc.run(small_ensemble(), out, jobs=1)
    assert summary.completed == [0, 1, 2] and not summary.failed
    return out


def test_one_and_two_workers_and_threads_give_identical_files(
    reference_run: Path, tmp_path: Path
) -> None:
    fc.run(small_ensemble(), tmp_path / "two", jobs=2)
    assert_same_results(reference_run, tmp_path / "two")
    with ThreadPoolExecutor(2) as pool:  # any concurrent.futures executor
        fc.run(small_ensemble(), tmp_path / "threads", executor=pool)
    assert_same_results(reference_run, tmp_path / "threads")


def test_dask_local_cluster_gives_identical_files(reference_run: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("dask.distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        fc.run(small_ensemble(), tmp_path / "dask", executor=client)
    assert_same_results(reference_run, tmp_path / "dask")


def test_stored_samples_and_metadata(reference_run: Path) -> None:
    ens = fc.open(reference_run)
    assert ens.R == 3
    Z = ens.samples("Z")
    assert Z.shape == (3, 53)
    np.testing.assert_allclose(ens.samples("rho")[0], 0.6 + 0.005 * np.arange(53))
    r0 = ens.realizations[0]
    assert r0["attrs"]["status"] == "complete"
    assert int(r0["attrs"]["seed"]) == fc.realization_seed(ens.config.seed, 0)
    assert len(r0["snapshots"]) == 6  # 0.60, 0.65, ..., 0.85
    with h5py.File(realization_path(reference_run, 0), "r") as h5:
        assert h5["samples/Pi"].attrs["units"] == "m g / d"
        assert h5["snapshots/0000/positions"].attrs["units"] == "d"
    # the stored run equals a direct simulation of realization 1
    sim = fc.Simulation(ens.config, fc.realization_seed(ens.config.seed, 1))
    direct = np.array([s.Z for s in sim.compress()])
    np.testing.assert_array_equal(direct, Z[1])


def test_extending_an_ensemble_keeps_the_done_realizations(
    reference_run: Path, tmp_path: Path
) -> None:
    out = tmp_path / "grow"
    fc.run(small_ensemble(realizations=2), out, jobs=1)
    before = realization_path(out, 0).stat().st_mtime_ns
    summary = fc.run(small_ensemble(realizations=3), out, jobs=1)
    assert summary.skipped == [0, 1] and summary.completed == [2]
    assert realization_path(out, 0).stat().st_mtime_ns == before
    assert_same_results(reference_run, out)


def test_changed_config_is_refused_and_force_restarts(tmp_path: Path) -> None:
    out = tmp_path / "run"
    fc.run(small_ensemble(realizations=1), out, jobs=1)
    with pytest.raises(fc.ConfigError, match="another configuration"):
        fc.run(small_ensemble(realizations=1, mu=0.3), out, jobs=1)
    summary = fc.run(small_ensemble(realizations=1, mu=0.3), out, jobs=1, force=True)
    assert summary.completed == [0]
    assert fc.open(out).config.mu == 0.3


CLI = [sys.executable, "-m", "forcechain.cli"]


def write_config(path: Path, cfg: fc.Config) -> Path:
    path.write_text(cfg.to_toml())
    return path


def test_sigkill_at_random_moments_then_resume_is_bit_identical(tmp_path: Path) -> None:
    """Interrupted once by Ctrl-C, then the whole process group is killed (SIGKILL)
    three times at random moments; each rerun resumes. Files are never half-written,
    and the result equals the uninterrupted run bit for bit."""
    cfg = small_ensemble(N=400, v_c=0.001)  # ~3 s per realization: kills land mid-run
    reference_run = tmp_path / "uninterrupted"
    fc.run(cfg, reference_run, jobs=2)
    cfg_file = write_config(tmp_path / "c.toml", cfg)
    out = tmp_path / "killed"
    cmd = [*CLI, "run", str(cfg_file), "--out", str(out), "--jobs", "2", "--checkpoint-every", "2"]
    rng = random.Random(7)
    # Ctrl-C first: a clean stop with one line on stderr and exit code 130
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    time.sleep(1.5)
    interrupted = proc.poll() is None
    if interrupted:
        os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    if interrupted:
        assert proc.returncode == 130
        expected = "forcechain: error: interrupted; rerun the same command to resume"
        assert err.strip().splitlines() == [expected]
    kills = 0
    for _ in range(3):
        proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
        time.sleep(rng.uniform(1.0, 2.0))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        for path in out.glob("realization_*.h5"):  # whatever is there opens
            with h5py.File(path, "r") as h5:
                assert h5.attrs["status"] == "complete"
        for path in out.glob("*.npz"):
            with np.load(path) as z:
                assert len(z.files) > 0
    assert kills >= 1
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert not list(out.glob("*.tmp")) and not list(out.glob("*.npz"))
    assert_same_results(reference_run, out)


def test_sweep_over_two_friction_values(tmp_path: Path) -> None:
    sweep = tmp_path / "s.toml"
    base = write_config(tmp_path / "base.toml", small_ensemble(realizations=1))
    sweep.write_text(f'base = "{base.name}"\n[sweep]\nmu = [0.0, 0.4]\n')
    res = subprocess.run(
        [*CLI, "sweep", str(sweep), "--out", str(tmp_path / "sw"), "--jobs", "2"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    for mu in (0.0, 0.4):
        ens = fc.open(tmp_path / "sw" / f"mu={mu}")
        assert ens.config.mu == mu and ens.R == 1
        assert ens.config.replace(mu=0.5) == small_ensemble(realizations=1)


def export_realization_1(run: Path, target: Path) -> None:
    """``forcechain export RUN -k 1 -o TARGET`` (the format from the suffix); exit 0."""
    res = subprocess.run(
        [*CLI, "export", str(run), "-k", "1", "-o", str(target)], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr


def test_export_to_extended_xyz(reference_run: Path, tmp_path: Path) -> None:
    target = tmp_path / "r.xyz"
    export_realization_1(reference_run, target)
    frames = read_xyz(target)
    snaps = fc.open(reference_run).realizations[1]["snapshots"]
    assert len(frames) == len(snaps) == 6
    for frame, snap in zip(frames, snaps, strict=True):
        n_disks = len(snap["diameters"])
        assert (frame["species"] == "D").sum() == n_disks
        assert (frame["species"] == "W").sum() == len(snap["wall_positions"])
        disks = frame["values"][frame["species"] == "D"]
        np.testing.assert_array_equal(disks[:, :2], snap["positions"])
        np.testing.assert_array_equal(disks[:, 3], snap["diameters"] / 2)
        np.testing.assert_array_equal(disks[:, 7], snap["f"])
        assert (
            "Lattice=" in frame["comment"] and "Properties=species:S:1:pos:R:3" in frame["comment"]
        )


def test_export_force_network_to_gsd_reads_back_in_ovito(
    reference_run: Path, tmp_path: Path
) -> None:
    """The contact network as bonds with their forces, read by OVITO's own module: the
    particle and bond counts, radii, per-disk and per-bond forces of every frame, and
    every wall bond ending on a wall disk that touches its disk."""
    ovito_io = pytest.importorskip("ovito.io")
    target = tmp_path / "r.gsd"
    export_realization_1(reference_run, target)
    snaps = fc.open(reference_run).realizations[1]["snapshots"]
    pipeline = ovito_io.import_file(str(target))
    assert pipeline.source.num_frames == len(snaps) == 6
    checked = 0
    for frame, snap in enumerate(snaps):
        data = pipeline.compute(frame)
        n, nw = len(snap["diameters"]), len(snap["wall_positions"])
        assert data.particles.count == n + nw
        np.testing.assert_allclose(data.particles["Radius"][:n], snap["diameters"] / 2, rtol=1e-6)
        np.testing.assert_allclose(data.particles["f_i"][:n], snap["f"], rtol=1e-12)
        bonds = data.particles.bonds
        i, j = snap["contacts/i"], snap["contacts/j"]
        if len(i) == 0:  # the dilute start: no contacts, no bonds
            assert bonds is None or bonds.count == 0
            continue
        assert bonds.count == len(i)
        checked += 1
        np.testing.assert_allclose(bonds["normal_force"], snap["contacts/fn"], rtol=1e-12)
        np.testing.assert_allclose(bonds["tangential_force"], snap["contacts/ft"], rtol=1e-12)
        topo = np.asarray(bonds["Topology"])
        np.testing.assert_array_equal(topo[:, 0], i)
        np.testing.assert_array_equal(topo[j >= 0, 1], j[j >= 0])
        pos = np.asarray(data.particles["Position"])[:, :2]
        wall = j < 0
        gap = np.linalg.norm(pos[topo[wall, 0]] - pos[topo[wall, 1]], axis=1)
        reach = snap["diameters"][i[wall]] / 2 + 0.5 - snap["contacts/overlap"][wall]
        np.testing.assert_allclose(gap, reach, atol=1e-5)  # float32 positions
        assert np.all(topo[wall, 1] >= n)
    assert checked >= 3


@pytest.mark.parametrize(
    "args,needle",
    [
        (["run", "nope-preset"], "preset"),
        (["run", "demo", "--set", "colour=3"], "'colour'"),
        (["run", "demo", "--set", "e_n=2"], "'e_n'"),
        (["run", "demo", "--jobs", "0"], "--jobs"),
        (["sweep", "no-such-sweep"], "sweep"),
        (["export", "/nonexistent-dir"], "no config.toml"),
    ],
)
def test_cli_bad_input_exits_2(args: list[str], needle: str) -> None:
    res = subprocess.run([*CLI, *args], capture_output=True, text=True)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in res.stderr


def test_cli_unwritable_out_and_bad_toml(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    res = subprocess.run(
        [*CLI, "run", "demo", "--out", str(blocker / "sub")], capture_output=True, text=True
    )
    assert res.returncode == 2 and "directory" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text("N = = 3\n")
    res = subprocess.run([*CLI, "run", str(bad)], capture_output=True, text=True)
    assert res.returncode == 2 and "not valid TOML" in res.stderr
