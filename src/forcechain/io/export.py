"""Snapshots to files OVITO reads without scripting.

- GSD (``write_gsd``, HOOMD-blue's format, through the ``gsd`` package): disks and wall
  disks, and the contact network as bonds carrying their forces, so force chains render
  in OVITO by colouring or scaling bonds by ``normal_force``. Per frame: particles of
  type ``D`` (interior) and ``W`` (wall), ``position`` (z = 0) [d], ``diameter`` [d],
  ``velocity`` [d / tau_c], ``log/particles/f_i`` (per-disk force [m g], 0 for walls);
  bonds of type ``contact`` (interior-interior) and ``wall`` with
  ``log/bonds/normal_force`` and ``log/bonds/tangential_force`` [m g] and
  ``log/bonds/overlap`` [d]. The box is the walls' extent; ``log/rho`` and ``log/t``.
- extended XYZ (``write_xyz``, below), particles only.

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


def _check_target(path: Path, snapshots: list[dict[str, Any]]) -> None:
    """ConfigError, before anything is written, for a target in no directory or
    nothing to write."""
    from ..config import ConfigError

    if not Path(path).parent.is_dir():
        raise ConfigError(str(path), f"no such directory: {Path(path).parent}", kind="file")
    if not snapshots:
        raise ConfigError(str(path), "no snapshots to export", kind="file")


def write_xyz(path: Path, snapshots: list[dict[str, Any]]) -> int:
    """Write every snapshot as a frame; returns the number of frames."""
    _check_target(path, snapshots)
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


def _wall_partner(snap: dict[str, Any], contacts: dict[str, np.ndarray]) -> np.ndarray:
    """For each wall contact, the index of the wall disk it touches: the one nearest to
    the point r_i - n (d_i/2 + 1/2 - x) where that disk's centre must be."""
    pos, d, walls = snap["positions"], snap["diameters"], snap["wall_positions"]
    i, j = contacts["i"], contacts["j"]
    sel = j < 0
    n = np.column_stack([contacts["nx"], contacts["ny"]])[sel]
    reach = 0.5 * d[i[sel]] + 0.5 - contacts["overlap"][sel]
    target = pos[i[sel]] - n * reach[:, None]
    dist = np.linalg.norm(target[:, None, :] - walls[None, :, :], axis=2)
    return np.argmin(dist, axis=1)


def write_gsd(path: Path, snapshots: list[dict[str, Any]]) -> int:
    """Every snapshot as a GSD frame with the contact network as bonds; returns the
    number of frames."""
    import gsd.hoomd

    _check_target(path, snapshots)
    frames = []
    for snap in snapshots:
        pos, d = snap["positions"], snap["diameters"]
        walls = snap["wall_positions"]
        n, nw = len(d), len(walls)
        contacts = {key.split("/")[-1]: v for key, v in snap.items() if key.startswith("contacts/")}
        f = gsd.hoomd.Frame()
        f.configuration.dimensions = 2
        lo = walls.min(axis=0) - 0.5 if nw else pos.min(axis=0) - 1
        hi = walls.max(axis=0) + 0.5 if nw else pos.max(axis=0) + 1
        centre = 0.5 * (lo + hi)
        f.configuration.box = [float(hi[0] - lo[0]), float(hi[1] - lo[1]), 0, 0, 0, 0]
        f.particles.N = n + nw
        f.particles.types = ["D", "W"]
        f.particles.typeid = np.concatenate([np.zeros(n), np.ones(nw)]).astype(np.uint32)
        xy = np.concatenate([pos, walls]) - centre  # GSD boxes are centred on the origin
        f.particles.position = np.column_stack([xy, np.zeros(n + nw)]).astype(np.float32)
        f.particles.diameter = np.concatenate([d, np.ones(nw)]).astype(np.float32)
        vel = np.concatenate([snap["velocities"], np.zeros((nw, 2))])
        f.particles.velocity = np.column_stack([vel, np.zeros(n + nw)]).astype(np.float32)
        f.log["particles/f_i"] = np.concatenate([snap["f"], np.zeros(nw)])
        i, j = contacts["i"].astype(np.int64), contacts["j"].astype(np.int64)
        partner = j.copy()
        partner[j < 0] = n + _wall_partner(snap, contacts)
        f.bonds.N = len(i)
        f.bonds.types = ["contact", "wall"]
        f.bonds.typeid = (j < 0).astype(np.uint32)
        f.bonds.group = np.column_stack([i, partner]).astype(np.uint32)
        f.log["bonds/normal_force"] = contacts["fn"].astype(np.float64)
        f.log["bonds/tangential_force"] = contacts["ft"].astype(np.float64)
        f.log["bonds/overlap"] = contacts["overlap"].astype(np.float64)
        f.log["rho"] = np.array([float(snap["rho"])])
        f.log["t"] = np.array([float(snap["t"])])
        frames.append(f)
    with gsd.hoomd.open(str(path), "w") as out:
        for f in frames:
            out.append(f)
    return len(frames)
