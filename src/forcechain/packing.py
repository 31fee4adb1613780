"""The packing fraction rho = A_p / A: which area the disks fill and which area of the box
is theirs (docs/model.md#packing-fraction). Pure functions; no engine.

``area`` (the container):
- ``inner`` (default): ``A = (L - 1)^2``, the square between the walls' inner edges;
- ``centerline``: ``A = L^2``, between the wall disks' centre lines;
- ``contact``: ``A = (L - 2 h)^2``, the square through the contact points of a mean disk
  resting in the valley between two neighbouring wall disks:
  ``h = sqrt(1 - (s/2)^2) / 2`` above the centre line, ``s`` the wall disks' spacing
  (``L / L0`` for homothetic walls, which start 1 apart; 1 for rigid ones). A reading of
  the paper's "area of the domain" that the walls' bumpiness allows
  (docs/validation/paper.md); it is 0.433 d at the start and about 0.45 d at jamming.

``disk_area`` (the disks): ``sum`` (default, ``sum_i pi d_i^2 / 4``) or
``mean_diameter`` (``N pi <d>^2 / 4``, ``<d>`` the realization's mean diameter), the
other reading of "the area of the particles" for a polydisperse packing.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

def disk_area(config: Any, diameters: np.ndarray) -> float:
    """A_p [d^2] of disks of these diameters (N,) [d] by ``config.disk_area``."""
    d = np.asarray(diameters, dtype=np.float64)
    if getattr(config, "disk_area", None) == "mean_diameter":
        return float(d.size * math.pi * float(d.mean()) ** 2 / 4.0)
    return float(np.sum(math.pi * d**2 / 4.0))


def contact_height(spacing: float) -> float:
    """Height [d] above the wall's centre line of the contact point between a unit disk
    and two unit wall disks ``spacing`` [d] apart that it rests on: the disk's centre is
    sqrt(1 - (s/2)^2) above the line, the contact point halfway there."""
    s = min(float(spacing), 2.0)
    return 0.5 * math.sqrt(1.0 - 0.25 * s * s)


#: height [d] of the valley contact point above the centre line of wall disks 1 d apart
#: (sqrt(3)/4), as contact_height computes it, so that L0 is a fixed point exactly
CONTACT_HEIGHT_AT_START = contact_height(1.0)


def wall_spacing(config: Any, L: float, L0: float | None) -> float:
    """Spacing [d] of neighbouring wall disks at side L [d]: homothetic walls scale it
    from 1 at L0; rigid walls keep 1."""
    if config.wall_motion == "homothetic" and L0:
        return float(L) / float(L0)
    return 1.0


def container_area(config: Any, L: float, L0: float | None = None) -> float:
    """A [d^2] at wall side L [d] (centre line to centre line) by ``config.area``; L0 the
    initial side (``contact`` only)."""
    if config.area == "inner":
        return (L - 1.0) ** 2
    if config.area == "centerline":
        return L * L
    return (L - 2.0 * contact_height(wall_spacing(config, L, L0))) ** 2


def initial_side(config: Any, area_p: float) -> float:
    """L0 [d]: the wall side at which ``rho = rho_start`` (SPEC §6), for disks of area
    ``area_p`` [d^2]."""
    return side_for_density(config, area_p, config.rho_start)


def side_for_density(config: Any, area_p: float, rho: float) -> float:
    """Wall side L [d] (centre line to centre line) at packing fraction ``rho`` for disks
    of area ``area_p`` [d^2]: the inverse of ``area_p / container_area``."""
    inner = math.sqrt(area_p / rho)
    if config.area == "inner":
        return inner + 1.0
    if config.area == "centerline":
        return inner
    L0 = math.sqrt(area_p / config.rho_start) + 2.0 * CONTACT_HEIGHT_AT_START
    L = inner + 2.0 * contact_height(wall_spacing(config, inner + 0.9, L0))
    for _ in range(60):  # a contraction: dh/dL ~ 0.1 / L0
        L_next = inner + 2.0 * contact_height(wall_spacing(config, L, L0))
        if L_next == L:
            break
        L = L_next
    return L
