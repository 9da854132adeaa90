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
    # inside the band, but its 90 % interval (± t(4) 2.132 x 4 / sqrt 5 = ± 3.8 N) is not
    assert kure2021_goals(_kure(58.0, 5, sd=4.0), 57.3, 2.9)[0].verdict == OPEN


def test_kure_wings_and_signs():
    g = kure2021_goals(_kure(welch=(0.2, 0.01, 0.3)), 57.3, 2.9)
    assert g[1].verdict == MET and "2 of 3" in g[1].value
    assert kure2021_goals(_kure(welch=(0.2, 0.01, 0.03)), 57.3, 2.9)[1].verdict == MISSED
    # off -> on is excepted: its opposite sign does not miss the goal
    off_on = {"paper_pct": -74.0, "sim_pct": 123.0, "sim_se_pct": 10.0, "runs": ["4", "5"]}
    up = {"paper_pct": 18.0, "sim_pct": 10.5, "sim_se_pct": 4.9, "runs": ["5", "7"]}
    g = kure2021_goals(_kure(trends={"a": off_on, "b": up}), 57.3, 2.9)[2]
    assert g.verdict == MET and "excepted: a" in g.value
    # a step the paper gives as 0 % has no sign to match: named, not counted (nor dropped silently)
    flat = {**up, "paper_pct": 0.0}
    g = kure2021_goals(_kure(trends={"b": up, "c": flat}), 57.3, 2.9)[2]
    assert g.verdict == MET and "1 of 1 run" in g.value and "no sign in the paper (0 %): c" in g.value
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
    # two seeds at 117 ± 1 N: t with 1 degree of freedom is 6.314, so 117 - 6.314 x 1 / sqrt 2
    # = 112.5 N reaches back into the band (a z of 1.645 would have called it missed)
    assert (
        katinas2025_goals(_katinas(draughts={"Org": 117.0}, draught_sd=1.0), 0.00325, 14)[1].verdict == OPEN
    )


def test_a_pooled_seed_scatter_decides_elements_run_at_one_seed():
    # 14 elements at two seeds with 1 % scatter: 14 degrees of freedom, t = 1.761
    scatter = {"draught_N": {"cv": 0.01, "dof": 14, "items": [f"e{i}" for i in range(14)]}}
    one = _katinas(draughts={"Org": 118.0}, seeds=1, draught_sd=None) | {"seed_scatter": scatter}
    g = katinas2025_goals(one, 0.00325, 14)[1]  # 118 - 1.761 x 1.18 = 115.9 N, past 115 N
    assert g.verdict == MISSED and "seed scatter 1.0 % from the seeds of 14 items" in g.value
    near = _katinas(draughts={"Org": 116.0}, seeds=1, draught_sd=None) | {"seed_scatter": scatter}
    assert katinas2025_goals(near, 0.00325, 14)[1].verdict == OPEN  # 116 - 2.0 reaches into the band


def test_spearman_is_decided_on_its_interval_over_every_element():
    all_run = {f"e{i}": 105.0 for i in range(14)}

    def verdict(rho, ci, n=14):
        d = _katinas(draughts=all_run) | {
            "spearman_draught": rho,
            "spearman_n": n,
            "spearman_draught_ci90": ci,
        }
        return katinas2025_goals(d, 0.00325, 14)[2]

    assert verdict(0.8, [0.65, 0.9]).verdict == MET
    assert verdict(0.7, [0.4, 0.85]).verdict == OPEN  # its interval crosses 0.6
    assert verdict(0.3, [0.1, 0.5]).verdict == MISSED
    assert verdict(0.8, [0.65, 0.9], n=5).verdict == OPEN  # 5 of 14 run
    behind = verdict(-0.29, [-0.5, 0.04], n=7)  # open, and says it is below the goal so far
    assert behind.verdict == OPEN and "below the goal so far, 7 element(s) still to run" in behind.value
    g = verdict(0.8, None)
    assert g.verdict == OPEN and "no interval" in g.value


def _ucgul(d11=None, furrow_err=None, speed=(None,) * 3, scatter=True):
    tests = {
        str(t): {
            "sim_draught_N": d11 if t == 11 else None,
            "sim_draught_sd_N": 150.0 if t == 11 else None,
            "sim_n": 5 if t == 11 else 1,
            "measured_draught_N": 5500.0 if t == 11 else None,
            "measured_furrow_mm2": 70000,
            "sim_furrow_mm2": None if furrow_err is None else 70000 * (1 + furrow_err / 100),
            "sim_furrow_sd_mm2": None,
            "sim_furrow_n": 5 if t == 11 else 1,
            "sim_furrow_error_pct": furrow_err,
        }
        for t in range(1, 12)
    }
    # test 11's five seeds: 2.7 % in draught, 3 % in furrow area, 4 degrees of freedom (t 2.132)
    pooled = {
        "draught_N": {"cv": 0.027, "dof": 4, "items": ["test11"]},
        "furrow_area_mm2": {"cv": 0.03, "dof": 4, "items": ["test11"]},
    }
    se = [None if x is None else 3.0 for x in speed] if scatter else [None] * 3
    return {
        "tests": tests,
        "seed_scatter": pooled if scatter else {},
        "speed_trend_pct": {"sim": list(speed), "sim_se": se, "measured": [3, 21]},
        "depth_trend_pct": {
            "sim": [60.0, 70.0, 80.0],
            "sim_se": [3.0] * 3 if scatter else [None] * 3,
            "measured": [56, 77],
        },
    }


def test_ucgul_goals():
    g = ucgul2020_goals(_ucgul())
    # depth +60, +70, +80 ± 2.132 x 3 = 6.4 points, all inside 46-87 %
    assert [x.verdict for x in g] == [OPEN, UNMEASURABLE, OPEN, MET, OPEN]
    g = ucgul2020_goals(_ucgul(d11=5450.0, furrow_err=27.0, speed=(5.0, 40.0, 10.0)))
    # 5450 ± 2.132 x 147 / sqrt 5 = ± 140 N inside 5225-5775
    assert g[0].verdict == MET and "-0.9 %" in g[0].value
    assert g[2].verdict == MISSED  # 40 - 6.4 % is past 21 + 10 points
    near = ucgul2020_goals(_ucgul(speed=(5.0, 35.0, 10.0)))[2]
    assert near.verdict == OPEN and "+35.0 ± 6.4 %" in near.value  # 35 - 6.4 reaches back to 31
    # 88900 mm² at one seed: - 2.132 x 2667 = 83214, at test 11's five: - 2543 = 86357 mm²;
    # neither wholly past 87500 mm², so all undecided
    assert g[4].verdict == OPEN and "11 undecided" in g[4].value
    assert ucgul2020_goals(_ucgul(furrow_err=40.0))[4].verdict == MISSED  # 98000 - 6270 > 87500


def test_ucgul_trends_of_one_seed_without_a_seed_scatter_are_undecided():
    g = ucgul2020_goals(_ucgul(speed=(5.0, 35.0, 10.0), scatter=False))
    assert g[2].verdict == OPEN and "no interval" in g[2].value
    assert g[3].verdict == OPEN
