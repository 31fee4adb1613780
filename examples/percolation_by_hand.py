"""The force-percolation threshold F* of a snapshot by hand, checked against the engine.

F* is the largest F for which the disks carrying more than F times the mean per-disk
force, ``{i : f_i > F <f>}``, still hold a cluster of touching disks that joins the left
wall to the right one (F*_x) or the bottom wall to the top one (F*_y); ``F* = max`` of
the two, and -1 where even the whole contact network does not span (docs/model.md,
"Observables"; docs/analysis.md for P(rho, F) = the fraction of realizations with
F* > F). It is a site percolation on the disks' forces f_i, not on the contacts'
forces. The engine computes it exactly (union-find over the disks sorted by force);
here a brute-force scan over a grid of F with scipy.sparse.csgraph finds the last
grid value whose network still spans, which must lie within one grid step below the
engine's value; ``forcechain.analysis.network.spanning_disks`` (the rule the figures
use, reading files) must agree at the grid values on either side.

Cost: one realization of 500 disks in this process (5-10 s) and a scan over every
snapshot. ``--small`` (or ``FORCECHAIN_EXAMPLE_SMALL=1``): 150 disks compressed 6x
faster, about a second. Contacts and walls (j = -1 left, -2 right, -3 bottom,
-4 top) as in docs/file-format.md.

    python examples/percolation_by_hand.py [--small] [--step 0.01]
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import forcechain as fc
from forcechain.analysis.network import spanning_disks

LEFT, RIGHT, BOTTOM, TOP = -1, -2, -3, -4


def spans(members: np.ndarray, i: np.ndarray, j: np.ndarray, a: int, b: int) -> bool:
    """Does a cluster of ``members`` (touching interior disks) touch both walls a, b?"""
    n = members.size
    inner = (j >= 0) & members[i] & members[np.maximum(j, 0)]
    graph = coo_matrix((np.ones(inner.sum()), (i[inner], j[inner])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    at_a = set(label[i[(j == a) & members[i]]].tolist())
    at_b = set(label[i[(j == b) & members[i]]].tolist())
    return bool(at_a & at_b)


def threshold_by_scan(snap: fc.Snapshot, a: int, b: int, step: float) -> float:
    """The largest F on the grid 0, step, 2 step, ... at which {f_i > F <f>} spans
    from wall a to wall b; -1 if not even F = 0 spans."""
    f, c = snap.f, snap.contacts
    mean = f.mean()
    last = -1.0
    if mean == 0:  # no contacts at all (the initial state)
        return last
    for F in np.arange(0.0, f.max() / mean + step, step):
        if not spans(f > F * mean, c.i, c.j, a, b):  # spanning only shrinks with F
            break
        last = float(F)
    return last


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--small",
        action="store_true",
        default=os.environ.get("FORCECHAIN_EXAMPLE_SMALL", "") not in ("", "0"),
        help="CI size (also FORCECHAIN_EXAMPLE_SMALL=1)",
    )
    parser.add_argument("--step", type=float, default=0.01, help="grid step in F [<f>]")
    args = parser.parse_args()
    cfg = fc.Config.preset("demo")
    if args.small:
        cfg = cfg.replace(N=150, v_c=0.003, d_rho_sample=0.002, d_rho_snapshot=0.02)
    sim = fc.Simulation(cfg, seed=fc.realization_seed(cfg.seed, 0))

    print(f"{'rho':>6} {'F*_x hand':>10} {'engine':>8} {'F*_y hand':>10} {'engine':>8}")
    checked = spanning = 0
    for s in sim.compress():
        if s.snapshot is None:
            continue
        hand_x = threshold_by_scan(s.snapshot, LEFT, RIGHT, args.step)
        hand_y = threshold_by_scan(s.snapshot, BOTTOM, TOP, args.step)
        print(f"{s.rho:6.3f} {hand_x:10.2f} {s.F_star_x:8.4f} {hand_y:10.2f} {s.F_star_y:8.4f}")
        for hand, exact in ((hand_x, s.F_star_x), (hand_y, s.F_star_y)):
            if exact < 0:  # the contact network does not span: no F works
                assert hand == -1.0, (s.rho, hand, exact)
            else:  # the scan stops within one step below the exact threshold
                assert 0.0 < exact - hand <= args.step + 1e-9, (s.rho, hand, exact)
                spanning += 1
        # the analysis's own rule (analysis/network.py, used by the figures) agrees:
        # at F = the hand threshold some cluster spans, one step above none does
        hand, snap = max(hand_x, hand_y), s.snapshot
        assert hand == -1.0 or hand <= s.F_star < hand + args.step + 1e-9
        if hand >= 0:
            for F, expect in ((hand, True), (hand + args.step, False)):
                members = snap.f > F * snap.f.mean()
                assert spanning_disks(members, snap.contacts.i, snap.contacts.j).any() == expect
        checked += 1
    print(
        f"the scan (step {args.step:g} <f>) agrees with the engine's exact F* and "
        f"the analysis's spanning rule at all {checked} snapshots ({spanning} spanning "
        "directions)"
    )


if __name__ == "__main__":
    main()
