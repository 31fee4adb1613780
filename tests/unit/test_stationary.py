"""The stationarity stop of the quasi-static relaxation (docs/model.md, "Stationary"):
the engine's digest of the contact set against a brute-force one, and the protocol
ending a cohesive relaxation exactly at the first pair of tests, stationary_time apart,
with the same contacts and elastic energy within tolerance."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import forcechain as fc
from forcechain.protocols import STATIONARY, TIME_LIMIT

MASK = np.uint64(0xFFFFFFFFFFFFFFFF)


def splitmix_digest(a: np.ndarray, b: np.ndarray) -> int:
    """Sum over pairs of splitmix64((a << 32 | b) + golden), mod 2^64 (Python ints)."""
    total = 0
    for x, y in zip(a.tolist(), b.tolist(), strict=True):
        z = ((x << 32 | y) + 0x9E3779B97F4A7C15) & int(MASK)
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & int(MASK)
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & int(MASK)
        total = (total + (z ^ (z >> 31))) & int(MASK)
    return total


def brute_force_contact_set(sim: fc.Simulation) -> tuple[int, int]:
    """(count, digest) of the touching pairs from the contact list: disk pairs as
    (min, max), wall contacts as (disk, N + wall disk)."""
    c = sim._sys.contacts()
    touching = c["overlap"] > 0
    disk = touching & (c["wall_disk"] < 0)
    wall = touching & (c["wall_disk"] >= 0)
    i, j = c["i"][disk], c["j"][disk]
    pairs_a = np.concatenate([np.minimum(i, j), c["i"][wall]])
    pairs_b = np.concatenate([np.maximum(i, j), sim.N + c["wall_disk"][wall]])
    return int(pairs_a.size), splitmix_digest(pairs_a, pairs_b)


@pytest.mark.parametrize("preset", ["reference", "cohesive"])
def test_contact_digest_is_the_set_of_touching_pairs(preset: str) -> None:
    cfg = fc.Config.preset(preset).replace(
        N=300, protocol="continuous", v_c=0.01, rho_end=0.82, d_rho_sample=0.01
    )
    sims = [fc.Simulation(cfg, seed) for seed in (5, 6)]
    for sim in sims:
        for _ in sim.compress():  # to rho 0.82, jammed
            pass
    spans, kinetic, elastic, count, digest = sims[0]._sys.relaxation_state()
    assert spans and count > sims[0].N  # a dense packing: the digest covers many pairs
    assert (count, digest) == brute_force_contact_set(sims[0])
    assert sims[1]._sys.relaxation_state()[4] != digest  # another packing, another set


class RecordingEngine:
    """Forwards to the engine and records every relaxation_state() with its step."""

    def __init__(self, sim: fc.Simulation) -> None:
        self._engine, self._sim, self.log = sim._sys, sim, []

    def relaxation_state(self) -> tuple[Any, ...]:
        state = self._engine.relaxation_state()
        self.log.append((self._sim.step_count, state))
        return state

    def __getattr__(self, name: str) -> Any:
        return getattr(self._engine, name)


def test_cohesive_relaxations_end_at_the_first_stationary_window() -> None:
    cfg = fc.Config.preset("cohesive").replace(
        N=200,
        v_c=0.002,
        rho_end=0.80,
        d_rho_sample=0.005,
        d_rho_snapshot=0.5,
        stationary_time=10.0,
        max_relax_time=200.0,
    )
    sim = fc.Simulation(cfg, 3)
    recorder = RecordingEngine(sim)
    sim._sys = recorder
    window = int(round(cfg.stationary_time / cfg.dt))
    reasons = []
    for sample in sim.compress():
        end = sim.step_count
        reasons.append(sample.relax_reason)
        if sample.relax_reason not in (STATIONARY, TIME_LIMIT):
            continue
        start = end - sample.relax_steps
        # the states at the window's tests: at its start, then every `window` steps
        tests = {s: st for s, st in recorder.log if start <= s <= end and (s - start) % window == 0}
        steps = sorted(tests)
        assert steps[0] == start and steps[-1] == end
        same = [
            tests[a][3:] == tests[b][3:]
            and abs(tests[b][2] - tests[a][2]) <= cfg.stationary_tolerance * abs(tests[b][2])
            for a, b in zip(steps, steps[1:], strict=False)
        ]
        if sample.relax_reason == STATIONARY:  # ends at the first stationary pair
            assert same[-1] and not any(same[:-1])
            assert sample.relax_steps % window == 0
        else:
            assert not any(same)
    assert reasons.count(STATIONARY) >= 3  # bridge-bound packings stop this way
