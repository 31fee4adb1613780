"""Result objects of one realization: samples (docs/model.md#observables), contacts and
snapshots."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .observables import BY_NAME, OBSERVABLES, describe
from .observables import RELAX_REASONS as RELAX_REASONS  # re-exported


@dataclass(frozen=True)
class Contacts:
    """Every contact of a state, each once. Arrays of shape (C,).

    ``i`` an interior disk; ``j`` an interior disk or -1, -2, -3, -4 for the left, right,
    bottom, top wall. ``fn`` the signed normal force on ``i`` along ``n`` (positive
    repels) and ``ft`` its tangential component along ``t = (-n_y, n_x)``, both [m g];
    ``overlap`` [d]; ``nx, ny`` the unit normal from j to i.
    """

    i: np.ndarray
    j: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    overlap: np.ndarray
    nx: np.ndarray
    ny: np.ndarray

    def __len__(self) -> int:
        return int(self.i.size)


@dataclass
class Snapshot:
    """Full state at one packing fraction (docs/model.md#observables).

    positions (N, 2) [d], diameters (N,) [d], velocities (N, 2) [d / tau_c],
    angular_velocities (N,) [1 / tau_c], wall_positions (W, 2) [d], wall_ids (W,) in
    -1..-4, f (N,) per-disk force f_i [m g], contacts (interior and wall).
    """

    rho: float
    t: float
    positions: np.ndarray
    diameters: np.ndarray
    velocities: np.ndarray
    angular_velocities: np.ndarray
    wall_positions: np.ndarray
    wall_ids: np.ndarray
    f: np.ndarray
    contacts: Contacts


class Sample:
    """The observables of docs/model.md#observables at one instant (interior disks unless stated),
    one attribute per row of ``forcechain.observables.OBSERVABLES`` (units in brackets), and
    ``snapshot``: the full state where one is due, else None. The fields::

        {table}
    """

    __slots__ = (*(o.name for o in OBSERVABLES), "snapshot")

    def __init__(self, snapshot: Snapshot | None = None, **values: Any) -> None:
        unknown = set(values) - BY_NAME.keys()
        if unknown:
            raise TypeError(f"Sample has no field {sorted(unknown)[0]!r}")
        for o in OBSERVABLES:
            if o.name in values:
                setattr(self, o.name, values[o.name])
            elif o.default is not None:
                setattr(self, o.name, o.default)
            else:
                raise TypeError(f"Sample needs {o.name!r}")
        self.snapshot = snapshot

    def __getattr__(self, name: str) -> Any:  # for type checkers: fields are table rows
        raise AttributeError(name)

    def __setattr__(self, name: str, value: Any) -> None:  # (__slots__ reject other names)
        object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        return f"Sample(rho={self.rho!r}, Z={self.Z!r}, Pi={self.Pi!r}, ...)"

    @classmethod
    def field_names(cls) -> list[str]:
        """The table's names, in its order (what realization files store)."""
        return [o.name for o in OBSERVABLES]


Sample.__doc__ = (Sample.__doc__ or "").format(table=describe(8).lstrip())
