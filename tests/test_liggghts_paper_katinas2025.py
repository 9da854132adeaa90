"""The katinas2025 make target at smoke scale (tiny counts, a few runs), so it keeps working."""

from __future__ import annotations

import pytest
from tests_support import can_make, paper_smoke

pytestmark = pytest.mark.liggghts


@pytest.mark.skipif(not can_make(), reason="needs the source tree's Makefile and the calib command")
def test_katinas2025_smoke(tmp_path):
    paper_smoke(tmp_path, "katinas2025", ["Angle of repose", "Table 3"])
