"""The stationarity stop measured on the traced relaxations (issue 14): for every
relaxation traced to the 2000 tau_c limit (relaxation_decay.py, dry reference and
cohesive), when would "same contacts and |dE_el| <= tol E_el at two tests W apart" have
ended it, and how far are Z and Pi there from what the rest of the 2000 tau_c gives?

Z equal at both tests stands in for the same contact set (the traces store Z, not the
set; the engine compares the set itself, so it is stricter). Writes a markdown table.

    python docs/scripts/stationary_criterion.py [OUT.md]
"""

from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parents[1] / "validation" / "quasistatic"
TRACES = {
    "dry reference": "relaxation_traces.jsonl.gz",
    "cohesive": "cohesive_relaxation_traces.jsonl.gz",
}


def tests_at(trace: list[dict], W: float) -> dict[int, dict]:
    """The trace points on the test grid t = 0, W, 2W, ... [tau_c]."""
    return {round(p["t"]): p for p in trace if abs(p["t"] / W - round(p["t"] / W)) < 1e-9}


def first_stationary(points: dict[int, dict], W: int, tol: float) -> int | None:
    for t in sorted(points):
        a, b = points.get(t - W), points[t]
        if a is not None and a["Z"] == b["Z"] and abs(b["eel"] - a["eel"]) <= tol * abs(b["eel"]):
            return t
    return None


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "stationary_table.md"
    lines = [
        "| packings | W [tau_c] | tol | ended | median t [tau_c] | 90 % t | "
        "median / max abs(Pi - later mean)/Pi | median later std(Pi)/Pi | max Z range after |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, file in TRACES.items():
        recs = [json.loads(line) for line in gzip.open(HERE / file, "rt") if '"trace"' in line]
        limited = [r for r in recs if r["reason"] == 3]  # traced to the limit
        for W in (100, 200):
            for tol in (1e-2, 1e-3, 1e-4):
                hits, err, noise, zrange = [], [], [], []
                for r in limited:
                    pts = tests_at(r["trace"], W)
                    t = first_stationary(pts, W, tol)
                    if t is None:
                        continue
                    later = [pts[s] for s in sorted(pts) if s >= t]
                    pi = np.array([p["Pi"] for p in later])
                    z = np.array([p["Z"] for p in later])
                    hits.append(t)
                    err.append(abs(pts[t]["Pi"] - pi.mean()) / pi.mean())
                    noise.append(pi.std() / pi.mean())
                    zrange.append(z.max() - z.min())
                h = np.array(hits)
                lines.append(
                    f"| {name} | {W} | {tol:g} | {len(h)} of {len(limited)} | "
                    f"{np.median(h):.0f} | {np.percentile(h, 90):.0f} | "
                    f"{np.median(err):.1e} / {max(err):.1e} | {np.median(noise):.1e} | "
                    f"{max(zrange):.3f} |"
                )
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
