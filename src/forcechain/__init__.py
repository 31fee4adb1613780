"""forcechain: force networks, percolation and jamming of slowly compressed 2D packings.

See SPEC.md for the model. Units: d (mean diameter), m (mean mass), tau_c (collision
time); forces are reported in m g.
"""

from .config import Config, ConfigError
from .initial import realization_seed
from .samples import Contacts, Sample, Snapshot
from .simulation import NumericalFailure, Simulation

__version__ = "0.1.0"

__all__ = [
    "Config",
    "ConfigError",
    "Contacts",
    "NumericalFailure",
    "Sample",
    "Simulation",
    "Snapshot",
    "realization_seed",
    "__version__",
]
