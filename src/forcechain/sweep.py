"""Parameter sweeps: a base configuration and lists of values (docs/guide.md#presets).

A sweep file::

    base = "reference"          # a preset, or a TOML file relative to this one
    [set]                       # overrides for every point (optional)
    realizations = 4
    [sweep]                     # every combination of these lists is one ensemble
    mu = [0.0, 0.1, 0.2]
    [[point]]                   # or explicit points (combined with [sweep] if both)
    protocol = "quasistatic"

Each point runs in the sub-directory ``key=value[_key=value]`` of the sweep directory.
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .config import Config, ConfigError, preset_names


@dataclass(frozen=True)
class SweepPoint:
    name: str
    changes: dict[str, Any]
    config: Config


def sweep_preset_names() -> list[str]:
    files = resources.files("forcechain.presets.sweeps").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def load_sweep(source: str) -> tuple[str, list[SweepPoint]]:
    """A sweep preset name or file -> (name, points)."""
    if source in sweep_preset_names():
        text = resources.files("forcechain.presets.sweeps").joinpath(f"{source}.toml").read_text()
        where = Path(".")
        name = source
    else:
        path = Path(source)
        if not path.is_file():
            raise ConfigError(
                "file",
                f"no such sweep file or sweep preset: {source}; "
                f"presets: {', '.join(sweep_preset_names())}",
            )
        text = path.read_text()
        where = path.parent
        name = path.stem
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError("file", f"{source} is not valid TOML: {err}") from None
    unknown = set(data) - {"base", "set", "sweep", "point"}
    if unknown:
        raise ConfigError(
            sorted(unknown)[0],
            "unknown entry in a sweep file (allowed: base, [set], [sweep], [[point]])",
        )
    base_name = data.get("base", "reference")
    if base_name in preset_names():
        base = Config.preset(base_name)
    else:
        base = Config.from_toml(where / base_name)
    base = base.replace(**data.get("set", {})) if data.get("set") else base
    axes = data.get("sweep", {})
    explicit = data.get("point", [])
    if not axes and not explicit:
        raise ConfigError("sweep", "a sweep needs a [sweep] table of lists or [[point]] tables")
    for key, values in axes.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(key, "sweep values must be a non-empty list")
    combos = [dict(zip(axes.keys(), c, strict=True)) for c in itertools.product(*axes.values())]
    if explicit:  # [[point]] tables, each combined with the [sweep] product if any
        combos = [{**c, **p} for p in explicit for c in (combos or [{}])]
    points = []
    for changes in combos:
        label = "_".join(f"{k}={v}" for k, v in changes.items())
        points.append(SweepPoint(label, changes, base.replace(**changes)))
    return name, points
