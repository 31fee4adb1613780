"""The compression protocols of docs/model.md#protocols: ``continuous`` (walls at v_c
throughout, a sample where they cross each grid point) and ``quasistatic`` (compress by
d_rho_sample, relax with the walls stopped, sample)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np

from ..config import ConfigError
from ..samples import Sample
from .base import Progress, Protocol, ProtocolContext, register
from .relaxation import RELAX_KEYS, REST, STATIONARY, TIME_LIMIT, relax

#: the keys the compression grid reads
GRID_KEYS = ("v_c", "rho_start", "rho_end", "d_rho_sample", "d_rho_snapshot", "snapshot_rho")


def compress_increment(ctx: ProtocolContext, grid: np.ndarray, k: int) -> None:
    """The walls at v_c until they reach grid point ``k``, then stopped (the increment of
    the quasi-static and minimized protocols)."""
    ctx.report_status(f"rho {grid[k]:.4f}")
    ctx.set_wall_speed(ctx.config.wall_speed)
    target = int(ctx.sample_grid()[1][k])  # steps of the current wall segment
    if target > ctx.step_count:
        ctx.step(target - ctx.step_count)
    ctx.set_wall_speed(0.0)


@register
class Continuous(Protocol):
    """Walls at v_c throughout; sample where they cross each grid point."""

    name = "continuous"
    keys = GRID_KEYS

    def check(self, config) -> None:
        if not config.wall_speed > 0:
            raise ConfigError("v_c", "must be > 0 for continuous compression")

    def run(self, ctx: ProtocolContext, state: Progress) -> Iterator[Sample]:
        self.check(ctx.config)
        grid, steps = ctx.sample_grid()
        snaps = ctx.snapshot_indices(grid)
        while state.next_sample < len(grid):
            k = state.next_sample
            ctx.report_status(f"rho {grid[k]:.4f}")
            if steps[k] > ctx.step_count:
                ctx.step(int(steps[k] - ctx.step_count))
            sample = ctx.measure(float(grid[k]), k in snaps)
            state.next_sample = k + 1
            yield sample


@dataclasses.dataclass
class QuasistaticProgress(Progress):
    #: this realization's rho_p (NaN until found), docs/model.md#protocols
    rho_p: float = dataclasses.field(default=math.nan, metadata={"checkpoint_key": "qs_rho_p"})


@register
class Quasistatic(Protocol):
    """docs/model.md#protocols quasi-static: compress by d_rho_sample at v_c; if the
    contact network spans (or once rho_p is known: always), stop the walls and relax;
    sample at the end of every increment. rho_p: the first increment whose relaxation
    ends at rest, stationary or at the time limit with the network still spanning."""

    name = "quasistatic"
    keys = (*GRID_KEYS, *RELAX_KEYS)
    State = QuasistaticProgress

    def check(self, config) -> None:
        if not config.wall_speed > 0:
            raise ConfigError("v_c", "must be > 0 for the quasi-static protocol")

    def attributes(self, state: QuasistaticProgress) -> dict[str, float]:
        return {"rho_p": state.rho_p}

    def run(self, ctx: ProtocolContext, state: QuasistaticProgress) -> Iterator[Sample]:
        self.check(ctx.config)
        cfg = ctx.config
        grid = ctx.rho_grid()
        snaps = ctx.snapshot_indices(grid)
        while state.next_sample < len(grid):
            k = state.next_sample
            compress_increment(ctx, grid, k)
            reason, steps = 0, 0
            known = not math.isnan(state.rho_p)
            start = ctx.relaxation_state()  # spanning now, and the first window's start
            if known or start.spans:
                ctx.report_status(f"rho {grid[k]:.4f} relaxing")
                reason, steps = relax(ctx, check_spanning=not known, start=start)
                # relax checked spanning at its last test: ending at rest or the limit
                # means the network still spans
                if not known and reason in (REST, STATIONARY, TIME_LIMIT):
                    state.rho_p = float(grid[k])
            sample = ctx.measure(float(grid[k]), k in snaps)
            sample.relax_reason, sample.relax_steps = reason, steps
            sample.relax_time = steps * cfg.dt
            state.next_sample = k + 1
            yield sample
