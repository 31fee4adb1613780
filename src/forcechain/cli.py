"""The ``forcechain`` command line (SPEC §11).

User errors (bad key, bad value, unreadable file) exit with code 2 and one line on
stderr; numerical failures exit 1 with the reason and the path of the saved state.
"""

from __future__ import annotations

import math
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from . import __version__
from .config import Config, ConfigError, preset_names
from .initial import realization_seed
from .simulation import NumericalFailure, Simulation

console = Console(stderr=True)
out = Console()


def fail(message: str, code: int = 2) -> None:
    click.echo(f"forcechain: error: {message}", err=True)
    sys.exit(code)


def parse_value(text: str) -> Any:
    """A ``--set`` value: TOML syntax (numbers, booleans, inf, lists), else a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def load_config(source: str, overrides: tuple[str, ...]) -> Config:
    """A preset name or a TOML path, then ``key=value`` overrides."""
    if source in preset_names():
        cfg = Config.preset(source)
    elif source.endswith(".toml") or Path(source).exists():
        if not Path(source).is_file():
            raise ConfigError("file", f"no such file: {source}")
        cfg = Config.from_toml(source)
    else:
        raise ConfigError(
            "preset", f"unknown preset or file '{source}'; presets: {', '.join(preset_names())}"
        )
    changes = {}
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep:
            raise ConfigError(key, "--set needs key=value")
        changes[key.strip()] = parse_value(value.strip())
    return cfg.replace(**changes) if changes else cfg


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="forcechain")
def main() -> None:
    """forcechain: compress 2D frictional packings and measure their force networks."""


@main.command()
@click.argument("source", default="demo")
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a configuration key (repeatable), e.g. --set mu=0.3.",
)
@click.option(
    "--realization",
    default=0,
    show_default=True,
    help="Which realization of the ensemble to run (its seed derives from seed).",
)
@click.option(
    "--every", default=0.01, show_default=True, help="Print a table row every this much rho."
)
def run(source: str, overrides: tuple[str, ...], realization: int, every: float) -> None:
    """Run SOURCE (a preset name or a TOML file) and print a per-rho table."""
    try:
        cfg = load_config(source, overrides)
        seed = realization_seed(cfg.seed, realization)
        sim = Simulation(cfg, seed)
    except ConfigError as err:
        fail(str(err))
        return
    grid, _ = sim.sample_grid()
    table = Table(title=f"{source}: N = {sim.N}, realization {realization} (seed {seed})")
    for name in ("rho", "Z", "Z_w", "percolates", "F*", "Pi [m g/d]", "tau_a", "E_kin"):
        table.add_column(name, justify="right")
    stride = max(1, round(every / cfg.d_rho_sample))
    start = time.perf_counter()
    columns = (
        TextColumn("rho {task.fields[rho]:.3f}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} samples"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    try:
        with Progress(*columns, console=console, transient=True) as progress:
            task = progress.add_task("compress", total=len(grid), rho=cfg.rho_start)
            for k, s in enumerate(sim.compress()):
                progress.update(task, advance=1, rho=s.rho)
                if k % stride == 0 or k == len(grid) - 1:
                    table.add_row(
                        f"{s.rho:.3f}",
                        f"{s.Z:.3f}",
                        f"{s.Z_w:.3f}",
                        "yes" if s.percolates else "no",
                        "-" if s.F_star < 0 else f"{s.F_star:.3f}",
                        f"{s.Pi:.4g}",
                        "-" if math.isnan(s.tau_a) else f"{s.tau_a:.3f}",
                        f"{s.E_kin:.3g}",
                    )
    except NumericalFailure as err:
        fail(str(err), code=1)
    except KeyboardInterrupt:
        fail("interrupted", code=130)
    elapsed = time.perf_counter() - start
    out.print(table)
    ns = elapsed / max(1, sim.step_count * sim.N) * 1e9
    out.print(
        f"{sim.step_count} steps of {sim.N} disks in {elapsed:.1f} s "
        f"({ns:.1f} ns per particle-step)"
    )


@main.group(invoke_without_command=True)
@click.pass_context
def presets(ctx: click.Context) -> None:
    """List the presets (``presets show NAME`` prints one)."""
    if ctx.invoked_subcommand is None:
        for name in preset_names():
            cfg = Config.preset(name)
            out.print(
                f"{name:12s} N = {cfg.n_disks:6d}  v_c = {cfg.wall_speed:.3g}  "
                f"protocol = {cfg.protocol}  R = {cfg.realizations}"
            )


@presets.command("show")
@click.argument("name")
def presets_show(name: str) -> None:
    """Print the TOML of preset NAME (copy it to edit)."""
    from importlib import resources

    if name not in preset_names():
        fail(
            f"config key 'preset': unknown preset '{name}'; available: {', '.join(preset_names())}"
        )
    click.echo(resources.files("forcechain.presets").joinpath(f"{name}.toml").read_text())


if __name__ == "__main__":
    main()
