"""The papers' make targets at smoke scale (tiny counts, a few runs), so they keep working."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

pytestmark = pytest.mark.liggghts

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.skipif(
    not (ROOT / "Makefile").is_file() or shutil.which("calib") is None,
    reason="needs the source tree's Makefile and the calib command",
)
@pytest.mark.parametrize(
    "target, tables",
    [
        ("kure2021", ["Table 3 replayed", "Table 4"]),
        ("katinas2025", ["Angle of repose", "Table 3"]),
        ("ucgul2020", ["Calibration on test 11", "furrow areas"]),
    ],
)
def test_paper_target_smoke(tmp_path, target, tables):
    # one simulation at a time: the other test worker may be running LIGGGHTS too
    proc = subprocess.run(
        ["make", "-C", str(ROOT), target, "SCALE=smoke", "RUNJOBS=1", f"OUT={tmp_path}"],
        capture_output=True,
        text=True,
        timeout=1500,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = (tmp_path / "smoke" / f"{target}_comparison.md").read_text()
    for t in tables:
        assert t in report
    assert "calib" in report and "n/a (n" not in report
