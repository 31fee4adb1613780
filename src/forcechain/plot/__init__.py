"""Figures (docs/guide.md); they only read results."""

from .figures import plot_run, plot_sweep_sizes

__all__ = ["plot_run", "plot_sweep_sizes"]
