"""Checkpoints of a tool pass: a pass killed part-way (a batch job's time limit, a
session's end, a power cut) resumes from its last checkpoint, not from its bed.

A pass estimated to take longer than ``CheckpointSettings.min_pass_min`` writes a
LIGGGHTS restart every ``every_min`` minutes of its deck estimate
(``checkpoint/pass.<step>.restart`` in its run folder; the two newest are kept). When
the same run starts again in the same folder (a resumed campaign, the same run key),
:func:`plan_resume` finds the newest checkpoint that the killed attempt is known to
have written whole (its output went on past that step) and :func:`resumed_deck` turns
the pass deck into one that continues it:

- ``read_restart`` reads the checkpoint instead of the bed. LIGGGHTS restores from it the
  particles, their contact histories (with each other, the walls and the tool: the
  same fix IDs are issued again before the first run) and the tool's nodes; the linear
  ``move/mesh`` continues from there (LIGGGHTS-PUBLIC ``FixMeshSurface``,
  ``FixContactHistoryMesh``, ``MeshMoverLinear``).
- the re-settle run is left out; ``time`` starts again at 0 after a restart, so the
  force trace's clock is offset by the time the checkpoint was taken at, and the pass
  runs ``upto`` the uninterrupted deck's last step;
- ``fix print`` appends to ``force.txt``, which is first cut back to the checkpoint.

The screen output of the killed attempt is kept as ``stdout.part1.txt`` and put in
front of the resumed one's, so the log reads as one run (its particle counts, its
first step). A resumed pass is the same physics, not the same bits: the first step
after the restart works from full-step velocities. The checkpoints decide nothing, so
they are not part of the run key, and the written ``in.pass`` differs from the hashed
deck by its ``restart`` line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from calib.decks.base import PARTICLE_STEPS_PER_S, Deck, deck_timeout_s
from calib.parsers import Log, read_log
from calib.runner import Outcome, Status, classify, remove_forced_restarts, run_deck

FOLDER = "checkpoint"
PART1 = "stdout.part1.txt"  # the killed attempt's screen output, once a resume starts
ATTEMPT = "attempt.json"  # the deck an attempt runs (sha256), when it started, what ran before
_CKPT = re.compile(r"pass\.(\d+)\.restart")

_PASS_PRINT = re.compile(r"^fix\s+pr\s+all\s+print\s", re.M)
_RUN = re.compile(r"^run[ \t]+(\d+)[ \t]*$", re.M)
_READ_BED = re.compile(r"^read_restart[ \t]+bed\.restart[ \t]*$", re.M)
_TIME_VAR = re.compile(r"^(variable[ \t]+t[ \t]+equal[ \t]+)time[ \t]*$", re.M)
_NATOMS = re.compile(r'^print[ \t]+"CALIB_NATOMS \$\{natoms\}"[ \t]*\n', re.M)

# ends after which a pass goes on from its checkpoints when it runs again
KEEPS_CHECKPOINTS = (Status.TIMEOUT, Status.KILLED)


@dataclass(frozen=True)
class CheckpointSettings:
    """When a tool pass writes checkpoints (minutes of its deck estimate, one core)."""

    every_min: float = 3.0  # a kill loses at most about this much of the estimate (2-3x in wall time)
    min_pass_min: float = 10.0  # shorter passes are run again whole


@dataclass(frozen=True)
class Resume:
    """Where a killed pass goes on from: its checkpoint file, that step, the pass deck's
    first step (the bed restart's), and how long the killed attempt ran (s)."""

    restart: Path
    step: int
    first_step: int
    earlier_wall_s: float
    deck_steps: int = 0  # the whole pass deck's steps (re-settle and pass)

    @property
    def done_share(self) -> float | None:
        """The share of the pass deck's steps behind this checkpoint (None: unknown)."""
        if not self.deck_steps:
            return None
        return min(1.0, max(0.0, (self.step - self.first_step) / self.deck_steps))


def _pass_run(text: str) -> re.Match[str]:
    """The pass's ``run`` line: the first after its ``fix pr ... print``."""
    pr = _PASS_PRINT.search(text)
    m = _RUN.search(text, pr.end()) if pr else None
    if m is None:
        raise ValueError("no 'fix pr all print' followed by 'run N' in the pass deck")
    return m


def every_steps(deck: Deck, settings: CheckpointSettings) -> int | None:
    """Steps between checkpoints of ``deck`` (a multiple of its force sampling), or None
    where the pass is too short to checkpoint."""
    steps, particles = deck.meta.get("steps", 0), deck.meta.get("particles", 0)
    if not steps or not particles or steps * particles / PARTICLE_STEPS_PER_S < settings.min_pass_min * 60:
        return None
    every = settings.every_min * 60 * PARTICLE_STEPS_PER_S / particles
    sample = int(deck.meta.get("print_every", 1)) or 1
    return max(sample, round(every / sample) * sample)


def with_checkpoints(deck: Deck, every: int) -> Deck:
    """``deck`` writing a restart every ``every`` steps of its pass."""
    m = _pass_run(deck.text)
    line = f"restart         {every} {FOLDER}/pass.*.restart\n"
    return dataclasses.replace(deck, text=deck.text[: m.start()] + line + deck.text[m.start() :])


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    """(step, file) of each checkpoint in ``run_dir``, oldest first."""
    found = []
    for p in (Path(run_dir) / FOLDER).glob("pass.*.restart"):
        # the whole name: it goes into the resumed deck's read_restart line, so a file
        # named with a newline in it must not pass as a checkpoint
        m = _CKPT.fullmatch(p.name)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found)


def prune(run_dir: Path, keep: int = 2) -> None:
    """Delete all but the ``keep`` newest checkpoints (a pass writes one every few minutes)."""
    for _, p in checkpoints(run_dir)[:-keep]:
        p.unlink(missing_ok=True)


def _mark_started(run_dir: Path, deck: Deck, earlier_wall_s: float, deck_steps: int) -> None:
    """Note which deck an attempt runs, when it starts and what the killed attempts
    before it ran (s), for a later resume and the whole pass's wall time."""
    d = Path(run_dir) / FOLDER
    d.mkdir(parents=True, exist_ok=True)
    note = {
        "deck_sha256": deck_sha256(deck),
        "started_s": time.time(),
        "earlier_wall_s": earlier_wall_s,
        "deck_steps": deck_steps,
    }
    (d / ATTEMPT).write_text(json.dumps(note))


def deck_sha256(deck: Deck) -> str:
    """The digest a checkpoint is tied to: the pass deck as written, its checkpoint line
    included (a checkpoint of another deck, say on a bed poured again, is not resumed)."""
    return hashlib.sha256(deck.text.encode()).hexdigest()


def _attempt(run_dir: Path) -> dict:
    try:
        note = json.loads((Path(run_dir) / FOLDER / ATTEMPT).read_text())
        return note if isinstance(note, dict) else {}
    except (OSError, ValueError):
        return {}


def clear(run_dir: Path) -> None:
    """Remove a pass's checkpoints and their note (it ended, or starts again whole)."""
    d = Path(run_dir) / FOLDER
    for _, p in checkpoints(run_dir):
        p.unlink(missing_ok=True)
    (d / ATTEMPT).unlink(missing_ok=True)
    remove_forced_restarts(run_dir)  # a kill's own restart: not known to be whole, not resumed from
    if d.is_dir() and not any(d.iterdir()):
        d.rmdir()


def resume_share(run_dir: Path) -> float | None:
    """The share of its deck a killed pass in ``run_dir`` would go on from (None: no
    checkpoint to go on from, or its deck's length unknown)."""
    resume = plan_resume(run_dir)
    return resume.done_share if resume is not None else None


def plan_resume(run_dir: Path, sha256: str | None = None) -> Resume | None:
    """How the pass in ``run_dir`` can go on from a killed attempt, or None: no
    checkpoint, none known to be whole, one of another deck than ``sha256`` (a
    :func:`deck_sha256`), or an attempt that ended (with an error, or at its end).

    A checkpoint is whole when a newer one exists (LIGGGHTS writes them one after the
    other) or when the attempts' output went on past its step; the kill may have cut the
    newest one short."""
    run_dir = Path(run_dir)
    found = checkpoints(run_dir)
    note = _attempt(run_dir)
    if not found or not note or (sha256 is not None and note.get("deck_sha256") != sha256):
        return None
    stdout = run_dir / "stdout.txt"
    log = read_log(stdout) if stdout.is_file() else None
    if log is not None and (log.errors or "END" in log.markers):
        return None
    # the first attempt's output (kept once a resume starts), then the latest one's
    steps = (_steps(read_log(run_dir / PART1)) if (run_dir / PART1).is_file() else []) + (
        _steps(log) if log is not None else []
    )
    if not steps:
        return None
    whole = found[:-1] + [c for c in found[-1:] if c[0] < max(steps)]
    if not whole:
        return None
    step, path = whole[-1]
    started = float(note.get("started_s", 0.0))
    this = max(0.0, stdout.stat().st_mtime - started) if log is not None and started > 0 else 0.0
    earlier = float(note.get("earlier_wall_s", 0.0)) + this
    return Resume(path, step, min(steps), earlier, int(note.get("deck_steps", 0)))


def _steps(log: Log) -> list[int]:
    return [int(s) for r in log.runs if "Step" in r.data for s in r.data["Step"]]


def resumed_deck(deck: Deck, resume: Resume) -> Deck:
    """The pass ``deck`` (with its checkpoint line) continued from ``resume``: from the
    checkpoint to the step the whole deck would end at, its trace on the same clock."""
    text = deck.text
    pass_run = _pass_run(text)
    runs = [int(m.group(1)) for m in _RUN.finditer(text, 0, pass_run.start())]
    if len(runs) != 1 or not _READ_BED.search(text) or not _TIME_VAR.search(text):
        raise ValueError("the pass deck has not the shape a resume expects (bed restart, one re-settle run)")
    final = resume.first_step + runs[0] + int(pass_run.group(1))
    t0 = (resume.step - resume.first_step) * float(deck.meta["dt_s"])
    rel = resume.restart.relative_to(resume.restart.parent.parent)  # checkpoint/pass.N.restart
    text = (
        text[: pass_run.start()] + f"run             {final} upto\n" + text[pass_run.end() + 1 :]
    )  # the pass's run line first: the edits below keep it where it is or before
    settle = _RUN.search(text)
    assert settle is not None
    text = text[: settle.start()] + "# (re-settle: done before the checkpoint)" + text[settle.end() :]
    text = _READ_BED.sub(f"read_restart    {rel}", text, count=1)
    text = _TIME_VAR.sub(lambda m: f"{m.group(1)}time+{t0!r}", text, count=1)
    text = _NATOMS.sub("", text, count=1)  # the killed attempt printed it; its log comes first
    lines = text.split("\n")
    for i, ln in enumerate(lines):
        if _PASS_PRINT.match(ln):
            ln = re.sub(r"\sfile\s", " append ", ln, count=1)
            lines[i] = re.sub(r'\stitle\s+".*"', " title none", ln, count=1)
    meta = {**deck.meta, "steps": final - resume.step, "resumed_from_step": resume.step}
    return dataclasses.replace(deck, name="resume", text="\n".join(lines), meta=meta, needs={})


def trim_trace(force_file: Path, t_max_s: float) -> None:
    """Cut ``force.txt`` back to its rows at or before ``t_max_s`` (the checkpoint's
    time), dropping a row the kill cut short; its title stays."""
    if not force_file.is_file():
        return
    lines = force_file.read_text(errors="replace").splitlines()
    title = next((ln for ln in lines if ln.startswith("#")), None)
    width = len(title.lstrip("#").split()) if title else None
    keep = []
    for ln in lines:
        if ln.startswith("#"):
            keep.append(ln)
            continue
        fields = ln.split()
        try:
            values = [float(f) for f in fields]
        except ValueError:
            continue
        if values and (width is None or len(values) == width) and values[0] <= t_max_s:
            keep.append(ln)
    force_file.write_text("\n".join(keep) + "\n")


def run_pass(
    deck: Deck,
    run_dir: Path,
    np: int,
    timeout_setting: float | str,
    progress: Callable[[int, int], None] | None = None,
    settings: CheckpointSettings | None = None,
) -> Outcome:
    """Run a tool pass deck in ``run_dir`` with checkpoints (where it is long enough),
    going on from a killed attempt's checkpoint if one is there. A resume that LIGGGHTS
    refuses (an unreadable checkpoint, say) is noted and the pass runs again whole."""
    run_dir = Path(run_dir)
    every = every_steps(deck, settings or CheckpointSettings())
    if every is None:
        return run_deck(
            deck, run_dir, np=np, timeout_s=deck_timeout_s(deck, timeout_setting), progress=progress
        )
    deck = with_checkpoints(deck, every)

    def watch(step: int, total: int) -> None:
        prune(run_dir)
        if progress is not None:
            progress(step, total)

    note, spent = "", 0.0
    resume = plan_resume(run_dir, deck_sha256(deck))
    if resume is not None:
        out = _resume(deck, run_dir, np, timeout_setting, watch, resume)
        if out.status != Status.LIGGGHTS_ERROR:  # done, or failed as the whole pass would
            _tidy(run_dir, out)
            return out
        note = f"a resume from {resume.restart.name} failed ({out.message}); the pass ran again whole"
        spent = out.wall_s
    clear(run_dir)
    (run_dir / PART1).unlink(missing_ok=True)
    _mark_started(run_dir, deck, 0.0, int(deck.meta.get("steps", 0)))
    out = run_deck(deck, run_dir, np=np, timeout_s=deck_timeout_s(deck, timeout_setting), progress=watch)
    out.wall_s += spent  # a failed resume's time is the pass's too
    if note:
        out.warnings.append(note)
    _tidy(run_dir, out)
    return out


def _tidy(run_dir: Path, out: Outcome) -> None:
    """After an attempt: a pass that timed out (``calib run --retry-timeouts`` goes on
    from its checkpoints) or was killed from outside (a resumed campaign runs it again)
    keeps its checkpoints; any other end removes them, and a finished pass the killed
    attempts' output, which its stdout.txt now holds."""
    if out.status in KEEPS_CHECKPOINTS:
        return
    clear(run_dir)
    if out.ok:
        (Path(run_dir) / PART1).unlink(missing_ok=True)


def _resume(
    deck: Deck,
    run_dir: Path,
    np: int,
    timeout_setting: float | str,
    progress: Callable[[int, int], None],
    resume: Resume,
) -> Outcome:
    """Go on from ``resume``; the outcome is classified on the whole pass's output."""
    stdout, part1 = run_dir / "stdout.txt", run_dir / PART1
    # the output so far, oldest first (a resume killed in turn adds its own)
    earlier = (part1.read_text(errors="replace") if part1.is_file() else "") + (
        stdout.read_text(errors="replace") if stdout.is_file() else ""
    )
    rdeck = resumed_deck(deck, resume)
    part1.write_text(earlier)
    dt = float(deck.meta["dt_s"])
    trim_trace(run_dir / "post" / "force.txt", (resume.step - resume.first_step) * dt + 0.5 * dt)
    _mark_started(run_dir, deck, resume.earlier_wall_s, resume.deck_steps or int(deck.meta.get("steps", 0)))
    done = resume.step - resume.first_step

    def whole_pass(step: int, total: int) -> None:
        # the share of the whole pass, not of what is left (a pass 14 % in read 0 % again)
        progress(done + step, done + total)

    out = run_deck(
        rdeck, run_dir, np=np, timeout_s=deck_timeout_s(rdeck, timeout_setting), progress=whole_pass
    )
    if out.status in KEEPS_CHECKPOINTS:  # stdout.txt stays this attempt's: the next resume adds it
        return out
    share = 100 * (resume.step - resume.first_step) / max(1, int(deck.meta.get("steps", 0)))
    mark = f"\n# calib: resumed from {resume.restart.name} (step {resume.step})\n"
    text = earlier + mark + stdout.read_text(errors="replace")
    whole = classify(out.returncode, text, deck)
    whole.wall_s = resume.earlier_wall_s + out.wall_s
    whole.run_dir = out.run_dir
    whole.warnings = [
        *out.warnings,
        f"resumed from the checkpoint at step {resume.step} ({share:.0f} % into the pass), "
        f"after {resume.earlier_wall_s / 60:.0f} min of earlier attempts",
    ]
    stdout.write_text(text)
    (run_dir / "outcome.json").write_text(json.dumps(whole.to_json(), indent=1))
    return whole
