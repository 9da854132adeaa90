"""Parsers for LIGGGHTS 3.8.0 output files.

Every function is a pure function of one file. A file is given as a path (``str`` or
:class:`~pathlib.Path`); :func:`read_log`, :func:`read_fix_print`,
:func:`read_ave_time` and :func:`read_dumps` also take the file's contents through the
``text=`` keyword (used by the tests, and for stdout captured in memory).

Formats (see the LIGGGHTS lab notes, "Output formats"):

* screen / log: an input echo, then per ``run`` a thermo header (``Step Time Atoms
  KinEng cyl[1] ...``), numeric rows interleaved with INFO / WARNING / insertion lines,
  and ``Loop time of T on P procs for N steps with A atoms``.
* ``fix print ... file F title "# t_s x_m Fx_N ..."``: one ``#`` title, numeric rows.
* ``fix ave/time ... file F``: two ``#`` lines (the second names the columns), rows.
* ``dump custom``: ``ITEM:`` blocks, one per snapshot, atom rows not sorted by id.

A run killed mid-write leaves a partial last row: it is dropped, never fatal. Units are
whatever the deck used (SI in calib's decks); the parsers do not convert anything.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from calib.errors import ParseError

__all__ = [
    "Log",
    "Snapshot",
    "ThermoRun",
    "read_ave_time",
    "read_dump",
    "read_dumps",
    "read_fix_print",
    "read_log",
    "require_columns",
]

_LOOP_RE = re.compile(
    r"Loop time of\s+(\S+)\s+on\s+(\d+)\s+procs?(?:\s*\([^)]*\))?\s+for\s+(\d+)\s+steps"
    r"\s+with\s+(\d+)\s+atoms"
)
_MARKER_RE = re.compile(r"^CALIB_([A-Za-z0-9_]+)(?:\s+(.*))?$")
# Columns that are integers by nature; parsed as float, then cast back when exact.
_INT_COLUMNS = frozenset({"Step", "Atoms", "TimeStep", "id", "type", "mol", "proc"})
_NUMERIC_START = frozenset("0123456789+-.")


@dataclass
class ThermoRun:
    """The thermo output of one ``run`` command.

    ``columns`` are the header names as printed (``Step``, ``Time``, ``cyl[1]``...);
    ``data`` holds the complete numeric rows only, shape (n_rows, len(columns)).
    ``loop_time_s`` (wall seconds), ``nprocs``, ``nsteps`` and ``natoms`` come from the
    ``Loop time of ...`` line and are None when the run never finished.
    """

    columns: list[str]
    data: pd.DataFrame
    loop_time_s: float | None = None
    nprocs: int | None = None
    nsteps: int | None = None
    natoms: int | None = None

    @property
    def finished(self) -> bool:
        """True when the run printed its ``Loop time`` line."""
        return self.loop_time_s is not None


@dataclass
class Log:
    """A parsed LIGGGHTS screen / log file.

    ``warnings`` and ``errors`` are whole stripped lines (``ERROR on proc 0: ...``
    included). ``markers`` maps NAME -> value (string, possibly empty) for lines
    ``CALIB_<NAME> value`` printed by the decks' ``print`` command, e.g.
    ``CALIB_BED_ZMAX 0.158`` gives ``markers["BED_ZMAX"] == "0.158"``; a repeated name
    keeps its last value.
    """

    runs: list[ThermoRun] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    markers: dict[str, str] = field(default_factory=dict)
    file: str | None = None

    @property
    def total_loop_time_s(self) -> float:
        """Sum of the loop times of all finished runs, wall seconds."""
        return float(sum(r.loop_time_s for r in self.runs if r.loop_time_s is not None))


@dataclass
class Snapshot:
    """One ``dump custom`` snapshot.

    ``box`` has shape (3, 2): rows x, y, z; columns lo, hi (m). ``atoms`` has the
    columns of the ``ITEM: ATOMS`` header, one row per atom, sorted by ``id`` when
    present; ``id``/``type`` are int64, everything else float64.
    """

    timestep: int
    natoms: int
    box: np.ndarray
    atoms: pd.DataFrame


# --------------------------------------------------------------------------- helpers


def _load_text(path: str | Path | None, text: str | None) -> tuple[str, str | None]:
    """Return (contents, file name for messages); a missing file is a ParseError."""
    if text is not None:
        return text, str(path) if path is not None else None
    if path is None:
        raise ParseError("no file given (pass a path or text=)")
    p = Path(path)
    try:
        # errors="replace": a log cut mid-byte must still parse.
        return p.read_text(encoding="utf-8", errors="replace"), str(p)
    except FileNotFoundError:
        raise ParseError("file not found", file=p) from None
    except OSError as exc:
        raise ParseError(f"cannot read file: {exc}", file=p) from None


def _parse_rows(rows: list[str], ncols: int) -> tuple[np.ndarray, np.ndarray]:
    """Parse whitespace rows into floats.

    Returns ``(values, ok)``: values has shape (n_ok, ncols); ok is a bool mask of shape
    (len(rows),) telling which rows had exactly ncols numeric fields.
    """
    if not rows:
        return np.empty((0, ncols)), np.zeros(0, dtype=bool)
    try:
        # Fast path: numpy's C parser takes the whole block at once.
        arr = np.loadtxt(rows, dtype=float, ndmin=2, comments=None)
        if arr.shape[1] == ncols:
            return arr, np.ones(len(rows), dtype=bool)
    except ValueError:
        pass
    # Slow path (some bad rows): filter by field count, then by convertibility.
    split = [r.split() for r in rows]
    ok = np.fromiter((len(t) == ncols for t in split), dtype=bool, count=len(split))
    good = [t for t, k in zip(split, ok, strict=True) if k]
    try:
        arr = np.array(good, dtype=float).reshape(len(good), ncols)
        return arr, ok
    except ValueError:
        pass
    vals = []
    for i, toks in enumerate(split):
        if not ok[i]:
            continue
        try:
            vals.append([float(t) for t in toks])
        except ValueError:
            ok[i] = False
    return np.array(vals, dtype=float).reshape(len(vals), ncols), ok


def _frame(values: np.ndarray, columns: list[str]) -> pd.DataFrame:
    """DataFrame from a float block, casting integer-by-nature columns to int64."""
    df = pd.DataFrame(values, columns=columns)
    for j, name in enumerate(columns):
        if name in _INT_COLUMNS:
            col = values[:, j]
            if np.all(np.isfinite(col)) and np.all(col == np.round(col)):
                df[name] = col.astype(np.int64)
    return df


# ------------------------------------------------------------------------------- log


def _finish_run(columns: list[str], rows: list[str]) -> ThermoRun:
    values, _ = _parse_rows(rows, len(columns))
    return ThermoRun(columns=columns, data=_frame(values, columns))


def read_log(path: str | Path | None = None, *, text: str | None = None) -> Log:
    """Parse LIGGGHTS screen output or a ``-log`` file.

    Thermo rows are the lines of a run that have exactly as many numeric fields as its
    header; interleaved lines (INFO, WARNING, insertion progress) and partial rows of a
    truncated log are skipped. Never raises on content, only on a missing file.
    One linear pass, then one block parse per run: fine for logs of 10^5+ lines.
    """
    content, name = _load_text(path, text)
    log = Log(file=name)
    columns: list[str] | None = None  # header of the run being read, if any
    rows: list[str] = []
    expect_header = False  # the header follows "Memory usage per processor"

    for line in content.splitlines():
        s = line.strip()
        if not s:
            continue
        if columns is not None and s[0] in _NUMERIC_START:
            rows.append(s)  # checked in bulk at the end of the run
            continue
        if "ERROR" in s:
            log.errors.append(s)
            continue
        if s.startswith("WARNING"):
            log.warnings.append(s)
            continue
        if s.startswith("CALIB_"):
            m = _MARKER_RE.match(s)
            if m:
                log.markers[m.group(1)] = (m.group(2) or "").strip()
            continue
        if s.startswith("Loop time of"):
            m = _LOOP_RE.search(s)
            if columns is not None:
                run = _finish_run(columns, rows)
                columns, rows = None, []
            else:  # a loop line without a header: keep the timing anyway
                run = ThermoRun(columns=[], data=pd.DataFrame())
            if m:
                run.loop_time_s = float(m.group(1))
                run.nprocs, run.nsteps, run.natoms = (int(m.group(k)) for k in (2, 3, 4))
            log.runs.append(run)
            continue
        if s.startswith("Memory usage per processor"):
            expect_header = True
            continue
        if s.startswith("INFO"):
            continue
        toks = s.split()
        if toks[0] == "Step" or (expect_header and s[0] not in _NUMERIC_START):
            if columns is not None:  # previous run never finished
                log.runs.append(_finish_run(columns, rows))
            columns, rows = toks, []
            expect_header = False
    if columns is not None:  # truncated log: the last run has no Loop time
        log.runs.append(_finish_run(columns, rows))
    return log


# ------------------------------------------------------------------ fix print / ave


def _read_hash_table(content: str, name: str | None, what: str) -> pd.DataFrame:
    """Parse '#'-titled whitespace tables; columns come from the last '#' line.

    The last non-blank line may be partial (run killed) and is dropped; any other bad
    row is a ParseError with its line number, since it means a wrong or corrupt file.
    """
    title: list[str] | None = None
    rows: list[str] = []
    lineno: list[int] = []
    for i, line in enumerate(content.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            if rows:
                continue  # a repeated title after data: keep the first set of names
            title = s.lstrip("#").split()
            continue
        rows.append(s)
        lineno.append(i)
    if title is None:
        raise ParseError(f"{what}: no '#' title line naming the columns", file=name)
    if not title:
        raise ParseError(f"{what}: the '#' title line is empty", file=name)
    values, ok = _parse_rows(rows, len(title))
    bad = np.flatnonzero(~ok)
    if len(bad) > 1 or (len(bad) == 1 and bad[0] != len(rows) - 1):
        k = int(bad[0])
        nf = len(rows[k].split())
        raise ParseError(
            f"{what}: line {lineno[k]} has {nf} fields, expected {len(title)} numeric "
            f"fields named by the title {title}",
            file=name,
        )
    return _frame(values, title)


def read_fix_print(path: str | Path | None = None, *, text: str | None = None) -> pd.DataFrame:
    """Read a ``fix print ... file F title "# t_s x_m Fx_N Fy_N Fz_N"`` file.

    Returns a DataFrame of shape (n_rows, n_title_names), float64, columns named by the
    title. A title-only file gives an empty DataFrame with those columns; a truncated
    last row is dropped. Missing file -> ParseError naming it.
    """
    content, name = _load_text(path, text)
    return _read_hash_table(content, name, "fix print")


def read_ave_time(path: str | Path | None = None, *, text: str | None = None) -> pd.DataFrame:
    """Read a scalar-mode ``fix ave/time`` file.

    Lines ``# Time-averaged data for fix av`` and ``# TimeStep f_tine[1] ...`` then rows
    ``TimeStep v1 v2 ...``. Columns as named in the second ``#`` line (``TimeStep`` is
    int64). Vector-mode files (``# Row ...`` blocks) are not supported: ParseError.
    """
    content, name = _load_text(path, text)
    head = [ln for ln in content.splitlines()[:4] if ln.startswith("#")]
    if len(head) >= 3 and "Number-of-rows" in head[1]:
        raise ParseError("fix ave/time in vector mode is not supported", file=name)
    return _read_hash_table(content, name, "fix ave/time")


# ------------------------------------------------------------------------------ dump


def _parse_snapshot(block: list[str], name: str | None, start: int) -> Snapshot:
    """Parse one snapshot; ``block`` starts with the line after ``ITEM: TIMESTEP``."""
    where = f"snapshot at line {start}"
    try:
        timestep = int(block[0].split()[0])
        if not block[1].startswith("ITEM: NUMBER OF ATOMS"):
            raise ValueError("expected ITEM: NUMBER OF ATOMS")
        natoms = int(block[2].split()[0])
        if not block[3].startswith("ITEM: BOX BOUNDS"):
            raise ValueError("expected ITEM: BOX BOUNDS")
        # Triclinic boxes add a tilt factor per line: keep lo, hi only.
        box = np.array([[float(v) for v in block[k].split()[:2]] for k in (4, 5, 6)])
        if box.shape != (3, 2):
            raise ValueError("box bounds need lo and hi on three lines")
        if not block[7].startswith("ITEM: ATOMS"):
            raise ValueError("expected ITEM: ATOMS")
    except (IndexError, ValueError) as exc:
        raise ParseError(f"{where}: bad dump header ({exc})", file=name) from None
    columns = block[7].split()[2:]
    if not columns:
        raise ParseError(f"{where}: ITEM: ATOMS names no columns", file=name)
    rows = [s for s in (ln.strip() for ln in block[8 : 8 + natoms]) if s]
    values, _ = _parse_rows(rows, len(columns))
    if len(values) < natoms:
        raise ParseError(f"{where}: truncated: {len(values)} of {natoms} atoms", file=name)
    atoms = _frame(values, columns)
    if "id" in atoms.columns:
        atoms = atoms.sort_values("id", kind="stable").reset_index(drop=True)
    return Snapshot(timestep=timestep, natoms=natoms, box=box, atoms=atoms)


def read_dumps(path: str | Path | None = None, *, text: str | None = None) -> list[Snapshot]:
    """Read every snapshot of a ``dump custom`` file, in file order.

    A snapshot with fewer complete atom rows than ``NUMBER OF ATOMS`` raises
    ``ParseError('... truncated: N of M atoms')``; zero atoms is valid (empty frame).
    """
    content, name = _load_text(path, text)
    lines = content.splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ParseError("not a dump file: no 'ITEM: TIMESTEP' line", file=name)
    ends = starts[1:] + [len(lines)]
    return [_parse_snapshot(lines[a + 1 : b], name, a + 1) for a, b in zip(starts, ends, strict=True)]


def read_dump(path: str | Path | None = None, *, text: str | None = None) -> Snapshot:
    """Read a ``dump custom`` file; with several snapshots, return the last one."""
    return read_dumps(path, text=text)[-1]


def require_columns(df: pd.DataFrame, cols: tuple[str, ...], what: str) -> None:
    """ValueError naming ``what`` and the columns of ``cols`` that ``df`` lacks."""
    if missing := [c for c in cols if c not in df.columns]:
        raise ValueError(f"{what}: missing column(s) {missing}; has {list(df.columns)}")
