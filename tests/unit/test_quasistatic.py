"""The quasi-static protocol (docs/model.md#protocols) on a small system."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import forcechain as fc

QS = dict(
    N=100,
    protocol="quasistatic",
    v_c=0.005,
    rho_start=0.6,
    rho_end=0.86,
    d_rho_sample=0.005,
    d_rho_snapshot=0.5,
    rest_ratio=1e-6,
    max_relax_time=60.0,
    relax_check_every=50,
)


@pytest.fixture(scope="module")
def qs_run() -> tuple[fc.Simulation, list[fc.Sample]]:
    sim = fc.Simulation(fc.Config().replace(**QS), 2)
    samples, sim.rest_states = [], []  # with the engine's rest quantities of each sample
    for s in sim.compress():
        samples.append(s)
        sim.rest_states.append(sim._sys.relaxation_state())
    return sim, samples


def test_relaxations_are_consistent_with_the_samples(qs_run) -> None:
    sim, samples = qs_run
    cfg = sim.config
    assert np.isfinite(sim.qs_rho_p)
    reached = False
    for s, rest_state in zip(samples, sim.rest_states, strict=True):
        reached = reached or s.rho >= sim.qs_rho_p
        assert s.relax_time == pytest.approx(s.relax_steps * cfg.dt)
        if s.relax_reason == 0:  # no relaxation: the network did not span
            assert s.relax_steps == 0 and not s.percolates and not reached
        elif s.relax_reason == 1:  # stopped as soon as spanning was lost (checked every 50)
            assert not s.percolates and not reached
            assert s.relax_steps % cfg.relax_check_every == 0
        elif s.relax_reason == 2:  # at rest: non-rattlers' kinetic below rest_ratio E_el
            spans, kinetic, elastic = rest_state[:3]
            assert kinetic <= cfg.rest_ratio * elastic and elastic > 0
            assert kinetic <= (s.E_kin + s.E_rot) * (1 + 1e-12)  # a part of the total
            assert elastic == pytest.approx(s.E_el, rel=1e-12)  # E_el of the sample
        elif s.relax_reason == 4:  # stationary network (tests: test_stationary.py)
            assert s.relax_steps % round(cfg.stationary_time / cfg.dt) == 0
        else:
            assert s.relax_reason == 3
            assert s.relax_steps == int(np.ceil(cfg.max_relax_time / cfg.dt))
        if reached:  # from rho_p on every increment relaxes to rest/stationary/time limit
            assert s.relax_reason in (2, 3, 4) and s.percolates
    # rho_p is the first increment whose relaxation ended at rest/stationary/time, spanning
    first = next(s for s in samples if s.relax_reason in (2, 3, 4) and s.percolates)
    assert first.rho == sim.qs_rho_p
    assert {s.relax_reason for s in samples} >= {0, 2} or {s.relax_reason for s in samples} >= {
        0,
        3,
    }


def test_samples_sit_on_the_grid_with_walls_stopped(qs_run) -> None:
    sim, samples = qs_run
    grid = 0.6 + 0.005 * np.arange(len(samples))
    np.testing.assert_allclose([s.rho for s in samples], grid, atol=1e-12)
    assert all(s.rho_inner >= s.rho * (1 - 1e-12) for s in samples)
    assert all(s.rho_inner < s.rho + 0.001 for s in samples)  # walls stopped at the grid


def test_quasistatic_resumes_bit_identically(qs_run, tmp_path: Path) -> None:
    ref_sim, ref = qs_run
    sim = fc.Simulation(fc.Config().replace(**QS), 2)
    gen = sim.compress()
    first = [next(gen) for _ in range(30)]
    sim.checkpoint(tmp_path / "qs.npz")
    rest = list(fc.Simulation.restore(tmp_path / "qs.npz").compress())
    got = first + rest
    assert [s.Z for s in got] == [s.Z for s in ref]
    assert [s.relax_steps for s in got] == [s.relax_steps for s in ref]


def test_quasistatic_ensemble_reports_rho_p_mean(tmp_path: Path) -> None:
    cfg = fc.Config().replace(**QS, realizations=2)
    fc.run(cfg, tmp_path / "qs", jobs=2)
    result = fc.analyze(tmp_path / "qs")
    per = result.rho_p_realizations
    assert per is not None and per.shape == (2,) and np.all(np.isfinite(per))
    assert result.rho_p_mean == pytest.approx(per.mean())
    ens = fc.open(tmp_path / "qs")
    assert ens.samples("relax_reason").shape == (2, 53)


def test_status_lines_show_rho_and_relaxation() -> None:
    """What progress displays show (Simulation.on_status): the current rho, and
    whether the protocol is relaxing and for how long."""
    sim = fc.Simulation(fc.Config().replace(**QS), 2)
    lines: list[str] = []
    sim.on_status = lines.append
    for _ in zip(range(45), sim.compress(), strict=False):
        pass
    assert any(line.startswith("rho 0.6") for line in lines)
    relaxing = [line for line in lines if "relaxing" in line]
    assert relaxing and any(line.endswith("tau_c") for line in relaxing)
