"""What a campaign would run and what it would cost, before it starts (``calib run --dry-run``).

An hour-long simulation is a poor way to learn that a campaign needs two days. The plan
counts the simulations a doe can start (the design, the rest of the budget, the
validation runs at the chosen point) and prices one run of each condition from its decks
(steps x particles, :func:`calib.decks.base.estimated_s`) at the cheapest and the dearest
corner of the parameter box. Where the campaign folder already holds finished runs, the
estimate is scaled by how long those runs really took against the same estimate: the
deck estimate assumes an idle core, and the reduced flows' runs, mostly beside another
job, took 1.4-2.8 times it (``bench/estimate_accuracy.py``). Nothing here runs LIGGGHTS
or writes a file.
"""

from __future__ import annotations

import itertools
import statistics
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from calib.beds import BED_RECORD
from calib.decks.base import estimated_s
from calib.designs import make_design
from calib.doe import Doe
from calib.errors import CalibError
from calib.simulation import case_decks, preflight_doe, relative_cost
from calib.space import SEARCH_SEED0, point_key, point_text
from calib.store import RunRecord, RunState, Store

#: decks whose estimate counts once per campaign, not once per run (a bin's bed)
SHARED_DECKS = ("bed fill",)


@dataclass(frozen=True)
class RunCost:
    """One condition's run priced at the box's cheapest and dearest corner (minutes of
    one core, by the deck estimate, before any scaling)."""

    condition: str
    low_min: float
    high_min: float
    low_point: dict[str, Any]
    high_point: dict[str, Any]


@dataclass(frozen=True)
class CampaignPlan:
    """What :func:`campaign_plan` found. Run counts are simulations; times are minutes of
    one core."""

    name: str
    source: Path
    design_runs: int  # the design's points x conditions x replicates (as the budget holds)
    budget: int  # design, search and verification seeds together
    validation_runs: int  # at the chosen point, after the budget
    fitting: tuple[RunCost, ...]  # the fitting conditions over the box
    validation: tuple[RunCost, ...]  # every condition, over the box or at the chosen point
    bed_min: float | None  # one bed's deck estimate (None: the test pours no bed)
    stored: int  # finished runs already in the store, validation ones included
    stored_validation: int
    scale: float | None  # median of (wall time / deck estimate) over the stored runs
    scale_range: tuple[float, float] | None
    scale_runs: int = 0
    beds_left: int = 0  # beds still to pour: one per seed, less those made
    design_left: int = 0  # design runs not yet in the store
    design_left_min: float = 0.0  # their deck estimates, each at its own point

    @property
    def search_left(self) -> int:
        """Search and verification runs the budget still holds."""
        return max(0, self.budget_left - self.design_left)

    @property
    def left_min(self) -> tuple[float, float]:
        """What is left to run, in minutes of one core, scaled by :attr:`scale`: every
        search run at the box's cheapest corner, and at its dearest."""
        k = self.scale or 1.0
        lo = self.design_left_min + self.search_left * min((c.low_min for c in self.fitting), default=0)
        hi = self.design_left_min + self.search_left * max((c.high_min for c in self.fitting), default=0)
        if self.validation_runs and self.validation:
            # validation_runs / len(validation) seeds of each condition, less the share stored
            seeds = self.validation_left / len(self.validation)
            lo += seeds * sum(c.low_min for c in self.validation)
            hi += seeds * sum(c.high_min for c in self.validation)
        beds = self.beds_left * (self.bed_min or 0.0)
        return (lo + beds) * k, (hi + beds) * k

    @property
    def budget_left(self) -> int:
        return max(0, self.budget - (self.stored - self.stored_validation))

    @property
    def validation_left(self) -> int:
        return max(0, self.validation_runs - self.stored_validation)


def _corners(doe: Doe) -> list[dict[str, Any]]:
    """The corners of the parameter box (a discrete parameter's first and last level)."""
    ends = []
    for p in doe.parameters:
        ends.append((p.levels[0], p.levels[-1]) if p.discrete else tuple(p.bounds))
    return [dict(zip([p.name for p in doe.parameters], c, strict=True)) for c in itertools.product(*ends)]


def run_estimate_min(doe: Doe, condition: str, point: dict[str, Any]) -> float:
    """Deck estimate (min, one core) of one run of ``condition`` at ``point``, shared decks
    left out."""
    case = doe.case_for(condition, point, SEARCH_SEED0)
    return sum(estimated_s(d) for label, d in case_decks(case) if label not in SHARED_DECKS) / 60


def _run_cost(doe: Doe, condition: str, corners: list[dict[str, Any]]) -> RunCost:
    # the time step and particle count decide the cost; render only the two extreme decks
    by_cost = sorted(corners, key=lambda pt: relative_cost(doe.case_for(condition, pt, SEARCH_SEED0)))
    lo, hi = by_cost[0], by_cost[-1]
    return RunCost(
        condition, run_estimate_min(doe, condition, lo), run_estimate_min(doe, condition, hi), lo, hi
    )


def _bed_min(doe: Doe) -> float | None:
    if doe.case.test == "angle_of_repose":
        return None
    cond = next(iter(doe.conditions))
    decks = dict(case_decks(doe.case_for(cond, {}, SEARCH_SEED0)))
    return estimated_s(decks["bed fill"]) / 60 if "bed fill" in decks else None


def _beds_left(doe: Doe, out: Path | None, search: bool, validation: bool) -> int:
    """Beds still to pour: a bin's bed is poured once per seed (the design's and search's,
    each verification seed, each validation seed), less those the folder has made. An
    estimate: a run that switches a contact model the bed lacks pours one more."""
    seeds = doe.optimiser["replicates"]
    seeds += doe.optimiser["verify_replicates"] if search and doe.optimiser["kind"] == "surrogate" else 0
    seeds += doe.validation_replicates if validation else 0
    made = len(list((out / "beds").glob(f"*/{BED_RECORD}"))) if out is not None else 0
    return max(0, seeds - made)


def _scale_ratios(doe: Doe, recs: list[RunRecord]) -> list[float]:
    """(wall time / deck estimate) of each completed stored run the doe can price."""
    ratios = []
    conds = doe.all_conditions()
    for r in recs:
        if r.status != RunState.COMPLETED or not r.wall_s or r.condition not in conds:
            continue
        try:
            est = run_estimate_min(doe, r.condition, dict(r.params)) * 60
        except (CalibError, KeyError, ValueError):  # a run of an older case or parameter set
            continue
        if est > 0:
            ratios.append(r.wall_s / est)
    return ratios


def _design_left(doe: Doe, points: list[dict[str, Any]], recs: list[RunRecord]) -> list[tuple[dict, str]]:
    """(point, condition) of each design run the store has not finished, replicates
    repeated."""
    done = Counter((point_key(r.params), r.condition) for r in recs if r.phase == "design")
    left = []
    for pt in points:
        for c in doe.conditions:
            left += [(pt, c)] * max(0, doe.optimiser["replicates"] - done[(point_key(pt), c)])
    return left


def campaign_plan(doe: Doe, out: Path | None = None) -> CampaignPlan:
    """The simulations ``doe`` can start and their cost by deck estimate; with ``out``
    (a campaign folder), less what its store has finished, and scaled by what those runs
    took. Runs the campaign's own checks first (:func:`calib.simulation.preflight_doe`),
    so a doe that would fail before its first simulation fails here too."""
    if not doe.preflighted:
        preflight_doe(doe)
    recs: list[RunRecord] = []
    chosen = None
    db = Path(out) / "campaign.sqlite" if out is not None else None
    if db is not None and db.is_file():
        st = Store(db, readonly=True)
        recs = st.records()
        chosen = (st.get_meta("declared") or {}).get("point") or st.get_meta("best_point")
    d = doe.design
    points = make_design(d["kind"], doe.parameters, d["runs"], d["levels"], d["table"], d["seed"])
    per_point = len(doe.conditions) * doe.optimiser["replicates"]
    design_runs = min(len(points) * per_point, doe.budget // per_point * per_point)
    design_left = _design_left(doe, points[: design_runs // per_point], recs)
    corners = _corners(doe) or [{}]
    fitting = tuple(_run_cost(doe, c, corners) for c in doe.conditions)
    # the validation runs every condition at the chosen point: priced there once it is known
    if chosen is None or set(chosen) != {p.name for p in doe.parameters}:
        chosen = None
    vconds = (*doe.conditions, *doe.validation_conditions)
    validation = tuple(_run_cost(doe, c, [chosen] if chosen else corners) for c in vconds)
    has_validation = bool(doe.validation_conditions or doe.validation_targets)
    bed_min = _bed_min(doe)
    ratios = _scale_ratios(doe, recs)
    return CampaignPlan(
        name=doe.name,
        source=doe.source,
        design_runs=design_runs,
        budget=doe.budget,
        validation_runs=len(vconds) * doe.validation_replicates if has_validation else 0,
        fitting=fitting,
        validation=validation,
        bed_min=bed_min,
        beds_left=_beds_left(doe, out, doe.budget > design_runs, has_validation) if bed_min else 0,
        stored=len(recs),
        stored_validation=sum(1 for r in recs if r.phase == "validate"),
        scale=statistics.median(ratios) if ratios else None,
        scale_range=(min(ratios), max(ratios)) if ratios else None,
        scale_runs=len(ratios),
        design_left=len(design_left),
        design_left_min=sum(run_estimate_min(doe, c, pt) for pt, c in design_left),
    )


def _span(lo: float, hi: float) -> str:
    return f"{lo:.0f} min" if round(lo) == round(hi) else f"{lo:.0f}-{hi:.0f} min"


def _hours_span(lo: float, hi: float) -> str:
    if hi >= 90:
        return f"{lo / 60:.1f} h" if round(lo / 6) == round(hi / 6) else f"{lo / 60:.1f}-{hi / 60:.1f} h"
    return _span(lo, hi)


def _cost_lines(costs: tuple[RunCost, ...], scale: float) -> list[tuple[str, float, float, str]]:
    """(condition names, low min, high min, where) with the conditions of equal cost and
    corners on one line."""
    groups: dict[tuple, list[str]] = {}
    for c in costs:
        lo, hi = round(c.low_min * scale, 1), round(c.high_min * scale, 1)
        where = f" ({point_text(c.low_point)} to {point_text(c.high_point)})" if c.low_point else ""
        if c.low_point and c.low_point == c.high_point:
            where = f" (at {point_text(c.low_point)})"
        groups.setdefault((lo, hi, where), []).append(c.condition)
    return [(", ".join(names), lo, hi, where) for (lo, hi, where), names in groups.items()]


def format_plan(p: CampaignPlan, jobs: int) -> str:
    """The plan as the lines ``calib run --dry-run`` prints."""
    scale = p.scale or 1.0
    lines = [f"plan of {p.name} ({p.source}): no error found before LIGGGHTS; nothing was run"]
    runs = f"  simulations: up to {p.budget} in the budget ({p.design_runs} of them the design"
    search = p.budget > p.design_runs
    runs += ", then the search and its verification seeds)" if search else ")"
    if p.validation_runs:
        runs += f", then {p.validation_runs} validation runs at the chosen point"
    lines.append(runs)
    if p.stored:
        val = f" and {p.validation_left} validation runs" if p.validation_runs else ""
        lines.append(f"  the store holds {p.stored} finished: {p.budget_left} of the budget{val} left")
    if p.scale is not None and p.scale_range is not None:
        lines.append(
            f"  its {p.scale_runs} completed runs took {p.scale_range[0]:.1f}-{p.scale_range[1]:.1f} "
            f"times their deck estimate (median {p.scale:.1f}): the times below are scaled by it"
        )
    else:
        lines.append(
            "  times are deck estimates (steps x particles at an idle core's rate); the reduced "
            "flows' runs here took 1.4-2.8 times them (docs/benchmarks.md)"
        )
    for names, lo, hi, where in _cost_lines(p.fitting, scale):
        lines.append(f"  one run of {names}: {_span(lo, hi)}{where}")
    if p.validation_runs:
        lines += [
            f"  one validation run of {names}: {_span(lo, hi)}{where}"
            for names, lo, hi, where in _cost_lines(p.validation, scale)
        ]
    if p.bed_min is not None and p.beds_left:
        lines.append(
            f"  beds to pour (one per seed, shared by its runs): {p.beds_left}, about "
            f"{p.bed_min * scale:.0f} min each"
        )
    total_lo, total_hi = p.left_min
    left_txt = "left " if p.stored else ""
    both = jobs > 1 and total_hi > 0
    if total_hi <= 0:
        lines.append("  nothing is left to run")
        return "\n".join(lines)
    lines.append(
        f"  all of it {left_txt}(at most): {_hours_span(total_lo, total_hi)} of one core"
        + (f", about {_hours_span(total_lo / jobs, total_hi / jobs)} with {jobs} at a time" if both else "")
        + ("; a search that declares early uses less" if p.search_left else "")
    )
    return "\n".join(lines)
