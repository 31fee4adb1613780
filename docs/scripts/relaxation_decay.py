"""How relaxing packings come to rest (issue 14): the quasi-static protocol on one
reference realization, with every relaxation run to the time limit (or until the
network stops spanning) and traced, so that rest criteria can be compared afterwards.

At log-spaced times (50 * 2^k steps) and every 5000 steps of each relaxation it records
the kinetic energy (translation + rotation) of all disks and of the non-rattlers, the
elastic energy, the largest and the RMS net force on a non-rattler over <f>, Z and Pi.

    python docs/scripts/relaxation_decay.py OUT.jsonl [--seed-index K] [--rho-end R]
        [--preset quasistatic|cohesive] [--set key=value ...]

One JSON line per increment (rho, end reason, trace); the file is appended as it goes,
so an interrupted run leaves what it measured. Energies per disk [m d^2 / tau_c^2].
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from forcechain import Config, Simulation
from forcechain.initial import realization_seed


def trace_point(sim: Simulation, t: float) -> dict[str, float]:
    raw = sim._raw_sample()
    N = sim.N
    c = sim.contacts()
    count = np.bincount(c.i, minlength=N) + np.bincount(c.j[c.j >= 0], minlength=N)
    live = count >= 2  # rattlers: fewer than 2 contacts of any kind (docs/model.md#observables)
    v = sim.velocities
    w = sim.angular_velocities
    m = sim.masses
    d = sim.diameters
    ek = 0.5 * m * (v**2).sum(axis=1) + 0.5 * (m * d**2 / 8) * w**2
    f = sim.current_forces()  # [m g]
    fnet = np.hypot(f[:, 0], f[:, 1])[live]
    fmean = raw["f_mean"] * sim.config.force_unit
    ok = fnet.size > 0 and fmean > 0
    return {
        "t": t,
        "ek": float(ek.sum() / N),
        "ek_live": float(ek[live].sum() / N),
        "ek_rattlers": float(ek[~live].sum() / N),
        "eel": float(raw["E_el"] / N),
        "ebridge": float(raw["E_bridge"] / N),
        "Z": float(raw["Z"]),
        "Pi": float(raw["Pi"] * sim.config.force_unit),
        "rattlers": int((~live).sum()),
        "fnet_max": float(fnet.max() / fmean) if ok else math.nan,
        "fnet_rms": float(np.sqrt((fnet**2).mean()) / fmean) if ok else math.nan,
        "spans": bool(max(raw["F_star_x"], raw["F_star_y"]) >= 0),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--seed-index", type=int, default=0)
    ap.add_argument("--preset", default="quasistatic", help="a quasi-static preset (cohesive)")
    ap.add_argument("--rho-end", type=float, default=0.90)
    ap.add_argument("--set", action="append", default=[])
    args = ap.parse_args()
    over: dict[str, object] = {"rho_end": args.rho_end}
    for kv in args.set:
        k, v = kv.split("=", 1)
        over[k] = json.loads(v) if v[:1].isdigit() or v[:1] in "-[{" else v
    cfg = Config.preset(args.preset).replace(**over)
    seed = realization_seed(cfg.seed, args.seed_index)
    sim = Simulation(cfg, seed)
    grid = sim.rho_grid()
    limit = int(math.ceil(cfg.max_relax_time / cfg.dt))
    every = cfg.relax_check_every
    marks = {50 * 2**k for k in range(20) if 50 * 2**k <= limit} | set(range(5000, limit + 1, 5000))
    rho_p = math.nan
    t0 = time.time()
    with open(args.out, "a") as out:
        for k in range(len(grid)):
            sim.set_wall_speed(cfg.wall_speed)
            target = int(sim.sample_grid()[1][k])
            if target > sim.step_count:
                sim.step(target - sim.step_count)
            sim.set_wall_speed(0.0)
            raw = sim._raw_sample()
            known = not math.isnan(rho_p)
            rec: dict[str, object] = {"rho": float(grid[k]), "k": k, "relaxed": False}
            if known or max(raw["F_star_x"], raw["F_star_y"]) >= 0:
                trace = [trace_point(sim, 0.0)]
                done, reason = 0, 3
                while done < limit:
                    sim.step(every)
                    done += every
                    if not known and not sim._sys.contact_network_spans():
                        reason = 1
                        trace.append(trace_point(sim, done * cfg.dt))
                        break
                    if done in marks:
                        trace.append(trace_point(sim, done * cfg.dt))
                if reason == 3 and not known and trace[-1]["spans"]:
                    rho_p = float(grid[k])
                rec.update(relaxed=True, reason=reason, steps=done, trace=trace)
            rec["wall_s"] = time.time() - t0
            rec["rho_p"] = rho_p
            out.write(json.dumps(rec) + "\n")
            out.flush()


if __name__ == "__main__":
    main()
