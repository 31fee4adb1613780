"""What an engine driver provides: the contract between the Python layer and a driver.

A driver is one class per device (the CPU ``System`` of ``cpp/src/cpu/``, bound in
``bindings/module.cc``; a GPU driver will be another), registered in
``simulation.backends()``. It owns the state of one realization in simulation units
(d, m, tau_c; docs/model.md#units) and evaluates the one contact law of
``cpp/include/forcechain/contact/``. ``Simulation``, the protocols and the benchmark use
exactly the members below and no other (``tests/unit/test_driver.py`` checks both ways:
every driver has them, the package calls nothing else), so a new driver implements this
list. In C++ the same list is the interface ``cpp/src/driver/Driver.h`` (each member names
its binding here; the test compares the two lists), and ``bindings/module.cc`` binds any
class implementing it with one function, ``bindDriver``. Members the tests use to probe
one driver's internals are not part of it: the CPU driver's are in
``forcechain._core.debug`` (``set_pair_path``, ``result_ring``) or stay on ``System``
(``rebuild_count``, ``neighbor_pairs``, ...).

Arrays are NumPy float64 of shape (N,) for the N interior disks in the user's order (the
order they were given in), or (W,) for the W wall disks, unless stated.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Driver(Protocol):
    """One realization on one device. Constructed as
    ``Driver(params, x, y, d, m, vx, vy, w)``: ``params`` the engine's ``SystemParams``
    (contact, bridge, wall, integrator and list parameters, built by ``simulation.py``
    from a ``Config``), then positions [d], diameters [d], masses [m], velocities
    [d / tau_c] and angular velocities [1 / tau_c], shape (N,) each."""

    # --- time stepping -------------------------------------------------------------
    def step(self, n: int) -> str:
        """Advance ``n`` time steps; ``""``, or the reason of a numerical failure
        (NaN, an overlap beyond ``max_overlap``, a disk escaping the walls)."""
        ...

    @property
    def size(self) -> int:
        """N, the number of interior disks."""
        ...

    @property
    def step_count(self) -> int:
        """Steps taken since the initial state."""
        ...

    @property
    def time(self) -> float:
        """Simulated time [tau_c]."""
        ...

    # --- walls -----------------------------------------------------------------------
    @property
    def side(self) -> float:
        """The walls' side L now (centre line to centre line) [d]."""
        ...

    def side_at(self, t: float) -> float:
        """The side L the walls will have at time ``t`` on the current segment [d]."""
        ...

    def set_wall_speed(self, vc: float) -> None:
        """Move every wall inward at ``vc`` [d / tau_c] from now on (0 stops them)."""
        ...

    @property
    def wall_segment(self) -> tuple[float, float, float]:
        """The current constant-speed segment: (L0 [d], t0 [tau_c], vc [d / tau_c])."""
        ...

    def wall_x(self) -> np.ndarray:
        """Wall-disk x [d], shape (W,)."""
        ...

    def wall_y(self) -> np.ndarray:
        """Wall-disk y [d], shape (W,)."""
        ...

    def wall_id(self) -> np.ndarray:
        """Each wall disk's wall, -1..-4 (left, right, bottom, top), int, shape (W,)."""
        ...

    # --- the disks ---------------------------------------------------------------------
    def x(self) -> np.ndarray:
        """Disk x [d]."""
        ...

    def y(self) -> np.ndarray:
        """Disk y [d]."""
        ...

    def theta(self) -> np.ndarray:
        """Disk orientation [rad]."""
        ...

    def vx(self) -> np.ndarray:
        """Velocity x [d / tau_c]."""
        ...

    def vy(self) -> np.ndarray:
        """Velocity y [d / tau_c]."""
        ...

    def omega(self) -> np.ndarray:
        """Angular velocity [1 / tau_c]."""
        ...

    def diameters(self) -> np.ndarray:
        """Diameters [d]."""
        ...

    def masses(self) -> np.ndarray:
        """Masses [m]."""
        ...

    def force_x(self) -> np.ndarray:
        """Total force x of the last step [m d / tau_c^2]."""
        ...

    def force_y(self) -> np.ndarray:
        """Total force y of the last step [m d / tau_c^2]."""
        ...

    def current_forces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Forces [m d / tau_c^2] and torques [m d^2 / tau_c^2] of the current state,
        evaluated read-only (the springs are not advanced)."""
        ...

    def move_disks(
        self, x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray, w: np.ndarray
    ) -> None:
        """New positions, velocities and angular velocities; the contact history stays."""
        ...

    # --- observables (read-only passes over the contacts; docs/model.md#observables) ----
    def contacts(self) -> dict[str, np.ndarray]:
        """Every touching contact once: ``i, j`` (``j`` -1..-4 for a wall), ``fn, ft``
        [m d / tau_c^2], ``overlap`` [d], ``nx, ny``; shape (C,) each."""
        ...

    def sample(self) -> dict[str, Any]:
        """The per-sample observables by name (``forcechain.observables.OBSERVABLES``)."""
        ...

    def relaxation_state(self) -> tuple[bool, float, float, int, int]:
        """What the quasi-static protocol tests: (contact network spans, the
        non-rattlers' kinetic energy, the springs' elastic energy [both m d^2 /
        tau_c^2], number of touching pairs, an order-independent digest of their set)."""
        ...

    def wall_pressure(self) -> float:
        """The mean of the four walls' pressures [m / tau_c^2], as the sample's ``Pi``;
        NaN without walls."""
        ...

    def minimize(self, params: Any) -> Any:
        """FIRE energy minimisation with the walls as they are: a ``FireParams``
        (alpha_start, f_alpha, n_min, force_tolerance [m d / tau_c^2], max_steps) in, a
        ``FireResult`` (steps, restarts, max_force, converged, failure,
        energy_rises_after_restart) out."""
        ...

    def kinetic_energy_per_disk(self) -> float:
        """Kinetic energy over N [m d^2 / tau_c^2]."""
        ...

    # --- state and checkpoints -------------------------------------------------------------
    def state(self) -> Any:
        """The whole state (``_core.State``: named arrays, ``State.ARRAYS``, and ``step``),
        enough to continue bit-identically."""
        ...

    def set_state(self, state: Any) -> None:
        """Continue from a ``state()`` (of this integrator, or restart from one of
        another)."""
        ...

    @property
    def skin(self) -> float:
        """The current Verlet list's skin [d] (speed only, never results)."""
        ...

    def resume_skin(self, skin: float) -> None:
        """An adaptive skin continues from this one (a checkpoint's) [d]."""
        ...


def driver_members() -> tuple[str, ...]:
    """The names a driver must provide (the Protocol's members)."""
    skip = {"__init__", "__subclasshook__"}
    return tuple(name for name in Driver.__dict__ if not name.startswith("_") and name not in skip)
