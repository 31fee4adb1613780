"""The faults of docs/file-format.md ("Damage and repair"), tried on a small ensemble with
the command line, as a user would meet them. Prints one Markdown row per fault: the
exit codes, the line printed, and whether the end state equals a clean run's datasets.
The same faults are asserted in tests/unit/test_run_directories.py. About a minute.

    python docs/scripts/run_directory_faults.py        (root, for the full-disk row)
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

import forcechain as fc

CFG = fc.Config().replace(
    N=150,
    v_c=0.004,
    rho_start=0.6,
    rho_end=0.86,
    d_rho_sample=0.005,
    d_rho_snapshot=0.05,
    realizations=4,
)


def cli(*args: object, background: bool = False):  # type: ignore[no-untyped-def]
    cmd = [sys.executable, "-m", "forcechain.cli", *map(str, args)]
    if background:
        return subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
        )
    return subprocess.run(cmd, capture_output=True, text=True)


def datasets(out: Path) -> dict[str, np.ndarray]:
    found: dict[str, np.ndarray] = {}
    for path in sorted(out.glob("realization_*.h5")):
        with h5py.File(path, "r") as h5:
            h5.visititems(
                lambda n, o, s=path.name: (
                    found.__setitem__(f"{s}/{n}", o[()]) if isinstance(o, h5py.Dataset) else None
                )
            )
    return found


def same(a: Path, b: Path) -> str:
    da, db = datasets(a), datasets(b)
    ok = da.keys() == db.keys() and all(np.array_equal(da[k], db[k], equal_nan=True) for k in da)
    return "yes" if ok else "NO"


def said(res) -> str:  # type: ignore[no-untyped-def]
    lines = [x.strip() for x in (res.stderr + res.stdout).splitlines()]
    keys = ("damaged", "error", "starting it over", "by another run", "realizations run")
    return "; ".join(x for x in lines if any(k in x for k in keys))[:230]


def main() -> None:
    root = Path(tempfile.mkdtemp())
    toml = root / "cfg.toml"
    toml.write_text(CFG.to_toml())
    clean = root / "clean"
    fc.run(CFG, clean, jobs=1)
    run = ("run", toml, "-j", "1", "--no-analyze", "--checkpoint-every", "5")
    rows = []

    def fresh(name: str) -> Path:
        out = root / name
        shutil.copytree(clean, out)
        return out

    def truncate(p: Path) -> None:
        p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])

    for name, fault in (
        ("truncated realization file", truncate),
        ("bit flip in a dataset", "flip"),
    ):
        out = fresh(name.replace(" ", "_"))
        target = out / "realization_0001.h5"
        if fault == "flip":
            with h5py.File(target, "r") as h5:
                offset = h5["samples/Z"].id.get_offset() + 3
            with open(target, "r+b") as fh:
                fh.seek(offset)
                b = fh.read(1)[0]
                fh.seek(offset)
                fh.write(bytes([b ^ 0x10]))
        else:
            fault(target)
        a = cli("analyze", out)
        s = cli("analyze", out, "--skip-damaged")
        r = cli(*run, "--out", out)
        (out / "realization_0001.h5.damaged").unlink()
        rows.append(
            (
                name,
                f"analyze {a.returncode}, --skip-damaged {s.returncode}, run {r.returncode}",
                said(a) + " / " + said(r),
                same(clean, out),
            )
        )

    def killed(name: str) -> Path:
        out = root / name
        p = cli(*run, "--out", out, background=True)
        while not (out / "realization_0001.ckpt.prev.npz").exists():
            time.sleep(0.02)
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return out

    for name in ("truncated checkpoint", "deleted checkpoints", "SIGKILL holding a claim"):
        out = killed(name.replace(" ", "_"))
        if name == "truncated checkpoint":
            truncate(out / "realization_0001.ckpt.npz")
        elif name == "deleted checkpoints":
            for p in out.glob("realization_0001.ckpt*"):
                p.unlink()
        r = cli(*run, "--out", out)
        rows.append((name, f"run {r.returncode}", said(r), same(clean, out)))

    for n in (2, 3):
        out = root / f"concurrent{n}"
        procs = [cli(*run, "--out", out, background=True) for _ in range(n)]
        outs = [p.communicate() for p in procs]
        text = " | ".join(said(type("R", (), {"stdout": o, "stderr": e})) for o, e in outs)
        codes = ", ".join(str(p.returncode) for p in procs)
        rows.append((f"{n} concurrent runs", f"run {codes}", text, same(clean, out)))

    mnt = root / "tmpfs"
    mnt.mkdir()
    if (
        subprocess.run(["mount", "-t", "tmpfs", "-o", "size=900k", "tmpfs", str(mnt)]).returncode
        == 0
    ):
        try:
            r1 = cli(*run, "--out", mnt / "run")
            subprocess.run(["mount", "-o", "remount,size=30m", str(mnt)], check=True)
            r2 = cli(*run, "--out", mnt / "run")
            rows.append(
                (
                    "full disk (900 kB tmpfs), then space freed",
                    f"run {r1.returncode}, rerun {r2.returncode}",
                    said(r1),
                    same(clean, mnt / "run"),
                )
            )
        finally:
            subprocess.run(["umount", str(mnt)])
    print("| fault | exit codes | printed | end state = clean run |\n|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(str(c).replace("|", "/") for c in row) + " |")
    shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
