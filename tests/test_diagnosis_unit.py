"""Diagnosis without LIGGGHTS: recordings, features, residuals, naming on synthetic data."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from calib.diagnosis import load_recordings
from calib.diagnosis.catalogue import CATALOGUE, Candidate, amplitude_bounds, for_test, value_at
from calib.diagnosis.chain import apply, gain, lagged, offset, with_approach
from calib.diagnosis.features import FeatureTable, trace_features
from calib.diagnosis.locate import Floors, feature_correlation, locate, residuals, time_shift_s
from calib.diagnosis.rank import Evidence, name
from calib.diagnosis.settings import DiagnosisSettings
from calib.doe import load_doe
from calib.errors import ConfigError
from calib.resources import cases_dir

ST = DiagnosisSettings()
WIN = {c: (0.1, 0.3) for c in ("d05", "d07", "d09")}
XMAX = {c: 0.35 for c in WIN}
DEPTH = {"d05": {"tool.depth_m": 0.05}, "d07": {"tool.depth_m": 0.07}, "d09": {"tool.depth_m": 0.09}}
BASE = {"d05": 15.0, "d07": 25.0, "d09": 38.0}


def tables(shift: dict[str, float], seed: int = 0, reps: int = 3) -> tuple[FeatureTable, FeatureTable]:
    rng = np.random.default_rng(seed)
    rec, sim = FeatureTable(), FeatureTable()
    for c, base in BASE.items():
        for i in range(reps):
            for t, extra in ((rec, shift.get(c, 0.0)), (sim, 0.0)):
                t.add(
                    c,
                    str(i),
                    {
                        ("draught_N", "steady"): base + extra + rng.normal(0, 1.0),
                        ("draught_N", "entry"): 0.5 * base + rng.normal(0, 1.0),
                    },
                )
    return rec, sim


def res_of(rec, sim):
    return residuals(rec, sim, Floors.of(rec, sim), ST)


def test_no_mismatch_within_scatter():
    rec, sim = tables({})
    where, trends = locate(res_of(rec, sim), WIN, XMAX, DEPTH, ST)
    assert where == [] and trends == []


def test_locates_the_condition_phase_and_trend():
    rec, sim = tables({"d05": 2.0, "d07": 6.0, "d09": 12.0})
    where, trends = locate(res_of(rec, sim), WIN, XMAX, DEPTH, ST)
    assert {(w["condition"], w["phase"]) for w in where} >= {("d09", "steady")}
    assert all(w["phase"] == "steady" for w in where)  # the entry phase is not blamed
    assert trends and trends[0]["variable"] == "tool.depth_m" and trends[0]["slope_per_unit"] > 0


def test_few_repeats_widen_the_scatter():
    # a lab's sd from two repeats is itself uncertain: its t-factor widens the error
    sim = FeatureTable()
    for i in range(3):
        sim.add("d05", str(i), {("draught_N", "steady"): 20.0})
    se = {}
    for n in (2, 9):
        rec = FeatureTable(summary={("d05", "draught_N", "steady"): (21.0, 1.0, n)})
        se[n] = residuals(rec, sim, Floors.of(rec, sim), ST).se[0] * math.sqrt(n)
    assert se[2] > 3.0 and se[9] < 1.2


def test_correlated_features_count_less():
    rng = np.random.default_rng(3)
    sim = FeatureTable()
    for c in BASE:
        for i in range(6):
            bed = rng.normal(0, 2.0)  # one bed raises every phase alike
            sim.add(c, str(i), {("draught_N", "steady"): 20 + bed, ("draught_N", "entry"): 10 + bed})
    corr = feature_correlation(sim, 0.5)
    assert corr[(("draught_N", "entry"), ("draught_N", "steady"))] > 0.3
    res = residuals(sim, sim, Floors.of(sim, sim), ST)
    res.corr = corr
    assert res.n_eff() < len(res.keys)


def _draws(rho: float, shift: float = 0.0, n: int = 300, seed: int = 5) -> float:
    """The share of ``n`` synthetic diagnoses called mismatched: 9 feature types per
    condition, 2 conditions, 2 simulated seeds, features correlated ``rho`` within a pass
    and residuals of unit standard error, the steady draught off by ``shift`` of them."""
    from calib.diagnosis.locate import Residuals

    rng = np.random.default_rng(seed)
    types = [(o, p) for o in ("draught_N", "vertical_N") for p in ("entry", "steady", "exit", "slope")]
    types.append(("vertical_over_draught", "steady"))
    m, conds = len(types), ("d05", "d07")
    L = np.linalg.cholesky(np.full((m, m), rho) + (1 - rho) * np.eye(m))
    keys = [(c, *t) for c in conds for t in types]
    off = np.array([shift if k[1:] == ("draught_N", "steady") else 0.0 for k in keys])
    hits = 0
    for _ in range(n):
        sim = FeatureTable()
        for c in conds:
            for rep in ("1", "2"):
                sim.add(c, rep, dict(zip(types, (L @ rng.standard_normal(m)).tolist(), strict=True)))
        r = np.concatenate([L @ rng.standard_normal(m) for _ in conds]) + off
        res = Residuals(keys, r, np.ones(len(keys)), np.zeros(len(keys)), r)
        res.corr, res.corr_raw = (
            feature_correlation(sim, ST.correlation_shrinkage),
            feature_correlation(sim, 0.0),
        )
        hits += res.remainder_test().p < ST.alpha
    return hits / n


def test_a_model_with_nothing_missing_is_rarely_called_mismatched():
    # the correlation of 9 features from 2 seeds is noise-ridden; inverted (a Mahalanobis
    # sum) it called 22-90 % of these mismatched at a nominal 5 %
    for rho in (0.0, 0.5, 0.8):
        assert _draws(rho) <= 0.09, rho
    # and a real one still shows: the steady draught 6 standard errors off in both conditions
    # (the test is conservative: at 4 it is seen about half the time)
    assert _draws(0.5, shift=6.0) >= 0.9


def _evidence(rec, sim, sigs):
    res = res_of(rec, sim)
    sig = {k: (np.array([f(key) for key in res.keys]), np.zeros(len(res.keys))) for k, f in sigs.items()}
    case = load_doe(cases_dir() / "diagnosis" / "doe.yaml").case
    return Evidence(res, sig, lambda p: np.full(len(res.keys), p.get("offset_Fx_N", 0.0)), case, False, ST)


def test_naming_follows_the_evidence_and_stays_open():
    rec, sim = tables({"d05": 2.0, "d07": 6.0, "d09": 12.0})
    depth = {"d05": 1, "d07": 3, "d09": 6}
    ev = _evidence(
        rec,
        sim,
        {
            # a signature that grows with depth in the steady phase, and one that is flat
            "tool_friction": lambda k: (1.0 if k[2] == "steady" else 0.0) * depth[k[0]],
            "wall_friction": lambda k: 1.0,
        },
    )
    naming = name([CATALOGUE["tool_friction"], CATALOGUE["wall_friction"], CATALOGUE["sensor_offset"]], ev)
    assert naming.chosen is not None and naming.chosen.effects[0] == "tool_friction"
    shares = {f.effects[0]: f.share for f in naming.singles}
    bics = {f.effects[0]: f.bic for f in naming.singles}
    # more explained with as many parameters never ranks lower
    order = sorted(shares, key=lambda e: bics[e])
    assert [shares[e] for e in order if e != "sensor_offset"] == sorted(
        [shares[e] for e in order if e != "sensor_offset"], reverse=True
    )
    # a residual no entry can shape is left unexplained, not forced onto one
    rec2, sim2 = tables({"d05": 12.0, "d07": -10.0, "d09": 12.0})
    ev2 = _evidence(rec2, sim2, {"tool_friction": lambda k: (1.0 if k[2] == "steady" else 0.0) * depth[k[0]]})
    n2 = name([CATALOGUE["tool_friction"]], ev2)
    assert n2.unexplained


def test_every_rival_within_the_margin_is_named():
    """Four entries with the same signature: the verdict's note lists the three others,
    and says the named one is only the best of them."""
    from calib.diagnosis.verdict import _notes

    rec, sim = tables({"d05": 2.0, "d07": 6.0, "d09": 12.0})
    depth = {"d05": 1, "d07": 3, "d09": 6}
    same = lambda k: (1.0 if k[2] == "steady" else 0.0) * depth[k[0]]  # noqa: E731
    effects = ["tool_friction", "wall_friction", "cohesion", "rolling_resistance"]
    ev = _evidence(rec, sim, dict.fromkeys(effects, same))
    naming = name([CATALOGUE[e] for e in effects], ev)
    note = " ".join(_notes(naming, ev, ST.bic_margin))
    named = naming.chosen.effects[0]
    assert all(e in note for e in effects if e != named)
    assert f"{named} is only the best of them" in note


def test_far_probe_sees_an_effect_that_sets_in_late():
    # an effect that sets in late: the probe (half-way to the far end) moves the steady draught by 1 N,
    # the far end by 6 N; the recording sits 4.5 N off. A straight line through the
    # probe would need an amplitude past the range's end; the far signature places it.
    rec, sim = tables({c: 4.5 for c in BASE})
    ev = _evidence(rec, sim, {"wall_friction": lambda k: 1.0 if k[2] == "steady" else 0.0})
    linear = name([CATALOGUE["wall_friction"]], ev).singles[0]
    ev.far = {"wall_friction": (6.0 * (ev.signatures["wall_friction"][0] > 0), np.zeros(len(ev.res.keys)))}
    bent = name([CATALOGUE["wall_friction"]], ev).singles[0]
    assert linear.at_bound == ["wall_friction"] and not bent.at_bound
    assert bent.share > linear.share
    # base 0.5, probe 0.7, far end 0.9: 4.5 N is 0.7 of the way from 1 N to 6 N
    assert bent.parameters["sand_wall.friction"] == pytest.approx(0.7 + 0.7 * 0.2, abs=0.03)


def test_catalogue_ranges_and_tests():
    e = CATALOGUE["stiffness"]
    lo, hi = amplitude_bounds(2e6, 2e6 * 5**0.5, e)
    assert value_at(2e6, 2e6 * 5**0.5, hi, "log") == pytest.approx(1e7)
    assert value_at(2e6, 2e6 * 5**0.5, lo, "log") == pytest.approx(4e5)
    pile = {c.effect for c in for_test("angle_of_repose")}
    assert {
        "rolling_resistance",
        "sliding_friction",
        "cohesion",
        "particle_size_distribution",
        "wall_friction",
    } <= pile
    assert not pile & {"sensor_lag", "sensor_offset", "tool_friction", "sensor_gain"}
    assert isinstance(CATALOGUE["restitution"], Candidate)


def test_bed_preparation_starts_from_the_sands_own_friction():
    """An unset fill friction pours with the sand's friction, so that is the entry's
    baseline, and its probes go towards the denser pour at the low end."""
    from calib.config import load_case
    from calib.diagnosis.catalogue import base_value, probe_value
    from calib.resources import cases_dir

    case = load_case(cases_dir() / "diagnosis" / "case.yaml")
    e = CATALOGUE["bed_preparation"]
    assert base_value(case, e) == pytest.approx(0.7)
    assert probe_value(case, e, 1.0) == pytest.approx(e.low)
    assert base_value(case.with_values({"bin.fill_friction": 0.4}), e) == pytest.approx(0.4)
    assert "bed_preparation" not in {c.effect for c in for_test("angle_of_repose")}


def test_chain_transforms():
    t = np.linspace(0, 2, 201)
    step = pd.DataFrame({"t_s": t, "x_m": 0.1 * t, "Fx_N": np.where(t > 0.5, 10.0, 0.0)})
    slow = lagged(step, 0.2)
    assert slow.Fx_N.iloc[60] < 5.0 < slow.Fx_N.iloc[-1]  # 0.1 s after the step it has not caught up
    assert time_shift_s(slow, step, 0.1) > 0.05
    assert gain(step, 1.5).Fx_N.max() == pytest.approx(15.0)
    assert offset(step, 2.0).Fx_N.min() == pytest.approx(2.0)
    pre = with_approach(step, -0.05, 0.1, 20)
    assert (pre.x_m < 0).sum() == 20 and pre[pre.x_m < 0].Fx_N.abs().max() == 0
    f = trace_features(apply(pre, {"offset_Fx_N": 3.0}), (0.06, 0.15), 0.2, ST)
    assert f[("draught_N", "approach")] == pytest.approx(3.0)  # the offset shows before contact
    assert f[("draught_N", "steady")] > f[("draught_N", "entry")]
    assert trace_features(apply(pre, {"gain": 2.0}), (0.06, 0.15), 0.2, ST)[("draught_N", "approach")] == 0


def test_recordings_in_three_shapes(tmp_path):
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    p = tmp_path / "r.csv"
    p.write_text("condition,observable,mean,sd,n,unit\nd05,draught,20,1,3,N\nd07,energy_J,4,0.5,3,\n")
    r = load_recordings(p, doe)
    assert r.shape == "scalar" and r.table.stats(("d05", "draught_N", "steady")) == (20.0, 1.0, 3)
    p.write_text("condition,observable,mean_N,sd_N,n\nd05,draught,20,1,3\n")
    assert load_recordings(p, doe).shape == "scalar"
    p.write_text("condition,seed,draught_N\nd05,1,20\nd05,2,22\nd07,1,30\nd07,2,31\n")
    r = load_recordings(p, doe)
    assert r.shape == "runs" and r.table.stats(("d05", "draught_N", "steady"))[0] == pytest.approx(21.0)
    p.write_text("condition,x_m,Fx_N\nd05,-0.01,0.1\nd05,0.1,5\n")
    assert load_recordings(p, doe).shape == "traces"


def test_trace_passes_are_told_apart_by_a_pass_or_run_column(tmp_path):
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    p = tmp_path / "r.csv"
    p.write_text("condition,pass,x_m,Fx_N\nd05,1,0.1,5\nd05,1,0.2,6\nd05,2,0.1,5.5\nd05,2,0.2,6.5\n")
    assert len(load_recordings(p, doe).traces["d05"]) == 2


def test_force_traces_for_a_pile_are_refused_as_the_file_is_read(tmp_path):
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    p = tmp_path / "r.csv"
    p.write_text("x_m,Fx_N\n0.1,5\n0.2,6\n")
    with pytest.raises(ConfigError, match="force traces, but the doe's case is a"):
        load_recordings(p, doe)


def test_a_short_recording_cuts_both_sides_window_or_is_refused():
    from types import SimpleNamespace

    from calib.diagnosis import Diagnoser

    said: list[str] = []
    me = SimpleNamespace(settings=ST, recordings=SimpleNamespace(source="lab.csv"), _say=said.append)
    assert Diagnoser._covered_window(me, "d05", (0.4, 0.95), 1.0) == (0.4, 0.95)
    assert Diagnoser._covered_window(me, "d05", (0.4, 0.95), 0.8) == (0.4, 0.8) and "ends at 0.8" in said[0]
    with pytest.raises(ConfigError, match="ends at x_m 0.45 m, 9 % into the steady window"):
        Diagnoser._covered_window(me, "d05", (0.4, 0.95), 0.45)


def test_pile_per_run_table(tmp_path):
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    p = tmp_path / "aor.csv"
    p.write_text("run,seed,angle_deg\n1,11,30.1\n2,12,29.5\n3,13,31.0\n")
    r = load_recordings(p, doe)
    (key,) = r.table.keys()
    assert key[1:] == ("angle_deg", "value") and r.table.stats(key)[2] == 3
    p.write_text(f"condition,observable,mean,sd,n,unit\n{next(iter(doe.conditions))},angle,29.7,0.2,5,deg\n")
    assert load_recordings(p, doe).table.stats((next(iter(doe.conditions)), "angle_deg", "value"))[0] == 29.7


@pytest.mark.parametrize(
    "text, match",
    [
        ("cond,force\nd05,1\n", "recordings need columns"),
        ("condition,x_m,Fx_N\nd11,0.1,5\n", "d11"),
        ("condition,observable,mean,sd,n\nd05,angle,20,1,3\n", "no measure of a sandbin"),
        ("condition,observable,mean,sd,n\nd05,draught_N,20,-1,3\n", "negative"),
        ("condition,observable,mean,sd,n\nd05,draught_N,20,1,0\n", "at least one measurement"),
        ("condition,observable,mean,sd,n\nd05,draught_N,20,0,4\n", "sd 0 over several"),
        ("condition,seed,draught_N\nd05,1,20\n", "at least\ntwo|at least two"),
        ("condition,seed,draught_N\nd05,1,\nd05,2,\n", "no values"),
        ("seed,draught_N\n1,20\n2,21\n", "no condition column"),
        ("condition,seed,draught_N,colour\nd05,1,20,red\n", "colour"),
        # a decimal comma splits a number and shifts the columns: named with its line
        (
            "condition,seed,draught_N\nd05,1,20\nd05,2,57,3\n",
            "4 fields where the header has 3.*decimal comma",
        ),
        ("condition,x_m,Fx_N\nd05,0,01,60.0\n", "decimal comma"),
        # two passes merged for want of a pass column, x in mm, a load cell wired backwards
        ("condition,x_m,Fx_N\nd05,0.1,5\nd05,0.2,6\nd05,0.1,5.5\n", "appears twice in one pass"),
        ("condition,x_m,Fx_N\nd05,100,5\nd05,200,6\n", "not millimetres"),
        # a recording in time longer than the simulated bin: t_s named, not an x_m it lacks
        ("condition,t_s,Fx_N\nd05,0.1,5\nd05,500,6\n", "t_s reaches 500 s.*lengthen bin.length_m"),
        ("condition,t_s,Fx_N\nd05,0.1,5\nd05,0.1,6\n", "t_s 0.1 appears twice"),
        ("condition,x_m,Fx_N\nd05,0.1,-60\nd05,0.2,-62\n", "flip its sign"),
        # numbers too large to be measured, and a spreadsheet's ';' separator
        ("condition,observable,mean,sd,n\nd05,draught_N,20,1,inf\n", "inf is not a finite number"),
        ("condition,observable,mean,sd,n\nd05,draught_N,1e400,1,3\n", "is not a finite number"),
        ("condition,x_m,Fx_N\nd05,0.1,inf\nd05,0.2,6\n", "not a finite number"),
        ("condition;observable;mean;sd;n\nd05;draught_N;20,5;1;3\n", "separated by semicolons"),
    ],
)
def test_bad_recordings_name_row_and_column(tmp_path, text, match):
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    p = tmp_path / "r.csv"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_recordings(p, doe)


def test_settings_override_and_reject_unknown():
    s = DiagnosisSettings.from_mapping({"bic_margin": 6.0})
    assert s.bic_margin == 6.0 and s.alpha == ST.alpha
    with pytest.raises(KeyError, match="bic_marjin"):
        DiagnosisSettings.from_mapping({"bic_marjin": 6.0})


def test_doe_diagnosis_section(tmp_path):
    from calib.diagnosis import diagnose

    src = (
        (cases_dir() / "diagnosis" / "doe.yaml")
        .read_text()
        .replace("case: case.yaml", f"case: {cases_dir() / 'diagnosis' / 'case.yaml'}")
    )
    p = tmp_path / "doe.yaml"
    p.write_text(src + "diagnosis: {bic_margn: 4}\n")
    rec = tmp_path / "r.csv"
    rec.write_text("condition,observable,mean,sd,n\nd05,draught_N,20,1,3\n")
    with pytest.raises(ConfigError, match="bic_margn") as e:
        diagnose(load_doe(p), rec, tmp_path / "out")
    assert e.value.line == src.count("\n") + 1
    p.write_text(src + "diagnosis: {bic_margin: 4}\n")
    assert load_doe(p).diagnosis == {"bic_margin": 4}


def test_scenarios_that_differ_after_the_simulation_share_their_truth_runs(tmp_path, monkeypatch):
    import types

    from calib import scenarios

    calls = []

    def fake_simulate(case, out_dir, beds_dir=None, **_):
        calls.append(case["sand_tool"]["friction"])
        x = np.linspace(0.0, 0.2, 50)
        trace = pd.DataFrame({"t_s": x / 0.2, "x_m": x, "Fx_N": 20.0 + 0 * x, "Fz_N": -5.0 + 0 * x})
        return types.SimpleNamespace(ok=True, trace=trace, outcome=None, measures={})

    monkeypatch.setattr(scenarios, "simulate", fake_simulate)
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    names = ["none", "sensor_offset", "tool_friction"]
    paths = scenarios.make_recording_set(doe, names, {s: tmp_path / s for s in names})
    runs = len(doe.conditions) * len(scenarios.TRUTH_SEEDS)
    assert len(calls) == 2 * runs and calls.count(0.8) == runs  # none and the offset: one set
    none, off = (pd.read_csv(paths[s]) for s in ("none", "sensor_offset"))
    assert (off.Fx_N - none.Fx_N).median() == pytest.approx(12.0)  # the same runs, the same noise


def test_a_diagnosis_runs_its_tables_in_one_cache_folder(tmp_path, monkeypatch):
    # its baseline and signature tables are derived campaigns of other names in one folder
    from tests_support import completed

    import calib.campaign.checks as campaign_mod
    import calib.executors as executors_mod
    from calib.diagnosis.sims import Simulator
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(executors_mod, "execute_run", lambda *a: completed(1.0))
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    sim = Simulator(doe, tmp_path, replicates=1, jobs=1, say=lambda *_: None)
    assert sim.table("baseline", [{"mu_r": 0.2}], ["fast_lift"])
    assert sim.table("signatures", [{"mu_r": 0.3}], ["fast_lift"])


def test_a_mirrored_diagnosis_cache_is_copied_after_each_run_and_restores_a_new_machine(
    tmp_path, monkeypatch
):
    from tests_support import completed

    import calib.campaign.checks as campaign_mod
    import calib.executors as executors_mod
    from calib.diagnosis.plan import diagnosis_plan
    from calib.diagnosis.sims import DiagnosisMirror, Simulator
    from calib.store import Store

    calls = []
    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(executors_mod, "execute_run", lambda *a: calls.append(a) or completed(1.0))
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    keep = DiagnosisMirror(tmp_path / "results" / "diag")
    sim = Simulator(doe, tmp_path / "cache", replicates=2, jobs=1, say=lambda *_: None, mirror=keep)
    assert len(sim.table("baseline", [{}], ["fast_lift"])) == 2
    kept = keep.root / "cache" / sim.dir.name / "campaign.sqlite"
    assert Store(kept, readonly=True).finished_count() == 2 and len(calls) == 2
    # a new machine: no cache, only the mirror; the same table runs nothing again
    again = Simulator(doe, tmp_path / "new_cache", replicates=2, jobs=1, say=lambda *_: None, mirror=keep)
    conds = (["fast_lift"], ["fast_lift"], [])
    plan = diagnosis_plan(doe, conds, tmp_path / "out", cache=tmp_path / "new_cache", mirror=keep)
    assert (plan.steps[0].runs, plan.steps[0].cached) == (0, 2)  # priced from the mirror's store
    assert len(again.table("baseline", [{}], ["fast_lift"])) == 2 and len(calls) == 2
    # the re-calibration's campaign keeps its own copy, under its folder's name
    assert keep.campaign_for(tmp_path / "out" / "refit") == keep.root / "refit"


def test_a_calibration_before_a_diagnosis_leaves_its_held_out_conditions_out(tmp_path):
    from calib.diagnosis import calibration_doe
    from calib.errors import CalibError

    doe = load_doe(cases_dir() / "ucgul2020" / "doe.yaml")
    p = tmp_path / "r.csv"
    p.write_text(
        "condition,observable,mean,sd,n\ntest3,draught_N,3000,200,3\ntest9,draught_N,3500,200,3\n"
        "test11,draught_N,5500,330,3\n"
    )
    rec = load_recordings(p, doe)
    assert calibration_doe(doe, rec, ["test9"]).targets == doe.targets  # test9 is no target of it
    with pytest.raises(
        CalibError, match="every calibration target of ucgul2020-y-rolling sits at a held-out"
    ):
        calibration_doe(doe, rec, ["test11"])


def test_fit_summary_quotes_each_side_in_its_own_unit_and_an_unwidened_floor():
    from calib.diagnosis.locate import Residuals
    from calib.diagnosis.refit import summary

    keys = [("test11", "draught_N", "steady"), ("test9", "furrow_area_mm2", "value")]
    res = Residuals(keys, np.array([300.0, 5000.0]), np.array([200.0, 4000.0]), np.zeros(2), np.zeros(2))
    res.se_plain = np.array([150.0, 3000.0])
    s = summary(res, ["test11"], ["test9"])
    assert (s["units"], s["held_out_units"]) == ("N", "mm2")
    assert s["rmse"] == 300.0 and s["held_out_rmse"] == 5000.0 and s["held_out_rmse_floor"] == 3000.0


def test_a_baseline_outside_the_catalogue_range_widens_it():
    c = CATALOGUE["cohesion"]
    assert c.range_for(2.0e5) == (0.0, 2.0e5) and c.widened(2.0e5)
    lo, hi = amplitude_bounds(2.0e5, 1.0e5, c)
    assert lo <= 0.0 <= hi  # "no change" is a value the fit can take
    assert c.range_for(1.0e4) == (0.0, 3.0e4) and not c.widened(1.0e4)


def test_a_named_lag_frees_the_refit_targets_of_what_it_reads_low():
    from calib.diagnosis.refit import _targets, lag_ratios
    from calib.diagnosis.sims import SimContext, SimSet

    t = np.linspace(0, 4, 401)
    x = 0.25 * t
    trace = pd.DataFrame({"t_s": t, "x_m": x, "Fx_N": np.minimum(x / 0.5, 1.0) * 60.0})  # rises to 60 N
    ctx = SimContext({"d05": (0.4, 0.95)}, {"d05": 1.0}, {"d05": 0.25}, {}, set(), ST)
    feats = ctx.features("d05", trace, {})
    table = FeatureTable()
    table.add("d05", "1", feats)
    base = SimSet(table, {"d05": {"1": trace}}, {"d05": {"1": {}}}, [])
    ratio = lag_ratios(base, ctx, 0.31)[("d05", "draught_N")]
    assert 0.6 < ratio < 0.95  # a 0.31 s lag reads the rising level low
    assert lag_ratios(base, ctx, None) == {}
    rec = FeatureTable(summary={("d05", "draught_N", "steady"): (44.0, 1.0, 3)})
    floors = Floors.of(rec, table)
    (target,) = _targets(rec, floors, ["d05"], {"tau_s": 0.31}, {("d05", "draught_N"): ratio})
    assert target.mean == pytest.approx(44.0 / ratio)


def test_the_approach_scatter_of_one_pass_does_not_shrink_with_the_sampling_rate():
    from calib.diagnosis.features import approach_scatter

    def trace(rate_hz: float, seed: int = 1) -> pd.DataFrame:
        # 0.4 s of approach; load-cell noise of 1 N correlated over 50 ms
        rng = np.random.default_rng(seed)
        n = int(0.4 * rate_hz)
        a = math.exp(-1 / (0.05 * rate_hz))
        noise = np.zeros(n)
        for i in range(1, n):
            noise[i] = a * noise[i - 1] + math.sqrt(1 - a * a) * rng.standard_normal()
        t = np.arange(n) / rate_hz - 0.4
        return pd.DataFrame({"t_s": t, "x_m": 0.25 * t, "Fx_N": noise})

    se = {
        hz: np.median([approach_scatter(trace(hz, s), ST)["draught_N"] for s in range(20)])
        for hz in (100, 10000)
    }
    # the independent-sample error would fall tenfold; the mean's real scatter is ~0.4 N
    assert 0.5 < se[10000] / se[100] < 2.0 and se[10000] > 0.15


def test_diagnosis_json_is_standard_json():
    import json

    from calib.jsonable import strict_json

    text = strict_json({"rmse": float("nan"), "z": [np.float64(1.5), float("inf")], "n": np.int64(3)})
    assert json.loads(text) == {"rmse": None, "z": [1.5, None], "n": 3} and "NaN" not in text


def test_stiffness_moves_what_sets_the_contact_stiffness_under_each_law():
    from calib.cost import case_key
    from calib.diagnosis.catalogue import entry, for_case, probe_value
    from calib.diagnosis.refit import refit_doe
    from calib.diagnosis.settings import DiagnosisSettings
    from calib.space import Target

    edem = load_doe(cases_dir() / "ucgul2020" / "doe_diagnose.yaml")
    rocky = load_doe(cases_dir() / "kure2021" / "doe_diagnose.yaml")
    assert edem.case["contact"]["law"] == "edem" and rocky.case["contact"]["law"] == "rocky"
    assert entry("stiffness", rocky.case).param == "E"
    c = entry("stiffness", edem.case)
    assert c.param == "Y" and "yield strength" in c.why
    assert [x.param for x in for_case(edem.case, ["stiffness"])] == ["Y"]
    # the probe moves Y off the model's own value, and so the decks (the run key)
    y = edem.case["contact"]["yield_strength_Pa"]
    probe = probe_value(edem.case, c, 0.5)
    assert probe == pytest.approx(y * 5**0.5)
    assert case_key(edem, "test11", {"Y": probe}, 1) != case_key(edem, "test11", {}, 1)
    # the re-calibration searches the same name over the entry's range
    target = Target("draught_N@test11", "draught_N", "test11", 5500.0, 330.0, 3)
    (p,) = refit_doe(edem, {"Y": probe}, [target], ["test11"], DiagnosisSettings()).parameters
    assert p.name == "Y" and p.bounds == pytest.approx((0.2 * y, 5 * y))


def test_a_scalar_recording_of_one_measurement_says_its_sd_is_not_used(tmp_path):
    import math

    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    p = tmp_path / "r.csv"
    p.write_text("condition,observable,mean_N,sd_N,n\nd05,draught,30,3,1\n")
    with pytest.warns(UserWarning, match=r"r.csv:2: sd 3 with n 1 is not used"):
        r = load_recordings(p, doe)
    mean, sd, n = r.table.stats(("d05", "draught_N", "steady"))
    assert (mean, n) == (30.0, 1) and math.isnan(sd)


def test_a_trace_of_two_passes_on_one_running_clock_is_one_travel_each(tmp_path):
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")  # d05's tool at 0.25 m/s
    p = tmp_path / "r.csv"
    rows = [
        f"d05,{rep},{x:.3f},{t0 + x / 0.25:.3f},5"
        for rep, t0 in ((1, 0.0), (2, 50.0))
        for x in (0.0, 0.1, 0.2)
    ]
    p.write_text("condition,rep,x_m,t_s,Fx_N\n" + "\n".join(rows) + "\n")
    assert load_recordings(p, doe).shape == "traces"


def test_a_draught_a_unit_off_the_model_at_every_condition_stops_the_diagnosis():
    """Recordings in kN under an N header are no missing physics: the diagnosis stops and
    says so, rather than name the candidate that comes nearest a 1000-fold gap."""
    from types import SimpleNamespace

    from calib.diagnosis import Diagnoser
    from calib.diagnosis.features import unit_mismatch
    from calib.errors import CalibError

    sim = FeatureTable()
    for c, v in (("d05", 41.0), ("d09", 55.0)):
        sim.add(c, "1", {("draught_N", "steady"): v})
        sim.add(c, "2", {("draught_N", "steady"): v + 1})
    kn = FeatureTable(
        summary={
            ("d05", "draught_N", "steady"): (0.040, 0.002, 3),
            ("d09", "draught_N", "steady"): (0.056, 0.002, 3),
        }
    )
    assert unit_mismatch(kn, sim, 30.0) == ("d09", 0.056, 55.5)
    # one condition near the model is enough to go on: a large effect there is physics
    mixed = FeatureTable(summary={**kn.summary, ("d05", "draught_N", "steady"): (30.0, 2.0, 3)})
    assert unit_mismatch(mixed, sim, 30.0) is None
    me = SimpleNamespace(settings=DiagnosisSettings(), recordings=SimpleNamespace(source="rec.csv"))
    with pytest.raises(
        CalibError, match=r"rec.csv: the recorded draught is 0.00101 times .*in other units \(kN, not N\)"
    ):
        Diagnoser._check_units(me, kn, sim)
