"""Our Table I beside the paper's (docs/validation/paper.md).

Each row: ``LABEL@DIR`` (a run directory, whole or reduced), with the paper's values
where known (PAPER below; the four rows the project has them for). Prints Markdown:
ours with the 95 % bootstrap interval and R, the paper's, and the differences for rho_J,
rho_p and rho_J - rho_p; "agrees" when the difference is within 0.003 (the paper gives
three decimals from R = 20) or the paper's value lies inside our interval.

    python docs/scripts/paper_table.py reference@docs/validation/paper/reference ...
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from forcechain.analysis.ensemble import analyze

#: Kovalcinova, Goullet & Kondic, Phys. Rev. E 92, 032204 (2015), Table I: (rho_J, rho_p)
#: of the rows quoted in issue 30 (N = 2000, v_c = v_0 unless named)
PAPER = {
    "reference": (0.789, 0.776),
    "quasistatic": (0.798, 0.798),
    "r_p=0": (0.804, 0.786),
    "mu=0": (0.827, 0.815),
}
TOLERANCE = 0.003


def verdict(ours: float, interval: tuple[float, float], paper: float) -> str:
    if not (math.isfinite(ours) and math.isfinite(paper)):
        return ""
    inside = interval[0] <= paper <= interval[1]
    return "agrees" if abs(ours - paper) <= TOLERANCE or inside else "**differs**"


def row(label: str, directory: Path) -> str:
    res = analyze(directory, save=False)
    ij = res.rho_J_interval.as_list() if res.rho_J_interval else [math.nan] * 2
    ip = res.rho_p_interval.as_list() if res.rho_p_interval else [math.nan] * 2
    # "reference, v_c = 2 pi v_0" compares with the paper's "reference" row
    pj, pp = PAPER.get(label.split(",")[0].strip(), (math.nan, math.nan))

    def f(x: float) -> str:
        return f"{x:.4f}" if math.isfinite(x) else "-"

    def d(x: float) -> str:
        return f"{x:+.4f}" if math.isfinite(x) else "-"

    gap, pgap = res.rho_J - res.rho_p, pj - pp
    return (
        f"| {label} | {res.R} | {f(res.rho_J)} [{f(ij[0])}, {f(ij[1])}] | {f(pj)} | "
        f"{d(res.rho_J - pj)} {verdict(res.rho_J, (ij[0], ij[1]), pj)} | "
        f"{f(res.rho_p)} [{f(ip[0])}, {f(ip[1])}] | {f(pp)} | "
        f"{d(res.rho_p - pp)} {verdict(res.rho_p, (ip[0], ip[1]), pp)} | "
        f"{d(gap)} | {d(pgap)} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rows", nargs="+", metavar="LABEL@DIR")
    args = parser.parse_args()
    print(
        "| row | R | rho_J [95 % CI] | paper | Δ rho_J | rho_p [95 % CI] | paper | Δ rho_p "
        "| rho_J - rho_p | paper |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for item in args.rows:
        label, _, d = item.rpartition("@")
        print(row(label, Path(d)))


if __name__ == "__main__":
    main()
