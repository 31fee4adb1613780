"""Studies (study.py, report.py): the bundled paper study at smoke scale end to end, its
report in a real headless browser, the cost gate of the full scale, reference values
to compare with, and bad study files."""

from __future__ import annotations

import csv
import html
import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from forcechain.study import load_study

from .test_config import run_cli


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("study") / "paper-smoke"
    res = run_cli("study", "run", "paper", "--scale", "smoke", "--out", str(out), "-j", "2")
    assert res.returncode == 0, res.stderr[-2000:]
    assert "all 25 ensembles: wall" in res.stdout  # one honest overall timing line
    assert "report:" in res.stdout
    return out


def test_smoke_study_writes_table_figures_and_report(smoke: Path) -> None:
    study = load_study("paper", "smoke")
    rows = list(csv.DictReader((smoke / "table1.csv").read_text().splitlines()))
    table_refs = next(f for f in study.figures if f["kind"] == "table")["ensembles"]
    expected = [p.address for r in table_refs for p in study.ensemble_points(r)]
    assert [r["ensemble"] for r in rows] == expected
    for r in rows:  # every ensemble complete; rho_p on the sample grid (0.5 ... 0.9)
        assert int(r["R"]) == 2, r
        assert 0.5 <= float(r["rho_p"]) <= 0.9 and math.isfinite(float(r["rho_J"])), r
    md = (smoke / "table1.md").read_text()
    assert md.startswith("Table I (smoke scale") and md.count("\n| ") == len(rows) + 1
    assert "\\begin{tabular}" in (smoke / "table1.tex").read_text()
    kinds = {f["kind"] for f in study.figures} - {"table"}
    for kind in kinds:
        assert list((smoke / "figures").glob(f"*_{kind}*.png")), kind
        assert list((smoke / "figures").glob(f"*_{kind}*.pdf")), kind
    runs = json.loads((smoke / "study.json").read_text())["invocations"]
    assert len(runs) == 1 and runs[0]["wall_seconds"] > 0 and runs[0]["workers"] == 2
    page = (smoke / "report.html").read_text()
    assert "study run invocations: started" in page
    assert "smoke scale" in page and page.count("data:image/png;base64,") >= len(kinds)
    assert 'src="http' not in page and "src='http" not in page  # self-contained
    # the paper is named, cited, and every output says what of the paper it reproduces
    assert "<h2>How to cite</h2>" in page and "Phys. Rev. E 92, 032204 (2015)" in page
    assert "Kovalcinova" in page.split("<h2>")[0]  # in the title and the header
    for fig in study.figures:
        assert fig.get("paper"), fig  # the bundled study maps every output
        assert f"In the paper: {html.escape(fig['paper'])}." in page, fig["kind"]


def test_report_renders_in_headless_chromium(smoke: Path, tmp_path: Path) -> None:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium; .ci/run does)")
    page = (smoke / "report.html").resolve().as_uri()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0"]
    dom = subprocess.run(
        [browser, *flags, "--virtual-time-budget=5000", "--dump-dom", page],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert dom.returncode == 0, dom.stderr[-2000:]
    loaded = re.search(r'data-images="(\d+)/(\d+)"', dom.stdout)
    assert loaded, "the page's load script did not run"
    assert loaded.group(1) == loaded.group(2) and int(loaded.group(2)) >= 8, loaded.group(0)
    console = [ln for ln in dom.stderr.splitlines() if "CONSOLE" in ln or "Uncaught" in ln]
    assert not console, console
    shot = tmp_path / "report.png"
    res = subprocess.run(
        [browser, *flags, f"--screenshot={shot}", "--window-size=1200,2400", page],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0 and shot.stat().st_size > 50_000, res.stderr[-2000:]


def test_compare_adds_reference_columns(smoke: Path, tmp_path: Path) -> None:
    ref = tmp_path / "published.csv"
    ref.write_text(
        "ensemble,rho_J,rho_p\nfriction/mu=0.5,0.8010,0.7990\nrate/protocol=quasistatic,,0.8\n"
    )
    res = run_cli("study", "report", str(smoke), "--compare", str(ref))
    assert res.returncode == 0, res.stderr
    rows = {
        r["ensemble"]: r for r in csv.DictReader((smoke / "table1.csv").read_text().splitlines())
    }
    mu = rows["friction/mu=0.5"]
    assert float(mu["d_rho_J"]) == pytest.approx(float(mu["rho_J"]) - 0.8010, abs=1e-12)
    assert float(mu["d_rho_p"]) == pytest.approx(float(mu["rho_p"]) - 0.7990, abs=1e-12)
    assert rows["rate/protocol=quasistatic"]["rho_J_ref"] == "nan"
    assert "Δ rho_J" in (smoke / "report.html").read_text()
    bad = tmp_path / "bad.csv"
    bad.write_text("ensemble,rho_J\nfriction/mu=0.5,high\n")
    res = run_cli("study", "report", str(smoke), "--compare", str(bad))
    assert res.returncode == 2 and "--compare" in res.stderr and len(res.stderr.splitlines()) == 1


def test_full_scale_prints_its_cost_and_asks_for_yes(tmp_path: Path) -> None:
    res = run_cli("study", "run", "paper", "--scale", "full", "--out", str(tmp_path / "full"))
    assert res.returncode == 2 and "--yes" in res.stderr
    assert "particle-steps" in res.stdout and "core-hours" in res.stdout
    assert not (tmp_path / "full").exists()


ONE = "[scales.quick]\n[[ensemble]]\nname = 'a'\npreset = 'reference'\n"


@pytest.mark.parametrize(
    "text,needle",
    [
        (f"title = 't'\n{ONE}colour = 1\n", "'colour'"),
        ("[scales.quick]\n[[ensemble]]\nname = 'a'\npreset = 'nope'\n", "preset 'nope'"),
        (f"{ONE}[[figure]]\nkind = 'pie'\n", "'kind'"),
        (f"{ONE}[[figure]]\nkind = 'pc_z'\nensembles = ['b']\n", "no ensemble 'b'"),
        (ONE.replace("quick", "smoke"), "no scale 'quick'"),
    ],
)
def test_bad_study_files_exit_2_naming_the_entry(tmp_path: Path, text: str, needle: str) -> None:
    path = tmp_path / "s.toml"
    path.write_text(text)
    res = run_cli("study", "run", str(path), "--out", str(tmp_path / "o"))
    assert res.returncode == 2, res.stderr
    assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_study_list_and_show() -> None:
    res = run_cli("study", "list")
    assert res.returncode == 0 and "paper" in res.stdout
    res = run_cli("study", "show", "paper")
    assert res.returncode == 0 and "[scales.full]" in res.stdout
    assert "Kovalcinova" in res.stdout and "arXiv:1502.04389" in res.stdout
