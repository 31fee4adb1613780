"""Ensemble analysis (docs/analysis.md): transition points, curves, tables."""

from .ensemble import Analysis, Curves, analyze, percolation_probability
from .transitions import inflection_point, kink_point, percolation_point

__all__ = [
    "Analysis",
    "Curves",
    "analyze",
    "inflection_point",
    "kink_point",
    "percolation_point",
    "percolation_probability",
]
