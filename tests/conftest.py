"""Shared fixtures. Long physics runs are opt-in: ``pytest --validate``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import forcechain as fc


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--validate", action="store_true", help="run tests/validation too")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--validate"):
        return
    skip = pytest.mark.skip(reason="validation run: use --validate")
    for item in items:
        if "validation" in item.keywords:
            item.add_marker(skip)


def _backends() -> list[str]:
    from forcechain.simulation import backends

    return list(backends())


@pytest.fixture(autouse=True, params=_backends(), scope="session")
def backend(request: pytest.FixtureRequest) -> str:
    """Every test once per engine driver this build has (CPU only for now): a second
    driver runs the whole suite unchanged. The choice travels in FORCECHAIN_BACKEND, so
    worker processes of ensemble tests use it too."""
    import os

    old = os.environ.get("FORCECHAIN_BACKEND")
    os.environ["FORCECHAIN_BACKEND"] = request.param
    yield request.param
    if old is None:
        os.environ.pop("FORCECHAIN_BACKEND", None)
    else:
        os.environ["FORCECHAIN_BACKEND"] = old


@pytest.fixture(params=["verlet", "gear", "gear4"])
def integrator(request: pytest.FixtureRequest) -> str:
    return request.param


def free_config(**changes: object) -> fc.Config:
    """A config for wall-free set-ups: monodisperse unless told otherwise."""
    base = dict(r_p=0.0, v_init=0.0, v_c=0.0)
    base.update(changes)
    return fc.Config().replace(**base)


def two_disks(
    config: fc.Config,
    gap: float,
    v_rel: float,
    v_t: float = 0.0,
    d: tuple[float, float] = (1.0, 1.0),
) -> fc.Simulation:
    """Disk 0 at the origin moving +x, disk 1 to its right moving -x; centre distance
    (d0 + d1)/2 + gap; relative normal speed v_rel, relative tangential speed v_t."""
    r = 0.5 * (d[0] + d[1]) + gap
    pos = np.array([[0.0, 0.0], [r, 0.0]])
    vel = np.array([[0.5 * v_rel, 0.5 * v_t], [-0.5 * v_rel, -0.5 * v_t]])
    return fc.Simulation.from_state(config, pos, np.array(d), vel)


@pytest.fixture(autouse=True)
def _scratch_in_tmp_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Scratch files a test does not place itself (a numerical failure's saved state,
    any tempfile) go to its tmp_path, never to the machine's /tmp."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
