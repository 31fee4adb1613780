"""Claims: several runs share one directory without computing a realization twice.

A worker claims realization K before computing it by creating ``realization_K.claim``
with ``O_CREAT | O_EXCL`` (atomic on local filesystems and on NFSv3 and later). The file
holds the host, the pid and a random token; its modification time is a heartbeat,
renewed every ``HEARTBEAT`` seconds by a thread while the realization runs. A claim is
stale, and may be taken over, when its process is gone (same host: the pid no longer
exists) or its heartbeat is older than ``STALE_AFTER`` seconds (any host). Takeover
renames the stale file to a unique name first, so of several runs that see it stale
only one takes it. Why files and not ``fcntl`` locks: docs/file-format.md.
"""

from __future__ import annotations

import json
import os
import threading
import time
import uuid
from pathlib import Path

from .atomic import host_name, pid_alive

#: seconds between heartbeats of a live claim
HEARTBEAT = float(os.environ.get("FORCECHAIN_CLAIM_HEARTBEAT", "10"))
#: a claim whose heartbeat is older than this is stale [s]
STALE_AFTER = float(os.environ.get("FORCECHAIN_CLAIM_STALE_AFTER", "120"))


def claim_path(out: Path, k: int) -> Path:
    return out / f"realization_{k:04d}.claim"


def _stale_token(path: Path, stale_after: float | None = None) -> str | None:
    """The content of the claim at ``path`` if it is stale, else None."""
    stale_after = STALE_AFTER if stale_after is None else stale_after
    try:
        age = time.time() - path.stat().st_mtime
        text = path.read_text()
    except FileNotFoundError:
        return None
    try:
        holder = json.loads(text)
        if holder["host"] == host_name() and not pid_alive(int(holder["pid"])):
            return text
    except (ValueError, KeyError, TypeError):
        pass  # being written (empty) or foreign: judge by the heartbeat alone
    return text if age > stale_after else None


def is_stale(path: Path, stale_after: float | None = None) -> bool:
    """Whether the claim at ``path`` may be taken over (False if it vanished)."""
    return _stale_token(path, stale_after) is not None


class Claim:
    """A held claim; ``release()`` (or leaving the ``with`` block) gives it up."""

    def __init__(self, path: Path, token: str) -> None:
        self.path = path
        self.token = token
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)
        self._beat.start()

    def _heartbeat(self) -> None:
        while not self._stop.wait(HEARTBEAT):
            try:
                os.utime(self.path)
            except OSError:
                return  # taken over or the directory is gone: nothing to renew

    def held(self) -> bool:
        try:
            return json.loads(self.path.read_text()).get("token") == self.token
        except (OSError, ValueError):
            return False

    def release(self) -> None:
        self._stop.set()
        if self.held():
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> Claim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _create(path: Path) -> Claim | None:
    token = uuid.uuid4().hex
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return None
    with os.fdopen(fd, "w") as fh:
        json.dump(
            {
                "host": host_name(),
                "pid": os.getpid(),
                "token": token,
                "since": time.time(),
            },
            fh,
        )
        fh.flush()
        os.fsync(fh.fileno())
    return Claim(path, token)


def try_claim(out: Path, k: int) -> Claim | None:
    """Claim realization ``k`` of ``out``; None while another live process holds it."""
    path = claim_path(out, k)
    held = _create(path)
    if held is not None:
        return held
    seen = _stale_token(path)
    if seen is None:
        return None
    aside = path.with_name(f"{path.name}.stale.{uuid.uuid4().hex}")
    try:
        path.rename(aside)  # only one of several contenders succeeds
    except FileNotFoundError:
        return None
    if aside.read_text() != seen:  # another run took it over meanwhile: give it back
        try:
            os.link(aside, path)
        except FileExistsError:
            pass
        aside.unlink(missing_ok=True)
        return None
    aside.unlink(missing_ok=True)
    return _create(path)
