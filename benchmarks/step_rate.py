"""ns per particle-step of the reference system, dilute and dense, beside LAMMPS.

Usage:
    python benchmarks/step_rate.py [--steps 20000] [--reps 3] [--threads 1]
                                   [--lammps ../shared/bench/lammps/run.sh | --no-lammps]
                                   [--sizes 500,2000,8000,18000]

Cases (N = 2000 reference disks, walls at v_c = v_0 = 2.5e-5 d/tau_c):
- dilute: the initial state at rho = 0.63;
- dense: compressed at 200 v_0 to rho = 0.82, relaxed 20000 steps with the walls still,
  then timed with the walls moving at v_0 (the LAMMPS anchor's in.prep_dense protocol).
The timed loop samples the observables as the continuous protocol does (every
d_rho_sample = 0.001 of wall travel, ~25000 steps at rho = 0.82), plus at the end, so
the analysis cost is inside the number. Medians of --reps runs; LAMMPS runs in the same
invocation via ../shared/bench/lammps/run.sh, and the ratio is LAMMPS / forcechain.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path


def reference_states(n: int = 2000):
    import forcechain as fc

    cfg = fc.Config.preset("reference").replace(N=n, rho_start=0.63 if n >= 1000 else 0.6)
    dilute = fc.Simulation(cfg, fc.realization_seed(cfg.seed, 0))
    # dense state as LAMMPS prepares it: fast compression to 0.82, walls stopped and a
    # relaxation of 20000 steps (contact history kept), then the walls move at v_0
    dense = fc.Simulation(cfg, fc.realization_seed(cfg.seed, 0))
    dense.set_wall_speed(200 * cfg.v_c)
    while dense.sample().rho < 0.82:
        dense.step(200)
    dense.set_wall_speed(0.0)
    dense.step(20000)
    dense.set_wall_speed(cfg.v_c)
    return cfg, dilute, dense


def time_steps(sim, steps: int) -> float:
    """Seconds for ``steps`` steps with protocol-rate sampling."""
    # steps per d_rho_sample of wall travel at this density
    rho0 = sim.rho_at_step(sim.step_count)
    per_sample = 1
    while sim.rho_at_step(sim.step_count + per_sample) < rho0 + sim.config.d_rho_sample:
        per_sample *= 2
    start = time.perf_counter()
    done = 0
    while done < steps:
        chunk = min(per_sample, steps - done)
        sim.step(chunk)
        done += chunk
        sim.sample()
    return time.perf_counter() - start


def measure(sim, steps: int, reps: int) -> float:
    import forcechain as fc

    times = []
    for _ in range(reps):
        path = Path(os.environ.get("TMPDIR", "/tmp")) / "fc_bench_state.npz"
        sim.checkpoint(path)
        fresh = fc.Simulation.restore(path)  # the same state for every repetition
        times.append(time_steps(fresh, steps))
    return statistics.median(times) / (steps * sim.N) * 1e9


def run_lammps(script: Path, steps: int, reps: int) -> dict[str, float]:
    env = dict(os.environ, NSTEPS=str(steps), REPS=str(reps), LIGGGHTS_BIN="")
    res = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True)
    if res.returncode != 0:
        print(f"LAMMPS run failed:\n{res.stderr[-2000:]}", file=sys.stderr)
        return {}
    out = {}
    for line in res.stdout.splitlines():
        m = re.match(r"(lammps_\w+)\s.*ns_per_atom_step=([\d.]+)", line)
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", default=os.environ.get("OMP_NUM_THREADS", "1"))
    here = Path(__file__).resolve().parent
    ap.add_argument("--lammps", default=str(here.parent.parent / "shared/bench/lammps/run.sh"))
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--sizes", default="", help="comma-separated N for a dense scaling table")
    args = ap.parse_args()
    if os.environ.get("OMP_NUM_THREADS") != args.threads:  # OpenMP reads it at start-up
        os.environ["OMP_NUM_THREADS"] = args.threads
        os.execv(sys.executable, [sys.executable, *sys.argv])

    import forcechain as fc

    print(f"forcechain {fc.__version__}, OMP_NUM_THREADS={args.threads}, "
          f"{args.steps} steps x {args.reps} reps (median)")
    cfg, dilute, dense = reference_states()
    ours = {"dilute": measure(dilute, args.steps, args.reps),
            "dense": measure(dense, args.steps, args.reps)}
    peer = {} if args.no_lammps else run_lammps(Path(args.lammps), args.steps, args.reps)
    print(f"{'case':8s} {'rho':>6s} {'forcechain ns':>14s} {'LAMMPS ns':>10s} {'ratio':>6s}")
    for case, sim in (("dilute", dilute), ("dense", dense)):
        lmp = peer.get(f"lammps_{case}")
        ratio = f"{lmp / ours[case]:6.2f}" if lmp else "     -"
        lmp_s = f"{lmp:10.1f}" if lmp else "         -"
        print(f"{case:8s} {sim.sample().rho:6.3f} {ours[case]:14.2f} {lmp_s} {ratio}")
    if args.sizes:
        print(f"\ndense scaling ({args.threads} thread(s)): N, ns per particle-step")
        for n in (int(s) for s in args.sizes.split(",")):
            _, _, d = reference_states(n)
            print(f"{n:6d} {measure(d, max(2000, args.steps * 2000 // n), args.reps):8.2f}")


if __name__ == "__main__":
    main()
