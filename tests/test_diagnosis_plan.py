"""calib diagnose --dry-run: a diagnosis's steps counted and priced from their decks."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from calib.cli import app
from calib.cost import CostSettings, run_estimate_min
from calib.cost import case_key as _key
from calib.diagnosis import split_conditions
from calib.diagnosis.catalogue import for_test
from calib.diagnosis.plan import diagnosis_plan, format_diagnosis_plan
from calib.diagnosis.recordings import load_recordings
from calib.diagnosis.settings import DiagnosisSettings
from calib.diagnosis.sims import Simulator
from calib.doe import load_doe
from calib.resources import cases_dir
from calib.store import Store

RECORDED = "condition,seed,draught_N\nd05,1,20\nd05,2,22\nd07,1,30\nd07,2,31\nd09,1,40\nd09,2,41\n"


def _doe_and_conditions(tmp_path):
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    rec = tmp_path / "rec.csv"
    rec.write_text(RECORDED)
    return doe, rec, split_conditions(doe, load_recordings(rec, doe), None)


def test_the_steps_are_counted_as_the_diagnosis_runs_them_and_priced_by_their_decks(tmp_path):
    doe, _, conds = _doe_and_conditions(tmp_path)
    names = ["stiffness", "tool_friction"]  # a stiffer contact takes a shorter time step
    p = diagnosis_plan(doe, conds, tmp_path / "diag", candidates=names, cache=tmp_path / "cache")
    assert (p.fitted, p.held_out) == (["d05", "d07"], ["d09"])  # the last of three is held out
    base, sigs, one, two, check = p.steps
    assert (base.runs, base.cached, base.when) == (6, 0, "always")  # 3 conditions x 2 seeds
    # 2 candidates x 2 probes (near and far end) x 2 fitted conditions x 2 seeds
    assert sigs.runs == 2 * 2 * 2 * 2 and sigs.when.startswith("if the baseline misses")
    s = DiagnosisSettings()
    per = s.refit_design_runs + s.refit_search_points + s.refit_verify_replicates
    assert one.runs == per * 2 and two.runs == (per + s.refit_design_runs) * 2 and two.alternative
    assert check.runs == 6 and check.low_minutes <= check.minutes
    # each candidate's re-calibration is priced as the campaign it would get
    assert one.low_minutes <= one.minutes and "the cheapest" in one.note
    # a set is priced as its own campaign: the dearest candidates named together
    assert "the 2 dearest named together (" in two.note and two.low_minutes <= two.minutes
    assert two.minutes >= one.minutes  # more runs, and its box reaches both dearest corners
    # no cached run yet: the deck estimates x the ratio a walltime assumes
    scale = CostSettings().unmeasured_ratio
    runs_min = sum(run_estimate_min(doe, c, {}) for c in conds[0])
    assert p.scale == scale and base.minutes > 2 * runs_min * scale  # the baseline also pours its beds
    # of the re-calibration's forms the dearest counts
    dearest = max(one.minutes, two.minutes)
    assert p.at_most_min == pytest.approx(base.minutes + sigs.minutes + dearest + check.minutes)
    text = format_diagnosis_plan(p, jobs=2)
    assert "fitted d05, d07; held out d09; 2 seeds each" in text
    assert "or re-calibration of 2 named effects" in text and "with 2 at a time" in text


def test_runs_the_cache_holds_are_not_counted_again(tmp_path):
    doe, _, conds = _doe_and_conditions(tmp_path)
    sim = Simulator(doe, tmp_path / "cache", 2, 1)
    st = Store(sim.dir / "campaign.sqlite")
    key = _key(sim.table_doe("baseline", [{}], conds[0]), "d05", {}, 1)
    st.claim(key, trial=0, phase="design", condition="d05", replicate=1, params={}, run_dir="r")
    st.finish(key, "completed", {"draught_N": 20.0}, "", 600.0, 600.0)
    p = diagnosis_plan(doe, conds, tmp_path / "diag", candidates=["cohesion"], cache=tmp_path / "cache")
    assert (p.steps[0].runs, p.steps[0].cached) == (5, 1)
    assert p.scaled_by_cache and p.scale == pytest.approx(600.0 / (run_estimate_min(doe, "d05", {}) * 60))
    # one candidate: baseline, signatures, its re-calibration and the check, no two-parameter one
    assert len(p.steps) == 4 and not any(s.alternative for s in p.steps)


def test_the_whole_catalogue_is_probed_unless_candidates_narrow_it(tmp_path):
    doe, _, conds = _doe_and_conditions(tmp_path)
    p = diagnosis_plan(doe, conds, tmp_path / "diag", cache=tmp_path / "cache")
    deck = [c.effect for c in for_test(doe.case.test) if c.kind == "deck"]
    assert p.deck_candidates == deck and p.steps[1].runs == len(deck) * 2 * 2 * 2


def test_calib_diagnose_dry_run_checks_the_inputs_and_runs_nothing(tmp_path):
    _, rec, _ = _doe_and_conditions(tmp_path)
    out, cache = tmp_path / "diag", tmp_path / "cache"
    args = ["diagnose", str(cases_dir() / "diagnosis" / "doe.yaml"), "--measured", str(rec)]
    res = CliRunner().invoke(app, [*args, "--out", str(out), "--cache", str(cache), "--dry-run"])
    assert res.exit_code == 0, res.output
    assert "plan of the diagnosis of diagnosis-baseline" in res.output and "nothing was run" in res.output
    assert not out.exists() and not cache.exists()
    bad = CliRunner().invoke(app, [*args, "--out", str(out), "--dry-run", "--held-out", "d11"])
    assert bad.exit_code != 0 and "--held-out d11: not among the recorded conditions" in bad.output
    beds = CliRunner().invoke(app, [*args, "--out", str(out), "--dry-run", "--mirror-beds"])
    assert beds.exit_code != 0 and "give --mirror DIR too" in beds.output
    inside = CliRunner().invoke(app, [*args, "--out", str(out), "--dry-run", "--mirror", str(out / "m")])
    assert inside.exit_code != 0 and "or inside it" in inside.output
    onto = ["--cache", str(tmp_path / "m" / "cache"), "--mirror", str(tmp_path / "m")]
    own = CliRunner().invoke(app, [*args, "--out", str(out), "--dry-run", *onto])
    assert own.exit_code != 0 and "its cache/ is the cache" in own.output
    kept = CliRunner().invoke(app, [*args, "--out", str(out), "--dry-run", "--mirror", str(tmp_path / "m")])
    assert kept.exit_code == 0 and not (tmp_path / "m").exists(), kept.output
