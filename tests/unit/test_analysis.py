"""Ensemble analysis (docs/analysis.md): transition points on synthetic curves with known
answers, P(rho, F) against a brute-force scan, tables and figures on a real run."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import forcechain as fc
from forcechain.analysis import (
    analyze,
    inflection_point,
    kink_point,
    percolation_point,
    percolation_probability,
)
from forcechain.analysis.ensemble import median_threshold
from tests.unit.test_percolation import BOTTOM, LEFT, RIGHT, TOP, spans

RHO = 0.63 + 0.001 * np.arange(271)


def test_logistic_percolation_point_is_recovered() -> None:
    """P_c from R = 20 Bernoulli realizations of a logistic of width 0.004 around 0.75.
    The binomial noise (sd 0.11 per point) over the logistic's slope (62 per unit rho)
    gives ~0.002 per point, and the isotonic fit pools points: over 100 ensembles
    |rho_p - 0.75| stays below 0.004, and the [0.4, 0.6] range covers 0.75 in most."""
    rng = np.random.default_rng(1)
    errors, covered = [], 0
    for _ in range(100):
        p_true = 1 / (1 + np.exp(-(RHO - 0.75) / 0.004))
        P_c = (rng.random((20, RHO.size)) < p_true).mean(axis=0)
        rho_p, (lo, hi) = percolation_point(RHO, P_c)
        errors.append(rho_p - 0.75)
        covered += lo <= 0.75 <= hi
    errors = np.abs(errors)
    assert errors.max() < 0.004
    assert np.sqrt(np.mean(np.square(errors))) < 0.0015
    assert covered >= 80


def synthetic_Z(rng: np.random.Generator, rho_J: float, R: int = 20) -> np.ndarray:
    """Z = 2.2 + 1.8 tanh((rho - rho_J,k)/0.01) + noise, rho_J,k = rho_J + N(0, 0.002)."""
    centres = rho_J + rng.normal(0, 0.002, size=R)
    Z = 2.2 + 1.8 * np.tanh((RHO[None, :] - centres[:, None]) / 0.01)
    return Z + rng.normal(0, 0.05, size=Z.shape)


def test_inflection_point_and_its_standard_error_cover_the_truth() -> None:
    """Over 200 synthetic ensembles the mean +- 2 standard errors covers the true
    inflection at about the nominal 95 % (t with 19 degrees of freedom: 94 %)."""
    rng = np.random.default_rng(2)
    covered, errors = 0, []
    for _ in range(200):
        Z = synthetic_Z(rng, 0.82)
        per = np.array([inflection_point(RHO, z) for z in Z])
        mean, se = per.mean(), per.std(ddof=1) / np.sqrt(per.size)
        covered += abs(mean - 0.82) < 2 * se
        errors.append(mean - 0.82)
    assert covered / 200 >= 0.88
    assert abs(np.mean(errors)) < 0.0005  # no bias: tanh is symmetric about rho_J
    clean = 2.2 + 1.8 * np.tanh((RHO - 0.8234) / 0.01)
    assert inflection_point(RHO, clean) == pytest.approx(0.8234, abs=2e-4)


def test_kink_point() -> None:
    """A cohesive-like Z: falls to a minimum at 0.78, then rises steeply after 0.80."""
    rng = np.random.default_rng(3)
    x = RHO - 0.78
    Z = 1.0 + 60 * x**2 + 3000 * np.clip(RHO - 0.80, 0, None) ** 2
    found = [kink_point(RHO, Z + rng.normal(0, 0.01, RHO.size)) for _ in range(20)]
    assert np.median(found) == pytest.approx(0.78, abs=0.003)
    assert kink_point(RHO, Z) == pytest.approx(0.78, abs=0.001)


def test_kink_point_without_a_dip_is_the_onset_of_the_rise() -> None:
    """A quasi-static cohesive Z: the constructed initial state (Z = 0), then bridges
    hold Z near 3 from the first increment, a slow climb, and the jamming rise at 0.78
    (measured shape: docs/validation/quasistatic/cohesive.png). Z never dips, so the kink
    is the rise's inflection; the jump after the initial sample must not count."""
    rng = np.random.default_rng(4)
    Z = 3.0 + 2.0 * (RHO - RHO[0]) + 0.5 * (1 + np.tanh((RHO - 0.78) / 0.01))
    Z[0] = 0.0
    found = [kink_point(RHO, Z + rng.normal(0, 0.01, RHO.size)) for _ in range(20)]
    assert np.median(found) == pytest.approx(0.78, abs=0.002)
    assert kink_point(RHO, Z) == pytest.approx(0.78, abs=5e-4)
    assert inflection_point(RHO, Z) == pytest.approx(0.78, abs=5e-4)


def test_median_threshold_is_the_level_where_P_is_one_half() -> None:
    F_star = np.array([[-1.0, 1.2, 2.0], [-1.0, -1.0, 1.5], [0.5, 1.1, 1.8], [-1.0, 1.0, 1.6]])
    P_c = percolation_probability(F_star, 0.0)
    F_p = median_threshold(F_star, P_c)
    np.testing.assert_allclose(P_c, [0.25, 0.75, 1.0])
    assert np.isnan(F_p[0])
    for k in (1, 2):  # P >= 0.5 just below F_p and < 0.5 at F_p
        assert percolation_probability(F_star[:, k : k + 1], F_p[k] - 1e-9)[0] >= 0.5
        assert percolation_probability(F_star[:, k : k + 1], F_p[k])[0] < 0.5


@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("analysis")
    cfg = fc.Config().replace(
        N=150,
        v_c=0.003,
        rho_start=0.6,
        rho_end=0.88,
        d_rho_sample=0.002,
        d_rho_snapshot=0.02,
        realizations=4,
    )
    fc.run(cfg, out, jobs=2)
    return out


def test_P_from_thresholds_equals_a_brute_force_scan(small_run: Path) -> None:
    """At every snapshot, P(rho, F) from the stored F* equals the fraction of
    realizations whose stored contact network, cut at F <f>, spans (scipy components)."""
    ens = fc.open(small_run)
    F_star = ens.samples("F_star")
    rho = ens.samples("rho")[0]
    rng = np.random.default_rng(0)
    F_grid = np.concatenate([[0.0], rng.uniform(0, 3, 25)])
    checked = 0
    for s_index in range(len(ens.realizations[0]["snapshots"])):
        snaps = [ens.realizations[k]["snapshots"][s_index] for k in sorted(ens.realizations)]
        k_sample = int(np.argmin(np.abs(rho - snaps[0]["rho"])))
        for F in F_grid:
            brute = []
            for snap in snaps:
                f = snap["f"]
                i, j = snap["contacts/i"], snap["contacts/j"]
                touch = np.zeros(f.size, np.uint8)
                for w, bit in ((-1, LEFT), (-2, RIGHT), (-3, BOTTOM), (-4, TOP)):
                    touch[i[j == w]] |= bit
                members = f > F * f.mean()
                inner = j >= 0
                ok = spans(members, i[inner], j[inner], touch, LEFT, RIGHT) or spans(
                    members, i[inner], j[inner], touch, BOTTOM, TOP
                )
                brute.append(ok)
            assert percolation_probability(F_star[:, k_sample : k_sample + 1], F)[0] == np.mean(
                brute
            )
            checked += 1
    assert checked > 100


def test_force_network_of_a_snapshot_without_contacts(small_run: Path) -> None:
    """The first snapshot (rho_start, the initial lattice) has no contact: its force
    network figure shows the disks alone rather than failing the whole plot command (a
    cohesive rho_p at the first increment selects it by default)."""
    first = fc.open(small_run).realizations[0]["snapshots"][0]
    assert first["contacts/i"].size == 0
    cli = [sys.executable, "-m", "forcechain.cli"]
    rho = f"{first['rho']:.3f}"
    res = subprocess.run(
        [*cli, "plot", str(small_run), "--rho", rho], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    png = small_run / "figures" / f"force_network_r0_rho{rho}.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table_and_plot_commands(small_run: Path, tmp_path: Path) -> None:
    cli = [sys.executable, "-m", "forcechain.cli"]
    res = subprocess.run([*cli, "plot", str(small_run)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    figures = sorted((small_run / "figures").glob("*.png"))
    names = {p.name for p in figures}
    for stem in ("P_rho_F", "Fp_Z", "Pc_Z", "Pi_Z", "tau_a", "contact_angles", "contact_numbers"):
        assert f"{stem}.png" in names
    assert any(n.startswith("force_network") for n in names)
    for p in figures:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    res = subprocess.run([*cli, "plot", str(small_run), "--svg"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    svg = (small_run / "figures" / "tau_a.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert "stress anisotropy" in svg  # svg.fonttype none: the labels stay text
    csv_path = tmp_path / "t.csv"
    res = subprocess.run(
        [*cli, "table", str(small_run), "--csv", str(csv_path)], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    with csv_path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    assert set(rows[0]) >= {
        "directory",
        "R",
        "rho_J",
        "rho_J_err",
        "rho_p",
        "rho_p_lo",
        "rho_p_hi",
        "rho_J_minus_rho_p",
    }
    result = analyze(small_run)
    assert float(rows[0]["rho_J"]) == pytest.approx(result.rho_J)
    assert 0.6 < result.rho_p < 0.88 and 0.6 < result.rho_J < 0.88
    assert (small_run / "summary.json").exists() and (small_run / "ensemble.h5").exists()


def test_analysis_of_a_partly_finished_directory(small_run: Path, tmp_path: Path) -> None:
    import shutil

    part = tmp_path / "part"
    shutil.copytree(small_run, part)
    (part / "realization_0002.h5").unlink()
    result = analyze(part)
    assert result.R == 3 and result.unfinished == 1
    res = subprocess.run(
        [sys.executable, "-m", "forcechain.cli", "analyze", str(part)],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0 and "1 unfinished" in res.stdout


def test_size_scaling_figure(small_run: Path, tmp_path: Path) -> None:
    from forcechain.plot import plot_sweep_sizes

    r = analyze(small_run, save=False)
    files = plot_sweep_sizes(
        [(50.0, "fixed_speed", r), (75.0, "fixed_speed", r), (50.0, "fixed_rate", r)], tmp_path
    )
    assert files and files[0].read_bytes()[:4] == b"\x89PNG"


def test_cli_table_median_is_the_analysis_F_p() -> None:
    """The printed "median F*" is F_p of docs/analysis.md (upper median, never averaging in the
    -1 of a non-spanning realization), not np.median."""
    from types import SimpleNamespace

    from forcechain.cli import summary_table

    F_star = np.array([[-1.0], [0.4], [0.8], [-1.0]])  # R = 4, P_c = 0.5
    samples = {
        "rho": np.full((4, 1), 0.8),
        "Z": np.full((4, 1), 3.0),
        "percolates": F_star >= 0,
        "F_star": F_star,
        "Pi": np.ones((4, 1)),
        "tau_a": np.full((4, 1), 0.1),
    }
    ens = SimpleNamespace(
        samples=samples.__getitem__, out="x", config=SimpleNamespace(n_disks=10, d_rho_sample=0.001)
    )
    table = summary_table(ens, 0.01)
    cells = [c._cells[0] for c in table.columns]
    assert cells[4] == "0.400"  # the upper median of (-1, -1, 0.4, 0.8); np.median: -0.3
