"""Wall kinematics: rho(t) exact for both area definitions and wall motions
(docs/model.md#walls)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import forcechain as fc


@pytest.mark.parametrize("area", ["inner", "centerline"])
@pytest.mark.parametrize("motion", ["homothetic", "rigid"])
def test_rho_of_t_is_exact(area: str, motion: str) -> None:
    cfg = fc.Config().replace(
        N=30, area=area, wall_motion=motion, v_c=0.01, v_init=0.0, rho_start=0.2, rho_end=0.3
    )
    sim = fc.Simulation(cfg, 2)
    a_p = float(np.sum(math.pi * sim.diameters**2 / 4))
    L0 = sim.L0
    # docs/model.md#initial-state: the walls start where rho equals rho_start in the
    # configured definition
    start = sim.sample()
    assert start.rho == pytest.approx(cfg.rho_start, rel=1e-14)
    w0 = sim.wall_positions
    ids = sim.wall_ids
    center = np.array(sim._center)
    for n in (1, 137, 1000):
        sim.step(n - sim.step_count)
        t = n * cfg.dt
        L = L0 - 2 * cfg.v_c * t
        s = sim.sample()
        assert s.t == pytest.approx(t, rel=1e-15)
        assert s.L == pytest.approx(L, rel=1e-14)
        assert s.rho_inner == pytest.approx(a_p / (L - 1) ** 2, rel=1e-13)
        assert s.rho_centerline == pytest.approx(a_p / L**2, rel=1e-13)
        assert s.rho == pytest.approx(s.rho_inner if area == "inner" else s.rho_centerline)
        w = sim.wall_positions
        if motion == "homothetic":
            np.testing.assert_allclose(w, center + (w0 - center) * L / L0, atol=1e-12)
        else:
            shift = cfg.v_c * t
            expected = w0.copy()
            expected[ids == -1, 0] += shift
            expected[ids == -2, 0] -= shift
            expected[ids == -3, 1] += shift
            expected[ids == -4, 1] -= shift
            np.testing.assert_allclose(w, expected, atol=1e-12)
        # every wall disk's centre line sits at the sampled wall coordinate
        np.testing.assert_allclose(w[ids == -1, 0], s.walls[0], atol=1e-12)
        np.testing.assert_allclose(w[ids == -4, 1], s.walls[3], atol=1e-12)


@pytest.mark.parametrize("motion", ["homothetic", "rigid"])
def test_wall_velocities_are_exact_derivatives(motion: str) -> None:
    cfg = fc.Config().replace(N=20, wall_motion=motion, v_c=0.003, rho_start=0.2, rho_end=0.3)
    sim = fc.Simulation(cfg, 1)
    t, h = 3.7, 1e-3
    x1, y1, _, _ = sim._sys.wall_kinematics(t - h)
    x2, y2, _, _ = sim._sys.wall_kinematics(t + h)
    _, _, vx, vy = sim._sys.wall_kinematics(t)
    np.testing.assert_allclose(vx, (x2 - x1) / (2 * h), atol=1e-12)
    np.testing.assert_allclose(vy, (y2 - y1) / (2 * h), atol=1e-12)
    ids = sim.wall_ids
    # normal speed of every disk of a wall is v_c, inward
    np.testing.assert_allclose(vx[ids == -1], cfg.v_c, rtol=1e-12)
    np.testing.assert_allclose(vy[ids == -4], -cfg.v_c, rtol=1e-12)


def test_wall_geometry() -> None:
    """Rows of unit disks spaced <= 1 along the centre lines, corners once (docs/model.md#walls)."""
    sim = fc.Simulation(fc.Config().replace(N=50), 0)
    w, ids, L0 = sim.wall_positions, sim.wall_ids, sim.L0
    segments = math.ceil(L0)
    assert len(w) == 4 * segments
    assert len(np.unique(np.round(w, 9), axis=0)) == len(w)  # no duplicate corner disks
    left = np.sort(w[ids == -1, 1])
    spacing = np.diff(left)
    np.testing.assert_allclose(spacing, L0 / segments)
    assert spacing.max() <= 1.0
    assert left[0] == pytest.approx(0.0) and left[-1] == pytest.approx(L0)


def test_pressure_of_a_disk_pressed_on_one_wall() -> None:
    """A disk held against the left wall by a known overlap: Pi_left = F_n/(L-1), the other
    walls zero, Pi the mean; forces in m g."""
    cfg = fc.Config().replace(
        N=1, v_c=0.0, v_init=0.0, rho_start=2 * math.pi / 100, r_p=0.0, e_n=1.0
    )
    # two unit disks -> L0 = 6, centre 0; disk 0 overlapping the wall disk at (-3, 0)
    overlap = 0.01
    sim = fc.Simulation.from_state(
        cfg, [[-2.0 - overlap, 0.0], [2.0 + overlap, 0.0]], [1.0, 1.0], walls=True
    )
    s = sim.sample()
    f = 2 * math.pi**2 * overlap * cfg.force_unit  # K_n x in m g
    assert s.Pi_walls[0] == pytest.approx(f / (sim.L - 1), rel=1e-9)
    assert s.Pi_walls[1] == pytest.approx(f / (sim.L - 1), rel=1e-9)
    assert s.Pi_walls[2] == 0 and s.Pi_walls[3] == 0
    assert s.Pi == pytest.approx(f / (sim.L - 1) / 2, rel=1e-9)
    assert s.n_wall_contacts == 2 and s.n_contacts == 0
    assert s.f_mean == pytest.approx(f)


@pytest.mark.parametrize("motion", ["homothetic", "rigid"])
def test_changing_the_wall_speed_is_continuous(motion: str, tmp_path) -> None:
    """Stopping and restarting the walls (as the quasi-static protocol will) keeps L(t)
    continuous and piecewise linear, and survives a checkpoint."""
    cfg = fc.Config().replace(N=30, wall_motion=motion, v_c=0.01, rho_start=0.2, rho_end=0.3)
    sim = fc.Simulation(cfg, 2)
    sim.step(100)
    L1 = sim.L
    w1 = sim.wall_positions
    sim.set_wall_speed(0.0)
    np.testing.assert_array_equal(sim.wall_positions, w1)
    sim.step(50)
    assert sim.L == L1
    np.testing.assert_allclose(sim.wall_positions, w1, atol=1e-14)
    sim.set_wall_speed(0.02)
    sim.step(10)
    assert sim.L == pytest.approx(L1 - 2 * 0.02 * 10 * cfg.dt, rel=1e-14)
    sim.checkpoint(tmp_path / "c.npz")
    back = fc.Simulation.restore(tmp_path / "c.npz")
    sim.step(40)
    back.step(40)
    assert back.L == sim.L and back.wall_speed == 0.02
    np.testing.assert_array_equal(back.wall_positions, sim.wall_positions)
    np.testing.assert_array_equal(back.positions, sim.positions)
