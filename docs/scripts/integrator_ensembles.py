"""The reference ensemble under the three integrators (docs/validation.md, "Integrators").

Reads run directories of the reference preset made with, e.g.,

    forcechain run reference -R 4 --set integrator=verlet --out runs/int/verlet-dt0.02
    forcechain run reference -R 4 --set integrator=gear --set dt=0.01 --out runs/int/gear-dt0.01
    forcechain run reference -R 3 --set integrator=gear --out runs/int/gear-dt0.02
    forcechain run reference -R 3 --set integrator=gear4 --out runs/int/gear4-dt0.02

and writes into OUT (default docs/validation/integrators): table.md (rho_J ± err,
rho_p [range], Z at 0.82, 0.85, 0.90 with standard errors, the damping numbers against
the bound, and whether each agrees with the first directory within two standard
errors), each directory's summary.json, and damping_numbers.png (histograms of the
per-sample damping number of every directory that has it, with each bound).

    python docs/scripts/integrator_ensembles.py DIR [DIR ...] [--out OUT]
"""

from __future__ import annotations

import argparse
import math
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import forcechain as fc  # noqa: E402

RHO = (0.82, 0.85, 0.90)


def z_at(result, rho: float) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    k = int(np.argmin(np.abs(result.curves.rho - rho)))
    return float(result.curves.mean["Z"][k]), float(result.curves.sem["Z"][k])


def agree(a: tuple[float, float], b: tuple[float, float]) -> str:
    """|a - b| against two combined standard errors."""
    diff, se = abs(a[0] - b[0]), math.hypot(a[1], b[1])
    if not math.isfinite(se) or se == 0:
        return f"{diff:.4f} (no error)"
    return f"{diff / se:.1f} se ({'yes' if diff <= 2 * se else 'NO'})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("docs/validation/integrators"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows, numbers = [], {}
    first = None
    for d in args.dirs:
        result = fc.analyze(d)
        ens = fc.open(d)
        cfg = ens.config
        label = f"{cfg.integrator}, dt = {cfg.dt:g}"
        shutil.copy(d / "summary.json", args.out / f"summary-{d.name}.json")
        secs = [float(r["attrs"]["engine_seconds"]) for r in ens.realizations.values()]
        z = [z_at(result, rho) for rho in RHO]
        J = (result.rho_J, result.rho_J_err)
        if first is None:
            first = (J, z)
        st = result.stability
        dn = "-"
        if st.get("damping_samples"):
            numbers[label] = (ens.samples("damping_number").ravel(), st["damping_bound"])
            dn = (
                f"max {st['damping_number_max']:.3f}, bound {st['damping_bound']:g}: "
                f"{100 * st['damping_fraction_over_bound']:.1f} % of samples over"
            )
        lo, hi = result.rho_p_range
        rows.append(
            f"| {label} | {result.R} | {J[0]:.4f} ± {J[1]:.4f} | {result.rho_p:.4f} "
            f"[{lo:.4f}, {hi:.4f}] | "
            + " | ".join(f"{m:.3f} ± {s:.3f}" for m, s in z)
            + f" | {agree(J, first[0])} | {agree(z[1], first[1][1])} | "
            f"{agree(z[2], first[1][2])} | {dn} | {np.median(secs) / 60:.1f} |"
        )
    head = (
        "| run | R | rho_J ± err | rho_p [range] | "
        + " | ".join(f"Z({r})" for r in RHO)
        + " | rho_J vs first | Z(0.85) vs first | Z(0.90) vs first | damping number |"
        " min per realization |\n|" + "---|" * 12
    )
    table = head + "\n" + "\n".join(rows) + "\n"
    (args.out / "table.md").write_text(table)
    print(table)
    if numbers:
        fig, ax = plt.subplots(figsize=(6.4, 3.8), constrained_layout=True)
        bins = np.linspace(0, max(max(v.max(), b) for v, b in numbers.values()) * 1.05, 60)
        for (label, (values, bound)), color in zip(
            numbers.items(), ("C3", "C2", "C0", "C1"), strict=False
        ):
            ax.hist(values, bins=bins, histtype="step", color=color, lw=1.5, label=label)
            ax.axvline(bound, color=color, ls="--", lw=1)
        ax.set_xlabel("damping number dt λ_max per sample (dashed: the integrator's bound)")
        ax.set_ylabel("samples")
        ax.set_yscale("log")
        ax.legend(fontsize=8)
        ax.set_title("Reference ensemble, every sample of every realization", fontsize=10)
        fig.savefig(args.out / "damping_numbers.png", dpi=130)
        print(f"written: {args.out / 'damping_numbers.png'}")


if __name__ == "__main__":
    main()
