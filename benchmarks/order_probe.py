"""Step cost of one state in several disk orders, interleaved (the probe behind the
engine's strip order, benchmarks/HISTORY.md "The disks in strip order").

Each order runs in a worker of its own: the checkpoint restored, its disks permuted
(every per-disk array, the integrator's arrays and the contact history re-indexed; a pair
whose indices swap gets its spring negated), the engine's own re-ordering off; then the
workers step in turns, chunks of --steps. Prints the listed pairs' index distance
|j - i| per order and ns per particle-step (min / q25 / median over the chunks).

    python benchmarks/order_probe.py /tmp/d18.h5 --orders own,strips1,snake1,morton1,shuffle

Orders: own (as stored), strips<h> (strips h d high, x within), snake<h> (strips,
alternate ones right to left), morton<h> (Morton order of h d cells), shuffle.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from ab_pair import interleave, quartiles, serve_chunks  # noqa: E402


def order_for(positions: np.ndarray, how: str) -> np.ndarray:
    """Entry p: the index of the disk that goes to place p."""
    n = len(positions)
    x, y = positions[:, 0], positions[:, 1]
    if how == "own":
        return np.arange(n)
    if how == "shuffle":
        return np.random.default_rng(1).permutation(n)
    for kind in ("strips", "snake", "morton"):
        if how.startswith(kind):
            h = float(how[len(kind) :] or 1.0)
            break
    else:
        raise SystemExit(f"order_probe: unknown order {how}")
    strip = np.floor((y - y.min()) / h).astype(np.int64)
    if kind == "strips":
        return np.lexsort((x, strip))
    if kind == "snake":
        return np.lexsort((np.where(strip % 2 == 0, x, -x), strip))
    col = np.floor((x - x.min()) / h).astype(np.int64)

    def spread_bits(v: np.ndarray) -> np.ndarray:
        v = v & 0xFFFF
        v = (v | (v << 8)) & 0x00FF00FF
        v = (v | (v << 4)) & 0x0F0F0F0F
        v = (v | (v << 2)) & 0x33333333
        return (v | (v << 1)) & 0x55555555

    return np.lexsort((x, spread_bits(col) | (spread_bits(strip) << 1)))


def worker(path: str, how: str) -> None:
    import forcechain as fc
    from forcechain import simulation as S

    sim = fc.Simulation.restore(path)
    st = S.state_arrays(sim._sys.state())
    n = sim.N
    order = order_for(sim.positions, how)
    place = np.empty(n, np.int64)
    place[order] = np.arange(n)
    new = dict(st)
    new["order"] = np.arange(n, dtype=np.int32)  # the permuted disks are the user's now
    for k in ("x", "y", "theta", "vx", "vy", "omega"):
        new[k] = st[k][order]
    for k, blocks in (("force", 3), ("gear", 12)):
        if len(st[k]) == blocks * n:
            new[k] = np.concatenate([b[order] for b in np.split(st[k], blocks)])
    wall = st["hist_wall"] != 0
    i = place[st["hist_i"]]
    j = np.where(wall, st["hist_j"], place[np.where(wall, 0, st["hist_j"])])
    xi = st["hist_xi"].reshape(-1, 2).copy()
    swap = ~wall & (i > j)
    i[swap], j[swap] = j[swap], i[swap]
    xi[swap] *= -1
    new["hist_i"], new["hist_j"], new["hist_xi"] = i, j, xi.ravel()
    params = S._system_params(sim.config, S._wall_params(sim.config, sim._L0, sim._center))
    params.reorder_every = 0  # this order, as long as the probe runs
    pos, vel = sim.positions[order], sim.velocities[order]
    engine = S.backends()[S.backend()](
        params,
        *(np.ascontiguousarray(a) for a in (pos[:, 0], pos[:, 1])),
        sim.diameters[order],
        sim.masses[order],
        *(np.ascontiguousarray(a) for a in (vel[:, 0], vel[:, 1])),
        np.ascontiguousarray(sim.angular_velocities[order]),
    )
    engine.set_state(S.state_from_arrays(new))
    sim._sys = engine
    pi, pj, _, _ = engine.neighbor_pairs()
    dist = np.abs(pj - pi)
    print(
        f"ready {np.median(dist):.0f} / {np.quantile(dist, 0.99):.0f} / {dist.max()}",
        flush=True,
    )
    serve_chunks(sim)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", help="a Simulation.checkpoint file")
    ap.add_argument("--orders", default="own,strips1,shuffle")
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--worker", metavar="ORDER", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.checkpoint, args.worker)
    orders = args.orders.split(",")
    procs = [
        subprocess.Popen(
            [sys.executable, __file__, args.checkpoint, "--worker", how],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=dict(os.environ),
        )
        for how in orders
    ]
    print("order: pairs' |j - i| median / q99 / max")
    for how, p in zip(orders, procs, strict=True):
        line = p.stdout.readline().split() if p.stdout else []
        if not line or line[0] != "ready":
            sys.exit(f"order_probe: the worker of {how} did not start")
        print(f"{how}: {' '.join(line[1:])}")
    times = interleave(procs, args.rounds, args.steps)
    print("ns per particle-step:")
    for how, t in zip(orders, times, strict=True):
        print(f"{how}: {quartiles(t)}")


if __name__ == "__main__":
    main()
