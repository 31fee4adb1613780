"""The compression protocols of docs/model.md#protocols as step targets and stop conditions.

A protocol is a generator over a ``Simulation``: for each point ``k`` of the sample grid
it names the step the walls must reach, what to do there (nothing, or relax with the
walls stopped until a stop condition holds) and yields the ``Sample``. The progress
lives on the Simulation (``_next_sample``, ``qs_rho_p``), so checkpoints resume a
protocol where it stopped. ``Simulation.compress()`` runs the configured one.

How to add a protocol: a generator here with the same shape, its name in ``PROTOCOLS``
and in ``config.py``'s allowed values, a test in ``tests/unit/``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

from .config import Config, ConfigError
from .observables import RELAX_REASONS

if TYPE_CHECKING:
    from .samples import Sample
    from .simulation import Simulation

#: relax() results, the codes of Sample.relax_reason
UNSPANNED, REST, TIME_LIMIT, STATIONARY = 1, 2, 3, 4
assert RELAX_REASONS[UNSPANNED] == "unspanned" and RELAX_REASONS[REST] == "rest"
assert RELAX_REASONS[STATIONARY] == "stationary"


def _sample_at(sim: Simulation, k: int, rho: float, snaps: set[int]) -> Sample:
    raw = sim._raw_sample()
    sample = sim._make_sample(raw, rho)
    sim._guard(sample)
    if k in snaps:
        sample.snapshot = sim.snapshot(rho, raw)
    return sample


def continuous(sim: Simulation) -> Iterator[Sample]:
    """Walls at v_c throughout; sample where they cross each grid point."""
    if sim.wall_speed <= 0:
        raise ConfigError("v_c", "must be > 0 for continuous compression")
    grid, steps = sim.sample_grid()
    snaps = sim.snapshot_indices(grid)
    while sim._next_sample < len(grid):
        k = sim._next_sample
        sim.report_status(f"rho {grid[k]:.4f}")
        if steps[k] > sim.step_count:
            sim.step(int(steps[k] - sim.step_count))
        sample = _sample_at(sim, k, float(grid[k]), snaps)
        sim._next_sample = k + 1
        yield sample


def at_rest(sim: Simulation, kinetic: float, elastic: float) -> bool:
    """docs/model.md#protocols (b), chosen from measurement (docs/model.md, "Rest"): the kinetic
    energy of the non-rattlers (translation + rotation) is below ``rest_ratio`` times the elastic
    energy of the contacts; or, if ``rest_energy`` > 0, the kinetic energy per
    disk of all disks is below it [m d^2 / tau_c^2]. kinetic, elastic: the engine's
    relaxation_state() [m d^2 / tau_c^2]."""
    cfg = sim.config
    if kinetic <= cfg.rest_ratio * elastic:
        return True
    return cfg.rest_energy > 0 and sim._sys.kinetic_energy_per_disk() < cfg.rest_energy


def stationary(cfg: Config, before: tuple, now: tuple) -> bool:
    """The contact network did not change between two relaxation_state() results taken
    stationary_time apart (docs/model.md, "Stationary"): the same set of touching pairs
    (count and digest) and the elastic energy within stationary_tolerance, relative.
    Bridge-bound cohesive clusters keep kinetic energy that no contact damps, so the
    kinetic test alone does not end their relaxations."""
    _, _, e_before, n_before, digest_before = before
    _, _, e_now, n_now, digest_now = now
    return (
        n_before == n_now
        and digest_before == digest_now
        and abs(e_now - e_before) <= cfg.stationary_tolerance * abs(e_now)
    )


def relax(
    sim: Simulation,
    check_spanning: bool,
    rest: Callable[[Simulation, float, float], bool] = at_rest,
    start: tuple | None = None,
) -> tuple[int, int]:
    """Walls stopped: step until the contact network stops spanning (if checked), the
    disks are at rest, the network is stationary, or max_relax_time passes, testing every
    relax_check_every steps (stationarity every stationary_time). ``start``: the
    engine's relaxation_state() now, if the caller has it. Returns (reason code,
    steps)."""
    cfg = sim.config
    every = cfg.relax_check_every
    limit = int(math.ceil(cfg.max_relax_time / cfg.dt))
    window = int(round(cfg.stationary_time / cfg.dt))  # steps between stationarity tests
    mark = start if start is not None else sim._sys.relaxation_state()  # window's start
    done = 0
    while True:
        n = min(every, limit - done)
        if window > 0:  # land on the window's multiples: the tests are stationary_time apart
            n = min(n, window - done % window)
        sim.step(n)
        done += n
        state = sim._sys.relaxation_state()
        spans, kinetic, elastic = state[:3]
        if check_spanning and not spans:
            return UNSPANNED, done
        if rest(sim, kinetic, elastic):
            return REST, done
        if window > 0 and done % window == 0:
            if stationary(cfg, mark, state):
                return STATIONARY, done
            mark = state
        if done >= limit:
            return TIME_LIMIT, done
        sim.report_status(f"relaxing {done * cfg.dt:.0f} tau_c")


def quasistatic(sim: Simulation) -> Iterator[Sample]:
    """docs/model.md#protocols quasi-static: compress by d_rho_sample at v_c; if the contact network
    spans (or once rho_p is known: always), stop the walls and relax; sample at the end
    of every increment. rho_p: the first increment whose relaxation ends at rest,
    stationary or at the time limit with the network still spanning."""
    cfg = sim.config
    if cfg.wall_speed <= 0:
        raise ConfigError("v_c", "must be > 0 for the quasi-static protocol")
    grid = sim.rho_grid()
    snaps = sim.snapshot_indices(grid)
    while sim._next_sample < len(grid):
        k = sim._next_sample
        sim.report_status(f"rho {grid[k]:.4f}")
        sim.set_wall_speed(cfg.wall_speed)
        target = int(sim.sample_grid()[1][k])  # steps of the current wall segment
        if target > sim.step_count:
            sim.step(target - sim.step_count)
        sim.set_wall_speed(0.0)
        reason, steps = 0, 0
        known = not math.isnan(sim.qs_rho_p)
        start = sim._sys.relaxation_state()  # spanning now, and the first window's start
        if known or start[0]:
            sim.report_status(f"rho {grid[k]:.4f} relaxing")
            reason, steps = relax(sim, check_spanning=not known, start=start)
            # relax checked spanning at its last test: ending at rest or the limit means
            # the network still spans
            if not known and reason in (REST, STATIONARY, TIME_LIMIT):
                sim.qs_rho_p = float(grid[k])
        sample = _sample_at(sim, k, float(grid[k]), snaps)
        sample.relax_reason, sample.relax_steps = reason, steps
        sample.relax_time = steps * cfg.dt
        sim._next_sample = k + 1
        yield sample


#: protocol name (config key ``protocol``) -> generator
PROTOCOLS: dict[str, Callable[[Simulation], Iterator[Sample]]] = {
    "continuous": continuous,
    "quasistatic": quasistatic,
}
