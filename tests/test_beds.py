"""Beds are poured once and reused only whole: a record without its restart file (a store
copied to a new machine with its beds' records) is poured again, not read as a bed."""

from __future__ import annotations

import json

from calib.beds import BED_RECORD, BED_RESTART, bed_deck, prepare_bed
from calib.config.case import load_case
from calib.resources import cases_dir
from calib.runner import Outcome, Status


def _pours(monkeypatch) -> list[str]:
    import calib.beds as beds_mod

    calls: list[str] = []

    def fake_run_deck(deck, run_dir, **kw):
        calls.append(str(run_dir))
        return Outcome(Status.INCOMPLETE, "stands in for a pour", run_dir=str(run_dir))

    monkeypatch.setattr(beds_mod, "run_deck", fake_run_deck)
    return calls


def _record(bdir, bid):
    bdir.mkdir(parents=True)
    outcome = Outcome(Status.COMPLETED, "", run_dir=str(bdir)).to_json()
    (bdir / BED_RECORD).write_text(json.dumps({"surface_m": 0.1, "outcome": outcome, "bed_id": bid}))


def test_a_bed_record_without_its_restart_is_poured_again(tmp_path, monkeypatch):
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    _record(tmp_path / bid, bid)
    calls = _pours(monkeypatch)
    bed = prepare_bed(case, tmp_path)
    assert calls and not bed.reused


def test_a_whole_bed_is_reused(tmp_path, monkeypatch):
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    _record(tmp_path / bid, bid)
    (tmp_path / bid / BED_RESTART).write_text("restart")
    calls = _pours(monkeypatch)
    bed = prepare_bed(case, tmp_path)
    assert not calls and bed.reused and bed.surface_m == 0.1
