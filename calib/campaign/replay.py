"""What a campaign reads back from its store: one replicate's target values, the search
trials a resumed campaign replays, and the best point seen when no model chose one.

Pure functions of the store's rows, so that the loop (:mod:`calib.campaign.loop`) keeps
to asking, running and telling."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from calib.doe import Target
from calib.objectives import mean_and_se, objective
from calib.space import point_key, point_text, same_point
from calib.store import RunRecord

Point = dict[str, float]
#: a stored search or verification trial: its phase, point and number of finished seeds
StoredTrial = tuple[str, Point, int]


def target_values(recs: list[RunRecord], targets: list[Target]) -> dict[str, float] | None:
    """Target values (by target name, in the targets' units) of one replicate's runs (one
    per condition); None if any target's run is missing, failed or lacks its measure."""
    vals = {}
    for t in targets:
        match = [r for r in recs if r.condition == t.condition]
        if not match or not match[0].ok or t.measure not in match[0].measures:
            return None
        vals[t.name] = float(match[0].measures[t.measure])
    return vals


def stored_trials(records: list[RunRecord]) -> list[StoredTrial]:
    """The search and verification trials among ``records`` (finished rows), in the order
    they started."""
    # each trial's point and its seeds (one row per seed and condition)
    out: dict[tuple[int, str, str], tuple[str, Point, set[int]]] = {}
    for r in sorted(records, key=lambda r: r.started or 0.0):
        if r.phase in ("search", "verify") and r.trial is not None:
            k = (r.trial, r.phase, point_key(r.params))
            out.setdefault(k, (r.phase, r.params, set()))[2].add(r.replicate)
    return [(phase, point, len(seeds)) for phase, point, seeds in out.values()]


def replayed(opt: Any, ask: Any, stored: list[StoredTrial], trial: int, note: Callable[[str], None]) -> Any:
    """The ask to run. A resumed campaign replays its asks against ``stored`` (the trials
    still to replay, consumed here): an ask that one of them ran goes ahead; otherwise (the
    optimiser's settings or code changed since) the optimiser follows the first of them
    (``follow``: the surrogate's and trial and error's), so that no finished run is
    orphaned and the replay keeps to the stored path until it runs out. ``note`` says so."""
    if not stored or not hasattr(opt, "follow"):
        return ask
    for i, (phase, point, _n) in enumerate(stored):
        if phase == ask.phase and same_point(point, ask.point):
            del stored[i]
            return ask
    phase, point, n = stored.pop(0)
    note(
        f"  trial {trial}: the {ask.phase} now asks {point_text(ask.point)}, the store ran "
        f"{phase} at {point_text(point)}: its finished runs are reused (the optimiser changed since)"
    )
    return opt.follow(phase, point, n)


def best_observed(records: list[RunRecord], targets: list[Target]) -> Point | None:
    """The point whose replicate-mean objective is lowest (no model), over the search's
    runs only: validation runs come after the choice, and counting them would move the
    choice on a rerun and start new simulations for a finished campaign."""
    by_point: dict[str, list[RunRecord]] = {}
    for r in records:
        if r.phase != "validate":
            by_point.setdefault(point_key(r.params), []).append(r)
    best, best_obj = None, math.inf
    for recs in by_point.values():
        means = {}
        for t in targets:
            vals = [r.measures.get(t.measure) for r in recs if r.condition == t.condition and r.ok]
            means[t.name] = mean_and_se([v for v in vals if v is not None])[0]
        o = objective(means, targets)
        if o < best_obj:
            best, best_obj = recs[0].params, o
    return best
