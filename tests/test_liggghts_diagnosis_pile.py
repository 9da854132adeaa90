"""Diagnosis of a pile from a lab's per-pour table, with real LIGGGHTS at smoke scale.

A file of its own so that pytest-xdist (``--dist loadfile``) runs it beside the
force-trace proofs of test_liggghts_diagnosis.py rather than after them."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from calib.diagnosis import DiagnosisSettings, diagnose
from calib.doe import load_doe
from calib.resources import cases_dir
from calib.scenarios import make_recordings

pytestmark = pytest.mark.liggghts

# a small re-calibration: 2 design points, 1 search point, 2 verification seeds
SMALL = DiagnosisSettings(refit_design_runs=2, refit_search_points=1, refit_verify_replicates=2)


def test_pile_per_run_table_end_to_end(tmp_path):
    # a truth with far more rolling resistance than the model (0.4 against 0.14): two pours
    # (a per-run table's least; a third costs CI four more runs: its truth, baseline and probes)
    doe = load_doe(cases_dir() / "diagnosis" / "doe_aor.yaml")
    truth = load_doe(cases_dir() / "diagnosis" / "doe_aor.yaml")
    truth.case = truth.case.with_values({"rolling_resistance": 0.4})
    rec = make_recordings(truth, "none", tmp_path / "truth", beds=(7001, 7002))
    assert list(pd.read_csv(rec).columns[:4]) == ["condition", "run", "seed", "angle_deg"]
    res = diagnose(
        doe,
        rec,
        tmp_path / "diag",
        # one deck entry, probed twice (half-way and at the far end of its range): as
        # many signature runs as two entries probed once, which CI's time allows
        candidates=["rolling_resistance"],
        cache=tmp_path / "cache",
        settings=SMALL,
    )
    assert res["recordings"]["shape"] == "runs"
    assert res["mismatch"]["detected"], json.dumps(res["mismatch"], indent=1)
    # probed half-way to the far end of its range (0.5) and at the far end itself
    assert res["signatures"]["rolling_resistance"]["probes"] == pytest.approx([0.32, 0.5])
    top = res["missing_physics"][0]
    assert top["effect"] in ("rolling_resistance", "unexplained"), json.dumps(
        res["missing_physics"], indent=1
    )
    if top["effect"] == "rolling_resistance":
        assert res["model"]["parameters"]["rolling_resistance"] > 0.14
        assert res["fit"]["after"]["rmse"] < res["fit"]["before"]["rmse"]
    assert (tmp_path / "diag" / "diagnosis.html").is_file()
