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
    assert "Δρ<sub>J</sub>" in (smoke / "report.html").read_text()
    assert "Δ rho_J" in (smoke / "table1.md").read_text()
    bad = tmp_path / "bad.csv"
    bad.write_text("ensemble,rho_J\nfriction/mu=0.5,high\n")
    res = run_cli("study", "report", str(smoke), "--compare", str(bad))
    assert res.returncode == 2 and "--compare" in res.stderr and len(res.stderr.splitlines()) == 1


def test_report_shows_the_published_values_with_differences(smoke: Path) -> None:
    """The bundled study ships the paper's Table I (paper_table1.csv): the report and the
    table show it beside ours with the differences, without --compare."""
    res = run_cli("study", "report", str(smoke))
    assert res.returncode == 0, res.stderr
    study = load_study("paper", "smoke")
    assert study.published["friction/mu=0.0"] == {"rho_J": 0.827, "rho_p": 0.815}
    rows = {
        r["ensemble"]: r for r in csv.DictReader((smoke / "table1.csv").read_text().splitlines())
    }
    ref = rows["rate/protocol=quasistatic"]
    assert float(ref["rho_J_ref"]) == 0.798 and float(ref["rho_p_ref"]) == 0.798
    assert float(ref["d_rho_p"]) == pytest.approx(float(ref["rho_p"]) - 0.798, abs=1e-12)
    assert rows["friction/mu=0.1"]["rho_J_ref"] == "nan"  # the paper gives no value there
    page = (smoke / "report.html").read_text()
    head = page.split("<h2>")[0]
    assert "class='cite'" in head and "Phys. Rev. E 92, 032204 (2015)" in head
    assert "Published values: Kovalcinova, Goullet &amp; Kondic" in page
    assert page.count("<figcaption>") >= 8  # what each figure shows
    # figures embedded small and quantised: a smoke report stays under 1 MB (2.1 MB before)
    assert (smoke / "report.html").stat().st_size < 1_000_000
    for name in ("transitions", "curves"):
        assert list((smoke / "figures").glob(f"*_{name}.png")), name


def test_no_figure_text_leaves_the_canvas(smoke: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every figure the report makes (every run-level figure too: the percolation kind
    runs plot_run) is checked after it is saved: no label, title, legend or caption
    outside the canvas. On the figures before the style issue this failed for 7 of them
    (the configuration caption cut at the right, the polar titles at the top)."""
    from matplotlib.figure import Figure

    from forcechain.plot.style import texts_outside
    from forcechain.report import make_report

    found: dict[str, list[str]] = {}
    saved = Figure.savefig

    def checked(self: Figure, fname: object, *args: object, **kwargs: object) -> None:
        saved(self, fname, *args, **kwargs)
        if str(fname).endswith(".png"):
            found[Path(str(fname)).name] = texts_outside(self)

    monkeypatch.setattr(Figure, "savefig", checked)
    make_report(smoke, formats=("png",))
    assert len(found) >= 20, sorted(found)  # the study's figures and one run's
    assert {k: v for k, v in found.items() if v} == {}


# imageio-ffmpeg's reader leaves its pipe to ffmpeg for the garbage collector (0.8.2:
# a ResourceWarning even after close()); the writer under test closes its own
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
def test_animation_decodes_with_a_frame_per_snapshot(smoke: Path, tmp_path: Path) -> None:
    import imageio.v2 as imageio

    run = smoke / "rate" / "v_c=2.5e-05"
    res = run_cli("animate", str(run), "-k", "1", "--fps", "5", "-o", str(tmp_path / "movie"))
    assert res.returncode == 0, res.stderr
    from forcechain.io.hdf5 import read_realization
    from forcechain.io.rundir import realization_path

    n = len(read_realization(realization_path(run, 1))["snapshots"])
    with imageio.get_reader(tmp_path / "movie.mp4") as reader:
        meta = reader.get_meta_data()
        frames = [f for f in reader]
    assert len(frames) == n and frames[0].shape == (640, 1280, 3)
    assert meta["fps"] == 5 and meta["codec"] == "h264"
    # a frame is a picture, not a blank: the network's lines and the curves are drawn
    assert float(frames[-1].std()) > 20
    gif = imageio.mimread(tmp_path / "movie.gif")
    assert len(gif) == n and gif[0].shape[:2] == (320, 640)
    assert f"{n} frames of 1280 x 640 px" in res.stdout
    for bad, needle in ((["--fps", "0"], "--fps"), (["-k", "7"], "--realization")):
        res = run_cli("animate", str(run), *bad, "-o", str(tmp_path / "x"))
        assert res.returncode == 2 and needle in res.stderr and len(res.stderr.splitlines()) == 1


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
