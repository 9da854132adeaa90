"""Run one LIGGGHTS deck in its own folder and classify what happened.

write input -> execute -> read results, as ASE's calculators do. Every run ends in an
:class:`Outcome` with a :class:`Status`; a failed run is data, never an exception
that stops a campaign. Facts this module is built on (docs/architecture.md, "Facts the code relies on"):

* ``ERROR on proc 0`` lines are lost when serial LIGGGHTS writes to a file: serial
  runs go through ``stdbuf -o0`` so the line reaches stdout.txt;
* LIGGGHTS exits 0 when every atom is lost or the time step is far too large, so the
  atom counts and the end-of-deck marker ``CALIB_END`` are checked;
* SIGKILL of mpirun orphans its ranks: a timeout sends SIGTERM to the whole process
  group first, and the child gets SIGTERM if calib itself dies (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import ctypes
import functools
import json
import os
import re
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from calib.contact_law import TIMESTEP
from calib.decks import Deck
from calib.errors import ConfigError, LiggghtsError, LiggghtsNotFound
from calib.parsers import Log, read_log


class Status(str, Enum):
    COMPLETED = "completed"
    LIGGGHTS_ERROR = "liggghts_error"
    PARTICLES_LOST = "particles_lost"
    TIMESTEP_TOO_LARGE = "timestep_too_large"
    TIMEOUT = "timeout"
    KILLED = "killed"
    INCOMPLETE = "incomplete"  # exited 0 without reaching the end of the deck
    UNDER_INSERTED = "under_inserted"  # the pour placed too few particles
    BED_UNREADABLE = "bed_unreadable"  # calib could not read the settled bed to place the tool


@dataclass
class Outcome:
    """How one run ended. ``message`` is LIGGGHTS's own text where it gave one."""

    status: Status
    message: str = ""
    returncode: int | None = None
    wall_s: float = 0.0
    loop_s: float = 0.0
    steps: int = 0
    natoms_start: int | None = None
    natoms_end: int | None = None
    run_dir: str = ""
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == Status.COMPLETED

    def to_json(self) -> dict:
        d = asdict(self)
        d["status"] = self.status.value
        return d

    @classmethod
    def from_json(cls, d: dict) -> Outcome:
        return cls(**{**d, "status": Status(d["status"])})


# a LIGGGHTS whose deck printed CALIB_END but which has not exited this long after (an
# MPI finalize that hangs) is stopped; its results stand, with a warning
END_GRACE_S = 30.0
LOST_TOLERANCE = 0.02  # share of atoms that may leave the box before a run counts as failed
INSERT_TOLERANCE = 0.05  # share of the asked particles a pour may miss before the run fails


def liggghts_executable() -> str:
    exe = os.environ.get("CALIB_LIGGGHTS", "liggghts")
    if shutil.which(exe) is None and not Path(exe).is_file():
        raise LiggghtsNotFound(
            f"'{exe}' not found. Install Debian's LIGGGHTS: "
            "apt-get update && apt-get install -y --no-install-recommends liggghts"
        )
    return exe


VERSION_PROBE_S = 60  # LIGGGHTS answers in well under a second; a loaded machine is slower


@functools.cache
def liggghts_version(executable: str | None = None) -> str:
    """LIGGGHTS's banner line ('LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled ...)'):
    part of every run's identity, so results of another build are not reused.

    Without LIGGGHTS: 'unavailable (LiggghtsNotFound)' (nothing can run; a dry run still
    prices). A LIGGGHTS that is there but does not answer raises LiggghtsError, uncached:
    a stand-in banner would change every run key and rerun a whole store."""
    try:
        exe = executable or liggghts_executable()
    except LiggghtsNotFound as exc:
        return f"unavailable ({type(exc).__name__})"
    try:
        # -log none: the probe leaves no log.liggghts in the working folder
        probe = subprocess.run(
            [exe, "-log", "none"], input="", capture_output=True, text=True, timeout=VERSION_PROBE_S
        )
    except (OSError, subprocess.SubprocessError) as exc:
        raise LiggghtsError(
            f"'{exe}' did not tell its version within {VERSION_PROBE_S} s ({type(exc).__name__}: {exc}); "
            "every run's key holds it. Is the machine overloaded? Try again, or check that "
            f"'{exe} -log none < /dev/null' prints a LIGGGHTS banner"
        ) from exc
    banner = next((ln.strip() for ln in probe.stdout.splitlines() if ln.startswith("LIGGGHTS")), None)
    if banner is None:  # a missing library, another program of that name
        tail = " | ".join((probe.stderr or probe.stdout).strip().splitlines()[-3:])
        raise LiggghtsError(
            f"'{exe}' printed no LIGGGHTS banner (exit code {probe.returncode}: {tail or 'no output'}); "
            "every run's key holds it. Check that it is Debian's liggghts: "
            f"'{exe} -log none < /dev/null' prints 'LIGGGHTS (Version ...)'"
        )
    return banner


def check_ranks(np: int, what: str = "run.np") -> None:
    """More MPI ranks than this machine has cores never helps a DEM run, and thousands
    (a typo) would swamp the machine with processes: refused before anything starts.
    Checked where the run executes (a Dask worker counts its own cores)."""
    cores = os.cpu_count() or 1
    if np > cores:
        raise ConfigError(
            f"{what} {np}: more MPI ranks than this machine's {cores} cores; give at most {cores} "
            "(a cluster runs more: docs/cluster.md)"
        )


def local_concurrency(jobs: int, np: int) -> tuple[int, str | None]:
    """How many runs of ``np`` ranks this machine runs at once with ``jobs`` asked for:
    as many as its cores hold (at least 1), and a note when ``jobs`` asks for more (they
    would share the cores, each taking longer, and no sooner in all)."""
    cores = os.cpu_count() or 1
    fits = max(1, min(jobs, cores // max(np, 1)))
    if jobs * np <= cores:
        return fits, None
    return fits, (
        f"{jobs} jobs x {np} rank(s) = {jobs * np} LIGGGHTS processes on this machine's {cores} cores: "
        f"they would share the cores, each run taking longer; times are priced at {fits} at a time "
        f"(--jobs {fits} runs as fast)"
    )


def command(deck_file: str, np: int = 1, executable: str | None = None) -> list[str]:
    """The argv for a run (no shell)."""
    exe = executable or liggghts_executable()
    args = [exe, "-in", deck_file, "-log", "log.liggghts"]
    if np > 1:
        return ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(np), *args]
    if shutil.which("stdbuf"):
        return ["stdbuf", "-o0", "-e0", *args]
    return args


def _die_with_parent() -> None:
    # runs in the child between fork and exec: SIGTERM it if calib dies
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


_STEP_ROW = re.compile(rb"^\s*(\d+)\s+[-+0-9.eE]+\s")


def _tail(path: Path, nbytes: int = 4096) -> bytes:
    """The last ``nbytes`` of the screen output (empty while it cannot be read)."""
    try:
        with path.open("rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - nbytes))
            return fh.read()
    except OSError:
        return b""


def _last_step(tail: bytes) -> int | None:
    """The step of the last thermo row in ``tail`` (see :func:`_tail`)."""
    for line in reversed(tail.splitlines()):
        m = _STEP_ROW.match(line)
        if m:
            return int(m.group(1))
    return None


def _kill_group(proc: subprocess.Popen, grace_s: float = 10.0) -> None:
    """SIGTERM the whole process group (mpirun passes it on to its ranks), then SIGKILL."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


# the LIGGGHTS processes this process waits on (one per worker thread), so that a Ctrl-C
# in the main thread can stop them: each runs in its own session, out of the terminal's reach
_LIVE: set[subprocess.Popen] = set()
_LIVE_LOCK = threading.Lock()


def stop_running_simulations() -> int:
    """SIGTERM (then SIGKILL) every LIGGGHTS run this process is waiting on, in any
    thread; returns how many. Each ends as KILLED: its checkpoints are kept, and a
    resumed campaign runs it again from them."""
    with _LIVE_LOCK:
        procs = list(_LIVE)
    for proc in procs:
        _kill_group(proc, grace_s=5.0)
    return len(procs)


def run_deck(
    deck: Deck,
    run_dir: Path,
    np: int = 1,
    timeout_s: float = 3600.0,
    executable: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Outcome:
    """Write ``deck`` into ``run_dir``, run LIGGGHTS there and classify the result.

    ``progress(step, total_steps)`` is called about once a second while it runs.
    The outcome is also written to ``run_dir/outcome.json``.
    """
    run_dir = Path(run_dir)
    deck_path = _stage(deck, run_dir)
    argv = command(deck_path.name, np=np, executable=executable)
    stdout = run_dir / "stdout.txt"
    t0 = time.monotonic()
    with stdout.open("wb") as out:
        proc = subprocess.Popen(
            argv,
            cwd=run_dir,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=_die_with_parent,
        )
        with _LIVE_LOCK:
            _LIVE.add(proc)
        try:
            ending = _watch(proc, stdout, int(deck.meta.get("steps", 0)), timeout_s, progress)
        except BaseException:
            _kill_group(proc, grace_s=5.0)  # Ctrl-C or an error: leave no ranks behind
            raise
        finally:
            with _LIVE_LOCK:
                _LIVE.discard(proc)
    wall = time.monotonic() - t0
    outcome = classify(
        0 if ending == "hung_after_end" else proc.returncode,
        stdout.read_text(errors="replace"),
        deck,
        timed_out=ending == "timed_out",
        timeout_s=timeout_s,
    )
    if ending == "hung_after_end":
        outcome.warnings.append(
            f"LIGGGHTS did not exit within {END_GRACE_S:.0f} s of the deck's end (a hung MPI "
            "finalize?); it was stopped and its results kept"
        )
    outcome.wall_s = wall
    outcome.run_dir = str(run_dir)
    (run_dir / "outcome.json").write_text(json.dumps(outcome.to_json(), indent=1))
    remove_forced_restarts(run_dir)
    return outcome


def remove_forced_restarts(run_dir: Path) -> None:
    """Delete what LIGGGHTS writes as a signal stops it (write_restart_on_signal): a
    checkpoint's size, not known to be whole, and never read by calib."""
    for p in Path(run_dir).glob("restart_forced_liggghts_*.data"):
        p.unlink(missing_ok=True)


def _stage(deck: Deck, run_dir: Path) -> Path:
    """Write the deck and its meshes into ``run_dir`` and link the files it needs (a bed
    restart); returns the deck's path."""
    deck_path = deck.write(run_dir)
    for name, src in deck.needs.items():
        dst = run_dir / name
        if dst.exists() or dst.is_symlink():
            dst.unlink()
        # a bed restart is shared, not copied; a relative link survives moving the folder
        os.symlink(os.path.relpath(Path(src).resolve(), dst.parent.resolve()), dst)
    return deck_path


def _watch(
    proc: subprocess.Popen,
    stdout: Path,
    total_steps: int,
    timeout_s: float,
    progress: Callable[[int, int], None] | None,
) -> str:
    """Poll a running LIGGGHTS once a second until it exits; stop it past ``timeout_s``
    or when it hangs END_GRACE_S after the deck's end marker. Returns how it ended:
    'exited', 'timed_out' or 'hung_after_end'."""
    t0 = time.monotonic()
    ended_at: float | None = None  # when CALIB_END appeared
    step0: int | None = None
    while True:
        try:
            proc.wait(timeout=1.0)
            return "exited"
        except subprocess.TimeoutExpired:
            pass
        if time.monotonic() - t0 > timeout_s:
            _kill_group(proc)
            return "timed_out"
        tail = _tail(stdout)  # read once a poll: the end marker and the step
        if ended_at is None and b"CALIB_END" in tail:
            ended_at = time.monotonic()
        if ended_at is not None and time.monotonic() - ended_at > END_GRACE_S:
            _kill_group(proc)
            return "hung_after_end"
        if progress is not None:
            step = _last_step(tail)
            if step is not None:
                # a restart continues the step count: report steps of this run
                step0 = step if step0 is None else step0
                progress(step - step0, total_steps)


def classify(
    returncode: int | None,
    stdout_text: str,
    deck: Deck | None = None,
    timed_out: bool = False,
    timeout_s: float | None = None,
) -> Outcome:
    """Pure classification of a finished run from its exit code and screen output.

    In order: a timeout, LIGGGHTS's own ERROR line, a stop by a signal, an abnormal exit, particles lost,
    a deck that stopped before its end, too few particles inserted; else completed."""
    log = read_log(text=stdout_text)
    start, end = _atom_counts(log)
    base = dict(
        returncode=returncode,
        loop_s=log.total_loop_time_s,
        steps=sum(r.nsteps or 0 for r in log.runs),
        natoms_start=start,
        natoms_end=end,
        warnings=[w for w in log.warnings if w.strip() != "WARNING:"][:20],
    )
    if timed_out:
        return Outcome(
            Status.TIMEOUT,
            f"no result within the timeout of {timeout_s:.0f} s; raise run.timeout_s (or leave it auto) "
            "or reduce particles.count; `calib run ... --retry-timeouts` then runs it again",
            **base,
        )
    return (
        _from_error_line(log, base)
        or _from_signal(log, base)
        or _from_exit(returncode, stdout_text, base)
        or _from_atoms(log, deck, start, end, base)
        or Outcome(Status.COMPLETED, "", **base)
    )


def _atom_counts(log: Log) -> tuple[int | None, int | None]:
    """Particles after the insertion and at the end (the markers, else the last thermo row)."""
    start = _int_or_none(log.markers.get("NATOMS"))
    end = _int_or_none(log.markers.get("NATOMS_END"))
    if end is None and log.runs:
        atoms = log.runs[-1].data.get("Atoms")
        if atoms is not None and len(atoms):
            end = int(atoms.iloc[-1])
    return start, end


def _from_error_line(log: Log, base: dict[str, Any]) -> Outcome | None:
    if not log.errors:
        return None
    msg = log.errors[0]
    if "time-step" in msg:
        return Outcome(Status.TIMESTEP_TOO_LARGE, msg, **base)
    if "Lost atoms" in msg:
        return Outcome(Status.PARTICLES_LOST, msg + " (the counts LIGGGHTS prints here are wrong)", **base)
    return Outcome(Status.LIGGGHTS_ERROR, msg, **base)


def _from_signal(log: Log, base: dict[str, Any]) -> Outcome | None:
    """LIGGGHTS traps SIGTERM and SIGINT: it writes restart_forced_liggghts_<pid>.data and
    exits 0, before the deck's end. Killed, whatever its particles say."""
    if "END" in log.markers or not any("Forced restart written" in w for w in log.warnings):
        return None
    return Outcome(
        Status.KILLED,
        "LIGGGHTS was stopped by a signal from outside (it wrote a forced restart and exited)",
        **base,
    )


def _from_exit(returncode: int | None, stdout_text: str, base: dict[str, Any]) -> Outcome | None:
    if returncode is None or returncode == 0:
        return None
    if returncode < 0 or returncode in (128 + 9, 128 + 15, 137, 143):
        sig = -returncode if returncode < 0 else returncode - 128
        return Outcome(Status.KILLED, f"LIGGGHTS was killed by signal {sig}", **base)
    tail = [ln for ln in stdout_text.splitlines()[-20:] if ln.strip()]
    hint = "MPI_ABORT without an ERROR line" if "MPI_ABORT" in stdout_text else "no ERROR line"
    if returncode == 136 or "Floating point exception" in stdout_text:
        hint = "floating point exception (SIGFPE) inside LIGGGHTS"
    return Outcome(
        Status.LIGGGHTS_ERROR, f"exit code {returncode}, {hint}: " + (tail[-1] if tail else ""), **base
    )


def _from_atoms(
    log: Log, deck: Deck | None, start: int | None, end: int | None, base: dict[str, Any]
) -> Outcome | None:
    """Lost particles (a time step too large, or nothing to hold them), a deck that
    stopped early, an under-filled insertion."""
    expected = deck.expected_atoms if deck else None
    reference = start if start is not None else expected
    if reference and end is not None and end < reference * (1 - LOST_TOLERANCE):
        msg = f"{reference - end} of {reference} particles left the box"
        dt_warn = [w for w in log.warnings if "rayleigh" in w.lower() or "hertz" in w.lower()]
        dt_frac = deck.meta.get("dt_fraction_rayleigh") if deck else None
        if dt_warn or (dt_frac is not None and dt_frac > TIMESTEP.refuse_rayleigh_fraction):
            why = dt_warn[0] if dt_warn else f"dt is {100 * dt_frac:.0f} % of the Rayleigh time"
            return Outcome(Status.TIMESTEP_TOO_LARGE, f"{msg}; time step too large: {why}", **base)
        return Outcome(Status.PARTICLES_LOST, msg + " (no pile or bed? rolling resistance off?)", **base)
    if "END" not in log.markers:
        if reference == 0 or end == 0:
            return Outcome(Status.PARTICLES_LOST, "no particles in the simulation", **base)
        return Outcome(
            Status.INCOMPLETE, "LIGGGHTS stopped before the end of the deck (no CALIB_END marker)", **base
        )
    if start is not None and expected and start < expected * (1 - INSERT_TOLERANCE):
        return Outcome(
            Status.UNDER_INSERTED,
            f"only {start} of {expected} particles were inserted: the pour region is too small or too "
            "crowded; raise bin.fill_height_m (or cylinder.fill_height_m) or lower particles.count",
            **base,
        )
    return None


def _int_or_none(v: str | None) -> int | None:
    try:
        return int(float(v)) if v is not None else None
    except ValueError:
        return None
