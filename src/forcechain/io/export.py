"""Snapshots to extended XYZ, which OVITO (and ASE) read.

One frame per snapshot: interior disks (species ``D``) then wall disks (``W``), with
columns ``pos`` (z = 0) [d], ``radius`` [d], ``velo`` [d / tau_c] and ``force`` (the
per-disk force f_i [m g], 0 for wall disks). The comment line carries the wall box as
``Lattice``/``Origin``, ``Time`` [tau_c] and ``rho``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

PROPERTIES = "species:S:1:pos:R:3:radius:R:1:velo:R:3:force:R:1"


def write_xyz(path: Path, snapshots: list[dict[str, Any]]) -> int:
    """Write every snapshot as a frame; returns the number of frames."""
    lines: list[str] = []
    for snap in snapshots:
        pos, d = snap["positions"], snap["diameters"]
        vel, f = snap["velocities"], snap["f"]
        walls = snap["wall_positions"]
        lo = walls.min(axis=0) - 0.5
        hi = walls.max(axis=0) + 0.5
        size = hi - lo
        n = len(d) + len(walls)
        lines.append(str(n))
        box = f"{float(size[0])!r} 0 0 0 {float(size[1])!r} 0 0 0 1"
        origin = f"{float(lo[0])!r} {float(lo[1])!r} -0.5"
        lines.append(
            f'Lattice="{box}" Origin="{origin}" '
            f"Properties={PROPERTIES} Time={float(snap['t'])!r} rho={float(snap['rho'])!r} "
            'pbc="F F F"'
        )
        for k in range(len(d)):
            lines.append(
                f"D {float(pos[k, 0])!r} {float(pos[k, 1])!r} 0 {float(0.5 * d[k])!r} "
                f"{float(vel[k, 0])!r} {float(vel[k, 1])!r} 0 {float(f[k])!r}"
            )
        for w in walls:
            lines.append(f"W {float(w[0])!r} {float(w[1])!r} 0 0.5 0 0 0 0")
    Path(path).write_text("\n".join(lines) + "\n")
    return len(snapshots)


def read_xyz(path: Path) -> list[dict[str, Any]]:
    """Parse frames written by ``write_xyz`` (for tests and quick looks)."""
    frames = []
    rows = Path(path).read_text().splitlines()
    k = 0
    while k < len(rows):
        n = int(rows[k])
        comment = rows[k + 1]
        body = [r.split() for r in rows[k + 2 : k + 2 + n]]
        species = np.array([b[0] for b in body])
        values = np.array([[float(v) for v in b[1:]] for b in body])
        frames.append({"comment": comment, "species": species, "values": values})
        k += 2 + n
    return frames
