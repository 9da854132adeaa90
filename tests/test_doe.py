"""doe.yaml validation: each bad file names its file, line and key; nothing runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from calib.doe import load_doe
from calib.errors import ConfigError
from calib.resources import cases_dir

CASES = cases_dir()

CASE = (CASES / "smoke" / "aor.yaml").resolve()

GOOD = f"""\
name: t
case: {CASE}
parameters:
  mu_r: {{bounds: [0.02, 0.6]}}
  E: {{bounds: [1e6, 1e7], scale: log}}
targets:
  - measure: angle_deg
    mean: 26.0
    sd: 0.5
budget: 10
"""


def test_good_doe_loads(write):
    doe = load_doe(write("doe.yaml", GOOD))
    assert [p.path for p in doe.parameters] == ["sand_sand.rolling_friction", "material.youngs_modulus_Pa"]
    assert doe.targets[0].condition == "default"
    p = doe.parameters[1]
    assert p.from_unit(p.to_unit(3e6)) == pytest.approx(3e6)


def test_unnamed_does_in_two_folders_are_two_campaigns(tmp_path):
    """An unnamed doe is named by its folder and file: a store one of them started refuses
    the other (both default to ./doe.campaign without --out)."""
    from calib.campaign.checks import check_same_campaign

    unnamed = GOOD.replace("name: t\n", "")
    does = []
    for folder in ("sand trials", "loam"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "doe.yaml").write_text(unnamed)
        does.append(load_doe(tmp_path / folder / "doe.yaml"))
    assert [d.name for d in does] == ["sand-trials-doe", "loam-doe"]
    from calib.errors import CalibError

    with pytest.raises(CalibError, match="holds the store of campaign 'sand-trials-doe'"):
        check_same_campaign({"name": does[0].name}, does[1], tmp_path / "doe.campaign")


@pytest.mark.parametrize(
    "doe_file", sorted(CASES.rglob("doe*.yaml")), ids=lambda p: str(p.relative_to(CASES))
)
def test_every_shipped_doe_passes_the_checks_made_before_liggghts(doe_file):
    """What `calib run` checks before its first simulation (the decks render at each
    parameter's ends, meshes fit, each parameter changes the decks) holds for every
    shipped doe; a diagnosis model (design and optimiser 'none') only loads."""
    from calib.campaign.checks import check_campaign

    doe = load_doe(doe_file)
    if not (doe.design["kind"] == "none" and doe.optimiser["kind"] == "none"):
        check_campaign(doe)


def test_a_parameter_that_changes_no_deck_is_refused(write):
    """Y is the EDEM law's yield strength: under the smoke pile's Rocky law every value
    renders the same decks, and a search over it would fit noise."""
    from calib.campaign.checks import check_campaign

    doe = load_doe(
        write("doe.yaml", GOOD.replace("  E: {bounds: [1e6, 1e7], scale: log}", "  Y: {bounds: [1e6, 5e6]}"))
    )
    with pytest.raises(ConfigError) as err:
        check_campaign(doe)
    assert err.value.key == "parameters.Y" and err.value.line == 5
    assert "renders the same LIGGGHTS decks" in str(err.value)


def test_shipped_example_loads():
    doe = load_doe(CASES / "smoke" / "doe_aor.yaml")
    assert doe.optimiser["kind"] == "surrogate" and doe.jobs == 2


def test_a_first_look_validates_some_conditions_on_fewer_seeds():
    full = load_doe(CASES / "ucgul2020" / "doe.yaml")
    doe = load_doe(
        CASES / "ucgul2020" / "doe.yaml", validate_only=["test3", "test9"], validation_replicates=2
    )
    assert list(doe.validation_conditions) == ["test3", "test9"] and doe.validation_replicates == 2
    # the furrow target on the fitting condition test11 is still scored
    assert {t.condition for t in doe.validation_targets} == {"test11", "test3", "test9"}
    assert len(full.validation_conditions) == 10
    with pytest.raises(ConfigError, match="unknown validation condition.*test12") as err:
        load_doe(CASES / "ucgul2020" / "doe.yaml", validate_only=["test12"])
    assert err.value.key == "validation.conditions" and err.value.line is not None
    with pytest.raises(ConfigError, match="at least 1 seed"):
        load_doe(CASES / "ucgul2020" / "doe.yaml", validation_replicates=0)


# (what is wrong, replace this, with this, line expected, key expected, words in message)
BAD = [
    ("unknown key", "budget: 10", "budgett: 10", 10, "budgett", "did you mean 'budget'"),
    ("wrong type", "budget: 10", "budget: ten", 10, "budget", "expected an integer"),
    ("bounds order", "[0.02, 0.6]", "[0.6, 0.02]", 4, "parameters.mu_r.bounds", "wrong order"),
    ("log of zero", "[1e6, 1e7], scale: log", "[0, 1e7], scale: log", 5, "parameters.E.bounds", "log scale"),
    ("unknown parameter", "  mu_r: {", "  mu_rr: {", 4, "parameters.mu_rr", "did you mean 'mu_r'"),
    ("bad scale", "scale: log", "scale: logarithmic", 5, "parameters.E.scale", "not one of"),
    ("missing case file", f"case: {CASE}", "case: nosuch.yaml", 2, "case", "not found"),
    ("target key", "    sd: 0.5", "    sdev: 0.5", 9, "targets[0].sdev", "did you mean 'sd'"),
    (
        "one key searched twice",
        "  E: {",
        "  sand_sand.rolling_friction: {bounds: [0.1, 0.2]}\n  E: {",
        5,
        "parameters.sand_sand.rolling_friction",
        "which parameter 'mu_r' searches already",
    ),
    (
        "a group over a searched key",
        "  E: {",
        "  rolling_resistance: {bounds: [0.1, 0.2]}\n  E: {",
        5,
        "parameters.rolling_resistance",
        "which parameter 'mu_r' searches already",
    ),
    (
        "target condition",
        "    sd: 0.5",
        "    sd: 0.5\n    condition: slow",
        10,
        "targets[0].condition",
        "unknown condition",
    ),
    (
        "bounds and levels",
        "{bounds: [0.02, 0.6]}",
        "{bounds: [0.02, 0.6], levels: [0.1]}",
        4,
        "parameters.mu_r",
        "either bounds",
    ),
    (
        "trace missing",
        "    sd: 0.5",
        "    sd: 0.5\n    trace: nosuch.csv",
        10,
        "targets[0].trace",
        "not found",
    ),
    ("bad design", "budget: 10", "budget: 10\ndesign: {kind: random}", 11, "design.kind", "not one of"),
    (
        "bad fixed value",
        "budget: 10",
        "budget: 10\nset:\n  mu_s: 0.5\n  particles.count: 0",
        13,
        "set.particles.count",
        "must be in",
    ),
    (
        "deep key typo",
        "budget: 10",
        "budget: 10\nconditions:\n  low: {tool.mouldboard.top_lift: 60}",
        12,
        "conditions.low.tool.mouldboard.top_lift",
        "did you mean 'tool.mouldboard.top_lift_deg'",
    ),
]


def test_a_bad_value_from_the_command_line_is_named_as_such(write):
    """--set or --params-from: no line of the doe to point at, so the error says where
    the value came from."""
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD), fixed={"particles.count": 0})
    assert err.value.key == "particles.count" and err.value.file is None
    assert "particles.count=0, given on the command line (--set or --params-from)" in str(err.value)
    # values that fail a check of the case as a whole: the command line is named, not a set:
    with pytest.raises(ConfigError) as err:
        load_doe(CASES / "kure2021" / "doe.yaml", fixed={"particles.count": 3000})
    assert "with particles.count=3000 from the command line" in str(err.value)
    assert "key 'set'" not in str(err.value)


def test_a_condition_may_set_a_key_below_a_section(write):
    """tool.mouldboard.top_lift_deg is a case key two levels down; a condition sets it
    (in a mouldboard case: a pile test has no tool, a blade reads no mouldboard)."""
    plough = GOOD.replace(str(CASE), str((CASES / "ucgul2020" / "smoke.yaml").resolve())).replace(
        "angle_deg", "draught_N"
    )
    text = plough + "conditions:\n  low: {tool.mouldboard.top_lift_deg: 60}\n"
    doe = load_doe(write("doe.yaml", text.replace("    sd: 0.5", "    sd: 0.5\n    condition: low")))
    assert doe.case_for("low", {"mu_r": 0.1, "E": 2e6}, 1)["tool"]["mouldboard"]["top_lift_deg"] == 60


@pytest.mark.parametrize("what, old, new, line, key, words", BAD, ids=[b[0] for b in BAD])
def test_bad_doe(write, what, old, new, line, key, words):
    assert old in GOOD
    path = write("doe.yaml", GOOD.replace(old, new, 1))
    with pytest.raises(ConfigError) as err:
        load_doe(path)
    e = err.value
    assert e.file == str(path), what
    assert e.key == key, str(e)
    assert e.line == line, str(e)
    assert words in str(e)


@pytest.mark.parametrize(
    "paper, recordings",
    [
        ("kure2021", "recordings_table4.csv"),
        ("katinas2025", "recordings_table3.csv"),
        ("ucgul2020", "recordings_tests.csv"),
    ],
)
def test_each_papers_diagnosis_doe_reads_its_recordings(paper, recordings):
    """The shipped `calib diagnose` inputs load together: every condition's decks render,
    every recorded condition is one of the doe's, every observable a measure of its test."""
    from calib.diagnosis.recordings import load_recordings
    from calib.simulation import preflight_doe

    doe = load_doe(CASES / paper / "doe_diagnose.yaml")
    preflight_doe(doe)  # every condition's decks render and its tool fits the bin
    rec = load_recordings(CASES / paper / recordings, doe)
    assert rec.shape == "scalar" and "draught_N" in rec.observables
    assert {c for c, _, _ in rec.table.summary} <= set(doe.conditions)


def test_a_value_fixed_for_a_searched_parameter_is_refused_where_it_was_given(write):
    # the search overrides it in every run: silently, the user would think it was used
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD), fixed={"E": 3e6})
    assert err.value.key == "E" and "given on the command line" in str(err.value)
    assert "searches it as parameter 'E'" in str(err.value)
    text = GOOD.replace("budget: 10", "budget: 10\nset:\n  sand_sand.rolling_friction: 0.3")
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text))
    assert err.value.key == "set.sand_sand.rolling_friction" and err.value.line == 12
    text = GOOD + "conditions:\n  low: {mu_r: 0.3}\n"
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text.replace("    sd: 0.5", "    sd: 0.5\n    condition: low")))
    assert err.value.key == "conditions.low.mu_r" and err.value.line == 13
    # a diagnosis starts from its calibrated point, searched parameters included
    assert load_doe(write("doe.yaml", GOOD), fixed={"E": 3e6}, fixed_may_be_searched=True)


@pytest.mark.parametrize("name", ["a b", "../../etc", "x\nshell ls", "<b>x</b>"])
def test_names_that_label_lines_and_listings_are_plain(write, name):
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD.replace("name: t", f"name: {name!r}")))
    assert err.value.key == "name" and "letters, digits" in str(err.value)
    text = GOOD + f"conditions:\n  {name!r}: {{mu_r: 0.3}}\n"
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text))
    assert err.value.key.startswith("conditions.") and "condition name" in str(err.value)


def test_an_end_of_a_parameters_bounds_the_case_refuses_is_named_at_the_bounds(write):
    # rolling resistance 60 for 0.6: a typo, caught at its line, not at a run in the box
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD.replace("[0.02, 0.6]", "[0.02, 60]")))
    assert err.value.key == "parameters.mu_r.bounds" and err.value.line == 4
    assert "mu_r = 60.0 at an end of its range" in str(err.value) and "must be at most 5" in str(err.value)


def test_group_aliases_count_key_by_key_when_fixed_beside_a_search(write):
    # rolling_resistance fixed beside mu_r searched: the tool's and walls' stay fixed
    text = GOOD.replace("budget: 10", "budget: 10\nset:\n  rolling_resistance: 0.1")
    assert load_doe(write("doe.yaml", text)).case["sand_tool"]["rolling_friction"] == 0.1
    # a key of a searched group alias is overridden in every run
    text = GOOD.replace("mu_r: {bounds", "rolling_resistance: {bounds")
    text = text.replace("budget: 10", "budget: 10\nset:\n  sand_wall.rolling_friction: 0.1")
    with pytest.raises(ConfigError, match="searches it as parameter 'rolling_resistance'"):
        load_doe(write("doe.yaml", text))


def test_a_derived_parameters_range_is_left_to_the_decks(write):
    # psd_spread derives the count at each end: only the whole case can say if it fits
    text = GOOD.replace("mu_r: {bounds: [0.02, 0.6]}", "psd_spread: {bounds: [0.0, 0.35]}")
    assert load_doe(write("doe.yaml", text)).parameters[0].name == "psd_spread"


SANDBIN = GOOD.replace(str(CASE), str((CASES / "smoke" / "sandbin.yaml").resolve())).replace(
    "angle_deg", "draught_N"
)


def test_two_targets_of_one_name_are_refused_at_the_second(write):
    # values are kept by name: the angle would be fitted to the pile's height
    text = GOOD.replace(
        "  - measure: angle_deg\n",
        "  - measure: pile_height_m\n    name: pile\n    mean: 0.05\n    sd: 0.002\n"
        "  - measure: angle_deg\n    name: pile\n",
    )
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text))
    assert err.value.key == "targets[1].name" and "already targets[0]'s" in str(err.value)


def test_a_target_window_other_than_the_cases_is_refused(write):
    from calib.config import load_case

    window = load_case((CASES / "smoke" / "sandbin.yaml").resolve())["measure"]["window_m"]
    # the case's own window is accepted; another one would compare unlike stretches
    same = SANDBIN.replace("    sd: 0.5", f"    sd: 0.5\n    window_m: [{window[0]}, {window[1]}]")
    assert load_doe(write("doe.yaml", same)).targets[0].window_m == tuple(window)
    other = SANDBIN.replace("    sd: 0.5", "    sd: 0.5\n    window_m: [0.05, 0.1]")
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", other))
    assert err.value.key == "targets[0].window_m" and "measure.window_m" in str(err.value)
    pile = GOOD.replace("    sd: 0.5", "    sd: 0.5\n    window_m: [0.05, 0.1]")
    with pytest.raises(ConfigError, match="a pile has no travel"):
        load_doe(write("doe.yaml", pile))


def test_a_trace_gives_only_the_forces_it_records(write, tmp_path):
    (tmp_path / "rec.csv").write_text("x_m,Fx_N,Fz_N\n0.1,50,-20\n0.2,52,-21\n")
    text = SANDBIN.replace("draught_N", "energy_J").replace("    sd: 0.5", "    sd: 0.5\n    trace: rec.csv")
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text))
    assert err.value.key == "targets[0].trace" and "energy_J needs its mean and sd" in str(err.value)


def test_a_design_larger_than_its_own_budget_is_refused_before_anything_runs(write):
    from calib.campaign.checks import check_design_fits

    # 3 x 3 levels = 9 points in 2 conditions: 18 simulations where the budget holds 10
    text = (
        GOOD.replace("budget: 10", "budget: 10\ndesign: {kind: factorial, levels: 3}")
        + "conditions:\n  a: {}\n  b: {cylinder.lift_speed_m_s: 0.04}\n"
    ).replace("    sd: 0.5", "    sd: 0.5\n    condition: a")
    doe = load_doe(write("doe.yaml", text))
    with pytest.raises(ConfigError) as err:
        check_design_fits(doe)
    assert err.value.key == "budget" and err.value.line == 11 and "18 simulations" in str(err.value)
    # a --budget below it is a deliberate cut (the smoke flows) and stands
    check_design_fits(load_doe(write("doe.yaml", text), budget=4))
    huge = text.replace("levels: 3", "levels: 1000")
    with pytest.raises(ConfigError, match="more than 100000"):
        check_design_fits(load_doe(write("doe.yaml", huge), budget=4))


def test_two_conditions_that_render_one_simulation_are_refused_where_a_search_fits_them(write):
    from calib.campaign.checks import check_campaign

    # katinas2025's ripper elements O1 and O2 are one mesh here: the same decks (a key the
    # decks do not read at all, a box's wing, is refused earlier as such)
    text = (
        SANDBIN.replace(
            "    sd: 0.5\n",
            "    sd: 0.5\n    condition: w0\n  - {measure: draught_N, condition: w2, mean: 80.0, sd: 3.0}\n",
        )
        + "conditions:\n  w0: {tool.kind: ripper, tool.element: O1}\n  w2: {tool.kind: ripper, tool.element: O2}\n"
    ).replace("budget: 10", "budget: 30")
    with pytest.raises(ConfigError) as err:
        check_campaign(load_doe(write("doe.yaml", text)))
    assert err.value.key == "conditions.w2" and "render the same LIGGGHTS decks" in str(err.value)
    assert "tool.element: O1 / O2" in str(err.value)
    # nothing fitted (a table of predictions): said, not refused
    table = text.replace("budget: 30", "budget: 30\ndesign: {kind: table, table: [{mu_r: 0.1, E: 2e6}]}")
    table += "optimiser: {kind: none}\n"
    with pytest.warns(UserWarning, match="on one seed they are one simulation"):
        check_campaign(load_doe(write("doe.yaml", table)))


def test_a_case_given_as_a_doe_and_a_doe_given_as_a_case_are_named_as_such():
    from calib.config import load_case

    with pytest.raises(ConfigError, match="this is a case .*not a doe.yaml"):
        load_doe(CASES / "smoke" / "aor.yaml")
    with pytest.raises(ConfigError, match="this is a doe.yaml .*not a case"):
        load_case(CASES / "smoke" / "doe_aor.yaml")


def test_a_parameter_of_one_level_is_refused(write):
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD.replace("{bounds: [0.02, 0.6]}", "{levels: [0.2]}")))
    assert err.value.key == "parameters.mu_r.levels" and "at least two values" in str(err.value)


def test_a_declare_band_fraction_past_the_band_is_refused():
    from calib.optimisers import SurrogateSettings

    with pytest.raises(TypeError, match="declare_band_fraction"):
        SurrogateSettings.from_mapping({"declare_band_fraction": 2.0})


def test_optimiser_settings_under_an_optimiser_that_reads_none_are_refused(write):
    from calib.campaign.checks import check_campaign

    text = GOOD + "optimiser: {kind: trial_and_error, settings: {declare_band_fraktion: 0.5}}\n"
    with pytest.raises(ConfigError) as err:
        check_campaign(load_doe(write("doe.yaml", text)))
    assert err.value.key == "optimiser.settings" and "kind trial_and_error reads none" in str(err.value)


def test_a_bad_value_in_a_table_row_or_a_condition_is_refused_at_the_does_own_line(write):
    table = GOOD.replace(
        "budget: 10", "budget: 10\ndesign:\n  kind: table\n  table:\n    - {mu_r: 0.1, E: 2.0e+6, mu_s: 60}\n"
    )
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", table))
    assert err.value.file.endswith("doe.yaml") and err.value.line == 14
    assert err.value.key == "design.table[0].mu_s" and "at most 5" in str(err.value)
    cond = GOOD + "conditions:\n  slow: {cylinder.lift_speed_m_s: -0.05}\n"
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", cond.replace("    sd: 0.5", "    sd: 0.5\n    condition: slow")))
    assert err.value.file.endswith("doe.yaml") and err.value.key == "conditions.slow.cylinder.lift_speed_m_s"


@pytest.mark.parametrize("start, words", [('"0.3"', "'0.3', text, not a number"), ("yes", "a yes/no value")])
def test_a_start_that_is_no_number_is_named_as_such(write, start, words):
    text = GOOD.replace("{bounds: [0.02, 0.6]}", f"{{bounds: [0.02, 0.6], start: {start}}}")
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", text))
    assert err.value.key == "parameters.mu_r.start" and words in str(err.value)


def test_a_case_path_from_the_home_folder_is_expanded(write, monkeypatch, tmp_path):
    monkeypatch.setenv("HOME", str(tmp_path))
    (tmp_path / "aor.yaml").write_text(CASE.read_text())
    doe = load_doe(write("sub/doe.yaml", GOOD.replace(f"case: {CASE}", "case: ~/aor.yaml")))
    assert doe.case.source == (tmp_path / "aor.yaml").resolve()


def test_a_log_scale_on_levels_is_refused(write):
    with pytest.raises(ConfigError) as err:
        load_doe(write("doe.yaml", GOOD.replace("{bounds: [0.02, 0.6]}", "{levels: [0.1, 0.2], scale: log}")))
    assert err.value.key == "parameters.mu_r.scale" and "levels are run as listed" in str(err.value)


def test_a_traces_own_fluctuation_as_sd_is_said(write, tmp_path):
    """The sd a trace gives is the force's wobble along one pass, not the repeats' spread:
    said where the target gives neither sd nor tolerance, silent where it gives one."""
    import warnings

    (tmp_path / "rec.csv").write_text("x_m,Fx_N,Fz_N\n0.1,50,-20\n0.2,52,-21\n0.3,49,-20\n")
    text = SANDBIN.replace("    mean: 26.0\n    sd: 0.5", "    trace: rec.csv")
    with pytest.warns(
        UserWarning, match=r"draught_N@default: its sd 1\.528 is the recorded trace's fluctuation"
    ):
        doe = load_doe(write("doe.yaml", text))
    assert doe.targets[0].mean == pytest.approx(50.333, abs=1e-3)
    for given in ("    trace: rec.csv\n    sd: 3.0", "    trace: rec.csv\n    tolerance: 5.0"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            load_doe(write("doe.yaml", SANDBIN.replace("    mean: 26.0\n    sd: 0.5", given)))


def test_a_bin_tests_search_runs_share_one_bed_per_search_seed(write):
    # ucgul2020 searches e and Y on seed 1: every search run starts from seed 1's bed
    assert load_doe(CASES / "ucgul2020" / "doe.yaml").search_beds() == 1
    # a pile pours its own for every run
    assert load_doe(CASES / "katinas2025" / "doe_aor.yaml").search_beds() == 0
    # a searched bed-level key (the particles' size) makes each point its own bed
    bin_case = (CASES / "ucgul2020" / "smoke.yaml").resolve()
    doe = f"""\
case: {bin_case}
parameters:
  particles.radius_m: {{bounds: [0.025, 0.035]}}
conditions:
  test11: {{tool.depth_m: 0.225}}
targets:
  - {{measure: draught_N, condition: test11, mean: 5500, sd: 330}}
budget: 4
"""
    assert load_doe(write("doe.yaml", doe)).search_beds() == 0


def test_a_searched_condition_or_a_held_out_one_without_a_target_is_warned_of(write):
    import warnings

    text = GOOD.replace("    sd: 0.5\n", "    sd: 0.5\n    condition: slow\n") + (
        "conditions:\n  slow: {cylinder.lift_speed_m_s: 0.02}\n  fast: {cylinder.lift_speed_m_s: 0.05}\n"
    )
    with pytest.warns(UserWarning, match="condition 'fast' has no target: it runs at every point"):
        load_doe(write("doe.yaml", text))
    held_out = GOOD + "validation:\n  conditions:\n    fast: {cylinder.lift_speed_m_s: 0.05}\n"
    with pytest.warns(UserWarning, match="validation condition 'fast' has no target"):
        load_doe(write("doe.yaml", held_out))
    # a replay of a table runs what it is told: nothing to say
    replay = text + "design: {kind: table, table: [{mu_r: 0.1, E: 2e6}]}\noptimiser: {kind: none}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_doe(write("doe.yaml", replay))


def test_a_target_margin_as_wide_as_its_mean_is_warned_of(write):
    loose = GOOD.replace("    sd: 0.5\n", "    sd: 0.5\n    tolerance: 50.0\n")
    with pytest.warns(UserWarning, match=r"margin ± 50 is as wide as its mean"):
        load_doe(write("doe.yaml", loose))
    with pytest.warns(UserWarning, match=r"margin ± 52 is as wide as its mean"):
        load_doe(write("doe.yaml", GOOD.replace("budget: 10", "budget: 10\ntolerance: 104")))


def test_a_doe_whose_case_names_itself_is_told_so(tmp_path):
    p = tmp_path / "doe.yaml"
    p.write_text(GOOD.replace(f"case: {CASE}", "case: doe.yaml"))
    with pytest.raises(ConfigError, match="case: names this doe.yaml itself") as err:
        load_doe(p)
    assert err.value.key == "case" and err.value.line == 2


def test_a_doe_case_is_looked_for_beside_the_doe_not_in_the_working_folder(tmp_path, monkeypatch):
    """A case: aor.yaml missing beside the doe is an error, not the aor.yaml of the folder
    calib happens to run in (another case, run unsaid)."""
    from calib.errors import ConfigError

    (tmp_path / "aor.yaml").write_text((CASES / "smoke" / "aor.yaml").read_text())
    (tmp_path / "d").mkdir()
    doe = (CASES / "smoke" / "doe_aor.yaml").read_text()
    doe = "\n".join("case: aor.yaml" if line.startswith("case:") else line for line in doe.splitlines())
    (tmp_path / "d" / "doe.yaml").write_text(doe)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match=r"case file not found: .*d/aor.yaml"):
        load_doe(Path("d/doe.yaml"))
    # a shipped case's name is still found among the shipped ones
    (tmp_path / "d" / "doe.yaml").write_text(doe.replace("case: aor.yaml", "case: smoke/aor"))
    assert load_doe(Path("d/doe.yaml")).case.source == (CASES / "smoke" / "aor.yaml").resolve()
