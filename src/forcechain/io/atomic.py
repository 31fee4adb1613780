"""Atomic file replacement: write a temporary file beside the target, fsync, rename,
fsync the directory.

A reader (or a process killed at any moment, or a machine that loses power) sees either
the old file or the new one, never a half-written one. A failed write (a full disk:
ENOSPC) removes its temporary file and leaves the old file in place.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

#: a temporary of another host this old [s] belongs to no live write
STALE_TEMPORARY = 600.0


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this host (one of another user's counts). A
    zombie (exited, not yet reaped by its parent: a killed worker whose parent has not
    waited) is not alive: its claims must be taken over at once."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # Linux: the state letter follows the parenthesised command name
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return True
    return state not in ("Z", "X")


def host_name() -> str:
    """This host's name in claims and temporary names: ``FORCECHAIN_HOST`` if set (so
    that a test, or two containers sharing one kernel's process table, can act as two
    hosts), else the machine's. Only files of this host are judged by their pid."""
    return os.environ.get("FORCECHAIN_HOST") or socket.gethostname()


def _owner_tag() -> str:
    """``PID-HOST`` in temporary names, so a later run can tell a dead writer's leftovers."""
    return f"{os.getpid()}-{host_name().replace('.', '_').replace('-', '_')}"


def stale_temporaries(directory: Path) -> list[Path]:
    """Temporaries in ``directory`` whose writer is gone: same host and the pid does not
    exist, or (another host, or a name without an owner) older than STALE_TEMPORARY."""
    host = host_name().replace(".", "_").replace("-", "_")
    stale = []
    for tmp in directory.glob("*.tmp"):
        parts = tmp.name.split(".")
        owner = parts[-3] if len(parts) >= 3 else ""
        pid, _, owner_host = owner.partition("-")
        try:
            if owner_host == host and pid.isdigit():
                if not pid_alive(int(pid)):
                    stale.append(tmp)
            elif time.time() - tmp.stat().st_mtime > STALE_TEMPORARY:
                stale.append(tmp)
        except FileNotFoundError:
            continue
    return stale


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path`` atomically."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(
        prefix=f"{path.name}.{_owner_tag()}.", suffix=".tmp", dir=path.parent
    )
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, _default_mode())  # mkstemp makes 0600; results are for sharing
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    fsync_directory(path.parent)


def fsync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable (the entry itself is data too)."""
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
