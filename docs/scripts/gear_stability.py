"""Stability of the three integrators (docs/model.md#time-integration) on a damped oscillator.

q'' = -gamma q' - omega^2 q, one force evaluation per step, each scheme as the engine
runs it (forcechain/stability.py builds the amplification matrices). Prints each
scheme's bound on gamma dt at omega dt = 0 and at the reference contact frequency
(omega_0 dt = 2 pi * 0.02), the bound the engine states, and a table of spectral radii;
plots the spectral radius against gamma dt into docs/figures/integrator_stability.png.
See docs/model.md ("Integrators and their damping bounds").

    python docs/scripts/gear_stability.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import forcechain as fc  # noqa: E402
from forcechain import stability  # noqa: E402

FIGURE = Path(__file__).resolve().parents[1] / "figures" / "integrator_stability.png"
LABELS = {"verlet": "velocity Verlet", "gear": "Gear, 5 values", "gear4": "Gear, 4 values"}

if __name__ == "__main__":
    w_ref = stability.REFERENCE_OMEGA_DT
    print(f"bound on gamma dt (growth beyond it); reference omega dt = {w_ref:.4f}")
    print(f"{'integrator':10s} {'omega dt = 0':>13s} {'reference':>10s} {'engine':>8s}")
    for name in stability.INTEGRATORS:
        print(
            f"{name:10s} {stability.damping_threshold(name, 0.0):13.4f} "
            f"{stability.damping_bound(name):10.4f} {fc.damping_bound(name):8.3f}"
        )
    print(f"gear, c0 = 19/120: {stability.damping_bound('gear', gear_c0=19 / 120):.4f}")

    gammas = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 1.0, 1.5, 2.0, 2.5)
    print("\nspectral radius at the reference omega dt")
    print(f"{'gamma dt':>8s} " + " ".join(f"{n:>7s}" for n in stability.INTEGRATORS))
    for g in gammas:
        radii = [stability.spectral_radius(n, w_ref, g) for n in stability.INTEGRATORS]
        print(f"{g:8.2f} " + " ".join(f"{r:7.4f}" for r in radii))

    g = np.linspace(0.0, 2.6, 521)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    for name, color in zip(stability.INTEGRATORS, ("C0", "C3", "C2"), strict=True):
        for w, style in ((0.0, ":"), (w_ref, "-")):
            rho = [stability.spectral_radius(name, w, x) for x in g]
            label = f"{LABELS[name]}, ω dt = {w:.3f}" if w else None
            ax.plot(g, rho, style, color=color, label=label or None, lw=1.4)
        ax.axvline(fc.damping_bound(name), color=color, lw=0.8, alpha=0.6)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("γ dt (damping rate × time step)")
    ax.set_ylabel("spectral radius of one step")
    ax.set_ylim(0.85, 1.6)
    ax.set_xlim(0, 2.6)
    ax.set_title(
        "Growth above 1; vertical lines: the engine's stated bounds\n"
        "(dotted: ω dt = 0, where the free drift of q stays at 1 until growth)",
        fontsize=10,
    )
    ax.legend(loc="upper left", fontsize=8)
    FIGURE.parent.mkdir(exist_ok=True)
    fig.savefig(FIGURE, dpi=130)
    print(f"\nwritten: {FIGURE}")
