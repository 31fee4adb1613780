"""The stability guard of docs/model.md#time-integration: warn once, record in the file, count in
the analysis, never stop the run."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

import forcechain as fc
from forcechain.runner import realization_path

from .test_runner import small_ensemble


def dense_small(integrator: str, **changes: object) -> fc.Config:
    """120 disks compressed fast to rho = 0.84: Z ~ 4, damping numbers ~ 0.5 at dt 0.02."""
    base: dict[str, object] = dict(rho_end=0.84, d_rho_snapshot=0.1, realizations=2)
    return small_ensemble(integrator=integrator, **{**base, **changes})


def test_gear_past_its_bound_warns_once_and_goes_on() -> None:
    cfg = dense_small("gear")
    sim = fc.Simulation(cfg, 3)
    with pytest.warns(fc.StabilityWarning) as record:
        samples = list(sim.compress())
    assert len(samples) == len(sim.rho_grid())  # the run went to the end
    assert len([w for w in record if w.category is fc.StabilityWarning]) == 1
    message = str(record[0].message)
    over = next(s for s in samples if s.damping_number > fc.damping_bound("gear"))
    assert f"rho = {over.rho:.4f}" in message and "gear" in message and "0.295" in message


def test_verlet_within_its_bound_does_not_warn() -> None:
    sim = fc.Simulation(dense_small("verlet"), 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", fc.StabilityWarning)
        samples = list(sim.compress())
    numbers = np.array([s.damping_number for s in samples])
    assert 0.3 < numbers.max() < fc.damping_bound("verlet")  # over Gear's, under Verlet's


def test_file_attributes_and_analysis_count_samples_over_the_bound(tmp_path: Path) -> None:
    out = tmp_path / "gear"
    with warnings.catch_warnings():  # threads: the warnings stay in this process
        warnings.simplefilter("ignore", fc.StabilityWarning)
        with ThreadPoolExecutor(1) as pool:
            summary = fc.run(dense_small("gear"), out, executor=pool)
    ens = fc.open(out)
    numbers = ens.samples("damping_number")
    bound = fc.damping_bound("gear")
    for k in (0, 1):
        with h5py.File(realization_path(out, k), "r") as h5:
            assert h5.attrs["integrator"] == "gear"
            assert h5.attrs["damping_bound"] == bound
            assert h5.attrs["samples_over_damping_bound"] == np.sum(numbers[k] > bound) > 0
            assert h5.attrs["damping_number_max"] == numbers[k].max()
    assert summary.over_damping_bound == {k: int(np.sum(numbers[k] > bound)) for k in (0, 1)}
    result = fc.analyze(out)
    st = json.loads((out / "summary.json").read_text())
    assert st["integrator"] == "gear" and st["damping_bound"] == bound
    assert st["damping_samples"] == numbers.size
    assert st["damping_samples_over_bound"] == int(np.sum(numbers > bound))
    assert st["damping_fraction_over_bound"] == pytest.approx(np.mean(numbers > bound))
    assert st["damping_realizations_over_bound"] == 2
    assert result.stability == {k: st[k] for k in result.stability}
    np.testing.assert_allclose(result.curves.mean["damping_number"], numbers.mean(axis=0))
    # the command line says it too
    res = subprocess.run(
        [sys.executable, "-m", "forcechain.cli", "analyze", str(out)],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0
    line = next(x for x in res.stdout.splitlines() if "stability:" in x)
    assert f"{st['damping_samples_over_bound']} of {numbers.size} samples" in line
