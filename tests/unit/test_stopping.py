"""Stopping stops: SIGTERM or Ctrl-C (SIGINT) on ``forcechain run``, ``sweep`` and
``study run`` ends every worker process within seconds, each leaving a checkpoint at
its current sample, releases the claims, and a rerun resumes bit-identically."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import psutil
import pytest

from forcechain.runner import realization_path

from .test_run_directories import config_file, poll, resume_matches, start_cli
from .test_runner import small_ensemble


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import forcechain as fc

    out = tmp_path_factory.mktemp("clean") / "run"
    fc.run(small_ensemble(), out, jobs=1)
    return out


def _stop(proc, sig: int, timeout: float = 45.0) -> list[psutil.Process]:  # type: ignore[no-untyped-def]
    """Send ``sig`` to the command only (not its group, as a batch system's kill or a
    terminal's Ctrl-C to the foreground process would reach its workers too: this is
    the harder case) and wait for it; return its former children."""
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children, "the command had no worker processes"
    proc.send_signal(sig)
    proc.communicate(timeout=timeout)
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f"left running: {[p.pid for p in alive]}"
    return children


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_run_stops_its_workers_and_resumes_bit_identically(
    sig: int, reference: Path, tmp_path: Path
) -> None:
    cfg = config_file(tmp_path)
    out = tmp_path / "run"
    # two workers, checkpoints only every 1000 samples: the checkpoint found after the
    # stop can only be the one the stop asked for
    proc = start_cli(
        "run", cfg, "--out", out, "-j", "2", "--no-analyze", "--checkpoint-every", "1000"
    )
    poll(lambda: realization_path(out, 0, "snap_0001.npz").exists())
    _stop(proc, sig)
    assert proc.returncode == 130
    assert not list(out.glob("*.claim"))  # released
    assert realization_path(out, 0, "ckpt.npz").exists() or realization_path(out, 0).exists()
    resume_matches(reference, out, tmp_path)


def test_sweep_stops_its_workers(tmp_path: Path) -> None:
    base = config_file(tmp_path)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'base = "{base.name}"\n[sweep]\nmu = [0.1, 0.3]\n')
    out = tmp_path / "sw"
    proc = start_cli("sweep", sweep, "--out", out, "-j", "2")
    poll(lambda: any(out.glob("*/realization_*.snap_0001.npz")))
    _stop(proc, signal.SIGTERM)
    assert proc.returncode == 130
    assert not list(out.glob("*/*.claim"))


def test_study_run_stops_its_workers(tmp_path: Path) -> None:
    out = tmp_path / "study"
    proc = start_cli("study", "run", "paper", "--scale", "smoke", "--out", out, "-j", "2")
    poll(lambda: any(out.glob("**/realization_*.snap_0001.npz")), timeout=120)
    _stop(proc, signal.SIGTERM)
    assert proc.returncode == 130
    assert not list(out.glob("**/*.claim"))
    assert json.loads((out / "study.json").read_text())["name"] == "paper"


@pytest.mark.parametrize("command", ["run", "study"])
def test_sigterm_to_the_whole_process_group_stops_cleanly(command: str, tmp_path: Path) -> None:
    """A batch system's stop (SLURM's scancel, ``timeout``, ``kill -TERM -PGID``) reaches
    the command, its workers and its progress manager at once: the run still stops with
    exit 130, no traceback, every claim released (the manager used to die first, and
    the workers and the progress thread failed on its socket)."""
    import os

    out = tmp_path / "out"
    if command == "run":
        proc = start_cli("run", config_file(tmp_path), "--out", out, "-j", "2", "--no-analyze")
    else:
        proc = start_cli("study", "run", "paper", "--scale", "smoke", "--out", out, "-j", "2")
    poll(lambda: any(out.glob("**/realization_*.snap_0001.npz")), timeout=120)
    children = psutil.Process(proc.pid).children(recursive=True)
    os.killpg(proc.pid, signal.SIGTERM)  # start_cli gave the command its own group
    _, err = proc.communicate(timeout=60)
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f"left running: {[p.pid for p in alive]}"
    assert proc.returncode == 130, err
    assert "Traceback" not in err, err
    assert not list(out.glob("**/*.claim"))
