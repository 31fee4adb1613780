"""Stability of the 5-value Gear predictor-corrector (SPEC §5) on a damped oscillator.

q'' = -gamma q' - omega^2 q, one force evaluation per step (predict, evaluate, correct),
in the scaled variables of SPEC §5 with dt = 1: the amplification matrix of one step and
its spectral radius. Growth (radius > 1) sets in at gamma dt = 0.3 for either c0,
whatever omega: see docs/model.md ("Gear at dt = 0.02").

    python docs/scripts/gear_stability.py
"""

from __future__ import annotations

import numpy as np

PASCAL = np.array(
    [[1, 1, 1, 1, 1], [0, 1, 2, 3, 4], [0, 0, 1, 3, 6], [0, 0, 0, 1, 4], [0, 0, 0, 0, 1]], float
)


def spectral_radius(omega_dt: float, gamma_dt: float, c0: float = 19 / 90) -> float:
    c = np.array([c0, 3 / 4, 1, 1 / 2, 1 / 12])
    a = np.zeros(5)  # a dt^2 / 2 = -(omega^2 r0 + gamma r1) / 2 at the predicted values
    a[0], a[1] = -0.5 * omega_dt**2, -0.5 * gamma_dt
    correct = np.eye(5) + np.outer(c, a - np.eye(5)[2])  # r += c (a dt^2/2 - r2)
    return float(max(abs(np.linalg.eigvals(correct @ PASCAL))))


def threshold(c0: float) -> float:
    lo, hi = 0.01, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if spectral_radius(0.0, mid, c0) > 1 + 1e-12 else (mid, hi)
    return lo


if __name__ == "__main__":
    print("gamma dt \\ omega dt:", [0.0, 0.1, 0.2, 0.3, 0.4])
    for g in (0.1, 0.2, 0.25, 0.3, 0.35, 0.4):
        print(f"{g:5.2f}", [round(spectral_radius(w, g), 4) for w in (0.0, 0.1, 0.2, 0.3, 0.4)])
    for c0 in (19 / 90, 19 / 120):
        print(f"c0 = {c0:.4f}: growth from gamma dt = {threshold(c0):.4f}")
