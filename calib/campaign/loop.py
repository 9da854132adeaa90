"""The campaign loop: design, then ask -> run -> tell until declared or out of budget,
then the validation at the chosen point (the package docstring says what persists)."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from calib.beds import bed_made
from calib.best import declaration_json, write_best
from calib.campaign.batch import BatchRunner, first_line
from calib.campaign.checks import (
    case_changes,
    check_bed_base,
    check_campaign,
    check_same_campaign,
    doe_digest,
    is_answered,
    is_concluded,
    unreproduced_conditions,
)
from calib.campaign.copy import check_not_behind, restore_beds, restore_from_mirror
from calib.campaign.lock import folder_lock
from calib.campaign.replay import best_observed, replayed, stored_trials, target_values
from calib.campaign.specs import CampaignResult, Point, RunSpec, SeedPlan
from calib.campaign.walltime import Walltime
from calib.designs import make_design
from calib.doe import Doe
from calib.errors import CampaignStopped
from calib.executors import clear_stop
from calib.identity import run_key
from calib.objectives import objective
from calib.optimisers import Declaration, make_optimiser
from calib.progress import CampaignProgress
from calib.simulation import relative_cost
from calib.space import SEARCH_SEED0, VALIDATION_SEED0, point_text, same_point
from calib.store import FINISHED, STORE_FILE, CampaignState, RunRecord, RunState, Store

#: the ``stopped_by`` of a campaign interrupted (Ctrl-C, or SIGTERM: calib stop --now)
INTERRUPTED = "interrupt"
#: the ``stopped_by`` of a campaign whose search or validation left runs without a result
UNRUN = "unrun"


class Campaign:
    """A doe.yaml bound to an output folder (its store, runs, beds and report)."""

    def __init__(
        self,
        doe: Doe,
        out_dir: Path,
        jobs: int | None = None,
        quiet: bool = False,
        executor: Any = None,
        walltime_s: float | None = None,
        walltime_from: float | None = None,
        walltime_until: float | None = None,
        mirror: Path | None = None,
        mirror_beds: bool = False,
        retry_timeouts: bool = False,
        command: str | None = None,
        shared_folder: bool = False,
    ):
        """``walltime_s``: start no run whose estimate would end after that many seconds,
        counted from ``walltime_from`` (epoch s; default: when :meth:`run` starts);
        ``walltime_until`` (epoch s) instead: none that would end after that deadline.
        ``mirror``: a folder that gets a copy of the store and the beds' records after
        every finished run (:func:`calib.campaign.copy.copy_campaign`); a folder without
        a store first takes the mirror's, and beds the mirror holds packed are unpacked,
        not poured again. ``mirror_beds``: the mirror also gets each made bed, packed
        (:func:`calib.beds.pack_beds`). ``retry_timeouts``: runs that failed on their
        timeout run again (:meth:`calib.store.Store.retry_timeouts`). ``command``: the
        command line that runs it, kept in the store for ``calib status``'s "to go on".
        ``shared_folder``: the folder's store serves several derived campaigns (a
        diagnosis's cache of runs by key), so another name in it is no mistake."""
        self.doe = doe
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.mirror = Path(mirror) if mirror is not None else None
        # a folder without a store beside a mirror with one: resume from it
        self.restored = self.mirror is not None and restore_from_mirror(self.out, self.mirror)
        self.unpacked, self.unpack_failed = restore_beds(self.out, self.mirror) if self.mirror else ([], {})
        self.store = Store(self.out / STORE_FILE)
        self.retry_timeouts = retry_timeouts
        self.command = command
        self.shared_folder = shared_folder
        self.jobs = jobs or doe.jobs
        self.quiet = quiet
        self.progress = CampaignProgress(doe.budget)
        self.walltime = None
        if walltime_until is not None:
            now = walltime_from if walltime_from is not None else time.time()
            self.walltime = Walltime(max(0.0, walltime_until - now), doe, self.out, now, deadline=True)
        elif walltime_s is not None:
            self.walltime = Walltime(walltime_s, doe, self.out, walltime_from)
        # executor None: a local thread pool of `jobs` per batch
        self.batches = BatchRunner(
            doe,
            self.out,
            self.store,
            self.progress,
            self.jobs,
            executor=executor,
            walltime=self.walltime,
            mirror=self.mirror,
            mirror_beds=mirror_beds,
            quiet=quiet,
        )

    # ------------------------------------------------------------- the runs

    @property
    def started(self) -> int:
        """Simulations this invocation started (reused runs not counted)."""
        return self.batches.started

    @property
    def reused(self) -> int:
        """Runs found finished (or claimed by another invocation) in the store."""
        return self.batches.reused

    def run_specs(self, specs: list[RunSpec]) -> list[RunRecord]:
        """Run specs in order (:meth:`calib.campaign.batch.BatchRunner.run`)."""
        return self.batches.run(specs)

    def _copy_to_mirror(self) -> None:
        self.batches.copy_to_mirror()

    def _note(self, text: str) -> None:
        if not self.quiet:
            self.progress.note(text)

    # ------------------------------------------------------------- the loop

    def _specs(
        self, point: Point, replicates: list[int], phase: str, trial: int, conditions: list[str] | None = None
    ) -> list[RunSpec]:
        conds = conditions or list(self.doe.conditions)
        return [RunSpec(point, c, r, phase, trial) for r in replicates for c in conds]

    def run(self) -> CampaignResult:
        """Design, then ask/run/tell until declared or out of budget, then record the
        result (best.yaml, best_case.yaml, the store's meta). One invocation at a time
        per folder (:func:`calib.campaign.lock.folder_lock`)."""
        with folder_lock(self.out):
            return self._run()

    def _run(self) -> CampaignResult:
        doe = self.doe
        check_campaign(doe)  # a mesh that does not fit fails here, before any budget is spent
        if self.batches.executor is None:
            # every run would error: say so once, before any budget is spent
            from calib.runner import liggghts_executable

            liggghts_executable()
        self._open_store()
        if is_concluded(self.store, doe):
            return self._finished_already()
        clear_stop(self.out)  # `calib run` asks to run: a request left by a crashed run is void
        if self.walltime:
            self.walltime.start(self.store.records())
        if is_answered(self.store, doe):
            return self._validate_answer()
        opt = self._optimiser()
        # an earlier run's verdict no longer stands while this one runs (its doe may have
        # changed, e.g. a tighter margin); a stopped campaign then reads as unfinished
        self.store.set_meta("declared", None)
        self.store.set_meta("best_point", None)
        self.store.set_meta("concluded", None)
        self.store.set_meta("answered", None)
        self.store.set_meta("out_of_reach", None)
        plan = SeedPlan(doe.budget, len(doe.conditions))
        with self._running():
            best_obj = min(self._design_phase(opt, plan), self._search_phase(opt, plan))
            self._check_search_resulted()
            if opt.declared is None and doe.optimiser["kind"] == "surrogate":
                opt.ask(0)  # let the model state its best guess for the record
            self._record_answer(opt, best_obj)
            return self._close()

    def _open_store(self) -> None:
        """Take the folder's store for this doe: refuse another campaign's, run timeouts
        again if asked, say what changed in the case since its runs, and record what this
        campaign is (its doe, command, case and targets) for reports and ``calib status``."""
        doe, st = self.doe, self.store
        if self.restored:
            self._note(
                f"{self.out} had no store: resuming from the mirror's ({self.mirror / STORE_FILE}, "
                f"{st.finished_count()} finished runs)"
            )
        if self.unpacked:
            self._note(f"{len(self.unpacked)} bed(s) unpacked from {self.mirror / 'beds'}: not poured again")
        for bid, why in self.unpack_failed.items():
            self._note(
                f"bed {bid} in {self.mirror / 'beds'} could not be unpacked ({why}): it is poured again"
            )
        if not self.shared_folder:  # before anything is written to another campaign's store
            check_same_campaign(st.get_meta("doe"), doe, self.out)
        if self.mirror is not None and not self.restored:
            # said now, not at the first copy hours later: the mirror went on elsewhere
            check_not_behind(self.out, self.mirror)
        if self.retry_timeouts:  # after the restore: the mirror's timeouts count too
            self._note(f"{st.retry_timeouts()} run(s) that failed on their timeout will run again")
        if st.finished_count() and not self.shared_folder:
            check_bed_base(st.get_meta("case"), doe, self.out)
        changed = case_changes(st.get_meta("case"), doe.case.data)
        if changed and st.finished_count() and not self.shared_folder:
            # a forgotten --params-from or --set: hours of runs made anew, silently
            self._note(
                f"campaign {doe.name}: the case differs from the one this store last ran ("
                + "; ".join(changed)
                + "): runs made with the old one are not reused; if that is not meant, give the "
                "command its earlier --params-from or --set (calib status shows the last command)"
            )
        if not changed and st.finished_count() and not self.shared_folder:
            # hours of finished passes would run again without a word (seen on a new machine)
            lost = unreproduced_conditions(st, doe)
            if lost:
                self._note(
                    f"campaign {doe.name}: the store's finished runs of {', '.join(lost)} are not "
                    "reused: the base case is the same, but their condition, point and seed now render "
                    "under another key (other decks or meshes: a changed condition, another calib, "
                    "LIGGGHTS build or machine; docs/runs.md); calib run --dry-run says what is left"
                )
        # what this doe is (its file and name count for no answer's digest, so they may
        # have changed since the answer): a report and `calib status` read them
        # the searched ranges too: a comparison tells a value at an end of its range from
        # the store alone, whatever became of the doe file since
        searched = [q.range_record() for q in doe.parameters]
        st.set_meta("doe", {"name": doe.name, "source": str(doe.source), "parameters": searched})
        if self.command:
            st.set_meta("command", self.command)
        # the resolved case, so that a report rebuilt from the store alone can say what ran
        st.set_meta("case", doe.case.data)
        # conditions that take an earlier one's run (BatchRunner.share): `calib status`
        # does not price their rows left
        st.set_meta("deck_twins", self.batches.twins)
        # what the runs are held against, for `calib status` to show beside the latest runs
        st.set_meta(
            "targets",
            [
                {"measure": t.measure, "condition": t.condition, "mean": t.mean, "sd": t.sd}
                for t in (*doe.targets, *doe.validation_targets)
            ],
        )

    @contextmanager
    def _running(self) -> Iterator[None]:
        """The store reads ``running`` while its runs go on; a stop (request or walltime)
        leaves it ``stopped``, copied to the mirror."""
        self.store.set_meta("stopped_by", None)
        self.store.set_state(CampaignState.RUNNING)
        if not self.quiet:
            # a bin test's first runs pour its bed, unless an earlier invocation did
            made = (self.out / "beds").glob("*/")
            pour = self.doe.case.test != "angle_of_repose" and not any(bed_made(b) for b in made)
            self.progress.start(
                self.doe.name,
                self.jobs,
                self.store.finished_count(),
                self.out,
                pour,
                self.doe.validation_runs(),
            )
        try:
            yield
        except CampaignStopped:
            self.store.set_state(CampaignState.STOPPED)
            self._copy_to_mirror()
            raise
        except KeyboardInterrupt:
            # Ctrl-C, or SIGTERM under calib run (calib stop --now, a batch system's end):
            # the running simulations were stopped with their checkpoints kept
            self.store.set_state(CampaignState.STOPPED)
            self.store.set_meta("stopped_by", INTERRUPTED)
            self._copy_to_mirror()
            raise
        finally:
            if not self.quiet:
                self.progress.close()
            clear_stop(self.out)  # the request was for this invocation, not the next

    def _validate_answer(self) -> CampaignResult:
        """Resume a campaign whose search answered this doe (:func:`is_answered`) and
        whose validation was cut short: the stored answer is validated on, and the
        optimiser is not replayed (a replay could run errored search runs again or, with
        an optimiser changed since, choose another point and orphan the validation)."""
        if not self.quiet:
            self.progress.note(
                f"campaign {self.doe.name}: its search answered already "
                f"({point_text(self.store.get_meta('best_point') or {})}): the validation goes on"
            )
        with self._running():
            return self._close()

    def _optimiser(self) -> Any:
        doe, cfg = self.doe, self.doe.optimiser
        opt = make_optimiser(
            cfg["kind"],
            doe.parameters,
            doe.targets,
            doe.tolerance,
            cfg["replicates"],
            cfg["verify_replicates"],
            cfg["seed"],
            cfg.get("settings"),
            cfg.get("max_verify_replicates", 0),
        )
        if hasattr(opt, "cost"):
            opt.cost = self._cost
        if hasattr(opt, "search_beds"):
            opt.search_beds = doe.search_beds()
        return opt

    def _cost(self, point: Point) -> float:
        """A run's relative cost at ``point``, on the first target's condition."""
        return relative_cost(self.doe.case_for(self.doe.targets[0].condition, point, SEARCH_SEED0))

    def _tell(
        self, opt: Any, point: Point, recs: list[RunRecord], reps: list[int], feed: bool = True
    ) -> float:
        """Tell the optimiser each replicate's target values at ``point`` (if ``feed``);
        return the best single-replicate objective among them."""
        best = math.inf
        for r in reps:
            v = target_values(
                [x for x in recs if x.replicate == r and same_point(x.params, point)], self.doe.targets
            )
            if feed:
                opt.tell(point, v, bed=r)  # on a bin test a seed is a bed
            if v is not None:
                best = min(best, objective(v, self.doe.targets))
        return best

    def _design_phase(self, opt: Any, plan: SeedPlan) -> float:
        """The design's points as one batch, as many as the budget holds; the surrogate
        learns from them, the other optimisers start from their own points."""
        doe = self.doe
        d = doe.design
        points = make_design(d["kind"], doe.parameters, d["runs"], d["levels"], d["table"], d["seed"])
        specs, batch = [], []
        for pt in points:
            rs = plan.seeds(pt, doe.optimiser["replicates"], "design", partial=False)
            if not rs:
                break
            specs += self._specs(pt, rs, "design", plan.next_trial())
            batch.append((pt, rs))
        recs = self.run_specs(specs)
        feed = doe.optimiser["kind"] == "surrogate"
        return min([self._tell(opt, pt, recs, rs, feed) for pt, rs in batch], default=math.inf)

    def _search_phase(self, opt: Any, plan: SeedPlan) -> float:
        """Ask / run / tell until the optimiser declares, stops asking or the budget ends."""
        best = math.inf
        size = self.doe.optimiser["batch"] or self.jobs
        stored = stored_trials(self.store.records())
        while plan.budget_left > 0 and opt.declared is None:
            specs, batch = [], []
            for a in opt.ask(size):
                a = replayed(opt, a, stored, plan.trial, self._note)
                rs = plan.seeds(a.point, a.replicates, a.phase, partial=True)
                if rs:
                    specs += self._specs(a.point, rs, a.phase, plan.next_trial())
                    batch.append((a.point, rs))
            if not specs:
                break
            recs = self.run_specs(specs)
            best = min([best, *(self._tell(opt, pt, recs, rs) for pt, rs in batch)])
        return best

    def _check_search_resulted(self) -> None:
        """A design, search or verification run of this invocation that errored or was
        lost (a LIGGGHTS killed from outside, a full disk, a dead worker) is no answer of
        the model, though the optimiser took it as a failed point: the campaign stops
        instead of concluding on it, and the same command runs it again and searches on
        from its result."""
        unrun = list({r.key: r for r in self.batches.unresulted}.values())
        if not unrun:
            return
        self.store.set_meta("stopped_by", UNRUN)
        raise CampaignStopped(
            f"campaign {self.doe.name}: {len(unrun)} run(s) of its search ended without a result ("
            + "; ".join(
                f"{r.condition} s{r.replicate}: {RunState(r.status).value}: {first_line(r.message, 'no message')}"
                for r in unrun[:3]
            )
            + "), so it is not concluded on them. Run the same command again: it runs them and "
            f"searches on from their results (calib status {self.out} lists them)",
            unrun=True,
        )

    def _record_answer(self, opt: Any, best_obj: float) -> None:
        """The search's answer into the store's meta, before any validation run: what
        :meth:`_close` reads, now or in a resumed campaign (``answered``)."""
        declared = opt.declared
        # undeclared: the surrogate's own choice among the runs (its model averages the
        # noise), else the run point with the best replicate-mean objective
        best_point = (
            declared.point
            if declared
            else opt.best_guess() or best_observed(self.store.records(), self.doe.targets)
        )
        self.store.set_meta("declared", declaration_json(declared) if declared else None)
        self.store.set_meta("out_of_reach", getattr(opt, "out_of_reach", None))
        self.store.set_meta("best_point", best_point)
        self.store.set_meta("optimiser_history", getattr(opt, "history", []))
        self.store.set_meta("verifications", getattr(opt, "verifications", []))
        self.store.set_meta("answered", {"doe": doe_digest(self.doe), "best_obj": best_obj})
        # now, not after the first validation run: a machine lost meanwhile would take the
        # answer with it (the search would replay, and a report would show none)
        self._copy_to_mirror()

    def _close(self) -> CampaignResult:
        """Validate the stored answer, write best.yaml and conclude the campaign."""
        doe, st = self.doe, self.store
        declared, best_point, reach = self._stored_answer()
        best_obj = (st.get_meta("answered") or {}).get("best_obj", math.nan)
        validated: list[RunRecord] = []
        if best_point is not None and (doe.validation_conditions or doe.validation_targets):
            validated = self.validate(best_point)  # hours of runs: the campaign still reads as running
        write_best(self.store, doe, self.out, best_point, declared, reach)
        unrun = list({r.key: r for r in validated if r.status not in FINISHED}.values())  # twins once
        if unrun:
            # an errored or lost run is no result: the campaign is not finished, and the
            # next `calib run` validates on from its answer and runs just those
            self.store.set_state(CampaignState.STOPPED)
            self.store.set_meta("stopped_by", UNRUN)
            if not self.quiet:
                self.progress.note(
                    f"  {len(unrun)} validation run(s) ended without a result ("
                    + ", ".join(f"{r.condition} s{r.replicate}: {r.status}" for r in unrun[:3])
                    + "): run the same command again to run them"
                )
        else:
            self.store.set_state(CampaignState.FINISHED)
            # the question and engine this answer is for: the same again is not searched anew
            self.store.set_meta("concluded", {"doe": doe_digest(doe), "at": time.strftime("%Y-%m-%d %H:%M")})
        # claims an earlier invocation left for search trials this answer did not need
        self.store.supersede(None, ("search", "verify"))
        self._copy_to_mirror()
        return CampaignResult(
            self.out,
            self.started,
            self.store.count(),
            declared,
            best_point,
            best_obj,
            self.store.records(),
            reach,
        )

    def _stored_answer(self) -> tuple[Declaration | None, Point | None, Any]:
        """(declaration, best point, out-of-reach record) as :meth:`_record_answer` stored them."""
        d = self.store.get_meta("declared")
        reach = self.store.get_meta("out_of_reach")
        return (Declaration(**d) if d else None), self.store.get_meta("best_point"), reach

    def _finished_already(self) -> CampaignResult:
        """The stored answer of a campaign that finished with this doe and engine
        (:func:`doe_digest`): nothing runs and the optimiser is not replayed (a changed
        optimiser would otherwise search a finished campaign again). best.yaml and its
        companions are written again from the store."""
        st = self.store
        st.supersede(None, ("search", "verify"))  # claims left by a replay before the conclusion was kept
        declared, best_point, reach = self._stored_answer()
        write_best(st, self.doe, self.out, best_point, declared, reach)
        self._copy_to_mirror()
        if not self.quiet:
            self.progress.note(
                f"campaign {self.doe.name} finished already with this doe and engine ({self.out}): "
                "nothing to run; a changed doe (budget, targets, settings) searches again"
            )
        return CampaignResult(self.out, 0, st.count(), declared, best_point, math.nan, st.records(), reach)

    def validate(self, point: Point) -> list[RunRecord]:
        """Run the calibrated point on the validation conditions (not used for fitting)."""
        # the fitted conditions too, at the same fresh seeds: a Table 4 of every condition
        # (Doe.validation_runs counts them)
        conds = list(self.doe.conditions) + list(self.doe.validation_conditions)
        reps = list(range(VALIDATION_SEED0, VALIDATION_SEED0 + self.doe.validation_replicates))
        specs = [RunSpec(point, c, r, "validate", -1) for r in reps for c in conds]
        self.progress.budget = self.store.finished_count() + len(self._unfinished_keys(specs))
        return self.run_specs(specs)

    def _unfinished_keys(self, specs: list[RunSpec]) -> set[str]:
        """The run keys of ``specs`` with no finished row (twins once): what is left to run."""
        keys = {run_key(self.doe.case_for(s.condition, s.point, s.replicate)) for s in specs}
        return {k for k in keys if (r := self.store.get(k)) is None or r.status not in FINISHED}


def run_campaign(doe: Doe, out_dir: Path, **options: Any) -> CampaignResult:
    """Library entry point of ``calib run``: :class:`Campaign` with ``options`` (``jobs``,
    ``quiet``, ``executor``, e.g. a DaskExecutor, ``walltime_s`` and ``walltime_from``, or
    ``walltime_until``),
    run. With a walltime, no run starts whose estimate would end after it: the campaign
    then stops (CampaignStopped) and resumes on the next call."""
    return Campaign(doe, out_dir, **options).run()
