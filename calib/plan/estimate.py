"""The plan's numbers: the runs a doe can still start and their prices (no simulation runs)."""

from __future__ import annotations

import dataclasses
import itertools
import statistics
import tempfile
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from calib.beds import bed_made, bed_packed, copy_bed_records
from calib.campaign import Campaign, check_campaign, is_answered, is_concluded
from calib.campaign.checks import case_changes, check_same_campaign
from calib.checkpoint import resume_share
from calib.cost import (
    CostSettings,
    bed_estimate,
    case_key,
    reusable_records,
    run_estimate_min,
    timed_out,
    wall_ratios,
)
from calib.designs import make_design
from calib.doe import Doe
from calib.errors import CampaignStopped
from calib.executors import NOT_STARTED
from calib.runner import liggghts_executable
from calib.simulation import deck_twins, relative_cost
from calib.space import SEARCH_SEED0, VALIDATION_SEED0, VERIFY_SEED0, point_key
from calib.store import STORE_FILE, RunRecord, RunState, Store, check_store_file, copy_store


@dataclass(frozen=True)
class RunCost:
    """One condition's run priced at two points (minutes of one core, by the deck
    estimate, before any scaling): the box's cheapest and dearest corner, or twice the
    chosen point."""

    condition: str
    low_min: float
    high_min: float
    low_point: dict[str, Any]
    high_point: dict[str, Any]


@dataclass(frozen=True)
class CampaignPlan:
    """What :func:`campaign_plan` found. Run counts are simulations; times are minutes of
    one core by the deck estimate, unscaled (:attr:`left_min` scales them)."""

    name: str
    source: Path
    budget: int  # design, search and verification seeds together
    design_runs: int  # the design's points x conditions x replicates (as the budget holds)
    searches: bool  # the optimiser asks after the design
    validation_runs: int  # every condition at the chosen point, after the budget
    fitting: tuple[RunCost, ...]  # a search run of each fitting condition, over the box
    validation: tuple[RunCost, ...]  # a validation run of each condition
    stored: int  # finished rows in the store
    reusable: int  # of them, the ones whose key this doe still makes
    reusable_in_budget: int  # of those, this design's runs and the search's (the replay asks them)
    retried: int  # stored runs that failed on their timeout and run again (--retry-timeouts)
    declared: bool  # the store's search has declared: no search run is left
    design_left: int  # design runs whose keys the store lacks
    design_left_min: float  # their estimates, each at its own point
    validation_left: int
    beds_left: int  # beds still to pour for the runs left
    beds_left_min: float  # their estimates
    scale: float | None = None  # median of (wall time / deck estimate) over the stored runs
    scale_range: tuple[float, float] | None = None
    scale_runs: int = 0
    next: tuple[NextRun, ...] = ()  # what a resumed campaign starts first (next_runs)
    # the fitting conditions' runs, then the validation's, priced at the next search point
    at_next: tuple[RunCost, ...] = ()
    concluded: bool = False  # finished with this doe and engine: calib run runs nothing
    # next runs that go on from a checkpoint of a killed attempt: their shares done, and
    # the deck minutes (unscaled) those checkpoints hold, taken off what is left
    resumable: tuple[float, ...] = ()
    resumed_min: float = 0.0
    # how the doe's case differs from the one the store last ran (campaign.checks.case_changes)
    case_changes: tuple[str, ...] = ()
    # runs left whose condition has an earlier one's decks (simulation.deck_twins): they
    # get that run's result and are not among the runs left, nor priced
    shared_left: int = 0
    # the store's search answered this doe (declared, out of reach or its budget spent):
    # what is left is its validation
    answered: bool = False

    @property
    def budget_left(self) -> int:
        """Runs of the budget not yet in the store: the replay re-asks the stored runs of
        this design and of the search, not those of a design since changed."""
        return max(0, self.budget - self.reusable_in_budget)

    @property
    def search_left(self) -> int:
        """Search and verification runs the budget still holds, in whole seeds (each
        seed runs every fitting condition)."""
        if not self.searches or self.declared or self.answered or self.concluded:
            return 0
        n = max(0, self.budget_left - self.design_left)
        # a store with rows off the replay's path (earlier rules) undercounts what is left:
        # the replay's own next batch is the floor
        asked = sum(r.phase in ("search", "verify") for r in self.next)
        return max(n - n % max(1, len(self.fitting)), asked)

    @property
    def left_min(self) -> tuple[float, float]:
        """What is left to run, in minutes of one core, scaled by :attr:`scale`: every
        search run at the box's cheapest corner, and at its dearest."""
        lo = self._left([c.low_min for c in self.fitting], [c.low_min for c in self.validation])
        hi = self._left([c.high_min for c in self.fitting], [c.high_min for c in self.validation])
        return lo, hi

    @property
    def left_at_next_min(self) -> float | None:
        """What is left, scaled, with every search run at the point the search asks next
        and the validation there too (unless a point is declared): where the search is,
        not the box's ends. None when no search run is next."""
        if not self.at_next:
            return None
        fit = [c.low_min for c in self.at_next[: len(self.fitting)]]
        return self._left(fit, [c.low_min for c in self.at_next[len(self.fitting) :]])

    def _left(self, search_min: list[float], validation_min: list[float]) -> float:
        """Minutes left (scaled) with one search run of each fitting condition taking
        ``search_min`` and one validation run of each condition ``validation_min``."""
        seeds = self.search_left / max(1, len(self.fitting))
        total = self.design_left_min + seeds * sum(search_min) + self.beds_left_min - self.resumed_min
        if self.validation_left and validation_min:
            rounds = self.validation_runs / len(validation_min)  # seeds of each condition
            total += self.validation_left / self.validation_runs * rounds * sum(validation_min)
        return max(0.0, total) * self.applied_scale

    @property
    def applied_scale(self) -> float:
        """The factor the deck estimates are scaled by: what the stored runs took against
        theirs, or, before any, the ratio a walltime assumes (:class:`calib.cost.CostSettings`)."""
        return self.scale if self.scale is not None else CostSettings().unmeasured_ratio

    @property
    def runs_left(self) -> int:
        return self.design_left + self.search_left + self.validation_left


def _corners(doe: Doe) -> list[dict[str, Any]]:
    """The corners of the parameter box (a discrete parameter's first and last level)."""
    ends = [(p.levels[0], p.levels[-1]) if p.discrete else tuple(p.bounds) for p in doe.parameters]
    return [dict(zip([p.name for p in doe.parameters], c, strict=True)) for c in itertools.product(*ends)]


def _mid(doe: Doe) -> dict[str, Any]:
    return {p.name: p.from_unit(0.5) for p in doe.parameters}


def _run_cost(doe: Doe, condition: str, points: list[dict[str, Any]]) -> RunCost:
    # the time step and particle count decide the cost; render only the two extreme decks
    by_cost = sorted(points, key=lambda pt: relative_cost(doe.case_for(condition, pt, SEARCH_SEED0)))
    lo, hi = by_cost[0], by_cost[-1]
    return RunCost(
        condition, run_estimate_min(doe, condition, lo), run_estimate_min(doe, condition, hi), lo, hi
    )


@dataclass(frozen=True)
class _StoreRead:
    records: list[RunRecord]  # the finished rows
    declared: dict[str, Any] | None  # the declared point
    concluded: bool  # it finished with this doe and engine
    case_changes: tuple[str, ...]  # how the doe's case differs from the one it last ran
    answered: bool = False  # its search answered this doe (campaign.checks.is_answered)


def _read_store(db: Path, doe: Doe, shared_folder: bool = False) -> _StoreRead:
    """What the plan needs of store ``db`` (:class:`_StoreRead`), read from a scratch copy
    (brought up to date there if the store is older than this calib): the real one is
    only read. Raises CalibError, as ``calib run`` would, when it is another campaign's.
    ``shared_folder``: the store serves several derived campaigns (a diagnosis's cache),
    so only its runs count: its name, case and answer are another campaign's."""
    with tempfile.TemporaryDirectory(prefix="calib-plan-") as tmp:
        copy_store(db, Path(tmp) / STORE_FILE)
        st = Store(Path(tmp) / STORE_FILE)
        if shared_folder:
            return _StoreRead(st.records(), None, False, ())
        check_same_campaign(st.get_meta("doe"), doe, db.parent)
        recs = st.records()
        changes = case_changes(st.get_meta("case"), doe.case.data) if recs else []
        return _StoreRead(
            recs,
            (st.get_meta("declared") or {}).get("point"),
            is_concluded(st, doe),
            tuple(changes),
            is_answered(st, doe),
        )


def _resumable(doe: Doe, out: Path, upcoming: tuple[NextRun, ...]) -> tuple[tuple[float, ...], float]:
    """The shares done of the next runs that would go on from a checkpoint (their run
    folders under ``out``), and the deck minutes those shares hold (unscaled)."""
    shares, saved = [], 0.0
    for r in upcoming:
        share = resume_share(Path(out) / "runs" / case_key(doe, r.condition, r.point, r.replicate))
        if share:
            shares.append(share)
            saved += share * run_estimate_min(doe, r.condition, r.point, r.replicate)
    return tuple(shares), saved


def _design_runs(doe: Doe) -> list[tuple[dict[str, Any], str, int]]:
    """(point, condition, seed) of each design run the budget holds, with the seeds the
    campaign gives them (a repeated point gets fresh ones)."""
    d = doe.design
    points = make_design(d["kind"], doe.parameters, d["runs"], d["levels"], d["table"], d["seed"])
    reps = doe.optimiser["replicates"]
    per_point = len(doe.conditions) * reps
    seed_next: dict[str, int] = {}
    runs = []
    for pt in points[: doe.budget // per_point if per_point else 0]:
        first = seed_next.get(point_key(pt), SEARCH_SEED0)
        seed_next[point_key(pt)] = first + reps
        runs += [(pt, c, s) for s in range(first, first + reps) for c in doe.conditions]
    return runs


def _beds(doe: Doe, runs: list[tuple[dict[str, Any], str, int]], folders: list[Path]) -> tuple[int, float]:
    """How many beds ``runs`` (point, condition, seed) need that no campaign folder of
    ``folders`` has made or holds packed (a mirror's, unpacked on resume), and their
    estimate (min): a bed per seed and bed-level condition."""
    beds: dict[str, float] = {}
    for pt, c, seed in runs:
        bed = bed_estimate(doe, c, pt, seed)
        if bed is None:
            continue
        bid, minutes = bed
        if bid not in beds and not any(
            bed_made(f / "beds" / bid) or bed_packed(f / "beds" / bid) for f in folders
        ):
            beds[bid] = minutes
    return len(beds), sum(beds.values())


class _NotStarted:
    """An executor that starts nothing: each job answers as if a stop request came first,
    so its row stays claimed and the campaign stops. ``keys``: the runs submitted, in order."""

    def __init__(self) -> None:
        self.keys: list[str] = []

    def submit(self, fn: Any, *args: Any, **kwargs: Any) -> Future:
        self.keys.append(args[1])  # execute_claimed(store_path, key, job)
        f: Future = Future()
        f.set_result({"status": NOT_STARTED})
        return f

    def as_completed(self, futures: list[Future]) -> Any:
        return iter(list(futures))

    def shutdown(self) -> None:
        pass


@dataclass(frozen=True)
class NextRun:
    """A run the campaign would start next: its phase, condition, seed and point."""

    phase: str
    condition: str
    replicate: int
    point: dict[str, Any]
    running: bool = False  # the real store holds it as running (a live campaign's, or a killed one's)


def next_runs(
    doe: Doe, out: Path, jobs: int | None = None, retry_timeouts: bool = False, shared_folder: bool = False
) -> list[NextRun]:
    """What ``calib run doe --out out --jobs jobs`` would start first, found by replaying
    the campaign on a scratch copy of its store (and its beds' records) with an executor
    that starts nothing: the stored runs are reused as on a resume, and the first batch
    of new ones is claimed and left. The real store is only read. Asks depend on
    ``jobs`` (a batch holds that many points), so give the one the campaign runs with."""
    with tempfile.TemporaryDirectory(prefix="calib-plan-") as tmp:
        scratch = Path(tmp)
        running: set[str] = set()  # the rows the real store holds as running
        if (Path(out) / STORE_FILE).is_file():
            copy_store(Path(out) / STORE_FILE, scratch / STORE_FILE)
            copied = Store(scratch / STORE_FILE)  # an older store is migrated here, not in place
            running = {r.key for r in copied.records(finished_only=False) if r.status == RunState.RUNNING}
            if retry_timeouts:
                copied.retry_timeouts()
        copy_bed_records(Path(out) / "beds", scratch / "beds")
        starts = _NotStarted()
        camp = Campaign(
            dataclasses.replace(doe, preflighted=True),
            scratch,
            jobs=jobs,
            quiet=True,
            executor=starts,
            shared_folder=shared_folder,
        )
        try:
            camp.run()
        except CampaignStopped:
            pass
        # the runs this replay would start; rows an older invocation claimed and left
        # (of keys no longer asked) are not among them
        rows = {r.key: r for r in camp.store.records(finished_only=False)}
        return [
            NextRun(r.phase, r.condition, r.replicate, dict(r.params), r.key in running)
            for r in (rows[k] for k in dict.fromkeys(starts.keys) if k in rows)
        ]


def planned_folder(folder: Path, mirror: Path | None) -> Path:
    """The folder whose store a plan prices: ``folder``'s, or, where it has none, its
    mirror's (a new machine: the campaign would resume from that one)."""
    if mirror is not None and not (Path(folder) / STORE_FILE).is_file():
        return Path(mirror)
    return Path(folder)


def campaign_plan(
    doe: Doe,
    out: Path | None = None,
    retry_timeouts: bool = False,
    jobs: int | None = None,
    mirror: Path | None = None,
    shared_folder: bool = False,
) -> CampaignPlan:
    """The simulations ``doe`` can still start and their cost by deck estimate; with
    ``out`` (a campaign folder), less the runs its store would reuse, and scaled by what
    they took, and with the first runs a resume would start (:func:`next_runs`, with
    ``jobs`` at once). Beds ``out`` or ``mirror`` hold (made, or packed) are not priced.
    ``shared_folder``: ``out``'s store serves several derived campaigns (a diagnosis's
    cache), as :class:`calib.campaign.Campaign`'s does. Raises ConfigError where ``calib
    run`` would stop before its first simulation."""
    check_campaign(doe)
    liggghts_executable()  # as calib run: without it no run key can be made, nor any run
    recs: list[RunRecord] = []
    declared, concluded, answered = None, False, False
    db = Path(out) / STORE_FILE if out is not None else None
    if db is not None:
        check_store_file(db)  # as the run would: a folder where the store belongs is refused
    upcoming: tuple[NextRun, ...] = ()
    changes: tuple[str, ...] = ()
    if db is not None and db.is_file():
        read = _read_store(db, doe, shared_folder)
        recs, declared, concluded, changes = read.records, read.declared, read.concluded, read.case_changes
        answered = read.answered
        upcoming = tuple(next_runs(doe, Path(out), jobs, retry_timeouts, shared_folder))
    # a stored declaration is worked out again on resume (the doe may have changed since):
    # it stands only where the replay asks nothing more before the validation
    if any(r.phase != "validate" for r in upcoming):
        declared, answered = None, False
    reusable = reusable_records(doe, recs, retry_timeouts)
    retried = sum(timed_out(r) for r in recs) if retry_timeouts else 0
    done = {r.key for r in reusable}
    design = _design_runs(doe)
    keyed = [(case_key(doe, c, pt, s), (pt, c, s)) for pt, c, s in design]
    design_keys = {k for k, _ in keyed}
    design_left = [run for k, run in keyed if k not in done]
    in_budget = sum(
        (r.phase == "design" and r.key in design_keys) or r.phase in ("search", "verify") for r in reusable
    )
    names = {p.name for p in doe.parameters}
    chosen = declared if declared is not None and set(declared) == names else None
    vconds = (*doe.conditions, *doe.validation_conditions)
    has_validation = bool(doe.validation_conditions or doe.validation_targets)
    vseeds = range(VALIDATION_SEED0, VALIDATION_SEED0 + doe.validation_replicates) if has_validation else ()
    if chosen is not None:
        validation_left = [
            (chosen, c, s) for s in vseeds for c in vconds if case_key(doe, c, chosen, s) not in done
        ]
    else:  # no point declared: count the stored validation runs (of the best point) as done
        stored_val = sum(r.phase == "validate" for r in reusable)
        validation_left = [(_mid(doe), c, s) for s in vseeds for c in vconds][stored_val:]
    if concluded:  # the same doe again starts nothing (docs/runs.md)
        design_left, validation_left = [], []
    twins = deck_twins(doe)
    shared_left = sum(run[1] in twins for run in (*design_left, *validation_left))
    design_left = [run for run in design_left if run[1] not in twins]
    validation_left = [run for run in validation_left if run[1] not in twins]
    corners = _corners(doe) or [{}]
    fitting = tuple(_run_cost(doe, c, corners) for c in doe.conditions)
    validation = tuple(_run_cost(doe, c, [chosen] if chosen else corners) for c in vconds)
    searches = doe.optimiser["kind"] != "none" and doe.budget > len(design)
    plan = CampaignPlan(
        name=doe.name,
        source=doe.source,
        budget=doe.budget,
        design_runs=len(design),
        searches=searches,
        validation_runs=len(vconds) * len(vseeds),
        fitting=fitting,
        validation=validation,
        stored=len(recs),
        reusable=len(reusable),
        reusable_in_budget=in_budget,
        retried=retried,
        declared=declared is not None,
        design_left=len(design_left),
        design_left_min=sum(run_estimate_min(doe, c, pt) for pt, c, _ in design_left),
        validation_left=len(validation_left),
        concluded=concluded,
        answered=answered,
        beds_left=0,
        beds_left_min=0.0,
        shared_left=shared_left,
    )
    # the beds of the runs left: the design's, a search seed and the verification's at
    # the box's middle, the validation's
    left = list(design_left) + list(validation_left)
    if plan.search_left:
        mid = _mid(doe)
        left += [(mid, c, SEARCH_SEED0) for c in doe.conditions]
        if doe.optimiser["kind"] == "surrogate":
            left += [
                (mid, c, VERIFY_SEED0 + i)
                for i in range(doe.optimiser["verify_replicates"])
                for c in doe.conditions
            ]
    folders = [Path(f) for f in (out, mirror) if f is not None]
    n_beds, beds_min = _beds(doe, left, folders)
    shares, resumed_min = _resumable(doe, Path(out), upcoming) if out is not None else ((), 0.0)
    ratios = wall_ratios(doe, reusable)
    at = next((r.point for r in upcoming if r.phase in ("search", "verify")), None)
    if at is None and not plan.search_left:  # the search answered: its validation's point
        at = next((r.point for r in upcoming if r.phase == "validate"), None)
    at_next = ()
    if at is not None:
        at_next = tuple(_run_cost(doe, c, [at]) for c in doe.conditions)
        at_next += tuple(_run_cost(doe, c, [chosen or at]) for c in vconds) if vseeds else ()
    return dataclasses.replace(
        plan,
        beds_left=n_beds,
        beds_left_min=beds_min,
        scale=statistics.median(ratios) if ratios else None,
        scale_range=(min(ratios), max(ratios)) if ratios else None,
        scale_runs=len(ratios),
        next=upcoming,
        at_next=at_next,
        resumable=shares,
        resumed_min=resumed_min,
        case_changes=changes,
    )
