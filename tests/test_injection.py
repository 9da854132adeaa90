"""No string from a user's file reaches a deck line unescaped: a hostile value in any
string field of a case is either rejected (file, key) or leaves every command line of
every deck as it was."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from calib.config import CASE_SCHEMA, F, case_from_dict, load_case
from calib.decks import aor_deck, comment_text, fill_deck, pass_deck, probe_deck, probe_pairs
from calib.errors import CalibError, ConfigError
from calib.resources import cases_dir

HOSTILE = [
    "smoke\nshell touch PWNED",
    "x\rshell touch PWNED",
    "x & \nshell touch PWNED",
    "x ${shell} $(rm)",
    'x" # "',
    # line breaks that Python's splitlines() knows and a deck writer might split on
    "x\u2028shell touch PWNED",
    "x\x85shell touch PWNED",
    "x\x0bshell touch PWNED",
]


def _string_fields(schema: dict[str, F], prefix: str = "") -> list[str]:
    out = []
    for key, f in schema.items():
        if isinstance(f.kind, dict):
            out += _string_fields(f.kind, prefix + key + ".")
        elif f.kind is str:
            out.append(prefix + key)
    return out


STRING_FIELDS = _string_fields(CASE_SCHEMA)


def _other_fields(schema: dict[str, F], prefix: str = "") -> list[str]:
    """Every leaf field that is not a plain string: numbers, numbers-or-keywords
    ("off", "auto"), booleans, lists."""
    out = []
    for key, f in schema.items():
        if isinstance(f.kind, dict):
            out += _other_fields(f.kind, prefix + key + ".")
        elif f.kind is not str:
            out.append(prefix + key)
    return out


OTHER_FIELDS = _other_fields(CASE_SCHEMA)


def _decks(case) -> list[str]:
    if case.test == "angle_of_repose":
        texts = [aor_deck(case).text]
    else:
        texts = [fill_deck(case).text, pass_deck(case, Path("bed.restart"), 0.15).text]
    texts += [probe_deck(case, p, speed_m_s=0.5, duration_s=0.001).text for p in probe_pairs(case)]
    return texts


def _commands(text: str) -> list[str]:
    """Every line that LIGGGHTS would read as a command (comments stripped)."""
    return [ln.split("#", 1)[0].rstrip() for ln in text.splitlines() if ln.split("#", 1)[0].strip()]


def _set(raw: dict, path: str, value: str) -> dict:
    out = copy.deepcopy(raw)
    node = out
    *parents, last = path.split(".")
    for p in parents:
        node = node.setdefault(p, {})
    node[last] = value
    return out


@pytest.mark.parametrize("name", ["smoke/aor", "smoke/sandbin", "smoke/plough"])
@pytest.mark.parametrize("field", STRING_FIELDS)
def test_hostile_string_is_rejected_or_inert(name, field):
    base = load_case(cases_dir() / f"{name}.yaml")
    reference = [_commands(t) for t in _decks(base)]
    for bad in HOSTILE:
        raw = _set(base.data, field, bad)
        try:
            case = case_from_dict(raw, base.source)
            decks = _decks(case)
        except ConfigError as exc:
            assert field.split(".")[-1] in str(exc)  # the error names the key
            continue
        except CalibError:
            continue  # refused before any deck (e.g. an STL path that does not exist)
        assert [_commands(t) for t in decks] == reference, (field, bad)
        assert not any("PWNED" in ln for t in decks for ln in _commands(t))


def test_name_with_a_newline_names_file_and_key(write):
    p = write("case.yaml", (cases_dir() / "smoke" / "aor.yaml").read_text() + 'name: "a\\nshell touch X"\n')
    text = p.read_text().replace("name: smoke-aor\n", "")
    p.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_case(p)
    msg = str(err.value)
    assert "case.yaml" in msg and "name" in msg and "letters, digits" in msg


def test_comment_text_keeps_one_line():
    assert (
        "\n" not in comment_text("a\nb") and "&" not in comment_text("a&") and "$" not in comment_text("$x")
    )


@pytest.mark.parametrize("name", ["smoke/aor", "smoke/sandbin"])
@pytest.mark.parametrize("field", OTHER_FIELDS)
def test_a_hostile_string_in_a_number_or_keyword_field_is_refused_by_its_key(name, field):
    # a number given as text ("1e-3 & shell ...") must not pass as a number
    base = load_case(cases_dir() / f"{name}.yaml")
    for bad in ("0.5\nshell touch PWNED", "1e-3 & shell touch PWNED", "off\u2028shell touch PWNED"):
        raw = _set(base.data, field, bad)
        with pytest.raises(ConfigError) as exc:
            case = case_from_dict(raw, base.source)
            _decks(case)
        assert field.split(".")[-1] in str(exc.value), (field, bad)
