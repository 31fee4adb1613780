"""Studies: many ensembles and the tables and figures built from them, as one TOML file.

A study file (``forcechain study show paper`` prints the bundled one)::

    title = "..."
    [scales.quick]               # what a scale changes, for every ensemble
    set = { N = 300, realizations = 2 }
    speedup = 40                 # every wall speed v_c multiplied (rates keep their ratios)
    [scales.full]
    confirm = true               # prints the cost and asks for --yes

    [[ensemble]]
    name = "friction"
    sweep = "friction"           # a sweep preset or file: one ensemble per point
    [[ensemble]]
    name = "reference"
    preset = "reference"         # or: file = "my.toml"; or: base + [[ensemble.point]]
    set = { snapshot_rho = [0.9] }
    [ensemble.scales.quick]      # this ensemble's own changes at a scale
    sweep = { L = [15.0, 20.0] } # replaces sweep axes; set = {...} adds overrides

    [[figure]]
    kind = "pc_z"                # see FIGURE_KINDS
    ensembles = ["reference", "rate/protocol=quasistatic"]

Ensemble points are addressed as ``NAME`` (a single point) or ``NAME/POINT`` (a sweep's
sub-directory name). Each point runs in ``OUT/NAME/POINT`` (or ``OUT/NAME``), so a study
directory is a set of ordinary run directories: resumable and analysable one by one.
Unknown entries, kinds or references exit 2 with one line naming them.
"""

from __future__ import annotations

import csv
import itertools
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .config import Config, ConfigError, preset_names
from .sweep import load_sweep, sweep_preset_names

#: figure kinds a study can ask for, and the references each needs
FIGURE_KINDS = {
    "table": "Table I: rho_J and rho_p of every ensemble point (Markdown, CSV, LaTeX)",
    "network": "force networks at rho_network, thresholds 0 and 1 <f> (ensemble)",
    "percolation": "P(rho, F) with F_p and Z (ensemble)",
    "pc_z": "P_c and Z of several ensembles side by side (ensembles)",
    "curves": "P_c and Z of several ensembles overlaid on one pair of axes (ensembles)",
    "transitions": "rho_J, rho_p and rho_J - rho_p against a key x (mu, r_p) with the "
    "published values (ensemble: a sweep; x)",
    "size": "rho_p and rho_J against L, both scalings (ensemble: a size sweep)",
    "anisotropy": "tau_a(rho) of several systems, each with its rho_J (ensembles)",
    "angles": "polar contact-angle distributions below and above jamming (ensembles)",
    "cohesive": "P_c and Z, then Pi and Z, with rho_p and rho_J (ensemble)",
}
_TOP = {"title", "description", "reference", "published", "scales", "ensemble", "figure"}
_ENSEMBLE = {"name", "preset", "file", "sweep", "base", "set", "point", "scales", "description"}
_SCALE = {"set", "speedup", "confirm", "description", "ensembles"}
_ENSEMBLE_SCALE = {"set", "sweep", "points"}
_FIGURE = {"kind", "ensemble", "ensembles", "rho_network", "title", "paper", "x"}
_PUBLISHED = {"file", "source"}


@dataclass(frozen=True)
class StudyPoint:
    """One ensemble of the study: its address ``NAME`` or ``NAME/POINT``, its config."""

    address: str
    ensemble: str
    config: Config

    def directory(self, out: Path) -> Path:
        return out / self.address


@dataclass
class Study:
    name: str
    title: str
    scale: str
    points: list[StudyPoint]
    figures: list[dict[str, Any]]
    confirm: bool = False
    scale_description: str = ""
    text: str = field(default="", repr=False)
    #: the publication the study reproduces (the report's "How to cite"), or ""
    reference: str = ""
    #: published values to compare with, per ensemble address: {"rho_J": .., "rho_p": ..}
    #: (NaN where not given), from the study's ``published.file``; and where they are from
    published: dict[str, dict[str, float]] = field(default_factory=dict)
    published_source: str = ""

    def point(self, address: str) -> StudyPoint:
        for p in self.points:
            if p.address == address:
                return p
        raise ConfigError("figure", f"no ensemble point {address!r} in study {self.name!r}")

    def ensemble_points(self, name: str) -> list[StudyPoint]:
        found = [p for p in self.points if p.ensemble == name or p.address == name]
        if not found:
            raise ConfigError("figure", f"no ensemble {name!r} in study {self.name!r}")
        return found

    def runs_as(self) -> dict[str, str]:
        """Per address, the address whose directory runs it: points with the same
        configuration and R (the reference system in several sweeps) share one."""
        from .io.rundir import identity_hash

        first: dict[str, str] = {}
        out = {}
        for p in self.points:
            key = identity_hash(p.config) + f"-R{p.config.realizations}"
            out[p.address] = first.setdefault(key, p.address)
        return out

    def distinct_points(self) -> list[StudyPoint]:
        """The points that run, one per distinct configuration, in study order."""
        runs = set(self.runs_as().values())
        return [p for p in self.points if p.address in runs]

    def particle_steps(self) -> float:
        """Particle-steps of the whole study: N x steps from rho_start to rho_end x R, over its
        distinct ensembles."""
        return sum(p.config.realizations * particle_steps(p.config) for p in self.distinct_points())


def particle_steps(cfg: Config) -> float:
    """N x time steps of one realization's compression (relaxations not counted)."""
    from .initial import side_for_density

    area = cfg.n_disks * math.pi / 4 * (1 + cfg.r_p**2 / 3)  # <d^2> of the size law, d = 1
    travel = side_for_density(cfg, area, cfg.rho_start) - side_for_density(cfg, area, cfg.rho_end)
    steps = travel / (2 * cfg.wall_speed) / cfg.dt
    return float(cfg.n_disks * steps)


def study_names() -> list[str]:
    files = resources.files("forcechain.presets.studies").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def study_text(source: str) -> tuple[str, str, Path]:
    """(name, TOML text, directory that relative paths refer to)."""
    if source in study_names():
        text = resources.files("forcechain.presets.studies").joinpath(f"{source}.toml").read_text()
        return source, text, Path(".")
    path = Path(source)
    if not path.is_file():
        raise ConfigError(
            "file", f"no such study file or study: {source}; studies: {', '.join(study_names())}"
        )
    return path.stem, path.read_text(), path.parent


def _check(table: dict[str, Any], allowed: set[str], where: str) -> None:
    unknown = set(table) - allowed
    if unknown:
        raise ConfigError(
            sorted(unknown)[0], f"unknown entry in {where} (allowed: {', '.join(sorted(allowed))})"
        )


def _base(entry: dict[str, Any], where: Path) -> Config:
    if "preset" in entry:
        if entry["preset"] not in preset_names():
            raise ConfigError(
                "preset", f"unknown preset {entry['preset']!r} in ensemble {entry['name']!r}"
            )
        return Config.preset(entry["preset"])
    if "file" in entry:
        return Config.from_toml(where / entry["file"])
    name = entry.get("base", "reference")
    return Config.preset(name) if name in preset_names() else Config.from_toml(where / name)


def _points(
    entry: dict[str, Any], where: Path, scale_sweep: dict[str, Any]
) -> list[tuple[str, Config]]:
    """(point name, config) of one ensemble entry; '' for a single point."""
    if "sweep" in entry:
        source = entry["sweep"]
        if source not in sweep_preset_names() and not (where / source).is_file():
            raise ConfigError("sweep", f"unknown sweep {source!r} in ensemble {entry['name']!r}")
        _, pts = load_sweep(source if source in sweep_preset_names() else str(where / source))
        if scale_sweep:  # the scale replaces some axes: rebuild the product over the others
            axes: dict[str, list[Any]] = {}
            for p in pts:
                for k, v in p.changes.items():
                    axes.setdefault(k, [])
                    if v not in axes[k]:
                        axes[k].append(v)
            axes.update(scale_sweep)
            base = pts[0].config
            combos = [dict(zip(axes, c, strict=True)) for c in itertools.product(*axes.values())]
            return [("_".join(f"{k}={v}" for k, v in c.items()), base.replace(**c)) for c in combos]
        return [(p.name, p.config) for p in pts]
    base = _base(entry, where)
    explicit = entry.get("point", [])
    if not explicit:
        return [("", base)]
    return [("_".join(f"{k}={v}" for k, v in p.items()), base.replace(**p)) for p in explicit]


def load_study(source: str, scale: str = "quick") -> Study:
    """A bundled study or a study file, expanded at ``scale`` into its ensemble points."""
    name, text, where = study_text(source)
    return parse_study(name, text, where, scale, source)


def read_published(path: Path, key: str = "compare") -> dict[str, dict[str, float]]:
    """Published (or any reference) values: a CSV with columns ensemble, rho_J, rho_p
    (either may be empty), one row per ensemble address of a study. A bad file raises
    ConfigError naming ``key`` (the option or study entry that named it)."""
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            if not reader.fieldnames or "ensemble" not in reader.fieldnames:
                raise ConfigError(key, f"{path}: needs a header with 'ensemble', 'rho_J', 'rho_p'")
            out = {}
            for row in reader:
                vals = {}
                for col in ("rho_J", "rho_p"):
                    text = (row.get(col) or "").strip()
                    try:
                        vals[col] = float(text) if text else math.nan
                    except ValueError:
                        raise ConfigError(
                            key, f"{path}: {col} of {row['ensemble']!r} is not a number: {text!r}"
                        ) from None
                out[row["ensemble"]] = vals
            return out
    except OSError as err:
        raise ConfigError(key, f"cannot read {path}: {err}") from None


def parse_study(
    name: str,
    text: str,
    where: Path,
    scale: str,
    source: str = "",
    published: tuple[dict[str, dict[str, float]], str] | None = None,
) -> Study:
    """A study's TOML text (relative paths from ``where``) expanded at ``scale``;
    ``published`` (values, source) instead of reading the study's ``published.file``
    (a study directory's manifest keeps them)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError("file", f"{source or name} is not valid TOML: {err}") from None
    _check(data, _TOP, "a study file")
    scales = data.get("scales", {})
    if scale not in scales:
        raise ConfigError(
            "scale", f"study {name!r} has no scale {scale!r} (has {', '.join(scales)})"
        )
    for sname, sc in scales.items():
        _check(sc, _SCALE, f"[scales.{sname}]")
    sc = scales[scale]
    points: list[StudyPoint] = []
    names = set()
    entries = data.get("ensemble", [])
    # a scale may run only some ensembles (the reference scale: Table I's)
    chosen = sc.get("ensembles")
    if chosen is not None:
        known = {e.get("name") for e in entries}
        for ens in chosen:
            if ens not in known:
                raise ConfigError(
                    "ensembles", f"[scales.{scale}] names ensemble {ens!r}, which the study lacks"
                )
        entries = [e for e in entries if e.get("name") in chosen]
    for entry in entries:
        if "name" not in entry:
            raise ConfigError("ensemble", "every [[ensemble]] needs a name")
        ens = entry["name"]
        _check(entry, _ENSEMBLE, f"ensemble {ens!r}")
        if ens in names:
            raise ConfigError("ensemble", f"two ensembles named {ens!r}")
        names.add(ens)
        own = entry.get("scales", {}).get(scale, {})
        _check(own, _ENSEMBLE_SCALE, f"[ensemble.scales.{scale}] of {ens!r}")
        expanded = _points(entry, where, own.get("sweep", {}))
        if "points" in own:  # this scale keeps only some of the ensemble's points
            have = [p for p, _ in expanded]
            for keep in own["points"]:
                if keep not in have:
                    raise ConfigError(
                        "points",
                        f"[ensemble.scales.{scale}] of {ens!r} names point {keep!r}; its "
                        f"points: {', '.join(have)}",
                    )
            expanded = [(p, c) for p, c in expanded if p in own["points"]]
        for point, cfg in expanded:
            cfg = cfg.replace(**{**sc.get("set", {}), **entry.get("set", {}), **own.get("set", {})})
            if "speedup" in sc:
                cfg = cfg.replace(v_c=cfg.v_c * float(sc["speedup"]))
            address = f"{ens}/{point}" if point else ens
            points.append(StudyPoint(address, ens, cfg))
    if not points:
        raise ConfigError("ensemble", f"study {name!r} names no [[ensemble]]")
    figures = data.get("figure", [])
    if chosen is not None:  # figures of ensembles this scale does not run are left out
        present = {p.ensemble for p in points} | {p.address for p in points}

        kept = []
        for fig in figures:
            if "ensemble" in fig and fig["ensemble"] not in present:
                continue
            if "ensembles" in fig:
                fig = {**fig, "ensembles": [r for r in fig["ensembles"] if r in present]}
                if not fig["ensembles"]:
                    continue
            kept.append(fig)
        figures = kept
    study = Study(
        name=name,
        title=data.get("title", name),
        scale=scale,
        points=points,
        figures=figures,
        confirm=bool(sc.get("confirm", False)),
        scale_description=sc.get("description", ""),
        text=text,
        reference=str(data.get("reference", "")),
    )
    pub = data.get("published")
    if published is not None:
        study.published, study.published_source = published
    elif pub is not None:
        if not isinstance(pub, dict) or "file" not in pub:
            raise ConfigError("published", 'needs a table: published = { file = "X.csv", ... }')
        _check(pub, _PUBLISHED, "published")
        bundled = source in study_names()  # its files beside it, in the package
        base = Path(str(resources.files("forcechain.presets.studies"))) if bundled else where
        study.published = read_published(base / str(pub["file"]), "published")
        study.published_source = str(pub.get("source", pub["file"]))
        # a scale that runs only some ensembles keeps the other rows' values unused
        unknown = set(study.published) - {p.address for p in study.points}
        if unknown and chosen is None:
            raise ConfigError(
                "published", f"{pub['file']} names ensemble {min(unknown)!r}, which the study lacks"
            )
    for fig in figures:
        _check(fig, _FIGURE, "a [[figure]]")
        kind = fig.get("kind")
        if kind not in FIGURE_KINDS:
            raise ConfigError(
                "kind", f"unknown figure kind {kind!r} (kinds: {', '.join(FIGURE_KINDS)})"
            )
        for ref in ([fig["ensemble"]] if "ensemble" in fig else []) + fig.get("ensembles", []):
            study.ensemble_points(ref)  # exits 2 on an unknown reference
        if kind == "transitions":
            x = fig.get("x")
            if x not in ("mu", "r_p", "e_n", "surface_tension", "v_c", "N", "L"):
                raise ConfigError(
                    "x", f"a transitions figure needs x = a swept key (mu, r_p, ...), got {x!r}"
                )
    return study
