"""A run's identity: the hash of everything that decides its result (signac's idea).

The fully validated case with every override applied (the replicate seed included), its
rendered decks and meshes, the LIGGGHTS build and the version of calib's measures. Two runs
with one key are one run: a campaign skips a key its store has finished.
"""

from __future__ import annotations

import hashlib
import json

from calib import runner
from calib.config import CASE_SCHEMA, Case
from calib.config.case_schema import UNUSED_SECTIONS
from calib.measures import measures_version
from calib.simulation import input_digest
from calib.simulation.bin import PLACEMENT_VERSION


def run_key(case: Case) -> str:
    """The identity of a run: sha256 of everything that decides its result: the case's
    values that differ from the defaults, the rendered decks and meshes (a template or STL
    change reruns), the LIGGGHTS build and the version of calib's measures (a docs change
    does not rerun). A changed default that decides a measure must raise MEASURES_VERSION
    (or its test's entry in MEASURES_VERSION_BY_TEST); one that decides a deck shows in
    the deck digest; a change in how a pass places its tool on the bed raises
    PLACEMENT_VERSION."""
    # a case's name and description label it and decide nothing; values at their defaults
    # are left out, so a new case key (with a default) does not change old runs' keys
    stated = stated_case(case)
    parts = {
        "case": stated,
        "decks": input_digest(case),
        "liggghts": runner.liggghts_version(),  # looked up per call: a test swaps the build
        "measures": measures_version(case.test),
    }
    if stated.get("tool", {}).get("depth_from") == "path":
        # the decks' digest renders on an estimated bed: how the tool is placed on the real
        # one is not in it (runs placed from the whole bed, 'bed', keep their old keys)
        parts["placement"] = PLACEMENT_VERSION
    blob = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def stated_case(case: Case) -> dict:
    """The case's values that differ from the schema defaults, without its labels (name,
    description) and the keys that decide no result (``_NOT_DECIDING``): what decides a
    run, stable when the schema gains a defaulted key."""
    stated = _stated(case.data, CASE_SCHEMA)
    # a section the test never reads holds only defaults (load_case refuses it stated), and
    # a default new since (tool.depth_from) must not change a pile's key
    for label in ("name", "description", *UNUSED_SECTIONS.get(case.test, ())):
        stated.pop(label, None)
    for section, key in _NOT_DECIDING:
        stated.get(section, {}).pop(key, None)
        if stated.get(section) == {}:
            del stated[section]
    return stated


#: case keys that decide no result: a timeout is the machine's limit (raised, with
#: --retry-timeouts, the runs it cut off run again; the finished ones keep their keys)
_NOT_DECIDING = (("run", "timeout_s"),)


def _stated(data: dict, schema: dict) -> dict:
    """``data`` without the values that equal their schema defaults (recursively)."""
    out = {}
    for k, v in data.items():
        f = schema.get(k)
        if f is not None and isinstance(f.kind, dict) and isinstance(v, dict):
            sub = _stated(v, f.kind)
            if sub:
                out[k] = sub
        elif f is None or v != _key_reference(f) or (f.required and f.key_default is None):
            out[k] = v
    return out


def _key_reference(f) -> object:
    """The value of a field that a run key leaves out: its default, or for a field that
    became required its former default (``F.key_default``)."""
    return f.key_default if f.key_default is not None else f.default
