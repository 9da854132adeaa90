"""One batch of a campaign's runs: claim each in the store, submit the new ones to the
executor, store every result the moment its simulation ends and copy the store to the
mirror. A run already finished in the store is reused, never started again."""

from __future__ import annotations

import lzma
import math
import socket
import sqlite3
import threading
from pathlib import Path
from typing import Any

from calib.campaign.copy import copy_campaign, pack_campaign_beds
from calib.campaign.replay import target_values
from calib.campaign.specs import RunSpec
from calib.campaign.walltime import Walltime, stop_error
from calib.checkpoint import resume_share
from calib.config import Case
from calib.doe import Doe
from calib.errors import CalibError, CampaignStopped
from calib.executors import NOT_STARTED, WALLTIME, LocalExecutor, RunJob, clear_progress, execute_claimed
from calib.identity import run_key
from calib.objectives import objective
from calib.progress import CampaignProgress
from calib.simulation import deck_twins, input_digest
from calib.space import same_point
from calib.store import FINISHED, RunRecord, RunState, Store

#: a campaign stops once this many runs it started have all failed the same way, none completed
SAME_FAILURE_STOP = 4
#: the ``stopped_by`` of a campaign stopped so
FAILING = "failing"


class BatchRunner:
    """Runs a campaign's batches of :class:`RunSpec` (at most ``jobs`` at once on the
    local executor) against its ``store``; counts what it started and reused."""

    def __init__(
        self,
        doe: Doe,
        out: Path,
        store: Store,
        progress: CampaignProgress,
        jobs: int,
        executor: Any = None,
        walltime: Walltime | None = None,
        mirror: Path | None = None,
        mirror_beds: bool = False,
        quiet: bool = False,
    ):
        """``executor``: None for a local thread pool of ``jobs`` per batch, else one with
        ``submit``/``as_completed`` (e.g. a DaskExecutor). ``walltime``: when each run may
        still start. ``mirror``: the folder that gets a copy of the store after every run
        (and each made bed, packed, if ``mirror_beds``)."""
        self.doe, self.out, self.store, self.progress = doe, Path(out), store, progress
        self.jobs, self.executor, self.walltime = jobs, executor, walltime
        self.mirror, self.mirror_beds, self.quiet = mirror, mirror_beds, quiet
        self.started = 0
        self.reused = 0
        self.best_seen = math.inf  # the best single-replicate objective, for the display
        self.best_values: dict[str, float] | None = None
        self._mirror_failed: set[str] = set()  # what failed to reach the mirror, said once
        self.completed_here = 0  # runs this invocation started that completed
        # (failure or state, first message line) of its runs that failed, errored or were lost
        self.failures_here: list[tuple[str, str]] = []
        # its fitting runs (design, search, verify) that ended without a result (errored, lost)
        self.unresulted: list[RunRecord] = []
        # condition -> the earlier one it is one simulation with (katinas2025's O1 and O2)
        self.twins = deck_twins(doe)

    def claim(
        self, spec: RunSpec, case: Case, key: str
    ) -> tuple[RunRecord | None, tuple[str, RunJob] | None]:
        """Either the stored record of a finished run, or the arguments of a new one
        (claimed in the store first, so no key is ever submitted twice at once). ``case``
        is the spec's and ``key`` its run key."""
        rec = self.store.get(key)
        if rec is not None and rec.status in FINISHED:
            self.reused += 1
            return rec, None
        run_dir = self.out / "runs" / key
        if not self._claim_row(spec, key, str(run_dir)):
            self.reused += 1
            return self.store.get(key), None
        clear_progress(run_dir)
        bed = self.doe.bed_case_for(spec.condition, spec.replicate, spec.point)
        job = RunJob(
            case.data,
            str(case.source) if case.source else None,
            str(run_dir),
            str(self.out / "beds"),
            bed.data,
            self.doe.np,
            self.walltime.window(key, spec, run_dir) if self.walltime else None,
            socket.gethostname(),
            dict(case.overrides),
        )
        return None, (key, job)

    def _has_result(self, key: str) -> bool:
        rec = self.store.get(key)
        return rec is not None and rec.status in FINISHED

    def _claim_row(self, spec: RunSpec, key: str, run_dir: str) -> bool:
        """:meth:`Store.claim` for ``spec`` under ``key``: False if it has a result."""
        return self.store.claim(
            key,
            trial=spec.trial,
            phase=spec.phase,
            condition=spec.condition,
            replicate=spec.replicate,
            params=spec.point,
            run_dir=run_dir,
        )

    def _deck_twin(self, spec: RunSpec, case: Case) -> str | None:
        """The key of the run that is one simulation with this spec's (its
        condition's deck twin at the same point and seed, :func:`deck_twins`), or None.
        The decks are compared again at this point and seed, lest a twin at the middle of
        the ranges differ elsewhere."""
        other = self.twins.get(spec.condition)
        if other is None:
            return None
        twin = self.doe.case_for(other, spec.point, spec.replicate)
        if input_digest(twin) != input_digest(case):
            return None
        return run_key(twin)

    def share(self, spec: RunSpec, key: str, src: RunRecord) -> RunRecord:
        """Store ``src``'s result (a finished run of this spec's deck twin) as this spec's
        run, pointing at its folder; no LIGGGHTS time is counted twice (its wall time is 0,
        its measures say ``simulated_by``: the run that made them)."""
        self._claim_row(spec, key, src.run_dir)
        note = f"one simulation with {src.condition} (the same LIGGGHTS decks on this seed): run {src.key}'s result"
        message = f"{note}; {src.message}" if src.message else note
        # the row's wall time is 0; its measures' own (a result.json's) must not count twice
        measures = {
            **src.measures,
            "wall_s": 0.0,
            "loop_s": 0.0,
            "simulated_by": src.measures.get("simulated_by", src.key),
        }
        self.store.finish(
            key,
            src.status,
            measures,
            message,
            0.0,
            0.0,
            failure=src.failure or "",
            started=src.started,  # a replay orders its trials by start: beside its source
            run_dir=src.run_dir,
        )
        self.reused += 1
        rec = self.store.get(key)
        self.copy_to_mirror()
        return rec  # type: ignore[return-value]

    def supersede(self, trials: dict[tuple[int, str], set[str]]) -> None:
        """Rows an earlier invocation claimed for these search or verification trials at
        other points (a replay that followed the store, or a changed optimiser) are never
        run: mark them so, lest they count as left to run. Every key this batch claimed
        is kept, whatever trial its row was first claimed for (a claim keeps the row's
        first trial number)."""
        batch = set().union(*trials.values()) if trials else set()
        n = sum(
            self.store.supersede(trial, phase, batch)
            for (trial, phase) in trials
            if phase in ("search", "verify")
        )
        if n and not self.quiet:
            self.progress.note(f"  {n} run(s) an earlier invocation claimed for these trials are superseded")

    def finish(self, key: str, result: dict[str, Any]) -> RunRecord:
        """Store a run's result (an :func:`execute_claimed` answer) and mirror the store."""
        self.store.finish(
            key,
            result["status"],
            result["measures"],
            result["message"],
            result["wall_s"],
            result["loop_s"],
            failure=result.get("failure", ""),
            worker=result.get("worker"),
            started=result.get("started"),
        )
        rec = self.store.get(key)
        self.copy_to_mirror(self._shared_bed(rec))
        return rec  # type: ignore[return-value]

    def _shared_bed(self, rec: RunRecord | None) -> set[str]:
        """The bed ``rec`` ran on, once a second finished run of the store stands on it:
        a bed that runs share (the sand bin's per seed, ucgul2020's validation bed) is
        worth its 10 MB in the mirror; a verification seed's own bed is never needed again."""
        bed = rec.measures.get("bed_id") if rec else None
        if not bed:
            return set()
        on_it = sum(1 for r in self.store.records() if r.measures.get("bed_id") == bed)
        return {bed} if on_it >= 2 else set()

    def copy_to_mirror(self, beds: set[str] | None = None) -> None:
        """The store and beds' records into the mirror folder, if one was given, and, if
        ``mirror_beds``, the ``beds`` packed (:meth:`_shared_bed`; None packs none). A
        copy that fails (a full or unmounted disk) is said once and never stops the
        campaign."""
        if self.mirror is None:
            return
        try:
            copy_campaign(self.out, self.mirror)
        except (OSError, sqlite3.Error, CalibError) as exc:
            self._say_once("store", f"could not copy the store to {self.mirror}: {exc}")
        if self.mirror_beds and beds:
            try:
                pack_campaign_beds(self.out, self.mirror, beds)
            except (OSError, lzma.LZMAError) as exc:
                self._say_once("beds", f"could not pack the beds into {self.mirror}: {exc}")

    def _say_once(self, what: str, text: str) -> None:
        if what not in self._mirror_failed and not self.quiet:
            self.progress.note(f"  {text} (the campaign goes on)")
        self._mirror_failed.add(what)

    def note_best(self, rec: RunRecord) -> None:
        """Best single-replicate objective so far, for the progress display."""
        if rec.phase == "validate":
            return
        same = [
            r
            for r in self.store.records()
            if same_point(r.params, rec.params) and r.replicate == rec.replicate
        ]
        v = target_values(same, self.doe.targets)
        if v is not None:
            obj = objective(v, self.doe.targets)
            if obj < self.best_seen:
                self.best_seen, self.best_values = obj, v

    def run(self, specs: list[RunSpec]) -> list[RunRecord]:
        """Run ``specs``, keeping their order; each result is stored the moment its
        simulation ends. A stop request or the walltime raises CampaignStopped once the
        started runs have ended; an error or Ctrl-C cancels the queued ones."""
        out: list[RunRecord | None] = [None] * len(specs)
        futures: dict[Any, tuple[int, str]] = {}
        running: dict[str, tuple[str, Path]] = {}
        own = self.executor is None
        ex = self.executor or LocalExecutor(self.jobs)
        stop = threading.Event()
        ticker = None
        if not self.quiet:
            ticker = threading.Thread(target=self._ticker, args=(running, stop), daemon=True)
            ticker.start()
        trials: dict[tuple[int, str], set[str]] = {}  # (trial, phase) -> the keys run for it
        batch: dict[str, int] = {}  # key -> the first spec of this batch that has it
        twins: list[tuple[int, int]] = []  # (spec, its earlier twin)
        shared: list[tuple[int, str, int]] = []  # (spec, its key, the spec of its deck twin)
        claimed: list[tuple[int, str, Any]] = []  # (spec, key, its job), to submit
        try:
            for i, spec in enumerate(specs):
                case = self.doe.case_for(spec.condition, spec.point, spec.replicate)
                key = run_key(case)
                trials.setdefault((spec.trial, spec.phase), set()).add(key)
                if key in batch:
                    # one case under two names (a validation condition equal to a fitted
                    # one): one simulation serves both, never two in one folder
                    twins.append((i, batch[key]))
                    continue
                batch[key] = i
                # a run with a result of its own keeps it; else its deck twin's may serve
                src_key = None if self._has_result(key) else self._deck_twin(spec, case)
                if src_key is not None:
                    src = self.store.get(src_key)
                    if src is not None and src.status in FINISHED:
                        out[i] = self.share(spec, key, src)
                        continue
                    if src_key in batch:  # its twin runs in this batch: given its result after
                        shared.append((i, key, batch[src_key]))
                        continue
                rec, job = self.claim(spec, case, key)
                if rec is not None:
                    out[i] = rec
                    self.note_best(rec)  # a resumed campaign's best includes its reused runs
                    continue
                key, run_job = job
                self.started += 1
                self.progress.started += 1
                running[key] = (f"{spec.condition} s{spec.replicate}", Path(run_job.run_dir))
                claimed.append((i, key, run_job))
            # a killed pass that goes on from its checkpoint first: its bed and half its
            # work are there, and a campaign cut again should not leave two half-done
            for i, key, run_job in sorted(claimed, key=lambda c: resume_share(Path(c[2].run_dir)) is None):
                futures[ex.submit(execute_claimed, str(self.store.path), key, run_job)] = (i, key)
            self.supersede(trials)
            not_started, too_late = 0, 0
            for f in ex.as_completed(list(futures)):
                i, key = futures[f]
                running.pop(key, None)
                result = _result_of(f)
                if result.get("status") == NOT_STARTED:  # a stop request: its row stays claimable
                    not_started += 1
                    too_late += result.get("reason") == WALLTIME
                    self.started -= 1
                    self.progress.started -= 1
                    continue
                out[i] = rec = self.finish(key, result)
                self._show(rec)
                self._count(rec)
            if not_started:
                self.store.set_meta("stopped_by", "request" if not_started > too_late else "walltime")
                raise stop_error(self.doe.name, self.store.path, not_started, too_late, self.walltime)
            for i, key, first in shared:
                src = out[first]
                if src is not None and src.status in FINISHED:
                    out[i] = self.share(specs[i], key, src)
                # else its twin errored or was lost: it runs again on resume, and this with it
            for i, first in twins:
                out[i] = out[first]
            self._check_failing_alike()
        except BaseException as exc:
            # an error or Ctrl-C mid-batch: the queued runs would still run, hours of them,
            # with nobody to store their results (their rows stay claimable)
            for f in futures:
                f.cancel()
            if isinstance(exc, KeyboardInterrupt):
                self._stop_running(ex)
                self._keep_finished(futures, out, ex if own else None)
                own = False  # _keep_finished shut the pool down already
            raise
        finally:
            stop.set()
            if ticker is not None:
                ticker.join()
            if own:
                ex.shutdown()
        return [r for r in out if r is not None]

    def _count(self, rec: RunRecord) -> None:
        if rec.status == RunState.COMPLETED:
            self.completed_here += 1
            return
        first = first_line(rec.message)
        if rec.status == RunState.FAILED:
            self.failures_here.append((rec.failure, first))
        elif rec.status in (RunState.ERRORED, RunState.LOST):
            # a full disk or a killed LIGGGHTS: no answer of the model, yet it ends a
            # run as surely, and would end every one of the budget alike
            self.failures_here.append((RunState(rec.status).value, first))
            if rec.phase != "validate":
                self.unresulted.append(rec)

    def _check_failing_alike(self) -> None:
        """Every run this invocation started failed (or errored, or was lost) the same way,
        ``SAME_FAILURE_STOP`` times or more (a LIGGGHTS that cannot start, a deck it
        refuses, a full disk): the rest of the budget would fail alike, hours of it.
        Stop, and say what to fix. The failed runs
        stay in the store as data; a fixed case makes new runs, and the same command resumes."""
        kinds = set(self.failures_here)
        if self.completed_here or len(self.failures_here) < SAME_FAILURE_STOP or len(kinds) != 1:
            return
        failure, message = kinds.pop()
        self.store.set_meta("stopped_by", FAILING)
        raise CampaignStopped(
            f"campaign {self.doe.name}: all {len(self.failures_here)} simulations it started failed the same "
            f"way ({failure}: {message}); the rest would too. Fix that (calib status {self.out} lists the runs, "
            "each run folder holds LIGGGHTS's log), then run the same command: it resumes",
            failing=True,
        )

    def _show(self, rec: RunRecord) -> None:
        """A finished run into the walltime's ratios, the best so far and the display."""
        if self.walltime:
            self.walltime.observe(rec)
        self.note_best(rec)
        if not self.quiet:
            # a validation run's line shows what it gave on its own targets too
            shown = self.doe.targets + self.doe.validation_targets
            self.progress.update(self.store.finished_count(), rec, self.best_values, self.reused, shown)

    def _keep_finished(
        self, futures: dict[Any, tuple[int, str]], out: list[RunRecord | None], own: LocalExecutor | None
    ) -> None:
        """After Ctrl-C: the runs that finished but were not yet stored (one still measuring
        its dumps as the stop came, or one next in line) are stored, not run again whole
        on resume; the stopped ones (errored) stay claimable. ``own``: this batch's pool,
        waited for first (it stops what started late)."""
        if own is not None:
            own.shutdown()
        for f, (i, key) in futures.items():
            if out[i] is None and f.done() and not f.cancelled():
                result = _result_of(f)
                if result.get("status") in FINISHED:
                    out[i] = self.finish(key, result)

    def _stop_running(self, ex: Any) -> None:
        """After Ctrl-C: the running simulations, out of the terminal's reach (or on Dask
        workers), would hold the exit for as long again; stopped, they go on from their
        checkpoints on resume."""
        if not hasattr(ex, "stop_running"):
            return
        n = ex.stop_running()
        if n and not self.quiet:
            self.progress.note(
                f"  interrupted: {n} running simulation(s) stopped (their checkpoints are kept); "
                "the same calib run command resumes the campaign"
            )

    def _ticker(self, running: dict[str, tuple[str, Path]], stop: threading.Event) -> None:
        while not stop.wait(self.progress.tick_s):
            self.progress.tick(dict(running))


def first_line(message: str | None, default: str = "") -> str:
    """A run's message as one line: its first (LIGGGHTS's ERROR line, a Python error)."""
    return next(iter((message or "").strip().splitlines()), default)


def _result_of(future: Any) -> dict[str, Any]:
    """A future's run result; a worker lost after its retries is data, not a crash."""
    try:
        return future.result()
    except Exception as exc:
        return {
            "status": RunState.LOST.value,
            "measures": {},
            "message": f"worker lost: {exc}",
            "wall_s": 0.0,
            "loop_s": 0.0,
        }
