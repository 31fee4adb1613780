"""Gear and Verlet on the same jammed frictional packing (docs/model.md, "Gear at dt = 0.02").

The anchor's dense state (forcechain.bench.dense_state, Verlet-prepared, Z ~ 3.4) is
restarted without its springs (from_state) with the walls stopped, and run for 400 tau_c
with each integrator and time step. Prints Z and the wall pressure Pi [m g / d]. About
10 s on one core.

    python docs/scripts/gear_unjamming.py
"""

from __future__ import annotations

import forcechain as fc
from forcechain.bench import dense_state

if __name__ == "__main__":
    d = dense_state(2000)
    s0 = d.sample()
    print(f"state: rho {s0.rho:.3f}, Z {s0.Z:.2f}, Pi {s0.Pi:.2f}")
    args = (d.positions, d.diameters, d.velocities, d.angular_velocities)
    for integrator, dt, extra in (
        ("verlet", 0.02, {}),
        ("gear", 0.02, {}),
        ("gear", 0.01, {}),
        ("gear", 0.02, {"gammat_ratio": 0.0}),
    ):
        cfg = d.config.replace(integrator=integrator, dt=dt, rho_start=s0.rho, **extra)
        sim = fc.Simulation.from_state(cfg, *args, walls=True)
        sim.set_wall_speed(0.0)
        sim.step(int(400 / dt))
        s = sim.sample()
        print(f"{integrator:6s} dt {dt:5.3f} {extra}: Z {s.Z:.2f}, Pi {s.Pi:.4f}")
