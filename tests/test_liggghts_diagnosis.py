"""Diagnosis proofs with real LIGGGHTS at smoke scale: recordings made by a truth model
with a concealed effect, on beds the diagnosis never sees, in each shape labs keep.

One cache serves the whole module: the baseline of the diagnosis bin is simulated once
and shared, as it is between diagnoses of the same model."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from calib.diagnosis import DiagnosisSettings, diagnose
from calib.doe import load_doe
from calib.resources import cases_dir
from calib.scenarios import make_recording_set

pytestmark = pytest.mark.liggghts

# one deck entry whose signature reuses the model's beds (tool friction) beside the chain
# entries; bulk density would settle six beds of its own, most of this file's time in CI
CANDIDATES = ["tool_friction", "sensor_offset", "sensor_lag"]
# a small re-calibration: 2 design points, 1 search point, 2 verification seeds; one
# signature probe (the offset is what this file proves; the pile test runs the far probe)
SMALL = DiagnosisSettings(
    refit_design_runs=2, refit_search_points=1, refit_verify_replicates=2, far_probe=False
)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def truths(tmp_path_factory):
    """Recordings of the diagnosis bin: a 12 N load-cell offset, and no effect at all."""
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    root = tmp_path_factory.mktemp("truth")
    # one set of truth runs: the offset is applied to the null's traces after the simulation
    names = ["sensor_offset", "none"]
    return make_recording_set(doe, names, {s: root / s for s in names})


def baseline():
    return load_doe(cases_dir() / "diagnosis" / "doe.yaml")


def test_concealed_sensor_offset_is_found_and_fixed(truths, cache, tmp_path):
    # the truth's load cell reads 12 N high: before the tool touches the bed too
    res = diagnose(
        baseline(), truths["sensor_offset"], tmp_path, candidates=CANDIDATES, cache=cache, settings=SMALL
    )
    assert res["mismatch"]["detected"]
    assert any(w["phase"] == "approach" for w in res["mismatch"]["where"])
    assert res["missing_physics"][0]["effect"] == "sensor_offset", json.dumps(
        res["missing_physics"], indent=1
    )
    assert 6.0 < res["model"]["parameters"]["offset_Fx_N"] < 18.0
    f = res["fit"]
    # on the depth it was not fitted to (d09), each feature weighed by its scatter: the
    # offset found on d05 and d07 takes the approach (before the tool meets the bed, where
    # the offset is all there is) from 12 N off to none; the fit then stands within the
    # scatter everywhere (about 1 per feature where nothing is missing)
    after, before = f["after"]["held_out_chi2_per_feature"], f["before"]["held_out_chi2_per_feature"]
    assert after < 0.2 * before and after < 4.0
    # not asserted: that the held-out force levels fit better. Two truth beds against two
    # model beds cannot resolve 12 N there: at d09 the model's own two beds drew 68.7 and
    # 84.9 N, and their mean stood 14 N above the truth's, which the offset had hidden
    # (held-out RMSE 5.5 N before, 11.4 N after, floor 4.7 N; docs/diagnosis.md)
    assert "d09" in f["held_out_conditions"] and "d09" not in f["fitted_conditions"]
    for name in ("diagnosis.json", "diagnosis.html", "traces_before_after.png"):
        assert (tmp_path / name).is_file()


def test_null_scenario_invents_nothing(truths, cache, tmp_path):
    res = diagnose(baseline(), truths["none"], tmp_path, candidates=CANDIDATES, cache=cache)
    assert res["missing_physics"][0]["effect"] == "none", json.dumps(res, indent=1, default=str)[:3000]
    assert res["model"]["effect"] == "none"
    assert res["cost"]["simulations_started"] == 0  # the baseline came from the shared cache


def test_scalar_table_end_to_end(truths, cache, tmp_path):
    # the offset truth as a lab's summary sheet: steady draught and vertical per depth
    tr = pd.read_csv(truths["sensor_offset"])
    win = (0.08, 0.19)
    steady = (
        tr[(tr.x_m >= win[0]) & (tr.x_m <= win[1])].groupby(["condition", "bed"])[["Fx_N", "Fz_N"]].mean()
    )
    rows = []
    for cond, g in steady.groupby(level=0):
        for col, obs in (("Fx_N", "draught_N"), ("Fz_N", "vertical_N")):
            rows.append(
                {"condition": cond, "observable": obs, "mean": g[col].mean(), "sd": g[col].std(), "n": len(g)}
            )
    sheet = tmp_path / "sheet.csv"
    pd.DataFrame(rows).to_csv(sheet, index=False)
    res = diagnose(
        baseline(), sheet, tmp_path / "diag", candidates=["sensor_offset", "sensor_gain"], cache=cache
    )
    assert res["recordings"]["shape"] == "scalar"
    assert res["missing_physics"][0]["effect"] in ("sensor_offset", "sensor_gain", "unexplained", "none")
    assert res["fit"]["before"]["units"] == "N"
    assert (tmp_path / "diag" / "values_before_after.png").is_file()
