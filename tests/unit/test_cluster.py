"""A real Dask cluster and two "hosts" on one directory: faults that a cluster has.

The cluster is a ``dask scheduler`` and two ``dask worker`` processes (no nanny, so a
killed worker stays dead) on 127.0.0.1, started as separate processes, driven by
``forcechain run --scheduler tcp://127.0.0.1:PORT``. Killing a worker mid-realization or
the scheduler mid-run must end, after at most a rerun, in realization files identical
bit for bit to a local run's. Two runners with different ``FORCECHAIN_HOST`` on one
directory stand for two machines: when one dies its claims are taken over by the other
once their heartbeat is stale (docs/file-format.md#claims)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import forcechain as fc
from forcechain.runner import realization_path

from .test_run_directories import cli, poll, start_cli
from .test_runner import assert_same_results, small_ensemble

pytest.importorskip("distributed")
pytestmark = pytest.mark.slow

#: realizations of about 3-6 s each on one core: long enough to be killed midway
SLOW = dict(realizations=4, N=400, v_c=0.0005, d_rho_sample=0.002)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("local") / "run"
    fc.run(small_ensemble(**SLOW), out, jobs=2)
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _dask(*args: str, log: Path) -> subprocess.Popen[bytes]:
    # scratch space in the test's directory, not the machine's /tmp
    env = {**os.environ, "OMP_NUM_THREADS": "1", "DASK_TEMPORARY_DIRECTORY": str(log.parent)}
    exe = Path(sys.executable).with_name("dask")
    if exe.exists():
        cmd = [str(exe), *args]
    else:  # the same commands as modules: distributed.cli.dask_scheduler / dask_worker
        cmd = [sys.executable, "-m", f"distributed.cli.dask_{args[0]}", *args[1:]]
    with log.open("wb") as fh:  # the child keeps its own descriptor
        return subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env)


class Cluster:
    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.scheduler: subprocess.Popen[bytes] | None = None
        self.workers: list[subprocess.Popen[bytes]] = []

    def start_scheduler(self) -> None:
        self.scheduler = _dask(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(self.port),
            "--no-dashboard",
            log=self.tmp / f"scheduler-{time.monotonic_ns()}.log",
        )
        poll(self._reachable, timeout=60)

    def _reachable(self) -> bool:
        try:
            socket.create_connection(("127.0.0.1", self.port), timeout=0.5).close()
            return True
        except OSError:
            return False

    def start_workers(self, n: int = 2) -> None:
        for k in range(n):
            self.workers.append(
                _dask(
                    "worker",
                    self.address,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--death-timeout",
                    "120",
                    log=self.tmp / f"worker{len(self.workers)}-{k}.log",
                )
            )
        from distributed import Client

        with Client(self.address, timeout=30) as client:
            client.wait_for_workers(n, timeout=60)

    def stop(self) -> None:
        for p in [*self.workers, *([self.scheduler] if self.scheduler else [])]:
            if p.poll() is None:
                p.kill()
            p.wait(10)


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[Cluster]:
    c = Cluster(tmp_path)
    c.start_scheduler()
    c.start_workers(2)
    yield c
    c.stop()


def _finish(proc: subprocess.Popen[str], timeout: float = 300) -> tuple[str, str]:
    """The command's output; killed (and its pipes closed) if it overruns."""
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise


def _config(tmp_path: Path) -> Path:
    path = tmp_path / "slow.toml"
    path.write_text(small_ensemble(**SLOW).to_toml())
    return path


def _claims(out: Path) -> dict[int, tuple[str, int]]:
    """realization -> (host, pid) of the process holding its claim."""
    held = {}
    for claim in out.glob("realization_*.claim"):
        try:
            holder = json.loads(claim.read_text())
            held[int(claim.stem.split("_")[1])] = (str(holder["host"]), int(holder["pid"]))
        except (OSError, ValueError, KeyError):
            continue  # being written
    return held


def _claimed_by(out: Path) -> dict[int, int]:
    return {k: pid for k, (_, pid) in _claims(out).items()}


def test_worker_killed_mid_realization(cluster: Cluster, reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    run = start_cli(
        "run", _config(tmp_path), "--scheduler", cluster.address, "-o", out, "--no-analyze"
    )
    worker_pids = {w.pid for w in cluster.workers}
    # a worker holding a realization that has checkpointed: mid-realization
    poll(
        lambda: any(
            pid in worker_pids and realization_path(out, k, "snap_0001.npz").exists()
            for k, pid in _claimed_by(out).items()
        ),
        timeout=120,
    )
    k, victim = next((k, p) for k, p in _claimed_by(out).items() if p in worker_pids)
    os.kill(victim, signal.SIGKILL)  # a zombie until the fixture reaps it: dead all the same
    stdout, stderr = _finish(run)
    assert run.returncode == 0, stderr
    assert "4 realizations run" in stdout or "0 failed" in stdout
    assert not realization_path(out, k, "claim").exists()
    assert_same_results(reference, out)


def test_scheduler_killed_then_restarted(cluster: Cluster, reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    cfg = _config(tmp_path)
    run = start_cli("run", cfg, "--scheduler", cluster.address, "-o", out, "--no-analyze")
    poll(lambda: any(out.glob("realization_*.snap_0001.npz")), timeout=120)
    assert cluster.scheduler is not None
    cluster.scheduler.kill()
    cluster.scheduler.wait(10)
    stdout, stderr = _finish(run)
    assert run.returncode == 1 and "Traceback" not in stderr
    assert "rerun the same command to resume" in stdout
    # workers stop when their scheduler goes (distributed >= 2023): the cluster comes
    # back as a cluster manager brings it back, scheduler and workers on the same address
    for w in cluster.workers:
        w.wait(60)
    cluster.workers.clear()
    cluster.start_scheduler()
    cluster.start_workers(2)
    again = cli("run", cfg, "--scheduler", cluster.address, "-o", out, "--no-analyze")
    assert again.returncode == 0, again.stderr
    assert json.loads((out / "run.json").read_text())["complete"] == [0, 1, 2, 3]
    assert_same_results(reference, out)


def test_two_hosts_share_a_directory_and_take_over_a_dead_ones_claims(
    reference: Path, tmp_path: Path
) -> None:
    """Host A dies (SIGKILL of its whole process group) holding claims; host B, which
    cannot see A's processes, waits until A's heartbeats are stale (3 s here), takes the
    realizations over, and the directory ends as a single run's."""
    cfg = _config(tmp_path)
    out = tmp_path / "run"
    fast = {"FORCECHAIN_CLAIM_HEARTBEAT": "0.5", "FORCECHAIN_CLAIM_STALE_AFTER": "3"}

    def start(host: str) -> subprocess.Popen[str]:
        env = {**os.environ, **fast, "FORCECHAIN_HOST": host, "OMP_NUM_THREADS": "1"}
        return subprocess.Popen(
            [
                sys.executable,
                "-m",
                "forcechain.cli",
                "run",
                str(cfg),
                "-o",
                str(out),
                "-j",
                "1",
                "--no-analyze",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            start_new_session=True,
        )

    a = start("host-a")
    poll(lambda: any(out.glob("realization_*.snap_0001.npz")), timeout=120)
    b = start("host-b")
    poll(lambda: {h for h, _ in _claims(out).values()} == {"host-a", "host-b"}, timeout=60)
    held_by_a = [k for k, (host, _) in _claims(out).items() if host == "host-a"]
    os.killpg(a.pid, signal.SIGKILL)
    a.communicate()
    for k in held_by_a:  # A's claims outlive it: only their age can tell B
        assert json.loads(realization_path(out, k, "claim").read_text())["host"] == "host-a"
    stdout, stderr = _finish(b)
    assert b.returncode == 0, stderr
    assert_same_results(reference, out)
    assert not list(out.glob("*.claim"))
