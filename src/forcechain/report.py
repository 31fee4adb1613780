"""Running a study and writing its report (``forcechain study run`` / ``study report``).

A study directory holds one ordinary run directory per distinct ensemble point (points
with the same configuration, e.g. the reference system in the friction and rate
sweeps, share one), ``study.json`` (the study file, its scale, which address lives in
which directory, timings) and, after ``report``: ``table1.md``, ``table1.csv``,
``table1.tex``, ``figures/*.png|pdf`` and ``report.html``, one self-contained page
(images inline) that opens from the file system.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
import platform
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .analysis.ensemble import Analysis, analyze_ensemble, save_analysis
from .config import ConfigError
from .io.atomic import atomic_path
from .io.rundir import Ensemble, open_run
from .study import Study, parse_study, read_published

MANIFEST = "study.json"


def plan(study: Study, out: Path) -> tuple[list[tuple[Any, Path]], dict[str, str]]:
    """The distinct run directories and, per address, its directory (relative to out)."""
    runs = [(p.config, out / p.address) for p in study.distinct_points()]
    return runs, study.runs_as()


def measured_ns_per_particle_step(steps: int = 2000) -> float:
    """One thread, the reference system at its start: ns per particle-step here."""
    from .config import Config
    from .simulation import Simulation

    sim = Simulation(Config.preset("reference"), 1)
    sim.step(200)
    t0 = time.perf_counter()
    sim.step(steps)
    return (time.perf_counter() - t0) / (steps * sim.N) * 1e9


def cost_line(study: Study, ns: float) -> str:
    ps = study.particle_steps()
    hours = ps * ns * 1e-9 / 3600
    return (
        f"study {study.name!r} at scale {study.scale!r}: {len(study.points)} ensemble points, "
        f"{len(study.distinct_points())} distinct, "
        f"{ps:.3g} particle-steps of compression (relaxations not counted); at {ns:.1f} ns "
        f"per particle-step (measured now, one thread, dilute start: dense packings cost "
        f"about twice that) that is {hours:.3g} core-hours or more"
    )


def write_manifest(out: Path, study: Study, where: dict[str, str], extra: dict[str, Any]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    old = json.loads((out / MANIFEST).read_text()) if (out / MANIFEST).is_file() else {}
    data = {
        "invocations": old.get("invocations", []),
        "name": study.name,
        "title": study.title,
        "scale": study.scale,
        "scale_description": study.scale_description,
        "study_toml": study.text,
        "directories": where,
        "published": study.published,
        "published_source": study.published_source,
        "version": __version__,
        **extra,
    }
    with atomic_path(out / MANIFEST) as tmp:
        tmp.write_text(json.dumps(data, indent=1))


def record_invocation(out: Path, entry: dict[str, Any]) -> None:
    """Append one ``study run``'s start, wall time and workers to the manifest (several
    runs may share a study directory, or resume it)."""
    data = read_manifest(out)
    data.setdefault("invocations", []).append(entry)
    with atomic_path(out / MANIFEST) as tmp:
        tmp.write_text(json.dumps(data, indent=1))


def read_manifest(out: Path) -> dict[str, Any]:
    path = out / MANIFEST
    if not path.is_file():
        raise ConfigError("directory", f"{out} is not a study directory (no {MANIFEST})")
    return json.loads(path.read_text())


def study_from_manifest(out: Path) -> tuple[Study, dict[str, str], dict[str, Any]]:
    """The study as it was run (its text, kept in the manifest), its directories, the
    manifest."""
    m = read_manifest(out)
    if "published" in m:
        kept = (m["published"], m.get("published_source", ""))
        study = parse_study(m["name"], m["study_toml"], out, m["scale"], published=kept)
    else:  # a study directory written before studies shipped published values
        try:
            study = parse_study(m["name"], m["study_toml"], out, m["scale"])
        except ConfigError as err:
            if err.key != "published":
                raise
            study = parse_study(m["name"], m["study_toml"], out, m["scale"], published=({}, ""))
    return study, m["directories"], m


# ---------------------------------------------------------------------- the report


def _fmt(x: float, nd: int = 4) -> str:
    return f"{x:.{nd}f}" if isinstance(x, float) and math.isfinite(x) else "-"


def table_rows(study: Study, results: dict[str, Analysis], refs: list[str]) -> list[dict[str, Any]]:
    rows = []
    for ref in refs:
        for p in study.ensemble_points(ref):
            res = results[p.address]
            lo, hi = res.rho_p_range
            rows.append(
                {
                    "ensemble": p.address,
                    "R": res.R,
                    "rho_J": res.rho_J,
                    "rho_J_err": res.rho_J_err,
                    "rho_p": res.rho_p,
                    "rho_p_lo": lo,
                    "rho_p_hi": hi,
                    "rho_J_minus_rho_p": res.rho_J - res.rho_p,
                    **_intervals(res),
                    "flags": "; ".join(res.warnings),
                }
            )
    return rows


def _intervals(res: Analysis) -> dict[str, float]:
    """The bootstrap intervals (analysis/bootstrap.py) as four columns."""
    nan = (math.nan, math.nan)
    j = res.rho_J_interval.as_list() if res.rho_J_interval else nan
    p = res.rho_p_interval.as_list() if res.rho_p_interval else nan
    return {"rho_J_ci_lo": j[0], "rho_J_ci_hi": j[1], "rho_p_ci_lo": p[0], "rho_p_ci_hi": p[1]}


def read_compare(path: Path) -> dict[str, dict[str, float]]:
    """User reference values (``study report --compare``): a CSV with columns ensemble,
    rho_J, rho_p (either may be empty); one row per ensemble address of the study."""
    return read_published(path, "compare")


def table_text(
    rows: list[dict[str, Any]], compare: dict[str, dict[str, float]] | None, scale: str
) -> tuple[str, str, str]:
    """Table I as Markdown, CSV and LaTeX."""
    cmp_cols = compare is not None
    head = [
        "ensemble",
        "R",
        "rho_J ± err",
        "rho_J 95 % CI",
        "rho_p [range]",
        "rho_p 95 % CI",
        "rho_J - rho_p",
    ]
    if cmp_cols:
        head += ["rho_J (ref)", "Δ rho_J", "rho_p (ref)", "Δ rho_p"]
    head += ["flags"]
    md = [f"Table I ({scale})", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    tex = [
        f"% Table I ({scale}), forcechain {__version__}",
        "\\begin{tabular}{l r c c c c r" + (" r r r r" if cmp_cols else "") + " l}",
        "\\hline",
        " & ".join(
            h.replace("rho", "$\\rho$").replace("±", "$\\pm$").replace("Δ", "$\\Delta$")
            for h in head
        )
        + " \\\\",
        "\\hline",
    ]
    buf = io.StringIO()
    w = csv.writer(buf)
    csv_head = list(rows[0]) if rows else []
    if cmp_cols:
        csv_head += ["rho_J_ref", "d_rho_J", "rho_p_ref", "d_rho_p"]
    w.writerow(csv_head)
    for r in rows:
        cells = [
            r["ensemble"],
            str(r["R"]),
            f"{_fmt(r['rho_J'])} ± {_fmt(r['rho_J_err'])}",
            f"[{_fmt(r['rho_J_ci_lo'])}, {_fmt(r['rho_J_ci_hi'])}]",
            f"{_fmt(r['rho_p'])} [{_fmt(r['rho_p_lo'])}, {_fmt(r['rho_p_hi'])}]",
            f"[{_fmt(r['rho_p_ci_lo'])}, {_fmt(r['rho_p_ci_hi'])}]",
            _fmt(r["rho_J_minus_rho_p"]),
        ]
        extra: list[float] = []
        if cmp_cols:
            ref = (compare or {}).get(r["ensemble"], {})
            rj, rp = ref.get("rho_J", math.nan), ref.get("rho_p", math.nan)
            extra = [rj, r["rho_J"] - rj, rp, r["rho_p"] - rp]
            cells += [_fmt(x) for x in extra]
        cells.append(f"⚠ {r['flags']}" if r["flags"] else "")
        md.append("| " + " | ".join(cells) + " |")
        tex.append(
            " & ".join(c.replace("±", "$\\pm$").replace("_", "\\_") for c in cells) + " \\\\"
        )
        w.writerow([*r.values(), *extra])
    tex += ["\\hline", "\\end{tabular}"]
    return "\n".join(md) + "\n", buf.getvalue(), "\n".join(tex) + "\n"


def _machine() -> str:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.node()}: {cpu}, {platform.system()} {platform.release()}"


def _engine_seconds(ens: Ensemble) -> float:
    """Engine time of a run directory's complete realizations [s]."""
    return float(
        sum(float(r["attrs"].get("engine_seconds", 0.0)) for r in ens.realizations.values())
    )


#: under each figure of the report: what it shows and how to read it
WHAT = {
    "network": "One realization's force network. Left: every contact, its colour and width "
    "the normal force relative to the mean; triangles mark wall contacts, open circles "
    "rattlers. Right: the disks carrying more than F times the mean force and the contacts "
    "between them; the spanning cluster (if any) in its own colour.",
    "percolation": "P(rho, F), the fraction of realizations whose disks above F span the "
    "box, with F_p where it is one half; and F_p with Z against rho.",
    "pc_z": "The contact-percolation probability P_c and the coordination number Z of each "
    "ensemble; dashed rho_p (its [0.4, 0.6] range shaded), dotted rho_J.",
    "curves": "P_c and Z of every ensemble on one axis: how the rate moves percolation "
    "(left) and jamming (right).",
    "transitions": "rho_J and rho_p with 95 % bootstrap intervals (rho_p's [0.4, 0.6] range "
    "shaded) and their difference against the swept parameter; open grey symbols are the "
    "published values.",
    "size": "rho_J and rho_p against the box side L, at fixed wall speed and at fixed strain rate.",
    "anisotropy": "The stress anisotropy of each system: hatched where it is undefined (no "
    "contacts), shaded below jamming, where transient contacts make it fluctuate.",
    "angles": "Polar histograms of the contact directions below and above jamming.",
    "cohesive": "The cohesive packing: P_c, the wall pressure and Z; with capillary bridges "
    "the network spans far below jamming.",
}


#: the report's section title of each figure kind drawn over several ensembles
SECTION_TITLE = {
    "pc_z": "Contact percolation and coordination",
    "curves": "Every rate on one axis",
    "anisotropy": "Stress anisotropy τ_a(ρ)",
    "angles": "Contact-angle distributions",
    "size": "ρ_p and ρ_J against the system size",
    "cohesive": "The cohesive relaxed system",
}


def make_report(
    out: Path,
    compare_csv: Path | None = None,
    formats: tuple[str, ...] = ("png", "pdf"),
    embed_dpi: float = 80.0,
) -> Path:
    """Analyse every run directory of the study in ``out``; write Table I, the figures and
    report.html (figures embedded at ``embed_dpi``, quantised to 256 colours, so that a
    smoke report stays under 1 MB; the files in figures/ keep the full resolution).
    Reference values: ``compare_csv`` if given, else the study's published values.
    Returns the report's path."""
    import matplotlib

    matplotlib.use("Agg")
    from .plot import figures
    from .plot import study as splot

    study, where, manifest = study_from_manifest(out)
    scale = study.scale_description or f"{study.scale} scale"
    if compare_csv:
        compare, compare_source = read_compare(compare_csv), str(compare_csv)
    else:
        compare, compare_source = (study.published or None), study.published_source
    # each run directory read once: its analysis (saved as `forcechain analyze` does),
    # its figures and its engine time all come from this one Ensemble
    ensembles: dict[str, Ensemble] = {}
    by_dir: dict[str, Analysis] = {}
    results: dict[str, Analysis] = {}
    for p in study.points:
        d = where[p.address]
        if d not in by_dir:
            ensembles[d] = open_run(out / d)
            by_dir[d] = analyze_ensemble(ensembles[d])
            save_analysis(by_dir[d])
        results[p.address] = by_dir[d]
    figdir = out / "figures"
    figdir.mkdir(exist_ok=True)
    figures.SCALE_LABEL["text"] = scale
    sections: list[tuple[str, list[Path], str, str]] = []  # (title, images, note, what)
    table_rows_: list[dict[str, Any]] = []
    table_paper = ""
    try:
        for n, fig in enumerate(study.figures):
            kind = fig["kind"]
            refs = fig.get("ensembles", [fig["ensemble"]] if "ensemble" in fig else [])
            name = figdir / f"{n:02d}_{kind}"
            if kind == "table":
                table_paper = fig.get("paper", "")
                table_rows_ = table_rows(study, results, refs)
                table_md, table_csv, table_tex = table_text(table_rows_, compare, scale)
                for ext, text in (("md", table_md), ("csv", table_csv), ("tex", table_tex)):
                    with atomic_path(out / f"table1.{ext}") as tmp:
                        tmp.write_text(text)
                continue
            n_before = len(sections)
            pts = [q for r in refs for q in study.ensemble_points(r)]
            runs = [(q.config, results[q.address]) for q in pts]
            addresses = ", ".join(q.address for q in pts)
            over_runs = {  # the kinds drawn from (Config, Analysis) pairs alone
                "pc_z": splot.pc_and_z,
                "curves": splot.curves_overlaid,
                "anisotropy": splot.anisotropy,
                "angles": splot.angles,
            }
            if kind in over_runs or kind in ("size", "cohesive", "transitions"):
                title = SECTION_TITLE.get(kind, "")
                if kind in over_runs:
                    files = over_runs[kind](runs, name, scale, formats)
                elif kind == "size":
                    sized = [
                        (float(q.config.L or math.nan), q.config.size_scaling, results[q.address])
                        for q in pts
                    ]
                    files = splot.size_scaling(sized, name, scale, formats)
                elif kind == "cohesive":
                    files = splot.cohesive(runs[0][0], runs[0][1], name, scale, formats)
                else:  # transitions
                    triples = [(q.address, q.config, results[q.address]) for q in pts]
                    files = splot.transitions(
                        triples, fig["x"], name, scale, formats, compare, compare_source
                    )
                    title = f"ρ_J and ρ_p against {'μ' if fig['x'] == 'mu' else fig['x']}"
                sections.append((title, files, addresses, WHAT[kind]))
            elif kind in ("network", "percolation"):
                q = pts[0]
                ens = ensembles[where[q.address]]
                res = results[q.address]
                if kind == "percolation":
                    made = figures.plot_run(ens, res, (), 1.0, formats)
                    files = []
                    for f in made:  # into the study's figures, named by the kind
                        if f.stem in ("P_rho_F", "Fp_Z"):
                            files.append(figdir / f"{name.name}_{f.name}")
                            shutil.copyfile(f, files[-1])
                    sections.append(("Force percolation P(ρ, F)", files, q.address, WHAT[kind]))
                else:
                    snaps = ens.realizations[min(ens.realizations)]["snapshots"]
                    if not snaps:
                        sections.append(("Force networks", [], f"{q.address}: no snapshots", ""))
                        continue
                    target = float(fig.get("rho_network", 0.9))
                    srho = np.array([s["rho"] for s in snaps])
                    snap = snaps[int(np.argmin(np.abs(srho - target)))]
                    # one figure, two panels: every contact (F = 0), disks above 1 <f>
                    files = figures.force_network(ens, res, snap, 1.0, name, formats)
                    title = f"Force networks at ρ = {snap['rho']:.3f}"
                    sections.append((title, files, q.address, WHAT[kind]))
            if fig.get("paper") and len(sections) > n_before:
                title, files, note, what = sections[-1]
                sections[-1] = (title, files, f"In the paper: {fig['paper']}. {note}", what)
    finally:
        figures.SCALE_LABEL["text"] = ""
    page = _html(
        study,
        manifest,
        results,
        where,
        ensembles,
        out,
        table_rows_,
        compare,
        compare_source,
        sections,
        scale,
        table_paper,
        embed_dpi,
    )
    page_path = out / "report.html"
    with atomic_path(page_path) as tmp:
        tmp.write_text(page)
    return page_path


def _img(path: Path, dpi: float, saved_dpi: float = 150.0) -> str:
    """``path`` (a PNG saved at ``saved_dpi``) inline, scaled to ``dpi`` and quantised to
    256 colours (the line art loses nothing visible; the page shrinks about fivefold)."""
    from PIL import Image

    with Image.open(path) as im:
        scale = min(1.0, dpi / saved_dpi)
        small = im.convert("RGB").resize(
            (max(1, round(im.width * scale)), max(1, round(im.height * scale))),
            Image.Resampling.LANCZOS,
        )
        buf = io.BytesIO()
        small.quantize(256, method=Image.Quantize.MEDIANCUT).save(buf, "PNG", optimize=True)
    data = base64.b64encode(buf.getvalue()).decode()
    return (
        f'<img alt="{html.escape(path.name)}" width="{small.width}" '
        f'src="data:image/png;base64,{data}">'
    )


#: a published value "agrees" within this (the paper gives three decimals) or inside our
#: 95 % interval (docs/validation/paper.md uses the same rule)
AGREE_WITHIN = 0.003

_CSS = (
    "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1200px;"
    "margin:2em auto;padding:0 1em;color:#222;line-height:1.45}"
    "h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ddd}"
    ".cite{background:#f3f6fa;border-left:4px solid #0072B2;padding:.6em 1em;margin:1em 0}"
    ".wide{overflow-x:auto}table{border-collapse:collapse;font-size:82%;margin:.5em 0}"
    "td,th{border-bottom:1px solid #e2e2e2;padding:4px 9px;text-align:right;white-space:nowrap}"
    "th{background:#f0f0f0;border-bottom:2px solid #bbb;position:sticky;top:0}"
    "td:first-child,th:first-child{text-align:left}tr:nth-child(even) td{background:#fafafa}"
    "td.agree{color:#00704a}td.differ{color:#b34700;font-weight:600}td.flag a{color:#8a5a00}"
    "figure{margin:1em 0}figcaption{font-size:90%;color:#444;max-width:900px}"
    "img{max-width:100%;height:auto;border:1px solid #ddd}.scale{color:#b00;font-weight:bold}"
    ".note{color:#555;font-size:90%}"
    "pre{background:#f6f6f6;padding:8px;overflow-x:auto;font-size:85%}"
)


def _verdict(ours: float, ci: tuple[float, float], ref: float) -> str:
    if not (math.isfinite(ours) and math.isfinite(ref)):
        return ""
    inside = math.isfinite(ci[0]) and ci[0] <= ref <= ci[1]
    return "agree" if abs(ours - ref) <= AGREE_WITHIN or inside else "differ"


def _table_html(
    rows: list[dict[str, Any]], compare: dict[str, dict[str, float]] | None, source: str
) -> list[str]:
    """Table I as a styled HTML table (ours with intervals; warnings as footnotes), then,
    when there are reference values, the rows that have them beside those values with
    the differences (green within AGREE_WITHIN or inside our interval, orange outside)."""
    e = html.escape
    head = [
        "ensemble",
        "R",
        "ρ<sub>J</sub> ± s.e.",
        "ρ<sub>J</sub> 95 % CI",
        "ρ<sub>p</sub> [0.4, 0.6 range]",
        "ρ<sub>p</sub> 95 % CI",
        "ρ<sub>J</sub> − ρ<sub>p</sub>",
        "",
    ]
    out = ["<div class='wide'><table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    notes: list[str] = []
    for r in rows:
        cells = [
            f"<td>{e(r['ensemble'])}</td>",
            f"<td>{r['R']}</td>",
            f"<td>{_fmt(r['rho_J'])} ± {_fmt(r['rho_J_err'])}</td>",
            f"<td>[{_fmt(r['rho_J_ci_lo'])}, {_fmt(r['rho_J_ci_hi'])}]</td>",
            f"<td>{_fmt(r['rho_p'])} [{_fmt(r['rho_p_lo'])}, {_fmt(r['rho_p_hi'])}]</td>",
            f"<td>[{_fmt(r['rho_p_ci_lo'])}, {_fmt(r['rho_p_ci_hi'])}]</td>",
            f"<td>{_fmt(r['rho_J_minus_rho_p'])}</td>",
        ]
        if r["flags"]:  # a footnote, so that one long warning does not stretch the table
            notes.append(r["flags"])
            cells.append(f"<td class='flag'><a href='#flag{len(notes)}'>⚠ {len(notes)}</a></td>")
        else:
            cells.append("<td></td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table></div>")
    if notes:
        out.append("<ol class='note'>")
        out += [f"<li id='flag{k}'>{e(n)}</li>" for k, n in enumerate(notes, 1)]
        out.append("</ol>")
    out.append("<p class='note'>Also table1.md, table1.csv, table1.tex.</p>")
    known = [r for r in rows if compare and r["ensemble"] in compare]
    if not known:
        return out
    out.append("<h3>Beside the published values</h3>")
    head = [
        "ensemble",
        "ρ<sub>J</sub> [95 % CI]",
        "published",
        "Δρ<sub>J</sub>",
        "ρ<sub>p</sub> [95 % CI]",
        "published",
        "Δρ<sub>p</sub>",
        "ρ<sub>J</sub> − ρ<sub>p</sub>",
        "published",
    ]
    out.append("<div class='wide'><table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>")
    for r in known:
        ref = (compare or {})[r["ensemble"]]
        rj, rp = ref.get("rho_J", math.nan), ref.get("rho_p", math.nan)
        vj = _verdict(r["rho_J"], (r["rho_J_ci_lo"], r["rho_J_ci_hi"]), rj)
        vp = _verdict(r["rho_p"], (r["rho_p_ci_lo"], r["rho_p_ci_hi"]), rp)
        cells = [
            f"<td>{e(r['ensemble'])}</td>",
            f"<td>{_fmt(r['rho_J'])} [{_fmt(r['rho_J_ci_lo'])}, {_fmt(r['rho_J_ci_hi'])}]</td>",
            f"<td>{_fmt(rj, 3)}</td>",
            f"<td class='{vj}'>{_signed(r['rho_J'] - rj)}</td>",
            f"<td>{_fmt(r['rho_p'])} [{_fmt(r['rho_p_ci_lo'])}, {_fmt(r['rho_p_ci_hi'])}]</td>",
            f"<td>{_fmt(rp, 3)}</td>",
            f"<td class='{vp}'>{_signed(r['rho_p'] - rp)}</td>",
            f"<td>{_signed(r['rho_J_minus_rho_p'])}</td>",
            f"<td>{_signed(rj - rp)}</td>",
        ]
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table></div>")
    out.append(
        f"<p class='note'>Published values: {e(source)}. Δ = ours − published; green: "
        f"within {AGREE_WITHIN} (the paper's three decimals) or inside our 95 % interval; "
        "orange: outside both.</p>"
    )
    return out


def _signed(x: float) -> str:
    return f"{x:+.4f}" if math.isfinite(x) else "-"


def _html(
    study: Study,
    manifest: dict[str, Any],
    results: dict[str, Analysis],
    where: dict[str, str],
    ensembles: dict[str, Ensemble],
    out: Path,
    rows: list[dict[str, Any]],
    compare: dict[str, dict[str, float]] | None,
    compare_source: str,
    sections: list[tuple[str, list[Path], str, str]],
    scale: str,
    table_paper: str = "",
    embed_dpi: float = 80.0,
) -> str:
    e = html.escape
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>{e(study.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{e(study.title)}</h1>",
    ]
    if study.reference:
        parts.append(
            f"<p class='cite'>Reproduces: <strong>{e(study.reference)}</strong>. Please cite "
            "it for the model and the protocols (see How to cite).</p>"
        )
    parts += [
        f"<p class='scale'>{e(scale)}</p>",
        f"<p class='note'>forcechain {e(__version__)}, NumPy {e(np.__version__)}, "
        f"Python {e(platform.python_version())}; machine: {e(_machine())}; "
        f"report written {e(time.strftime('%Y-%m-%d %H:%M'))}.</p>",
    ]
    if rows:
        parts.append("<h2>Table I</h2>")
        if table_paper:
            parts.append(f"<p>In the paper: {e(table_paper)}.</p>")
        parts += _table_html(rows, compare, compare_source)
    for title, files, note, what in sections:
        parts.append(f"<h2>{e(title)}</h2>")
        if note:
            parts.append(f"<p class='note'>{e(note)}</p>")
        images = [f for f in files if f.suffix == ".png"]
        for f in images:
            parts.append(f"<figure>{_img(f, embed_dpi)}</figure>")
        if what:
            parts.append(f"<figure><figcaption>{e(what)}</figcaption></figure>")
    parts.append("<h2>How to cite</h2>")
    if study.reference:
        parts.append(
            f"<p>The model and the protocols are those of {e(study.reference)}: please cite "
            "that paper for them.</p>"
        )
    parts.append(
        f"<p>The software: forcechain {e(__version__)}, the force-network analysis of slowly "
        "compressed 2D frictional packings (CITATION.cff in its repository; its "
        "documentation, docs/cite.md, gives BibTeX entries for both).</p>"
    )
    # ensembles: configuration, timings, stability guard
    parts.append(
        "<h2>Ensembles</h2><table><tr><th>ensemble</th><th>directory</th><th>R</th>"
        "<th>engine time [s]</th><th>damping-number warnings</th></tr>"
    )
    seen: dict[str, float] = {}
    for address, res in results.items():
        d = where[address]
        if d not in seen:
            seen[d] = _engine_seconds(ensembles[d])
        st = res.stability or {}
        over = st.get("damping_samples_over_bound") or 0
        warn = f"{over} samples over the bound ({st.get('integrator')})" if over else "none"
        parts.append(
            f"<tr><td>{e(address)}</td><td>{e(d)}</td><td>{res.R}</td>"
            f"<td>{seen[d]:.1f}</td><td>{e(warn)}</td></tr>"
        )
    parts.append("</table>")
    total = sum(seen.values())
    runs = manifest.get("invocations", [])
    invocations = "; ".join(
        f"started {r['started']}: {r['wall_seconds']:.0f} s wall on {r['workers']} worker(s)"
        for r in runs
    )
    parts.append(
        f"<p>Engine time in all ensembles: {total:.0f} s. study run invocations: "
        f"{e(invocations) if invocations else 'none recorded'}.</p>"
    )
    parts.append("<h2>Configurations</h2>")
    for d in sorted(seen):
        toml = e((out / d / "config.toml").read_text())
        parts.append(f"<details><summary>{e(d)}</summary><pre>{toml}</pre></details>")
    parts.append(f"<details><summary>the study file</summary><pre>{e(study.text)}</pre></details>")
    parts.append(
        "<script>window.addEventListener('load',function(){var im=document.images,ok=0;"
        "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}"
        "document.body.setAttribute('data-images',ok+'/'+im.length);});</script>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)
