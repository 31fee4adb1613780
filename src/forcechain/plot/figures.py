"""Figures of one run directory (docs/guide.md, docs/figures.md), written to DIR/figures/.

Every figure stands on its own and is made in the package style (``style.py``): math
text for every symbol, units in brackets, a legend, and a caption with the configuration
simulated (N, R, mu, r_p, v_c, protocol, integrator, area; a study's scale last).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch

from ..analysis.ensemble import Analysis
from ..analysis.network import spanning_disks
from ..io.hdf5 import PERSISTENCE_KEYS
from ..io.rundir import Ensemble
from . import style
from .style import COLOR, LABEL, plt, styled

#: appended to every caption while set (a study's scale: "quick scale", see report.py)
SCALE_LABEL = {"text": ""}


def _finish(
    fig: Any, ens: Ensemble, result: Analysis, path: Path, formats: tuple[str, ...]
) -> list[Path]:
    style.add_caption(fig, style.caption(ens.config, result.R, SCALE_LABEL["text"]))
    return style.save(fig, path, formats)


def _mark(ax: Any, result: Analysis) -> None:
    """rho_p (dashed, its [0.4, 0.6] range shaded) and rho_J (dotted) on ``ax``."""
    if math.isfinite(result.rho_p):
        ax.axvline(
            result.rho_p,
            color=COLOR["rho_p"],
            ls="--",
            lw=1,
            label=rf"$\rho_p = {result.rho_p:.4f}$",
        )
        lo, hi = result.rho_p_range
        if math.isfinite(lo) and math.isfinite(hi):
            ax.axvspan(lo, hi, color=COLOR["rho_p"], alpha=0.12, lw=0)
    if math.isfinite(result.rho_J):
        ax.axvline(
            result.rho_J,
            color=COLOR["rho_J"],
            ls=":",
            lw=1.4,
            label=rf"$\rho_J = {result.rho_J:.4f} \pm {result.rho_J_err:.4f}$",
        )


def _walls_frame(ax: Any, walls: np.ndarray) -> None:
    """The wall disks in grey, the box's limits, equal aspect, axes in d."""
    ax.add_collection(
        PatchCollection([Circle(w, 0.5) for w in walls], facecolor="0.6", edgecolor="none")
    )
    lo, hi = walls.min(axis=0) - 0.6, walls.max(axis=0) + 0.6
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(LABEL["x"])
    ax.set_ylabel(LABEL["y"])


def network_segments(snap: dict[str, Any]) -> dict[str, np.ndarray]:
    """A snapshot's contacts as segments: disk-disk from centre to centre, disk-wall from
    the disk's centre to its contact point on the wall (``pos_i - (d_i / 2) n``, n from
    the wall to the disk). Returns ``segments (C, 2, 2)`` [d], ``force (C,)`` |F_n| [m g],
    ``wall (C,)`` bool, ``i, j (C,)``."""
    pos, d = snap["positions"], snap["diameters"]
    i, j = np.asarray(snap["contacts/i"], int), np.asarray(snap["contacts/j"], int)
    normal = (
        np.column_stack([snap["contacts/nx"], snap["contacts/ny"]]) if len(i) else np.zeros((0, 2))
    )
    wall = j < 0
    end = np.where(wall[:, None], pos[i] - 0.5 * d[i][:, None] * normal, pos[np.maximum(j, 0)])
    return {
        "segments": np.stack([pos[i], end], axis=1) if len(i) else np.zeros((0, 2, 2)),
        "force": np.abs(np.asarray(snap["contacts/fn"], float)),
        "wall": wall,
        "i": i,
        "j": j,
    }


def rattlers(snap: dict[str, Any]) -> np.ndarray:
    """(N,) bool: disks with fewer than 2 contacts of any kind (the ``n_rattlers``
    observable's definition)."""
    n = len(snap["diameters"])
    i, j = np.asarray(snap["contacts/i"], int), np.asarray(snap["contacts/j"], int)
    count = np.bincount(i, minlength=n) + np.bincount(j[j >= 0], minlength=n)
    return count < 2


def force_scale(net: dict[str, np.ndarray]) -> float:
    """The mean |F_n| of ``net``'s contacts [m g] (network_segments), 1 without contacts
    or forces: the unit the figures' line widths and colours are in."""
    mean = float(net["force"].mean()) if len(net["force"]) else 0.0
    return mean if mean > 0 else 1.0


def _width(force: np.ndarray, scale: float) -> np.ndarray:
    """Line width [pt] of a contact carrying ``force``: 0.4 pt plus 1.2 pt per ``scale``
    (the mean contact force), at most 4 pt."""
    return np.minimum(0.4 + 1.2 * force / scale, 4.0)


def _black_contacts(ax: Any, net: dict[str, np.ndarray], mask: np.ndarray, scale: float) -> None:
    """The contacts of ``net`` selected by ``mask`` (C,) in black, sized by force."""
    ax.add_collection(
        LineCollection(
            list(net["segments"][mask]),
            linewidths=_width(net["force"][mask], scale),
            colors="black",
            capstyle="round",
        )
    )


@styled
def force_network(
    ens: Ensemble,
    result: Analysis,
    snap: dict[str, Any],
    threshold: float,
    path: Path,
    formats: tuple[str, ...],
) -> list[Path]:
    """One snapshot's force network in two panels. Left: every contact, coloured and
    sized by |F_n| / <|F_n|> (colour bar and a width key), wall contacts ending in a
    diamond at the wall, rattlers (fewer than 2 contacts) as open circles. Right: the
    disks with ``f_i > threshold <f>`` (the force-percolation criterion) and the
    contacts between them; their spanning cluster, if any, in a colour used for nothing
    else (style.SPANNING)."""
    pos, d, f = snap["positions"], snap["diameters"], snap["f"]
    walls = snap["wall_positions"]
    net = network_segments(snap)
    fmean = f.mean() if f.mean() > 0 else 1.0
    rel = f / fmean
    loose = rattlers(snap)
    fscale = force_scale(net)
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 5.0))

    # left: every contact by force
    ax = axes[0]
    _walls_frame(ax, walls)
    ax.add_collection(
        PatchCollection(
            [Circle(p, r / 2) for p, r, k in zip(pos, d, loose, strict=True) if not k],
            facecolor="0.9",
            edgecolor="0.75",
            linewidths=0.3,
        )
    )
    ax.add_collection(
        PatchCollection(
            [Circle(p, r / 2) for p, r, k in zip(pos, d, loose, strict=True) if k],
            facecolor="white",
            edgecolor="0.45",
            linewidths=0.6,
            linestyle="--",
        )
    )
    rel_force = net["force"] / fscale
    norm = Normalize(0, max(2.5, float(np.percentile(rel_force, 99))) if len(rel_force) else 2.5)
    lines = LineCollection(
        list(net["segments"]),
        linewidths=_width(net["force"], fscale),
        cmap=style.FORCE_CMAP,
        norm=norm,
        capstyle="round",
    )
    lines.set_array(rel_force)
    ax.add_collection(lines)
    tips = net["segments"][net["wall"], 1]
    ax.plot(tips[:, 0], tips[:, 1], "D", ms=2.5, color="0.15", ls="none")
    fig.colorbar(lines, ax=ax, shrink=0.85, pad=0.02, label=LABEL["fn_rel"])
    keys = [
        Line2D(
            [], [], color="0.3", lw=float(_width(np.array([w * fscale]), fscale)[0]), label=f"{w:g}"
        )
        for w in (0.5, 1.0, 2.0)
    ]
    keys += [
        Line2D([], [], marker="D", ms=3, color="0.15", ls="none", label="wall contact"),
        Line2D(
            [],
            [],
            marker="o",
            mfc="white",
            mec="0.45",
            ls="none",
            ms=6,
            label="rattler (< 2 contacts)",
        ),
    ]
    ax.legend(
        handles=keys,
        title=r"width: $|F_n| / \langle |F_n|\rangle$",
        loc="upper left",
        bbox_to_anchor=(0.0, -0.12),
        ncol=5,
        fontsize=7,
        title_fontsize=7,
        frameon=False,
        columnspacing=1.0,
        handlelength=1.6,
    )
    ax.set_title(rf"$\rho = {snap['rho']:.3f}$: all {len(net['force'])} contacts")

    # right: the disks above the threshold and their spanning cluster
    ax = axes[1]
    _walls_frame(ax, walls)
    keep = rel > threshold
    spanning = spanning_disks(keep, net["i"], net["j"])
    for mask, face in ((~keep, "0.93"), (keep & ~spanning, "0.55"), (spanning, style.SPANNING)):
        ax.add_collection(
            PatchCollection(
                [Circle(p, r / 2) for p, r, k in zip(pos, d, mask, strict=True) if k],
                facecolor=face,
                edgecolor="white" if face != "0.93" else "none",
                linewidths=0.3,
            )
        )
    both = ~net["wall"] & keep[net["i"]] & keep[np.maximum(net["j"], 0)]
    _black_contacts(ax, net, both, fscale)
    n_span = int(spanning.sum())
    handles = [
        Patch(facecolor="0.93", edgecolor="0.7", label=r"$f_i \leq F$"),
        Patch(facecolor="0.55", label=rf"$f_i > F$ ({int(keep.sum())} disks)"),
        Patch(
            facecolor=style.SPANNING,
            label=f"spanning cluster ({n_span} disks)" if n_span else "spanning cluster: none",
        ),
        Line2D([], [], color="black", lw=1.6, label="contacts between them"),
    ]
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(0.0, -0.12),
        ncol=2,
        fontsize=7,
        frameon=False,
    )
    ax.set_title(
        rf"$\rho = {snap['rho']:.3f}$: disks with $f_i > F = {threshold:g}\,\langle f\rangle$"
    )
    return _finish(fig, ens, result, path, formats)


def mobilization(snap: dict[str, Any], mu: float) -> np.ndarray:
    """(C,) the friction each contact mobilises, ``|F_t| / (mu |F_n|)`` in [0, 1] (1:
    sliding, the Coulomb cap reached); 0 where ``F_n = 0``."""
    fn = np.abs(np.asarray(snap["contacts/fn"], float))
    ft = np.abs(np.asarray(snap["contacts/ft"], float))
    out = np.zeros_like(fn)
    np.divide(ft, mu * fn, out=out, where=fn > 0)
    return np.minimum(out, 1.0)


#: a contact counts as sliding when it mobilises this much of its Coulomb cap (the
#: cap is reached exactly in the law; round-off leaves it a few ulp below)
SLIDING = 1 - 1e-9


@styled
def sliding_network(
    ens: Ensemble, result: Analysis, snap: dict[str, Any], path: Path, formats: tuple[str, ...]
) -> list[Path]:
    """The friction a snapshot's contacts mobilise, ``|F_t| / (mu |F_n|)``: contacts
    coloured by it (and sized by |F_n| as in force_network), the sliding ones (the
    Coulomb cap reached) drawn in black above the rest; beside it the distribution."""
    net = network_segments(snap)
    m = mobilization(snap, float(ens.config.mu))
    sliding = m >= SLIDING
    fscale = force_scale(net)
    fig, (ax, hist) = plt.subplots(1, 2, figsize=(10.0, 4.8), width_ratios=(1.25, 1.0))
    _walls_frame(ax, snap["wall_positions"])
    ax.add_collection(
        PatchCollection(
            [Circle(p, r / 2) for p, r in zip(snap["positions"], snap["diameters"], strict=True)],
            facecolor="0.93",
            edgecolor="none",
        )
    )
    lines = LineCollection(
        list(net["segments"][~sliding]),
        linewidths=_width(net["force"][~sliding], fscale),
        cmap="viridis",
        norm=Normalize(0, 1),
        capstyle="round",
    )
    lines.set_array(m[~sliding])
    ax.add_collection(lines)
    _black_contacts(ax, net, sliding, fscale)
    fig.colorbar(lines, ax=ax, shrink=0.85, pad=0.02, label=r"$|F_t| / (\mu |F_n|)$")
    ax.legend(
        handles=[Line2D([], [], color="black", lw=1.6, label=f"sliding ({int(sliding.sum())})")],
        loc="upper left",
        bbox_to_anchor=(0.0, -0.12),
        frameon=False,
    )
    ax.set_title(rf"$\rho = {snap['rho']:.3f}$: friction mobilised by each contact")
    hist.hist(m, bins=np.linspace(0, 1, 21), color=COLOR["rho_J"], alpha=0.8)
    hist.set_xlabel(r"$|F_t| / (\mu |F_n|)$")
    hist.set_ylabel("contacts")
    hist.set_title(
        f"{100 * sliding.mean():.1f} % of {len(m)} contacts sliding"
        + rf" ($\mu = {style.sci(float(ens.config.mu))}$)"
    )
    return _finish(fig, ens, result, path, formats)


@styled
def plot_run(
    ens: Ensemble,
    result: Analysis,
    rho_network: tuple[float, ...] = (),
    threshold: float = 1.0,
    formats: tuple[str, ...] = ("png",),
    realization: int | None = None,
) -> list[Path]:
    """Write every figure of one ensemble into DIR/figures/; returns the files."""
    figdir = ens.out / "figures"
    figdir.mkdir(exist_ok=True)
    c = result.curves
    rho = c.rho
    written: list[Path] = []

    # P(rho, F) map with F_p
    top = float(np.nanpercentile(c.F_star[c.F_star > 0], 99)) if np.any(c.F_star > 0) else 3.0
    F_grid = np.linspace(0, max(2.0, 1.1 * top), 200)
    P = c.P(F_grid)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    mesh = ax.pcolormesh(rho, F_grid, P, shading="auto", cmap="magma", vmin=0, vmax=1)
    ax.plot(rho, c.F_p, color="#56B4E9", lw=1.5, label=r"$F_p$ ($P = 0.5$)")
    fig.colorbar(mesh, ax=ax, label=r"$P(\rho, F)$: fraction of realizations spanning")
    ax.set_xlabel(LABEL["rho"])
    ax.set_ylabel(LABEL["F"])
    ax.set_ylim(0, F_grid[-1])
    ax.set_title("Force percolation probability")
    ax.legend(loc="upper left")
    written += _finish(fig, ens, result, figdir / "P_rho_F", formats)

    def twin(
        left: tuple[np.ndarray, str, str],
        title: str,
        name: str,
        left_err: np.ndarray | None = None,
        marks: bool = True,
    ) -> None:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        y, label, color = left
        ax.plot(rho, y, color=color, label=label.split(" [")[0])
        if left_err is not None:
            ax.fill_between(rho, y - left_err, y + left_err, color=color, alpha=0.25, lw=0)
        ax.set_xlabel(LABEL["rho"])
        ax.set_ylabel(label, color=color)
        ax2 = ax.twinx()
        z, zs = c.mean["Z"], c.sem["Z"]
        ax2.plot(rho, z, color=COLOR["Z"], lw=1, label=r"$Z$ (mean $\pm$ s.e.)")
        ax2.fill_between(rho, z - zs, z + zs, color=COLOR["Z"], alpha=0.15, lw=0)
        ax2.set_ylabel(LABEL["Z"])
        if marks:
            _mark(ax, result)
        lines = ax.get_legend_handles_labels()
        lines2 = ax2.get_legend_handles_labels()
        ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="upper left")
        ax.set_title(title)
        written.extend(_finish(fig, ens, result, figdir / name, formats))

    twin((c.F_p, LABEL["F_p"], COLOR["F_p"]), r"Percolation force $F_p$ and $Z$", "Fp_Z")
    twin((c.P_c, LABEL["P_c"], COLOR["rho_p"]), r"Contact percolation $P_c$ and $Z$", "Pc_Z")
    twin(
        (c.mean["Pi"], LABEL["Pi"], COLOR["Pi"]),
        r"Wall pressure $\Pi$ and $Z$",
        "Pi_Z",
        c.sem["Pi"],
    )
    written += anisotropy_figure(ens, result, figdir / "tau_a", formats)
    written += angles_figure(ens, result, figdir / "contact_angles", formats)

    # contact-number curves: fraction of disks with cn interior contacts
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    h = c.mean["contact_number_histogram"]
    frac = h / np.maximum(h.sum(axis=1, keepdims=True), 1)
    for cn in range(2, 7):
        ax.plot(rho, frac[:, cn], label=f"$c_n = {cn}$")
    _mark(ax, result)
    ax.set_xlabel(LABEL["rho"])
    ax.set_ylabel(r"fraction of disks with $c_n$ interior contacts")
    ax.set_title("Contact-number distribution")
    ax.legend(ncol=2)
    written += _finish(fig, ens, result, figdir / "contact_numbers", formats)

    # force networks of one realization at chosen rho
    k = realization if realization is not None else min(ens.realizations)
    snaps = ens.realizations[k]["snapshots"]
    if snaps:
        srho = np.array([s["rho"] for s in snaps])
        # default: the first snapshot at or above rho_p (the network once it spans; the
        # nearest one may be before percolation, e.g. the contact-free start when a
        # cohesive packing percolates in its first increment), and the last
        spans = srho >= result.rho_p if math.isfinite(result.rho_p) else np.zeros(len(srho), bool)
        first = srho[int(np.argmax(spans))] if spans.any() else srho[len(srho) // 2]
        for target in list(rho_network) or [first, srho[-1]]:
            snap = snaps[int(np.argmin(np.abs(srho - target)))]
            name = f"force_network_r{k}_rho{snap['rho']:.3f}"
            written += force_network(ens, result, snap, threshold, figdir / name, formats)
            if ens.config.mu > 0 and len(snap["contacts/fn"]):
                written += sliding_network(ens, result, snap, figdir / f"{name}_sliding", formats)
    if result.topology:
        written += topology_figures(ens, result, figdir, formats, rho_network)
    written += jamming_from_pressure(ens, result, figdir, formats)
    return written


def undefined_anisotropy(rho: np.ndarray, tau_a: np.ndarray, rho_J: float) -> dict[str, Any]:
    """Where ``tau_a`` (S,), the ensemble mean on the grid ``rho`` (S,), cannot be read:
    ``undefined`` (S,) bool where no realization has a contact (tau_a is NaN), and
    ``transient`` (S,) bool below ``rho_J``, where the stress is that of transient
    collisions and tau_a fluctuates between 0 and 1 from sample to sample."""
    undefined = ~np.isfinite(tau_a)
    transient = (rho < rho_J) & ~undefined if math.isfinite(rho_J) else np.zeros_like(undefined)
    return {"undefined": undefined, "transient": transient}


def _shade(ax: Any, rho: np.ndarray, mask: np.ndarray, **kw: Any) -> None:
    """axvspan over every run of True in ``mask`` (over the grid ``rho``), one legend entry."""
    if not mask.any():
        return
    step = float(np.median(np.diff(rho))) if len(rho) > 1 else 0.0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    label = kw.pop("label", None)
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(rho[a] - step / 2, rho[b - 1] + step / 2, label=label, **kw)
        label = None


def mark_anisotropy(ax: Any, rho: np.ndarray, tau_a: np.ndarray, rho_J: float) -> None:
    """Shade where tau_a is undefined (hatched) and where it is transient (below rho_J)."""
    where = undefined_anisotropy(rho, tau_a, rho_J)
    _shade(
        ax, rho, where["transient"], color="0.92", lw=0, label=r"below $\rho_J$: transient contacts"
    )
    _shade(
        ax,
        rho,
        where["undefined"],
        facecolor="none",
        edgecolor=COLOR["undefined"],
        hatch="///",
        lw=0,
        label=r"undefined: no contacts",
    )


def _anisotropy_limits(ax: Any, values: list[np.ndarray]) -> None:
    """y from min(0, data) to max(1, data) with a margin: tau_a > 1 (tension, cohesive
    packings) or < 0 stays visible instead of clipped at [0, 1]."""
    finite = np.concatenate([v[np.isfinite(v)] for v in values] + [np.array([0.0, 1.0])])
    lo, hi = float(finite.min()), float(finite.max())
    pad = 0.04 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)


@styled
def anisotropy_figure(
    ens: Ensemble, result: Analysis, path: Path, formats: tuple[str, ...]
) -> list[Path]:
    """tau_a(rho), mean +- s.e., with rho_p and rho_J and the regions where it cannot be
    read (mark_anisotropy)."""
    c = result.curves
    rho, y, e = c.rho, c.mean["tau_a"], c.sem["tau_a"]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    mark_anisotropy(ax, rho, y, result.rho_J)
    ax.plot(rho, y, color=COLOR["tau_a"], label=r"$\tau_a$ (mean $\pm$ s.e.)")
    ax.fill_between(rho, y - e, y + e, color=COLOR["tau_a"], alpha=0.25, lw=0)
    _mark(ax, result)
    _anisotropy_limits(ax, [y - e, y + e])
    ax.set_xlabel(LABEL["rho"])
    ax.set_ylabel(LABEL["tau_a"])
    ax.set_title("Stress anisotropy")
    ax.legend(loc="upper right")
    return _finish(fig, ens, result, path, formats)


def polar_histogram(ax: Any, h: np.ndarray, color: str = "#0072B2") -> None:
    """A contact-angle histogram (36 bins over [0, pi)) as a polar bar chart over
    [0, 2 pi) (each contact counted at phi and phi + pi), as fractions per 5 degrees;
    three radial ticks in boxes that stay readable over the bars."""
    edges = np.linspace(0, 2 * np.pi, 2 * len(h) + 1)
    total = h.sum()
    p = np.concatenate([h, h]) / (2 * total) if total > 0 else np.zeros(2 * len(h))
    ax.bar(
        edges[:-1],
        p,
        width=np.diff(edges),
        align="edge",
        color=color,
        alpha=0.75,
        edgecolor="white",
        lw=0.3,
    )
    top = float(p.max()) if p.max() > 0 else 1.0
    ticks = [top / 3, 2 * top / 3, top]
    ax.set_rticks(ticks)
    ax.set_yticklabels([f"{t:.3f}" for t in ticks])
    ax.set_rlabel_position(112.5)
    ax.tick_params(axis="y", labelsize=6)
    for label in ax.get_yticklabels():
        label.set_bbox({"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 0.8})
    ax.set_thetagrids(range(0, 360, 45), [f"{a}°" for a in range(0, 360, 45)], fontsize=7)


@styled
def angles_figure(
    ens: Ensemble, result: Analysis, path: Path, formats: tuple[str, ...]
) -> list[Path]:
    """Polar contact-angle distributions at rho_p (or mid-range) and at the end."""
    c = result.curves
    rho = c.rho
    hist = c.mean["angle_histogram"]
    mid = result.rho_p if math.isfinite(result.rho_p) else rho[len(rho) // 2]
    picks = [int(np.argmin(np.abs(rho - mid))), len(rho) - 1]
    fig, axes = plt.subplots(1, 2, subplot_kw={"projection": "polar"}, figsize=(8.4, 4.6))
    for ax, k in zip(axes, picks, strict=True):
        polar_histogram(ax, hist[k])
        ax.set_title(rf"$\rho = {rho[k]:.3f}$", pad=10)
    fig.suptitle(r"Contact-angle distribution: fraction of contacts per $5^\circ$ of $\phi$")
    return _finish(fig, ens, result, path, formats)


@styled
def jamming_from_pressure(
    ens: Ensemble, result: Analysis, figdir: Path, formats: tuple[str, ...]
) -> list[Path]:
    """Pi and Z - Z_J of the ensemble-mean curves against rho - rho_J(Pi), log-log, with
    the fitted power laws over the fit's window (docs/analysis.md#jamming-from-the-pressure).
    Nothing when no realization's fit worked."""
    pr = result.pressure
    rho_J = pr.get("rho_J_pressure", math.nan) if pr else math.nan
    if not math.isfinite(rho_J):
        return []
    if ens.config.protocol == "pressure":  # each realization at its own rho (analyze_ensemble)
        return _pressure_holds_figure(ens, result, figdir, formats)
    c = result.curves
    dx = c.rho - rho_J
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2))
    above = dx > 0
    for ax, name, exponent, offset, label in (
        (axes[0], "Pi", pr["alpha"], 0.0, LABEL["Pi"]),
        (axes[1], "Z", pr["beta"], pr["Z_J"], r"$Z - Z_J$"),
    ):
        y = c.mean[name] - offset
        ok = above & (y > 0)
        ax.loglog(dx[ok], y[ok], ".", ms=3, color="0.3", label="ensemble mean")
        lo, hi = pr["window"]
        inside = ok & (c.rho >= result.rho_J + lo) & (c.rho <= result.rho_J + hi)
        if inside.sum() >= 2 and math.isfinite(exponent):
            amp = float(np.exp(np.mean(np.log(y[inside]) - exponent * np.log(dx[inside]))))
            xs = np.geomspace(dx[inside].min(), dx[inside].max(), 50)
            ax.loglog(
                xs,
                amp * xs**exponent,
                "-",
                color=COLOR["rho_J"],
                label=f"fit: exponent {exponent:.2f}",
            )
        ax.set_xlabel(r"$\rho - \rho_J$ (from the pressure)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    err = pr.get("rho_J_pressure_err", math.nan)
    fig.suptitle(
        rf"jamming from the pressure: $\rho_J$ = {rho_J:.4f}"
        + (rf" $\pm$ {err:.4f}" if math.isfinite(err) else "")
        + rf" (inflection of $Z$: {result.rho_J:.4f}); $Z_J$ = {pr['Z_J']:.2f}",
        fontsize=10,
    )
    return _finish(fig, ens, result, figdir / "jamming_pressure", formats)


@styled
def _pressure_holds_figure(
    ens: Ensemble, result: Analysis, figdir: Path, formats: tuple[str, ...]
) -> list[Path]:
    """jamming_from_pressure for the pressure protocol: every realization's holds against
    its own rho - rho_J, with its fitted power laws."""
    pr = result.pressure
    per = pr["per_realization"]
    rho, Pi, Z = (ens.samples(n).astype(float) for n in ("rho", "Pi", "Z"))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2))
    for r in range(len(rho)):
        rho_J = per["rho_J_pressure"][r]
        if not math.isfinite(rho_J):
            continue
        dx = rho[r] - rho_J
        color = f"C{r % 10}"
        for ax, y, exponent in (
            (axes[0], Pi[r], per["alpha"][r]),
            (axes[1], Z[r] - per["Z_J"][r], per["beta"][r]),
        ):
            ok = (dx > 0) & (y > 0)
            if ok.sum() < 2:
                continue
            ax.loglog(dx[ok], y[ok], "o", ms=3, color=color)
            if math.isfinite(exponent):
                amp = float(np.exp(np.mean(np.log(y[ok]) - exponent * np.log(dx[ok]))))
                xs = np.geomspace(dx[ok].min(), dx[ok].max(), 30)
                ax.loglog(xs, amp * xs**exponent, "-", lw=0.8, color=color)
    for ax, label in ((axes[0], LABEL["Pi"]), (axes[1], r"$Z - Z_J$")):
        if not ax.lines:  # say why a panel is empty instead of leaving blank axes
            ax.text(
                0.5,
                0.5,
                "no realization fitted\n(fewer than 5 holds in the fit's window)",
                ha="center",
                va="center",
                transform=ax.transAxes,
                fontsize=9,
            )
        ax.set_xlabel(r"$\rho - \rho_J$ (each realization's pressure fit)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    err = pr.get("rho_J_pressure_err", math.nan)
    fig.suptitle(
        rf"pressure protocol: $\rho_J$ = {pr['rho_J_pressure']:.4f}"
        + (rf" $\pm$ {err:.4f}" if math.isfinite(err) else "")
        + rf", $\alpha$ = {pr['alpha']:.2f}, $Z_J$ = {pr['Z_J']:.2f}, $\beta$ = {pr['beta']:.2f}"
        + f" (R = {result.R}; one colour per realization)",
        fontsize=10,
    )
    return _finish(fig, ens, result, figdir / "jamming_pressure", formats)


@styled
def topology_figures(
    ens: Ensemble,
    result: Analysis,
    figdir: Path,
    formats: tuple[str, ...],
    rho_diagrams: tuple[float, ...] = (),
) -> list[Path]:
    """Persistence of the force network: TP0, TP1, Betti numbers and distances between
    consecutive snapshots against rho (mean ± s.e.), and the diagrams of every
    realization overlaid at the snapshots nearest ``rho_diagrams`` (default: rho_p and
    the end; ``forcechain plot --rho``)."""
    t = result.topology
    rho = np.array(t["topology_rho"])
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    panels = (
        (("TP0", "TP1"), r"total persistence [$\langle f\rangle$]", "Total persistence"),
        (
            ("betti0", "betti1"),
            rf"Betti number at $F = {t['topology_threshold']:g}\,\langle f\rangle$",
            "Betti numbers",
        ),
        (
            ("bottleneck0", "bottleneck1", "wasserstein0", "wasserstein1"),
            r"distance to the previous snapshot [$\langle f\rangle$]",
            "Change between snapshots",
        ),
    )
    for ax, (names, ylabel, title) in zip(axes, panels, strict=True):
        for name in names:
            y = np.array(t[f"topology_{name}"], float)
            e = np.array(t[f"topology_{name}_sem"], float)
            label = {
                "TP": r"$TP_{k}$",
                "betti": r"$\beta_{k}$",
                "bottleneck": r"bottleneck, $\beta_{k}$",
                "wasserstein": r"Wasserstein-1, $\beta_{k}$",
            }[name[:-1]].replace("{k}", "{" + name[-1] + "}")
            ax.errorbar(rho, y, yerr=e, marker="o", ms=3, capsize=2, lw=1.2, label=label)
        _mark(ax, result)
        ax.set_xlabel(LABEL["rho"])
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(fontsize=7)
    written = _finish(fig, ens, result, figdir / "topology", formats)

    # the diagrams themselves, every realization overlaid
    srho = rho
    wanted = list(rho_diagrams) or [
        result.rho_p if math.isfinite(result.rho_p) else srho[-1],
        srho[-1],
    ]
    picks = [int(np.argmin(np.abs(srho - target))) for target in wanted]
    fig, axes = plt.subplots(1, len(picks), figsize=(4.6 * len(picks), 4.6), squeeze=False)
    axes = axes[0]
    for ax, m in zip(axes, picks, strict=True):
        top = 0.0
        for k, (_, r) in enumerate(sorted(ens.realizations.items())):
            snap = r["snapshots"][m]
            for dim, marker in ((0, "o"), (1, "^")):
                d = snap[PERSISTENCE_KEYS[dim]]
                top = max(top, float(d[:, 0].max()) if d.size else 0.0)
                ax.scatter(
                    d[:, 0],
                    d[:, 1],
                    s=8,
                    marker=marker,
                    alpha=0.5,
                    color=f"C{dim}",
                    label=(rf"$\beta_{dim}$" if k == 0 else None),
                )
        ax.plot([0, top], [0, top], color="0.5", lw=0.8)
        ax.set_xlabel(r"birth force [$\langle f\rangle$]")
        ax.set_ylabel(r"death force [$\langle f\rangle$]")
        ax.set_title(rf"$\rho = {srho[m]:.3f}$: {len(ens.realizations)} realizations overlaid")
        ax.legend()
    written += _finish(fig, ens, result, figdir / "persistence_diagrams", formats)
    return written


def plot_sweep_sizes(
    points: list[tuple[float, str, Analysis]], out: Path, formats: tuple[str, ...] = ("png",)
) -> list[Path]:
    """rho_p and rho_J vs L for a size sweep: points (L, scaling label, analysis), into
    OUT/size_scaling.EXT."""
    out.mkdir(parents=True, exist_ok=True)
    return size_figure(points, out / "size_scaling", formats)


def interval_bars(res: Analysis, key: str) -> tuple[float, float]:
    """(below, above) error-bar lengths of ``key`` ("rho_J" or "rho_p"): the 95 %
    bootstrap interval when the analysis has one, else rho_J's standard error and
    rho_p's [0.4, 0.6] range."""
    v = getattr(res, key)
    ci = getattr(res, f"{key}_interval", None)
    if ci is not None and math.isfinite(ci.low) and math.isfinite(ci.high):
        lo, hi = ci.low, ci.high
    elif key == "rho_J":
        lo, hi = v - res.rho_J_err, v + res.rho_J_err
    else:
        lo, hi = res.rho_p_range
    if not (math.isfinite(v) and math.isfinite(lo) and math.isfinite(hi)):
        return (0.0, 0.0)
    return (max(v - lo, 0.0), max(hi - v, 0.0))


SCALING_NAME = {"fixed_speed": r"fixed speed $v_c$", "fixed_rate": r"fixed rate $v_c / L$"}


@styled
def size_figure(
    points: list[tuple[float, str, Analysis]],
    path: Path,
    formats: tuple[str, ...] = ("png",),
    stamp: str = "",
) -> list[Path]:
    """rho_J and rho_p against L, one panel each, one line per scaling (fixed speed,
    fixed rate), with 95 % bootstrap intervals (or the standard error and the range);
    ``stamp`` (a study's scale) in the caption."""
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2), sharey=True)
    for ax, key, symbol in ((axes[0], "rho_J", r"\rho_J"), (axes[1], "rho_p", r"\rho_p")):
        for n, label in enumerate(sorted({p[1] for p in points})):
            sel = sorted((p for p in points if p[1] == label), key=lambda p: p[0])
            bars = np.array([interval_bars(p[2], key) for p in sel]).T
            ax.errorbar(
                [p[0] for p in sel],
                [getattr(p[2], key) for p in sel],
                yerr=bars,
                marker="os"[n % 2],
                ls="-" if n % 2 == 0 else "--",
                label=SCALING_NAME.get(label, label),
            )
        ax.set_xlabel(LABEL["L"])
        ax.set_title(f"${symbol}$ against the system size")
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[0].set_ylabel(r"packing fraction")
    style.add_caption(fig, [stamp] if stamp else ["error bars: 95 % bootstrap intervals"])
    return style.save(fig, path, formats)
