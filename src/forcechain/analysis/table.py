"""``forcechain table``: one row per configuration (SPEC §11)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..io.rundir import open_run
from .ensemble import analyze

COLUMNS = ["R", "rho_J", "rho_J_err", "rho_p", "rho_p_lo", "rho_p_hi", "rho_J_minus_rho_p"]


def make_table(dirs: list[Path]) -> tuple[str, str]:
    """Markdown and CSV text for the run directories ``dirs``; the swept parameters are
    the configuration keys whose values differ between them."""
    configs = [open_run(d).config for d in dirs]
    results = [analyze(d) for d in dirs]
    dicts = [c.to_dict() for c in configs]
    keys = sorted({k for d in dicts for k in d} - {"realizations", "seed"})
    swept = [k for k in keys if len({repr(d.get(k)) for d in dicts}) > 1]
    header = ["directory", *swept, *COLUMNS]
    rows = []
    for d, cfg, res in zip(dirs, dicts, results, strict=True):
        lo, hi = res.rho_p_range
        rows.append(
            [
                d.name,
                *[cfg.get(k, "") for k in swept],
                res.R,
                res.rho_J,
                res.rho_J_err,
                res.rho_p,
                lo,
                hi,
                res.rho_J - res.rho_p,
            ]
        )
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(header)
    writer.writerows(rows)
    md = [
        "| "
        + " | ".join(["directory", *swept, "R", "rho_J ± err", "rho_p [lo, hi]", "rho_J - rho_p"])
        + " |"
    ]
    md.append("|" + "---|" * (len(swept) + 5))
    for r in rows:
        name, params = r[0], r[1 : 1 + len(swept)]
        R, rj, rje, rp, lo, hi, diff = r[1 + len(swept) :]
        md.append(
            "| "
            + " | ".join(
                [
                    str(name),
                    *map(str, params),
                    str(R),
                    f"{rj:.4f} ± {rje:.4f}",
                    f"{rp:.4f} [{lo:.4f}, {hi:.4f}]",
                    f"{diff:+.4f}",
                ]
            )
            + " |"
        )
    return "\n".join(md) + "\n", buf.getvalue()
