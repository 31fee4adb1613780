"""ns per particle-step of the reference system, dilute and dense, beside LAMMPS.

Usage (``benchmarks/step_rate.py`` and ``forcechain bench`` run this):
    python benchmarks/step_rate.py [--steps 20000] [--reps 3] [--threads 1]
                                   [--lammps ../shared/bench/lammps/run.sh | --no-lammps]
                                   [--sizes 500,2000,8000,18000]

Cases (N = 2000 reference disks, walls at v_c = v_0 = 2.5e-5 d/tau_c), both integrators:
- dilute: the initial state at rho = 0.63 (reference settings, homothetic walls);
- dense: the state of the LAMMPS anchor's in.prep_dense, see ``reference_states``.
The timed loop samples the observables as the continuous protocol does (every
d_rho_sample = 0.001 of wall travel, ~25000 steps near rho = 0.82) and at the end of
every chunk, so the analysis cost is inside the number. Medians of --reps runs from the
same state; LAMMPS runs in the same invocation via ../shared/bench/lammps/run.sh, and
the ratio is LAMMPS / forcechain.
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


def reference_states(n: int = 2000, integrator: str = "gear"):
    """The dilute start and the dense state of the LAMMPS anchor, for ``n`` disks.

    The dense state follows ``in.prep_dense``: rigid walls (LAMMPS's ``fix move linear``)
    at 200 v_0 to rho = 0.82, walls stopped, 20000 steps of relaxation (contact history
    kept), then the walls move at v_0. Rigid walls matter: with them the packing holds
    Z ~ 3.3 at rho = 0.82 (LAMMPS's state: 3.36); with homothetic walls it relaxes to
    Z ~ 1.1 (not jammed yet), an easier state that would flatter the comparison.
    """
    import forcechain as fc

    cfg = fc.Config.preset("reference").replace(N=n, integrator=integrator)
    seed = fc.realization_seed(cfg.seed, 0)
    dilute = fc.Simulation(cfg, seed)
    dense = fc.Simulation(cfg.replace(wall_motion="rigid"), seed)
    dense.set_wall_speed(200 * cfg.v_c)
    while dense.sample().rho < 0.82:
        dense.step(200)
    dense.set_wall_speed(0.0)
    dense.step(20000)
    dense.set_wall_speed(cfg.v_c)
    return cfg, dilute, dense


def time_steps(sim, steps: int) -> float:
    """Seconds for ``steps`` steps with protocol-rate sampling."""
    rho0 = sim.rho_at_step(sim.step_count)
    per_sample = 1  # steps per d_rho_sample of wall travel at this density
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
    """Median ns per particle-step over ``reps`` runs, each from the same state."""
    import forcechain as fc

    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"fc_bench_state_{os.getpid()}.npz"
    sim.checkpoint(path)
    times = [time_steps(fc.Simulation.restore(path), steps) for _ in range(reps)]
    path.unlink()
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


def default_lammps_script() -> str:
    """../shared/bench/lammps/run.sh next to the working directory or the checkout."""
    rel = Path("shared/bench/lammps/run.sh")
    for base in (Path.cwd().parent, Path.cwd(), Path(__file__).resolve().parents[3]):
        if (base / rel).is_file():
            return str(base / rel)
    return ""


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", default=os.environ.get("OMP_NUM_THREADS", "1"))
    ap.add_argument("--lammps", default=default_lammps_script(), help="LAMMPS runner script")
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--sizes", default="", help="comma-separated N for a dense scaling table")
    args = ap.parse_args(argv)
    if os.environ.get("OMP_NUM_THREADS") != args.threads:  # OpenMP reads it at start-up
        os.environ["OMP_NUM_THREADS"] = args.threads
        argv = sys.argv[1:] if argv is None else argv
        os.execv(sys.executable, [sys.executable, "-m", "forcechain.bench", *argv])

    import forcechain as fc

    print(
        f"forcechain {fc.__version__}, OMP_NUM_THREADS={args.threads}, "
        f"{args.steps} steps x {args.reps} reps (median)"
    )
    ours: dict[tuple[str, str], float] = {}
    states = {}
    for integrator in ("gear", "verlet"):
        _, dilute, dense = reference_states(integrator=integrator)
        for case, sim in (("dilute", dilute), ("dense", dense)):
            ours[case, integrator] = measure(sim, args.steps, args.reps)
            states[case] = sim.sample()
    if not args.no_lammps and not args.lammps:
        print("LAMMPS runner not found (../shared/bench/lammps/run.sh); use --lammps PATH")
    use_lammps = not args.no_lammps and bool(args.lammps)
    peer = run_lammps(Path(args.lammps), args.steps, args.reps) if use_lammps else {}
    print(
        f"{'case':8s} {'rho':>6s} {'Z':>5s} {'integrator':>10s} {'forcechain ns':>14s} "
        f"{'LAMMPS ns':>10s} {'ratio':>6s}"
    )
    for (case, integrator), ns in ours.items():
        lmp = peer.get(f"lammps_{case}")
        ratio = f"{lmp / ns:6.2f}" if lmp else "     -"
        lmp_s = f"{lmp:10.1f}" if lmp else "         -"
        s = states[case]
        print(f"{case:8s} {s.rho:6.3f} {s.Z:5.2f} {integrator:>10s} {ns:14.2f} {lmp_s} {ratio}")
    if args.sizes:
        print(f"\ndense scaling ({args.threads} thread(s), Gear): N, ns per particle-step")
        for n in (int(v) for v in args.sizes.split(",")):
            _, _, d = reference_states(n)
            print(f"{n:6d} {measure(d, max(2000, args.steps * 2000 // n), args.reps):8.2f}")


if __name__ == "__main__":
    main()
