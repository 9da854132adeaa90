"""calib run --dry-run: what a doe would run and cost, priced from its decks."""

from __future__ import annotations

from datetime import datetime, timedelta

import pytest
from typer.testing import CliRunner

from calib.cli import app
from calib.cost import CostSettings, run_estimate_min
from calib.cost import case_key as _key
from calib.doe import load_doe
from calib.plan import campaign_plan, format_plan
from calib.resources import cases_dir
from calib.store import Store


def _smoke():
    return load_doe(cases_dir() / "smoke" / "doe_aor.yaml")


def _store_run(st: Store, doe, key: str, point: dict, phase: str, seed: int, wall_s: float) -> None:
    st.claim(key, trial=0, phase=phase, condition="fast_lift", replicate=seed, params=point, run_dir="r")
    st.finish(key, "completed", {"angle_deg": 26.0}, "", wall_s, wall_s)


def test_a_fresh_plan_counts_the_budget_and_prices_the_box_from_its_decks():
    doe = _smoke()
    p = campaign_plan(doe)
    assert (p.design_runs, p.budget, p.validation_runs, p.stored) == (4, 16, 0, 0)
    assert p.design_left == 4 and p.search_left == 12 and p.runs_left == 16
    (c,) = p.fitting
    # the dearest corner's deck is never cheaper than the cheapest one's
    assert 0 < c.low_min <= c.high_min
    assert c.low_min == pytest.approx(run_estimate_min(doe, "fast_lift", c.low_point))
    lo, hi = p.left_min
    # before any measured run, priced as a walltime prices them: the estimates x 2.5
    assert p.applied_scale == CostSettings().unmeasured_ratio == 2.5
    assert lo == pytest.approx(2.5 * (p.design_left_min + 12 * c.low_min))
    assert hi == pytest.approx(2.5 * (p.design_left_min + 12 * c.high_min))
    text = format_plan(p, jobs=2)
    assert "up to 16 in the budget (4 of them the design" in text
    assert "times are deck estimates (steps x particles at an idle core's rate) x 2.5" in text
    assert "nothing was run" in text


def test_stored_runs_count_only_where_their_key_still_matches_and_scale_the_estimate(tmp_path):
    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    point = {"mu_r": 0.3}
    est_s = run_estimate_min(doe, "fast_lift", point) * 60
    for seed, factor in ((1, 1.5), (2, 2.0), (3, 2.5)):
        _store_run(st, doe, _key(doe, "fast_lift", point, seed), point, "search", seed, factor * est_s)
    _store_run(st, doe, "another-build", point, "search", 4, 60.0)  # a key the doe no longer makes
    p = campaign_plan(doe, tmp_path)
    assert (p.stored, p.reusable) == (4, 3)
    # the 4 design runs are not in the store; 16 - 3 stored - 4 design = 9 search runs
    assert p.design_left == 4 and p.search_left == 9
    assert p.scale == pytest.approx(2.0) and p.scale_range == pytest.approx((1.5, 2.5))
    lo, hi = p.left_min
    (c,) = p.fitting
    assert lo == pytest.approx(2.0 * (p.design_left_min + 9 * c.low_min))
    text = format_plan(p, jobs=1)
    assert "4 finished runs (1 of them ran another case" in text
    assert "left to run: 4 design, 9 search and verification" in text
    assert "took 1.5-2.5 times their deck estimate (median 2.0)" in text


def test_an_optimiser_that_does_not_ask_leaves_no_search():
    doe = _smoke()
    doe.optimiser = {**doe.optimiser, "kind": "none"}
    p = campaign_plan(doe)
    assert not p.searches and p.search_left == 0 and p.runs_left == 4


def test_a_repeated_design_point_gets_fresh_seeds(tmp_path):
    doe = _smoke()
    doe.design = {**doe.design, "kind": "table", "table": [{"mu_r": 0.2}, {"mu_r": 0.2}]}
    st = Store(tmp_path / "campaign.sqlite")
    _store_run(st, doe, _key(doe, "fast_lift", {"mu_r": 0.2}, 1), {"mu_r": 0.2}, "design", 1, 60.0)
    assert campaign_plan(doe, tmp_path).design_left == 1  # seed 2 of the repeat is left


def test_dry_run_checks_the_doe_and_runs_nothing(tmp_path):
    out = tmp_path / "camp"
    res = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--out", str(out), "--dry-run"])
    assert res.exit_code == 0, res.output
    assert "plan of smoke-aor-mu_r" in res.output
    assert not out.exists()  # no store, no run folder
    # a deadline is said in full, so a clock time past midnight reads as tomorrow's
    later = (datetime.now() + timedelta(hours=2)).strftime("%H:%M")
    res = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--out", str(out), "--dry-run", "--until", later])
    assert res.exit_code == 0 and f"--until {later}: " in res.output and "min from now" in res.output
    bad = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--dry-run", "--set", "particles.count=0"])
    assert bad.exit_code == 2 and "particles.count=0, given on the command line" in bad.output
    # what `calib run` refuses before its first simulation, the dry run refuses too
    text = (cases_dir() / "smoke" / "doe_aor.yaml").read_text()
    doe = tmp_path / "doe.yaml"
    doe.write_text(
        text.replace("case: aor.yaml", f"case: {cases_dir() / 'smoke' / 'aor.yaml'}").replace(
            "  seed: 0\nbudget", "  seed: 0\n  settings: {no_such_setting: 1}\nbudget"
        )
    )
    typo = CliRunner().invoke(app, ["run", str(doe), "--dry-run"])
    assert typo.exit_code == 2 and "no_such_setting" in typo.output, typo.output


def test_the_next_runs_are_what_a_resume_would_start_and_the_store_is_only_read(tmp_path):
    from calib.plan import next_runs

    doe = _smoke()
    first = next_runs(doe, tmp_path, jobs=1)
    assert [r.phase for r in first] == ["design"] * 4 and not any(r.running for r in first)
    st = Store(tmp_path / "campaign.sqlite")
    done = first[0]
    _store_run(st, doe, _key(doe, "fast_lift", done.point, 1), done.point, "design", 1, 60.0)
    before = (tmp_path / "campaign.sqlite").read_bytes()
    again = campaign_plan(doe, tmp_path, jobs=1).next
    assert [r.point for r in again] == [r.point for r in first[1:]]
    assert (tmp_path / "campaign.sqlite").read_bytes() == before  # replayed on a scratch copy
    assert "next to start: design run of fast_lift, seed 1 at mu_r" in format_plan(
        campaign_plan(doe, tmp_path, jobs=1), jobs=1
    )


def test_once_the_search_asks_the_plan_prices_the_rest_where_it_asks(tmp_path):
    from calib.plan.estimate import _design_runs

    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    for pt, c, seed in _design_runs(doe):  # the whole design in the store
        _store_run(st, doe, _key(doe, c, pt, seed), pt, "design", seed, 60.0)
    p = campaign_plan(doe, tmp_path, jobs=1)
    assert p.design_left == 0 and p.next and p.next[0].phase == "search"
    (c,) = p.at_next
    assert c.low_point == p.next[0].point
    lo, hi = p.left_min
    assert lo <= p.left_at_next_min <= hi
    assert "every search and validation run at the next search point: about" in format_plan(p, jobs=1)
    # a walltime the dearest corner leaves in doubt is asked again where the search is
    likely, run = p.left_at_next_min, c.low_min * p.applied_scale
    there = format_plan(p, jobs=1, walltime_min=likely + run / 2)
    if p.left_min[1] > likely + run / 2:  # the bound does not fit, the next point does
        assert "  at the next search point (about" in there and "there all of it fits" in there
    short = format_plan(p, jobs=1, walltime_min=likely / 2)
    assert "there not all of it fits either" in short or "even there a run may take" in short
    assert "  at the next search point (about" not in format_plan(p, jobs=1, walltime_min=10 * p.left_min[1])


def test_a_changed_design_spends_no_budget_on_its_old_runs_and_liggghts_must_exist(tmp_path, monkeypatch):
    from calib.errors import LiggghtsNotFound
    from calib.plan.estimate import _design_runs

    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    for pt, c, seed in _design_runs(doe):
        _store_run(st, doe, _key(doe, c, pt, seed), pt, "design", seed, 60.0)
    doe.design = {**doe.design, "seed": 5}  # other design points: the stored ones are never asked
    p = campaign_plan(doe, tmp_path, jobs=1)
    assert p.reusable == 4 and p.reusable_in_budget == 0 and p.design_left == 4 and p.budget_left == 16
    monkeypatch.setenv("CALIB_LIGGGHTS", "/nonexistent/liggghts")
    with pytest.raises(LiggghtsNotFound):
        campaign_plan(doe)  # as calib run: no run key, and no run, without LIGGGHTS


def test_a_stored_declaration_stands_only_if_the_replay_asks_nothing_more(tmp_path):
    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("declared", {"point": {"mu_r": 0.3}, "runs_used": 10})
    # the store holds no run: the replay asks the design, and the declaration is void
    p = campaign_plan(doe, tmp_path, jobs=1)
    assert not p.declared and p.search_left == 12


def test_a_next_run_that_goes_on_from_a_checkpoint_is_priced_by_what_is_left(tmp_path, monkeypatch):
    import calib.plan.estimate as plan_mod
    from calib.checkpoint import Resume

    doe = _smoke()
    Store(tmp_path / "campaign.sqlite")  # a campaign begun: the plan replays it for its next runs
    whole = campaign_plan(doe, tmp_path, jobs=1)
    first = whole.next[0]
    killed = tmp_path / "runs" / _key(doe, first.condition, first.point, first.replicate)

    def share(run_dir):  # a checkpoint 60 % into the first run's deck
        return (
            Resume(run_dir / "pass.1.restart", 6000, 0, 30.0, 10000).done_share if run_dir == killed else None
        )

    monkeypatch.setattr(plan_mod, "resume_share", share)
    p = campaign_plan(doe, tmp_path, jobs=1)
    saved = 0.6 * run_estimate_min(doe, first.condition, first.point, first.replicate)
    assert p.resumable == (0.6,) and p.resumed_min == pytest.approx(saved)
    assert p.left_min[0] == pytest.approx(whole.left_min[0] - saved * p.applied_scale)
    assert "1 of them go on from a checkpoint of a killed attempt (at 60 %)" in format_plan(p, jobs=1)


def test_a_folder_of_another_campaign_is_refused_and_a_changed_case_is_said(tmp_path):
    from calib.errors import CalibError
    from calib.plan.estimate import _design_runs

    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("doe", {"name": "kure2021", "source": "/x/cases/kure2021/doe.yaml"})
    with pytest.raises(CalibError, match="holds the store of campaign 'kure2021'.*a folder of its own"):
        campaign_plan(doe, tmp_path)
    # its own store, whose runs were made with another friction (a forgotten --set)
    st.set_meta("doe", {"name": doe.name, "source": str(doe.source)})
    old = dict(doe.case.data, sand_sand={**doe.case.data["sand_sand"], "friction": 0.45})
    st.set_meta("case", old)
    pt, c, seed = _design_runs(doe)[0]
    _store_run(st, doe, "old-key", pt, "design", seed, 60.0)
    p = campaign_plan(doe, tmp_path)
    assert p.case_changes == (f"sand_sand.friction 0.45 -> {doe.case.data['sand_sand']['friction']:.4g}",)
    assert "warning: the case differs from the one the store last ran" in format_plan(p, jobs=1)


def test_the_next_runs_leave_out_rows_an_older_invocation_claimed_for_keys_no_longer_asked(tmp_path):
    doe = _smoke()
    st = Store(tmp_path / "campaign.sqlite")
    st.claim(
        "an-old-case", trial=0, phase="design", condition="fast_lift", replicate=1, params={}, run_dir="r"
    )
    nxt = campaign_plan(doe, tmp_path, jobs=1).next
    assert nxt and all(r.phase == "design" for r in nxt)
    assert len(nxt) == 4  # the design's own runs, not the old row as well


def test_a_bed_the_mirror_holds_packed_is_not_priced_as_a_pour(tmp_path):
    import yaml

    from calib.beds import BED_RECORD
    from calib.cost import bed_estimate
    from calib.plan.estimate import _design_runs

    doe_file = tmp_path / "doe.yaml"
    doe_file.write_text(
        yaml.safe_dump(
            {
                "name": "bin-beds",
                "case": str(cases_dir() / "smoke" / "sandbin.yaml"),
                "conditions": {"pass": {}},
                "targets": [{"measure": "draught_N", "condition": "pass", "mean": 40.0, "sd": 2.0, "n": 3}],
                "design": {"kind": "table", "table": [{}]},
                "optimiser": {"kind": "none", "replicates": 1},
                "budget": 1,
            }
        )
    )
    doe = load_doe(doe_file)
    assert campaign_plan(doe).beds_left == 1
    ((point, cond, seed),) = _design_runs(doe)
    bid, _ = bed_estimate(doe, cond, point, seed)
    mirror = tmp_path / "results"
    packed = mirror / "beds" / bid
    packed.mkdir(parents=True)
    (packed / BED_RECORD).write_text("{}")
    (packed / "bed.restart.xz").write_bytes(b"")
    assert campaign_plan(doe, mirror=mirror).beds_left == 1  # one file of the pack is no bed
    (packed / "final.dump.xz").write_bytes(b"")
    assert campaign_plan(doe, mirror=mirror).beds_left == 0


def test_a_condition_with_an_earlier_ones_decks_is_not_priced(tmp_path):
    # katinas2025's O1 and O2 are one mesh: O2's runs take O1's results (docs/runs.md)
    from tests_support import twin_doe

    doe_file = twin_doe(tmp_path)
    with pytest.warns(UserWarning, match="one simulation, run once"):
        p = campaign_plan(load_doe(doe_file))
    assert (p.design_runs, p.design_left, p.shared_left, p.runs_left) == (4, 2, 2, 2)
    assert "2 more run(s) of conditions with an earlier one's decks" in format_plan(p, 1)


def test_a_search_that_answered_without_declaring_leaves_only_its_validation():
    # ucgul2020's search ended out of reach: the plan priced 7 more search runs
    import dataclasses

    p = campaign_plan(_smoke(), jobs=1)
    assert p.search_left > 0
    answered = dataclasses.replace(p, answered=True)
    assert answered.search_left == 0 and answered.runs_left == p.design_left + p.validation_left


def test_a_walltime_says_whether_the_plan_fits_and_which_run_never_would(tmp_path):
    p = campaign_plan(_smoke())
    _, hi = p.left_min
    (c,) = p.fitting
    run = c.high_min * p.applied_scale
    # fits even packed worst: the runs' sum over the jobs plus the dearest run
    text = format_plan(p, jobs=2, walltime_min=hi / 2 + run)
    assert "--walltime (" in text and "all of it fits" in text
    # the sum fits, the worst packing may not: said as a may
    maybe = format_plan(p, jobs=2, walltime_min=hi / 2 + run / 4)
    assert "all of it may fit" in maybe and "exit 3" in maybe
    short = format_plan(p, jobs=2, walltime_min=hi / 4)
    assert "not all of it fits" in short and "exit 3" in short
    # a run longer than the whole walltime never starts: exit 1, not 3 (resubmitting would not help)
    never = format_plan(p, jobs=2, walltime_min=run / 2)
    assert "a run of fast_lift may take up to" in never and "exit 1" in never and "exit 3" not in never
    # under a deadline such a run only waits for the next session: exit 3
    late = format_plan(p, jobs=2, walltime_min=run / 2, deadline=True)
    assert "until the --until deadline" in late and "exit 3" in late and "exit 1" not in late
    # many jobs do not make a run shorter than itself
    wide = format_plan(p, jobs=64, walltime_min=run / 2, deadline=True)
    assert "all of it fits" not in wide
    res = CliRunner().invoke(
        app, ["run", "smoke/doe_aor", "--out", str(tmp_path / "c"), "--dry-run", "--walltime", "1m"]
    )
    assert res.exit_code == 0 and "--walltime (1 min)" in res.output, res.output
