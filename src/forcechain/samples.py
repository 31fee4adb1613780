"""Result objects of one realization: samples (SPEC §8), contacts and snapshots."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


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
    """Full state at one packing fraction (SPEC §8).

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


#: Codes of Sample.relax_reason (quasi-static protocol, SPEC §7).
RELAX_REASONS = {0: "none", 1: "unspanned", 2: "rest", 3: "time_limit"}


@dataclass
class Sample:
    """The observables of SPEC §8 at one instant (interior disks unless stated).

    Units: forces [m g], pressures and stresses [m g / d], energies [m d^2 / tau_c^2],
    lengths [d], time [tau_c]. Thresholds ``F_star*`` are in units of ``f_mean`` and
    are -1 where even the contact network does not span.

    Attributes:
        step: time step index. t: time [tau_c].
        rho: packing fraction in the configured area definition; in ``compress()``
            samples, the exact grid value ``rho_start + k d_rho_sample``.
        rho_inner, rho_centerline: realised packing fractions with ``(L-1)^2``, ``L^2``.
        L: wall side, centre line to centre line [d].
        walls: (4,) left, right, bottom, top wall centre-line coordinates [d].
        n_contacts, n_wall_contacts: interior-interior and interior-wall contacts.
        Z, Z_w: ``2C/N`` and ``(2C + C_w)/N``.
        contact_number_histogram: (13,) disks with 0..12 interior contacts.
        n_rattlers: disks with fewer than 2 contacts of any kind.
        f_mean: mean per-disk force ``<f>`` [m g].
        percolates_x, percolates_y, percolates: contact percolation.
        F_star_x, F_star_y, F_star: exact force-percolation thresholds.
        Pi: mean wall pressure; Pi_walls (4,): left, right, bottom, top [m g / d].
        stress: (3,) xx, xy, yy of the contact stress tensor [m g / d].
        principal_stress: (2,) s1, s2 with ``|s1| >= |s2|``.
        tau_a: stress anisotropy ``(s1 - s2)/(s1 + s2)``. pressure_stress: ``-(s1+s2)/2``.
        angle_histogram: (36,) contact angles folded to [0, pi).
        E_kin, E_rot, E_el: translational, rotational kinetic and elastic energy.
        max_overlap: largest overlap [d].
        damping_number: ``dt lambda_max``, ``lambda_max`` a bound on the largest damping
            rate of the disks' motion given the current contacts (SPEC §5; derivation in
            docs/model.md); compare with ``damping_bound(integrator)``.
        n_bridges: pairs (interior and wall) joined by a capillary bridge.
        E_bridge: potential energy of the bridges, -(work they do until rupture)
            [m d^2 / tau_c^2] (0 without cohesion).
        relax_reason: quasi-static protocol: why the relaxation before this sample
            stopped (RELAX_REASONS: 0 none, 1 unspanned, 2 rest, 3 time_limit).
        relax_time: duration of that relaxation [tau_c]; relax_steps: its steps.
    """

    step: int
    t: float
    rho: float
    rho_inner: float
    rho_centerline: float
    L: float
    walls: np.ndarray
    n_contacts: int
    n_wall_contacts: int
    Z: float
    Z_w: float
    contact_number_histogram: np.ndarray
    n_rattlers: int
    f_mean: float
    percolates_x: bool
    percolates_y: bool
    percolates: bool
    F_star_x: float
    F_star_y: float
    F_star: float
    Pi: float
    Pi_walls: np.ndarray
    stress: np.ndarray
    principal_stress: np.ndarray
    tau_a: float
    pressure_stress: float
    angle_histogram: np.ndarray
    E_kin: float
    E_rot: float
    E_el: float
    max_overlap: float
    damping_number: float
    n_bridges: int = 0
    E_bridge: float = 0.0
    relax_reason: int = 0
    relax_time: float = 0.0
    relax_steps: int = 0
    snapshot: Snapshot | None = None

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls) if f.name != "snapshot"]
