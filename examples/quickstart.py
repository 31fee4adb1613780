"""The Python API in one page: the README's example (one realization by hand, then an
ensemble run, read back, analysed, and the persistence of its force networks).

Cost: the ``demo`` preset with ``mu = 0.3``: one realization in this process and 4 in
worker processes, 20-50 s on two cores. ``--small`` or ``FORCECHAIN_EXAMPLE_SMALL=1`` shrinks it to
150 disks compressed 6x faster and 2 realizations: a few seconds, for CI.
Writes ``state.npz`` and ``runs/mu03/`` in the current directory.

Definitions: the samples and the contact list in docs/model.md, the analysis (rho_J,
rho_p, bootstrap, persistence diagrams) in docs/analysis.md, the run directory in
docs/file-format.md.
"""

import os
import sys

import forcechain as fc


def main() -> None:
    cfg = fc.Config.preset("demo").replace(mu=0.3)
    if os.environ.get("FORCECHAIN_EXAMPLE_SMALL") or "--small" in sys.argv:  # CI size
        cfg = cfg.replace(N=150, v_c=0.003, d_rho_sample=0.002, d_rho_snapshot=0.02, realizations=2)
    sim = fc.Simulation(cfg, seed=fc.realization_seed(cfg.seed, 0))
    for s in sim.compress():             # one Sample per rho grid point (docs/model.md#protocols)
        if s.snapshot is not None:
            print(s.rho, s.Z, s.F_star, s.Pi)
    c = sim.contacts()                   # i, j (walls -1..-4), fn, ft [m g], overlap, nx, ny
    sim.checkpoint("state.npz")          # atomic; Simulation.restore continues bit-identically

    # worker processes; raises fc.RealizationsFailed if any realization failed
    summary = fc.run(cfg, "runs/mu03", jobs=2)  # or any concurrent.futures executor, a Dask Client
    ens = fc.open("runs/mu03")
    Z = ens.samples("Z")                 # (R, S) array
    res = fc.analyze("runs/mu03")        # rho_J, rho_J_err, rho_p, rho_p_range, curves
    print(res.rho_J, res.rho_J_err, res.rho_p, res.rho_p_range, res.curves.P(1.0))
    print(res.rho_J_interval, res.rho_p_interval, res.warnings)  # bootstrap, flags

    from forcechain import topology      # persistent homology of force networks
    snap = ens.realizations[0]["snapshots"][-1]
    b0, b1 = topology.snapshot_diagrams(snap)  # (n, 2) birth, death [<f>]; also stored
    print(topology.total_persistence(b1), topology.betti_number(b0, 1.0))
    print(res.topology["topology_TP1"])  # mean over realizations at each snapshot rho


if __name__ == "__main__":  # worker processes import this file again: keep the guard
    main()
