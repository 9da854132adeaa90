"""calib run --dry-run: what a doe would run and cost, priced from its decks."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from calib.cli import app
from calib.doe import load_doe
from calib.plan import campaign_plan, format_plan, run_estimate_min
from calib.resources import cases_dir
from calib.store import Store


def _smoke():
    return load_doe(cases_dir() / "smoke" / "doe_aor.yaml")


def test_a_fresh_plan_counts_the_budget_and_prices_the_box_from_its_decks():
    doe = _smoke()
    p = campaign_plan(doe)
    assert p.design_runs == 4 and p.budget == 16 and p.validation_runs == 0 and p.stored == 0
    (c,) = p.fitting
    # the dearest corner's deck is never cheaper than the cheapest one's
    assert 0 < c.low_min <= c.high_min
    assert c.low_min == pytest.approx(run_estimate_min(doe, "fast_lift", c.low_point))
    text = format_plan(p, jobs=2)
    assert "up to 16 in the budget (4 of them the design" in text
    assert "times are deck estimates" in text and "nothing was run" in text


def test_a_stored_campaign_scales_the_estimate_by_what_its_runs_took(tmp_path):
    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    point = {"mu_r": 0.3}
    est_s = run_estimate_min(doe, "fast_lift", point) * 60
    for i, factor in enumerate((1.5, 2.0, 2.5)):
        st.claim(
            f"k{i}", trial=i, phase="design", condition="fast_lift", replicate=1, params=point, run_dir="r"
        )
        st.finish(f"k{i}", "completed", {"angle_deg": 26.0}, "", factor * est_s, factor * est_s)
    p = campaign_plan(doe, tmp_path)
    assert p.stored == 3 and p.budget_left == 13
    # the stored runs are not design points: all 4 design runs are left, priced at their
    # own points, and the other 9 of the budget over the box
    assert p.design_left == 4 and p.search_left == 9
    lo, hi = p.left_min
    (c,) = p.fitting
    assert lo == pytest.approx(2.0 * (p.design_left_min + 9 * c.low_min))
    assert hi == pytest.approx(2.0 * (p.design_left_min + 9 * c.high_min))
    assert p.scale == pytest.approx(2.0) and p.scale_range == pytest.approx((1.5, 2.5))
    text = format_plan(p, jobs=1)
    assert "the store holds 3 finished: 13 of the budget left" in text
    assert "took 1.5-2.5 times their deck estimate (median 2.0)" in text


def test_dry_run_checks_the_doe_and_runs_nothing(tmp_path):
    out = tmp_path / "camp"
    res = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--out", str(out), "--dry-run"])
    assert res.exit_code == 0, res.output
    assert "plan of smoke-aor-mu_r" in res.output
    assert not out.exists()  # no store, no run folder
    bad = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--dry-run", "--set", "particles.count=0"])
    assert bad.exit_code == 2 and "particles.count=0, given on the command line" in bad.output
