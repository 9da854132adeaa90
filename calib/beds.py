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

import numpy as np
import pandas as pd

from calib import measures, surface
from calib.config import Case, largest_radius_m
from calib.contact_law import contact_setup
from calib.decks import BED_RESTART, Deck, annotate_time_step, deck_timeout_s, fill_deck
from calib.parsers import read_dump
from calib.runner import Outcome, Status, run_deck

Progress = Callable[[str, int, int], None]  # (stage, step, total_steps)
BED_RECORD = "bed.json"  # a made bed's surface, packing and LIGGGHTS outcome, in its folder
BED_DUMP = "post/final.dump"  # the settled bed's particles: a plough's furrow is measured against it
# what a pass reads of a made bed besides its record, packed as <file>.xz for a mirror
# (calib run --mirror-beds): about a quarter of the size (43 MB -> 10 MB for 43.5k spheres)
BED_FILES = (BED_RESTART, BED_DUMP)
PACKED = ".xz"


def bed_wall_s(beds_dir: Path, bed_id: str) -> float | None:
    """LIGGGHTS wall time (s) that pouring and settling bed ``bed_id`` took, read from its
    record under ``beds_dir``; None where the record is absent (a store copied without it)."""
    info = _record(Path(beds_dir) / bed_id)
    return float(info["outcome"]["wall_s"]) if info else None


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
        shutil.copyfile(rec, out)


def bed_packed(bdir: Path) -> bool:
    """Whether folder ``bdir`` holds a bed packed by :func:`pack_beds` with its record:
    a campaign resumed from that mirror unpacks it instead of pouring it."""
    names = [f"{Path(f).name}{PACKED}" for f in BED_FILES]
    return all((Path(bdir) / f).is_file() for f in (BED_RECORD, *names))


def pack_beds(src: Path, dst: Path) -> list[str]:
    """Each made bed under ``src`` whose files ``dst`` lacks: its restart and final dump,
    xz-compressed, into ``dst/<id>/`` beside its record, so that a campaign resumed from
    ``dst`` on another machine need not pour it again. Returns the ids packed now (a bed
    packed once is never packed again: its id is its fill deck's digest)."""
    packed = []
    for bdir in sorted(p for p in Path(src).glob("*/") if bed_made(p)):
        out = Path(dst) / bdir.name
        if all((out / f"{Path(f).name}{PACKED}").is_file() for f in BED_FILES):
            continue
        out.mkdir(parents=True, exist_ok=True)
        for f in BED_FILES:
            _xz(bdir / f, out / f"{Path(f).name}{PACKED}")
        packed.append(bdir.name)
    return packed


def unpack_beds(src: Path, dst: Path) -> list[str]:
    """The beds :func:`pack_beds` left under ``src`` into campaign beds folder ``dst``,
    each where ``dst`` has its record but not the bed (:func:`bed_made`). Returns the ids
    unpacked; a pack that does not read (cut short, corrupt) is skipped, and that bed is
    poured again as it would be without it."""
    done = []
    for rec in sorted(Path(src).glob(f"*/{BED_RECORD}")):
        bid, packs = rec.parent.name, rec.parent
        bdir = Path(dst) / bid
        names = [packs / f"{Path(f).name}{PACKED}" for f in BED_FILES]
        if bed_made(bdir) or not bed_packed(packs):
            continue
        try:
            for f, n in zip(BED_FILES, names, strict=True):
                (bdir / f).parent.mkdir(parents=True, exist_ok=True)
                _unxz(n, bdir / f)
        except (OSError, lzma.LZMAError, EOFError):
            for f in BED_FILES:
                (bdir / f).unlink(missing_ok=True)
            continue
        if not (bdir / BED_RECORD).is_file():
            shutil.copyfile(rec, bdir / BED_RECORD)
        done.append(bid)
    return done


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
def _locked(path: Path) -> Iterator[None]:
    # two runs that need the same bed must not both pour it
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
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
        # records, for their wall time): the bed is poured again
        # serial fill: insert/pack under MPI may insert fewer particles (docs/architecture.md, facts)
        cb = (lambda s, n: progress("bed", s, n)) if progress else None
        out = run_deck(
            deck, bdir, np=1, timeout_s=deck_timeout_s(deck, case["run"]["timeout_s"]), progress=cb
        )
        surface, packing = float("nan"), float("nan")
        if out.ok:
            try:
                atoms = read_dump(bdir / "post" / "final.dump").atoms
                surface = bed_surface_m(atoms, case)
                packing = bed_packing(atoms, case, surface)
            except Exception as exc:  # a bed we cannot measure is a failed bed
                out = Outcome(Status.INCOMPLETE, f"bed dump unreadable: {exc}", run_dir=str(bdir))
        if out.ok:
            info = {
                "surface_m": surface,
                "packing_fraction": packing,
                "bulk_density_kg_m3": packing * case["particles"]["density_kg_m3"],
                "outcome": out.to_json(),
                "bed_id": bid,
            }
            done.write_text(json.dumps(info, indent=1))
        return Bed(bdir, bid, surface, out, False, packing * case["particles"]["density_kg_m3"])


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
    _, z = surface.furrow_profile(atoms, x, y)
    return float(np.nanmean(z))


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
