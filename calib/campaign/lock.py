"""One campaign at a time in a folder: an exclusive lock held while ``calib run`` works there."""

from __future__ import annotations

import fcntl
import os
import re
import signal
import socket
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from calib.errors import CalibError

#: the file a running campaign holds locked in its folder
LOCK_FILE = ".campaign.lock"


@contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """An exclusive lock on campaign folder ``out`` while a campaign runs in it: a second
    ``calib run`` there (a batch job resubmitted, make run twice) would claim the first
    one's running rows and run the same simulations in the same run folders. The lock
    goes with the process, a killed one included; the file stays (removing it would race)."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / LOCK_FILE, "a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise CalibError(
                f"another calib run is working on {out} ({holder}): wait for it to end, or stop "
                f"it (calib stop {out}); two at once would run the same simulations twice"
            ) from None
        fh.truncate(0)
        fh.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
        fh.flush()
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def lock_holder(out: Path) -> tuple[int, str] | None:
    """(pid, host) of the calib run that holds campaign folder ``out`` now (as its lock
    file says), or None when none does. (0, "") if the file cannot be read as written."""
    path = Path(out) / LOCK_FILE
    if not path.is_file():
        return None
    with open(path) as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            m = re.fullmatch(r"pid (\d+) on (\S+)", fh.read().strip())
            return (int(m[1]), m[2]) if m else (0, "")
        fcntl.flock(fh, fcntl.LOCK_UN)
    return None


def interrupt_holder(out: Path) -> int:
    """SIGTERM to the calib run working on ``out`` (``calib stop --now``): it stops its
    running simulations, which keep their checkpoints, and exits. Returns its pid, or 0
    when no calib run works there. A run on another host is a CalibError: a pid names
    a process on its own host only."""
    holder = lock_holder(out)
    if holder is None:
        return 0
    pid, host = holder
    if host != socket.gethostname() or pid <= 0:
        raise CalibError(
            f"the calib run working on {out} runs on {host or 'a host its lock file does not name'}, "
            f"not here ({socket.gethostname()}): stop it there, or without --now (calib stop {out}: "
            "it exits once its running simulations end)"
        )
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        return 0
    return pid
