"""The reduced-scale goals: numbers decide met, missed or open, and a goal the paper's
tables cannot check says so."""

from __future__ import annotations

from calib.papers.goals import (
    MET,
    MISSED,
    OPEN,
    UNMEASURABLE,
    katinas2025_goals,
    kure2021_goals,
    ucgul2020_goals,
)


def _kure(w0=None, seeds=0, welch=(None, None, None), trends=None, sd=1.0):
    table3 = {"4": {"rolling": "off"}, "5": {"rolling": 0.15}, "7": {"rolling": 0.2}}
    return {
        "wing0_sim_N": w0,
        "wing0_verified_seeds": seeds,
        "wings": {"0": {"sim_sd_N": sd}} | {str(i + 1): {"welch_p": p} for i, p in enumerate(welch)},
        "table3": table3,
        "trends": trends or {},
    }


def test_kure_wing0_needs_the_band_and_enough_seeds():
    assert kure2021_goals(_kure(), 57.3, 2.9)[0].verdict == OPEN
    assert kure2021_goals(_kure(58.0, 3), 57.3, 2.9)[0].verdict == OPEN  # in band, too few seeds
    assert kure2021_goals(_kure(58.0, 5), 57.3, 2.9)[0].verdict == MET
    assert kure2021_goals(_kure(70.0, 3), 57.3, 2.9)[0].verdict == MISSED  # out of band already
    # inside the band, but its 90 % interval (± 1.645 x 4 / sqrt 5 = ± 2.9 N) is not
    assert kure2021_goals(_kure(58.0, 5, sd=4.0), 57.3, 2.9)[0].verdict == OPEN


def test_kure_wings_and_signs():
    g = kure2021_goals(_kure(welch=(0.2, 0.01, 0.3)), 57.3, 2.9)
    assert g[1].verdict == MET and "2 of 3" in g[1].value
    assert kure2021_goals(_kure(welch=(0.2, 0.01, 0.03)), 57.3, 2.9)[1].verdict == MISSED
    # off -> on is excepted: its opposite sign does not miss the goal
    off_on = {"paper_pct": -74.0, "sim_pct": 123.0, "sim_se_pct": 10.0, "runs": ["4", "5"]}
    up = {"paper_pct": 18.0, "sim_pct": 10.5, "sim_se_pct": 4.9, "runs": ["5", "7"]}
    assert kure2021_goals(_kure(trends={"a": off_on, "b": up}), 57.3, 2.9)[2].verdict == MET
    noisy = {**up, "sim_pct": 3.0}
    assert kure2021_goals(_kure(trends={"b": noisy}), 57.3, 2.9)[2].verdict == OPEN  # within the noise
    wrong = {**up, "sim_pct": -12.0}
    assert kure2021_goals(_kure(trends={"b": wrong}), 57.3, 2.9)[2].verdict == MISSED


def _katinas(aor=29.9, speed=0.00325, draughts=None, sd=0.3, seeds=2, draught_sd=2.0):
    els = {
        k: {"sim_draught_N": s, "sim_draught_sd_N": draught_sd, "sim_n": seeds, "exp_draught_N": 100.0}
        for k, s in (draughts or {}).items()
    }
    return {
        "aor_deg": aor,
        "aor_lift_speed_m_s": speed,
        "aor_measured_deg": 29.73,
        "aor_n": 15,
        "aor_sd_deg": sd,
        "elements": els,
        "spearman_draught": None,
    }


def test_katinas_angle_at_the_papers_speed_and_every_element():
    assert katinas2025_goals(_katinas(), 0.00325, 14)[0].verdict == MET
    assert katinas2025_goals(_katinas(aor=30.5), 0.00325, 14)[0].verdict == MISSED
    # the committed calibration: 29.88 ± 1.09 deg over 15 pours cannot claim ±0.5 deg
    assert katinas2025_goals(_katinas(aor=29.88, sd=1.09), 0.00325, 14)[0].verdict == OPEN
    assert katinas2025_goals(_katinas(speed=0.01), 0.00325, 14)[0].verdict == OPEN  # not the paper's lift
    assert katinas2025_goals(_katinas(draughts={"Org": 110.0}), 0.00325, 14)[1].verdict == OPEN  # 1 of 14
    g = katinas2025_goals(_katinas(draughts={"Org": 110.0, "D2": 143.0}), 0.00325, 14)[1]
    assert g.verdict == MISSED and "D2 +43.0 %" in g.value
    all_in = {f"e{i}": 105.0 for i in range(14)}
    assert katinas2025_goals(_katinas(draughts=all_in), 0.00325, 14)[1].verdict == MET


def test_one_seed_outside_the_band_leaves_every_element_undecided():
    # the committed Org: +17 % at one seed has no seed-to-seed scatter to tell a miss by
    one = _katinas(draughts={"Org": 117.0}, seeds=1, draught_sd=None)
    g = katinas2025_goals(one, 0.00325, 14)[1]
    assert g.verdict == OPEN and "1 undecided" in g.value and "(n = 1)" in g.value
    # two seeds at 117 ± 1 N: 117 - 1.645 x 1 / sqrt 2 = 115.8 N, past the 115 N line
    assert (
        katinas2025_goals(_katinas(draughts={"Org": 117.0}, draught_sd=1.0), 0.00325, 14)[1].verdict == MISSED
    )
    # two seeds at 117 ± 4 N: the interval reaches back into the band
    assert (
        katinas2025_goals(_katinas(draughts={"Org": 117.0}, draught_sd=4.0), 0.00325, 14)[1].verdict == OPEN
    )


def _ucgul(d11=None, furrow_err=None, speed=(None,) * 3):
    tests = {
        str(t): {
            "sim_draught_N": d11 if t == 11 else None,
            "sim_draught_sd_N": 150.0,
            "sim_n": 2,
            "measured_draught_N": 5500.0 if t == 11 else None,
            "measured_furrow_mm2": 70000,
            "sim_furrow_mm2": None if furrow_err is None else 70000 * (1 + furrow_err / 100),
            "sim_furrow_sd_mm2": 1000.0,
            "sim_furrow_n": 2,
            "sim_furrow_error_pct": furrow_err,
        }
        for t in range(1, 12)
    }
    return {
        "tests": tests,
        "speed_trend_pct": {"sim": list(speed), "measured_range": [3, 21]},
        "depth_trend_pct": {"sim": [60.0, 70.0, 80.0], "measured_range": [56, 77]},
    }


def test_ucgul_goals():
    g = ucgul2020_goals(_ucgul())
    assert [x.verdict for x in g] == [OPEN, UNMEASURABLE, OPEN, MET, OPEN]
    g = ucgul2020_goals(_ucgul(d11=5450.0, furrow_err=30.0, speed=(5.0, 35.0, 10.0)))
    assert g[0].verdict == MET and "-0.9 %" in g[0].value  # 5450 ± 174 N inside 5225-5775
    assert g[2].verdict == MISSED  # 35 % is past 21 + 10 points
    assert g[4].verdict == MISSED
