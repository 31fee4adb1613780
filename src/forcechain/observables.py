"""The per-sample observables of docs/model.md#observables, declared once.

One row per observable: its name, shape, dtype, unit, meaning, where its value comes from
and whether ensembles summarise it. From this table follow the ``Sample`` record
(``samples.py``), the conversion of the engine's sample (``Simulation._make_sample``),
the units stored in HDF5 (``io/hdf5.py``) and the ensemble means
(``analysis/ensemble.py``). The engine fills its values by the same names
(``cpp/src/cpu/Observables.cc``); ``tests/unit/test_observables.py`` checks that both
sides name the same set.

Pure Python: the analysis reads it without the compiled engine.

How to add an observable: compute it in ``System::sample()`` (``out.put("name", value)``),
add its row here, add a test with a known answer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

ENERGY = "m d^2 / tau_c^2"


@dataclass(frozen=True)
class Observable:
    """One row of the table.

    ``source``: ``"engine"`` (the engine's sample dict, same name), ``"derived"`` (from
    other rows, in ``derive``), or ``"protocol"`` (set by the protocol that sampled it).
    ``force_power``: the engine works in ``m d / tau_c^2``; its value is multiplied by
    ``force_unit ** force_power`` to give ``m g`` units. ``mean``: summarised as mean and
    standard error over an ensemble at every rho. ``optional``: files written before it
    existed lack it (the analysis skips it there)."""

    name: str
    shape: tuple[int, ...]
    dtype: str  # "f8", "i8" or "bool"
    unit: str  # "1" for dimensionless
    meaning: str
    source: str = "engine"
    force_power: int = 0
    mean: bool = False
    default: Any = None
    optional: bool = False


_O = Observable
OBSERVABLES: tuple[Observable, ...] = (
    _O("step", (), "i8", "1", "time step index"),
    _O("t", (), "f8", "tau_c", "time"),
    _O(
        "rho",
        (),
        "f8",
        "1",
        "packing fraction in the configured area definition; in "
        "protocol samples the exact grid value rho_start + k d_rho_sample",
        "derived",
    ),
    _O("rho_inner", (), "f8", "1", "realised packing fraction with the inner area (L-1)^2"),
    _O("rho_centerline", (), "f8", "1", "realised packing fraction with L^2"),
    _O(
        "area",
        (),
        "f8",
        "d^2",
        "the inner area (L-1)^2, or without walls the disks' "
        "bounding box: the area of the stress tensor",
        optional=True,
    ),
    _O("L", (), "f8", "d", "wall side, centre line to centre line"),
    _O("walls", (4,), "f8", "d", "left, right, bottom, top wall centre-line coordinates"),
    _O("n_contacts", (), "i8", "1", "interior-interior contacts C"),
    _O("n_wall_contacts", (), "i8", "1", "interior-wall contacts C_w"),
    _O("Z", (), "f8", "1", "coordination number 2C/N", mean=True),
    _O("Z_w", (), "f8", "1", "(2C + C_w)/N", mean=True),
    _O(
        "contact_number_histogram",
        (13,),
        "i8",
        "1",
        "disks with 0..12 interior contacts",
        mean=True,
    ),
    _O("n_rattlers", (), "i8", "1", "disks with fewer than 2 contacts of any kind", mean=True),
    _O("f_mean", (), "f8", "m g", "mean per-disk force <f>", force_power=1, mean=True),
    _O("percolates_x", (), "bool", "1", "the contact network spans in x", "derived"),
    _O("percolates_y", (), "bool", "1", "the contact network spans in y", "derived"),
    _O("percolates", (), "bool", "1", "the contact network spans in x or y", "derived"),
    _O(
        "F_star_x",
        (),
        "f8",
        "<f>",
        "exact force-percolation threshold in x; -1 where even the contact network does not span",
    ),
    _O("F_star_y", (), "f8", "<f>", "exact force-percolation threshold in y"),
    _O("F_star", (), "f8", "<f>", "max(F_star_x, F_star_y)", "derived"),
    _O("Pi", (), "f8", "m g / d", "mean wall pressure", force_power=1, mean=True),
    _O(
        "Pi_walls",
        (4,),
        "f8",
        "m g / d",
        "left, right, bottom, top wall pressures",
        force_power=1,
        mean=True,
    ),
    _O("stress", (3,), "f8", "m g / d", "xx, xy, yy of the contact stress tensor", force_power=1),
    _O(
        "principal_stress",
        (2,),
        "f8",
        "m g / d",
        "principal stresses s1, s2, |s1| >= |s2|",
        force_power=1,
    ),
    _O("tau_a", (), "f8", "1", "stress anisotropy (s1 - s2)/(s1 + s2)", mean=True),
    _O("pressure_stress", (), "f8", "m g / d", "-(s1 + s2)/2", force_power=1, mean=True),
    _O("angle_histogram", (36,), "i8", "1", "contact angles folded to [0, pi), 36 bins", mean=True),
    _O("E_kin", (), "f8", ENERGY, "translational kinetic energy", mean=True),
    _O("E_rot", (), "f8", ENERGY, "rotational kinetic energy", mean=True),
    _O("E_el", (), "f8", ENERGY, "elastic energy of the normal and tangential springs", mean=True),
    _O("max_overlap", (), "f8", "d", "largest overlap"),
    _O(
        "damping_number",
        (),
        "f8",
        "1",
        "dt lambda_max, lambda_max the largest damping rate "
        "of the disks' motion given the current contacts (docs/model.md#time-integration); "
        "compare with damping_bound(integrator)",
        mean=True,
        optional=True,
    ),
    _O(
        "n_bridges",
        (),
        "i8",
        "1",
        "pairs (interior and wall) joined by a capillary bridge",
        default=0,
    ),
    _O(
        "E_bridge",
        (),
        "f8",
        ENERGY,
        "potential energy of the bridges, -(work they do until rupture); 0 without cohesion",
        mean=True,
        default=0.0,
    ),
    _O(
        "relax_reason",
        (),
        "i8",
        "1",
        "quasi-static protocol: why the relaxation before this sample stopped (RELAX_REASONS)",
        "protocol",
        default=0,
    ),
    _O("relax_time", (), "f8", "tau_c", "duration of that relaxation", "protocol", default=0.0),
    _O("relax_steps", (), "i8", "1", "its time steps", "protocol", default=0),
)

BY_NAME = {o.name: o for o in OBSERVABLES}
#: The engine's sample names besides the table: the per-disk force f_i (snapshots).
ENGINE_EXTRA = ("f",)
#: Units as stored in HDF5 (io/hdf5.py).
SAMPLE_UNITS = {o.name: o.unit for o in OBSERVABLES}
#: Scalars and vectors summarised as mean and standard error at every rho.
MEAN_FIELDS = tuple(o.name for o in OBSERVABLES if o.mean and o.shape == ())
MEAN_VECTORS = tuple(o.name for o in OBSERVABLES if o.mean and o.shape != ())
#: Fields that files written before they existed lack.
OPTIONAL_FIELDS = tuple(o.name for o in OBSERVABLES if o.optional)
#: Codes of relax_reason (quasi-static protocol, docs/model.md#protocols).
RELAX_REASONS = {
    0: "none",
    1: "unspanned",
    2: "rest",
    3: "time_limit",
    4: "stationary",
    5: "minimized",  # FIRE met fire_tolerance (protocol minimized; 3: fire_max_steps)
}


def _convert(o: Observable, value: Any, force_unit: float) -> Any:
    if o.force_power:
        value = np.asarray(value, dtype=float) * force_unit**o.force_power
    if o.shape == ():
        return {"f8": float, "i8": int, "bool": bool}[o.dtype](value)
    return np.asarray(value, dtype={"f8": np.float64, "i8": np.int64, "bool": bool}[o.dtype])


def from_engine(raw: dict[str, Any], force_unit: float, rho: float) -> dict[str, Any]:
    """The table's values from the engine's sample dict (simulation units) and the
    sample's packing fraction ``rho``: engine rows converted, derived rows computed,
    protocol rows at their defaults."""
    values: dict[str, Any] = {}
    for o in OBSERVABLES:
        if o.source == "engine":
            values[o.name] = _convert(o, raw[o.name], force_unit)
        elif o.source == "protocol":
            values[o.name] = o.default
    fx, fy = values["F_star_x"], values["F_star_y"]
    values.update(
        rho=float(rho),
        percolates_x=fx >= 0,
        percolates_y=fy >= 0,
        percolates=max(fx, fy) >= 0,
        F_star=max(fx, fy),
    )
    return values


def describe(indent: int = 4) -> str:
    """The table as text, one indented line per row (Sample's docstring)."""
    lines = []
    for o in OBSERVABLES:
        shape = f" {o.shape}" if o.shape else ""
        unit = "" if o.unit == "1" else f" [{o.unit}]"
        lines.append(f"{' ' * indent}{o.name}{shape}{unit}: {o.meaning}.")
    return "\n".join(lines)
