"""ns per particle-step of the reference system beside LAMMPS; threads; N scaling.

Usage (``benchmarks/step_rate.py`` and ``forcechain bench`` run this):
    forcechain bench [--steps 20000] [--reps 3] [--sizes 500,2000,8000,18000]
                     [--thread-sizes 2000,18000] [--lammps DIR | --no-lammps]

Three tables, all from one invocation (the machine is noisy: compare within a run):
1. One thread, N = 2000 reference disks, the three integrators, beside LAMMPS
   (``benchmarks/lammps/run.sh`` of the checkout: Debian's LAMMPS, ``gran/hooke/history``,
   one rank, one thread; ``--lammps DIR`` points elsewhere); ratio = LAMMPS / forcechain.
   - dilute: the initial state (rho = 0.63);
   - dense: the state of ``in.prep_dense`` of those inputs (see ``dense_state``);
   - cohesive: the same preparation of the ``cohesive`` preset (capillary bridges,
     Verlet), which LAMMPS's ``gran/hooke/history`` has no counterpart for.
   The timed loop samples every observable at the protocol's rate (every d_rho_sample
   of wall travel, ~25000 steps near rho = 0.82) and at the end of each chunk, so the
   analysis is inside the numbers; its share of the time is printed.
2. Two threads on one realization against one thread (dense, N = 2000 and 18000), runs
   alternated, and whether the two end states are bit-identical.
3. Cost per particle-step against N (dense, one thread).
Medians of --reps runs, each from the same state. ns per particle-step = wall time /
(N x steps), wall disks not counted, as in the LAMMPS anchor.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

_DENSE_CACHE: dict[tuple[int, str], Any] = {}


def cpu_model() -> str:
    """The CPU's model name and core count (Linux /proc/cpuinfo, else platform)."""
    name = platform.processor() or platform.machine()
    try:
        text = Path("/proc/cpuinfo").read_text()
        m = re.search(r"^model name\s*:\s*(.+)$", text, re.M)
        if m:
            name = m.group(1).strip()
    except OSError:
        pass
    return f"{name}, {os.cpu_count()} logical CPUs"


def dense_state(n: int = 2000, preset: str = "reference"):
    """The dense state of ``benchmarks/lammps/in.prep_dense`` for ``n`` disks (of
    ``preset``'s packing: ``cohesive`` gives the wet one of benchmarks/HISTORY.md, with
    no LAMMPS counterpart).

    Rigid walls (LAMMPS's ``fix move linear``) at 200 v_0 to rho = 0.82, walls stopped,
    20000 steps of relaxation (contact history kept), then walls at v_0; prepared with
    the Verlet integrator, as LAMMPS integrates. Rigid walls matter: the packing holds
    Z ~ 3.4 (LAMMPS's state: 3.36); with homothetic walls it relaxes to Z ~ 1.1 (not
    jammed yet). Gear at dt = 0.02 does not keep it either: see docs/model.md (Gear
    stability), which is why every integrator is timed from this one state.
    """
    import forcechain as fc

    key = (n, preset)
    if key not in _DENSE_CACHE:
        cfg = fc.Config.preset(preset).replace(N=n, integrator="verlet", wall_motion="rigid")
        sim = fc.Simulation(cfg, fc.realization_seed(cfg.seed, 0))
        sim.set_wall_speed(200 * cfg.v_c)
        while sim.sample().rho < 0.82:
            sim.step(200)
        sim.set_wall_speed(0.0)
        sim.step(20000)
        sim.set_wall_speed(cfg.v_c)
        _DENSE_CACHE[key] = sim
    return _DENSE_CACHE[key]


def with_integrator(sim, integrator: str):
    """A copy of ``sim`` (positions, velocities, springs, walls) that continues with
    another integrator. The engine starts it as at the start of any run (Gear: r1 = v dt,
    r2 = a dt^2 / 2 from the current forces, r3 = r4 = 0) because the saved state holds
    no arrays of that integrator."""
    import forcechain as fc

    if sim.config.integrator == integrator:
        return sim
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "state.npz"
        sim.checkpoint(path)
        with np.load(path) as z:
            data = {k: z[k] for k in z.files}
        data["config_toml"] = np.array(sim.config.replace(integrator=integrator).to_toml())
        data["gear"], data["force"] = np.zeros(0), np.zeros(0)
        np.savez(path, **data)
        return fc.Simulation.restore(path)


def time_steps(sim, steps: int) -> tuple[float, float]:
    """Seconds for ``steps`` steps with protocol-rate sampling, and of those in sample()."""
    rho0 = sim.rho_at_step(sim.step_count)
    per_sample = 1  # steps per d_rho_sample of wall travel at this density
    while sim.rho_at_step(sim.step_count + per_sample) < rho0 + sim.config.d_rho_sample:
        per_sample *= 2
    sampling = 0.0
    start = time.perf_counter()
    done = 0
    while done < steps:
        chunk = min(per_sample, steps - done)
        sim.step(chunk)
        done += chunk
        t0 = time.perf_counter()
        sim.sample()
        sampling += time.perf_counter() - t0
    return time.perf_counter() - start, sampling


def _state_bytes(sim) -> bytes:
    from forcechain.simulation import state_arrays

    st = state_arrays(sim._sys.state())
    return b"".join(np.ascontiguousarray(v).tobytes() for k, v in sorted(st.items()) if k != "step")


def measure(
    sim, steps: int, reps: int, threads: tuple[int, ...] = (1,)
) -> dict[int, dict[str, Any]]:
    """Per thread count: median ns per particle-step over ``reps`` runs from the same
    state (thread counts alternated run by run), the sampling share, the end state."""
    import forcechain as fc
    from forcechain import _core

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "state.npz"
        sim.checkpoint(path)
        runs: dict[int, list[tuple[float, float]]] = {t: [] for t in threads}
        ends: dict[int, bytes] = {}
        before = _core.threads()
        try:
            for _ in range(reps):
                for t in threads:
                    _core.set_threads(t)
                    s = fc.Simulation.restore(path)
                    runs[t].append(time_steps(s, steps))
                    ends[t] = _state_bytes(s)
        finally:
            _core.set_threads(before)
    out = {}
    for t, rs in runs.items():
        total = statistics.median(r[0] for r in rs)
        out[t] = {
            "ns": total / (steps * sim.N) * 1e9,
            "sampling": statistics.median(r[1] / r[0] for r in rs),
            "state": ends[t],
        }
    return out


def run_lammps(script: Path, steps: int, reps: int) -> dict[str, float]:
    """Run the LAMMPS runner (LIGGGHTS off) and return its ns per atom-step by case."""
    env = dict(os.environ, NSTEPS=str(steps), REPS=str(reps), LIGGGHTS_BIN="")
    res = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True)
    if res.returncode != 0:
        print(f"LAMMPS run failed:\n{res.stderr[-2000:]}", file=sys.stderr)
        return {}
    return parse_lammps(res.stdout)


def parse_lammps(text: str) -> dict[str, float]:
    """``{"lammps_dense": ns, ...}`` from the runner's lines
    ``NAME N=... steps=... seconds=... ns_per_atom_step=...``."""
    out = {}
    for line in text.splitlines():
        m = re.match(r"(lammps_\w+)\s.*ns_per_atom_step=([\d.]+)", line)
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


#: Where the LAMMPS inputs and their runner live in a checkout of forcechain.
LAMMPS_RUNNER = Path("benchmarks") / "lammps" / "run.sh"


def default_lammps_script() -> str:
    """``benchmarks/lammps/run.sh`` of the checkout this package runs from (the first
    directory above this file that holds it), else of the working directory or one
    above it; "" when there is none (an installed wheel has no benchmarks/)."""
    here = Path(__file__).resolve().parent
    cwd = Path.cwd().resolve()
    for base in (*here.parents, cwd, *cwd.parents):
        if (base / LAMMPS_RUNNER).is_file():
            return str(base / LAMMPS_RUNNER)
    return ""


def lammps_script(path: str) -> str:
    """The runner that ``--lammps PATH`` names: PATH itself, or PATH/run.sh for a
    directory (such as ``benchmarks/lammps``); "" when neither is a file."""
    if not path:
        return ""
    p = Path(path).expanduser()
    if p.is_dir():
        p = p / "run.sh"
    return str(p) if p.is_file() else ""


def lammps_runner(given: str | None) -> tuple[str, str]:
    """The runner for ``--lammps`` (``None``: the default) and the line that says which,
    or how to name one ("" and that line when there is none)."""
    script = default_lammps_script() if given is None else lammps_script(given)
    if script:
        return script, f"LAMMPS runner: {script}"
    where = f"no {LAMMPS_RUNNER} found" if given is None else f"no run.sh at {given}"
    return "", (
        f"LAMMPS runner not found ({where}): pass --lammps DIR (the directory with run.sh) "
        "or --no-lammps; timing forcechain only"
    )


def _steps_for(n: int, steps: int) -> int:
    """The same work (steps x 2000 particle-steps) at any N, at least 500 steps."""
    return max(500, steps * 2000 // n)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="forcechain bench", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    ap.add_argument(
        "--steps", type=int, default=20000, help="steps at N = 2000 (same work at any N)"
    )
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument(
        "--lammps",
        default=None,
        metavar="DIR",
        help="the LAMMPS inputs: a directory with run.sh, or the run.sh itself\n"
        "(default: benchmarks/lammps of this checkout)",
    )
    ap.add_argument("--no-lammps", action="store_true", help="time forcechain only")
    ap.add_argument(
        "--sizes", default="500,2000,8000,18000", help="N of the scaling table ('' skips)"
    )
    ap.add_argument(
        "--thread-sizes", default="2000,18000", help="N of the threads table ('' skips)"
    )
    args = ap.parse_args(argv)

    import forcechain as fc
    from forcechain import _core

    print(f"forcechain {fc.__version__}; CPU: {cpu_model()}")
    print(
        f"contact kernel: {_core.kernel_instruction_set()}; {args.steps} steps at N = 2000, "
        f"median of {args.reps}"
    )
    script = ""
    if not args.no_lammps:
        script, note = lammps_runner(args.lammps)
        print(note)
    cfg = fc.Config.preset("reference")
    ours: dict[tuple[str, str], dict[str, Any]] = {}
    states = {}
    for integrator in ("verlet", "gear", "gear4"):
        dilute = fc.Simulation(cfg.replace(integrator=integrator), fc.realization_seed(cfg.seed, 0))
        dense = with_integrator(dense_state(2000), integrator)
        for case, sim in (("dilute", dilute), ("dense", dense)):
            ours[case, integrator] = measure(sim, args.steps, args.reps)[1]
            states[case] = sim.sample()
    wet = dense_state(2000, preset="cohesive")
    ours["cohesive", "verlet"] = measure(wet, args.steps, args.reps)[1]
    states["cohesive"] = wet.sample()
    peer = run_lammps(Path(script), args.steps, args.reps) if script else {}

    print("\n1. one thread, N = 2000 (ratio = LAMMPS / forcechain)")
    print(
        f"{'case':8s} {'rho':>6s} {'Z':>5s} {'integrator':>10s} {'forcechain ns':>14s} "
        f"{'LAMMPS ns':>10s} {'ratio':>6s} {'sampling':>9s}"
    )
    for (case, integrator), r in ours.items():
        lmp = peer.get(f"lammps_{case}")
        ratio = f"{lmp / r['ns']:6.2f}" if lmp else "     -"
        lmp_s = f"{lmp:10.1f}" if lmp else "         -"
        s = states[case]
        print(
            f"{case:8s} {s.rho:6.3f} {s.Z:5.2f} {integrator:>10s} {r['ns']:14.2f} {lmp_s} "
            f"{ratio} {100 * r['sampling']:8.2f}%"
        )

    if args.thread_sizes:
        print("\n2. threads on one realization (dense, Verlet; runs alternated)")
        head = ("N", "1 thread ns", "2 threads ns", "speed-up", "same bits")
        print(" ".join(f"{h:>{w}s}" for h, w in zip(head, (6, 12, 13, 9, 10), strict=True)))
        for n in (int(v) for v in args.thread_sizes.split(",")):
            by_threads = measure(
                dense_state(n), _steps_for(n, args.steps), args.reps, threads=(1, 2)
            )
            one, two = by_threads[1], by_threads[2]
            same = "yes" if one["state"] == two["state"] else "NO"
            speedup = one["ns"] / two["ns"]
            print(f"{n:6d} {one['ns']:12.2f} {two['ns']:13.2f} {speedup:8.2f}x {same:>10s}")

    if args.sizes:
        print("\n3. N scaling (dense, Verlet, one thread)")
        print(f"{'N':>6s} {'ns':>8s} {'/ N=2000':>9s}")
        rows = []
        for n in (int(v) for v in args.sizes.split(",")):
            rows.append((n, measure(dense_state(n), _steps_for(n, args.steps), args.reps)[1]["ns"]))
        ref = dict(rows).get(2000, rows[0][1])
        for n, ns in rows:
            print(f"{n:6d} {ns:8.2f} {ns / ref:9.2f}")


if __name__ == "__main__":
    main()
