"""The protocols: how a run drives the walls and when it samples (docs/model.md#protocols).

``PROTOCOLS`` maps each configuration value of ``protocol`` to its ``Protocol``;
``Simulation.compress()`` runs the configured one. A protocol talks to the simulation
through a ``ProtocolContext`` (base.py) and keeps its progress in a ``State`` dataclass
that checkpoints resume. How to add one: ARCHITECTURE.md, "How to add a protocol".
"""

from . import compression, minimized, pressure  # noqa: F401 - register the built-in protocols
from .base import PROTOCOLS, Progress, Protocol, ProtocolContext, RelaxationState, register
from .relaxation import REST, STATIONARY, TIME_LIMIT, UNSPANNED, at_rest, relax, stationary

__all__ = [
    "PROTOCOLS",
    "REST",
    "STATIONARY",
    "TIME_LIMIT",
    "UNSPANNED",
    "Progress",
    "Protocol",
    "ProtocolContext",
    "RelaxationState",
    "at_rest",
    "register",
    "relax",
    "stationary",
]
