"""One ensemble from start to end: run, analyse, plot (what ``forcechain run demo`` does).

Shows: ``fc.run`` (worker processes; rerunning resumes an interrupted directory),
``fc.analyze`` (rho_J ± err, rho_p and its [0.4, 0.6] range, bootstrap intervals,
warnings; written to ``summary.json`` and ``ensemble.h5``) and ``forcechain.plot.plot_run``,
the function behind ``forcechain plot``, which writes every figure into ``DIR/figures/``.

Cost: the ``demo`` preset (4 realizations of 500 disks, 48 s of engine time) takes
15-40 s on two cores (free or shared with other work) with the analysis, and the
figures about 5 s more. ``--small`` (or ``FORCECHAIN_EXAMPLE_SMALL=1``) runs 3
realizations of 150 disks compressed 6x faster, sampled every 0.002: a few seconds, for
CI; its rho_J sits lower (faster compression jams earlier), a smoke test only.

Definitions: rho_J (the inflection of Z(rho)), rho_p (isotonic fit of P_c), the
bootstrap and the figures are in docs/analysis.md; the model and its units in
docs/model.md; the run directory in docs/file-format.md.

    python examples/ensemble.py [--small] [--out DIR] [--jobs 2]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import forcechain as fc
from forcechain.plot import plot_run


def config(small: bool) -> fc.Config:
    cfg = fc.Config.preset("demo")
    if small:  # CI size: seconds, not minutes
        cfg = cfg.replace(N=150, v_c=0.003, d_rho_sample=0.002, d_rho_snapshot=0.02, realizations=3)
    return cfg


def fmt(x: float) -> str:
    return f"{x:.4f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--small",
        action="store_true",
        default=os.environ.get("FORCECHAIN_EXAMPLE_SMALL", "") not in ("", "0"),
        help="CI size (also FORCECHAIN_EXAMPLE_SMALL=1)",
    )
    parser.add_argument("--out", type=Path, default=None, help="run directory")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = parser.parse_args()
    cfg = config(args.small)
    name = "example-ensemble-small" if args.small else "example-ensemble"
    out = args.out or Path("runs") / name

    print(f"running {cfg.realizations} realizations of {cfg.N} disks into {out}")
    summary = fc.run(cfg, out, jobs=args.jobs)
    print(f"  {summary.wall_seconds:.1f} s wall, {summary.engine_seconds:.1f} s engine")

    res = fc.analyze(out)  # also writes summary.json and ensemble.h5
    lo, hi = res.rho_p_range
    print(f"rho_J = {fmt(res.rho_J)} ± {fmt(res.rho_J_err)}  (R = {res.R}, {res.jamming_method})")
    print(f"rho_p = {fmt(res.rho_p)}  range [0.4, 0.6]: [{fmt(lo)}, {fmt(hi)}]")
    if res.rho_J_interval is not None and res.rho_p_interval is not None:
        ij, ip = res.rho_J_interval, res.rho_p_interval
        print(
            f"{100 * ij.level:.0f} % bootstrap intervals: rho_J [{fmt(ij.low)}, {fmt(ij.high)}], "
            f"rho_p [{fmt(ip.low)}, {fmt(ip.high)}]"
        )
    for warning in res.warnings:
        print(f"warning: {warning}")

    files = plot_run(fc.open(out), res)  # the figures of `forcechain plot DIR`
    names = ", ".join(f.stem for f in files[:4])
    print(f"{len(files)} figures in {out / 'figures'}: {names}, ...")


if __name__ == "__main__":  # worker processes import this file again: keep the guard
    main()
