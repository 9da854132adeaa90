"""Locating and ranking on synthetic residuals (no LIGGGHTS)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from calib.diagnosis import (
    FeatureTable,
    _fit_amplitude,
    lagged,
    locate,
    pooled_scatter,
    residuals,
    time_shift_s,
    trace_features,
)

WIN = {c: (0.1, 0.3) for c in ("d05", "d07", "d09")}
XMAX = {c: 0.35 for c in WIN}
DEPTH = {"d05": {"tool.depth_m": 0.05}, "d07": {"tool.depth_m": 0.07}, "d09": {"tool.depth_m": 0.09}}


def tables(shift: dict[str, float], seed: int = 0) -> tuple[FeatureTable, FeatureTable]:
    rng = np.random.default_rng(seed)
    rec, sim = FeatureTable(), FeatureTable()
    for c, base in (("d05", 15.0), ("d07", 25.0), ("d09", 38.0)):
        for _ in range(3):
            rec.add(
                c,
                {
                    ("draught", "steady"): base + shift.get(c, 0.0) + rng.normal(0, 1.0),
                    ("draught", "entry"): 0.5 * base + rng.normal(0, 1.0),
                },
            )
            sim.add(
                c,
                {
                    ("draught", "steady"): base + rng.normal(0, 1.0),
                    ("draught", "entry"): 0.5 * base + rng.normal(0, 1.0),
                },
            )
    return rec, sim


def test_no_mismatch_within_scatter():
    rec, sim = tables({})
    res = residuals(rec, sim, pooled_scatter(rec, sim))
    where, trends = locate(res, WIN, XMAX, DEPTH)
    assert where == [] and trends == []


def test_locates_the_condition_phase_and_trend():
    rec, sim = tables({"d05": 2.0, "d07": 6.0, "d09": 12.0})
    res = residuals(rec, sim, pooled_scatter(rec, sim))
    where, trends = locate(res, WIN, XMAX, DEPTH)
    assert {(w["condition"], w["phase"]) for w in where} >= {("d09", "steady")}
    assert all(w["phase"] == "steady" for w in where)  # the entry phase is not blamed
    assert trends and trends[0]["variable"] == "tool.depth_m" and trends[0]["slope_N_per_unit"] > 0


def test_amplitude_fit_prefers_the_matching_signature():
    rec, sim = tables({"d05": 2.0, "d07": 6.0, "d09": 12.0})
    res = residuals(rec, sim, pooled_scatter(rec, sim))
    grows_with_depth = np.array([0.2 if k[2] == "steady" else 0.0 for k in res.keys]) * np.array(
        [{"d05": 1, "d07": 3, "d09": 6}[k[0]] for k in res.keys]
    )
    flat = np.array([1.0 for _ in res.keys])
    zero = np.zeros(len(res.keys))
    a1 = _fit_amplitude(res, grows_with_depth, zero, ["d05", "d07"])
    a2 = _fit_amplitude(res, flat, zero, ["d05", "d07"])
    chi1 = np.sum(((res.r - a1 * grows_with_depth) / res.se) ** 2)
    chi2 = np.sum(((res.r - a2 * flat) / res.se) ** 2)
    assert a1 > 0 and chi1 < chi2
    assert chi1 < np.sum(res.z**2)
    # a signature known only with large scatter explains less for the same shape
    noisy = _fit_amplitude(res, grows_with_depth, 5 * np.abs(grows_with_depth), ["d05", "d07"])
    assert abs(noisy) <= abs(a1) + 1e-9


def test_lag_delays_a_step_and_is_measured():
    t = np.linspace(0, 2, 201)
    step = pd.DataFrame({"t_s": t, "x_m": 0.1 * t, "Fx_N": np.where(t > 0.5, 10.0, 0.0)})
    slow = lagged(step, 0.2)
    assert slow.Fx_N.iloc[60] < 5.0 < slow.Fx_N.iloc[-1]  # 0.1 s after the step it has not caught up
    assert time_shift_s(slow, step, 0.1) > 0.05
    f = trace_features(step, (0.06, 0.15), 0.2)
    assert f[("draught", "steady")] > f[("draught", "entry")]


def test_recordings_are_checked(tmp_path):
    import pytest

    from calib.diagnosis import load_recordings
    from calib.doe import load_doe
    from calib.errors import ConfigError
    from calib.resources import cases_dir

    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    bad = tmp_path / "r.csv"
    bad.write_text("cond,force\nd05,1\n")
    with pytest.raises(ConfigError, match="need columns"):
        load_recordings(bad, doe)
    bad.write_text("condition,x_m,Fx_N\nd11,0.1,5\n")
    with pytest.raises(ConfigError, match="d11"):
        load_recordings(bad, doe)
    ok = tmp_path / "s.csv"
    ok.write_text("condition,observable,mean_N,sd_N,n\nd05,draught,20,1,3\n")
    assert load_recordings(ok, doe).attrs["scalar"]
