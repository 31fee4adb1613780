"""Reading a run directory with h5py and NumPy alone, without importing forcechain:
the sample curves, one snapshot's disks and contacts, and the checksum.

The layout (docs/file-format.md): ``DIR/config.toml`` (the resolved configuration),
``run.json``, and one ``realization_KKKK.h5`` per complete realization, with
``realization_KKKK.sha256`` (``{"sha256": HEX, "size": BYTES}``) beside it. In each
realization file:

- root attributes: ``format`` ("forcechain-realization-1"), ``realization``, ``seed``
  (a decimal string), ``N``, ``config_toml``, units (``force_unit`` "m g",
  ``length_unit`` "d", ``time_unit`` "tau_c"), ...;
- ``/samples/NAME``: one dataset per observable, leading axis over the samples (rho,
  Z, F_star, Pi, ...; ``(S,)`` for scalars, e.g. ``(S, 4)`` for ``Pi_walls``), each with
  a ``units`` attribute; the meanings are the rows of ``forcechain/observables.py``;
- ``/snapshots/NNNN/`` (attributes ``rho``, ``t``): ``positions (N, 2)``,
  ``diameters (N,)``, ``f (N,)`` (per-disk force [m g]), ``wall_positions``,
  ``wall_ids``, ``contacts/{i, j, fn, ft, overlap, nx, ny} (C,)`` with ``j`` = -1, -2,
  -3, -4 for the left, right, bottom, top wall, and ``persistence/{b0, b1, distances}``.

What the quantities mean: docs/model.md (observables) and docs/analysis.md.

Cost: without a DIR the script first makes one with ``forcechain run`` in a separate
process (one ``demo`` realization of 500 disks, about 10 s; ``--small`` or
``FORCECHAIN_EXAMPLE_SMALL=1``: 150 disks compressed 6x faster, about a second, for
CI); reading takes well under a second.

    python examples/read_with_h5py.py [DIR] [--small]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

SMALL = ["N=150", "v_c=0.003", "d_rho_sample=0.002", "d_rho_snapshot=0.02"]


def make_run(out: Path, small: bool) -> None:
    """One realization of the demo preset, by the command line (a separate process)."""
    command = [sys.executable, "-m", "forcechain.cli", "run", "demo", "-R", "1", "--jobs", "1"]
    for item in SMALL if small else []:
        command += ["--set", item]
    # its progress and table to /dev/null; an error still shows its one line on stderr
    subprocess.run(
        [*command, "--no-analyze", "--out", str(out)], check=True, stdout=subprocess.DEVNULL
    )
    print(f"made {out} with forcechain run (a separate process)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", type=Path, help="a run directory")
    parser.add_argument(
        "--small",
        action="store_true",
        default=os.environ.get("FORCECHAIN_EXAMPLE_SMALL", "") not in ("", "0"),
        help="CI size of the run made without DIR (also FORCECHAIN_EXAMPLE_SMALL=1)",
    )
    args = parser.parse_args()
    out = args.directory
    if out is None:
        out = Path("runs") / ("example-h5py-small" if args.small else "example-h5py")
        make_run(out, args.small)

    path = sorted(out.glob("realization_*.h5"))[0]
    # the checksum the runner wrote (forcechain checks it on every read)
    stated = json.loads(path.with_suffix(".sha256").read_text())
    data = path.read_bytes()
    assert hashlib.sha256(data).hexdigest() == stated["sha256"], f"{path} is damaged"
    print(f"{path}: {len(data)} bytes, SHA-256 matches {path.with_suffix('.sha256').name}")

    with h5py.File(path, "r") as h5:
        attrs = h5.attrs
        print(
            f"format {attrs['format']}, realization {attrs['realization']}, N = {attrs['N']}, "
            f"seed {attrs['seed']}, forces in {attrs['force_unit']}"
        )

        # the sample curves: every dataset under /samples, first axis = sample
        samples = {name: ds[()] for name, ds in h5["samples"].items()}
        units = {name: ds.attrs["units"] for name, ds in h5["samples"].items()}
        rho, Z, F_star, Pi = samples["rho"], samples["Z"], samples["F_star"], samples["Pi"]
        print(f"{rho.size} samples, rho {rho[0]:.3f} .. {rho[-1]:.3f}; {len(samples)} fields")
        print(
            f"{'rho':>6} {'Z':>6} {'F* [' + units['F_star'] + ']':>10} "
            f"{'Pi [' + units['Pi'] + ']':>14}"
        )
        for k in range(0, rho.size, max(1, rho.size // 8)):
            print(f"{rho[k]:6.3f} {Z[k]:6.3f} {F_star[k]:10.4f} {Pi[k]:14.4g}")
        spanning = np.flatnonzero(F_star >= 0)
        if spanning.size:
            print(f"the contact network first spans at rho = {rho[spanning[0]]:.3f}")

        # one snapshot: the last one (the densest)
        names = sorted(h5["snapshots"])
        g = h5["snapshots"][names[-1]]
        pos, d, f = g["positions"][()], g["diameters"][()], g["f"][()]
        i, j, fn = (g[f"contacts/{key}"][()] for key in ("i", "j", "fn"))
        print(
            f"snapshot {names[-1]} of {len(names)}: rho = {g.attrs['rho']:.3f}, "
            f"t = {g.attrs['t']:.0f} tau_c, {len(pos)} disks, {i.size} contacts "
            f"({int(np.sum(j < 0))} with walls), box x {pos[:, 0].min():.1f} .. "
            f"{pos[:, 0].max():.1f} d, diameters {d.min():.2f} .. {d.max():.2f} d"
        )
        print(
            f"normal forces {np.abs(fn).min():.3g} .. {np.abs(fn).max():.3g} m g, "
            f"<f> = {f.mean():.4g} m g"
        )

        # a consistency check from the raw arrays: Z = 2 C / N (interior contacts)
        k = int(np.argmin(np.abs(rho - g.attrs["rho"])))
        Z_here = 2 * int(np.sum(j >= 0)) / len(pos)
        print(f"Z from the snapshot's contacts: {Z_here:.4f}; /samples/Z there: {Z[k]:.4f}")
    assert "forcechain" not in sys.modules  # h5py and NumPy were enough


if __name__ == "__main__":
    main()
