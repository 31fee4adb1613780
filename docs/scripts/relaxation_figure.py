"""Figure and table of the relaxation traces written by relaxation_decay.py (issue 14).

    python docs/scripts/relaxation_figure.py TRACES.jsonl OUT.png

(a) kinetic energy of the non-rattlers over the elastic energy against relaxation time,
for increments from rho_p to rho_end, with the rest threshold rest_ratio = 1e-8;
(b) kinetic energy per disk of all disks and of the rattlers alone, with the first
version's rest_energy = 1e-12. Prints, per candidate threshold, how many relaxations
reach it within 2000 tau_c and how long they take, and how much Z and Pi still change
from there to the end of the trace.
"""

from __future__ import annotations

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main() -> None:
    recs = [json.loads(line) for line in open(sys.argv[1])]
    full = [r for r in recs if r["relaxed"] and r["reason"] == 3]
    print(
        f"{len(full)} relaxations traced to the limit; "
        f"{sum(r['relaxed'] and r['reason'] == 1 for r in recs)} ended unspanned"
    )
    print(
        "| rest_ratio | reached | median t [tau_c] | 90 % t | max abs dZ after | max dPi/Pi after |"
    )
    print("|---|---|---|---|---|---|")
    for eps in (1e-7, 1e-8, 1e-9):
        ts, dz, dp = [], [], []
        for r in full:
            tr = r["trace"]
            hit = next((p for p in tr[1:] if p["ek_live"] < eps * p["eel"]), None)
            if hit is None:
                continue
            ts.append(hit["t"])
            dz.append(abs(hit["Z"] - tr[-1]["Z"]))
            dp.append(abs(hit["Pi"] / tr[-1]["Pi"] - 1))
        print(
            f"| {eps:.0e} | {len(ts)}/{len(full)} | {np.median(ts):.0f} | "
            f"{np.percentile(ts, 90):.0f} | {max(dz):.4f} | {max(dp):.1e} |"
        )
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    cmap = plt.get_cmap("viridis")
    rhos = np.array([r["rho"] for r in full])
    for r in full[:: max(1, len(full) // 12)]:
        tr = r["trace"][1:]
        t = np.array([p["t"] for p in tr])
        c = cmap((r["rho"] - rhos.min()) / max(float(np.ptp(rhos)), 1e-9))
        a.loglog(t, [p["ek_live"] / p["eel"] for p in tr], color=c, label=f"rho {r['rho']:.3f}")
        b.loglog(t, [p["ek"] for p in tr], color=c)
        b.loglog(t, [p["ek_rattlers"] for p in tr], color=c, ls=":")
    a.axhline(1e-8, color="k", ls="--", lw=1, label="rest_ratio = 1e-8")
    a.set_xlabel("relaxation time [tau_c]")
    a.set_ylabel("E_kin(non-rattlers) / E_el")
    a.set_title("(a) relaxing packings, walls stopped")
    a.legend(fontsize=7, ncol=2)
    b.axhline(1e-12, color="tab:red", ls="--", lw=1, label="old rest_energy = 1e-12")
    b.plot([], [], color="k", label="all disks")
    b.plot([], [], color="k", ls=":", label="rattlers only")
    b.set_xlabel("relaxation time [tau_c]")
    b.set_ylabel("kinetic energy per disk [m d^2 / tau_c^2]")
    b.set_title("(b) the rattlers keep the total above 1e-12")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
