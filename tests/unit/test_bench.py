"""The benchmark's own machinery: the integrator switch and the printed tables."""

from __future__ import annotations

import numpy as np

import forcechain as fc
from forcechain import bench


def test_with_integrator_keeps_the_state_and_the_springs() -> None:
    cfg = fc.Config().replace(N=200, rho_start=0.62, v_c=0.01, wall_motion="rigid")
    verlet = fc.Simulation(cfg.replace(integrator="verlet"), 3)
    verlet.step(3000)
    c0 = verlet.contacts()
    assert len(c0) > 50
    gear = bench.with_integrator(verlet, "gear")
    assert gear.config.integrator == "gear"
    np.testing.assert_array_equal(gear.positions, verlet.positions)
    np.testing.assert_array_equal(gear.velocities, verlet.velocities)
    c1 = gear.contacts()  # same springs: the same tangential forces, bit for bit
    np.testing.assert_array_equal(c1.ft, c0.ft)
    np.testing.assert_array_equal(c1.fn, c0.fn)
    # the Gear start of the engine (r1 = v dt, r2 = a dt^2/2 from the current forces): a
    # first Gear step moves each disk by v dt + a dt^2/2 + c0 D, D = O(dt^3) here
    x0, v0, a0 = gear.positions, gear.velocities, gear.current_forces() / cfg.force_unit
    a0 = a0 / gear.masses[:, None]
    gear.step(1)
    predicted = x0 + v0 * cfg.dt + 0.5 * a0 * cfg.dt**2
    step = np.abs(gear.positions - x0).max()
    assert np.abs(gear.positions - predicted).max() < 1e-2 * step
    gear.step(100)  # and it runs


def test_bench_prints_its_tables(capsys) -> None:
    argv = ["--steps", "300", "--reps", "1", "--no-lammps", "--sizes", "500,1000"]
    bench.main([*argv, "--thread-sizes", "1200"])  # N >= 1000: the threaded step
    out = capsys.readouterr().out
    assert "CPU:" in out and "contact kernel:" in out
    for case in ("dilute", "dense"):
        for integrator in ("gear", "verlet"):
            assert any(
                line.split()[:1] == [case] and integrator in line for line in out.splitlines()
            )
    (wet,) = [line.split() for line in out.splitlines() if line.split()[:1] == ["cohesive"]]
    assert float(wet[1]) > 0.8 and float(wet[2]) > 3  # rho, Z: the dense cohesive state
    assert wet[5] == "-"  # no LAMMPS counterpart
    rows = [line.split() for line in out.splitlines() if line.split()[:1] == ["1200"]]
    assert [r[-1] for r in rows] == ["yes"]  # two threads: the same bits
    assert any(line.split()[:1] == ["1000"] for line in out.splitlines())
