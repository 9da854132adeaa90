"""Campaign pieces that need no LIGGGHTS."""

from __future__ import annotations

import io


def test_campaign_progress_says_what_it_does_before_the_first_run(tmp_path):
    from calib.campaign import CampaignProgress

    buf = io.StringIO()
    p = CampaignProgress(budget=12, stream=buf)
    p.start("kure2021", 2, 5, tmp_path, bed=True)
    p.update(6, None, 0.4, 5)
    first, second = buf.getvalue().splitlines()
    assert "at most 12 runs, 2 at a time, 5 already in the store" in first and "settled bed" in first
    assert second.startswith("runs finished 6/12 (reused 5)") and "ETA" in second
