"""Run directories that survive damage and sharing: checksums, repair, claims, a full
disk, and ``run`` ending with its analysis (docs/file-format.md). Real processes, real
files, real SIGKILLs; every wait polls for the state it needs."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import forcechain as fc
from forcechain.runner import realization_path, run_realization

from .test_runner import assert_same_results, small_ensemble


def cli(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "forcechain.cli", *map(str, args)], capture_output=True, text=True
    )


def start_cli(*args: str | Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "forcechain.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: SIGKILL reaches its workers
    )


def poll(condition, timeout: float = 60.0) -> None:  # type: ignore[no-untyped-def]
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError("the state waited for did not come")
        time.sleep(0.02)


def config_file(tmp_path: Path, **changes: object) -> Path:
    path = tmp_path / "cfg.toml"
    path.write_text(small_ensemble(**changes).to_toml())
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The clean run every fault must end identical to."""
    out = tmp_path_factory.mktemp("clean") / "run"
    fc.run(small_ensemble(), out, jobs=1)
    return out


def copy_run(reference: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(reference, out)
    return out


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def test_run_ends_with_its_analysis(tmp_path: Path) -> None:
    cfg = config_file(tmp_path, realizations=2)
    res = cli("run", cfg, "--out", tmp_path / "a", "-j", "1")
    assert res.returncode == 0, res.stderr
    assert "summary.json" in res.stdout and "rho_J" in res.stdout
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["R"] == 2
    assert (tmp_path / "a" / "ensemble.h5").is_file()
    assert list((tmp_path / "a" / "figures").glob("*.png"))
    res = cli("run", cfg, "--out", tmp_path / "b", "-j", "1", "--no-analyze")
    assert res.returncode == 0, res.stderr
    assert not (tmp_path / "b" / "summary.json").exists()
    assert not (tmp_path / "b" / "figures").exists()


def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def flip_a_bit(path: Path) -> None:
    """One bit in the middle of a sample dataset's stored bytes."""
    with h5py.File(path, "r") as h5:
        offset = h5["samples/Z"].id.get_offset()
    with open(path, "r+b") as fh:
        fh.seek(offset + 3)
        byte = fh.read(1)[0]
        fh.seek(offset + 3)
        fh.write(bytes([byte ^ 0x10]))


@pytest.mark.parametrize("fault", [truncate, flip_a_bit])
def test_damaged_realization_file(fault, reference: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = copy_run(reference, tmp_path)
    damaged = realization_path(out, 1)
    fault(damaged)
    # analyze refuses, naming the file and the remedy
    res = cli("analyze", out)
    assert res.returncode == 2
    line = one_line(res.stderr)
    assert "realization_0001.h5" in line and "--skip-damaged" in line and "forcechain run" in line
    # or analyses the rest and says which it skipped
    res = cli("analyze", out, "--skip-damaged")
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["skipped_damaged"]) == ["realization_0001.h5"] and summary["R"] == 2
    # run moves it aside, says so in one line, and recomputes it bit for bit
    res = cli("run", config_file(tmp_path), "--out", out, "-j", "1", "--no-analyze")
    assert res.returncode == 0, res.stderr
    notes = [x for x in res.stdout.splitlines() if "is damaged" in x]
    assert len(notes) == 1 and "moved to realization_0001.h5.damaged" in notes[0]
    assert (out / "realization_0001.h5.damaged").exists()
    (out / "realization_0001.h5.damaged").unlink()
    assert_same_results(reference, out)


def interrupted(tmp_path: Path, after_samples: int = 30) -> Path:
    """Realization 0 stopped after some samples with both checkpoint generations
    (checkpoints every 5 samples), realizations 1 and 2 not started."""
    out = tmp_path / "run"
    cfg = small_ensemble()
    fc.runner.prepare_directory(cfg, out)

    class Stop(Exception):
        pass

    def stop(k: int, done: int, total: int, status: str = "") -> None:
        if done == after_samples:
            raise Stop

    with pytest.raises(Stop):
        run_realization(cfg.to_toml(), str(out), 0, checkpoint_every=5, report=stop)
    assert realization_path(out, 0, "ckpt.npz").exists()
    assert realization_path(out, 0, "ckpt.prev.npz").exists()
    assert not realization_path(out, 0, "claim").exists()  # released on the way out
    return out


def resume_matches(reference: Path, out: Path, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    res = cli("run", config_file(tmp_path), "--out", out, "-j", "1", "--no-analyze")
    assert res.returncode == 0, res.stderr
    assert_same_results(reference, out)
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["complete"] == [0, 1, 2] and manifest["failed"] == {}
    assert "0 failed" in res.stdout
    assert not list(out.glob("*.npz")) and not list(out.glob("*.tmp"))
    assert not list(out.glob("*.claim")) and not list(out.glob("*.failed.json"))
    return res


def test_truncated_checkpoint_falls_back_to_the_previous_one(
    reference: Path, tmp_path: Path
) -> None:
    out = interrupted(tmp_path)
    truncate(realization_path(out, 0, "ckpt.npz"))
    res = resume_matches(reference, out, tmp_path)
    assert "checkpoint realization_0000.ckpt.npz is damaged" in res.stdout


def test_damaged_snapshot_falls_back_to_the_previous_checkpoint(
    reference: Path, tmp_path: Path
) -> None:
    # checkpoints after 25 samples (3 snapshots: rho 0.60, 0.65, 0.70) and after 20 (2)
    out = interrupted(tmp_path, after_samples=25)
    truncate(realization_path(out, 0, "snap_0002.npz"))  # only the newer one counts it
    res = resume_matches(reference, out, tmp_path)
    assert "realization_0000.ckpt.npz is damaged" in res.stdout


def test_deleted_checkpoints_restart_the_realization(reference: Path, tmp_path: Path) -> None:
    out = interrupted(tmp_path)
    realization_path(out, 0, "ckpt.npz").unlink()
    realization_path(out, 0, "ckpt.prev.npz").unlink()
    resume_matches(reference, out, tmp_path)


def test_both_checkpoints_damaged_restart_the_realization(reference: Path, tmp_path: Path) -> None:
    out = interrupted(tmp_path)
    truncate(realization_path(out, 0, "ckpt.npz"))
    flip = realization_path(out, 0, "ckpt.prev.npz")
    flip.write_bytes(flip.read_bytes()[:100])
    res = resume_matches(reference, out, tmp_path)
    assert "starting it over" in res.stdout


@pytest.fixture(scope="module")
def reference6(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("clean6") / "run"
    fc.run(small_ensemble(realizations=6, N=200), out, jobs=1)
    return out


@pytest.mark.parametrize("runs", [2, 3])
def test_concurrent_runs_share_a_directory(runs: int, reference6: Path, tmp_path: Path) -> None:
    """Several runs on one directory at once split the realizations: each is computed
    once, every run exits 0, and the files are those of a single run."""
    cfg = config_file(tmp_path, realizations=6, N=200)
    out = tmp_path / "shared"
    procs = [start_cli("run", cfg, "--out", out, "-j", "1", "--no-analyze") for _ in range(runs)]
    outputs = [p.communicate(timeout=300) for p in procs]
    for p, (_, stderr) in zip(procs, outputs, strict=True):
        assert p.returncode == 0, stderr
    computed = 0
    for stdout, _ in outputs:
        line = next(x for x in stdout.splitlines() if "realizations run" in x)
        computed += int(line.split(": ")[1].split()[0])
    assert computed == 6  # none twice
    assert_same_results(reference6, out)
    assert json.loads((out / "run.json").read_text())["complete"] == list(range(6))


def test_sigkill_while_holding_a_claim_is_taken_over(reference: Path, tmp_path: Path) -> None:
    cfg = config_file(tmp_path)
    out = tmp_path / "run"
    proc = start_cli("run", cfg, "--out", out, "-j", "1", "--no-analyze", "--checkpoint-every", "5")
    poll(lambda: realization_path(out, 1, "ckpt.npz").exists())
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    claim = realization_path(out, 1, "claim")
    assert claim.exists()  # left behind by the dead worker
    holder = json.loads(claim.read_text())
    assert holder["pid"] != proc.pid  # the worker's pid, not the command's
    resume_matches(reference, out, tmp_path)


def test_a_live_claim_is_respected_and_waited_for(reference: Path, tmp_path: Path) -> None:
    """A claim held by a live process of this host is not taken: the run waits for it,
    and computes the realization itself once the claim is released unfinished."""
    from forcechain.io.claims import try_claim

    cfg = config_file(tmp_path)
    out = tmp_path / "run"
    fc.runner.prepare_directory(small_ensemble(), out)
    held = try_claim(out, 2)
    assert held is not None and try_claim(out, 2) is None
    proc = start_cli("run", cfg, "--out", out, "-j", "1", "--no-analyze")
    poll(lambda: realization_path(out, 1).exists())
    assert not realization_path(out, 2).exists() and proc.poll() is None  # waiting
    held.release()
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert_same_results(reference, out)


def test_full_disk_exits_1_and_resumes_after_space_is_freed(
    reference: Path, tmp_path: Path
) -> None:
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=700k", "tmpfs", str(mnt)])
    if mounted.returncode != 0:
        pytest.skip("tmpfs cannot be mounted here")
    try:
        cfg = config_file(tmp_path)
        out = mnt / "run"
        res = cli("run", cfg, "--out", out, "-j", "1", "--no-analyze")
        assert res.returncode == 1
        line = one_line(res.stderr)
        assert "No space left on device" in line and "rerun" in line
        complete = sorted(out.glob("realization_*.h5"))
        assert len(complete) < 3
        before = {p.name: p.read_bytes() for p in complete}
        subprocess.run(["mount", "-o", "remount,size=20m", str(mnt)], check=True)
        res = cli("run", cfg, "--out", out, "-j", "1", "--no-analyze")
        assert res.returncode == 0, res.stderr
        for name, data in before.items():  # nothing complete was lost or rewritten
            assert (out / name).read_bytes() == data
        assert_same_results(reference, out)
    finally:
        subprocess.run(["umount", str(mnt)])


def test_complete_files_carry_a_verified_checksum(reference: Path) -> None:
    from forcechain.io.integrity import checksum_path, damage

    for k in range(3):
        path = realization_path(reference, k)
        assert checksum_path(path).exists()
        assert damage(path) is None
    assert np.all(fc.open(reference).samples("Z") >= 0)


def test_failed_realizations_leave_the_complete_ones_analysed(tmp_path: Path) -> None:
    """An overlap limit of 0.08 d stops three of the four realizations (their densest
    overlaps reach 0.081-0.093 d; realization 0 stays at 0.068): run exits 1, says so,
    and still analyses the complete one."""
    cfg = config_file(tmp_path, realizations=4, max_overlap=0.08)
    res = cli("run", cfg, "--out", tmp_path / "run", "-j", "1")
    assert res.returncode == 1
    assert res.stdout.count("failed: an overlap of") == 3
    assert "analysis (the 1 complete ones; 3 failed)" in res.stdout
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["R"] == 1 and summary["unfinished"] == 3
    manifest = json.loads((tmp_path / "run" / "run.json").read_text())
    assert manifest["complete"] == [0] and sorted(manifest["failed"]) == ["1", "2", "3"]


def test_api_run_raises_when_realizations_failed(tmp_path: Path) -> None:
    """fc.run never returns normally with failed realizations: it raises, and the
    exception carries the summary (the complete ones are on disk)."""
    cfg = small_ensemble(realizations=4, max_overlap=0.08)  # as the test above: 3 fail
    with pytest.raises(fc.RealizationsFailed, match="3 realization") as err:
        fc.run(cfg, tmp_path / "run", jobs=1)
    assert sorted(err.value.summary.failed) == [1, 2, 3]
    assert err.value.summary.completed == [0]
    assert sorted(p.name for p in (tmp_path / "run").glob("*failure*.npz"))  # kept beside


def test_a_script_without_the_main_guard_is_told_so(tmp_path: Path) -> None:
    """The README's example without its guard: each worker says in one line why it
    stops, and the script's fc.run raises WorkerStartError naming the remedy."""
    script = tmp_path / "noguard.py"
    script.write_text(
        "import forcechain as fc\n"
        f"cfg = fc.Config().replace(**{dict(N=60, v_c=0.01, rho_start=0.6, realizations=2)!r})\n"
        f"fc.run(cfg, {str(tmp_path / 'out')!r}, jobs=2)\n"
    )
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 1
    # one line per worker that got that far (the pool stops the other once one dies)
    assert 1 <= res.stderr.count("guard that call with if __name__ == '__main__'") <= 2
    assert res.stderr.count("Traceback") == 1  # the script's own, not one per worker
    assert "WorkerStartError" in res.stderr and "__main__" in res.stderr.splitlines()[-1]
