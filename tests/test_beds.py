"""Beds are poured once and reused only whole: a record without its restart file (a store
copied to a new machine with its beds' records) is poured again, not read as a bed; one
packed into a mirror (--mirror-beds) is unpacked there instead."""

from __future__ import annotations

import json

import pytest

from calib.beds import (
    BED_DUMP,
    BED_RECORD,
    BED_RESTART,
    bed_deck,
    bed_made,
    pack_beds,
    prepare_bed,
    unpack_beds,
)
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


def test_a_bed_poured_again_keeps_the_time_of_its_earlier_pours(tmp_path, monkeypatch):
    """A flow's wall time counts every pour of a bed: the one on the old machine too."""
    import calib.beds as beds_mod
    from calib.beds import bed_wall_s

    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    _record(tmp_path / bid, bid)
    info = json.loads((tmp_path / bid / BED_RECORD).read_text())
    info["outcome"]["wall_s"] = 1200.0  # the first pour, on the machine the store came from
    (tmp_path / bid / BED_RECORD).write_text(json.dumps(info))

    def poured(deck, run_dir, **kw):
        (run_dir / BED_RESTART).write_text("restart")
        out = Outcome(Status.COMPLETED, "", run_dir=str(run_dir))
        out.wall_s = 600.0
        return out

    monkeypatch.setattr(beds_mod, "run_deck", poured)
    monkeypatch.setattr(beds_mod, "read_dump", lambda path: type("D", (), {"atoms": None})())
    monkeypatch.setattr(beds_mod, "bed_surface_m", lambda atoms, case: 0.2)
    monkeypatch.setattr(beds_mod, "bed_packing", lambda atoms, case, surface: 0.6)
    assert prepare_bed(case, tmp_path).outcome.ok
    assert bed_wall_s(tmp_path, bid) == 1800.0
    assert json.loads((tmp_path / bid / BED_RECORD).read_text())["earlier_pours_wall_s"] == [1200.0]


def test_a_pour_killed_after_its_restart_leaves_no_bed_that_reads_as_made(tmp_path, monkeypatch):
    """The record copied from a mirror is gone before the bed is poured again: a pour cut
    off after LIGGGHTS wrote its restart (before the dump, before its end) is no bed."""
    import calib.beds as beds_mod

    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    _record(tmp_path / bid, bid)

    def killed_after_the_restart(deck, run_dir, **kw):
        (run_dir / BED_RESTART).write_bytes(b"part of a restart")
        return Outcome(Status.KILLED, "killed by signal 9", run_dir=str(run_dir))

    monkeypatch.setattr(beds_mod, "run_deck", killed_after_the_restart)
    bed = prepare_bed(case, tmp_path)
    assert not bed.outcome.ok and not bed_made(tmp_path / bid)


def test_a_whole_bed_is_reused(tmp_path, monkeypatch):
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    _record(tmp_path / bid, bid)
    (tmp_path / bid / BED_RESTART).write_text("restart")
    calls = _pours(monkeypatch)
    bed = prepare_bed(case, tmp_path)
    assert not calls and bed.reused and bed.surface_m == 0.1


def _made_bed(bdir, bid, restart=b"restart bytes " * 1000):
    _record(bdir, bid)
    (bdir / BED_RESTART).write_bytes(restart)
    (bdir / BED_DUMP).parent.mkdir(parents=True)
    (bdir / BED_DUMP).write_text("ITEM: TIMESTEP\n0\n")
    return bdir


def test_a_packed_bed_is_unpacked_whole_on_a_new_machine_and_not_poured_again(tmp_path, monkeypatch):
    from calib.campaign.copy import copy_campaign, pack_campaign_beds, restore_beds
    from calib.store import STORE_FILE, Store

    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    machine1, mirror = tmp_path / "machine1", tmp_path / "results"
    _made_bed(machine1 / "beds" / bid, bid)
    (machine1 / "beds" / "pouring").mkdir()  # a bed still pouring: no record yet, not packed
    Store(machine1 / STORE_FILE)
    copy_campaign(machine1, mirror)
    assert not list((mirror / "beds").glob("*/*.xz"))  # without --mirror-beds: records only
    assert pack_campaign_beds(machine1, mirror) == [bid]
    packs = sorted(p.name for p in (mirror / "beds" / bid).iterdir())
    assert packs == ["bed.json", "bed.restart.xz", "final.dump.xz"]
    assert (mirror / "beds" / bid / "bed.restart.xz").stat().st_size < (
        machine1 / "beds" / bid / BED_RESTART
    ).stat().st_size
    assert pack_beds(machine1 / "beds", mirror / "beds") == []  # packed once only
    machine2 = tmp_path / "machine2"
    assert restore_beds(machine2, mirror) == ([bid], {})
    assert bed_made(machine2 / "beds" / bid)
    for f in (BED_RESTART, BED_DUMP, BED_RECORD):
        assert (machine2 / "beds" / bid / f).read_bytes() == (machine1 / "beds" / bid / f).read_bytes()
    calls = _pours(monkeypatch)
    assert prepare_bed(case, machine2 / "beds").reused and not calls
    assert restore_beds(machine2, mirror) == ([], {})  # a made bed is left as it is


def test_a_pack_that_does_not_read_is_removed_and_the_bed_poured_again(tmp_path, monkeypatch):
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    bid, _ = bed_deck(case)
    src, mirror = _made_bed(tmp_path / "src" / bid, bid), tmp_path / "mirror"
    pack_beds(src.parent, mirror)
    (mirror / bid / BED_RECORD).write_text((src / BED_RECORD).read_text())
    packed = mirror / bid / "bed.restart.xz"
    packed.write_bytes(packed.read_bytes()[:40])  # cut short
    dst = tmp_path / "dst"
    done, failed = unpack_beds(mirror, dst)
    assert done == [] and "does not decompress" in failed[bid]
    assert not (dst / bid / BED_RESTART).exists() and not (dst / bid / BED_DUMP).exists()
    assert not list((dst / bid).rglob(".*.part"))
    assert not packed.exists()  # so that the bed poured again is packed anew
    calls = _pours(monkeypatch)
    prepare_bed(case, dst)
    assert calls  # poured, as without a pack


def test_an_unpack_cut_short_leaves_no_bed_that_reads_as_made(tmp_path, monkeypatch):
    import calib.beds as beds_mod

    src, mirror = _made_bed(tmp_path / "src" / "b1", "b1"), tmp_path / "mirror"
    pack_beds(src.parent, mirror)
    (mirror / "b1" / BED_RECORD).write_text((src / BED_RECORD).read_text())
    real, seen = beds_mod._unxz, []

    def cut(packed, out):  # Ctrl-C once the first file is whole
        if seen:
            raise KeyboardInterrupt
        seen.append(out)
        real(packed, out)

    monkeypatch.setattr(beds_mod, "_unxz", cut)
    dst = tmp_path / "dst"
    with pytest.raises(KeyboardInterrupt):
        unpack_beds(mirror, dst)
    assert not bed_made(dst / "b1")
    monkeypatch.setattr(beds_mod, "_unxz", real)
    assert unpack_beds(mirror, dst) == (["b1"], {}) and bed_made(dst / "b1")


def test_a_bed_being_poured_is_not_packed_until_its_lock_is_free(tmp_path):
    from calib.beds import _locked

    src, mirror = _made_bed(tmp_path / "src" / "b1", "b1"), tmp_path / "mirror"
    with _locked(tmp_path / "src" / ".b1.lock"):  # as prepare_bed holds it while it pours
        assert pack_beds(src.parent, mirror) == []
    assert pack_beds(src.parent, mirror) == ["b1"]
