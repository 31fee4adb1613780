"""Ensembles that outlive a session: realization ranges, ``forcechain merge`` and the
reduced form. The facts pinned: a merged ensemble and a reduced one analyse to the same
bits as the single run of the same seeds; every mismatch is refused before anything is
written (docs/analysis.md#pooling-ensembles)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

import forcechain as fc
from forcechain.analysis.ensemble import analyze
from forcechain.config import ConfigError
from forcechain.io.merge import merge

from .test_run_directories import cli, one_line
from .test_runner import small_ensemble


def _cfg(**changes: object) -> fc.Config:
    return small_ensemble(**{"realizations": 4, **changes})


@pytest.fixture(scope="module")
def single(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("single") / "run"
    fc.run(_cfg(), out, jobs=1)
    return out


@pytest.fixture(scope="module")
def halves(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Realizations 0..1 and 2..3 of the same ensemble, as on two machines."""
    base = tmp_path_factory.mktemp("halves")
    a, b = base / "a", base / "b"
    fc.run(_cfg(realizations=2), a, jobs=1, indices=range(0, 2))
    fc.run(_cfg(realizations=2), b, jobs=1, indices=range(2, 4))
    return a, b


def _same_analysis(x: Path, y: Path) -> None:
    ra, rb = analyze(x, save=False), analyze(y, save=False)
    assert ra.R == rb.R
    for name in ("rho_J", "rho_J_err", "rho_J_ensemble", "rho_p", "rho_Fp_max"):
        assert np.array_equal(getattr(ra, name), getattr(rb, name), equal_nan=True), name
    assert ra.rho_p_range == rb.rho_p_range
    assert ra.rho_J_interval == rb.rho_J_interval and ra.rho_p_interval == rb.rho_p_interval
    assert np.array_equal(ra.rho_J_realizations, rb.rho_J_realizations)
    for name in ra.curves.mean:
        assert np.array_equal(ra.curves.mean[name], rb.curves.mean[name], equal_nan=True), name
    assert np.array_equal(ra.curves.F_star, rb.curves.F_star)


def test_a_range_runs_only_its_realizations(halves: tuple[Path, Path]) -> None:
    a, b = halves
    assert sorted(p.name for p in b.glob("realization_*.h5")) == [
        "realization_0002.h5",
        "realization_0003.h5",
    ]
    assert json.loads((b / "run.json").read_text())["complete"] == [2, 3]


def test_merged_halves_equal_the_single_run(
    single: Path, halves: tuple[Path, Path], tmp_path: Path
) -> None:
    summary = merge(list(halves), tmp_path / "merged")
    assert sorted(summary.sources) == [0, 1, 2, 3] and not summary.duplicates
    _same_analysis(single, tmp_path / "merged")
    # the copied files are the very files the ranges wrote, checksums and all
    for k in range(4):
        name = f"realization_{k:04d}.h5"
        src = halves[k // 2] / name
        assert (tmp_path / "merged" / name).read_bytes() == src.read_bytes()


def test_reduced_form_analyses_like_the_whole_run(single: Path, tmp_path: Path) -> None:
    merge([single], tmp_path / "reduced", reduced=True)
    files = sorted(p.name for p in (tmp_path / "reduced").iterdir())
    assert files == ["config.toml", "reduced.h5", "reduced.sha256"]
    _same_analysis(single, tmp_path / "reduced")
    whole = sum(p.stat().st_size for p in single.glob("realization_*.h5"))
    assert (tmp_path / "reduced" / "reduced.h5").stat().st_size < whole / 5


def test_reduced_and_whole_sources_merge_and_duplicates_must_agree(
    single: Path, halves: tuple[Path, Path], tmp_path: Path
) -> None:
    merge([halves[0]], tmp_path / "ra", reduced=True)
    summary = merge([tmp_path / "ra", single], tmp_path / "mixed", reduced=True)
    assert summary.duplicates == [0, 1]  # in both, bit-identical
    _same_analysis(single, tmp_path / "mixed")


def test_a_damaged_reduced_file_is_refused(single: Path, tmp_path: Path) -> None:
    merge([single], tmp_path / "reduced", reduced=True)
    path = tmp_path / "reduced" / "reduced.h5"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(ConfigError, match="reduced.h5"):
        analyze(tmp_path / "reduced", save=False)


def test_mismatches_are_refused_before_anything_is_written(
    single: Path, halves: tuple[Path, Path], tmp_path: Path
) -> None:
    other = tmp_path / "other"
    fc.run(_cfg(mu=0.3, realizations=1), other, jobs=1)
    r = cli("merge", halves[0], other, "-o", tmp_path / "m1")
    assert r.returncode == 2 and "another configuration" in one_line(r.stderr)
    assert "mu" in r.stderr and not (tmp_path / "m1").exists()
    # same index, different bits: a realization file swapped in from another ensemble
    fake = tmp_path / "fake"
    shutil.copytree(halves[0], fake)
    for suffix in ("h5", "sha256"):
        shutil.copy(other / f"realization_0000.{suffix}", fake / f"realization_0000.{suffix}")
    r = cli("merge", single, fake, "-o", tmp_path / "m2")
    assert r.returncode == 2 and "realization 0 differs" in one_line(r.stderr)
    assert not (tmp_path / "m2").exists()
    r = cli("merge", single, "-o", single)
    assert r.returncode == 2 and "not empty" in one_line(r.stderr)
    r = cli("merge", tmp_path / "nowhere", "-o", tmp_path / "m3")
    assert r.returncode == 2 and "no config.toml" in one_line(r.stderr)
    r = cli("run", "demo", "-R", "3..1", "-o", tmp_path / "m4")
    assert r.returncode == 2 and "--realizations" in one_line(r.stderr)
    assert not (tmp_path / "m4").exists()


def test_cli_merge_of_ranges(halves: tuple[Path, Path], single: Path, tmp_path: Path) -> None:
    r = cli("merge", *halves, "-o", tmp_path / "m", "--reduced")
    assert r.returncode == 0, r.stderr
    assert "4 realizations (0..3)" in r.stdout
    summary = json.loads((tmp_path / "m" / "summary.json").read_text())
    assert summary["per_realization"]["index"] == [0, 1, 2, 3]
    with h5py.File(tmp_path / "m" / "reduced.h5") as h5:
        assert h5.attrs["format"] == "forcechain-reduced-1"


def test_analyze_and_table_walk_a_study_directory(single: Path, tmp_path: Path) -> None:
    """A study nests its run directories two deep (OUT/ENSEMBLE/POINT): analyze and
    table find every one of them, not only the first level."""
    study = tmp_path / "study"
    for where in ("friction/mu=0.1", "friction/mu=0.3", "rate/v_c=0.004"):
        shutil.copytree(single, study / where)
    r = cli("analyze", study)
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("rho_J =") == 3
    r = cli("table", study, "--csv", tmp_path / "t.csv")
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "t.csv").read_text().strip().splitlines()[1:]
    assert sorted(row.split(",")[0] for row in rows) == [
        "friction/mu=0.1",
        "friction/mu=0.3",
        "rate/v_c=0.004",
    ]
