"""The plain data a campaign passes around: one simulation to run (:class:`RunSpec`), what
an invocation ended with (:class:`CampaignResult`), and the budget and seeds shared by the
design and the search (:class:`SeedPlan`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from calib.optimisers import Declaration
from calib.space import SEARCH_SEED0, VALIDATION_SEED0, VERIFY_SEED0, point_key
from calib.store import RunRecord

Point = dict[str, Any]


@dataclass
class RunSpec:
    """One simulation: a point, a condition and a replicate seed."""

    point: Point
    condition: str
    replicate: int
    phase: str
    trial: int


@dataclass
class CampaignResult:
    out_dir: Path
    started: int  # simulations started by this invocation
    total: int  # simulations in the store
    declared: Declaration | None
    best_point: Point | None
    best_objective: float
    records: list[RunRecord] = field(default_factory=list)
    out_of_reach: dict[str, Any] | None = None  # why the search stopped early, if it did

    @property
    def completed(self) -> int:
        """Runs in the store with a usable result."""
        return sum(r.ok for r in self.records)


@dataclass
class SeedPlan:
    """The budget and the replicate seeds, shared by the design and the search phase.

    Each point gets fresh seeds in ask order; a verification's come from a range no
    search run used (:data:`calib.space.VERIFY_SEED0`)."""

    budget_left: int
    n_conditions: int
    seed_next: dict[str, int] = field(default_factory=dict)
    trial: int = 0

    def seeds(self, point: Point, replicates: int, phase: str, partial: bool) -> list[int]:
        """The next ``replicates`` seeds of ``point`` that the budget holds (all or
        none unless ``partial``); spends their runs."""
        key = point_key(point) + ("|verify" if phase == "verify" else "")
        first = self.seed_next.get(key, VERIFY_SEED0 if phase == "verify" else SEARCH_SEED0)
        n = replicates
        if n * self.n_conditions > self.budget_left:
            n = self.budget_left // self.n_conditions if partial else 0
        if phase == "verify":
            n = min(n, VALIDATION_SEED0 - first)  # never into the validation seeds' range
        if n <= 0:
            return []
        self.seed_next[key] = first + n
        self.budget_left -= n * self.n_conditions
        return list(range(first, first + n))

    def next_trial(self) -> int:
        self.trial += 1
        return self.trial - 1
