"""The project stands on its own: no tracked file needs or cites anything outside the
repository, the configuration-key table is generated from the code's own tables (and
the ranges it states are the ones validation enforces), the documentation site builds
with warnings as errors and names every command and key, the README's Python block is a
tested example, and the version lives in one place."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import click
import pytest

from forcechain import config as fcconfig
from forcechain.config import Config, ConfigError

ROOT = Path(__file__).resolve().parents[2]
# spelled in pieces so that this file does not match itself
OUTSIDE = ["../" + "shared", "shared/" + "bench", "SPEC" + " §", "SPEC" + ".md"]


def tracked_files() -> list[Path]:
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    return [ROOT / line for line in out.splitlines()]


def test_no_tracked_file_refers_outside_the_repository() -> None:
    found = []
    for path in tracked_files():
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError, IsADirectoryError):
            continue  # binary files (HDF5, PNG, npz)
        for n, line in enumerate(text.splitlines(), 1):
            if any(s in line for s in OUTSIDE):
                found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()[:80]}")
    assert not found, "\n".join(found)


def test_the_configuration_key_table_is_current() -> None:
    text = (ROOT / "docs" / "config-keys.md").read_text()
    assert text == fcconfig.key_table_page()
    for key in Config.keys():
        assert f"[`{key}`]" in text


def test_every_key_is_documented_with_a_section_that_exists() -> None:
    assert set(fcconfig.KEY_DOCS) == set(Config.keys())
    pages = {p: (ROOT / "docs" / p).read_text() for p in ("model.md", "analysis.md")}
    anchors = {
        page: {_slug(h) for h in re.findall(r"(?m)^#+ (.*)$", text)} for page, text in pages.items()
    }
    for key, (_group, _unit, _meaning, where) in fcconfig.KEY_DOCS.items():
        page, _, anchor = where.rpartition("#") if "#" in where else ("", "", where)
        assert anchor in anchors[page or "model.md"], (key, where)


def _slug(heading: str) -> str:
    """The anchor MyST (and GitHub) give a heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")


@pytest.mark.parametrize("key", sorted(fcconfig._RANGES))
def test_the_stated_range_is_the_enforced_one(key: str) -> None:
    """Just outside each stated bound is refused, naming the key; the bound itself is
    refused exactly when the table says the interval is open."""
    kind, lo, hi, lo_open, hi_open = fcconfig._RANGES[key]
    base = Config()
    if key == "rupture_distance":
        base = base.replace(bridge_volume=1.6e-8)
    eps = 1 if kind == "int" else 1e-9
    outside = [lo - eps] + ([hi + eps] if hi is not None else [])
    on_open = [b for b, is_open in ((lo, lo_open), (hi, hi_open)) if b is not None and is_open]
    for value in outside + on_open:
        value = int(value) if kind == "int" else float(value)
        with pytest.raises(ConfigError) as err:
            base.replace(**{key: value})
        assert err.value.key == key, (key, value, str(err.value))
    assert key in fcconfig.valid_values(key) or fcconfig.valid_values(key)


def _commands(group: click.Group, prefix: str = "forcechain") -> list[str]:
    names = []
    for name, cmd in group.commands.items():
        names.append(f"{prefix} {name}")
        if isinstance(cmd, click.Group):
            names += _commands(cmd, f"{prefix} {name}")
    return names


@pytest.mark.slow
def test_the_site_builds_with_warnings_as_errors_and_names_every_command_and_key(
    tmp_path: Path,
) -> None:
    for module in ("sphinx", "myst_parser", "furo", "sphinx_click"):
        pytest.importorskip(module)
    from forcechain.cli import main

    out = tmp_path / "html"
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-E", "-q", "docs", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    for page in (
        "index",
        "getting-started",
        "tutorial",
        "guide",
        "config-keys",
        "cli",
        "api",
        "model",
        "analysis",
        "file-format",
        "validation",
        "architecture",
        "benchmarks",
        "cite",
        "changelog",
        "validation/paper",
    ):
        assert (out / f"{page}.html").exists(), page
    cli_text = _text(out / "cli.html")
    for command in _commands(main):
        assert command in cli_text, command
    keys_text = _text(out / "config-keys.html")
    for key in Config.keys():
        assert key in keys_text, key
    model = (out / "model.html").read_text()
    assert "math" in model and r"\tau_c" in model  # the equations reach the page
    api = (out / "api.html").read_text()
    for name in (
        "forcechain.Config",
        "forcechain.Simulation",
        "forcechain.run",
        "forcechain.analyze",
        "module-forcechain.topology",
    ):
        assert f'id="{name}"' in api, name


def _text(path: Path) -> str:
    html = path.read_text()
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html)).replace("&#8201;", " ")


def test_the_readme_python_block_is_the_quickstart_example() -> None:
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", readme, re.S)
    assert block is not None
    example = (ROOT / "examples" / "quickstart.py").read_text()
    assert block.group(1).strip() in example
    assert 'if __name__ == "__main__":' in block.group(1)
    # copied alone, the block runs: every global name its functions use is a builtin or
    # is imported or defined in the block itself
    import builtins
    import symtable

    top = symtable.symtable(block.group(1), "README", "exec")
    defined = {s.get_name() for s in top.get_symbols() if s.is_assigned() or s.is_imported()}
    for child in top.get_children():
        for sym in child.get_symbols():
            if sym.is_global() and sym.is_referenced():
                name = sym.get_name()
                assert name in defined or hasattr(builtins, name), name


def test_the_version_lives_in_one_place() -> None:
    import forcechain

    version = forcechain.__version__
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(r'(?m)^dynamic = \["version"\]', pyproject)
    assert not re.search(r'(?m)^version = "', pyproject)
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(rf"(?m)^version: {re.escape(version)}$", cff)
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert f"## [{version}]" in changelog
    headings = re.findall(r"(?m)^## \[([^\]]+)\]", changelog)
    assert len(headings) == len(set(headings)), headings
    for block in re.split(r"(?m)^## ", changelog)[1:]:  # no heading twice in one version
        subs = re.findall(r"(?m)^### (\w+)", block)
        assert len(subs) == len(set(subs)), (block.splitlines()[0], subs)
