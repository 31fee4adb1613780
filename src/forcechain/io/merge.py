"""Pool the realizations of several run directories into one ensemble.

An R = 20 ensemble of the reference system costs about 20 core-hours; it is built a few
realizations at a time on different machines (``forcechain run ... -R 8..15``) and pooled
with ``forcechain merge``. Every source is checked before anything is written: each
realization file against its checksum, every source's configuration against the
first's identity hash (io/rundir.py: every key but ``realizations`` and
``neighbor_skin``), and a realization present in two sources must hold the same samples
bit for bit (the same seed run twice gives the same bits). The result is a whole run
directory (realization files copied with their checksums) or, with ``reduced``, a
reduced one (io/reduced.py).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..config import ConfigError
from .atomic import atomic_path
from .integrity import checksum_path
from .reduced import reduced_path, write_reduced
from .rundir import Ensemble, identity_hash, open_run, realization_path


@dataclass
class MergeSummary:
    out: Path
    #: realization index -> the source directory it was taken from
    sources: dict[int, Path] = field(default_factory=dict)
    #: realizations found in more than one source (identical there)
    duplicates: list[int] = field(default_factory=list)
    reduced: bool = False


def _same_samples(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    if set(a) != set(b):
        return False
    return all(
        np.asarray(a[n]).dtype == np.asarray(b[n]).dtype
        and np.asarray(a[n]).shape == np.asarray(b[n]).shape
        and np.asarray(a[n]).tobytes() == np.asarray(b[n]).tobytes()
        for n in a
    )


def merge(sources: list[str | Path], out: str | Path, reduced: bool = False) -> MergeSummary:
    """Pool the complete realizations of ``sources`` (run directories, whole or reduced)
    into the new directory ``out``. Raises ConfigError, before writing anything, on a
    damaged file, a source of another configuration, two different realizations under
    one index, or an ``out`` that already holds files."""
    out = Path(out)
    paths = [Path(s) for s in sources]
    if not paths:
        raise ConfigError("sources", "name at least one run directory to merge", kind="option")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(
            str(out), "exists and is not empty; merge writes a new directory", kind="directory"
        )
    for p in paths:
        if p.resolve() == out.resolve():
            raise ConfigError(str(out), "is also a source", kind="directory")
    ensembles: list[Ensemble] = [open_run(p) for p in paths]
    first = ensembles[0]
    want = identity_hash(first.config)
    for ens in ensembles[1:]:
        got = identity_hash(ens.config)
        if got != want:
            diff = sorted(
                k
                for k, v in ens.config.to_dict().items()
                if first.config.to_dict().get(k) != v and k not in ("realizations",)
            )
            raise ConfigError(
                str(ens.out),
                f"holds another configuration than {first.out} (identity hash {got}, "
                f"not {want}; differing keys: {', '.join(diff) or 'none shown'})",
                kind="directory",
            )
    pooled: dict[int, dict[str, Any]] = {}
    summary = MergeSummary(out=out, reduced=reduced)
    for ens in ensembles:
        for k, real in sorted(ens.realizations.items()):
            if k in pooled:
                if not _same_samples(pooled[k]["samples"], real["samples"]):
                    raise ConfigError(
                        str(ens.out),
                        f"realization {k} differs from the one in {summary.sources[k]} "
                        "(same configuration and seed, different samples: another engine "
                        "build?); merge one of them",
                        kind="directory",
                    )
                summary.duplicates.append(k)
                continue
            pooled[k] = real
            summary.sources[k] = ens.out
    if not pooled:
        raise ConfigError(str(paths[0]), "holds no complete realization", kind="directory")
    out.mkdir(parents=True, exist_ok=True)
    config = first.config.replace(realizations=len(pooled))
    header = f"# forcechain {__version__}; identity hash {want}; merged from " + ", ".join(
        str(p) for p in paths
    )
    with atomic_path(out / "config.toml") as tmp:
        tmp.write_text(header + "\n" + config.to_toml())
    if reduced:
        write_reduced(reduced_path(out), pooled)
        return summary
    for k, src in sorted(summary.sources.items()):
        source_file = realization_path(src, k)
        if source_file.exists():
            for f in (source_file, checksum_path(source_file)):
                with atomic_path(out / f.name) as tmp:
                    shutil.copyfile(f, tmp)
        else:  # a reduced source: its realizations stay reduced
            summary.reduced = True
    if summary.reduced:
        write_reduced(
            reduced_path(out),
            {
                k: pooled[k]
                for k, src in summary.sources.items()
                if not realization_path(src, k).exists()
            },
        )
    return summary
