"""forcechain: force networks, percolation and jamming of slowly compressed 2D packings.

See SPEC.md for the model. Units: d (mean diameter), m (mean mass), tau_c (collision
time); forces are reported in m g.
"""

import os as _os

# One thread per realization unless the user asks for more (OMP_NUM_THREADS, or
# forcechain._core.set_threads): ensembles parallelize over realizations. Results are
# bit-identical for any thread count. NumPy's BLAS never runs inside the engine; its
# own thread pool would only spin beside the engine's threads (9 % of the samples of a
# 2-thread step in perf), so it gets one thread unless the user says otherwise.
_os.environ.setdefault("OMP_NUM_THREADS", "1")
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ._version import __version__  # noqa: E402
from .config import Config, ConfigError  # noqa: E402
from .initial import realization_seed  # noqa: E402
from .runner import Ensemble, RunSummary, open_run, run  # noqa: E402
from .samples import Contacts, Sample, Snapshot  # noqa: E402
from .simulation import NumericalFailure, Simulation, StabilityWarning, damping_bound  # noqa: E402

open = open_run  # noqa: A001 - forcechain.open(out), as the API promises


def __getattr__(name: str) -> object:
    """``analyze`` and ``Analysis`` load SciPy's optimiser: imported on first use, so
    worker processes (which never analyse) start fast."""
    if name in ("analyze", "Analysis"):
        from . import analysis

        return getattr(analysis, name)
    raise AttributeError(f"module 'forcechain' has no attribute {name!r}")


__all__ = [
    "Analysis",
    "analyze",
    "Config",
    "Ensemble",
    "RunSummary",
    "open",
    "open_run",
    "run",
    "ConfigError",
    "Contacts",
    "NumericalFailure",
    "Sample",
    "Simulation",
    "Snapshot",
    "StabilityWarning",
    "damping_bound",
    "realization_seed",
    "__version__",
]
