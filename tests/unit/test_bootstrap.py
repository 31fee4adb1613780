"""Bootstrap intervals of rho_J and rho_p (analysis/bootstrap.py) on synthetic ensembles
with a known answer, through the same analysis a run directory gets: the intervals cover
the truth at about their stated level, and are as wide as the ensemble-to-ensemble
spread they claim to measure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import forcechain as fc
from forcechain.analysis.bootstrap import bootstrap, mean_interval
from forcechain.analysis.ensemble import MEAN_FIELDS, analyze_ensemble
from forcechain.io.rundir import Ensemble
from forcechain.observables import BY_NAME

from .test_analysis import RHO

R = 20
RHO_J, RHO_P = 0.80, 0.785


def synthetic_ensemble(rng: np.random.Generator, R: int = R) -> Ensemble:
    """R realizations on the reference sample grid: Z a tanh step at rho_J,k ~
    N(0.80, 0.003) with noise; the contact network spans from rho_p,k ~ N(0.785, 0.004)
    on (F* = 1 there, -1 before). The ensemble's rho_p is then the median of the
    rho_p,k, whose large-R value is 0.785."""
    centres = RHO_J + rng.normal(0, 0.003, R)
    onsets = RHO_P + rng.normal(0, 0.004, R)
    reals = {}
    for k in range(R):
        samples: dict[str, np.ndarray] = {
            name: np.zeros(RHO.size) for name in MEAN_FIELDS if not BY_NAME[name].optional
        }
        for name in ("contact_number_histogram", "angle_histogram", "Pi_walls", "stress"):
            samples[name] = np.zeros((RHO.size, *BY_NAME[name].shape))
        samples["rho"] = RHO
        samples["Z"] = 2.2 + 1.8 * np.tanh((RHO - centres[k]) / 0.01)
        samples["Z"] = samples["Z"] + rng.normal(0, 0.03, RHO.size)
        samples["F_star"] = np.where(RHO >= onsets[k], 1.0, -1.0)
        reals[k] = {"attrs": {}, "samples": samples, "snapshots": []}
    cfg = fc.Config().replace(realizations=R)
    return Ensemble(out=Path("synthetic"), config=cfg, realizations=reals)


def test_bootstrap_of_a_mean_covers_at_its_level() -> None:
    """Percentile intervals of the mean of R = 20 normal values: over 300 ensembles the
    95 % interval covers the true mean in about 93 % (the percentile bootstrap's known
    small-sample undercoverage; binomial sd 1.5 %), never below 88 %."""
    rng = np.random.default_rng(3)
    covered = 0
    for _ in range(300):
        values = rng.normal(1.0, 0.5, size=20)
        iv = mean_interval(values, resamples=400)
        covered += iv.low <= 1.0 <= iv.high
        # the bootstrap sd of a mean is the standard error (1 - 1/R corrections apart)
        assert iv.sd == pytest.approx(values.std(ddof=1) / np.sqrt(20), rel=0.2)
    assert 0.88 <= covered / 300 <= 0.99


def test_intervals_of_the_analysis_cover_the_known_transitions() -> None:
    """The analysis's rho_J and rho_p intervals (95 %) on 60 synthetic ensembles of
    R = 20: each covers the truth in 85-100 % of them (binomial sd 3 % at 93 %); the
    bootstrap sd of rho_p is the ensemble-to-ensemble spread of rho_p within 35 %
    (the spread of 60 values is itself known to 10 %)."""
    rng = np.random.default_rng(4)
    covered_J = covered_p = 0
    rho_p, sd_p = [], []
    for _ in range(60):
        result = analyze_ensemble(synthetic_ensemble(rng))
        iv_J, iv_p = result.rho_J_interval, result.rho_p_interval
        assert iv_J is not None and iv_p is not None and iv_J.level == 0.95
        covered_J += iv_J.low <= RHO_J <= iv_J.high
        # the sample grid quantises each onset to 0.001: the truth is known to +-0.0005
        covered_p += iv_p.low - 0.0005 <= RHO_P <= iv_p.high + 0.0005
        rho_p.append(result.rho_p)
        sd_p.append(iv_p.sd)
        assert iv_J.low <= result.rho_J <= iv_J.high
    assert covered_J / 60 >= 0.85 and covered_p / 60 >= 0.85
    assert np.mean(sd_p) == pytest.approx(np.std(rho_p, ddof=1), rel=0.35)


def test_per_realization_values_and_summary() -> None:
    rng = np.random.default_rng(5)
    ens = synthetic_ensemble(rng, R=5)
    result = analyze_ensemble(ens)
    onsets = [float(RHO[np.argmax(r["samples"]["F_star"] >= 0)]) for r in ens.realizations.values()]
    assert list(result.rho_percolating_realizations) == onsets
    summary = result.summary()
    assert summary["per_realization"]["index"] == [0, 1, 2, 3, 4]
    assert summary["per_realization"]["rho_first_percolating"] == onsets
    assert summary["bootstrap"]["level"] == 0.95 and len(summary["bootstrap"]["rho_p"]) == 2
    assert result.warnings == []


def test_one_realization_has_no_interval_and_says_so() -> None:
    result = analyze_ensemble(synthetic_ensemble(np.random.default_rng(6), R=1))
    assert result.rho_J_interval is not None and np.isnan(result.rho_J_interval.low)
    assert any("one realization" in w for w in result.warnings)


def test_bootstrap_is_deterministic() -> None:
    values = np.random.default_rng(7).normal(size=10)
    assert mean_interval(values) == mean_interval(values)
    assert np.isnan(bootstrap(lambda idx: 1.0, 1).low)


def test_no_jamming_in_range_is_flagged_not_reported(tmp_path: Path) -> None:
    """A run that ends before jamming (rho_end = 0.70) used to report rho_J = 0.67 plainly:
    its rho_J is now null with a warning, in the CLI and in summary.json, and the open
    end of its percolation range is flagged."""
    import json
    import subprocess
    import sys

    from .test_runner import small_ensemble

    cfg = tmp_path / "short.toml"
    cfg.write_text(small_ensemble(rho_end=0.70).to_toml())
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "forcechain.cli",
            "run",
            str(cfg),
            "-o",
            str(tmp_path / "r"),
            "-j",
            "1",
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert "warning: no jamming inside the compressed range" in res.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["rho_J"] is None and summary["rho_J_err"] is None
    assert any("no jamming" in w for w in summary["warnings"])
    assert summary["per_realization"]["rho_J"]  # the raw per-realization values stay
