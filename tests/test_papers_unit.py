"""The paper comparisons' Markdown from stores filled by hand (the formatting and the
arithmetic; real campaigns feed them in test_liggghts_papers)."""

from __future__ import annotations

import pytest

from calib.papers import katinas2025, ucgul2020
from calib.store import Store


def _store(folder, rows, meta):
    folder.mkdir(parents=True, exist_ok=True)
    s = Store(folder / "campaign.sqlite")
    for i, (phase, cond, rep, params, measures) in enumerate(rows):
        key = f"k{i}"
        s.claim(key, trial=i, phase=phase, condition=cond, replicate=rep, params=params, run_dir=key)
        s.finish(key, "completed", measures, "", 60.0, 59.0)
    for k, v in meta.items():
        s.set_meta(k, v)
    return folder


def test_ucgul2020_sets_search_runs_beside_table3_and_states_trends(tmp_path):
    best = {"e": 0.1, "Y": 5.0e5}
    rows = [("search", "test11", 1, {"e": 0.3, "Y": 2.0e6}, {"draught_N": 3000.0, "vertical_N": -100.0})]
    # depth trend at 2.78 m/s: test 9 -> 11 is +50 %; speed at 0.225 m: test 5 -> 11 is +20 %
    for cond, f in (("test9", 2000.0), ("test11", 3000.0), ("test5", 2500.0)):
        rows.append(
            ("validate", cond, 1001, best, {"draught_N": f, "vertical_N": -50.0, "furrow_area_mm2": 70000.0})
        )
    md = ucgul2020(_store(tmp_path, rows, {"best_point": best, "declared": None}))
    assert "| paper | 0.3 | 2 | not stated | 5.664 | -0.802 |" in md
    assert "| calib (search) | 0.3 | 2 | n/a | 3.00 | -0.10 |" in md  # the store holds no case
    assert "+50.0 %" in md and "+20.0 %" in md
    assert "nan" not in md  # tests without runs say n/a
    assert "| 1 | 355 | 0.175 | 1.25 | n/a |" in md
    assert "mouldboard body" not in md  # no body test given
    body = [("design", "lift60", 1, {}, {"draught_N": 4833.0, "draught_se_N": 117.0, "vertical_N": -1059.0})]
    case = {"sand_sand": {"restitution": 0.3}, "contact": {"yield_strength_Pa": 2.0e6}}
    md = ucgul2020(tmp_path, _store(tmp_path / "body", body, {"case": case}))
    assert "restitution 0.3 and yield strength 2 MPa" in md and "Measured: 5500 N, -1120 N, 76,487 mm²" in md
    assert "| lift60 | 4833 ± 117 | -1059 ± n/a | n/a |" in md  # a measure not stored says n/a
    # a search over Y and the rolling friction: the restitution is the case's
    case = {
        "sand_sand": {"restitution": 0.3, "rolling_friction": 0.14},
        "contact": {"yield_strength_Pa": 2.0e6},
    }
    rolled = [
        (
            "search",
            "test11",
            1,
            {"Y": 7.9e6, "rolling_resistance": 0.3},
            {"draught_N": 5105.0, "vertical_N": -225.0},
        )
    ]
    md = ucgul2020(_store(tmp_path / "rolled", rolled, {"case": case}))
    assert "| calib (search) | 0.3 | 7.9 | 0.3 | 5.11 | -0.23 |" in md


def test_katinas2025_lift_note_follows_the_calibration(tmp_path):
    best = {"mu_s": 0.5, "mu_r": 0.1}
    rows = [("verify", "lift", 501, best, {"angle_deg": 29.8})]
    case = {"cylinder": {"lift_speed_m_s": 0.00325}, "particles": {"radius_m": 0.004}}
    md = katinas2025(_store(tmp_path, rows, {"best_point": best, "declared": None, "case": case}))
    assert "29.8 (n=1)" in md
    assert "= 0.60, not higher than the paper's 0.84" in md
    assert "this calibration lifted at 0.00325 m/s (the same). Its spheres are 8 mm across." in md
    assert "22-24" not in md  # no sentence about results that the data did not give


def test_kure2021_with_only_the_table3_replay(tmp_path):
    from calib.papers import kure2021

    t3 = tmp_path / "t3"
    t3.mkdir()
    rows = [
        (
            "design",
            "wing0",
            1,
            {"E": 8.0e6, "rolling_resistance": "off", "mu_tool": 0.5},
            {"draught_N": 80.0},
        ),
        (
            "design",
            "wing0",
            1,
            {"E": 2.0e6, "rolling_resistance": "off", "mu_tool": 0.5},
            {"draught_N": 60.0, "draught_se_N": 2.0},
        ),
        (
            "design",
            "wing0",
            1,
            {"E": 2.0e6, "rolling_resistance": 0.15, "mu_tool": 0.5},
            {"draught_N": 61.0, "draught_se_N": 3.0},
        ),
    ]
    md = kure2021(tmp_path / "missing", _store(t3, rows, {}))
    assert "| 1 | 8.0 | off | 0.5 | 375.4 | 80.0 | 1 |" in md
    assert "paper -31.8 %, calib -25.0 %" in md  # no standard errors stored: none printed
    # runs 4 -> 5 with SEs of 2 and 3 N: +1.7 +- 6.0 %, too small to tell a sign
    assert "paper -74.0 %, calib +1.7 ± 6.0 % (within 2 standard errors)" in md
    # the sign count leaves out the excepted off -> on step and the paper's 0 % step (5 -> 8)
    assert "1 of the 7 one-input steps with a sign in the paper have run" in md
    assert "1 with the paper's change 0 % left out); 1 of them move" in md
    # the two sides overlap (60-80 N against 61 N): no word on which way rolling resistance goes
    assert "calib gives 60-80 N without and 61-61 N with it." in md and "reproduce" not in md
    assert "has not been run" in md


def test_kure2021_says_when_rolling_resistance_raises_the_draught(tmp_path):
    from calib.papers import kure2021

    bed = {"off": 1590.0, 0.15: 1490.0}
    rows = [
        ("design", "wing0", 1, {"E": e, "rolling_resistance": rr, "mu_tool": 0.5},
         {"draught_N": f, "bed_bulk_density_kg_m3": bed[rr]})
        for e, rr, f in ((8.0e6, "off", 50.0), (2.0e6, "off", 54.0), (2.0e6, 0.15, 120.0))
    ]  # fmt: skip
    md = kure2021(tmp_path / "missing", _store(tmp_path / "t3", rows, {}))
    assert "calib gives 50-54 N without and 120-120 N with it, in beds of 1590 and 1490 kg/m³" in md
    assert "though its bed is looser" in md and "calib does not reproduce it" in md


def test_kure2021_writes_json_and_png_beside_the_markdown(tmp_path):
    import json

    from calib.papers import write

    t3 = tmp_path / "t3"
    t3.mkdir()
    rows = [
        ("design", "wing0", 1, {"E": 8.0e6, "rolling_resistance": "off", "mu_tool": 0.5}, {"draught_N": 80.0})
    ]
    out = write("kure2021", [tmp_path / "missing", _store(t3, rows, {})], tmp_path / "cmp" / "comparison.md")
    data = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert data["table3"]["1"] == {
        "E_MPa": 8.0,
        "rolling": "off",
        "mu_tool": 0.5,
        "paper_N": 375.4,
        "sim_N": 80.0,
        "sim_n": 1,
        "sim_se_N": None,  # the run stored no batch-means standard error
        "bed_kg_m3": None,  # nor its bed's bulk density
    }
    assert data["table3"]["2"]["sim_N"] is None and data["wings"] is None
    assert (tmp_path / "cmp" / "comparison_table3.png").is_file()
    assert "comparison_table3.png" in out.read_text()
    # the closing section traces every number to its store, its seeds and the command
    assert data["sources"] == [
        {"folder": str(tmp_path / "missing"), "campaign": None, "runs": 0, "completed": 0, "seeds": {}},
        {"folder": str(t3), "campaign": None, "runs": 1, "completed": 1, "seeds": {"design": "1"}},
    ]
    text = out.read_text()
    assert f"`calib paper kure2021 {tmp_path / 'missing'} {t3} --out {out}`" in text
    assert f"| `{t3}` | no store | 1 (1) | design: 1 |" not in text  # a store without a doe name is a store
    assert f"| `{t3}` | unnamed | 1 (1) | design: 1 |" in text


def test_seed_ranges_are_compact():
    from calib.papers.provenance import seed_ranges

    assert seed_ranges([1002, 1, 2, 3, 501, 1001, 503, 2]) == "1-3, 501, 503, 1001-1002"
    assert seed_ranges([]) == ""


def test_katinas2025_writes_its_numbers_as_json(tmp_path):
    import json

    import pytest

    from calib.papers import write

    pt = {"mu_s": 0.7, "mu_r": 0.14}
    rows = [("verify", "lift", 501 + i, pt, {"angle_deg": a}) for i, a in enumerate((29.1, 30.3))]
    meta = {"declared": {"point": pt, "runs_used": 2}, "case": {"cylinder": {"lift_speed_m_s": 0.00325}}}
    aor = _store(tmp_path / "aor", rows, meta)
    out = write("katinas2025", [aor], tmp_path / "cmp" / "comparison.md")
    d = json.loads(out.with_suffix(".json").read_text())
    assert d["aor_deg"] == pytest.approx(29.7) and d["aor_n"] == 2 and d["aor_declared"]
    assert d["aor_lift_speed_m_s"] == 0.00325 and d["elements"] == {}


def test_ucgul2020_writes_tests_and_trends_as_json(tmp_path):
    import json

    import pytest

    from calib.papers import write

    best = {"e": 0.1, "Y": 5.0e5}
    rows = [
        ("validate", c, 1001, best, {"draught_N": f, "vertical_N": -50.0, "furrow_area_mm2": 70000.0})
        for c, f in (("test9", 2000.0), ("test11", 3000.0), ("test5", 2500.0))
    ]
    cmp = write(
        "ucgul2020", [_store(tmp_path / "c", rows, {"best_point": best})], tmp_path / "o" / "comparison.md"
    )
    d = json.loads(cmp.with_suffix(".json").read_text())
    assert d["tests"]["11"]["sim_draught_N"] == 3000.0 and d["tests"]["11"]["measured_draught_N"] == 5500.0
    assert d["tests"]["11"]["measured_furrow_mm2"] == 76487 and d["tests"]["1"]["sim_draught_N"] is None
    assert d["depth_trend_pct"]["measured"] == [56, 77]
    i = d["depth_trend_pct"]["pairs"].index([9, 11])
    assert d["depth_trend_pct"]["sim"][i] == pytest.approx(50.0)
    # the tests as a picture, linked from the Markdown; no furrow profile was kept here
    assert (cmp.parent / "comparison_tests.png").is_file()
    assert "(comparison_tests.png)" in cmp.read_text() and "furrow11" not in cmp.read_text()


def test_ucgul2020_draws_the_furrow_of_test_11(tmp_path):
    from calib.papers import write

    best = {"e": 0.1, "Y": 5.0e5}
    y = [-0.2, -0.1, 0.0, 0.1, 0.2]
    prof = {"furrow_y_m": y, "furrow_z_before_m": [0.45] * 5, "furrow_z_m": [0.45, 0.3, 0.25, 0.3, 0.45]}
    rows = [
        ("validate", c, 1001, best, {"draught_N": 3000.0, "furrow_area_mm2": 50000.0, **prof})
        for c in ("test11", "test3")
    ]
    cmp = write("ucgul2020", [_store(tmp_path / "c", rows, {"best_point": best})], tmp_path / "o" / "c.md")
    assert (cmp.parent / "c_furrow11.png").is_file() and "(c_furrow11.png)" in cmp.read_text()
    # and every test that ran, a panel each
    assert (cmp.parent / "c_furrows.png").is_file() and "(c_furrows.png)" in cmp.read_text()


def test_katinas2025_draws_table3(tmp_path):
    from calib.papers import write

    pt = {"mu_s": 0.7, "mu_r": 0.14}
    aor = _store(
        tmp_path / "aor",
        [("verify", "lift", 501, pt, {"angle_deg": 29.5})],
        {"declared": {"point": pt, "runs_used": 1}},
    )
    bins = [
        ("design", el, 1, {}, {"draught_N": f, "energy_J": 12.0}) for el, f in (("Org", 60.0), ("D1", 59.0))
    ]
    sb = _store(tmp_path / "sb", bins, {})
    cmp = write("katinas2025", [aor, sb], tmp_path / "o" / "comparison.md")
    assert (cmp.parent / "comparison_table3.png").is_file() and "(comparison_table3.png)" in cmp.read_text()


def test_katinas2025_table3_states_the_sand_bins_own_window_and_spheres(tmp_path):
    from calib.papers import katinas2025_data

    pt = {"mu_s": 0.7, "mu_r": 0.14}
    aor = _store(tmp_path / "aor", [("verify", "lift", 501, pt, {"angle_deg": 29.5})], {"best_point": pt})
    case = {"particles": {"radius_m": 0.004}, "measure": {"window_m": [0.15, 0.35]}}
    rows = [("design", "Org", 1, {}, {"draught_N": 50.0, "energy_J": 10.0})]
    sb = _store(tmp_path / "sb", rows, {"case": case})
    md = katinas2025(aor, sb)
    assert "calib measures over 0.15-0.35 m of travel in its shorter bin, with 8 mm spheres" in md
    assert "With 8 mm spheres the 26-35 mm elements are 3 to 4 particles wide" in md
    d = katinas2025_data(aor, sb)
    assert d["sandbin_window_m"] == [0.15, 0.35] and d["sandbin_sphere_diameter_mm"] == 8.0


def test_katinas2025_spearman_comes_with_the_interval_of_calibs_noise(tmp_path):
    from calib.papers import katinas2025_data

    pt = {"mu_s": 0.7, "mu_r": 0.14}
    aor = _store(tmp_path / "aor", [("verify", "lift", 501, pt, {"angle_deg": 29.5})], {"best_point": pt})
    # experiment: N2 39.6 < O1 41.0 < Org 42.4 < D3 44.1; calib in the same order
    draughts = {"N2": 50.0, "O1": 51.0, "Org": 52.0, "D3": 53.0}

    def folder(name, se):
        rows = [("design", el, 1, {}, {"draught_N": f, "draught_se_N": se}) for el, f in draughts.items()]
        return _store(tmp_path / name, rows, {})

    sharp = katinas2025_data(aor, folder("sharp", 1e-6))
    assert sharp["spearman_draught"] == 1.0 and sharp["spearman_draught_ci90"] == [1.0, 1.0]
    noisy = katinas2025_data(aor, folder("noisy", 5.0))
    lo, hi = noisy["spearman_draught_ci90"]
    assert lo < 0 < hi <= 1.0  # 1 N steps under 5 N of noise: the order is not established
    assert "+1.00 (90 % interval from calib's own noise: +1.00 to +1.00)" in katinas2025(
        aor, folder("t", 1e-6)
    )
    # the yardsticks: the paper's simulation ranks N2 < Org < O1 < D3, one swap from the
    # experiment; over all 14 it reaches +0.38; all 13 measured neighbours lie within their se
    assert sharp["spearman_paper_sim_vs_exp"] == pytest.approx(0.8)
    assert sharp["spearman_vs_paper_sim"] == pytest.approx(0.8)
    assert sharp["spearman_paper_sim_vs_exp_all"] == pytest.approx(0.384, abs=1e-3)
    assert tuple(sharp["exp_neighbours_within_se"]) == (13, 13)
    md = katinas2025(aor, folder("u", 1e-6))
    assert "the paper's own simulation (Table 3) ranks the experiment at +0.80" in md
    assert "and at +0.38 over all 14" in md and "13 differ by less than their combined" in md


def test_an_unfinished_calibration_shows_what_it_verified_so_far(tmp_path):
    import pytest

    from calib.papers.common import verifications

    a, b = {"mu_s": 0.6, "mu_r": 0.1}, {"mu_s": 0.65, "mu_r": 0.11}
    rows = [("search", "lift", 1, a, {"angle_deg": 27.0})]
    rows += [("verify", "lift", 501 + i, a, {"angle_deg": x}) for i, x in enumerate((28.0, 30.0))]
    rows += [("verify", "lift", 501, b, {"angle_deg": 29.5})]
    folder = _store(tmp_path / "aor", rows, {"state": "running"})
    got = verifications(Store(folder / "campaign.sqlite"), "angle_deg")
    assert [v["n"] for v in got] == [2, 1]  # the search run is not a verification
    assert got[0]["mean"] == pytest.approx(29.0) and got[0]["sd"] == pytest.approx(2**0.5)
    assert got[1]["sd"] is None
    text = katinas2025(folder)
    assert "Verification points" in text and "2 seed(s), 29.00 ± 1.41 deg" in text


def test_kure2021_draws_table4(tmp_path):
    from calib.papers import write

    best = {"E": 2.0e6, "rolling_resistance": 0.12, "mu_tool": 0.4}
    rows = [
        ("validate", f"wing{w}", seed, best, {"draught_N": f + seed - 1001})
        for w, f in ((0, 56.0), (1, 59.0), (2, 52.0), (3, 55.0))
        for seed in (1001, 1002)
    ]
    cal = _store(tmp_path / "cal", rows, {"best_point": best})
    cmp = write("kure2021", [cal], tmp_path / "o" / "comparison.md")
    assert (cmp.parent / "comparison_table4.png").is_file() and "(comparison_table4.png)" in cmp.read_text()


def test_ucgul2020_shows_no_test_at_a_point_before_one_is_chosen(tmp_path):
    from calib.papers import ucgul2020_data

    rows = [
        ("design", "test11", 1, {"e": 0.1, "Y": 1.0e6}, {"draught_N": 5000.0, "vertical_N": -400.0}),
        ("design", "test11", 1, {"e": 0.5, "Y": 3.0e6}, {"draught_N": 6000.0, "vertical_N": -600.0}),
    ]
    folder = _store(tmp_path, rows, {"best_point": None, "declared": None})
    md = ucgul2020(folder)
    # the search's two points are listed, but not pooled into one test-11 row
    assert (
        "| calib (design) | 0.1 | 1 | n/a | 5.00 | -0.40 |" in md
        and "| calib (design) | 0.5 | 3 | n/a | 6.00 | -0.60 |" in md
    )
    assert "5500.0 ±" not in md and "No point has been chosen yet" in md
    d = ucgul2020_data(folder)
    assert d["tests"]["11"]["sim_draught_N"] is None and len(d["search"]) == 2


def test_kure2021_shows_no_wing_at_a_point_before_one_is_chosen(tmp_path):
    from calib.papers import kure2021_data, kure2021_markdown

    rows = [
        ("design", "wing0", 1, {"E": 2.0e6, "rolling_resistance": 0.0, "mu_tool": 0.4}, {"draught_N": 50.0}),
        ("design", "wing0", 1, {"E": 8.0e6, "rolling_resistance": 0.2, "mu_tool": 0.5}, {"draught_N": 120.0}),
    ]
    d = kure2021_data(_store(tmp_path / "cal", rows, {"best_point": None, "declared": None}))
    # two points of the search are not one calibrated wing 0 with a mean of 85 N
    assert d["wing0_sim_N"] is None and d["wing0_verified_seeds"] == 0
    assert d["wings"]["0"]["sim_n"] == 0
    # but each is listed as a run of the search
    md = kure2021_markdown(d)
    assert "| design | 2.00 | 0 | 0.4 | 50.0 |" in md and "| design | 8.00 | 0.2 | 0.5 | 120.0 |" in md


def test_runs_note_counts_each_bed_once_from_its_record(tmp_path):
    import json

    from calib.papers.common import _runs_note

    rows = [("design", "test11", 1, {"Y": y}, {"draught_N": 1.0, "bed_id": "b1"}) for y in (1.0, 2.0)]
    # a folder of its own: the note reads its sibling campaigns' beds too, and tmp_path's
    # siblings are other tests' folders
    folder = _store(tmp_path / "c", rows, {"state": "finished"})
    st = Store(folder / "campaign.sqlite", readonly=True)
    assert _runs_note(st).endswith("for the passes, and the time of its 1 bed is not recorded here")
    (folder / "beds" / "b1").mkdir(parents=True)
    (folder / "beds" / "b1" / "bed.json").write_text(json.dumps({"outcome": {"wall_s": 1236.0}}))
    assert _runs_note(st).endswith("wall time 2.0 min for the passes, and 20.6 min for its 1 bed")


def test_runs_note_sums_the_beds_with_a_record_and_says_how_many_lack_one(tmp_path):
    import json

    from calib.papers.common import _runs_note

    rows = [("design", "test11", s, {"Y": 1.0}, {"draught_N": 1.0, "bed_id": f"b{s}"}) for s in (1, 2, 3)]
    folder = _store(tmp_path / "c", rows, {"state": "finished"})  # its siblings are its own
    for b, wall in (("b1", 600.0), ("b2", 636.0)):
        (folder / "beds" / b).mkdir(parents=True)
        (folder / "beds" / b / "bed.json").write_text(json.dumps({"outcome": {"wall_s": wall}}))
    st = Store(folder / "campaign.sqlite", readonly=True)
    assert _runs_note(st).endswith("and 20.6 min for 2 of its 3 beds (the other 1 has no record here)")


def test_runs_note_says_the_search_stopped_out_of_reach_while_its_validation_goes_on(tmp_path):
    from calib.papers.common import _runs_note

    reach = {
        "target": "draught_N",
        "mean": 5500.0,
        "margin": 660.0,
        "runs": 9,
        "model_range": [3396.0, 4585.0],
    }
    rows = [("design", "test11", 1, {"Y": 1.0}, {"draught_N": 4000.0})]
    st = Store(
        _store(tmp_path, rows, {"state": "running", "out_of_reach": reach}) / "campaign.sqlite", readonly=True
    )
    note = _runs_note(st)
    assert "the search stopped early (target draught_N = 5500 +- 660 is out of reach" in note
    assert "spans 3396 to 4585" in note and "the campaign is unfinished" in note


def test_katinas2025_pools_the_fresh_pours_of_a_check_at_the_calibrated_point(tmp_path):
    best = {"mu_s": 0.6, "mu_r": 0.1}
    case = {"cylinder": {"lift_speed_m_s": 0.00325}, "particles": {"radius_m": 0.004}}
    aor = _store(
        tmp_path / "aor",
        [("verify", "lift", 501, best, {"angle_deg": 29.0})],
        {"best_point": best, "case": case},
    )
    at = {**case, "sand_sand": {"friction": 0.6, "rolling_friction": 0.1}}
    rows = [("design", "lift", s, {}, {"angle_deg": 31.0}) for s in (1, 2, 3)]
    check = _store(tmp_path / "check", rows, {"case": at})
    from calib.papers import katinas2025_data

    d = katinas2025_data(aor, None, check)
    assert d["aor_n"] == 4 and d["aor_n_check"] == 3 and d["aor_deg"] == 30.5
    assert "the calibration's 1 and 3 fresh ones of the check" in katinas2025(aor, None, check)
    assert "3.0 min of LIGGGHTS" in katinas2025(aor, None, check)
    elsewhere = _store(
        tmp_path / "other", rows, {"case": {**case, "sand_sand": {"friction": 0.7, "rolling_friction": 0.1}}}
    )
    d = katinas2025_data(aor, None, elsewhere)
    assert d["aor_n"] == 1 and "sand_sand.friction = 0.7, not the calibrated 0.6" in d["aor_check_note"]
    assert "The check campaign: its pours are left out" in katinas2025(aor, None, elsewhere)
    # a sand bin run at another friction does not stand on this calibration: said so
    bin_case = {
        "sand_sand": {"friction": 0.7, "rolling_friction": 0.1},
        "measure": {"window_m": [0.15, 0.35]},
    }
    sandbin = _store(tmp_path / "bin", [("design", "Org", 1, {}, {"draught_N": 49.0})], {"case": bin_case})
    d = katinas2025_data(aor, sandbin, None)
    assert d["sandbin_not_at_calibration"] == "sand_sand.friction = 0.7, not the calibrated 0.6"
    md = katinas2025(aor, sandbin, None)
    assert "The sand bin did not run at the angle's calibration" in md
    # O1 and O2 differ in the paper only by small edges calib does not model: one mesh
    assert "O1 and O2 share family, sizes and frontal area" in md


def test_ucgul2020_takes_its_seed_scatter_from_a_verification_point_beside_the_chosen_one(tmp_path):
    from calib.papers import ucgul2020_data

    best, verified = {"e": 0.14, "Y": 4.8e6}, {"e": 0.142, "Y": 5.3e6}
    rows = [("search", "test11", 1, best, {"draught_N": 5080.0, "furrow_area_mm2": 89000.0})]
    rows += [
        ("verify", "test11", 500 + i, verified, {"draught_N": f, "furrow_area_mm2": 80000.0 + 1000 * i})
        for i, f in enumerate((5200.0, 5100.0, 5000.0), start=1)
    ]
    d = ucgul2020_data(_store(tmp_path, rows, {"best_point": best}))
    sc = d["seed_scatter"]["draught_N"]
    assert sc["dof"] == 2 and sc["items"] == ["3 seeds of test11 at one point"]
    assert sc["cv"] == pytest.approx(100.0 / 5100.0)
    assert "seed scatter 2.0 % from 3 seeds of test11 at one point" in d["goals"][0]["value"]


@pytest.mark.parametrize(
    ("declared", "says", "verified"),
    [
        ({"point": {"e": 0.1}, "runs_used": 3, "verified": True}, "calibrated e 0.1", True),
        (
            {"point": {"e": 0.1}, "runs_used": 3, "verified": False},
            "candidate, not verified on fresh seeds: e 0.1",
            False,
        ),
        ({"point": {"e": 0.1}, "runs_used": 3}, "calibrated e 0.1", True),  # stored before `verified`
        (None, "best point so far, not declared: e 0.1", False),
    ],
)
def test_a_candidate_is_not_called_calibrated(tmp_path, declared, says, verified):
    import json

    from calib.papers import write

    rows = [("validate", "test11", 1001, {"e": 0.1}, {"draught_N": 5000.0})]
    meta = {"best_point": {"e": 0.1}, "declared": declared}
    cmp = write("ucgul2020", [_store(tmp_path / "c", rows, meta)], tmp_path / "o" / "comparison.md")
    assert says + "." in cmp.read_text()
    d = json.loads(cmp.with_suffix(".json").read_text())
    assert d["verified"] is verified and d["declared"] is (declared is not None)


def test_a_comparison_says_when_its_tool_was_placed_from_the_whole_bed():
    from calib.papers.common import _bin, _bin_note, depth_from

    case = {"bin": {"length_m": 3.0, "width_m": 1.5}, "measure": {"window_m": [1.15, 2.6]}, "tool": {}}
    assert depth_from(case) == "bed"  # a store from before tool.depth_from
    assert "whole bed's mean surface" in _bin_note(_bin(case))
    case["tool"]["depth_from"] = "path"
    assert "whole bed" not in _bin_note(_bin(case))
    assert depth_from({"bin": {}}) is None


def test_a_chosen_value_at_an_end_of_its_range_is_said():
    from calib.papers.provenance import at_bounds, at_bounds_text
    from calib.space import Parameter

    params = [
        Parameter("E", "material.youngs_modulus_Pa", bounds=(1.5e6, 8e6), scale="log"),
        Parameter("mu_r", "sand_sand.rolling_friction", bounds=(0.0, 0.5)),
        Parameter("rolling", "x.y", levels=["off", 0.1]),
    ]
    rows = at_bounds({"E": 1.500000000000001e6, "mu_r": 0.25, "rolling": "off"}, params)
    assert rows == [{"name": "E", "end": "lower", "value": 1.500000000000001e6, "bounds": [1.5e6, 8e6]}]
    text = at_bounds_text(rows)
    assert "E 1.5 MPa sits at the lower end of its searched range (1.5 MPa to 8 MPa)" in text
    assert at_bounds({"mu_r": 0.499}, params)[0]["end"] == "upper"
    assert at_bounds(None, params) == [] and at_bounds_text([]) == ""
    # rolling friction 0 is a limit of the value, no range to widen
    assert at_bounds({"mu_r": 0.0}, params) == []
    # a value outside the range was not searched in it (a doe edited since): nothing said
    assert at_bounds({"E": 1.0e6}, params) == []


def test_the_searched_ranges_come_from_the_store_or_a_doe_of_its_name(tmp_path):
    from calib.papers.provenance import searched_ranges
    from calib.resources import cases_dir

    kept = {
        "name": "x",
        "path": "material.youngs_modulus_Pa",
        "bounds": [1e6, 2e6],
        "scale": "log",
        "levels": None,
    }
    st = Store(tmp_path / "a.sqlite")
    st.set_meta("doe", {"name": "c", "source": "/gone/doe.yaml", "parameters": [kept]})
    (q,) = searched_ranges(st)
    assert (q.name, q.bounds, q.scale) == ("x", (1e6, 2e6), "log")
    # a store from before: the doe of its name beside the one it names (renamed since)
    old = Store(tmp_path / "b.sqlite")
    src = cases_dir() / "ucgul2020" / "doe.yaml"
    old.set_meta("doe", {"name": "ucgul2020", "source": str(src)})
    assert [q.name for q in searched_ranges(old)] == ["e", "Y"]  # doe_e_Y.yaml's
    old.set_meta("doe", {"name": "no-such-campaign", "source": str(src)})
    assert searched_ranges(old) == []


def test_a_papers_folders_in_the_wrong_places_or_twice_are_refused(tmp_path):
    import pytest

    from calib.errors import CalibError
    from calib.papers import write

    def named(folder, name):
        return _store(tmp_path / folder, [], {"doe": {"name": name}, "case": {"test": "sandbin"}})

    cal, replay = named("cal", "kure2021"), named("t3", "kure2021-table3")
    out = tmp_path / "o" / "c.md"
    with pytest.raises(CalibError, match=r"holds campaign kure2021-table3, the Table 3 replay \(folder 2\)"):
        write("kure2021", [replay, cal], out)
    with pytest.raises(CalibError, match="is given twice"):
        write("kure2021", [cal, cal], out)
    # a variant of a name the flow does not ship is taken where its test fits
    write("kure2021", [named("mine", "my-wing0"), replay], out)
    with pytest.raises(CalibError, match=r"give a .md file, e.g. .*c.md"):
        write("kure2021", [cal, replay], tmp_path / "o" / "c.json")
