from __future__ import annotations

import copy

import pytest

from calib.config import OFF, apply_overrides, load_case, parse_value
from calib.errors import ConfigError
from calib.resources import cases_dir

CASES = cases_dir()

BASE = """\
test: sandbin
particles:
  radius_m: 0.008
  count: 4900
material: {youngs_modulus_Pa: 1.7e6}
sand_sand: {friction: 0.7, rolling_friction: off}
sand_tool: {friction: 0.4, rolling_friction: 0.1}
sand_wall: {friction: 0.5, rolling_friction: 0.1}
tool:
  depth_m: 0.08
"""


def test_shipped_smoke_cases_load():
    for name in ("aor", "sandbin", "plough"):
        case = load_case(CASES / "smoke" / f"{name}.yaml")
        assert case.test in ("angle_of_repose", "sandbin", "plough")


def test_defaults_and_off(write):
    case = load_case(write("c.yaml", BASE))
    assert case["sand_sand"]["rolling_friction"] == OFF
    assert case["sand_tool"]["restitution"] == 0.3  # default filled
    assert case["particles"]["density_kg_m3"] == 2650.0


def test_exponent_without_dot_is_a_number(write):
    case = load_case(write("c.yaml", BASE.replace("youngs_modulus_Pa: 1.7e6", "youngs_modulus_Pa: 2e6")))
    assert case["material"]["youngs_modulus_Pa"] == 2e6


def test_a_whole_number_in_exponent_form_is_an_integer_and_a_leading_zero_is_refused(write):
    case = load_case(write("c.yaml", BASE.replace("count: 4900", "count: 4.9e3")))
    assert case["particles"]["count"] == 4900 and isinstance(case["particles"]["count"], int)
    with pytest.raises(ConfigError, match="expected an integer"):
        load_case(write("c.yaml", BASE.replace("count: 4900", "count: 4900.5")))
    # YAML 1.1 reads 0600 as octal: 384 particles, silently
    with pytest.raises(ConfigError) as err:
        load_case(write("c.yaml", BASE.replace("count: 4900", "count: 0600")))
    assert err.value.line == 4 and "write 600" in str(err.value)
    with pytest.raises(ConfigError, match="base 60"):
        load_case(write("c.yaml", BASE.replace("count: 4900", "count: 1:30")))


def test_yaml_merge_keys_share_an_anchored_block(write):
    """'<<: *anchor' copies the anchored keys; a key given beside it wins, and an error
    in a merged value still names the line where it was written."""
    text = BASE.replace(
        "sand_tool: {friction: 0.4, rolling_friction: 0.1}\nsand_wall: {friction: 0.5, rolling_friction: 0.1}",
        "sand_tool: &steel {friction: 0.4, rolling_friction: 0.1}\nsand_wall: {<<: *steel, friction: 0.5}",
    )
    case = load_case(write("c.yaml", text))
    assert case["sand_wall"]["friction"] == 0.5 and case["sand_wall"]["rolling_friction"] == 0.1
    bad = text.replace("rolling_friction: 0.1}", "rolling_friction: -1}", 1)
    with pytest.raises(ConfigError) as e:
        load_case(write("d.yaml", bad))
    assert e.value.line == 7 and e.value.key.endswith("rolling_friction")


@pytest.mark.parametrize(
    "extra, line, key, words",
    [
        ("  depht_m: 0.1\n", 11, "tool.depht_m", "did you mean 'depth_m'"),
        ("  speed_m_s: fast\n", 11, "tool.speed_m_s", "expected a finite number"),
        ("  kind: plow\n", 11, "tool.kind", "not one of"),
        ("  travel_m: -0.2\n", 11, "tool.travel_m", "must be > 0"),
    ],
)
def test_bad_case_names_file_line_key(write, extra, line, key, words):
    path = write("bad.yaml", BASE + extra)
    with pytest.raises(ConfigError) as err:
        load_case(path)
    e = err.value
    assert e.file == str(path) and e.line == line and e.key == key
    assert words in str(e)


def test_unknown_top_level_key(write):
    with pytest.raises(ConfigError) as err:
        load_case(write("bad.yaml", BASE + "partikles: {}\n"))
    assert err.value.line == 11 and err.value.key == "partikles"


def test_missing_required(write):
    with pytest.raises(ConfigError) as err:
        load_case(write("bad.yaml", "test: sandbin\nparticles: {count: 10}\n"))
    assert err.value.key == "particles.radius_m"


def test_not_yaml(write):
    with pytest.raises(ConfigError) as err:
        load_case(write("bad.yaml", "test: [sandbin\n"))
    assert "not valid YAML" in str(err.value)


def test_overrides_aliases_and_revalidation(write):
    case = load_case(write("c.yaml", BASE))
    new = apply_overrides(case, {"mu_r": 0.2, "tool.depth_m": 0.1, "E": 3e6})
    assert new["sand_sand"]["rolling_friction"] == 0.2
    assert new["tool"]["depth_m"] == 0.1
    assert new["material"]["youngs_modulus_Pa"] == 3e6
    assert case["tool"]["depth_m"] == 0.08  # the original is untouched
    with pytest.raises(ConfigError, match="did you mean"):
        apply_overrides(case, {"mu_rr": 0.2})
    with pytest.raises(ConfigError, match="expected a finite number"):
        apply_overrides(case, {"depth": "deep"})


def test_parse_value():
    assert parse_value("off") == OFF
    assert parse_value("3") == 3
    assert parse_value("2e6") == 2e6
    assert parse_value("stl") == "stl"


def test_a_size_spread_keeps_the_bed_as_deep():
    # psd_spread widens the grading at the same solid volume: a lab's wider sand fills the
    # bin as deep, while a spread at a fixed count would make a shallower bed
    from calib.config import estimated_bed_height_m, load_case, resolve_name

    case = load_case("diagnosis/case")
    wide = case.with_values({"psd_spread": 0.35})
    assert wide["particles"]["radius_spread"] == 0.35
    assert wide["particles"]["count"] > 1.5 * case["particles"]["count"]
    assert estimated_bed_height_m(wide.data) == pytest.approx(estimated_bed_height_m(case.data), rel=1e-3)
    assert resolve_name("psd_spread") == "particles.radius_spread"
    # a count given beside it wins: the user said so
    both = case.with_values({"psd_spread": 0.2, "particles.count": 2700})
    assert both["particles"]["count"] == 2700


def test_a_list_can_be_set_from_the_command_line():
    assert parse_value("[0.15, 0.35]") == [0.15, 0.35]
    assert parse_value("[]") == []
    case = load_case("smoke/sandbin")
    assert apply_overrides(case, {"measure.window_m": parse_value("[0.1,0.18]")})["measure"]["window_m"] == [
        0.1,
        0.18,
    ]


def test_two_names_for_one_key_with_two_values_are_refused():
    case = load_case(CASES / "smoke" / "aor.yaml")
    with pytest.raises(ConfigError, match="mu_s and sand_sand.friction both set sand_sand.friction"):
        apply_overrides(case, {"mu_s": 0.5, "sand_sand.friction": 0.6})
    assert apply_overrides(case, {"mu_s": 0.5, "sand_sand.friction": 0.5})["sand_sand"]["friction"] == 0.5


def test_a_section_given_a_value_is_named_at_its_line(write):
    with pytest.raises(ConfigError) as err:
        load_case(
            write("c.yaml", BASE.replace("particles:\n  radius_m: 0.008\n  count: 4900\n", "particles: 5\n"))
        )
    assert (
        err.value.key == "particles"
        and err.value.line == 2
        and "expected a section of keys" in str(err.value)
    )


def test_a_check_after_loading_names_the_keys_line_or_the_value_set_over_the_file(tmp_path):
    # geometry and time-step checks run on the loaded case; the error still names the line
    from calib.config import load_case
    from calib.config.located import key_line
    from calib.resources import cases_dir

    text = (
        (cases_dir() / "smoke" / "sandbin.yaml")
        .read_text()
        .replace("box_height_m: 0.45", "box_height_m: 0.3")
        .replace("fill_height_m: 0.35", "fill_height_m: 0.3")
    )
    path = tmp_path / "sb.yaml"
    path.write_text(text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "box_height_m" in t)
    assert key_line(path, "bin.box_height_m") == line
    assert key_line(path, "bin.no_such_key") == key_line(path, "bin")  # a default: its section
    assert key_line(tmp_path / "gone.yaml", "bin") is None
    case = load_case(path)
    assert str(case.error("too low", "bin.box_height_m")).startswith(f"{path}:{line}, key 'bin.box_height_m'")
    # a value a condition or --set gave is not on the file's line: it is named instead
    err = str(case.with_values({"bin.box_height_m": 0.31}).error("too low", "bin.box_height_m"))
    assert f"{path}, key" in err and "(in this run bin.box_height_m 0.31, not the case file's value)" in err
    # a value set under the key named counts too (tool.mouldboard.top_lift_deg under tool.mouldboard)
    err = str(case.with_values({"bin.box_height_m": 0.31}).error("too low", "bin"))
    assert "in this run bin.box_height_m 0.31" in err


def test_a_consistency_check_names_the_line_or_the_run_value_that_failed(tmp_path):
    # the checks after validation know the key but not the file's lines: they are found
    from calib.resources import cases_dir

    text = (cases_dir() / "smoke" / "sandbin.yaml").read_text()
    assert "rotate_deg" not in text  # the default; write one that fails
    text = text.replace("tool:\n", "tool:\n  rotate_deg: [0, 90]\n", 1)
    path = tmp_path / "sb.yaml"
    path.write_text(text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "rotate_deg" in t)
    with pytest.raises(ConfigError) as err:
        load_case(path)
    assert (err.value.line, err.value.key) == (line, "tool.rotate_deg")
    good = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    with pytest.raises(ConfigError) as err:
        good.with_values({"tool.rotate_deg": [0, 90]})
    assert err.value.line is None and "in this run tool.rotate_deg [0, 90]" in str(err.value)


def test_the_law_keys_table_says_which_law_reads_which_key():
    """LAW_KEYS copies calib.contact_law: a key changes the decks exactly under the laws
    that own it (the check that refuses the others rests on it)."""
    from calib.config.checks import LAW_KEYS
    from calib.simulation import preflight

    base = load_case(CASES / "smoke" / "sandbin.yaml")
    other = {
        "contact.stiffness_ratio": 3.0,
        "contact.plasticity_depth": 0.1,
        "contact.adhesion_stiffness": 0.5,
        "contact.characteristic_velocity_m_s": 1.0,
        "contact.yield_strength_Pa": 3.0e6,
    }
    for law in LAW_KEYS:
        yield_at = {"contact.yield_strength_Pa": 2.0e6} if law == "edem" else {}
        at = base.with_values({"contact.law": law, **yield_at})
        digest = preflight(at)
        for key, value in other.items():
            owned = key.split(".")[1] in LAW_KEYS[law]
            changed = preflight(_set_unchecked(at, {key: value})) != digest
            assert changed == owned, (law, key)
            if not owned:  # and refused where a run sets it with the law
                with pytest.raises(ConfigError, match=f"{key} is read by contact.law"):
                    base.with_values({"contact.law": law, **yield_at, key: value})


def test_each_papers_flow_names_shipped_campaigns():
    import yaml

    from calib.papers import FLOW_CAMPAIGNS

    names = {yaml.safe_load(p.read_text()).get("name") for p in CASES.glob("*/doe*.yaml")}
    for paper, flow in FLOW_CAMPAIGNS.items():
        for what, _, campaigns in flow:
            assert set(campaigns) <= names, (paper, what, set(campaigns) - names)


def test_a_run_that_switches_the_tool_kind_or_the_law_keeps_the_files_keys_of_the_other():
    """The file's mouldboard keys (or EDEM's yield strength) stay in a case whose run
    switches the kind (or the law): not refused as keys the decks do not read."""
    plough = load_case(CASES / "ucgul2020" / "smoke.yaml")
    assert plough.with_values({"tool.kind": "box"})["tool"]["kind"] == "box"
    assert plough.with_values({"contact.law": "rocky"})["contact"]["law"] == "rocky"
    with pytest.raises(ConfigError, match="tool.wing is read by tool.kind tine only"):
        load_case(CASES / "smoke" / "sandbin.yaml").with_values({"tool.wing": 2})
    # the keys a switching run sets itself are checked against the kind it switches to
    with pytest.raises(ConfigError, match="tool.mouldboard is read by tool.kind mouldboard only"):
        plough.with_values({"tool.kind": "box", "tool.mouldboard.top_lift_deg": 50})


def test_the_tool_shape_table_says_which_kind_reads_which_key():
    """TOOL_SHAPE_KEYS copies decks.bin.tool_mesh: a key changes the decks exactly under
    the kinds that build from it (a mesh of your own is left out: it needs a file)."""
    from calib.config.checks import TOOL_SHAPE_KEYS
    from calib.simulation import preflight

    base = load_case(CASES / "smoke" / "sandbin.yaml").with_values({"bin.clearance_m": 0.3})
    other = {
        "tool.width_m": 0.04,
        "tool.thickness_m": 0.015,
        "tool.height_m": 0.3,
        "tool.rake_deg": 30.0,
        "tool.wing": 2,
        "tool.element": "D1",
    }
    for kind in ("box", "blade", "tine", "ripper"):
        at = base.with_values({"tool.kind": kind})
        digest = preflight(at)
        for key, value in other.items():
            owned = key.split(".")[1] in TOOL_SHAPE_KEYS[kind]
            changed = preflight(_set_unchecked(at, {key: value})) != digest
            assert changed == owned, (kind, key)
            if not owned:  # and refused where a run sets it with the kind
                with pytest.raises(ConfigError, match=f"{key} is read by tool.kind"):
                    base.with_values({"tool.kind": kind, key: value})


def _set_unchecked(case, values: dict):
    """``case`` with dotted ``values`` set past the checks, so that the decks show what
    a key the checks refuse would change."""
    from calib.config.case import Case

    data = copy.deepcopy(case.data)
    for key, value in values.items():
        section, name = key.split(".")
        data[section][name] = value
    return Case(data=data, source=case.source, overrides=dict(case.overrides))


def test_a_value_of_0_is_0_and_not_off():
    """0 == False in Python: a fill friction, rolling friction or cohesion of 0 stays a
    number (a frictionless pour), while off, false and null switch the model off."""
    case = load_case(CASES / "smoke" / "sandbin.yaml")
    assert case.with_values({"bin.fill_friction": 0})["bin"]["fill_friction"] == 0.0
    assert case.with_values({"sand_sand.rolling_friction": 0})["sand_sand"]["rolling_friction"] == 0.0
    assert case.with_values({"bin.fill_friction": False})["bin"]["fill_friction"] == OFF
    # the levels 0 and false are two runs; off and false one
    from calib.doe.parameters import _level_key

    assert _level_key(0) != _level_key(False) and _level_key("off") == _level_key(False)
    assert _level_key(0.1) == _level_key(1e-1) and _level_key(1) != _level_key(True)


def test_yaml_nested_thousands_deep_is_an_error_naming_the_file(tmp_path):
    from calib.config.located import load_yaml

    for depth in (600, 5000):  # past calib's own reading, and past PyYAML's
        p = tmp_path / f"deep{depth}.yaml"
        p.write_text("test: angle_of_repose\nx: " + "[" * depth + "]" * depth + "\n")
        with pytest.raises(ConfigError, match="nested deeper than calib reads") as err:
            load_yaml(p)
        assert str(err.value.file) == str(p)
