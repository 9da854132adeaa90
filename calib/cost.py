"""What a run costs in wall time before it starts: the deck estimate, scaled by what the
store's own runs took against it.

The deck estimate (:func:`calib.decks.base.estimated_s`: steps x particles at a fixed
rate) assumes an idle core; the reduced flows' runs, mostly beside another job, took
1.4-3.1 times it (``bench/estimate_accuracy.py``). Both ``calib run --dry-run`` (the
cost of what is left) and ``calib run --walltime`` (whether a queued run would end in
time) price runs here.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Any

from calib.beds import bed_deck, compatible_bed_case
from calib.decks.base import estimated_s
from calib.doe import Doe
from calib.errors import CalibError
from calib.identity import run_key
from calib.runner import Status
from calib.simulation import case_decks
from calib.space import SEARCH_SEED0
from calib.store import RunRecord, RunState

#: decks priced once per bed, not once per run
SHARED_DECKS = ("bed fill",)


@dataclass(frozen=True)
class CostSettings:
    """How runs are priced where their store cannot say."""

    #: wall time / deck estimate assumed before the store holds a completed run: about the
    #: upper half of what the reduced flows' runs took (1.4-3.1), so that a walltime is
    #: kept rather than overrun
    unmeasured_ratio: float = 2.5


def run_estimate_min(doe: Doe, condition: str, point: dict[str, Any], seed: int = SEARCH_SEED0) -> float:
    """Deck estimate (min, one core) of one run of ``condition`` at ``point``, its bed
    left out."""
    case = doe.case_for(condition, point, seed)
    return sum(estimated_s(d) for label, d in case_decks(case) if label not in SHARED_DECKS) / 60


def bed_estimate(doe: Doe, condition: str, point: dict[str, Any], seed: int) -> tuple[str, float] | None:
    """(bed id, deck estimate in min) of the bed that run needs; None for a test without
    one (the angle of repose)."""
    if doe.case.test == "angle_of_repose":
        return None
    case = doe.case_for(condition, point, seed)
    bid, deck = bed_deck(compatible_bed_case(case, doe.bed_case_for(condition, seed, point)))
    return bid, estimated_s(deck) / 60


def case_key(doe: Doe, condition: str, point: dict[str, Any], seed: int) -> str:
    """The run key ``doe`` makes for ``condition`` at ``point`` and ``seed``."""
    return run_key(doe.case_for(condition, point, seed))


def timed_out(r: RunRecord) -> bool:
    """A run that failed on its timeout (``calib run --retry-timeouts`` runs it again)."""
    return r.status == RunState.FAILED and r.failure == Status.TIMEOUT.value


def reusable_records(doe: Doe, recs: list[RunRecord], retry_timeouts: bool = False) -> list[RunRecord]:
    """The finished rows a campaign of ``doe`` would reuse: those whose key it still
    makes (with ``retry_timeouts``, not those that failed on their timeout). A run of an
    older case (other decks) or of another parameter set is left out."""
    conds = doe.all_conditions()
    out = []
    for r in recs:
        if r.condition not in conds or (retry_timeouts and timed_out(r)):
            continue
        try:
            if case_key(doe, r.condition, dict(r.params), r.replicate) == r.key:
                out.append(r)
        except (CalibError, KeyError, ValueError):  # a row of another parameter set
            continue
    return out


def wall_ratios(doe: Doe, recs: list[RunRecord]) -> list[float]:
    """(wall time / deck estimate) of each completed run in ``recs`` that ``doe`` still
    makes (:func:`reusable_records`): a run of an older case would skew the ratio."""
    ratios = []
    for r in reusable_records(doe, recs):
        if r.status == RunState.COMPLETED and r.wall_s:
            est = run_estimate_min(doe, r.condition, dict(r.params), r.replicate) * 60
            if est > 0:
                ratios.append(r.wall_s / est)
    return ratios


def wall_ratio(ratios: list[float], settings: CostSettings | None = None) -> float:
    """The factor a deck estimate is scaled by: the median of ``ratios``, or the settings'
    assumption while there are none."""
    return statistics.median(ratios) if ratios else (settings or CostSettings()).unmeasured_ratio
