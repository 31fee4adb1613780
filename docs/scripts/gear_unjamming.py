"""The three integrators on the same jammed frictional packing (docs/model.md).

The anchor's dense state (forcechain.bench.dense_state, Verlet-prepared, Z ~ 3.4) is
restarted without its springs (from_state) with the walls stopped, and run for 400 tau_c
with each integrator and time step. Prints Z, the wall pressure Pi [m g / d] and the
damping number at the start and the end, against the integrator's bound. About a
minute on one core.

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
    print("integrator  dt     Z      Pi      damping number (start, end)  bound")
    for integrator, dt, extra in (
        ("verlet", 0.02, {}),
        ("gear", 0.02, {}),
        ("gear4", 0.02, {}),
        ("gear", 0.01, {}),
        ("gear", 0.02, {"gammat_ratio": 0.0}),
    ):
        cfg = d.config.replace(integrator=integrator, dt=dt, rho_start=s0.rho, **extra)
        sim = fc.Simulation.from_state(cfg, *args, walls=True)
        sim.set_wall_speed(0.0)
        start = sim.sample().damping_number
        sim.step(int(round(400 / dt)))
        s = sim.sample()
        end = s.damping_number
        print(
            f"{integrator:6s} {dt:6.3f} {s.Z:5.2f} {s.Pi:8.4f}   {start:.3f}, {end:.3f}"
            f"{'':18s}{sim.damping_bound:g} {extra or ''}"
        )
