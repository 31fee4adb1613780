"""The contact law's parameters for the engine, and its derived constants from it.

The C++ law (``cpp/include/forcechain/contact/``) states the law once: the normal
damping rate that gives a restitution ``e_n``, the contact duration, the bridges'
radius and rupture distance. The configuration asks the engine for them here instead of
restating the formulas in Python. So this module needs the compiled engine, and the
configuration (which the analysis reads without it, tests/unit/test_no_engine.py) does
not import it: what a configuration implies for the law is asked here, ``gamma_n(e_n)``,
``contact_duration(config, mbar)``, ``bridge_range(config)``, ``first_skin(config)``.

Units are the simulation's (docs/model.md#units): lengths in ``d``, times in
``tau_c``, masses in ``m``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from . import _core
from .config import AUTO_FIRST_SKIN, K_N_SIM, ConfigError

if TYPE_CHECKING:
    from .config import Config

#: the reduced mass of two mean disks [m], which e_n is stated for (docs/model.md#contact-law)
MEAN_PAIR_MASS = 0.5


def gamma_n(e_n: float) -> float:
    """The normal damping rate [1 / tau_c] that gives two mean disks the restitution
    ``e_n`` (NormalSpringDashpot.h, ``normalDampingFor``)."""
    return _core.normal_damping(K_N_SIM, MEAN_PAIR_MASS, e_n)


def contact_duration(config: Config, mbar: float) -> float:
    """Duration [tau_c] of a linear contact of reduced mass ``mbar`` [m] (inf when
    overdamped; NormalSpringDashpot.h, ``linearContactDuration``)."""
    return _core.contact_duration(K_N_SIM, gamma_n(config.e_n), mbar)


def first_skin(config: Config) -> float:
    """The skin of the first Verlet list [d]: ``neighbor_skin``, or for ``auto`` 0.15 d
    (at least 2.5 times the largest rupture distance)."""
    if config.neighbor_skin != "auto":
        return float(config.neighbor_skin)
    return max(AUTO_FIRST_SKIN, 2.5 * bridge_range(config))


def contact_params(config: Config) -> _core.ContactParams:
    """The contact law's parameters for the engine."""
    c = _core.ContactParams()
    g = gamma_n(config.e_n)
    c.kn = K_N_SIM
    c.kt = config.kt_ratio * K_N_SIM
    # overdamped dynamics: the drag is the only dissipation (docs/model.md#overdamped-dynamics)
    if config.dynamics == "overdamped":
        g = 0.0
    c.gamma_n = g
    c.gamma_t = config.gammat_ratio * g
    c.mu = config.mu
    c.clip_normal = config.clip_normal
    c.lever_contact = config.lever_arm == "contact"
    c.hertz = config.contact_law == "hertz"
    return c


def drag_rate(config: Config) -> float:
    """Overdamped dynamics' drag rate b [1 / tau_c]: two mean disks (m = 1) overlapping
    by x close it at dx/dt = -2 K_n x / b, so the overlap relaxes by 1/e in
    ``overdamped_steps`` steps when ``b = 2 K_n n dt`` (``K_n = 2 pi^2``: 4 pi^2 n dt)."""
    return 2.0 * K_N_SIM * config.overdamped_steps * config.dt


def bridge_params(config: Config) -> _core.BridgeParams:
    """The capillary bridges' parameters for the engine (off without a bridge volume)."""
    b = _core.BridgeParams()
    b.enabled = config.cohesive
    if config.cohesive:
        assert config.bridge_volume is not None
        # 2 pi gamma cos(theta) with gamma converted from m g / d to simulation units
        b.prefactor = (
            2
            * math.pi
            * config.surface_tension
            * math.cos(math.radians(config.contact_angle))
            / config.force_unit
        )
        b.volume = config.bridge_volume
        b.rupture = -1.0 if config.rupture_distance is None else config.rupture_distance
        b.theta = math.radians(config.contact_angle)
        b.willett = config.bridge_radius == "willett"
    return b


def bridge_range(config: Config) -> float:
    """The largest rupture distance of any pair [d], 0 without cohesion: the smallest
    disk a size distribution allows, ``d = 1 - r_p / 2``, with another or a wall disk
    (CapillaryBridge.h, ``bridgeRange``)."""
    if not config.cohesive:
        return 0.0
    return _core.bridge_range(bridge_params(config), 0.5 * config.diameter_range[0])


#: steps a contact of the two lightest disks must last at least (reference: 0.02 against
#: about 0.46 tau_c, some 23 steps)
MIN_STEPS_PER_CONTACT = 10


def check_runnable(config: Config) -> None:
    """What the law decides about a configuration, checked before a run (ConfigError
    naming the key): the time step resolves the shortest contact, that of the two
    lightest disks, in MIN_STEPS_PER_CONTACT steps; a fixed Verlet skin exceeds twice the
    largest rupture distance. Config validation checks each key's own range without the
    engine (the analysis reads configurations without it); the runner's preflight and
    every Simulation call this."""
    if config.cohesive and config.neighbor_skin != "auto":
        skin, reach = float(config.neighbor_skin), bridge_range(config)
        if 2 * reach > skin:
            raise ConfigError(
                "neighbor_skin",
                f"{config.neighbor_skin} d must exceed twice the largest rupture distance "
                f"({reach:.3g} d)",
            )
    d_min = config.diameter_range[0]
    m_min = d_min**2 / config.mean_mass_factor
    t_contact = contact_duration(config, 0.5 * m_min)
    if config.dt > t_contact / MIN_STEPS_PER_CONTACT:
        raise ConfigError(
            "dt",
            f"{config.dt} tau_c is too large: the shortest contact lasts {t_contact:.3g} tau_c "
            f"and needs at least {MIN_STEPS_PER_CONTACT} steps "
            f"(dt <= {t_contact / MIN_STEPS_PER_CONTACT:.3g})",
        )
