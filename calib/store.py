"""The campaign store: one SQLite file that holds every run of a campaign.

A run's identity (``key``, :func:`calib.identity.run_key`) is the hash of its inputs. A
finished key is never run again; a campaign killed at any moment resumes from what is here.
Each result is committed in its own transaction as the run completes (WAL mode), so
SIGKILL loses at most the runs that were still in flight.

Table ``runs``: one row per simulation: key, trial (the optimiser's ask number),
phase (design / search / replicate / verify / validate), condition, replicate,
params (JSON), status (a :class:`RunState`), failure (LIGGGHTS's class of a failed run),
measures (JSON), message (LIGGGHTS's own on failure), timings, run_dir.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import pandas as pd

from calib.errors import CalibError
from calib.jsonable import json_default

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    key TEXT UNIQUE NOT NULL,
    trial INTEGER,
    phase TEXT,
    condition TEXT,
    replicate INTEGER,
    params TEXT,
    status TEXT NOT NULL,
    failure TEXT,
    measures TEXT,
    message TEXT,
    created REAL,
    started REAL,
    finished REAL,
    wall_s REAL,
    loop_s REAL,
    run_dir TEXT,
    worker TEXT
);
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT);
"""


class RunState(str, Enum):
    """The one spelling of a run's state, in the store and everywhere that reads it.

    ``failed`` runs carry LIGGGHTS's class in ``failure`` (a :class:`calib.runner.Status`
    value, or ``measure_failed``): they are results, never rerun. ``errored`` (a Python or
    system error: LIGGGHTS missing, a full disk, LIGGGHTS killed by a signal from outside)
    and ``lost`` (the worker died) are not
    results: a resumed campaign runs them again, as it does ``pending`` and ``running``
    rows left by a killed campaign."""

    PENDING = "pending"  # claimed, waiting for a slot
    RUNNING = "running"  # its process has started
    COMPLETED = "completed"
    FAILED = "failed"
    ERRORED = "errored"
    LOST = "lost"
    # claimed by an earlier invocation for a search or verification trial that a resumed
    # replay ran elsewhere (Store.supersede): not a result, not left to run, claimable again
    SUPERSEDED = "superseded"


FINISHED = (RunState.COMPLETED.value, RunState.FAILED.value)  # results: never run again


class CampaignState(str, Enum):
    """The one spelling of a campaign's state (the store's ``state`` meta). A store
    without one was never run by ``calib run`` (or predates the state)."""

    RUNNING = "running"  # calib run is working on it, or was killed while it did
    STOPPED = "stopped"  # ended by ``calib stop``: unfinished, resumes from the store
    FINISHED = "finished"  # the campaign ran to its end (declared or not)


STORE_FILE = "campaign.sqlite"  # a campaign folder's store


def check_store_file(path: Path) -> None:
    """A file at ``path`` that is not calib's store (not SQLite, or another program's
    tables) is refused before anything reads it or adds calib's tables to it; so is an
    empty file (a copy cut short), which would read as a store without a campaign.
    Raises CalibError naming ``path``; a folder (or another non-file) there too."""
    if path.exists() and not path.is_file():
        raise CalibError(
            f"{path}: a folder (or another thing than a file) where a campaign's store "
            f"({path.name}) belongs; move it away, or give another --out"
        )
    if not path.is_file():
        return
    if path.stat().st_size == 0:
        raise CalibError(
            f"{path}: an empty file, not a calib store (a copy cut short?); give the campaign's "
            "folder, or move that file away"
        )
    with path.open("rb") as f:
        head = f.read(16)
    if head != b"SQLite format 3\x00":
        raise CalibError(f"{path}: not a calib store (not an SQLite file); give the campaign's folder")
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=60)
    try:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    except sqlite3.DatabaseError as exc:
        raise CalibError(f"{path}: not a readable calib store ({exc})") from None
    finally:
        conn.close()
    if tables and not {"runs", "meta"} <= tables:
        raise CalibError(
            f"{path}: an SQLite file without calib's tables (it has: {', '.join(sorted(tables))}); "
            "give the campaign's folder, or move that file away"
        )


def copy_store(src: Path, dst: Path) -> None:
    """A consistent copy of a live SQLite store (its WAL included), as one self-contained
    file: what is published under results/, or a scratch copy to replay. A ``src`` that
    is not calib's store is refused by its own name (:func:`check_store_file`)."""
    check_store_file(Path(src))
    dst.parent.mkdir(parents=True, exist_ok=True)
    # written beside dst and moved over it: a kill or a `git add` mid-copy never sees a
    # missing or half-written store
    tmp = dst.with_name(f".{dst.name}.part")
    tmp.unlink(missing_ok=True)
    with sqlite3.connect(src) as a, sqlite3.connect(tmp) as b:
        a.backup(b)
    with sqlite3.connect(tmp) as b:
        b.execute("PRAGMA journal_mode=DELETE")  # one self-contained file in git
    # a WAL left beside the old copy (a writable open of the mirror) would be read over
    # the new file: its pages belong to the old one
    for side in ("-wal", "-shm"):
        dst.with_name(dst.name + side).unlink(missing_ok=True)
    os.replace(tmp, dst)


@dataclass
class RunRecord:
    key: str
    trial: int | None
    phase: str
    condition: str
    replicate: int
    params: dict[str, Any]
    status: str
    measures: dict[str, Any]
    message: str
    wall_s: float | None
    run_dir: str
    failure: str = ""
    started: float | None = None  # Unix time its process started (None: not yet)
    worker: str = ""  # 'host:pid' of the process that ran it

    @property
    def ok(self) -> bool:
        return self.status == RunState.COMPLETED and "error" not in self.measures


class Store:
    """Open (or create) ``path``; safe to use from several threads (one connection each).

    ``readonly``: open an existing store without writing to it (no schema update, and the
    file's journal mode is left as it is, so a store committed to git stays unchanged)."""

    def __init__(self, path: str | Path, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        check_store_file(self.path)
        if readonly:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self._conn() as c:
            c.executescript(SCHEMA)
            _migrate(c)

    @contextmanager
    def _conn(self) -> Iterator[sqlite3.Connection]:
        if self.readonly:
            conn = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True, timeout=60, isolation_level=None)
        else:
            conn = sqlite3.connect(self.path, timeout=60, isolation_level=None)
        try:
            if not self.readonly:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.execute("PRAGMA synchronous=FULL")  # a committed run survives a power cut
            yield conn
        finally:
            conn.close()

    # -------------------------------------------------------------- writing

    def claim(
        self,
        key: str,
        *,
        trial: int | None,
        phase: str,
        condition: str,
        replicate: int,
        params: dict[str, Any],
        run_dir: str,
    ) -> bool:
        """Mark ``key`` pending (waiting for a slot). False if it has a result (skip it).

        A row left pending, running, errored or lost is claimed again."""
        now = time.time()
        with self._conn() as c:
            c.execute("BEGIN IMMEDIATE")
            row = c.execute("SELECT status FROM runs WHERE key=?", (key,)).fetchone()
            if row and row[0] in FINISHED:
                c.execute("COMMIT")
                return False
            if row:
                c.execute(
                    "UPDATE runs SET status=?, failure=NULL, started=NULL, worker=NULL WHERE key=?",
                    (RunState.PENDING.value, key),
                )
            else:
                c.execute(
                    "INSERT INTO runs (key, trial, phase, condition, replicate, params, status,"
                    " created, run_dir) VALUES (?,?,?,?,?,?,?,?,?)",
                    (
                        key,
                        trial,
                        phase,
                        condition,
                        replicate,
                        json.dumps(params, default=str),
                        RunState.PENDING.value,
                        now,
                        self._relative(run_dir),
                    ),
                )
            c.execute("COMMIT")
        return True

    def supersede(self, trial: int | None, phase: str | tuple[str, ...], keep: Collection[str] = ()) -> int:
        """Mark superseded the unfinished rows (pending, running, errored, lost) of
        ``trial`` (every trial if None) in ``phase`` whose keys are not in ``keep``: an
        earlier invocation claimed them for this trial, and this one runs the trial at
        another point, or the campaign concluded without them. Returns how many."""
        unfinished = (RunState.PENDING, RunState.RUNNING, RunState.ERRORED, RunState.LOST)
        phases = (phase,) if isinstance(phase, str) else tuple(phase)
        where = f"phase IN ({','.join('?' * len(phases))}) AND status IN ({','.join('?' * len(unfinished))})"
        args: tuple = (*phases, *(u.value for u in unfinished))
        if trial is not None:
            where, args = f"trial=? AND {where}", (trial, *args)
        with self._conn() as c:
            rows = c.execute(f"SELECT key FROM runs WHERE {where}", args).fetchall()
            stale = [k for (k,) in rows if k not in set(keep)]
            c.executemany(
                "UPDATE runs SET status=? WHERE key=?", [(RunState.SUPERSEDED.value, k) for k in stale]
            )
        return len(stale)

    def _relative(self, run_dir: str) -> str:
        """Run folders inside the campaign folder are stored relative to it, so a copied
        or moved campaign keeps its traces."""
        p = Path(run_dir)
        try:
            return str(p.resolve().relative_to(self.path.parent.resolve()))
        except ValueError:
            return str(p)

    def start(self, key: str, worker: str) -> None:
        """The run's process has started."""
        with self._conn() as c:
            c.execute(
                "UPDATE runs SET status=?, started=?, worker=? WHERE key=?",
                (RunState.RUNNING.value, time.time(), worker, key),
            )

    def finish(
        self,
        key: str,
        status: str,
        measures: dict[str, Any],
        message: str,
        wall_s: float,
        loop_s: float,
        failure: str = "",
        worker: str | None = None,
        started: float | None = None,
        run_dir: str | None = None,
    ) -> None:
        """A run's result. ``worker`` and ``started`` (s since the epoch) fill the row
        where :meth:`start` did not (a worker on another host leaves the store alone);
        ``run_dir`` replaces its folder (a result shared from another run's)."""
        RunState(status)  # one spelling: anything else is a bug, not a state
        with self._conn() as c:
            c.execute(
                "UPDATE runs SET status=?, failure=?, measures=?, message=?, finished=?, wall_s=?, loop_s=?,"
                " worker=COALESCE(worker, ?), started=COALESCE(started, ?), run_dir=COALESCE(?, run_dir)"
                " WHERE key=?",
                (
                    status,
                    failure or None,
                    json.dumps(measures, default=json_default),
                    message,
                    time.time(),
                    wall_s,
                    loop_s,
                    worker,
                    started,
                    self._relative(run_dir) if run_dir else None,
                    key,
                ),
            )

    def set_meta(self, name: str, value: Any) -> None:
        with self._conn() as c:
            c.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (name, json.dumps(value, default=str)))

    def set_state(self, state: CampaignState) -> None:
        self.set_meta("state", state.value)

    def state(self) -> CampaignState | None:
        """The campaign's state, None if it was never run."""
        v = self.get_meta("state")
        return CampaignState(v) if v else None

    def get_meta(self, name: str, default: Any = None) -> Any:
        with self._conn() as c:
            row = c.execute("SELECT value FROM meta WHERE name=?", (name,)).fetchone()
        return _json(row[0], self.path, f"meta value {name!r}") if row else default

    # -------------------------------------------------------------- reading

    def get(self, key: str) -> RunRecord | None:
        with self._conn() as c:
            row = c.execute(_SELECT + " WHERE key=?", (key,)).fetchone()
        return _record(row, self.path) if row else None

    def records(self, finished_only: bool = True) -> list[RunRecord]:
        with self._conn() as c:
            rows = c.execute(_SELECT + " ORDER BY id").fetchall()
        recs = [_record(r, self.path) for r in rows]
        return [r for r in recs if r.status in FINISHED] if finished_only else recs

    def table(self) -> pd.DataFrame:
        """All finished runs as one flat table: params and scalar measures as columns."""
        rows = []
        for r in self.records():
            row = {
                "key": r.key,
                "trial": r.trial,
                "phase": r.phase,
                "condition": r.condition,
                "replicate": r.replicate,
                "status": r.status,
                "failure": r.failure,
                "wall_s": r.wall_s,
            }
            row.update({f"param:{k}": v for k, v in r.params.items()})
            row.update({k: v for k, v in r.measures.items() if isinstance(v, (int, float, str))})
            row["message"] = r.message
            rows.append(row)
        return pd.DataFrame(rows)

    def retry_timeouts(self) -> int:
        """Mark every run that failed on its timeout ``errored``, so the next campaign over
        this store runs it again (after run.timeout_s was raised: a timeout is the
        machine's limit, not the model's answer). Returns how many."""
        from calib.runner import Status

        with self._conn() as c:
            n = c.execute(
                "UPDATE runs SET status=? WHERE status=? AND failure=?",
                (RunState.ERRORED.value, RunState.FAILED.value, Status.TIMEOUT.value),
            ).rowcount
        if n:  # runs to do again: the campaign's answer no longer stands as it was
            self.set_meta("concluded", None)
            self.set_meta("answered", None)
        return n

    def count(self) -> int:
        with self._conn() as c:
            return c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]

    def keys(self) -> set[str]:
        """Every run key in the store, whatever its state."""
        with self._conn() as c:
            return {k for (k,) in c.execute("SELECT key FROM runs")}

    def finished_keys(self, but_failures: Collection[str] = ()) -> set[str]:
        """The keys of the runs with a result (completed or failed), but those that failed
        with one of ``but_failures`` (a ``failure`` value such as ``timeout``)."""
        with self._conn() as c:
            q = f"SELECT key, failure FROM runs WHERE status IN ({', '.join('?' * len(FINISHED))})"
            return {k for k, failure in c.execute(q, FINISHED) if failure not in but_failures}

    def finished_count(self) -> int:
        """Runs with a result (completed or failed)."""
        with self._conn() as c:
            q = f"SELECT COUNT(*) FROM runs WHERE status IN ({', '.join('?' * len(FINISHED))})"
            return c.execute(q, FINISHED).fetchone()[0]


# stores written before RunState: their statuses, and what each one is now
_OLD_FAILURES = (
    "liggghts_error",
    "particles_lost",
    "timestep_too_large",
    "timeout",
    "killed",
    "measure_failed",
)


def _migrate(c: sqlite3.Connection) -> None:
    cols = {row[1] for row in c.execute("PRAGMA table_info(runs)")}
    if "failure" in cols:
        return
    c.execute("ALTER TABLE runs ADD COLUMN failure TEXT")
    c.execute("UPDATE runs SET status='lost' WHERE message LIKE 'worker lost%'")
    marks = ",".join("?" * len(_OLD_FAILURES))
    c.execute(f"UPDATE runs SET failure=status, status='failed' WHERE status IN ({marks})", _OLD_FAILURES)
    # 'incomplete' held Python errors as well as short LIGGGHTS runs: run them again
    c.execute("UPDATE runs SET status='errored' WHERE status='incomplete'")


_SELECT = (
    "SELECT key, trial, phase, condition, replicate, params, status, measures, message,"
    " wall_s, run_dir, failure, started, worker FROM runs"
)


def _json(text: str, db: Path, what: str) -> Any:
    """``text`` read as JSON, or a CalibError naming the store ``db`` and ``what`` (a run's
    column, a meta value): calib writes valid JSON, so this is a hand edit or damage."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CalibError(
            f"{db}: the {what} is not valid JSON ({exc.msg}, at character {exc.pos}): the store was "
            "edited by hand or damaged; restore it from its mirror or from git, or mend that value "
            "(sqlite3 opens it)"
        ) from None


_STATES = {s.value for s in RunState}


def _record(row: tuple, db: Path) -> RunRecord:
    """A runs row as a RunRecord; run folders are relative to the store's folder. A state
    calib never writes (a hand edit: 'done') is named, or it would drop out of every count."""
    base = db.parent
    if row[6] not in _STATES:
        raise CalibError(
            f"{db}: run {row[0]} has state {row[6]!r}, which calib never writes (it writes "
            f"{', '.join(sorted(_STATES))}): the store was edited by hand or damaged; restore it "
            "from its mirror or from git, or mend that value (sqlite3 opens it)"
        )
    return RunRecord(
        key=row[0],
        trial=row[1],
        phase=row[2] or "",
        condition=row[3] or "",
        replicate=row[4] or 0,
        params=_json(row[5] or "{}", db, f"params of run {row[0]}"),
        status=row[6],
        measures=_json(row[7] or "{}", db, f"measures of run {row[0]}"),
        message=row[8] or "",
        wall_s=row[9],
        run_dir=str(base / row[10]) if row[10] and not Path(row[10]).is_absolute() else row[10] or "",
        failure=row[11] or "",
        started=row[12],
        worker=row[13] or "",
    )


def store_in(folder: str | Path, hint: str = "run 'calib run doe.yaml --out {folder}' first") -> Path:
    """The store file of the campaign folder ``folder``; a CalibError saying what was given
    instead (a file, the store file itself, a folder without a store). ``hint``: what
    to do where there is no store, ``{folder}`` filled in."""
    p = Path(folder)
    if p.is_file():
        if p.name == STORE_FILE:
            raise CalibError(f"{p}: is the store file; give its folder, {p.parent}")
        raise CalibError(f"{p}: is a file; give the campaign's folder (the one holding {STORE_FILE})")
    db = p / STORE_FILE
    check_store_file(db)  # a folder where the store belongs says so
    if not db.is_file():
        raise CalibError(f"{db}: no campaign store here ({hint.format(folder=p)})")
    return db


def read_campaign(path: str | Path) -> pd.DataFrame:
    """Every finished run of a campaign folder (or its campaign.sqlite) as one flat table:
    key, trial, phase, condition, replicate, status, failure, wall_s, ``param:<name>``
    columns and one column per scalar measure (units in their names), and message."""
    p = Path(path)
    db = p / STORE_FILE if p.is_dir() else p
    if not db.is_file():
        raise FileNotFoundError(f"{db}: no campaign store here (run 'calib run doe.yaml' first)")
    return Store(db).table()
