"""Campaigns on a Dask LocalCluster with two workers and real LIGGGHTS (tiny piles):
the same results as the local pool, a worker killed mid-run, then resume."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest
from tests_support import tiny_doe

from calib.campaign import run_campaign
from calib.doe import load_doe
from calib.store import Store

pytestmark = pytest.mark.liggghts
pytest.importorskip("distributed")


def test_dask_campaign_and_lost_worker(tmp_path):
    from calib.executors import DaskExecutor

    doe = load_doe(tiny_doe(tmp_path, budget=4, jobs=2))
    ex = DaskExecutor(jobs=2)
    killed = []

    def kill_one_worker_when_busy():
        # wait until a LIGGGHTS run is going, then SIGKILL one worker process (its nanny restarts it)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            busy = ex.client.processing()
            addr = next((a for a, tasks in busy.items() if tasks), None)
            if addr:
                time.sleep(2)
                pid = ex.client.run(os.getpid)[addr]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.5)

    t = threading.Thread(target=kill_one_worker_when_busy, daemon=True)
    t.start()
    try:
        run_campaign(doe, tmp_path / "out", quiet=True, executor=ex)
    finally:
        ex.shutdown()
    t.join(timeout=5)
    assert killed, "no worker was killed"
    recs = Store(tmp_path / "out" / "campaign.sqlite").records()
    assert len(recs) == 4 and len({r.key for r in recs}) == 4
    done = [r for r in recs if r.status == "completed"]
    assert len(done) >= 3  # Dask retried the lost task, or it is marked to rerun
    # resume with the local pool: only runs lost with their worker are started again
    again = run_campaign(load_doe(Path(doe.source)), tmp_path / "out", quiet=True)
    assert again.started == 4 - len(done)
    assert all(r.status == "completed" for r in Store(tmp_path / "out" / "campaign.sqlite").records())
    # no LIGGGHTS rank outlived its worker
    time.sleep(1)
    assert not [p for p in os.listdir("/proc") if p.isdigit() and _is_our_liggghts(p, tmp_path)]


def _is_our_liggghts(pid: str, root: Path) -> bool:
    """A live LIGGGHTS process running in one of this test's run folders."""
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
        cwd = os.readlink(f"/proc/{pid}/cwd")
    except (FileNotFoundError, ProcessLookupError, PermissionError, IndexError, OSError):
        return False
    return any(c.endswith(b"liggghts") for c in cmd) and state not in ("Z", "X") and cwd.startswith(str(root))
