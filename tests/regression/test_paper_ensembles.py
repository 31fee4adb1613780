"""The ensembles behind docs/validation/paper.md, committed in reduced form, still read
and analyse to the numbers their summary.json (and so the page) states: the format and
the analysis are pinned by data, not only by the unit tests' small runs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from forcechain.analysis.ensemble import analyze

VALIDATION = Path(__file__).resolve().parents[2] / "docs" / "validation"
PAPER = VALIDATION / "paper"
# the Table I rows, and the other committed ensembles (the Hertzian reference row, the
# dynamics comparison of docs/validation/dynamics.md)
DIRS = sorted(p.parent for p in PAPER.glob("*/reduced.h5")) + sorted(
    p.parent for sub in ("hertz", "dynamics") for p in (VALIDATION / sub).glob("*/reduced.h5")
)


@pytest.mark.parametrize("directory", DIRS, ids=[f"{d.parent.name}/{d.name}" for d in DIRS])
def test_committed_ensemble_analyses_to_its_summary(directory: Path) -> None:
    stated = json.loads((directory / "summary.json").read_text())
    result = analyze(directory, save=False)
    assert result.R == stated["R"]
    assert result.rho_J == pytest.approx(stated["rho_J"], abs=1e-12)
    assert result.rho_p == pytest.approx(stated["rho_p"], abs=1e-12)
    assert result.rho_p_interval is not None
    assert result.rho_p_interval.as_list() == pytest.approx(stated["bootstrap"]["rho_p"])


def test_there_are_committed_ensembles() -> None:
    assert len(DIRS) >= 8
