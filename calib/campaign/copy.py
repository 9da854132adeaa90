"""A campaign's results without its run folders: the store and the beds' records, copied
into another folder (``calib run --mirror``, ``make publish``). Such a copy resumes the
campaign on another machine and rebuilds its report (``calib report``, ``calib paper``)."""

from __future__ import annotations

from pathlib import Path

from calib.beds import copy_bed_records
from calib.store import STORE_FILE, copy_store


def copy_campaign(src: Path, dst: Path) -> Path:
    """Copy campaign folder ``src``'s store (consistent while it runs) and its beds'
    records into ``dst``; returns the copied store's path. Run folders, bed restarts and
    dumps stay behind."""
    src, dst = Path(src), Path(dst)
    copy_store(src / STORE_FILE, dst / STORE_FILE)
    copy_bed_records(src / "beds", dst / "beds")
    return dst / STORE_FILE
