"""Persistence diagrams of a packing's force network, before and after jamming.

The force network of a snapshot, filtered from the strongest force down (a disk enters
at its force f_i, a contact at |F_n|, a triangle at its weakest contact), gives two
diagrams with ``forcechain.topology``: beta0 (clusters: born at their strongest disk,
dying when they join a stronger one) and beta1 (loops: born when the contact closing
them enters, dying when triangles fill them), each point (birth, death) in units of
the mean per-disk force <f>. The script prints the total persistence TP0, TP1 and the
Betti numbers at F = 1 <f> of the first snapshot whose contact network spans and of
the last, with the bottleneck distance between them, and plots the four diagrams.

Definitions and choices (walls left out, classes alive at the end die at 0, the
``vertex`` option): docs/analysis.md, "Persistent homology of the force network". The
run directories store the same diagrams with every snapshot
(``snapshots/NNNN/persistence/b0, b1``: docs/file-format.md).

Cost: one ``demo`` realization of 500 disks in this process (5-10 s) and GUDHI on
two snapshots (a fraction of a second). ``--small`` (or ``FORCECHAIN_EXAMPLE_SMALL=1``):
150 disks compressed 6x faster, about a second, for CI.

    python examples/persistence.py [--small] [--out persistence.png]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402

import forcechain as fc  # noqa: E402
from forcechain import topology  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--small",
        action="store_true",
        default=os.environ.get("FORCECHAIN_EXAMPLE_SMALL", "") not in ("", "0"),
        help="CI size (also FORCECHAIN_EXAMPLE_SMALL=1)",
    )
    parser.add_argument("--out", type=Path, default=Path("persistence.png"), help="figure")
    args = parser.parse_args()
    cfg = fc.Config.preset("demo")
    if args.small:
        cfg = cfg.replace(N=150, v_c=0.003, d_rho_sample=0.002, d_rho_snapshot=0.02)
    sim = fc.Simulation(cfg, seed=fc.realization_seed(cfg.seed, 0))
    snaps = [s for s in sim.compress() if s.snapshot is not None]
    first = next(s for s in snaps if s.F_star >= 0)  # the network spans: near rho_p
    picks = [first, snaps[-1]]

    fig, axes = plt.subplots(1, 2, figsize=(9, 4.4))
    diagrams = []
    for s in picks:
        b0, b1 = topology.snapshot_diagrams(s.snapshot)  # (n, 2) birth, death [<f>]
        diagrams.append((b0, b1))
        print(
            f"rho = {s.rho:.3f}: Z = {s.Z:.2f}, F* = {s.F_star:.3f}; "
            f"beta0 {len(b0)} points, TP0 = {topology.total_persistence(b0):.2f}; "
            f"beta1 {len(b1)} points, TP1 = {topology.total_persistence(b1):.2f}; "
            f"Betti at F = 1: beta0 {topology.betti_number(b0, 1.0)}, "
            f"beta1 {topology.betti_number(b1, 1.0)}"
        )
    d_b0 = topology.bottleneck_distance(diagrams[0][0], diagrams[1][0])
    d_b1 = topology.bottleneck_distance(diagrams[0][1], diagrams[1][1])
    print(f"bottleneck distance between them: beta0 {d_b0:.3f}, beta1 {d_b1:.3f} [<f>]")

    top = max(float(d.max()) for pair in diagrams for d in pair if d.size) * 1.05
    for ax, (b0, b1), s in zip(axes, diagrams, picks, strict=True):
        ax.plot([0, top], [0, top], color="0.6", lw=0.8)  # birth = death
        ax.scatter(b0[:, 0], b0[:, 1], s=8, alpha=0.6, label=f"beta0 ({len(b0)})")
        ax.scatter(
            b1[:, 0], b1[:, 1], s=14, marker="^", color="tab:red", label=f"beta1 ({len(b1)})"
        )
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_aspect("equal")
        ax.set_xlabel("birth [<f>]")
        ax.set_ylabel("death [<f>]")
        ax.set_title(f"rho = {s.rho:.3f}, Z = {s.Z:.2f}")
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"Force-network persistence, {cfg.N} disks, mu = {cfg.mu:g}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
