"""Results are read and analysed without the compiled engine (a laptop reading a
cluster's run directories): ``forcechain.open``, ``forcechain.analyze``, the figures,
and ``forcechain analyze`` / ``plot`` / ``table`` / ``topology``, in a subprocess where
importing ``forcechain._core`` fails."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import forcechain as fc

from .test_runner import small_ensemble

BLOCK = """
import sys, importlib.abc

class NoEngine(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "forcechain._core":
            raise ImportError("the compiled engine is blocked in this test")
        return None

sys.meta_path.insert(0, NoEngine())
"""


def without_engine(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", BLOCK + code], capture_output=True, text=True, timeout=300
    )


def test_the_block_works() -> None:
    res = without_engine("import forcechain as fc\nfc.Simulation")
    assert res.returncode != 0 and "blocked in this test" in res.stderr


def test_analysis_figures_and_commands_without_the_engine(tmp_path: Path) -> None:
    out = tmp_path / "run"
    fc.run(small_ensemble(realizations=2), out, jobs=1)
    code = f"""
import forcechain as fc
from forcechain import topology
from forcechain.cli import main
out = {str(out)!r}
ens = fc.open(out)
res = fc.analyze(out)
assert ens.R == 2 and res.R == 2 and res.topology
b0, b1 = topology.snapshot_diagrams(ens.realizations[0]["snapshots"][-1])
for args in (["analyze", out], ["plot", out], ["table", out], ["topology", out]):
    try:
        main(args)
    except SystemExit as stop:
        assert stop.code in (0, None), (args, stop.code)
assert "forcechain._core" not in __import__("sys").modules
print("ok")
"""
    res = without_engine(code)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith("ok")
    assert (out / "figures" / "topology.png").exists()
