"""The beds of the bin tests: pour and settle once (``bed.restart`` with ``bed.json``),
keyed by the fill deck's digest, and reused by every pass whose bed inputs are equal.
Two runs that need the same bed wait on a file lock instead of both pouring it."""

from __future__ import annotations

import fcntl
import json
import lzma
import os
import shutil
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from calib import measures, surface
from calib.config import Case, largest_radius_m
from calib.contact_law import contact_setup
from calib.decks import BED_RESTART, Deck, annotate_time_step, deck_timeout_s, fill_deck
from calib.errors import is_machine_fault
from calib.parsers import read_dump
from calib.runner import Outcome, Status, run_deck

Progress = Callable[[str, int, int], None]  # (stage, step, total_steps)
BED_RECORD = "bed.json"  # a made bed's surface, packing and LIGGGHTS outcome, in its folder
BED_DUMP = "post/final.dump"  # the settled bed's particles: a plough's furrow is measured against it
# what a pass reads of a made bed besides its record, packed as <file>.xz for a mirror
# (calib run --mirror-beds): about a quarter of the size (43 MB -> 10 MB for 43.5k spheres).
# The restart last: with the record it is what makes a bed count as made (bed_made), so an
# unpack cut short between the two files leaves no bed that reads as whole.
BED_FILES = (BED_DUMP, BED_RESTART)
PACKED = ".xz"


def bed_wall_s(beds_dir: Path, bed_id: str, earlier: bool = True) -> float | None:
    """LIGGGHTS wall time (s) that pouring and settling bed ``bed_id`` took, read from its
    record under ``beds_dir``: every pour of it, where it was poured again (its restart
    gone on a new machine), or with ``earlier`` False the last pour alone (what one more
    such bed costs); None where the record is absent (a store copied without it)."""
    info = _record(Path(beds_dir) / bed_id)
    if not info:
        return None
    return float(info["outcome"]["wall_s"]) + (sum(info.get("earlier_pours_wall_s", [])) if earlier else 0.0)


def bed_made(bdir: Path) -> bool:
    """Whether the bed in folder ``bdir`` is made and can be read: its record and its
    restart file, both (a record alone is what a copied store brings)."""
    return all((Path(bdir) / f).is_file() for f in (BED_RECORD, BED_RESTART))


def _record(bdir: Path) -> dict | None:
    path = bdir / BED_RECORD
    return json.loads(path.read_text()) if path.is_file() else None


def copy_bed_records(src: Path, dst: Path, overwrite: bool = True) -> None:
    """Each bed's record (``src/<id>/bed.json``: its surface, packing and wall time) into
    ``dst``, without its restart file and dumps; ``overwrite=False`` keeps the records
    ``dst`` has."""
    for rec in sorted(Path(src).glob(f"*/{BED_RECORD}")):
        out = Path(dst) / rec.parent.name / rec.name
        if not overwrite and out.exists():
            continue
        out.parent.mkdir(parents=True, exist_ok=True)
        with _atomic(out) as tmp:
            shutil.copyfile(rec, tmp)


def bed_packed(bdir: Path) -> bool:
    """Whether folder ``bdir`` holds a bed packed by :func:`pack_beds` with its record:
    a campaign resumed from that mirror unpacks it instead of pouring it."""
    return all((Path(bdir) / f).is_file() for f in (BED_RECORD, *map(_packed, BED_FILES)))


def _packed(name: str) -> str:
    return f"{Path(name).name}{PACKED}"


def pack_beds(src: Path, dst: Path, ids: set[str] | None = None) -> list[str]:
    """Each made bed under ``src`` (of ``ids`` only, when given) whose files ``dst``
    lacks: its restart and final dump, xz-compressed, into ``dst/<id>/`` beside its
    record, so that a campaign resumed from ``dst`` on another machine need not pour it
    again. Returns the ids packed now (a bed packed once is never packed again: its id
    is its fill deck's digest). A bed a run is pouring (its lock held) waits for a later
    call."""
    packed = []
    for bdir in sorted(Path(src).glob("*/")):
        if ids is not None and bdir.name not in ids:
            continue
        out = Path(dst) / bdir.name
        whole = bed_made(bdir) and all((bdir / f).is_file() for f in BED_FILES)
        if not whole or all((out / _packed(f)).is_file() for f in BED_FILES):
            continue
        with _locked(Path(src) / f".{bdir.name}.lock", wait=False) as free:
            if not free:
                continue
            out.mkdir(parents=True, exist_ok=True)
            for f in BED_FILES:
                _xz(bdir / f, out / _packed(f))
        packed.append(bdir.name)
    return packed


def unpack_beds(src: Path, dst: Path) -> tuple[list[str], dict[str, str]]:
    """The beds :func:`pack_beds` left under ``src`` into campaign beds folder ``dst``,
    each that ``dst`` has not made (:func:`bed_made`), with its record if ``dst`` lacks
    it. Returns the ids unpacked, and those that failed with why: that bed is poured
    again as it would be without a pack. A pack that does not decompress (cut short,
    corrupt) is removed from ``src``, so that the bed is packed anew once poured."""
    done, failed = [], {}
    for rec in sorted(Path(src).glob(f"*/{BED_RECORD}")):
        packs = rec.parent
        bid, bdir = packs.name, Path(dst) / packs.name
        if bed_made(bdir) or not bed_packed(packs):
            continue
        with _locked(Path(dst) / f".{bid}.lock"):  # never beside a pour of the same bed
            ok = False
            try:
                bdir.mkdir(parents=True, exist_ok=True)
                if not (bdir / BED_RECORD).is_file():
                    shutil.copyfile(rec, bdir / BED_RECORD)
                for f in BED_FILES:
                    (bdir / f).parent.mkdir(parents=True, exist_ok=True)
                    _unxz(packs / _packed(f), bdir / f)
                ok = True
            except (lzma.LZMAError, EOFError) as exc:
                failed[bid] = f"its pack does not decompress ({exc}): removed"
                for f in BED_FILES:
                    (packs / _packed(f)).unlink(missing_ok=True)
            except OSError as exc:
                failed[bid] = str(exc)
            finally:
                if not ok:  # a Ctrl-C too: no half of a bed is left behind
                    for f in BED_FILES:
                        (bdir / f).unlink(missing_ok=True)
        if ok:
            done.append(bid)
    return done, failed


def _xz(src: Path, dst: Path) -> None:
    with _atomic(dst) as tmp, src.open("rb") as raw, lzma.open(tmp, "wb", preset=6) as out:
        shutil.copyfileobj(raw, out, 1 << 20)


def _unxz(src: Path, dst: Path) -> None:
    with _atomic(dst) as tmp, lzma.open(src, "rb") as packed, tmp.open("wb") as out:
        shutil.copyfileobj(packed, out, 1 << 20)


@contextmanager
def _atomic(path: Path) -> Iterator[Path]:
    """A file beside ``path`` to write, renamed over it once whole: a copy cut short (a
    full disk, a kill) never stands as a bed."""
    tmp = path.with_name(f".{path.name}.part")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


@contextmanager
def _locked(path: Path, wait: bool = True) -> Iterator[bool]:
    """Hold the lock file ``path``: two runs that need the same bed must not both pour
    it. ``wait=False``: yield False at once instead of waiting where it is held."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


@dataclass
class Bed:
    dir: Path
    id: str
    surface_m: float
    outcome: Outcome
    reused: bool
    bulk_density_kg_m3: float = float("nan")  # of the settled bed, before any pass


def read_bed(bdir: Path) -> Bed | None:
    """The bed made in folder ``bdir``, from its record; None where it has none (not made,
    or a folder copied without it). The record alone: :func:`prepare_bed` also wants
    the restart file beside it."""
    info = _record(Path(bdir))
    if info is None:
        return None
    return Bed(
        Path(bdir),
        Path(bdir).name,
        info["surface_m"],
        Outcome.from_json(info["outcome"]),
        True,
        info.get("bulk_density_kg_m3", float("nan")),
    )


def bed_deck(case: Case) -> tuple[str, Deck]:
    """The bed of ``case``: its id (its folder under beds/, the fill deck's digest) and
    its fill deck."""
    deck = annotate_time_step(fill_deck(case), case)
    return deck.digest()[:16], deck


def prepare_bed(case: Case, beds_dir: Path, np_ranks: int = 1, progress: Progress | None = None) -> Bed:
    """Pour and settle the bed of ``case`` once; later calls reuse it."""
    bid, deck = bed_deck(case)
    bdir = Path(beds_dir) / bid
    done = bdir / BED_RECORD
    with _locked(Path(beds_dir) / f".{bid}.lock"):
        made = read_bed(bdir)
        if made is not None and bed_made(bdir):
            return made
        # a record without its restart (a store copied to a new machine with its beds'
        # records, for their wall time): the bed is poured again, the record gone first,
        # so a pour killed after its restart is written never stands as made
        earlier = _earlier_pours_s(bdir)
        done.unlink(missing_ok=True)
        # serial fill: insert/pack under MPI may insert fewer particles (docs/architecture.md, facts)
        cb = (lambda s, n: progress("bed", s, n)) if progress else None
        out = run_deck(
            deck, bdir, np=1, timeout_s=deck_timeout_s(deck, case["run"]["timeout_s"]), progress=cb
        )
        surface, packing = float("nan"), float("nan")
        if out.ok:
            try:
                atoms = read_dump(bdir / BED_DUMP).atoms
                surface = bed_surface_m(atoms, case)
                packing = bed_packing(atoms, case, surface)
            except Exception as exc:  # a bed we cannot measure is a failed bed
                if is_machine_fault(exc):
                    raise  # a full disk: the run errors, and the bed is poured on resume
                out = Outcome(Status.INCOMPLETE, f"bed dump unreadable: {exc}", run_dir=str(bdir))
        if out.ok:
            info = {
                "surface_m": surface,
                "packing_fraction": packing,
                "bulk_density_kg_m3": packing * case["particles"]["density_kg_m3"],
                "outcome": out.to_json(),
                "bed_id": bid,
                "earlier_pours_wall_s": earlier,  # the time a flow spent on this bed before
            }
            with _atomic(done) as tmp:  # a kill mid-write leaves no half record
                tmp.write_text(json.dumps(info, indent=1))
        return Bed(bdir, bid, surface, out, False, packing * case["particles"]["density_kg_m3"])


def _earlier_pours_s(bdir: Path) -> list[float]:
    """The LIGGGHTS wall times (s) of a bed's pours so far, from the record a re-pour
    replaces (its own earlier pours first); [] without one."""
    info = _record(bdir)
    return [*info.get("earlier_pours_wall_s", []), float(info["outcome"]["wall_s"])] if info else []


def bed_packing(atoms: pd.DataFrame, case: Case, surface_m: float) -> float:
    """Solid fraction of the settled bed: a box two particle diameters clear of the walls,
    the floor and the surface (bulk density = fraction x particle density)."""
    b = case["bin"]
    d = 2 * largest_radius_m(case["particles"])
    return measures.packing_fraction(
        atoms,
        (2 * d, b["length_m"] - 2 * d),
        (-b["width_m"] / 2 + 2 * d, b["width_m"] / 2 - 2 * d),
        (2 * d, surface_m - 2 * d),
    )


def bed_surface_m(atoms: pd.DataFrame, case: Case) -> float:
    """Mean height (m) of the settled surface, away from the walls by two diameters."""
    b = case["bin"]
    d = 2 * case["particles"]["radius_m"]
    x = (2 * d, b["length_m"] - 2 * d)
    y = (-b["width_m"] / 2 + 2 * d, b["width_m"] / 2 - 2 * d)
    return surface.mean_surface_m(atoms, x, y)


def compatible_bed_case(case: Case, bed_case: Case) -> Case:
    """A restart only fits a deck with the same contact-model switches (rolling
    resistance adds contact history: 'restarted fix has incompatible data size'). If the
    run switches a model the bed does not have (or the reverse), the bed is made with
    the run's switches, so one bed still serves every run with the same switches."""
    if contact_setup(case).model == contact_setup(bed_case).model:
        return bed_case
    values = {}
    for pair in ("sand_sand", "sand_tool", "sand_wall"):
        for key in ("rolling_friction",):  # cohesion adds no contact history: beds are shared
            mine, bed = case[pair][key], bed_case[pair][key]
            if (mine == "off") != (bed == "off"):
                values[f"{pair}.{key}"] = mine
    return bed_case.with_values(values)
