"""What a protocol is, what it may use of a simulation, and the registry.

A protocol is a ``Protocol`` subclass: its ``name`` (the configuration's ``protocol``
value), the configuration ``keys`` it reads, a ``State`` dataclass with its progress
(checkpointed field by field, so a restored run resumes it), ``check`` (what it needs
of a configuration), ``run`` (a generator of Samples) and ``attributes`` (what a
realization file records of its state). It drives the simulation through a
``ProtocolContext`` only: steps, time, the walls' speed and pressure, relaxation
measurements, samples and status lines, never a private member. ``register`` adds a
protocol to ``PROTOCOLS`` and to the configuration's valid values.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np

from ..config import _CHOICES, Config

if TYPE_CHECKING:
    from ..samples import Sample
    from ..simulation import Simulation


class RelaxationState(NamedTuple):
    """What a relaxation tests, read from the engine in one pass over the contacts."""

    spans: bool  #: the contact network spans the box
    kinetic: float  #: the non-rattlers' kinetic energy [m d^2 / tau_c^2]
    elastic: float  #: the springs' elastic energy [m d^2 / tau_c^2]
    contacts: int  #: touching pairs
    digest: int  #: an order-independent digest of the set of touching pairs


class ProtocolContext:
    """What a protocol may do with a simulation (docs/model.md#protocols): step it, read
    its time and packing fraction, set its walls' speed and read their pressure, take
    relaxation measurements and samples, and report a status line. Units: lengths d,
    times tau_c, pressures m g / d (as the samples), energies m d^2 / tau_c^2."""

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    # -- the run
    @property
    def config(self) -> Config:
        return self._sim.config

    @property
    def step_count(self) -> int:
        return self._sim.step_count

    @property
    def time(self) -> float:
        """Simulated time [tau_c]."""
        return self._sim.time

    def step(self, n: int) -> None:
        """Advance ``n`` time steps (NumericalFailure stops the run, its state saved)."""
        self._sim.step(n)

    # -- the walls
    @property
    def wall_speed(self) -> float:
        """The walls' speed [d / tau_c], > 0 inward."""
        return self._sim.wall_speed

    def set_wall_speed(self, v: float) -> None:
        """Move the walls at ``v`` [d / tau_c] from now on: > 0 inward, 0 stops them,
        < 0 outward."""
        self._sim.set_wall_speed(v, outward=True)

    def wall_pressure(self) -> float:
        """The mean of the four walls' pressures now [m g / d] (the samples' ``Pi``)."""
        return self._sim.wall_pressure()

    @property
    def side(self) -> float:
        """The walls' side now, centre line to centre line [d]."""
        return self._sim.L

    def rho(self) -> float:
        """The packing fraction the walls give now (the configured definitions)."""
        return self._sim.rho_at_step(self._sim.step_count)

    def rho_at_step(self, step: int) -> float:
        """The packing fraction the walls will give at ``step`` at their current speed."""
        return self._sim.rho_at_step(step)

    def sample_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The compression grid ``rho_start + k d_rho_sample`` and, for each point, the
        first step at which the walls reach it at their current speed (-1: never)."""
        return self._sim.sample_grid()

    def rho_grid(self) -> np.ndarray:
        return self._sim.rho_grid()

    def snapshot_indices(self, grid: np.ndarray) -> set[int]:
        """The grid points (indices) a snapshot is due at (``d_rho_snapshot``,
        ``snapshot_rho``)."""
        return self._sim.snapshot_indices(grid)

    def minimize(self, tolerance: float | None = None, max_steps: int | None = None) -> Any:
        """FIRE energy minimisation with the walls as they are (Simulation.minimize):
        the engine's FireResult (steps, restarts, max_force, converged)."""
        return self._sim.minimize(tolerance, max_steps)

    # -- measurements
    def relaxation_state(self) -> RelaxationState:
        return RelaxationState(*self._sim.relaxation_state())

    def kinetic_energy_per_disk(self) -> float:
        """Kinetic energy per disk, all disks [m d^2 / tau_c^2]."""
        return self._sim.kinetic_energy_per_disk()

    def measure(self, rho: float | None, snapshot: bool) -> Sample:
        """The observables now as a Sample (``rho``: the grid's packing fraction to
        record, None: the actual one), with a Snapshot if ``snapshot``."""
        return self._sim.measure(rho, snapshot)

    def report_status(self, text: str) -> None:
        """What the protocol does now ("rho 0.8120 relaxing"), for progress displays."""
        self._sim.report_status(text)


@dataclasses.dataclass
class Progress:
    """The progress every protocol keeps: the samples already yielded."""

    next_sample: int = 0


class Protocol:
    """A protocol: subclass, set the class attributes, implement ``run``, ``register``."""

    #: the configuration's ``protocol`` value
    name: ClassVar[str]
    #: the configuration keys it reads (besides the model's)
    keys: ClassVar[tuple[str, ...]] = ()
    #: its progress (a dataclass of numbers; each field is a checkpoint entry, its name
    #: the key unless the field's metadata names another)
    State: ClassVar[type] = Progress

    def check(self, config: Config) -> None:
        """Raise ConfigError (naming the key) if ``config`` cannot run this protocol."""

    def run(self, ctx: ProtocolContext, state: Any) -> Iterator[Sample]:
        """Yield the Samples from ``state`` on, advancing ``state`` as they go."""
        raise NotImplementedError

    def attributes(self, state: Any) -> dict[str, float]:
        """What a realization file records of the final state (``rho_p``: NaN unless the
        protocol locates it)."""
        return {"rho_p": math.nan}

    # -- the state's checkpoint entries, generic over the dataclass
    def state_entries(self, state: Any) -> dict[str, np.ndarray]:
        return {_key(f): np.asarray(getattr(state, f.name)) for f in dataclasses.fields(state)}

    def state_from_entries(self, data: dict[str, Any]) -> Any:
        """The state a checkpoint's entries hold; a field it lacks keeps its default
        (checkpoints written before the field existed)."""
        state = self.State()
        for f in dataclasses.fields(state):
            if _key(f) in data:
                default = getattr(state, f.name)
                setattr(state, f.name, type(default)(data[_key(f)]))
        return state


def _key(f: dataclasses.Field) -> str:
    return f.metadata.get("checkpoint_key", f.name)


#: protocol name (configuration key ``protocol``) -> the protocol
PROTOCOLS: dict[str, Protocol] = {}


def register(protocol: type[Protocol]) -> type[Protocol]:
    """Add ``protocol`` to PROTOCOLS and its name to the configuration's valid values of
    ``protocol`` (a class decorator)."""
    PROTOCOLS[protocol.name] = protocol()
    if protocol.name not in _CHOICES["protocol"]:
        _CHOICES["protocol"] = (*_CHOICES["protocol"], protocol.name)
    return protocol
