"""The scripts and the notebook in examples/ run at their CI size and say what is true.

Each script runs as a user runs it (a fresh interpreter, the current directory a tmp
directory, warnings as errors as in this suite) with FORCECHAIN_EXAMPLE_SMALL=1."""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: as pyproject's filterwarnings: every warning an error, but for one third-party note
WARNINGS = [
    "-W",
    "error",
    "-W",
    "ignore:mypy_extensions.TypedDict is deprecated:DeprecationWarning",
]
NUMBER = r"(-?[0-9.]+(?:e-?[0-9]+)?|nan)"


def run_example(name: str, cwd: Path, *args: str) -> str:
    """Run examples/NAME in ``cwd`` at the CI size; its stdout (stderr shown on failure)."""
    env = {**os.environ, "FORCECHAIN_EXAMPLE_SMALL": "1"}
    done = subprocess.run(
        [sys.executable, *WARNINGS, str(EXAMPLES / name), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, f"{name} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def value(pattern: str, text: str) -> float:
    found = re.search(pattern, text)
    assert found, f"no match for {pattern!r} in:\n{text}"
    return float(found.group(1))


def test_every_example_has_a_test_and_a_docstring() -> None:
    tested = {
        "quickstart.py",
        "ensemble.py",
        "sweep.py",
        "percolation_by_hand.py",
        "read_with_h5py.py",
        "persistence.py",
    }
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    assert scripts == tested
    listed = (EXAMPLES / "README.md").read_text()
    for name in [*scripts, "tutorial.ipynb"]:
        assert f"({name})" in listed, f"examples/README.md does not list {name}"
    for name in scripts:
        text = (EXAMPLES / name).read_text()
        assert text.startswith('"""') and "docs/" in text.split('"""')[1], name
        assert "SPEC" not in text and "../" + "shared" not in text, name
        assert 'if __name__ == "__main__":' in text, name


def test_ensemble(tmp_path: Path) -> None:
    out = run_example("ensemble.py", tmp_path)
    rho_J = value(r"rho_J = " + NUMBER + " ± ", out)
    rho_p = value(r"rho_p = " + NUMBER, out)
    assert 0.6 < rho_J < 0.9 and 0.6 < rho_p < 0.9, out
    assert "bootstrap intervals" in out
    figures = tmp_path / "runs" / "example-ensemble-small" / "figures"
    assert len(list(figures.glob("*.png"))) >= 8
    summary = json.loads((figures.parent / "summary.json").read_text())
    assert summary["rho_J"] == pytest.approx(rho_J, abs=1e-4)


def test_quickstart(tmp_path: Path) -> None:
    run_example("quickstart.py", tmp_path)
    assert (tmp_path / "state.npz").is_file()
    summary = json.loads((tmp_path / "runs" / "mu03" / "summary.json").read_text())
    assert summary["R"] == 2 and 0.6 < summary["rho_J"] < 0.9
    assert summary["topology_TP1"]


def test_sweep(tmp_path: Path) -> None:
    out = run_example("sweep.py", tmp_path)
    assert "| mu=0.1 |" in out and "| mu=0.5 |" in out
    with open(tmp_path / "runs" / "example-sweep-small" / "table.csv", newline="") as fh:
        rows = {float(r["mu"]): r for r in csv.DictReader(fh)}
    assert set(rows) == {0.1, 0.5}
    rho_J = {mu: float(r["rho_J"]) for mu, r in rows.items()}
    assert all(0.6 < x < 0.9 for x in rho_J.values()), rho_J
    assert rho_J[0.1] > rho_J[0.5], rho_J  # more friction jams looser


def test_percolation_by_hand(tmp_path: Path) -> None:
    out = run_example("percolation_by_hand.py", tmp_path)
    # the script asserts the agreement at every snapshot; some directions must span
    assert "agrees with the engine's exact F*" in out
    assert value(r"\((\d+) spanning directions\)", out) >= 4


def test_read_with_h5py(tmp_path: Path) -> None:
    out = run_example("read_with_h5py.py", tmp_path)
    assert "SHA-256 matches" in out
    from_contacts = value(r"Z from the snapshot's contacts: " + NUMBER, out)
    stored = value(r"/samples/Z there: " + NUMBER, out)
    assert from_contacts == pytest.approx(stored, abs=1e-4) and from_contacts > 3
    # and on an existing directory, given as the argument
    again = run_example("read_with_h5py.py", tmp_path, "runs/example-h5py-small")
    assert "made " not in again and "SHA-256 matches" in again


def test_persistence(tmp_path: Path) -> None:
    out = run_example("persistence.py", tmp_path)
    assert (tmp_path / "persistence.png").stat().st_size > 10_000
    tp1 = [float(x) for x in re.findall(r"TP1 = " + NUMBER, out)]
    assert len(tp1) == 2 and tp1[1] > tp1[0] > 0, out  # loops appear with compression


def test_tutorial_notebook(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    nbclient = pytest.importorskip("nbclient")
    nbformat = pytest.importorskip("nbformat")
    pytest.importorskip("ipykernel")
    nb = nbformat.read(EXAMPLES / "tutorial.ipynb", as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code), "has outputs"
    # a kernel of this interpreter, whatever kernels the machine has
    spec = tmp_path / "jupyter" / "kernels" / "forcechain-examples"
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    kernel = {"argv": argv, "language": "python", "display_name": "forcechain tests"}
    spec.joinpath("kernel.json").write_text(json.dumps(kernel))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    work = tmp_path / "work"
    work.mkdir()
    client = nbclient.NotebookClient(
        nb,
        timeout=180,
        kernel_name="forcechain-examples",
        resources={"metadata": {"path": str(work)}},
    )
    client.execute()
    outputs = [o for c in nb.cells for o in c.get("outputs", [])]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    rho_J = value(r"rho_J = " + NUMBER, text)
    rho_p = value(r"rho_p = " + NUMBER, text)
    assert 0.6 < rho_J < 0.9 and 0.6 < rho_p < 0.9, text
    assert any("image/png" in o.get("data", {}) for o in outputs), "the curves were not plotted"
    assert (work / "runs" / "tutorial" / "summary.json").is_file()
