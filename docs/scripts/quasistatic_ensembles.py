"""Tables and figures of the quasi-static ensembles of issue 14 from their run directories.

    python docs/scripts/quasistatic_ensembles.py OUTDIR [--tag TAG] NAME=RUNDIR [...]

Per ensemble: R, rho_p (per-realization mean ± standard error, and from P_c), rho_J ±
err, rho_J - rho_p, the share of relaxations that ended at rest / stationary / at the
time limit / unspanned, relaxation time, steps and engine seconds per realization.
Writes OUTDIR/table{TAG}.md, OUTDIR/NAME_summary.json (copied), OUTDIR/pi_z{TAG}.png (Pi
and Z against rho of every ensemble, rho_p and rho_J marked) and, for an ensemble named
``cohesive``, OUTDIR/cohesive.png (P_c with Z, Pi with Z).
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import forcechain as fc  # noqa: E402
from forcechain.plot import study as splot  # noqa: E402


def main() -> None:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    args = sys.argv[2:]
    tag = ""
    if args[:1] == ["--tag"]:
        tag, args = f"_{args[1]}", args[2:]
    runs = [arg.split("=", 1) for arg in args]
    lines = [
        "| ensemble | R | rho_p (mean ± se) | rho_p from P_c [range] | rho_J ± err "
        "| rho_J - rho_p | rest / stationary / limit / unspanned "
        "| relax time per realization [tau_c] "
        "| steps per realization | engine s per realization |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.3))
    for name, directory in runs:
        res = fc.analyze(directory)
        shutil.copyfile(Path(directory) / "summary.json", out / f"{name}_summary.json")
        reasons, relax, steps, secs = [], [], [], []
        for f in sorted(Path(directory).glob("realization_*.h5")):
            with h5py.File(f) as h5:
                r = h5["samples/relax_reason"][:]
                reasons.append(r)
                relax.append(float(h5["samples/relax_time"][:].sum()))
                steps.append(int(h5.attrs["steps"]))
                secs.append(float(h5.attrs["engine_seconds"]))
        r = np.concatenate(reasons)
        relaxed = np.count_nonzero(r > 0)
        share = " / ".join(
            f"{100 * np.count_nonzero(r == code) / max(relaxed, 1):.0f} %" for code in (2, 4, 3, 1)
        )
        lo, hi = res.rho_p_range
        mean = f"{res.rho_p_mean:.4f} ± {res.rho_p_err:.4f}" if res.rho_p_mean else "-"
        lines.append(
            f"| {name} | {res.R} | {mean} | {res.rho_p:.4f} [{lo:.4f}, {hi:.4f}] | "
            f"{res.rho_J:.4f} ± {res.rho_J_err:.4f} | {res.rho_J - res.rho_p:+.4f} | {share} | "
            f"{np.mean(relax):.0f} | {np.mean(steps):.3g} | {np.mean(secs):.0f} |"
        )
        c = res.curves
        for ax, key in zip(axes, ("Pi", "Z"), strict=True):
            (line,) = ax.plot(c.rho, c.mean[key], label=f"{name} (R = {res.R})")
            ax.fill_between(
                c.rho,
                c.mean[key] - c.sem[key],
                c.mean[key] + c.sem[key],
                color=line.get_color(),
                alpha=0.2,
            )
            ax.axvline(res.rho_J, color=line.get_color(), ls=":", lw=1)
            ax.axvline(res.rho_p, color=line.get_color(), ls="--", lw=1)
        if name == "cohesive":
            splot.cohesive(name, res, out / "cohesive", "", ("png",))
    axes[0].set_yscale("log")
    axes[0].set_ylim(1e-3, None)  # below jamming a relaxed packing carries no pressure
    axes[0].set_ylabel("wall pressure Pi [m g / d]")
    axes[1].set_ylabel("coordination number Z")
    for ax in axes:
        ax.set_xlabel("packing fraction rho")
        ax.legend(fontsize=8)
    axes[0].set_title("Pi (dashed: rho_p, dotted: rho_J)")
    axes[1].set_title("Z (dashed: rho_p, dotted: rho_J)")
    fig.tight_layout()
    fig.savefig(out / f"pi_z{tag}.png", dpi=130)
    text = "\n".join(lines) + "\n"
    (out / f"table{tag}.md").write_text(text)
    print(text)
    print(json.dumps({n: str(d) for n, d in runs}))


if __name__ == "__main__":
    main()
