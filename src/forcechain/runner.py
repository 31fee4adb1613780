"""Ensembles on disk: realizations in parallel, checkpointed, resumable (docs/guide.md,
docs/guide.md#guarantees).

Directory layout (docs/file-format.md)::

    OUT/config.toml                 resolved configuration (+ version and hash comment)
    OUT/run.json                    manifest: version, identity hash, R, progress, timings
    OUT/realization_0007.h5         a complete realization (written atomically)
    OUT/realization_0007.ckpt.npz   an unfinished one: engine state + samples so far
    OUT/realization_0007.snap_0003.npz   its snapshots taken so far
    OUT/realization_0007.failed.json     why it stopped (numerical failure)

Realization ``k`` uses ``realization_seed(config.seed, k)``, so results do not depend on
which executor ran it, in which order, or how often it was interrupted.
"""

from __future__ import annotations

import json
import logging
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
import tomllib
from collections.abc import Callable
from concurrent.futures import (
    FIRST_COMPLETED,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from multiprocessing.managers import SyncManager
from pathlib import Path
from typing import Any

import numpy as np

from ._version import __version__
from .config import Config, ConfigError
from .initial import realization_seed
from .io.atomic import atomic_path, stale_temporaries
from .io.claims import claim_path, is_stale, try_claim
from .io.hdf5 import PERSISTENCE_KEYS, realization_damage, snapshot_to_arrays, write_realization
from .io.integrity import checksum_path, move_aside, record_checksum
from .io.rundir import (  # noqa: F401 - re-exported: the runner's public names
    Ensemble,
    RunDirectoryError,
    identity_hash,
    open_run,
    realization_path,
)
from .samples import Sample
from .simulation import NumericalFailure, Simulation, checkpoint_extra
from .topology import persistence_arrays

#: seconds between looks at realizations another run holds
POLL_SECONDS = 1.0


def _atomic_write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _atomic_savez(path: Path, arrays: dict[str, Any]) -> None:
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)  # type: ignore[arg-type]  # numpy's stub types **kwds badly


# ---------------------------------------------------------------------- one realization


def _zero_result(k: int, status: str) -> dict[str, Any]:
    return {"k": k, "status": status, "engine_seconds": 0.0, "engine_seconds_now": 0.0, "steps": 0}


def run_realization(
    config_toml: str,
    out: str,
    k: int,
    checkpoint_every: int = 20,
    checkpoint_seconds: float = 60.0,
    report: Callable[[int, int, int, str], None] | None = None,
) -> dict[str, Any]:
    """Run (or resume) realization ``k`` of the ensemble in ``out``. Top-level and
    picklable: this is what the executor's workers run. Returns its timings; status
    ``claimed`` when another live run holds the realization's claim (io/claims.py)."""
    outdir = Path(out)
    final = realization_path(outdir, k)
    if final.exists():
        return _zero_result(k, "done")
    claim = try_claim(outdir, k)
    if claim is None:
        return _zero_result(k, "claimed")
    with claim:  # released however this ends
        if final.exists():  # finished by another run between the check and the claim
            return _zero_result(k, "done")
        return _compute_realization(
            config_toml, outdir, k, checkpoint_every, checkpoint_seconds, report
        )


class _Progress:
    """A realization's progress restored from a checkpoint."""

    def __init__(self, path: Path, k: int) -> None:
        self.sim = Simulation.restore(path)
        extra = checkpoint_extra(path)
        done = len(extra["sample__step"])
        # a checkpoint from before an optional observable existed: NaN for its samples
        self.records = {
            name: list(extra[key]) if (key := f"sample__{name}") in extra else [math.nan] * done
            for name in Sample.field_names()
        }
        self.n_snapshots = int(extra["n_snapshots"])
        self.seconds = float(extra["engine_seconds"])
        for n in range(self.n_snapshots):  # the snapshots it counts must read whole
            with np.load(realization_path(path.parent, k, f"snap_{n:04d}.npz")) as z:
                for key in z.files:
                    z[key]  # noqa: B018 - reading checks the zip member's CRC


def _restore_progress(outdir: Path, k: int, notes: list[str]) -> _Progress | None:
    """The newest checkpoint generation that reads whole (with its snapshots), or None
    to start over. A damaged one is said in ``notes`` and removed."""
    for path in (
        realization_path(outdir, k, "ckpt.npz"),
        realization_path(outdir, k, "ckpt.prev.npz"),
    ):
        if not path.exists():
            continue
        try:
            return _Progress(path, k)
        except Exception as err:  # zipfile, zlib, KeyError, ValueError, OSError on damage
            reason = f"{type(err).__name__}: {str(err).splitlines()[0][:100] if str(err) else ''}"
            notes.append(f"realization {k}: checkpoint {path.name} is damaged ({reason}); removed")
            path.unlink(missing_ok=True)
    return None


def _persistence_of(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {key: z[key] for key in PERSISTENCE_KEYS}


def _compute_realization(
    config_toml: str,
    outdir: Path,
    k: int,
    checkpoint_every: int,
    checkpoint_seconds: float,
    report: Callable[[int, int, int, str], None] | None,
) -> dict[str, Any]:
    config = Config.from_dict(tomllib.loads(config_toml))
    final = realization_path(outdir, k)
    ckpt = realization_path(outdir, k, "ckpt.npz")
    previous = realization_path(outdir, k, "ckpt.prev.npz")
    notes: list[str] = []
    progress = _restore_progress(outdir, k, notes)
    if progress is not None:
        sim, records = progress.sim, progress.records
        n_snapshots, seconds_before = progress.n_snapshots, progress.seconds
    else:
        if notes:
            notes.append(f"realization {k}: no sound checkpoint left; starting it over")
        sim = Simulation(config, realization_seed(config.seed, k))
        records = {name: [] for name in Sample.field_names()}
        n_snapshots, seconds_before = 0, 0.0
    sim.failure_dir = outdir  # a numerical failure's state is kept beside the run
    total = len(sim.rho_grid())
    start = last = time.perf_counter()
    # the last stored snapshot's diagrams, for the topology distances of the next one
    prev_snapshot: dict[str, np.ndarray] | None = None

    def save_progress() -> None:
        extra = {f"sample__{n}": np.asarray(v) for n, v in records.items()}
        extra["n_snapshots"] = np.asarray(n_snapshots, dtype=np.int64)
        extra["engine_seconds"] = np.asarray(seconds_before + time.perf_counter() - start)
        if ckpt.exists():  # two generations: a damaged newest one falls back to this
            os.replace(ckpt, previous)
        sim.checkpoint(ckpt, extra)

    if report is not None:  # what the protocol does between samples, at most once a second
        shown = [0.0]

        def status(text: str) -> None:
            now = time.perf_counter()
            if now - shown[0] >= 1.0:
                shown[0] = now
                report(k, len(records["t"]), total, text)

        sim.on_status = status
    try:
        for s in sim.compress():
            for name in records:
                records[name].append(getattr(s, name))
            if s.snapshot is not None:
                if prev_snapshot is None and n_snapshots:  # resumed: read it back once
                    prev_snapshot = _persistence_of(
                        realization_path(outdir, k, f"snap_{n_snapshots - 1:04d}.npz")
                    )
                arrays = snapshot_to_arrays(s.snapshot)
                # the diagrams and distances: the analysis's, handed to the writer as arrays
                arrays.update(persistence_arrays(arrays, prev_snapshot))
                prev_snapshot = {key: arrays[key] for key in PERSISTENCE_KEYS}
                _atomic_savez(realization_path(outdir, k, f"snap_{n_snapshots:04d}.npz"), arrays)
                n_snapshots += 1
            done = len(records["t"])
            now = time.perf_counter()
            if _STOP.is_set():  # the run is being stopped: leave a checkpoint, return
                save_progress()
                return {**_zero_result(k, "stopped"), "notes": notes}
            if done % checkpoint_every == 0 or now - last > checkpoint_seconds:
                save_progress()
                last = now
            if report is not None:
                report(k, done, total, "")
    except NumericalFailure as err:
        _atomic_write_text(
            realization_path(outdir, k, "failed.json"),
            json.dumps({"k": k, "reason": err.reason, "state": str(err.state_path)}, indent=1),
        )
        return {"k": k, "status": "failed", "reason": err.reason, "notes": notes}
    engine_seconds_now = time.perf_counter() - start
    engine_seconds = seconds_before + engine_seconds_now
    snapshots = []
    for n in range(n_snapshots):
        path = realization_path(outdir, k, f"snap_{n:04d}.npz")
        with np.load(path) as z:
            snapshots.append({key: z[key] for key in z.files})
    attrs = {
        "realization": k,
        "seed": str(realization_seed(config.seed, k)),
        "version": __version__,
        "status": "complete",
        "config_toml": config_toml,
        "config_hash": identity_hash(config),
        "N": sim.N,
        "steps": sim.step_count,
        "engine_seconds": engine_seconds,
        "force_unit": "m g",
        "length_unit": "d",
        "time_unit": "tau_c",
        **sim.protocol_attributes(),  # rho_p: the quasi-static protocol's (NaN otherwise)
        "lattice": sim.lattice,
    }
    samples = {name: np.asarray(values) for name, values in records.items()}
    # the stability guard (docs/model.md#time-integration): the integrator's bound and the
    # samples past it
    over = int(np.count_nonzero(samples["damping_number"] > sim.damping_bound))
    attrs["integrator"] = config.time_scheme
    attrs["damping_bound"] = sim.damping_bound
    attrs["damping_number_max"] = float(np.max(samples["damping_number"], initial=0.0))
    attrs["samples_over_damping_bound"] = over
    write_realization(final, samples, snapshots, attrs)  # and its checksum
    for n in range(n_snapshots):
        realization_path(outdir, k, f"snap_{n:04d}.npz").unlink(missing_ok=True)
    ckpt.unlink(missing_ok=True)
    previous.unlink(missing_ok=True)
    return {
        "k": k,
        "status": "complete",
        "engine_seconds": engine_seconds,
        "engine_seconds_now": engine_seconds_now,
        "steps": sim.step_count,
        "samples_over_damping_bound": over,
        "notes": notes,
    }


# ---------------------------------------------------------------------- ensembles


class QueueReporter:
    """Picklable progress callback for worker processes: puts (k, done, total, status)."""

    def __init__(self, queue: Any) -> None:
        self.queue = queue

    def __call__(self, k: int, done: int, total: int, status: str = "") -> None:
        try:
            self.queue.put((k, done, total, status))
        except Exception:  # progress is best effort (the manager may be gone on Ctrl-C)
            self.queue = _NullQueue()


class _NullQueue:
    def put(self, item: Any) -> None:
        pass


def _ignore_sigint() -> None:
    """Worker and manager processes leave Ctrl-C to the main process, which stops them
    (their last checkpoints stand) and exits cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _manager_init() -> None:
    """The progress manager outlives a SIGTERM sent to the whole process group (a batch
    system's stop, ``timeout``, ``kill -TERM -PGID``): the main process is stopping its
    workers, which still report through it, and shuts it down last. An orphaned manager
    (its main process gone) exits on SIGTERM."""
    _ignore_sigint()
    parent = os.getppid()

    def on_term(*_: object) -> None:
        if os.getppid() != parent:
            os._exit(0)

    signal.signal(signal.SIGTERM, on_term)


#: set in a worker process by SIGTERM: its realization checkpoints at the next sample
#: and returns "stopped" (the main process sends it on Ctrl-C or its own SIGTERM)
_STOP = threading.Event()
#: seconds the main process waits for its workers' last checkpoints before killing them
STOP_GRACE_SECONDS = 30.0


def _worker_init() -> None:
    _ignore_sigint()
    signal.signal(signal.SIGTERM, lambda *_: _STOP.set())


#: loggers of a Dask client that print tracebacks while it tries to reach a lost scheduler
_DASK_CLIENT_LOGGERS = ("distributed.client", "distributed.comm", "distributed.core")


def _shutdown(pool: Any, wait: bool) -> None:
    """Shut an owned executor down, pending work cancelled; a Dask ClientExecutor (whose
    shutdown takes no cancel_futures) also closes the Client ``make_executor`` opened."""
    try:
        pool.shutdown(wait=wait, cancel_futures=True)
    except TypeError:
        pool.shutdown(wait=wait)
    client = getattr(pool, "forcechain_client", None)
    if client is not None:
        client.close()
    for name, level in getattr(pool, "forcechain_loggers", {}).items():
        logging.getLogger(name).setLevel(level)


def _raise_interrupt(*_: Any) -> None:
    raise KeyboardInterrupt


def _stop_workers(pool: Any) -> None:
    """Ask every worker process to checkpoint and stop (SIGTERM, see _worker_init), wait
    up to STOP_GRACE_SECONDS for them, then kill what is left."""
    processes = list(getattr(pool, "_processes", {}).values())
    _shutdown(pool, wait=False)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    end = time.monotonic() + STOP_GRACE_SECONDS
    for proc in processes:
        proc.join(max(0.0, end - time.monotonic()))
        if proc.is_alive():
            proc.kill()
            proc.join(5)


@dataclass
class RunSummary:
    """What ``run`` did. Times in seconds."""

    out: Path
    R: int
    completed: list[int] = field(default_factory=list)
    skipped: list[int] = field(default_factory=list)
    failed: dict[int, str] = field(default_factory=dict)
    wall_seconds: float = 0.0
    engine_seconds: float = 0.0
    workers: int = 1
    #: realization -> its samples past the integrator's damping bound
    #: (docs/model.md#time-integration), for the realizations completed by this call that
    #: had any
    over_damping_bound: dict[int, int] = field(default_factory=dict)
    #: realizations another run sharing the directory completed meanwhile
    by_others: list[int] = field(default_factory=list)
    #: what was repaired on the way (damaged files moved aside, checkpoints fallen back)
    notes: list[str] = field(default_factory=list)
    #: realization -> the file-system error that stopped it (a full disk); rerun resumes
    io_errors: dict[int, str] = field(default_factory=dict)
    #: realization -> why its result never came back (the Dask scheduler was lost); its
    #: checkpoint stands, rerun resumes
    lost: dict[int, str] = field(default_factory=dict)

    @property
    def overhead(self) -> float:
        """wall x workers / summed engine time - 1: the runner's cost (start-up, files,
        idle workers at the end), as a fraction of the engine's."""
        return (
            self.wall_seconds * self.workers / self.engine_seconds - 1
            if self.engine_seconds
            else float("nan")
        )


def prepare_directory(config: Config, out: Path, force: bool = False) -> None:
    """Create or check ``out``: a different configuration is refused unless ``force``."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".forcechain-write-test.{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise RunDirectoryError(f"cannot write to {out}: {err.strerror}") from None
    # temporaries of writes that a killed run never finished (not a live run's: runs
    # may share the directory)
    for stale in stale_temporaries(out):
        stale.unlink(missing_ok=True)
    cfg_path = out / "config.toml"
    if force:  # start over, whatever was there
        for p in out.glob("realization_*"):
            p.unlink()
    elif cfg_path.exists():
        try:
            old = Config.from_toml(cfg_path)
        except ConfigError:
            old = None
        if old is None or identity_hash(old) != identity_hash(config):
            raise RunDirectoryError(
                f"{out} holds a run of another configuration; choose another --out "
                "or use --force to start over"
            )
    header = f"# forcechain {__version__}; identity hash {identity_hash(config)}\n"
    _atomic_write_text(cfg_path, header + config.to_toml())


def preflight(config: Config, indices: range) -> None:
    """What can be checked before a run, checked before it (ConfigError): walls that
    move, and an initial state (docs/model.md#initial-state) that every requested
    realization can build — the lattice of its disks must fit the walls at rho_start
    (about a millisecond per thousand disks); and what the engine's law decides
    (forcechain.law.check_runnable: the time step, a fixed skin)."""
    from .initial import initial_state
    from .law import check_runnable
    from .protocols import PROTOCOLS

    check_runnable(config)

    if not config.wall_speed > 0:  # every protocol moves the walls at v_c, or caps them by it
        raise ConfigError(
            "v_c",
            f"must be > 0 to compress (got {config.v_c}); a wall-free set-up is "
            "Simulation.from_state",
        )
    PROTOCOLS[config.protocol].check(config)  # what the protocol needs of the keys
    for k in indices:
        initial_state(config, realization_seed(config.seed, k))


def executor_workers(pool: Executor, jobs: int | None) -> int:
    client = getattr(pool, "forcechain_client", None)
    if client is not None:  # a Dask cluster: its worker threads now
        try:
            return max(1, sum(w["nthreads"] for w in client.scheduler_info()["workers"].values()))
        except Exception:  # the scheduler is gone: the count is only for the report
            return 1
    return int(getattr(pool, "_max_workers", 0) or jobs or 1)


def make_executor(jobs: int | None, executor: Any) -> tuple[Executor, bool]:
    """The executor to use and whether ``run`` owns it (and must shut it down).
    ``executor`` may be an Executor, a ``dask.distributed.Client`` or a scheduler
    address ``tcp://host:port``."""
    if executor is None:
        workers = jobs or os.cpu_count() or 1
        ctx = multiprocessing.get_context("spawn")  # no fork after OpenMP initialised
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init)
        return pool, True
    if isinstance(executor, str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise ConfigError("scheduler", "needs Dask: pip install 'forcechain[dask]'") from None
        if "://" not in executor or not executor.rsplit(":", 1)[-1].isdigit():
            raise ConfigError(
                "scheduler", f"{executor!r} is no scheduler address; give one like tcp://host:8786"
            )
        try:
            client = Client(executor, timeout=10)
        except (OSError, ValueError, TypeError) as err:
            raise ConfigError("scheduler", f"cannot reach {executor}: {err}") from None
        # pure=False: a resubmitted realization (taken over from a dead claim) is a new
        # task, not the cached result of the earlier one under the same key
        pool = client.get_executor(pure=False)
        pool.forcechain_client = client  # closed with the executor (_shutdown)
        # a lost scheduler is reported by the run, in one line; the client's own log of
        # its reconnection attempts (tracebacks at ERROR) is kept quiet meanwhile
        pool.forcechain_loggers = {
            name: logging.getLogger(name).level for name in _DASK_CLIENT_LOGGERS
        }
        for name in _DASK_CLIENT_LOGGERS:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        return pool, True
    if hasattr(executor, "get_executor"):  # a dask.distributed.Client
        return executor.get_executor(pure=False), False
    return executor, False


def run(
    config: Config,
    out: str | Path,
    jobs: int | None = None,
    executor: Any = None,
    force: bool = False,
    on_progress: Callable[..., None] | None = None,
    checkpoint_every: int = 20,
    indices: range | None = None,
) -> RunSummary:
    """Run the ensemble of ``config`` (``config.realizations`` realizations) into ``out``.
    ``indices``: which realizations (default ``range(config.realizations)``); e.g.
    ``range(8, 16)`` on another machine, pooled later with ``forcechain merge``.

    Finished realizations are skipped and unfinished ones resume from their checkpoint,
    so the same call after a crash or Ctrl-C completes the directory. ``on_progress``
    gets ("realization", done, count) as realizations finish and, with the default local
    processes, ("sample:K", samples done, samples) as realization K advances.
    """
    _refuse_in_a_starting_worker()
    point: Point = (config, Path(out)) if indices is None else (config, Path(out), indices)
    summary = run_many([point], jobs, executor, force, on_progress, checkpoint_every)[0]
    if summary.failed or summary.lost:
        raise RealizationsFailed(summary)
    return summary


class RealizationsFailed(RuntimeError):
    """``run`` finished with failed realizations (their reasons in ``summary.failed``);
    the complete ones are on disk and rerunning retries the others."""

    def __init__(self, summary: RunSummary) -> None:
        self.summary = summary
        bad = {**summary.lost, **summary.failed}
        k, reason = next(iter(sorted(bad.items())))
        super().__init__(
            f"{len(bad)} realization(s) of {summary.out} failed (realization {k}: "
            f"{reason}); the {len(summary.completed) + len(summary.skipped)} complete ones "
            "are kept; the exception's .summary has them all"
        )


class WorkerStartError(RuntimeError):
    """The worker processes died before any realization finished."""

    def __init__(self, detail: str) -> None:
        super().__init__(
            f"the worker processes died before any realization finished ({detail}); if "
            "forcechain.run is called from a script, put the call under "
            "'if __name__ == \"__main__\":' (each worker process imports the script again)"
        )


def _refuse_in_a_starting_worker() -> None:
    """A spawned worker imports the user's main script again while it starts; a script
    without the ``__main__`` guard then calls ``run`` in every worker. Such a worker
    says so in one line and exits, which the parent reports as WorkerStartError."""
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        sys.stderr.write(
            "forcechain: a worker process is starting and its import of the main script "
            "called forcechain.run: guard that call with if __name__ == '__main__':\n"
        )
        sys.stderr.flush()
        os._exit(3)


def _check_complete(out: Path, k: int, summary: RunSummary) -> bool:
    """Whether realization k is complete and sound; a damaged file is moved aside (and
    said in the summary's notes) so that the realization is computed again."""
    final = realization_path(out, k)
    if not final.exists():
        return False
    why = realization_damage(final)
    if why is None:
        if not checksum_path(final).exists():
            record_checksum(final)  # written before checksums, or killed just before it
        return True
    moved = move_aside(final)
    summary.notes.append(
        f"realization {k}: {final.name} is damaged ({why}); moved to {moved.name}, "
        "computing it again"
    )
    return False


#: one ensemble of a run: its configuration, directory and, optionally, which
#: realizations (default ``range(config.realizations)``)
Point = tuple[Config, Path] | tuple[Config, Path, range]


def point_indices(point: Point) -> range:
    return point[2] if len(point) > 2 else range(point[0].realizations)  # type: ignore[misc]


def _plan(
    points: list[Point], force: bool
) -> tuple[list[RunSummary], list[tuple[int, int]], list[str]]:
    """The run's plan: each point's directory prepared and summary started, and the
    tasks (point index, realization) not yet complete, with each point's configuration
    as TOML (what a worker receives)."""
    summaries, tasks, tomls = [], [], []
    for index, point in enumerate(points):
        config, out = point[0], point[1]
        prepare_directory(config, out, force)
        summary = RunSummary(out=out, R=config.realizations)
        summaries.append(summary)
        tomls.append(config.to_toml())
        for k in point_indices(point):
            if _check_complete(out, k, summary):
                summary.skipped.append(k)
            else:
                tasks.append((index, k))
    return summaries, tasks, tomls


class _ProgressPump:
    """Per-sample progress from local worker processes: a managed queue the workers put
    (k, samples done, samples, status) on, and a thread that passes each item to
    ``on_progress`` as it comes. ``reporter`` is what the workers get (None: no
    progress, as with a Dask cluster)."""

    def __init__(self, on_progress: Callable[..., None] | None, local: bool) -> None:
        self.manager = self.queue = self.thread = None
        self.reporter = None
        if on_progress is None or not local:
            return
        self.manager = SyncManager(ctx=multiprocessing.get_context("spawn"))
        self.manager.start(_manager_init)
        self.queue = queue = self.manager.Queue()

        def pump() -> None:
            while True:
                try:
                    item = queue.get()
                except (EOFError, OSError):  # the manager is gone: no more progress
                    return
                if item is None:
                    return
                k, done_samples, count, status = item
                on_progress(f"sample:{k}", done_samples, count, status)

        self.thread = threading.Thread(target=pump, daemon=True)
        self.thread.start()
        self.reporter = QueueReporter(queue)

    def close(self) -> None:
        if self.queue is None:
            return
        self.queue.put(None)
        self.thread.join(timeout=5)  # type: ignore[union-attr]
        self.manager.shutdown()  # type: ignore[union-attr]


def _record(summary: RunSummary, k: int, fut: Future, start_error: bool, local: bool) -> bool:
    """Record realization k's finished task in its summary; False when another run holds
    it (the poll waits for it), else True (the realization is finished for this run).
    ``start_error``: a broken pool means the workers could not start (this run's own
    pool, nothing completed yet): WorkerStartError. ``local``: this run's own processes
    (else a lost Dask scheduler is said as such)."""
    try:
        result = fut.result()
    except BrokenProcessPool as err:
        if start_error:
            raise WorkerStartError(str(err)) from None
        result = {"status": "failed", "reason": f"its worker process died: {err}"}
    except OSError as err:  # the file system (a full disk): stop, resumable
        summary.io_errors[k] = f"{type(err).__name__}: {err}"
        return True
    except Exception as err:  # a crashed worker: report it, keep the others
        if type(err).__name__ == "CancelledError" and not local:
            # the Dask scheduler went away: its workers may still finish it
            summary.lost[k] = "the Dask scheduler was lost"
            return True
        result = {"status": "failed", "reason": f"{type(err).__name__}: {err}"}
    summary.notes.extend(result.get("notes", []))
    status = result["status"]
    if status == "stopped":  # its worker was sent SIGTERM alone
        summary.notes.append(f"realization {k}: its worker was stopped; rerun to resume it")
    elif status == "claimed":
        return False
    elif status == "failed":
        summary.failed[k] = result["reason"]
    elif status == "done":
        summary.by_others.append(k)
    else:
        summary.completed.append(k)
        summary.engine_seconds += result["engine_seconds_now"]
        if result.get("samples_over_damping_bound"):
            summary.over_damping_bound[k] = result["samples_over_damping_bound"]
    return True


def _poll_held(out: Path, k: int, summary: RunSummary) -> str | None:
    """A realization another run holds: "done" (it wrote the file), "failed" (its
    failure is recorded and the claim is gone), "take" (its run stopped or died: take it
    over), or None (still held)."""
    if realization_path(out, k).exists():
        summary.by_others.append(k)
        return "done"
    failed = realization_path(out, k, "failed.json")
    if failed.exists() and not claim_path(out, k).exists():
        summary.failed[k] = str(json.loads(failed.read_text()).get("reason", "failed"))
        return "failed"
    if not claim_path(out, k).exists() or is_stale(claim_path(out, k)):
        return "take"
    return None


def _write_manifest(summary: RunSummary, point: Point, wall: float) -> None:
    """run.json: what the files say of the point's realizations (another run may have
    added some), the run's identity and its last timings."""
    config, out = point[0], point[1]
    complete = sorted(int(p.stem.split("_")[1]) for p in out.glob("realization_*.h5"))
    failed = {}
    for k in point_indices(point):
        path = realization_path(out, k, "failed.json")
        if k in complete:
            continue
        if k in summary.failed:  # a worker that crashed writes no failed.json
            failed[str(k)] = summary.failed[k]
        elif path.exists():
            failed[str(k)] = json.loads(path.read_text())["reason"]
    manifest = {
        "version": __version__,
        "identity_hash": identity_hash(config),
        "R": config.realizations,
        "requested": [point_indices(point).start, point_indices(point).stop - 1],
        "complete": complete,
        "failed": failed,
        "last_wall_seconds": wall,
        "last_engine_seconds": summary.engine_seconds,
    }
    _atomic_write_text(out / "run.json", json.dumps(manifest, indent=1))


def run_many(
    points: list[Point],
    jobs: int | None = None,
    executor: Any = None,
    force: bool = False,
    on_progress: Callable[..., None] | None = None,
    checkpoint_every: int = 20,
) -> list[RunSummary]:
    """Several ensembles through one pool of workers (a sweep). Other runs may share the
    directories: realizations they hold are waited for, and taken over if they die.
    In four parts: the plan (_plan), the progress pump (_ProgressPump), the scheduler
    loop below (results recorded by _record, realizations held by other runs polled by
    _poll_held) and the manifests (_write_manifest)."""
    start = time.perf_counter()
    for point in points:  # bad input is refused before anything is created
        preflight(point[0], point_indices(point))
    # a scheduler that cannot be reached is refused before any directory is made
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        pool, owned = make_executor(jobs, executor)
    except BaseException:
        signal.signal(signal.SIGINT, previous)
        raise
    n_workers = executor_workers(pool, jobs)  # before a Dask client closes
    try:
        summaries, tasks, tomls = _plan(points, force)
    except BaseException:
        signal.signal(signal.SIGINT, previous)
        if owned:
            _shutdown(pool, wait=False)
        raise
    # Workers and the progress manager are spawned with SIGINT ignored (a child inherits
    # that through exec), so Ctrl-C reaches only this process, which stops them cleanly.
    total = len(tasks)
    local = owned and isinstance(pool, ProcessPoolExecutor)
    progress = _ProgressPump(on_progress, local)

    def submit(index: int, k: int) -> Future[dict[str, Any]]:
        out = points[index][1]
        realization_path(out, k, "failed.json").unlink(missing_ok=True)
        return pool.submit(
            run_realization, tomls[index], str(out), k, checkpoint_every, 60.0, progress.reporter
        )

    done = 0

    def finished() -> None:
        nonlocal done
        done += 1
        if on_progress is not None:
            on_progress("realization", done, total)

    # SIGTERM (a batch system's stop, kill PID) stops the run as Ctrl-C does
    previous_term = None
    if threading.current_thread() is threading.main_thread():
        previous_term = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        futures = {submit(index, k): (index, k) for index, k in tasks}
        signal.signal(signal.SIGINT, previous)
        waiting: set[tuple[int, int]] = set()  # held by another run
        while futures or waiting:
            if futures:
                ready, _ = wait(
                    futures, timeout=POLL_SECONDS if waiting else None, return_when=FIRST_COMPLETED
                )
            else:
                time.sleep(POLL_SECONDS)
                ready = set()
            for fut in ready:
                index, k = futures.pop(fut)
                start_error = owned and not any(x.completed for x in summaries)
                if _record(summaries[index], k, fut, start_error, local):
                    finished()
                else:
                    waiting.add((index, k))
            for index, k in sorted(waiting):
                verdict = _poll_held(points[index][1], k, summaries[index])
                if verdict is not None:
                    waiting.discard((index, k))
                if verdict in ("done", "failed"):
                    finished()
                elif verdict == "take":  # its run stopped or died: take it over
                    futures[submit(index, k)] = (index, k)
    except KeyboardInterrupt:
        if owned:  # each worker checkpoints at its next sample and stops (SIGTERM)
            _stop_workers(pool)
            owned = False
            # a worker killed before it released its claim (after the grace period, or by
            # a pool that broke) leaves it behind: its process is gone, so the claim is
            # stale, and this run gives it back instead of leaving it to the next run
            for point in points:
                for path in point[1].glob("realization_*.claim"):
                    if is_stale(path):
                        path.unlink(missing_ok=True)
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
        if previous_term is not None:
            signal.signal(signal.SIGTERM, previous_term)
        if owned:
            _shutdown(pool, wait=True)
        progress.close()
    wall = time.perf_counter() - start
    workers = min(n_workers, max(1, total))
    for summary, point in zip(summaries, points, strict=True):
        out = point[1]
        summary.wall_seconds = wall
        summary.workers = workers
        summary.completed.sort()
        summary.by_others.sort()
        for stale in stale_temporaries(out):  # left by killed workers of this run
            stale.unlink(missing_ok=True)
        if summary.io_errors:
            continue  # the disk refuses writes; the files say where the run stands
        _write_manifest(summary, point, wall)
    return summaries
