"""A friction sweep: one ensemble per value of mu through one pool of workers, and its
table of rho_J ± err, rho_p [range] and bootstrap intervals (what ``forcechain sweep``
and ``forcechain table`` do).

Shows: a sweep file read by ``forcechain.sweep.load_sweep`` (the format of the sweep
presets, e.g. ``forcechain presets`` lists ``friction``), every point run by
``forcechain.runner.run_many`` (one pool for all points, each point in its own
directory ``SWEEPDIR/mu=VALUE``, resumable like ``fc.run``), and
``forcechain.analysis.table.make_table`` (Markdown and CSV, one row per directory,
the swept keys as columns; it analyses each directory, writing its ``summary.json``).

Cost: the ``demo`` preset at mu = 0.1, 0.3, 0.5 with 4 realizations each, one to two
minutes on two cores. ``--small`` (or ``FORCECHAIN_EXAMPLE_SMALL=1``): mu = 0.1 and 0.5,
2 realizations of 150 disks compressed 6x faster: seconds, for CI.

Definitions: the table's columns in docs/analysis.md, mu and the contact law in
docs/model.md, the directories in docs/file-format.md.

    python examples/sweep.py [--small] [--out SWEEPDIR] [--jobs 2]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from forcechain.analysis.table import make_table
from forcechain.runner import run_many
from forcechain.sweep import load_sweep

FULL = """
base = "demo"
[sweep]
mu = [0.1, 0.3, 0.5]
"""

SMALL = """
base = "demo"
[set]
N = 150
v_c = 0.003
d_rho_sample = 0.002
d_rho_snapshot = 0.02
realizations = 2
[sweep]
mu = [0.1, 0.5]
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--small",
        action="store_true",
        default=os.environ.get("FORCECHAIN_EXAMPLE_SMALL", "") not in ("", "0"),
        help="CI size (also FORCECHAIN_EXAMPLE_SMALL=1)",
    )
    parser.add_argument("--out", type=Path, default=None, help="sweep directory")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = parser.parse_args()
    out = args.out or Path("runs") / ("example-sweep-small" if args.small else "example-sweep")
    out.mkdir(parents=True, exist_ok=True)

    sweep_file = out / "friction.toml"  # a sweep file as `forcechain sweep FILE` reads it
    sweep_file.write_text(SMALL if args.small else FULL)
    name, points = load_sweep(str(sweep_file))
    print(f"sweep {name!r}: " + ", ".join(p.name for p in points))

    summaries = run_many([(p.config, out / p.name) for p in points], jobs=args.jobs)
    for s in summaries:
        if s.failed or s.lost:  # fc.run raises RealizationsFailed; run_many reports
            raise SystemExit(f"{s.out}: realizations failed: {s.failed or s.lost}")
        print(f"  {s.out}: {len(s.completed) + len(s.skipped)} realizations")

    markdown, csv_text = make_table([out / p.name for p in points])
    (out / "table.md").write_text(markdown)
    (out / "table.csv").write_text(csv_text)
    print(markdown)
    print(f"written: {out / 'table.md'}, {out / 'table.csv'}")


if __name__ == "__main__":  # worker processes import this file again: keep the guard
    main()
