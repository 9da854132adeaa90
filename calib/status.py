"""A campaign's state from its folder alone (``calib status``).

For whoever checks on an hour-long campaign started in the background, or copied from
another machine: how many runs are done, failed, running and waiting, how far the running
ones are, what the latest runs gave against their targets, what the runs cost, and whether
the search has declared. Nothing here starts or changes a run; the store and each running
job's progress.json are only read.
"""

from __future__ import annotations

import os
import socket
import sqlite3
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from calib.beds import bed_wall_s
from calib.checkpoint import resume_share
from calib.errors import CalibError
from calib.executors import read_progress, stage_left_s, stage_text, stop_requested
from calib.optimisers import declaration_state, out_of_reach_text
from calib.resources import find_stored_doe
from calib.space import point_text
from calib.store import CampaignState, RunRecord, RunState, Store, store_in

# not running, and run again by a resumed campaign (RunState's docstring)
_AGAIN = (RunState.PENDING, RunState.ERRORED, RunState.LOST)


@dataclass(frozen=True)
class RunningJob:
    """One run the store holds as running: its label, its stage and share from its
    progress.json ('starting' before it has one), and minutes since its process started."""

    label: str
    stage: str
    minutes: float | None
    alive: bool | None  # its process on this machine still exists (None: another machine)
    point: dict[str, Any] | None = None  # the parameters it runs at
    resumes_at: float | None = None  # a gone pass's checkpoint, as a share (0-1) of its deck


# measures shown for the latest runs of a store that does not list its targets (older
# stores): the headline scalar of each test
HEADLINE_MEASURES = ("draught_N", "vertical_N", "angle_deg", "furrow_area_mm2", "energy_J")
LATEST_RUNS = 3  # completed runs `calib status` shows, newest last


@dataclass(frozen=True)
class LatestRun:
    """A completed run: its label, its point, and the measures it is held against, each
    with its target at the run's condition as (mean, sd) or None."""

    label: str
    point: dict[str, Any]
    values: list[tuple[str, float, tuple[float, float] | None]]
    minutes: float | None  # its LIGGGHTS wall time


@dataclass(frozen=True)
class CampaignStatus:
    """What :func:`campaign_status` read. Times in minutes of LIGGGHTS wall time."""

    folder: Path
    name: str
    counts: dict[str, int]  # runs per RunState value
    wall_min: float  # summed over the finished runs
    mean_run_min: float | None  # per completed run
    running: list[RunningJob]
    failed: list[tuple[str, str]]  # (run label, failure class and LIGGGHTS's first line)
    declared: dict[str, Any] | None
    out_of_reach: dict[str, Any] | None
    best_point: dict[str, Any] | None
    finished: bool  # the campaign wrote its end (state 'finished')
    latest: tuple[LatestRun, ...] = ()  # the last completed runs, newest last
    stop_requested: bool = False  # `calib stop` asked it to start no more runs
    stopped: bool = False  # it stopped on such a request or at its walltime (state 'stopped')
    stopped_by: str | None = (
        None  # "request" (calib stop), "walltime" (--walltime) or "unrun" (validation runs without a result)
    )
    doe_file: str | None = None  # the doe.yaml it last ran from, as the store records it
    command: str | None = None  # the calib run command it last ran with, as the store records it
    # rows left (pending, errored, lost) of conditions whose decks are an earlier one's: a
    # resume gives them that run's result (docs/runs.md), so they are not among ``waiting``
    shared: int = 0
    # bin tests: seeds of the waiting runs that no finished or running run stood on, each a
    # bed to pour first, and the mean time this folder's beds took (min; None: no record)
    new_bed_seeds: int = 0
    mean_bed_min: float | None = None
    # LIGGGHTS minutes the runs to run would take, each at its phase's mean completed run
    # (validation passes at new conditions run longer than a search's); None: no record
    ahead_min: float | None = None

    @property
    def waiting(self) -> int:
        """Runs a resumed campaign would run (pending, errored, lost; running ones whose
        process is gone too), less those a deck twin gives its result to."""
        gone = sum(1 for j in self.running if j.alive is False)
        return sum(self.counts.get(s.value, 0) for s in _AGAIN) + gone - self.shared


def _label(r: RunRecord) -> str:
    return f"{r.condition} s{r.replicate} ({r.phase})"


def worker_alive(worker: str) -> bool | None:
    """Whether a worker 'host:pid' still runs; None when it ran on another host."""
    host, _, pid = worker.rpartition(":")
    if host != socket.gethostname() or not pid.isdigit():
        return None
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, under another user
        return True
    return True


def _running(recs: list[RunRecord], now: float) -> list[RunningJob]:
    jobs = []
    for r in recs:
        if r.status != RunState.RUNNING:
            continue
        p = read_progress(Path(r.run_dir)) if r.run_dir else None
        stage = stage_text(p or {})
        alive = worker_alive(r.worker)
        left_s = stage_left_s(p) if p and alive is not False else None  # a gone run has no time left
        stage += f", about {left_s / 60:.0f} min left in it" if left_s is not None else ""
        minutes = (now - r.started) / 60 if r.started else None
        resumes_at = resume_share(Path(r.run_dir)) if alive is False and r.run_dir else None
        jobs.append(RunningJob(_label(r), stage, minutes, alive, dict(r.params) or None, resumes_at))
    return jobs


def _latest(recs: list[RunRecord], targets: list[dict[str, Any]] | None) -> tuple[LatestRun, ...]:
    """The last :data:`LATEST_RUNS` completed runs (by start time; rows from before start
    times were kept come first) with their targets' measures, or the headline measures
    where the store lists no target on their condition."""
    done = [r for r in recs if r.ok]
    done.sort(key=lambda r: (r.started is not None, r.started or 0.0))
    out = []
    for r in done[-LATEST_RUNS:]:
        mine = [t for t in targets or [] if t["condition"] == r.condition]
        # a condition no stored target is on (validation, in stores of before 2026-12-22):
        # its headline measures rather than nothing
        names = [t["measure"] for t in mine] if mine else list(HEADLINE_MEASURES)
        want = {t["measure"]: (t["mean"], t["sd"]) for t in mine}
        values = [
            (m, float(r.measures[m]), want.get(m))
            for m in dict.fromkeys(names)
            if isinstance(r.measures.get(m), (int, float))
        ]
        out.append(LatestRun(_label(r), dict(r.params), values, r.wall_s / 60 if r.wall_s else None))
    return tuple(out)


def campaign_status(folder: str | Path, now: float | None = None) -> CampaignStatus:
    """Read a campaign folder's store (``folder/campaign.sqlite``); ``now`` (Unix time)
    dates the running jobs. Raises CalibError when there is no store."""
    folder = Path(folder)
    db = store_in(folder)
    st = Store(db, readonly=True)
    try:
        recs = st.records(finished_only=False)
    except sqlite3.OperationalError as exc:  # a store from before a schema change
        raise CalibError(
            f"{db}: cannot read this store ({exc}); 'calib report {folder}' brings an older one up to date"
        ) from exc
    done = [r for r in recs if r.status in (RunState.COMPLETED, RunState.FAILED)]
    twins = st.get_meta("deck_twins") or {}
    walls = [r.wall_s for r in recs if r.status == RunState.COMPLETED and r.wall_s]
    failed = [
        (
            _label(r) + (f" at {point_text(r.params)}" if r.params else ""),  # runs at two points apart
            f"{r.failure or 'failed'}: {(r.message.splitlines() or [''])[0]}".rstrip(": "),
        )
        for r in recs
        if r.status == RunState.FAILED
    ]
    return CampaignStatus(
        folder=folder,
        name=(st.get_meta("doe") or {}).get("name", folder.name),
        counts=dict(Counter(r.status for r in recs)),
        wall_min=sum(r.wall_s or 0 for r in done) / 60,
        mean_run_min=sum(walls) / len(walls) / 60 if walls else None,
        running=_running(recs, time.time() if now is None else now),
        failed=failed,
        declared=st.get_meta("declared"),
        out_of_reach=st.get_meta("out_of_reach"),
        best_point=st.get_meta("best_point"),
        finished=st.state() is CampaignState.FINISHED,
        latest=_latest(recs, st.get_meta("targets")),
        stop_requested=stop_requested(folder),
        stopped=st.state() is CampaignState.STOPPED,
        stopped_by=st.get_meta("stopped_by"),
        doe_file=(st.get_meta("doe") or {}).get("source"),
        command=st.get_meta("command"),
        shared=sum(r.status in _AGAIN and r.condition in twins for r in recs),
        ahead_min=_ahead_min(recs, twins),
        **_beds_ahead(recs, folder / "beds"),
    )


def _ahead_min(recs: list[RunRecord], twins: dict) -> float | None:
    """LIGGGHTS minutes of one core the runs a resume would run take (those
    :attr:`CampaignStatus.waiting` counts), each at the mean of its phase's completed runs,
    or of all completed runs where its phase has none. None: no completed run."""
    walls: dict[str, list[float]] = {}
    for r in recs:
        if r.status == RunState.COMPLETED and r.wall_s:
            walls.setdefault(r.phase, []).append(r.wall_s)
    if not walls:
        return None
    every = [w for ws in walls.values() for w in ws]
    mean = {phase: sum(ws) / len(ws) for phase, ws in walls.items()}
    fallback = sum(every) / len(every)
    ahead = [
        r
        for r in recs
        if (r.status in _AGAIN and r.condition not in twins)
        or (r.status == RunState.RUNNING and worker_alive(r.worker) is False)  # its process is gone
    ]
    return sum(mean.get(r.phase, fallback) for r in ahead) / 60


def _beds_ahead(recs: list[RunRecord], beds_dir: Path) -> dict[str, Any]:
    """In a bin test (its finished runs name their bed): how many seeds of the runs still
    to run have no bed yet (no finished or running run stood on them), and the mean LIGGGHTS
    time (min) of the beds this folder poured. At least: a condition that changes the bed
    (its material, its box) pours one of its own on a seed already used."""
    ids = {i for r in recs if r.ok and (i := r.measures.get("bed_id"))}
    if not ids:
        return {}
    # a row that started (completed, failed, running, or errored or lost in its pass)
    # stood on its seed's bed; only pending ones may not have
    used = {r.replicate for r in recs if r.status != RunState.PENDING}
    ahead = {r.replicate for r in recs if r.status in _AGAIN} - used
    walls = [w for i in sorted(ids) if (w := bed_wall_s(beds_dir, i, earlier=False)) is not None]
    return {"new_bed_seeds": len(ahead), "mean_bed_min": sum(walls) / len(walls) / 60 if walls else None}


def _num(v: float) -> str:
    return f"{v:.0f}" if abs(v) >= 1e4 else f"{v:.4g}"  # a furrow of 110615 mm², not 1.106e+05


def _latest_line(r: LatestRun) -> str:
    vals = [
        f"{m} {_num(v)}" + (f" (target {_num(t[0])} ± {_num(t[1])})" if t else "") for m, v, t in r.values
    ]
    at = f" at {point_text(r.point)}" if r.point else ""
    took = f" ({r.minutes:.0f} min)" if r.minutes is not None else ""
    return f"  done: {r.label}{at}{took}: " + (", ".join(vals) or "no scalar measure")


def format_status(s: CampaignStatus) -> str:
    """The status as the few lines ``calib status`` prints."""
    c = s.counts
    live = [j for j in s.running if j.alive is not False]
    state = "finished" if s.finished else "running" if any(j.alive for j in live) else "not finished"
    if state == "running" and s.stop_requested:
        state = "running, stop requested (no simulation starts after the running ones)"
    elif state == "not finished" and s.stopped:
        why = {
            "walltime": "at its walltime (calib run --walltime)",
            "unrun": "with runs left without a result (calib run again runs them)",
            "failing": "because every run it started failed the same way (fix that, then calib run resumes)",
            "interrupt": "by an interrupt (Ctrl-C, or calib stop --now; a pass with checkpoints goes on from its newest)",
        }.get(s.stopped_by or "", "on request (calib stop)")
        state = f"stopped {why}, not finished"
    # rows a finished search claimed but never needed (a resumed replay asks anew)
    counts = f"  {sum(c.values())} runs in the store: {c.get('completed', 0)} completed, "
    counts += f"{c.get('failed', 0)} failed, {len(live)} running"
    if not s.finished:
        counts += f", {s.waiting} to run on resume"
        if s.shared:
            counts += f" (and {s.shared} that take an earlier condition's run: the same decks)"
    elif s.waiting:
        counts += f", {s.waiting} claimed and never run (the finished search did not need them)"
    if c.get(RunState.SUPERSEDED.value):
        counts += f", {c[RunState.SUPERSEDED.value]} superseded (claimed by an earlier invocation, never needed: not left to run)"
    lines = [f"campaign {s.name} ({s.folder}): {state}", counts]
    cost = f"  summed LIGGGHTS wall time {s.wall_min:.0f} min"
    if s.mean_run_min is not None:
        cost += f", {s.mean_run_min:.1f} min per completed run"
        if s.waiting and not s.finished:
            # the store holds only the runs already asked for: later search and
            # validation runs are not rows yet, and a total read from them alone misleads
            beds = s.new_bed_seeds * (s.mean_bed_min or 0.0)
            cost += (
                f"; the {s.waiting} to run: about {(s.ahead_min or 0.0) + beds:.0f} min of one core"
                + (
                    f" with {s.new_bed_seeds} bed(s) to pour first ({s.mean_bed_min:.0f} min each, "
                    "as this folder's took)"
                    if beds
                    else ""
                )
                + " (each run at its phase's mean; the runs asked for so far; --dry-run prices all that is left)"
            )
    lines.append(cost)
    for j in s.running if not s.finished else live:
        at = f" at {point_text(j.point)}" if j.point else ""
        if j.alive is False:  # its last progress and when it started, not a running clock
            since = f", started {j.minutes:.0f} min ago" if j.minutes is not None else ""
            how = (
                f"goes on from its checkpoint at {100 * j.resumes_at:.0f} %"
                if j.resumes_at is not None
                else "runs it again"
            )
            lines.append(
                f"  left unfinished: {j.label}{at}: {j.stage}{since} (its process is gone: a resumed "
                f"campaign {how} if its replay asks for it)"
            )
            continue
        since = f", {j.minutes:.0f} min in" if j.minutes is not None else ""
        lines.append(f"  running: {j.label}{at}: {j.stage}{since}")
    lines += [f"  failed: {label}: {why}" for label, why in s.failed]
    lines += [_latest_line(r) for r in s.latest]
    if s.declared:
        lines.append(
            f"  {declaration_state(s.declared.get('verified', True))}: "
            f"{point_text(s.declared['point'])} after {s.declared.get('runs_used')} runs"
        )
    elif s.out_of_reach:
        lines.append("  stopped: " + out_of_reach_text(s.out_of_reach))
    elif s.best_point:
        lines.append(f"  best point (not declared): {point_text(s.best_point)}")
    if not s.finished and not any(j.alive for j in live):
        if s.command:
            # the same flags (--params-from, --set, ...): a forgotten one changes every run
            lines.append(
                f"  to go on: {s.command} (its last command, less any --walltime or --until; "
                "with --dry-run first: what is left, and its cost)"
            )
        else:
            doe = (find_stored_doe(s.doe_file) if s.doe_file else None) or "<its doe.yaml>"
            lines.append(
                f"  to go on: calib run {doe} --out {s.folder} (with --dry-run first: what is left, and its cost)"
            )
    return "\n".join(lines)
