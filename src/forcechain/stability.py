"""Linear stability of the three integrators (docs/model.md#time-integration) on a damped
oscillator.

``q'' = -gamma q' - omega^2 q`` with one force evaluation per step, as the engine does
it: each scheme's step is linear in its state, so one step is an amplification matrix
``G(omega dt, gamma dt)``; the scheme is stable while its spectral radius is at most 1.
The damping bound of a scheme is the largest ``gamma dt`` below which it is stable for
every ``omega dt`` up to a given frequency. The engine states these bounds
(``forcechain._core.damping_bound``); ``tests/unit/test_stability.py`` checks them
against this module, and ``docs/scripts/gear_stability.py`` prints and plots them.

Pure NumPy: no engine needed.
"""

from __future__ import annotations

import math

import numpy as np

#: the integrators of docs/model.md#time-integration
INTEGRATORS = ("verlet", "gear", "gear4")

#: omega dt of the reference contact at dt = 0.02: two mean disks, omega_0 = sqrt(K_n/mbar)
#: with K_n = 2 pi^2 and mbar = 1/2 (docs/model.md#units, docs/model.md#contact-law),
#: i.e. omega_0 = 2 pi / tau_c
REFERENCE_OMEGA_DT = 2.0 * math.pi * 0.02


def _pascal(n: int) -> np.ndarray:
    """Taylor step of the scaled derivatives r_k = q^(k) dt^k / k!: r_k += sum C(j,k) r_j."""
    return np.array([[math.comb(j, k) for j in range(n)] for k in range(n)], float)


def _gear_matrix(c: np.ndarray, omega_dt: float, gamma_dt: float) -> np.ndarray:
    n = c.size
    # a dt^2 / 2 at the predicted r0, r1 (r1 = q' dt): -(omega^2 r0 + gamma r1 / dt) dt^2 / 2
    a = np.zeros(n)
    a[0], a[1] = -0.5 * omega_dt**2, -0.5 * gamma_dt
    correct = np.eye(n) + np.outer(c, a - np.eye(n)[2])  # r_k += c_k (a dt^2/2 - r2)
    return correct @ _pascal(n)


def gear5_coefficients(c0: float = 19 / 90) -> np.ndarray:
    return np.array([c0, 3 / 4, 1, 1 / 2, 1 / 12])


GEAR4_COEFFICIENTS = np.array([1 / 6, 5 / 6, 1, 1 / 3])


def _verlet_matrix(omega_dt: float, gamma_dt: float) -> np.ndarray:
    """State (q, q' dt, a_prev dt^2) of velocity Verlet as LAMMPS runs it: half kick with
    the stored acceleration, drift, acceleration from the new position and the half-step velocity,
    half kick."""
    G = np.zeros((3, 3))
    for k in range(3):
        q, v, a = np.eye(3)[k]
        v_half = v + 0.5 * a
        q = q + v_half
        a = -(omega_dt**2) * q - gamma_dt * v_half
        G[:, k] = (q, v_half + 0.5 * a, a)
    return G


def amplification_matrix(
    integrator: str, omega_dt: float, gamma_dt: float, gear_c0: float = 19 / 90
) -> np.ndarray:
    """One step of ``integrator`` on the damped oscillator, as a matrix on its state."""
    if integrator == "verlet":
        return _verlet_matrix(omega_dt, gamma_dt)
    if integrator == "gear":
        return _gear_matrix(gear5_coefficients(gear_c0), omega_dt, gamma_dt)
    if integrator == "gear4":
        return _gear_matrix(GEAR4_COEFFICIENTS, omega_dt, gamma_dt)
    raise ValueError(f"unknown integrator {integrator!r}; expected one of {INTEGRATORS}")


def spectral_radius(
    integrator: str, omega_dt: float, gamma_dt: float, gear_c0: float = 19 / 90
) -> float:
    """Largest |eigenvalue| of one step; above 1 a mode grows."""
    G = amplification_matrix(integrator, omega_dt, gamma_dt, gear_c0)
    return float(max(abs(np.linalg.eigvals(G))))


def damping_threshold(
    integrator: str, omega_dt: float = 0.0, gear_c0: float = 19 / 90, hi: float = 8.0
) -> float:
    """Smallest gamma dt at which the scheme grows at this omega dt (bisection, 1e-12).

    Checked on a grid first so that a stable window above an unstable one is not taken
    for stability (the bisection then brackets the first crossing)."""
    grid = np.linspace(0.0, hi, 801)[1:]
    unstable = [g for g in grid if spectral_radius(integrator, omega_dt, g, gear_c0) > 1 + 1e-12]
    if not unstable:
        return math.inf
    hi_g = unstable[0]
    lo_g = hi_g - (grid[1] - grid[0])
    for _ in range(60):
        mid = 0.5 * (lo_g + hi_g)
        if spectral_radius(integrator, omega_dt, mid, gear_c0) > 1 + 1e-12:
            hi_g = mid
        else:
            lo_g = mid
    return lo_g


def damping_bound(
    integrator: str, omega_dt_max: float = REFERENCE_OMEGA_DT, gear_c0: float = 19 / 90
) -> float:
    """Largest gamma dt stable for every omega dt in [0, omega_dt_max] (on a grid of 9)."""
    omegas = np.linspace(0.0, omega_dt_max, 9)
    return min(damping_threshold(integrator, w, gear_c0) for w in omegas)
