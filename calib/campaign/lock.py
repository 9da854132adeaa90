"""One campaign at a time in a folder: an exclusive lock held while ``calib run`` works there."""

from __future__ import annotations

import fcntl
import os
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
