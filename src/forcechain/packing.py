"""The packing fraction rho = A_p / A: which area the disks fill and which area of the box
is theirs (docs/model.md#packing-fraction). Pure functions; no engine.

``area`` (the container):
- ``inner`` (default): ``A = (L - 1)^2``, the square between the walls' inner edges;
- ``centerline``: ``A = L^2``, between the wall disks' centre lines;
- ``contact``: ``A = (L - 2 h)^2``, the square through the contact points of a mean disk
  resting in the valley between two neighbouring wall disks:
  ``h = sqrt(1 - (s/2)^2) / 2`` above the centre line, ``s`` the wall disks' spacing
  (``L / ceil(L0)`` for homothetic walls, which start ``L0 / ceil(L0) <= 1`` apart;
  ``L0 / ceil(L0)`` for rigid ones). A reading of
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
    """Spacing [d] of neighbouring wall disks at side L [d]: a wall of initial side L0
    has ceil(L0) segments (docs/model.md#walls), so its disks start L0 / ceil(L0) <= 1
    apart; homothetic walls scale that with L, rigid ones keep it."""
    if not L0:
        return 1.0
    segments = math.ceil(L0 - 1e-9)  # as the engine builds the walls (Walls.cc)
    return (float(L) if config.wall_motion == "homothetic" else float(L0)) / segments


def container_area(config: Any, L: float, L0: float | None = None) -> float:
    """A [d^2] at wall side L [d] (centre line to centre line) by ``config.area``; L0 the
    initial side (``contact`` only)."""
    if config.area == "inner":
        return (L - 1.0) ** 2
    if config.area == "centerline":
        return L * L
    return (L - 2.0 * contact_height(wall_spacing(config, L, L0))) ** 2


def initial_side(config: Any, area_p: float) -> float:
    """L0 [d]: the wall side at which ``rho = rho_start`` (docs/model.md#initial-state), for disks
    of area ``area_p`` [d^2]."""
    return side_for_density(config, area_p, config.rho_start)


def side_for_density(config: Any, area_p: float, rho: float) -> float:
    """Wall side L [d] (centre line to centre line) at packing fraction ``rho`` for disks
    of area ``area_p`` [d^2]: the inverse of ``area_p / container_area``."""
    inner = math.sqrt(area_p / rho)
    if config.area == "inner":
        return inner + 1.0
    if config.area == "centerline":
        return inner
    start = math.sqrt(area_p / config.rho_start)
    L0 = _fixed_point(lambda L: start + 2.0 * contact_height(L / math.ceil(L - 1e-9)), start + 0.87)
    if rho == config.rho_start:
        return L0
    return _fixed_point(lambda L: inner + 2.0 * contact_height(wall_spacing(config, L, L0)), L0)


def _fixed_point(f: Any, x: float) -> float:
    """x = f(x) by iteration: f here moves by |dh/dL| ~ 0.3 / L0 per unit of L, a strong
    contraction; stops when the iterate repeats (or after 100 steps)."""
    for _ in range(100):
        x_next = f(x)
        if x_next == x:
            break
        x = x_next
    return x
