"""Shared fixtures. Tests marked ``liggghts`` run the real solver; the rest are fast."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

# The real-LIGGGHTS files, longest first (one-core minutes in a full run beside another
# worker: physics ~9, pile diagnosis ~10, kure2021 ~7, bin diagnosis ~8, ucgul2020 ~6,
# katinas2025 ~4, campaign ~3). `make test` runs them with `--dist loadfile
# --no-loadscope-reorder`, so xdist hands files out in this order and the two workers
# finish together instead of one ending on a long file started last.
LONGEST_FIRST = (
    "test_liggghts_diagnosis_pile.py",
    "test_liggghts_physics.py",
    "test_liggghts_paper_kure2021.py",
    "test_liggghts_diagnosis.py",
    "test_liggghts_paper_ucgul2020.py",
    "test_liggghts_paper_katinas2025.py",
    "test_liggghts_campaign.py",
)


def _file_rank(item) -> int:
    name = Path(str(item.fspath)).name
    return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)


def pytest_collection_modifyitems(config, items):
    items.sort(key=_file_rank)  # stable: within a file, and among the rest, order is kept
    if shutil.which("liggghts"):
        return
    skip = pytest.mark.skip(reason="Debian's liggghts is not installed (apt-get install liggghts)")
    for item in items:
        if "liggghts" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def write(tmp_path):
    """write(name, text) -> Path in a fresh folder."""

    def _write(name: str, text: str) -> Path:
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        return p

    return _write
