"""Reduced run directories: an ensemble's sample curves without its snapshots.

A whole realization file holds the sample curves (about 270 samples of a few dozen
fields) and about ten snapshots with every disk and contact (megabytes). The analysis
(``rho_J``, ``rho_p``, ``P(rho, F)``, the curves of ``ensemble.h5``) needs only the
curves, so an ensemble can be kept, committed and pooled in reduced form: a directory
with ``config.toml`` and ``reduced.h5``, which ``forcechain analyze`` reads like a whole
run (figures that need snapshots, and the persistence report, are then absent).

``reduced.h5`` (format ``forcechain-reduced-1``) holds ``index`` (R,), the realization
indices; ``attrs`` (R,), each realization file's attributes as JSON; and
``samples/NAME`` (R, S, ...), every sample field of every realization, bit for bit
(gzip-compressed); beside it a checksum file ``reduced.sha256`` like a realization's
(io/integrity.py).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..observables import SAMPLE_UNITS
from .atomic import atomic_path
from .integrity import DamagedFileError, checksum_path, damage, record_checksum

REDUCED_NAME = "reduced.h5"
REDUCED_FORMAT = "forcechain-reduced-1"


def reduced_path(out: Path) -> Path:
    return Path(out) / REDUCED_NAME


def write_reduced(path: Path, realizations: dict[int, dict[str, Any]]) -> None:
    """Write the samples and attributes of ``realizations`` (index -> the dict
    ``read_realization`` returns; one configuration, so one sample grid) to the reduced
    file ``path``, atomically, with its checksum. Each sample field is one dataset of
    shape (R, S, ...) (per-dataset metadata would otherwise outweigh the data)."""
    ks = sorted(realizations)
    names = sorted(realizations[ks[0]]["samples"])
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as h5:
        h5.attrs["format"] = REDUCED_FORMAT
        h5.create_dataset("index", data=np.array(ks, dtype=np.int64))
        attrs = [json.dumps(_plain(realizations[k]["attrs"])) for k in ks]
        h5.create_dataset("attrs", data=np.array(attrs, dtype=h5py.string_dtype()))
        s = h5.create_group("samples")
        for name in names:
            stacked = np.stack([np.asarray(realizations[k]["samples"][name]) for k in ks])
            ds = s.create_dataset(
                name, data=stacked, compression="gzip", compression_opts=9, shuffle=True
            )
            ds.attrs["units"] = SAMPLE_UNITS.get(name, "1")
    content = buffer.getvalue()
    with atomic_path(path) as tmp:
        tmp.write_bytes(content)
    record_checksum(path, content)


def _plain(attrs: dict[str, Any]) -> dict[str, Any]:
    """Attributes as JSON values (NumPy scalars as Python ones; NaN stays NaN)."""
    out = {}
    for key, value in attrs.items():
        if isinstance(value, np.generic):
            value = value.item()
        elif isinstance(value, np.ndarray):
            value = value.tolist()
        out[key] = value
    return out


def read_reduced(path: Path) -> dict[int, dict[str, Any]]:
    """The realizations of a reduced file, verified against its checksum, each as
    ``{"attrs", "samples", "snapshots": []}`` (DamagedFileError if it is not sound)."""
    data = path.read_bytes()
    sums = checksum_path(path)
    if not sums.exists():  # unlike a realization file, never written without one
        raise DamagedFileError(path, f"its checksum file {sums.name} is missing")
    why = damage(path, data)  # the realization files' check: size and SHA-256
    if why is not None:
        raise DamagedFileError(path, why)
    with h5py.File(io.BytesIO(data), "r") as h5:
        if h5.attrs.get("format") != REDUCED_FORMAT:
            raise DamagedFileError(path, "not a forcechain reduced file")
        ks = [int(k) for k in h5["index"][()]]
        attrs = [json.loads(a) for a in h5["attrs"].asstr()[()]]
        fields = {n: ds[()] for n, ds in h5["samples"].items()}
    return {
        k: {"attrs": attrs[r], "samples": {n: v[r] for n, v in fields.items()}, "snapshots": []}
        for r, k in enumerate(ks)
    }
