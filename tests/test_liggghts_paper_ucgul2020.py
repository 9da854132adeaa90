"""The ucgul2020 make target at smoke scale (tiny counts, a few runs), so it keeps working."""

from __future__ import annotations

import pytest
from tests_support import can_make, paper_smoke

pytestmark = pytest.mark.liggghts


@pytest.mark.skipif(not can_make(), reason="needs the source tree's Makefile and the calib command")
def test_ucgul2020_smoke(tmp_path):
    paper_smoke(tmp_path, "ucgul2020", ["Calibration on test 11", "furrow areas"])
