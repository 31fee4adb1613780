"""Figures across the ensembles of a study (report.py); they read Analysis objects only.

Every function takes (label, Analysis) pairs, writes PATH.png and PATH.pdf (the formats
asked for) and stamps ``scale`` (e.g. "quick scale") on the figure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis.ensemble import Analysis
from .figures import _mark, _save, plt, size_figure


def _stamp(fig, scale: str) -> None:
    if scale:
        fig.text(0.99, 0.005, scale, fontsize=7, color="tab:red", ha="right", va="bottom")
    fig.tight_layout(rect=(0, 0.03, 1, 1))


def pc_and_z(runs: list[tuple[str, Analysis]], path: Path, scale: str, formats) -> list[Path]:
    """P_c and Z against rho, one panel per ensemble (e.g. v_c = v_0 and quasi-static)."""
    fig, axes = plt.subplots(1, len(runs), figsize=(5.6 * len(runs), 4.2), squeeze=False)
    for ax, (label, res) in zip(axes[0], runs, strict=True):
        c = res.curves
        ax.plot(c.rho, c.P_c, color="tab:red", label="P_c")
        ax.set_ylabel("P_c (contact percolation)", color="tab:red")
        ax.set_ylim(-0.02, 1.02)
        ax2 = ax.twinx()
        ax2.plot(c.rho, c.mean["Z"], color="k", lw=1, label="Z")
        ax2.fill_between(
            c.rho, c.mean["Z"] - c.sem["Z"], c.mean["Z"] + c.sem["Z"], color="k", alpha=0.15
        )
        ax2.set_ylabel("Z")
        _mark(ax, res)
        ax.set_xlabel("packing fraction rho")
        ax.set_title(label, fontsize=10)
        ax.legend(loc="upper left", fontsize=7)
    _stamp(fig, scale)
    return _save(fig, path, formats)


def cohesive(label: str, res: Analysis, path: Path, scale: str, formats) -> list[Path]:
    """The cohesive relaxed system: P_c with Z, then Pi with Z; rho_p and rho_J marked."""
    c = res.curves
    fig, axes = plt.subplots(1, 2, figsize=(11.2, 4.2))
    for ax, (y, err, name, color) in zip(
        axes,
        ((c.P_c, None, "P_c", "tab:red"), (c.mean["Pi"], c.sem["Pi"], "Pi [m g / d]", "tab:green")),
        strict=True,
    ):
        ax.plot(c.rho, y, color=color, label=name)
        if err is not None:
            ax.fill_between(c.rho, y - err, y + err, color=color, alpha=0.25)
        ax.set_ylabel(name, color=color)
        ax2 = ax.twinx()
        ax2.plot(c.rho, c.mean["Z"], color="k", lw=1)
        ax2.set_ylabel("Z")
        _mark(ax, res)
        ax.set_xlabel("packing fraction rho")
        ax.legend(loc="upper left", fontsize=7)
        ax.set_title(f"{label}: {name.split(' ')[0]} and Z", fontsize=10)
    _stamp(fig, scale)
    return _save(fig, path, formats)


def size_scaling(
    runs: list[tuple[float, str, Analysis]], path: Path, scale: str, formats
) -> list[Path]:
    """rho_p and rho_J against L, one line per scaling (fixed speed, fixed rate)."""
    return size_figure(runs, path, formats, stamp=scale)


def anisotropy(runs: list[tuple[str, Analysis]], path: Path, scale: str, formats) -> list[Path]:
    """tau_a(rho) of several systems, each with its rho_J."""
    fig, ax = plt.subplots(figsize=(6.8, 4.4))
    for k, (label, res) in enumerate(runs):
        color = f"C{k}"
        c = res.curves
        ax.plot(c.rho, c.mean["tau_a"], color=color, label=label)
        if math.isfinite(res.rho_J):
            ax.axvline(res.rho_J, color=color, ls=":", lw=1)
    ax.set_xlabel("packing fraction rho")
    ax.set_ylabel("stress anisotropy tau_a")
    ax.set_ylim(0, 1)
    ax.set_title("Stress anisotropy (dotted: each system's rho_J)")
    ax.legend(fontsize=8)
    _stamp(fig, scale)
    return _save(fig, path, formats)


def angles(runs: list[tuple[str, Analysis]], path: Path, scale: str, formats) -> list[Path]:
    """Polar contact-angle distributions of each system below and above jamming."""
    fig, axes = plt.subplots(
        len(runs),
        2,
        subplot_kw={"projection": "polar"},
        figsize=(8.4, 4.2 * len(runs)),
        squeeze=False,
    )
    edges = np.linspace(0, 2 * np.pi, 73)
    for row, (label, res) in zip(axes, runs, strict=True):
        c = res.curves
        rho_J = res.rho_J if math.isfinite(res.rho_J) else float(np.median(c.rho))
        picks = (int(np.argmin(np.abs(c.rho - (rho_J - 0.02)))), len(c.rho) - 1)
        for ax, k, where in zip(row, picks, ("below", "above"), strict=True):
            h = c.mean["angle_histogram"][k]
            total = h.sum()
            p = np.concatenate([h, h]) / (2 * total) if total > 0 else np.zeros(72)
            ax.bar(edges[:-1], p, width=np.diff(edges), align="edge", color="tab:blue", alpha=0.7)
            ax.tick_params(axis="y", labelsize=6)
            ax.set_title(f"{label}\n{where} jamming, rho = {c.rho[k]:.3f}", fontsize=9, pad=14)
    _stamp(fig, scale)
    return _save(fig, path, formats)
